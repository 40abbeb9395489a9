//! Turning the few non-quad faces of an extraction into quads by local
//! surgery, so that a map with small residual defects still yields an
//! all-quad mesh (cf. the quad-dominant → pure-quad step of Jakob, Tarini,
//! Panozzo, Sorkine-Hornung 2015, "Instant field-aligned meshes", §6 — done
//! here only where a defect is, not over the whole mesh).
//!
//! 0. **Debris.** Faces that repeat another face's corners (every copy) and
//!    small pieces detached from the rest (under 2% of the faces) are
//!    dropped.
//! 1. **Darts.** A face that runs `… a, b, a …` has a dangling edge to a
//!    vertex `b` of valence 1 — a cone whose other separatrices the
//!    extraction lost. `b` is taken out of the boundary and becomes the
//!    centre of the face: the quads `(b, p₀, p₁, p₂), (b, p₂, p₃, p₄), …`.
//! 2. **Manifold.** What still cannot be part of an oriented manifold is
//!    cut out: faces with a repeated corner, faces on an edge with more than
//!    two faces or two of one direction, and every face around a vertex
//!    whose faces form more than one fan (a tube the grid collapsed to a
//!    point, or two holes touching), until none is left. What remains is an
//!    oriented manifold with boundary; every operation from here on keeps
//!    it one.
//! 3. **Holes.** Boundary loops that do not run mostly along the input's
//!    boundary are holes. Knowing the topology the surface must have (the
//!    input's Euler characteristic and boundary loops), the repair first
//!    keeps open as many holes as the input has loops that no boundary loop
//!    follows (the holes with the most edges along the input's boundary: a
//!    hole of the input smaller than a few quads, which the grid crossed),
//!    then closes as many holes by a polygon each (χ + 1) as it must and
//!    joins the others in pairs, nearest first, by a strip of quads (χ + 0:
//!    the tube a pinch or a lost strip of grid cells had, which restores the
//!    genus).
//! 4. **Odd faces** come in pairs in a closed surface (Σ degrees = 2E). Two
//!    of them are joined by the shortest path of faces between them (not
//!    crossing feature or boundary edges where possible); every edge the
//!    path crosses gets a midpoint, which adds one corner to each of the two
//!    odd faces and two to every face in between: all of them become even.
//!    In a surface with boundary an odd face without a partner ends its path
//!    at a boundary edge instead.
//! 5. **Even faces** with more than four corners are split by the diagonal
//!    between opposite corners (`p_i`, `p_{i+3}`) that cuts off the best quad,
//!    until only quads remain; a face with a designated centre is fanned
//!    around it instead, and so is a face no diagonal can split (every
//!    diagonal already an edge), around a new vertex at its centroid.
//! 6. **Valence-2 vertices** inside the surface (two quads folded flat
//!    around them) are dissolved, their two quads merged into one, until
//!    none is left (a merge can leave a neighbour with valence 2).
//!
//! Steps 4–6 keep the Euler characteristic, the boundary and the
//! orientation: a midpoint adds a vertex and an edge, a diagonal an edge and
//! a face, a centre of an n-gon one vertex, n/2 edges and n/2 − 1 faces, a
//! dissolved vertex takes a vertex, two edges and a face. So the result has
//! only quads, is an oriented manifold, and has the target χ whenever step 3
//! could reach it. Dissolved and dropped vertices are left unreferenced for
//! the caller to drop; added ones are appended to the positions.

use super::topology::{find, union};
use std::collections::{HashMap, HashSet, VecDeque};

/// What [`make_all_quads`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AllQuadRepair {
    /// Non-quad faces before.
    pub non_quads_before: usize,
    /// Darts (dangling edges) folded into their face as its centre.
    pub darts: usize,
    /// Holes closed by a polygon.
    pub holes: usize,
    /// Pairs of holes joined by a strip of quads (a tube).
    pub tubes: usize,
    /// Faces that appeared more than once (every copy dropped: two copies
    /// make an edge non-manifold or misoriented whatever is kept).
    pub duplicates: usize,
    /// Faces of small pieces detached from the rest (dropped: one input
    /// component gives one output component).
    pub fragments: usize,
    /// Faces cut out because they could not be part of an oriented
    /// manifold (a repeated corner, a non-manifold or misoriented edge, a
    /// vertex of several fans).
    pub unmanifold_faces: usize,
    /// Vertices whose faces formed more than one fan (their faces cut out).
    pub pinches: usize,
    /// Pairs of odd faces joined by a chord of midpoints.
    pub chords: usize,
    /// Vertices added (midpoints and centres).
    pub added_vertices: usize,
    /// Interior vertices of valence 2 removed (their two quads merged).
    pub dissolved: usize,
    /// Non-quad faces left (0 unless an odd face had no partner).
    pub non_quads_after: usize,
}

type Edge = (u32, u32);

/// The topology the repaired surface must have: the input's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetTopology {
    /// V − E + F.
    pub euler_characteristic: i64,
    /// Boundary loops.
    pub boundary_loops: usize,
}

fn key(a: u32, b: u32) -> Edge {
    (a.min(b), a.max(b))
}

/// Converts every face of `faces` to quads (see the module docs), adding
/// vertices to `positions`. `barrier` holds edges a chord should not cross
/// (features, as unordered vertex pairs); `on_split(a, b, m)` is told about
/// every edge `a–b` that gets the midpoint `m`. Boundary loops of `faces`
/// that do not run mostly along `is_boundary` edges (the input's boundary)
/// are holes the extraction left (face walks it had to drop); with
/// `target` (the input's topology) they are kept open, closed or joined so
/// that the result has it, without it each is closed by a polygon.
pub fn make_all_quads(
    positions: &mut Vec<[f64; 3]>,
    faces: &mut Vec<Vec<u32>>,
    barrier: &HashSet<Edge>,
    is_boundary: &HashSet<Edge>,
    target: Option<TargetTopology>,
    mut on_split: impl FnMut(u32, u32, u32),
) -> AllQuadRepair {
    let mut stats = AllQuadRepair { non_quads_before: faces.iter().filter(|f| f.len() != 4).count(), ..Default::default() };
    stats.duplicates = drop_duplicate_faces(faces);
    stats.fragments = drop_fragments(faces);
    // Per face: its centre (a dart tip) and the corner the tip hangs from.
    // A tip walked by two faces (a non-manifold dangling edge) becomes the
    // centre of the first only: two fans round it would share its spoke.
    let mut centre: Vec<Option<(u32, u32)>> = vec![None; faces.len()];
    let mut tips: HashSet<u32> = HashSet::new();
    for (i, face) in faces.iter_mut().enumerate() {
        while let Some(dart) = remove_dart(face) {
            stats.darts += 1;
            if tips.insert(dart.0) {
                centre[i] = Some(dart);
            }
        }
    }
    place_two_gons(faces, &mut centre, &mut tips, &mut stats);
    (stats.unmanifold_faces, stats.pinches) = cut_out_non_manifold(faces, &mut centre);
    let (holes, tubes, detached) = close_holes(positions, faces, is_boundary, target);
    (stats.holes, stats.tubes) = (holes, tubes);
    stats.fragments += detached;
    centre.resize(faces.len(), None);
    // Odd faces, paired by chords.
    loop {
        let odd: Vec<usize> = (0..faces.len()).filter(|&i| faces[i].len() % 2 == 1).collect();
        let Some(&from) = odd.first() else { break };
        let path = shortest_chord(faces, from, barrier, false)
            .or_else(|| shortest_chord(faces, from, &HashSet::new(), false))
            .or_else(|| shortest_chord(faces, from, &HashSet::new(), true));
        let Some(path) = path else { break };
        for &(a, b) in &path {
            let m = positions.len() as u32;
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            positions.push(std::array::from_fn(|k| 0.5 * (pa[k] + pb[k])));
            stats.added_vertices += 1;
            insert_midpoint(faces, a, b, m);
            on_split(a, b, m);
        }
        stats.chords += 1;
    }
    // Even faces to quads. A diagonal must not duplicate an existing edge.
    let mut edges: HashSet<Edge> = HashSet::new();
    for f in faces.iter() {
        for k in 0..f.len() {
            edges.insert(key(f[k], f[(k + 1) % f.len()]));
        }
    }
    let mut out = Vec::with_capacity(faces.len() + 8);
    for (face, centre) in faces.drain(..).zip(centre) {
        match centre {
            Some((tip, base)) if face.len() % 2 == 0 && face.len() >= 4 => fan(&face, tip, base, &mut out),
            _ => stats.added_vertices += split_even(positions, face, &mut edges, &mut out),
        }
    }
    *faces = out;
    stats.dissolved = dissolve_valence_two(faces);
    stats.non_quads_after = faces.iter().filter(|f| f.len() != 4).count();
    stats
}

/// A dart walked as a face of its own, `[base, tip]`: the tip goes to the
/// centre of a non-quad face around its base (recorded in `centre`); a
/// 2-gon that is debris is dropped (counted as a fragment).
fn place_two_gons(faces: &mut Vec<Vec<u32>>, centre: &mut Vec<Option<(u32, u32)>>, tips: &mut HashSet<u32>, stats: &mut AllQuadRepair) {
    let mut dropped = vec![false; faces.len()];
    for i in 0..faces.len() {
        if faces[i].len() != 2 {
            continue;
        }
        // Two 2-gons on the same pair (one dangling edge walked once each
        // way): debris, as a duplicated face; dropping both changes no edge.
        let same_pair = |f: &Vec<u32>| f.len() == 2 && (f[0], f[1]) == (faces[i][1], faces[i][0]) || *f == faces[i];
        if (0..faces.len()).any(|j| j != i && same_pair(&faces[j])) {
            dropped[i] = true;
            stats.fragments += 1;
            continue;
        }
        let uses = |v: u32| faces.iter().filter(|f| f.contains(&v)).count();
        let (tip, base) = if uses(faces[i][1]) == 1 { (faces[i][1], faces[i][0]) } else { (faces[i][0], faces[i][1]) };
        let hosts = |min: usize| (0..faces.len()).find(|&j| j != i && faces[j].len() >= min && centre[j].is_none() && faces[j].contains(&base));
        let host = if uses(tip) == 1 && uses(base) > 1 && !tips.contains(&tip) { hosts(5).or_else(|| hosts(4)) } else { None };
        if let Some(j) = host {
            tips.insert(tip);
            centre[j] = Some((tip, base));
            dropped[i] = true;
            stats.darts += 1;
        } else if matches!((0..faces.len()).filter(|&j| j != i && edge_position(&faces[j], tip, base).is_some()).count(), 0 | 2) {
            // An edge no other face has (both ends free, a tip already
            // centred elsewhere, a dangling path of such 2-gons) or that two
            // faces already share: debris, and dropping it opens no boundary.
            dropped[i] = true;
            stats.fragments += 1;
        }
    }
    drop_marked(faces, &dropped);
    drop_marked(centre, &dropped);
}

/// Step 2 of the module docs: cuts out, until none is left, every face with
/// fewer than three corners or a repeated one, every face on an edge with
/// more than two faces or with two faces running it the same way, and every
/// face around a vertex whose faces form more than one fan. Returns the
/// faces cut out and the vertices of several fans.
fn cut_out_non_manifold(faces: &mut Vec<Vec<u32>>, centre: &mut Vec<Option<(u32, u32)>>) -> (usize, usize) {
    let (mut cut, mut pinches) = (0, 0);
    loop {
        let mut marked: Vec<bool> = faces.iter().map(|f| f.len() < 3 || f.iter().collect::<HashSet<_>>().len() != f.len()).collect();
        let mut directed: HashMap<Edge, Vec<usize>> = HashMap::new();
        for (i, f) in faces.iter().enumerate().filter(|&(i, _)| !marked[i]) {
            for k in 0..f.len() {
                directed.entry((f[k], f[(k + 1) % f.len()])).or_default().push(i);
            }
        }
        for (&(a, b), fs) in &directed {
            let back = directed.get(&(b, a)).map_or(0, Vec::len);
            if fs.len() > 1 || fs.len() + back > 2 {
                fs.iter().for_each(|&i| marked[i] = true);
            }
        }
        // A vertex is manifold when its corners chain into one fan: each
        // corner's next edge is the previous edge of at most one other corner.
        let mut corners: HashMap<u32, Vec<(usize, u32, u32)>> = HashMap::new();
        for (i, f) in faces.iter().enumerate().filter(|&(i, _)| !marked[i]) {
            let n = f.len();
            for k in 0..n {
                corners.entry(f[k]).or_default().push((i, f[(k + n - 1) % n], f[(k + 1) % n]));
            }
        }
        let mut several: Vec<u32> = corners.iter().filter(|(_, c)| fan_count(c) > 1).map(|(&v, _)| v).collect();
        several.sort_unstable();
        pinches += several.len();
        for v in several {
            corners[&v].iter().for_each(|c| marked[c.0] = true);
        }
        let count = marked.iter().filter(|&&m| m).count();
        if count == 0 {
            return (cut, pinches);
        }
        cut += count;
        drop_marked(faces, &marked);
        drop_marked(centre, &marked);
    }
}

/// The number of fans the corners `(face, previous, next)` of one vertex
/// form, on manifold edges: corners joined where one's next corner is the
/// other's previous.
fn fan_count(corners: &[(usize, u32, u32)]) -> usize {
    let mut parent: Vec<u32> = (0..corners.len() as u32).collect();
    let by_previous: HashMap<u32, usize> = corners.iter().enumerate().map(|(k, c)| (c.1, k)).collect();
    for (k, c) in corners.iter().enumerate() {
        if let Some(&j) = by_previous.get(&c.2) {
            union(&mut parent, k as u32, j as u32);
        }
    }
    (0..corners.len() as u32).filter(|&k| find(&mut parent, k) == k).count()
}

/// Drops every face whose corners are those of another face (in either
/// orientation), all copies: walks that went round one grid cell twice.
/// Returns the number of faces dropped.
fn drop_duplicate_faces(faces: &mut Vec<Vec<u32>>) -> usize {
    let corners = |f: &[u32]| {
        let mut c = f.to_vec();
        c.sort_unstable();
        c
    };
    let mut count: HashMap<Vec<u32>, usize> = HashMap::new();
    for f in faces.iter() {
        *count.entry(corners(f)).or_default() += 1;
    }
    let before = faces.len();
    faces.retain(|f| count[&corners(f)] == 1);
    before - faces.len()
}

/// Drops the faces of every connected piece (faces joined through shared
/// vertices) with fewer than [`FRAGMENT_SHARE`] of all faces: shreds of
/// grid cells an extraction left apart from the surface. A larger second
/// piece stays, for validation to report. Returns the number of faces dropped.
fn drop_fragments(faces: &mut Vec<Vec<u32>>) -> usize {
    let mut parent = vertex_pieces(faces);
    let mut size: HashMap<u32, usize> = HashMap::new();
    for f in faces.iter().filter(|f| !f.is_empty()) {
        *size.entry(find(&mut parent, f[0])).or_default() += 1;
    }
    let total = faces.len() as f64;
    let before = faces.len();
    faces.retain(|f| f.is_empty() || size[&find(&mut parent, f[0])] as f64 >= FRAGMENT_SHARE * total);
    before - faces.len()
}

/// Pieces with a smaller share of the faces are fragments ([`drop_fragments`]).
const FRAGMENT_SHARE: f64 = 0.02;

/// Quads joining the boundary loops `long` and `short` (each in the
/// direction of its faces' edges, `long` at least as long): the walk goes
/// forward on one and backward on the other, so that every strip face takes
/// each loop edge reversed; `(long.len() − short.len())/2` of them take two
/// edges of `long` and none of `short`, spread evenly, and when the
/// difference is odd the first face is a triangle taking one edge of `long`
/// only (an odd face for the chords to pair). The short loop's start is the
/// one with the shortest rungs. Both loops must be rings of at least three
/// vertices.
fn quad_strip(positions: &[[f64; 3]], long: &[u32], short: &[u32]) -> Vec<Vec<u32>> {
    let (m, n) = (long.len(), short.len());
    debug_assert!(n >= 3 && m >= n, "quad_strip needs two rings, got {m} and {n} vertices");
    let triangle = (m - n) % 2;
    let extra = (m - n) / 2;
    let steps = n + extra + triangle;
    let double = |t: usize| t >= triangle && (t - triangle + 1) * extra / (n + extra) > (t - triangle) * extra / (n + extra);
    let distance = |a: u32, b: u32| {
        let (p, q) = (positions[a as usize], positions[b as usize]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    // The strip starting at `short[start]`, and the length of its rungs.
    let walk = |start: usize| {
        let mut strip = Vec::with_capacity(steps);
        let mut rungs = 0.0;
        let (mut i, mut j) = (0usize, start + n);
        for t in 0..steps {
            let p = |d: usize| long[(i + d) % m];
            let q = |d: usize| short[(j - d) % n];
            rungs += distance(p(0), q(0));
            if t < triangle {
                strip.push(vec![p(1), p(0), q(0)]);
                i += 1;
            } else if double(t) {
                strip.push(vec![p(2), p(1), p(0), q(0)]);
                i += 2;
            } else {
                strip.push(vec![p(1), p(0), q(0), q(1)]);
                i += 1;
                j -= 1;
            }
        }
        (strip, rungs)
    };
    let best = (0..n).min_by(|&a, &b| walk(a).1.total_cmp(&walk(b).1)).unwrap_or(0);
    walk(best).0
}

/// Removes every interior vertex that only two quads share (its corners
/// there are flat, scaled Jacobian ≈ 0): `[v, a, x, b]` and `[v, b, y, a]`
/// become `[a, x, b, y]`, repeatedly, since the merge takes an edge from
/// `a` and from `b`. The removed vertices are left unreferenced.
/// Returns how many were removed.
fn dissolve_valence_two(faces: &mut Vec<Vec<u32>>) -> usize {
    // Dissolving `v` takes one edge from each of `a` and `b`, which may leave
    // one of them with valence 2 in turn: repeat until a pass finds none.
    let mut removed = 0;
    loop {
        let pass = dissolve_valence_two_once(faces);
        if pass == 0 {
            return removed;
        }
        removed += pass;
    }
}

/// One pass of [`dissolve_valence_two`] over the vertices of valence 2 now.
fn dissolve_valence_two_once(faces: &mut Vec<Vec<u32>>) -> usize {
    let mut faces_of: HashMap<u32, Vec<usize>> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for &v in f {
            faces_of.entry(v).or_default().push(i);
        }
    }
    let mut candidates: Vec<u32> = faces_of.iter().filter(|(_, fs)| fs.len() == 2).map(|(&v, _)| v).collect();
    candidates.sort_unstable();
    let mut dropped = vec![false; faces.len()];
    let mut removed = 0;
    for v in candidates {
        let fs = &faces_of[&v];
        let (i, j) = (fs[0], fs[1]);
        if dropped[i] || dropped[j] || faces[i].len() != 4 || faces[j].len() != 4 {
            continue;
        }
        let rotate_to = |f: &[u32]| {
            let k = f.iter().position(|&w| w == v).expect("v is a corner");
            [f[k], f[(k + 1) % 4], f[(k + 2) % 4], f[(k + 3) % 4]]
        };
        let ([_, a, x, b], [_, b2, y, a2]) = (rotate_to(&faces[i]), rotate_to(&faces[j]));
        // Interior and manifold at v: the two quads share both edges of v.
        // Also on a feature line a–v–b: there the two quads are triangles
        // with a straight corner at v (scaled Jacobian ≈ 0) whatever is
        // done, and the merged quad keeps the feature as its diagonal a–b,
        // within half a quad of its edges.
        if (a, b) != (a2, b2) || x == y {
            continue;
        }
        faces[i] = vec![a, x, b, y];
        dropped[j] = true;
        removed += 1;
    }
    drop_marked(faces, &dropped);
    removed
}

/// The boundary loops of `faces` (an oriented manifold with boundary), each
/// in the direction of its faces' edges.
fn boundary_loops(faces: &[Vec<u32>]) -> Vec<Vec<u32>> {
    let mut directed: HashSet<Edge> = HashSet::new();
    for f in faces {
        for k in 0..f.len() {
            directed.insert((f[k], f[(k + 1) % f.len()]));
        }
    }
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            next.insert(a, b);
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut loops = Vec::new();
    for start in starts {
        let mut lap = Vec::new();
        let mut v = start;
        while let Some(w) = next.remove(&v) {
            lap.push(v);
            v = w;
        }
        if v == start && !lap.is_empty() {
            loops.push(lap);
        }
    }
    loops
}

/// Step 3 of the module docs: the holes of `faces` (boundary loops fewer
/// than half of whose edges are `is_boundary` edges) kept open, closed by a
/// polygon each or joined in pairs by strips of quads, as [`hole_plan`]
/// decides from `target` (each closed without one). Pieces the cuts separated are joined first (the pairs of
/// holes in different pieces, nearest first, as in Kruskal's spanning
/// tree); a piece that no tube can reach is dropped. Returns the holes
/// closed, the tubes made and the faces dropped.
fn close_holes(
    positions: &[[f64; 3]],
    faces: &mut Vec<Vec<u32>>,
    is_boundary: &HashSet<Edge>,
    target: Option<TargetTopology>,
) -> (usize, usize, usize) {
    let mut dropped = 0;
    let (holes, tubes, mut piece) = loop {
        let along_rim = |lap: &[u32]| (0..lap.len()).filter(|&k| is_boundary.contains(&key(lap[k], lap[(k + 1) % lap.len()]))).count();
        let (mut holes, rims): (Vec<(usize, Vec<u32>)>, Vec<_>) = boundary_loops(faces)
            .into_iter()
            .map(|lap| (along_rim(&lap), lap))
            .partition(|(along, lap)| lap.len() >= 3 && 2 * along <= lap.len());
        let (open, tubes) = target.map_or((0, 0), |t| hole_plan(t, euler_characteristic(faces), rims.len(), holes.len()));
        // The holes most along the input's boundary stay open (the sort is
        // stable: equal ones in the order the loops were found).
        if open > 0 {
            holes.sort_by_key(|(along, lap)| std::cmp::Reverse((*along, lap.len())));
        }
        let holes: Vec<Vec<u32>> = holes.into_iter().skip(open).map(|(_, lap)| lap).collect();
        let mut piece = vertex_pieces(faces);
        let mut sizes: HashMap<u32, usize> = HashMap::new();
        for f in faces.iter() {
            *sizes.entry(find(&mut piece, f[0])).or_default() += 1;
        }
        let with_holes: HashSet<u32> = holes.iter().map(|lap| find(&mut piece, lap[0])).collect();
        let reachable = sizes.len() == 1 || (tubes + 1 >= sizes.len() && with_holes.len() == sizes.len());
        if reachable {
            break (holes, tubes, piece);
        }
        let Some((&smallest, &size)) = sizes.iter().min_by_key(|&(&p, &n)| (n, p)) else {
            break (holes, tubes, piece);
        };
        faces.retain(|f| find(&mut piece, f[0]) != smallest);
        dropped += size;
    };
    let centres: Vec<[f64; 3]> = holes.iter().map(|lap| centroid(positions, lap)).collect();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for i in 0..holes.len() {
        for j in i + 1..holes.len() {
            let d = (0..3).map(|k| (centres[i][k] - centres[j][k]).powi(2)).sum::<f64>();
            pairs.push((d, i, j));
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut joined = vec![false; holes.len()];
    let mut made = Vec::new();
    // First the pairs that join two pieces, then any.
    for across in [true, false] {
        for &(_, i, j) in &pairs {
            if made.len() == tubes || joined[i] || joined[j] {
                continue;
            }
            let (a, b) = (find(&mut piece, holes[i][0]), find(&mut piece, holes[j][0]));
            if across && a == b {
                continue;
            }
            union(&mut piece, a, b);
            (joined[i], joined[j]) = (true, true);
            made.push((i, j));
        }
    }
    for &(i, j) in &made {
        let (long, short) = if holes[i].len() >= holes[j].len() { (&holes[i], &holes[j]) } else { (&holes[j], &holes[i]) };
        faces.extend(quad_strip(positions, long, short));
    }
    let mut closed = 0;
    for (lap, _) in holes.into_iter().zip(joined).filter(|(_, j)| !j) {
        faces.push(lap.into_iter().rev().collect());
        closed += 1;
    }
    (closed, made.len(), dropped)
}

/// How many of `holes` stay open and how many pairs become tubes, so that
/// the surface reaches `target` from Euler characteristic `euler` with
/// `rims` boundary loops that are not holes: closing a hole adds one to χ,
/// a tube nothing, an open hole keeps a boundary loop. As many holes stay
/// open as the target has loops beyond the rims, fewer when χ cannot be
/// reached with them open; `(0, 0)` (close every hole) when no plan
/// reaches χ.
fn hole_plan(target: TargetTopology, euler: i64, rims: usize, holes: usize) -> (usize, usize) {
    let closed = target.euler_characteristic - euler;
    let wanted_open = target.boundary_loops.saturating_sub(rims).min(holes);
    (0..=wanted_open)
        .rev()
        .find_map(|open| {
            let rest = (holes - open) as i64;
            ((0..=rest).contains(&closed) && (rest - closed) % 2 == 0).then(|| (open, ((rest - closed) / 2) as usize))
        })
        .unwrap_or((0, 0))
}

/// The mean position of `vertices`.
fn centroid(positions: &[[f64; 3]], vertices: &[u32]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for &v in vertices {
        (0..3).for_each(|k| c[k] += positions[v as usize][k] / vertices.len() as f64);
    }
    c
}

/// Union–find parents joining the vertices of every face (its pieces).
fn vertex_pieces(faces: &[Vec<u32>]) -> Vec<u32> {
    let vertex_count = faces.iter().flatten().map(|&v| v as usize + 1).max().unwrap_or(0);
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    for f in faces {
        for &v in f.iter().skip(1) {
            union(&mut parent, f[0], v);
        }
    }
    parent
}

/// V − E + F of `faces`, counting the vertices they use.
fn euler_characteristic(faces: &[Vec<u32>]) -> i64 {
    let vertices: HashSet<u32> = faces.iter().flatten().copied().collect();
    let edges: HashSet<Edge> = faces.iter().flat_map(|f| (0..f.len()).map(move |k| key(f[k], f[(k + 1) % f.len()]))).collect();
    vertices.len() as i64 - edges.len() as i64 + faces.len() as i64
}

/// Removes one dart `… a, b, a …` (cyclically) from `face`, returning its tip `b` and base `a`.
fn remove_dart(face: &mut Vec<u32>) -> Option<(u32, u32)> {
    let n = face.len();
    if n < 4 {
        return None;
    }
    let i = (0..n).find(|&i| face[i] == face[(i + 2) % n])?;
    let tip = face[(i + 1) % n];
    // Drop the tip and the second copy of a.
    let a_second = (i + 2) % n;
    let rest: Vec<u32> = (0..n).filter(|&k| k != (i + 1) % n && k != a_second).map(|k| face[k]).collect();
    let base = face[i];
    *face = rest;
    Some((tip, base))
}

/// The edges crossed by the shortest dual path from odd face `from` to
/// another odd face (or, with `to_boundary`, to a boundary edge, the path's
/// last edge), never through a `barrier` edge or a boundary edge.
fn shortest_chord(faces: &[Vec<u32>], from: usize, barrier: &HashSet<Edge>, to_boundary: bool) -> Option<Vec<Edge>> {
    let mut edge_faces: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for k in 0..f.len() {
            edge_faces.entry(key(f[k], f[(k + 1) % f.len()])).or_default().push(i);
        }
    }
    let mut parent: HashMap<usize, (usize, Edge)> = HashMap::new();
    let mut queue = VecDeque::from([from]);
    let mut seen = HashSet::from([from]);
    let path_to = |parent: &HashMap<usize, (usize, Edge)>, mut j: usize, last: Option<Edge>| {
        let mut path: Vec<Edge> = last.into_iter().collect();
        while j != from {
            let (p, e) = parent[&j];
            path.push(e);
            j = p;
        }
        path
    };
    while let Some(i) = queue.pop_front() {
        if i != from && faces[i].len() % 2 == 1 {
            return Some(path_to(&parent, i, None));
        }
        let f = &faces[i];
        for k in 0..f.len() {
            let e = key(f[k], f[(k + 1) % f.len()]);
            if barrier.contains(&e) {
                continue;
            }
            let neighbours = &edge_faces[&e];
            if neighbours.len() == 1 && to_boundary {
                return Some(path_to(&parent, i, Some(e)));
            }
            if neighbours.len() != 2 {
                continue;
            }
            for &j in neighbours {
                if j != i && seen.insert(j) {
                    parent.insert(j, (i, e));
                    queue.push_back(j);
                }
            }
        }
    }
    None
}

/// Removes the entries whose flag in `marked` is set, keeping the order of the rest.
fn drop_marked<T>(faces: &mut Vec<T>, marked: &[bool]) {
    let mut k = 0;
    faces.retain(|_| {
        k += 1;
        !marked[k - 1]
    });
}

/// Where `face` has the edge `a–b` (either direction): the position of its first corner.
fn edge_position(face: &[u32], a: u32, b: u32) -> Option<usize> {
    let n = face.len();
    (0..n).find(|&k| key(face[k], face[(k + 1) % n]) == key(a, b))
}

/// Puts `m` between `a` and `b` in every face that has the edge `a–b`.
fn insert_midpoint(faces: &mut [Vec<u32>], a: u32, b: u32, m: u32) {
    for f in faces.iter_mut() {
        if let Some(k) = edge_position(f, a, b) {
            f.insert(k + 1, m);
        }
    }
}

/// The quads `(c, p_{2i}, p_{2i+1}, p_{2i+2})` of an even face around its
/// centre `c`, counted from `base` (so that the edge `c–base` is one of them).
fn fan(face: &[u32], c: u32, base: u32, out: &mut Vec<Vec<u32>>) {
    let n = face.len();
    let start = face.iter().position(|&v| v == base).unwrap_or(0);
    for i in (0..n).step_by(2) {
        out.push(vec![c, face[(start + i) % n], face[(start + i + 1) % n], face[(start + i + 2) % n]]);
    }
}

/// Splits an even face into quads by diagonals `p_i – p_{i+3}`, each time
/// cutting off the quad whose worst corner is best; what no diagonal can
/// split (each one already an edge) is fanned around a new vertex at its
/// centroid. Odd and tiny faces are kept. Returns the vertices added.
fn split_even(positions: &mut Vec<[f64; 3]>, mut face: Vec<u32>, edges: &mut HashSet<Edge>, out: &mut Vec<Vec<u32>>) -> usize {
    while face.len() > 4 && face.len() % 2 == 0 {
        let n = face.len();
        let q = |s: usize| [face[s], face[(s + 1) % n], face[(s + 2) % n], face[(s + 3) % n]];
        let Some(best) = (0..n)
            .filter(|&i| face[i] != face[(i + 3) % n] && !edges.contains(&key(face[i], face[(i + 3) % n])))
            .max_by(|&i, &j| quad_quality(positions, q(i)).total_cmp(&quad_quality(positions, q(j))))
        else {
            let c = positions.len() as u32;
            positions.push(centroid(positions, &face));
            fan(&face, c, face[0], out);
            return 1;
        };
        edges.insert(key(face[best], face[(best + 3) % n]));
        out.push((0..4).map(|k| face[(best + k) % n]).collect());
        // Keep p_best and p_best+3, drop the two corners in between.
        let drop = [(best + 1) % n, (best + 2) % n];
        face = (0..n).filter(|k| !drop.contains(k)).map(|k| face[k]).collect();
    }
    out.push(face);
    0
}

/// The scaled Jacobian of the quad `q` (the quality report's measure).
fn quad_quality(positions: &[[f64; 3]], q: [u32; 4]) -> f64 {
    super::scaled_jacobian(&q.map(|v| crate::mesh::Vec3::from(positions[v as usize])))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quad::poly_topology;

    /// The edges with one face: the input boundary the repair must keep.
    fn boundary_edges(faces: &[Vec<u32>]) -> HashSet<Edge> {
        let mut count: HashMap<Edge, usize> = HashMap::new();
        for f in faces {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                if a != b {
                    *count.entry(key(a, b)).or_default() += 1;
                }
            }
        }
        count.into_iter().filter(|&(_, c)| c == 1).map(|(e, _)| e).collect()
    }

    /// A planar grid of `k × k` unit cells: its `(k+1)²` vertices and its
    /// quads, cell `(x, y)` at index `y·k + x`.
    fn grid(k: u32) -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
        let v = |x: u32, y: u32| y * (k + 1) + x;
        let positions = (0..(k + 1) * (k + 1)).map(|i| [(i % (k + 1)) as f64, (i / (k + 1)) as f64, 0.0]).collect();
        let faces = (0..k * k).map(|c| (c % k, c / k)).map(|(x, y)| vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]).collect();
        (positions, faces)
    }

    #[test]
    fn a_fan_of_two_gons_is_no_pinch_to_open() {
        // The shape an extraction of kitten.off left (1226 quads): vertex 0
        // inside two quads that close a fan around it, and a dangling edge
        // 0–5 walked as two 2-gons, a second "fan" with an empty rim.
        let positions = vec![[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut faces = vec![vec![1, 2, 0, 3], vec![0, 2, 4, 3], vec![0, 5], vec![0, 5]];
        // The whole repair drops the twin 2-gons and dissolves the valence-2 vertex.
        let mut positions = positions;
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), None, |_, _, _| {});
        assert!(faces.iter().all(|f| f.len() >= 3), "{faces:?}");
        assert_eq!(stats.pinches, 0);
    }

    /// Vertex `(x, y)` of `grid(3)`.
    fn at(x: u32, y: u32) -> u32 {
        y * 4 + x
    }

    /// The quads of `grid(3)` without its centre cell.
    fn grid3_without_centre() -> Vec<Vec<u32>> {
        let (_, mut faces) = grid(3);
        faces.remove(4);
        faces
    }

    /// Two quads folded flat around an interior vertex of valence 2 (inside
    /// a grid) become one quad, and the vertex is no longer used.
    #[test]
    fn a_valence_two_vertex_is_dissolved() {
        let v = at;
        let mut faces = grid3_without_centre();
        // The centre cell split through an extra vertex 16 joined to two opposite corners.
        faces.push(vec![16, v(1, 1), v(2, 1), v(2, 2)]);
        faces.push(vec![16, v(2, 2), v(1, 2), v(1, 1)]);
        assert_eq!(dissolve_valence_two(&mut faces), 1);
        assert_is_the_grid_without(&faces, &[16]);
    }

    /// `faces` are the nine quads of the 3 × 3 grid again: none uses the
    /// dissolved vertices `gone` (numbered after the grid's 16), and they
    /// form an oriented disk.
    fn assert_is_the_grid_without(faces: &[Vec<u32>], gone: &[u32]) {
        assert_eq!(faces.len(), 9);
        assert!(faces.iter().all(|f| f.len() == 4 && !gone.iter().any(|v| f.contains(v))));
        let t = poly_topology(16 + gone.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.euler_characteristic, t.boundary_loops), (1, 1));
    }

    /// Nested doublets: vertex 17 splits one of the two quads around 16.
    /// Dissolving 17 leaves 16 with valence 2, and it goes too.
    #[test]
    fn dissolving_repeats_until_no_valence_two_vertex_is_left() {
        let v = at;
        let mut faces = grid3_without_centre();
        faces.push(vec![16, v(2, 2), v(1, 2), v(1, 1)]);
        faces.push(vec![17, 16, v(1, 1), v(2, 1)]);
        faces.push(vec![17, v(2, 1), v(2, 2), 16]);
        assert_eq!(dissolve_valence_two(&mut faces), 2);
        assert_is_the_grid_without(&faces, &[16, 17]);
    }

    /// A closed cube missing one face: the hole is closed by a quad.
    #[test]
    fn a_hole_is_closed() {
        let mut positions: Vec<[f64; 3]> = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64]).collect();
        let mut faces: Vec<Vec<u32>> =
            vec![vec![0, 2, 3, 1], vec![4, 5, 7, 6], vec![0, 1, 5, 4], vec![2, 6, 7, 3], vec![0, 4, 6, 2]];
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), None, |_, _, _| {});
        assert_eq!(stats.holes, 1);
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.boundary_loops, t.euler_characteristic), (0, 2));
    }

    /// An input disk with one small hole (χ = 0, two boundary loops) whose
    /// grid crossed the hole: of the extraction's two holes (cells 33 and
    /// 66 missing), the one with an edge along the input's small hole stays
    /// open and the other is closed, so the result has both input loops.
    /// Closing both would give a disk (χ = 1); without the input's loop
    /// count no plan reaches χ = 0 with holes closed or joined.
    #[test]
    fn a_hole_along_an_input_loop_the_grid_crossed_stays_open() {
        let (mut positions, mut faces) = grid(10);
        let mut rim = boundary_edges(&faces);
        let cell = |c: usize, faces: &[Vec<u32>]| faces[c].clone();
        let (kept, closed) = (cell(33, &faces), cell(66, &faces));
        faces.retain(|f| *f != kept && *f != closed);
        rim.insert(key(kept[0], kept[1]));
        let target = TargetTopology { euler_characteristic: 0, boundary_loops: 2 };
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, Some(target), |_, _, _| {});
        assert_eq!((stats.holes, stats.tubes), (1, 0));
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold(), "{t:?}");
        assert_eq!((t.euler_characteristic, t.boundary_loops, t.genus), (0, 2, 0));
        let has = |q: &[u32]| faces.iter().any(|f| f.len() == 4 && (0..4).any(|r| (0..4).all(|k| f[(k + r) % 4] == q[k])));
        assert!(!has(&kept) && has(&closed), "the hole along the input's loop is the one left open");
    }

    /// A 3×3 grid of unit quads in the plane with the centre quad split into
    /// two triangles: the repair must leave only quads, still a disk.
    #[test]
    fn two_triangles_become_quads() {
        let (mut positions, mut faces) = grid(3);
        let v = at;
        faces.remove(4);
        faces.push(vec![v(1, 1), v(2, 1), v(2, 2)]);
        faces.push(vec![v(1, 1), v(2, 2), v(1, 2)]);
        let before = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        let rim = boundary_edges(&faces);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, None, |_, _, _| {});
        assert_eq!(stats.non_quads_before, 2);
        assert_eq!(stats.non_quads_after, 0, "{faces:?}");
        assert!(faces.iter().all(|f| f.len() == 4));
        let after = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(after.is_oriented_manifold());
        assert_eq!(after.euler_characteristic, before.euler_characteristic);
        assert_eq!(after.boundary_loops, before.boundary_loops);
    }

    /// A hexagon with a dart to its centre becomes three quads around it.
    #[test]
    fn a_dart_becomes_the_centre_of_its_face() {
        let mut positions: Vec<[f64; 3]> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        positions.push([0.0, 0.0, 0.0]);
        let mut faces = vec![vec![0, 6, 0, 1, 2, 3, 4, 5]];
        let rim = boundary_edges(&faces);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, None, |_, _, _| {});
        assert_eq!(stats.darts, 1);
        assert_eq!(faces.len(), 3);
        assert!(faces.iter().all(|f| f.len() == 4 && f.contains(&6)));
    }

    /// Two closed boxes touching at one corner: the pinch opens into a tube
    /// of quads, and the two boxes become one sphere.
    #[test]
    fn a_pinch_opens_into_a_tube() {
        // Box A with corners (0|1)³, box B shifted by (1,1,1): A's corner 7 =
        // (1,1,1) is B's corner (0,0,0).
        let mut positions: Vec<[f64; 3]> = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64]).collect();
        positions.extend((1..8).map(|i| [1.0 + (i & 1) as f64, 1.0 + ((i >> 1) & 1) as f64, 1.0 + (i >> 2) as f64]));
        let box_faces = |c: [u32; 8]| {
            [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]].map(|f| f.map(|k| c[k]).to_vec())
        };
        let mut faces: Vec<Vec<u32>> = box_faces([0, 1, 2, 3, 4, 5, 6, 7]).into();
        faces.extend(box_faces([7, 8, 9, 10, 11, 12, 13, 14]));
        let before = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert_eq!((before.non_manifold_vertices, before.euler_characteristic), (1, 3));
        // The input was one sphere (χ = 2): the pinch's faces are cut out and
        // the two rims joined by a tube, not closed into two spheres.
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), Some(TargetTopology { euler_characteristic: 2, boundary_loops: 0 }), |_, _, _| {});
        assert_eq!((stats.pinches, stats.tubes, stats.holes), (1, 1, 0));
        assert!(faces.iter().all(|f| f.len() == 4));
        let after = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(after.is_oriented_manifold(), "{after:?}");
        assert_eq!((after.euler_characteristic, after.components, after.boundary_loops), (2, 1, 0));
    }

    /// A 10×10 grid with one cell listed twice and a lone quad far away:
    /// both copies and the lone quad are dropped, the cell's hole is closed.
    #[test]
    fn duplicates_and_fragments_are_dropped() {
        let (mut positions, mut faces) = grid(10);
        let rim = boundary_edges(&faces);
        faces.push(faces[55].clone());
        positions.extend([[20.0, 0.0, 0.0], [21.0, 0.0, 0.0], [21.0, 1.0, 0.0], [20.0, 1.0, 0.0]]);
        faces.push(vec![121, 122, 123, 124]);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, None, |_, _, _| {});
        assert_eq!((stats.duplicates, stats.fragments, stats.holes), (2, 1, 1));
        assert_eq!(faces.len(), 100);
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.components, t.boundary_loops, t.euler_characteristic), (1, 1, 1));
    }

    /// A 2-gon on the edge two quads already share is dropped: the edge is
    /// manifold without it.
    #[test]
    fn a_two_gon_on_a_shared_edge_is_dropped() {
        let (mut positions, mut faces) = grid(2);
        faces.truncate(2);
        let rim = boundary_edges(&faces);
        faces.push(vec![1, 4]);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, None, |_, _, _| {});
        assert_eq!((stats.fragments, stats.non_quads_after), (1, 0));
        assert_eq!(faces.len(), 2);
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.boundary_loops, t.euler_characteristic), (1, 1));
    }

    /// A torus of `k × k` quads (major radius 3, minor 1), cell `(i, j)` at
    /// index `j·k + i`.
    fn torus(k: u32) -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
        let v = |i: u32, j: u32| (j % k) * k + i % k;
        let tau = std::f64::consts::TAU;
        let positions = (0..k * k)
            .map(|n| {
                let (a, b) = (tau * (n % k) as f64 / k as f64, tau * (n / k) as f64 / k as f64);
                [(3.0 + b.cos()) * a.cos(), (3.0 + b.cos()) * a.sin(), b.sin()]
            })
            .collect();
        let faces = (0..k * k).map(|c| (c % k, c / k)).map(|(i, j)| vec![v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)]).collect();
        (positions, faces)
    }

    /// [`torus`] of 8 × 8 cells without the ring of cells `(2, j)`, every `j`:
    /// two holes around the tube.
    fn torus_without_a_ring() -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
        let (positions, mut faces) = torus(8);
        faces.retain(|f| !(0..8).any(|j| *f == vec![j * 8 + 2, j * 8 + 3, ((j + 1) % 8) * 8 + 3, ((j + 1) % 8) * 8 + 2]));
        assert_eq!(faces.len(), 56);
        (positions, faces)
    }

    /// All quads, an oriented manifold, one closed component of genus 1.
    fn assert_closed_quad_torus(positions: &[[f64; 3]], faces: &[Vec<u32>]) {
        assert!(faces.iter().all(|f| f.len() == 4), "{faces:?}");
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold(), "{t:?}");
        assert_eq!((t.genus, t.components, t.boundary_loops), (1, 1, 0));
    }

    /// A torus whose grid lost a ring of cells across the tube (the face
    /// walks an extraction drops where its map folds) has two holes. Closing
    /// each by a polygon would make it a sphere; knowing the input's χ = 0,
    /// the repair joins them by a tube and keeps the genus.
    #[test]
    fn two_holes_of_a_torus_are_joined_by_a_tube() {
        let (mut positions, mut faces) = torus_without_a_ring();
        let capped = {
            let (mut positions, mut faces) = (positions.clone(), faces.clone());
            make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), None, |_, _, _| {});
            poly_topology(positions.len(), faces.iter().map(|f| &f[..]))
        };
        assert_eq!(capped.genus, 0, "without a target both holes are capped");
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), Some(TargetTopology { euler_characteristic: 0, boundary_loops: 0 }), |_, _, _| {});
        assert_eq!((stats.tubes, stats.holes), (1, 0));
        assert_closed_quad_torus(&positions, &faces);
    }

    /// Two holes of different odd and even lengths: the strip between them
    /// starts with a triangle, which the chords then make even, and the
    /// result is all quads with the target genus.
    #[test]
    fn a_tube_between_loops_of_odd_difference_ends_all_quads() {
        let (mut positions, mut faces) = torus_without_a_ring();
        // One rim edge of the cut gets a midpoint in its face: that rim has 9 vertices.
        let (a, b) = (3, 11);
        let m = positions.len() as u32;
        positions.push([0.0, 0.0, 0.0]);
        for f in &mut faces {
            if let Some(k) = edge_position(f, a, b) {
                f.insert(k + 1, m);
            }
        }
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), Some(TargetTopology { euler_characteristic: 0, boundary_loops: 0 }), |_, _, _| {});
        assert_eq!(stats.tubes, 1);
        assert_closed_quad_torus(&positions, &faces);
    }

    /// A hexagon whose three diagonals are edges already (of faces
    /// elsewhere) cannot be cut by one: it is fanned around a new centre
    /// vertex into three quads instead of being left as a hexagon.
    #[test]
    fn an_even_face_no_diagonal_splits_gets_a_centre() {
        let mut positions: Vec<[f64; 3]> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                [a.cos(), a.sin(), 0.0]
            })
            .collect();
        let mut edges: HashSet<Edge> = [key(0, 3), key(1, 4), key(2, 5)].into_iter().collect();
        let mut out = Vec::new();
        assert_eq!(split_even(&mut positions, vec![0, 1, 2, 3, 4, 5], &mut edges, &mut out), 1);
        assert_eq!(out.len(), 3);
        assert!(out.iter().all(|f| f.len() == 4 && f[0] == 6), "{out:?}");
        assert_eq!(positions[6].map(|c| (c * 1e9).round()), [0.0, 0.0, 0.0]);
    }

    /// Faces around a vertex where two open fans touch (two holes sharing a
    /// corner, a bowtie) are cut out, so that the hole closing sees simple
    /// loops; the result is a manifold disk of quads.
    #[test]
    fn a_bowtie_vertex_is_cut_out_and_closed() {
        let (mut positions, mut faces) = grid(4);
        let v = |x: u32, y: u32| y * 5 + x;
        // Cells (1, 1) and (2, 2) missing: they touch at vertex (2, 2).
        faces.retain(|f| f[0] != v(1, 1) && f[0] != v(2, 2));
        let rim = boundary_edges(&grid(4).1);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, Some(TargetTopology { euler_characteristic: 1, boundary_loops: 1 }), |_, _, _| {});
        assert_eq!(stats.pinches, 1);
        assert!(faces.iter().all(|f| f.len() == 4), "{faces:?}");
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold(), "{t:?}");
        assert_eq!((t.euler_characteristic, t.components, t.boundary_loops), (1, 1, 1));
    }
}
