//! Quad extraction on constructed integer-grid maps (stage 6).
//!
//! Each map is built here from a construction whose quad mesh is known in
//! closed form (a square, a torus of revolution, a cube with rotated charts);
//! the expected counts are computed from the construction parameters. The
//! output is written to OBJ text, re-read, and checked by the small
//! independent checker below, which shares nothing with the extraction.

use ricciquad::mesh::{EdgeData, HalfedgeData, IndexedMesh, SurfaceMesh};
use ricciquad::quad::{extract, Extraction, GridMap, Transition};
use std::collections::{HashMap, HashSet};

// ----- helpers ----------------------------------------------------------------------

/// Deterministic pseudo-random numbers in [0, 1) (64-bit LCG, high bits).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn rot(p: [f64; 2], k: u8) -> [f64; 2] {
    Transition { rotation: k, translation: [0.0, 0.0] }.rotate(p)
}

/// The transition of every interior edge, read off the corner uvs: the
/// rotation `k` and integer `t` mapping both ends of the edge from the
/// chart of `face(h)` onto the chart of `face(twin(h))`.
fn infer_transitions(mesh: &SurfaceMesh, uv: &HalfedgeData<[f64; 2]>) -> EdgeData<Transition> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| {
                let h = mesh.edge_halfedge(e);
                let t = mesh.twin(h);
                if mesh.is_boundary_halfedge(t) {
                    return Transition::IDENTITY;
                }
                // tail(h) is at uv[h] / uv[next(t)]; head(h) at uv[next(h)] / uv[t].
                let (a, b) = (uv[h], uv[mesh.next(h)]);
                let (a2, b2) = (uv[mesh.next(t)], uv[t]);
                let mut best = (f64::INFINITY, Transition::IDENTITY);
                for k in 0..4u8 {
                    let (ra, rb) = (rot(a, k), rot(b, k));
                    let ta = [a2[0] - ra[0], a2[1] - ra[1]];
                    let tb = [b2[0] - rb[0], b2[1] - rb[1]];
                    let err = (ta[0] - tb[0]).abs() + (ta[1] - tb[1]).abs();
                    if err < best.0 {
                        best = (err, Transition { rotation: k, translation: [ta[0].round(), ta[1].round()] });
                    }
                }
                assert!(best.0 < 1e-9, "edge {e}: corners are not related by R^k + t");
                best.1
            })
            .collect(),
    )
}

fn run(mesh: &SurfaceMesh, uv: &HalfedgeData<[f64; 2]>) -> Extraction {
    let transition = infer_transitions(mesh, uv);
    let map = GridMap { mesh: mesh.connectivity(), positions: mesh.positions(), uv, transition: &transition };
    extract(&map).expect("a valid grid map")
}

/// What the independent checker finds in an OBJ text.
#[derive(Debug)]
struct Checked {
    vertices: usize,
    faces: usize,
    non_quads: usize,
    boundary_edges: usize,
    bad_edges: usize,
    boundary_loops: usize,
    euler: i64,
    genus: i64,
    duplicate_positions: usize,
    valence: HashMap<usize, usize>,
    boundary_valence: HashMap<usize, usize>,
    positions: Vec<[f64; 3]>,
}

/// Re-reads an OBJ and checks its topology with nothing but index lists:
/// every directed edge at most once (consistent orientation), every
/// undirected edge on one or two faces, boundary loops by following the
/// boundary, χ and genus (one component assumed: the constructions are connected).
fn check_obj(text: &str) -> Checked {
    let mut positions = Vec::new();
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.map(|x| x.parse().unwrap()).collect();
                positions.push([c[0], c[1], c[2]]);
            }
            Some("f") => faces.push(it.map(|x| x.parse::<usize>().unwrap() - 1).collect()),
            _ => {}
        }
    }
    let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
    let mut face_count_at: Vec<usize> = vec![0; positions.len()];
    for f in &faces {
        for i in 0..f.len() {
            *directed.entry((f[i], f[(i + 1) % f.len()])).or_default() += 1;
            face_count_at[f[i]] += 1;
        }
    }
    let mut bad_edges = directed.values().filter(|&&c| c != 1).count();
    let mut undirected = HashSet::new();
    let mut boundary_next: HashMap<usize, usize> = HashMap::new();
    for &(a, b) in directed.keys() {
        undirected.insert((a.min(b), a.max(b)));
        if !directed.contains_key(&(b, a)) && boundary_next.insert(b, a).is_some() {
            bad_edges += 1; // two boundary edges leave one vertex
        }
    }
    let mut seen = HashSet::new();
    let mut boundary_loops = 0;
    for &start in boundary_next.keys() {
        if seen.contains(&start) {
            continue;
        }
        boundary_loops += 1;
        let mut v = start;
        while seen.insert(v) {
            v = boundary_next[&v];
        }
    }
    let used: HashSet<usize> = faces.iter().flatten().copied().collect();
    let euler = used.len() as i64 - undirected.len() as i64 + faces.len() as i64;
    let mut valence = HashMap::new();
    let mut boundary_valence = HashMap::new();
    for &v in &used {
        let map = if boundary_next.contains_key(&v) { &mut boundary_valence } else { &mut valence };
        *map.entry(face_count_at[v]).or_default() += 1;
    }
    let mut keys = HashSet::new();
    let duplicate_positions = positions.iter().filter(|p| !keys.insert(p.map(|c| (c * 1e6).round() as i64))).count();
    Checked {
        vertices: used.len(),
        faces: faces.len(),
        non_quads: faces.iter().filter(|f| f.len() != 4).count(),
        boundary_edges: boundary_next.len(),
        bad_edges,
        boundary_loops,
        euler,
        genus: (2 - boundary_loops as i64 - euler) / 2,
        duplicate_positions,
        valence,
        boundary_valence,
        positions,
    }
}

// ----- constructions ----------------------------------------------------------------

/// The unit square as a jittered `k × k`-cell grid of triangles with random
/// diagonals; uv = `n`·(x, y), so the boundary lies on the iso-lines 0 and n.
fn square(k: usize, n: f64, rng: &mut Lcg) -> (SurfaceMesh, HalfedgeData<[f64; 2]>) {
    let id = |i: usize, j: usize| (j * (k + 1) + i) as u32;
    let h = 1.0 / k as f64;
    let mut positions = Vec::new();
    for j in 0..=k {
        for i in 0..=k {
            let (mut x, mut y) = (i as f64 * h, j as f64 * h);
            if i > 0 && i < k {
                x += rng.range(-0.3, 0.3) * h;
            }
            if j > 0 && j < k {
                y += rng.range(-0.3, 0.3) * h;
            }
            positions.push([x, y, 0.0]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..k {
        for i in 0..k {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if rng.next() < 0.5 {
                triangles.extend([[a, b, c], [a, c, d]]);
            } else {
                triangles.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    let mesh = SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap();
    let uv = HalfedgeData::from_vec(
        mesh.halfedges()
            .map(|he| {
                let p = mesh.positions()[mesh.tail(he)];
                [n * p.x, n * p.y]
            })
            .collect(),
    );
    (mesh, uv)
}

/// A torus of revolution on a `k × l` grid; uv = (n·φ/2π, m·ψ/2π) plus a
/// per-vertex jitter, cut where φ and ψ wrap (the wrapped corners carry n or m).
fn torus(k: usize, l: usize, n: f64, m: f64, rng: &mut Lcg) -> (SurfaceMesh, HalfedgeData<[f64; 2]>) {
    let (big, small) = (2.0, 0.7);
    let id = |a: usize, b: usize| ((b % l) * k + a % k) as u32;
    let tau = std::f64::consts::TAU;
    let mut positions = Vec::new();
    let mut jitter = Vec::new();
    for b in 0..l {
        for a in 0..k {
            let (phi, psi) = (tau * a as f64 / k as f64, tau * b as f64 / l as f64);
            let r = big + small * psi.cos();
            positions.push([r * phi.cos(), r * phi.sin(), small * psi.sin()]);
            // Vertices on the cut keep their integer coordinate exact.
            let ja = if a == 0 { 0.0 } else { rng.range(-0.05, 0.05) };
            let jb = if b == 0 { 0.0 } else { rng.range(-0.05, 0.05) };
            jitter.push([ja, jb]);
        }
    }
    let mut triangles = Vec::new();
    let mut corner_uv: HashMap<(u32, u32), [f64; 2]> = HashMap::new(); // (face, vertex) → uv
    for b in 0..l {
        for a in 0..k {
            let quad = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)];
            let tris = if (a + b) % 2 == 0 { [[0, 1, 2], [0, 2, 3]] } else { [[0, 1, 3], [1, 2, 3]] };
            for t in tris {
                let f = triangles.len() as u32;
                triangles.push(t.map(|c| id(quad[c].0, quad[c].1)));
                for c in t {
                    let (ua, ub) = quad[c];
                    let j = jitter[id(ua, ub) as usize];
                    let uv = [n * ua as f64 / k as f64 + j[0], m * ub as f64 / l as f64 + j[1]];
                    corner_uv.insert((f, id(ua, ub)), uv);
                }
            }
        }
    }
    let mesh = SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap();
    let uv = corners_from(&mesh, &corner_uv);
    (mesh, uv)
}

fn corners_from(mesh: &SurfaceMesh, corner_uv: &HashMap<(u32, u32), [f64; 2]>) -> HalfedgeData<[f64; 2]> {
    HalfedgeData::from_vec(
        mesh.halfedges()
            .map(|h| match mesh.face(h) {
                Some(f) => corner_uv[&(f.0, mesh.tail(h).0)],
                None => [0.0, 0.0],
            })
            .collect(),
    )
}

/// The unit cube, each face a `k × k`-cell grid of triangles. Each face's
/// chart is its square coordinates × `n`, rotated by a random `R^r` and
/// shifted by a random integer vector when `scramble`; uv is jittered along
/// the surface (free coordinates only) when `jitter > 0`, so the cube edges
/// stay on iso-lines and the corners on grid points.
fn cube(k: usize, n: f64, scramble: bool, jitter: f64, rng: &mut Lcg) -> (SurfaceMesh, HalfedgeData<[f64; 2]>) {
    cube_moved(k, n, scramble, jitter, None, rng)
}

/// [`cube`] with the parameter-space position of one lattice vertex replaced
/// (consistently in every chart it appears in).
fn cube_moved(
    k: usize,
    n: f64,
    scramble: bool,
    jitter: f64,
    moved: Option<([usize; 3], [f64; 3])>,
    rng: &mut Lcg,
) -> (SurfaceMesh, HalfedgeData<[f64; 2]>) {
    let mut index: HashMap<[usize; 3], u32> = HashMap::new();
    let mut lattice: Vec<[usize; 3]> = Vec::new();
    let mut triangles = Vec::new();
    let mut face_chart: Vec<usize> = Vec::new();
    let mut charts = Vec::new(); // (a, b, rotation, shift)
    for axis in 0..3 {
        for side in [0, k] {
            let (mut a, mut b) = ((axis + 1) % 3, (axis + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut a, &mut b);
            }
            let r = if scramble { (rng.next() * 4.0) as u8 % 4 } else { 0 };
            let s = if scramble { [(rng.range(-5.0, 5.0)).round(), (rng.range(-5.0, 5.0)).round()] } else { [0.0; 2] };
            let chart = charts.len();
            charts.push((a, b, r, s));
            let mut vid = |u: usize, v: usize| {
                let mut p = [0; 3];
                p[axis] = side;
                p[a] = u;
                p[b] = v;
                *index.entry(p).or_insert_with(|| {
                    lattice.push(p);
                    (lattice.len() - 1) as u32
                })
            };
            for v in 0..k {
                for u in 0..k {
                    let q = [vid(u, v), vid(u + 1, v), vid(u + 1, v + 1), vid(u, v + 1)];
                    let tris = if (u * 7 + v * 3) % 2 == 0 { [[0, 1, 2], [0, 2, 3]] } else { [[0, 1, 3], [1, 2, 3]] };
                    for t in tris {
                        triangles.push(t.map(|c| q[c]));
                        face_chart.push(chart);
                    }
                }
            }
        }
    }
    // Parameter-space position of every lattice vertex: jittered in its free coordinates.
    let param: Vec<[f64; 3]> = lattice
        .iter()
        .map(|p| {
            p.map(|c| {
                let x = c as f64 / k as f64;
                if c == 0 || c == k {
                    x
                } else {
                    x + rng.range(-jitter, jitter)
                }
            })
        })
        .collect();
    let mut param = param;
    if let Some((at, to)) = moved {
        param[index[&at] as usize] = to;
    }
    let positions = lattice.iter().map(|p| p.map(|c| c as f64 / k as f64)).collect();
    let mut corner_uv = HashMap::new();
    for (f, t) in triangles.iter().enumerate() {
        let (a, b, r, s) = charts[face_chart[f]];
        for &v in t {
            let p = param[v as usize];
            let local = rot([n * p[a], n * p[b]], r);
            corner_uv.insert((f as u32, v), [local[0] + s[0], local[1] + s[1]]);
        }
    }
    let mesh = SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap();
    let uv = corners_from(&mesh, &corner_uv);
    (mesh, uv)
}

// ----- tests --------------------------------------------------------------------------

#[test]
fn square_gives_an_n_by_n_grid() {
    let mut rng = Lcg(1);
    for (k, n) in [(7, 5usize), (3, 8), (11, 4)] {
        let (mesh, uv) = square(k, n as f64, &mut rng);
        let x = run(&mesh, &uv);
        assert!(x.defects.is_clean(), "k {k} n {n}: {:?}", x.defects);
        let c = check_obj(&x.mesh.to_obj());
        assert_eq!((c.faces, c.non_quads, c.vertices), (n * n, 0, (n + 1) * (n + 1)), "k {k} n {n}");
        assert_eq!((c.bad_edges, c.boundary_loops, c.genus, c.boundary_edges), (0, 1, 0, 4 * n));
        // Interior vertices all have 4 quads; boundary: 4 corners with 1, the rest 2.
        assert_eq!(c.valence.get(&4).copied().unwrap_or(0), (n - 1) * (n - 1));
        assert_eq!(c.boundary_valence.get(&1), Some(&4));
        assert_eq!(c.boundary_valence.get(&2).copied().unwrap_or(0), 4 * (n - 1));
        // uv is linear in xy, so every vertex is the lattice point (i/n, j/n).
        for p in &c.positions {
            for q in &p[..2] {
                assert!((q * n as f64 - (q * n as f64).round()).abs() < 1e-9, "{p:?}");
            }
        }
        assert_eq!(c.duplicate_positions, 0);
        // The lattice quads are squares of side 1/n on the input square.
        let boundary: Vec<_> = mesh.edges().filter(|&e| mesh.is_boundary_edge(e)).collect();
        let r = ricciquad::quad::quality_report(&x.mesh, &mesh, &boundary);
        assert_eq!((r.t_junctions, r.flipped_quads), (0, 0));
        assert!((r.scaled_jacobian.min - 1.0).abs() < 1e-9 && r.hausdorff.relative < 1e-9);
        assert_eq!(r.feature_preservation.fraction, 1.0);
        assert_eq!(r.irregular_boundary.get(&1), Some(&4));
    }
}

#[test]
fn torus_gives_an_n_by_m_grid_of_genus_one() {
    let mut rng = Lcg(2);
    for (k, l, n, m) in [(13, 11, 6usize, 4usize), (9, 14, 3, 7)] {
        let (mesh, uv) = torus(k, l, n as f64, m as f64, &mut rng);
        let x = run(&mesh, &uv);
        assert!(x.defects.is_clean(), "{:?}", x.defects);
        let c = check_obj(&x.mesh.to_obj());
        assert_eq!((c.faces, c.non_quads, c.vertices), (n * m, 0, n * m));
        assert_eq!((c.bad_edges, c.boundary_loops, c.euler, c.genus), (0, 0, 0, 1));
        assert_eq!(c.valence.get(&4), Some(&(n * m)), "all regular");
        assert_eq!(c.duplicate_positions, 0, "one vertex per grid point across the cut");
    }
}

fn check_cube(k: usize, n: usize, scramble: bool, jitter: f64, seed: u64) {
    let mut rng = Lcg(seed);
    let (mesh, uv) = cube(k, n as f64, scramble, jitter, &mut rng);
    let x = run(&mesh, &uv);
    assert!(x.defects.is_clean(), "{:?}", x.defects);
    let c = check_obj(&x.mesh.to_obj());
    // 6 faces of n² quads; V = F + 2 on a sphere (E = 2F for quads).
    assert_eq!((c.faces, c.non_quads, c.vertices), (6 * n * n, 0, 6 * n * n + 2), "k {k} n {n}");
    assert_eq!((c.bad_edges, c.boundary_loops, c.euler, c.genus), (0, 0, 2, 0));
    assert_eq!(c.valence.get(&3), Some(&8), "the 8 corners are valence-3 cones");
    assert_eq!(c.valence.get(&4), Some(&(6 * n * n + 2 - 8)));
    assert_eq!(c.duplicate_positions, 0);
    if jitter == 0.0 {
        for p in &c.positions {
            assert!(p.iter().all(|q| (q * n as f64 - (q * n as f64).round()).abs() < 1e-9), "{p:?}");
        }
    }
}

#[test]
fn cube_gives_six_n_squared_quads_and_eight_cones() {
    check_cube(5, 3, false, 0.0, 3);
    check_cube(4, 4, false, 0.0, 3);
}

#[test]
fn cube_with_rotated_shifted_jittered_charts() {
    for seed in 10..16 {
        check_cube(5, 3, true, 0.0, seed);
        check_cube(5, 3, true, 0.03, seed);
        check_cube(7, 2, true, 0.02, seed);
    }
}

/// Moves the uv of interior vertex `v` (all its corners) to `to`.
fn move_vertex_uv(mesh: &SurfaceMesh, uv: &mut HalfedgeData<[f64; 2]>, v: ricciquad::mesh::VertexId, to: [f64; 2]) {
    for h in mesh.outgoing(v) {
        uv[h] = to;
    }
}

/// Every fold-over candidate of the square: a vertex `v`, the face (v, a, b)
/// across whose edge a–b it is pushed, and its new uv `m + s·(m − v)`, m the
/// midpoint of a–b. Returns (v, new uv, star bbox including the new uv).
fn fold_candidates(
    mesh: &SurfaceMesh,
    uv: &HalfedgeData<[f64; 2]>,
    s: f64,
) -> Vec<(ricciquad::mesh::VertexId, [f64; 2], [f64; 4])> {
    let mut out = Vec::new();
    for v in mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)) {
        let h = mesh.vertex_halfedge(v);
        let p = uv[h];
        let (a, b) = (uv[mesh.next(h)], uv[mesh.prev(h)]);
        let m = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        let to = [m[0] + s * (m[0] - p[0]), m[1] + s * (m[1] - p[1])];
        let mut bbox = [to[0], to[1], to[0], to[1]];
        for g in mesh.outgoing(v) {
            for q in [uv[g], uv[mesh.next(g)]] {
                bbox = [bbox[0].min(q[0]), bbox[1].min(q[1]), bbox[2].max(q[0]), bbox[3].max(q[1])];
            }
        }
        out.push((v, to, bbox));
    }
    out
}

fn contains_grid_point(b: [f64; 4]) -> bool {
    b[0].ceil() <= b[2] && b[1].ceil() <= b[3]
}

#[test]
fn fold_over_without_grid_points_is_tolerated_and_reported() {
    let n = 5;
    let mut rng = Lcg(7);
    let (mesh, uv0) = square(23, n as f64, &mut rng);
    let candidates = fold_candidates(&mesh, &uv0, 0.2);
    // One fold away from every iso-line, one with an iso-line through it.
    let away = candidates.iter().find(|c| c.2[0].floor() == c.2[2].floor() && c.2[1].floor() == c.2[3].floor());
    let crossed = candidates.iter().find(|c| !contains_grid_point(c.2) && (c.2[0].floor() != c.2[2].floor()));
    for (v, to, _) in [away.expect("a fold inside one cell"), crossed.expect("a fold across an iso-line")] {
        let mut uv = uv0.clone();
        move_vertex_uv(&mesh, &mut uv, *v, *to);
        let x = run(&mesh, &uv);
        assert!(x.defects.flipped_input_triangles >= 1, "the fold-over is reported");
        let c = check_obj(&x.mesh.to_obj());
        // No grid point lies in the fold, so the grid graph is unchanged.
        assert_eq!((c.faces, c.non_quads, c.vertices, c.bad_edges), (n * n, 0, (n + 1) * (n + 1), 0));
    }
}

#[test]
fn fold_over_with_a_grid_point_is_valid_or_reported() {
    let n = 5;
    let mut rng = Lcg(8);
    let (mesh, uv0) = square(23, n as f64, &mut rng);
    let mut tried = 0;
    for (v, to, bbox) in fold_candidates(&mesh, &uv0, 1.5) {
        if !contains_grid_point(bbox) || tried == 5 {
            continue;
        }
        tried += 1;
        let mut uv = uv0.clone();
        move_vertex_uv(&mesh, &mut uv, v, to);
        let x = run(&mesh, &uv);
        let d = &x.defects;
        assert!(d.flipped_input_triangles >= 1);
        let c = check_obj(&x.mesh.to_obj());
        let valid = (c.faces, c.non_quads, c.vertices, c.bad_edges) == (n * n, 0, (n + 1) * (n + 1), 0);
        assert!(valid || d.flipped_triangles > 0, "no fold-over left, so the grid must be exact: {d:?}");
        let structural = d.non_quads + d.open_faces + d.dangling_lines + d.branching_points + d.inconsistent_lines;
        eprintln!(
            "fold with grid point: valid {valid}, faces {} non-quads {} bad edges {}, {d:?}",
            c.faces, c.non_quads, c.bad_edges
        );
        assert!(valid || structural > 0 || c.bad_edges > 0, "an invalid result must come with a defect: {d:?} {c:?}");
        assert_eq!(d.non_quads, c.non_quads, "every non-quad face is reported");
    }
    assert!(tried > 0);
}

#[test]
fn a_wrong_transition_is_reported() {
    // Shift the translation of one seam edge of the torus by one unit: the
    // iso-lines no longer close up, which must show in the defects.
    let mut rng = Lcg(9);
    let (mesh, uv) = torus(13, 11, 6.0, 4.0, &mut rng);
    let mut transition = infer_transitions(&mesh, &uv);
    let e = mesh.edges().find(|&e| transition[e].translation != [0.0, 0.0]).unwrap();
    transition[e].translation[1] += 1.0;
    let map = GridMap { mesh: mesh.connectivity(), positions: mesh.positions(), uv: &uv, transition: &transition };
    let x = extract(&map).unwrap();
    assert!(!x.defects.is_clean(), "{:?}", x.defects);
}

#[test]
fn a_non_integer_translation_is_an_error() {
    let mut rng = Lcg(9);
    let (mesh, uv) = torus(13, 11, 6.0, 4.0, &mut rng);
    let mut transition = infer_transitions(&mesh, &uv);
    transition.as_mut_slice()[0].translation[0] += 0.5;
    let map = GridMap { mesh: mesh.connectivity(), positions: mesh.positions(), uv: &uv, transition: &transition };
    let err = extract(&map).unwrap_err();
    assert!(matches!(err, ricciquad::quad::QuadError::BadTransition { .. }));
    assert_eq!(ricciquad::Error::from(err).exit_code(), 4);
}

#[test]
fn report_on_the_cube() {
    // Unjittered charts: every quad is a square of side 1/n on a cube face.
    let n = 3;
    let mut rng = Lcg(21);
    let (mesh, uv) = cube(5, n as f64, true, 0.0, &mut rng);
    let x = run(&mesh, &uv);
    // The cube's edges are its features: dihedral angle π/2.
    let normals = mesh.face_normals();
    let features: Vec<_> = mesh
        .edges()
        .filter(|&e| match mesh.edge_faces(e) {
            (Some(f), Some(g)) => normals[f].dot(&normals[g]) < 0.5,
            _ => true,
        })
        .collect();
    assert_eq!(features.len(), 12 * 5, "12 cube edges of 5 mesh edges each");
    let r = ricciquad::quad::quality_report(&x.mesh, &mesh, &features);
    assert_eq!((r.quads, r.non_quads, r.flipped_quads), (6 * n * n, 0, 0));
    assert_eq!(r.irregular_interior.get(&3), Some(&8));
    assert_eq!(r.irregular_interior.len(), 1);
    assert!(r.irregular_boundary.is_empty());
    assert!((r.scaled_jacobian.min - 1.0).abs() < 1e-9, "{:?}", r.scaled_jacobian);
    assert!(r.angle_deviation_deg.max < 1e-6);
    assert!((r.aspect_ratio.max - 1.0).abs() < 1e-9);
    assert!(r.hausdorff.relative < 1e-9, "{:?}", r.hausdorff);
    assert_eq!(r.feature_preservation.samples, 4 * features.len());
    assert_eq!(r.feature_preservation.fraction, 1.0);
    assert!(r.topology.is_oriented_manifold());
    assert_eq!((r.topology.genus, r.topology.boundary_loops), (0, 0));
}

#[test]
fn report_on_the_torus_is_coarse_but_clean() {
    // A 12 × 8 grid on a torus of radii 2 and 0.7: no flipped quads, and the
    // chords' distance from the surface is bounded by the sagitta of a
    // tube arc of angle 2π/8: 0.7·(1 − cos(π/8)) ≈ 0.053 (plus the φ arc).
    let mut rng = Lcg(22);
    let (mesh, uv) = torus(37, 23, 12.0, 8.0, &mut rng);
    let x = run(&mesh, &uv);
    let r = ricciquad::quad::quality_report(&x.mesh, &mesh, &[]);
    assert_eq!((r.quads, r.flipped_quads), (96, 0));
    let tube = 0.7 * (1.0 - (std::f64::consts::PI / 8.0).cos());
    let ring = 2.7 * (1.0 - (std::f64::consts::PI / 12.0).cos());
    assert!(r.hausdorff.two_sided < tube + ring, "{:?}", r.hausdorff);
    assert!(r.scaled_jacobian.min > 0.5, "{:?}", r.scaled_jacobian);
}

#[test]
fn motorcycle_graph_of_the_cube() {
    use ricciquad::quad::{motorcycle_graph, Stop};
    let n = 4;
    let mut rng = Lcg(31);
    let (mesh, uv) = cube(5, n as f64, true, 0.02, &mut rng);
    let x = run(&mesh, &uv);
    // No features: 3 separatrices from each of the 8 corners run along the
    // cube edges and meet; the 6 cube faces are the patches.
    let g = motorcycle_graph(&x.mesh, &[]);
    assert_eq!(g.separatrices.len(), 24);
    assert!(g.separatrices.iter().all(|s| matches!(s.stop, Stop::Separatrix | Stop::Cone)));
    assert_eq!(g.patch_count, 6);
    for patch in 0..6u32 {
        assert_eq!(g.patch_of_quad.iter().filter(|&&p| p == patch).count(), n * n);
    }
    // The 12 cube edges as features: nothing left to trace, same 6 patches.
    let normals = mesh.face_normals();
    let is_feature = EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => normals[f].dot(&normals[g]) < 0.5,
                _ => true,
            })
            .collect(),
    );
    let features = x.quad_edges_along(&is_feature);
    assert_eq!(features.len(), 12 * n, "every cube edge is n quad edges");
    let g = motorcycle_graph(&x.mesh, &features);
    assert!(g.separatrices.is_empty());
    assert_eq!(g.patch_count, 6);
}

#[test]
fn motorcycle_graph_of_the_torus_and_square() {
    use ricciquad::quad::motorcycle_graph;
    let mut rng = Lcg(32);
    let (mesh, uv) = torus(13, 11, 6.0, 4.0, &mut rng);
    let g = motorcycle_graph(&run(&mesh, &uv).mesh, &[]);
    assert_eq!((g.separatrices.len(), g.patch_count), (0, 1), "no cones, one patch");
    let (mesh, uv) = square(7, 5.0, &mut rng);
    let g = motorcycle_graph(&run(&mesh, &uv).mesh, &[]);
    assert_eq!((g.separatrices.len(), g.patch_count), (0, 1));
}

#[test]
fn fold_over_on_the_cut_is_untangled() {
    // Push a vertex of a cube edge (a seam between two rotated charts) past
    // its neighbour along the edge: triangles on both sides fold over; in the
    // second case the fold also swallows the grid point at uv 2 on that edge.
    let (k, n) = (5, 3usize);
    for to in [0.63, 0.72] {
        let mut rng = Lcg(41);
        let (mesh, uv) = cube_moved(k, n as f64, true, 0.0, Some(([2, 0, 0], [to, 0.0, 0.0])), &mut rng);
        let x = run(&mesh, &uv);
        let d = &x.defects;
        assert!(d.flipped_input_triangles >= 2, "{d:?}");
        assert_eq!((d.flipped_triangles, d.inconsistent_transitions), (0, 0), "{d:?}");
        let c = check_obj(&x.mesh.to_obj());
        assert_eq!((c.faces, c.non_quads, c.vertices, c.bad_edges, c.genus), (6 * n * n, 0, 6 * n * n + 2, 0, 0));
        assert_eq!(c.valence.get(&3), Some(&8));
    }
}
