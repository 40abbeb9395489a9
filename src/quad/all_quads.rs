//! Turning the few non-quad faces of an extraction into quads by local
//! surgery, so that a map with small residual defects still yields an
//! all-quad mesh (cf. the quad-dominant → pure-quad step of Jakob, Tarini,
//! Panozzo, Sorkine-Hornung 2015, "Instant field-aligned meshes", §6 — done
//! here only where a defect is, not over the whole mesh).
//!
//! 1. **Darts.** A face that runs `… a, b, a …` has a dangling edge to a
//!    vertex `b` of valence 1 — a cone whose other separatrices the
//!    extraction lost. `b` is taken out of the boundary and becomes the
//!    centre of the face: the quads `(b, p₀, p₁, p₂), (b, p₂, p₃, p₄), …`.
//! 2. **Odd faces** come in pairs (Σ degrees = 2E). Two of them are joined
//!    by the shortest path of faces between them (not crossing feature or
//!    boundary edges where possible); every edge the path crosses gets a
//!    midpoint, which adds one corner to each of the two odd faces and two
//!    to every face in between: all of them become even.
//! 3. **Even faces** with more than four corners are split by the diagonal
//!    between opposite corners (`p_i`, `p_{i+3}`) that cuts off the best quad,
//!    until only quads remain; a face with a designated centre is fanned
//!    around it instead.
//!
//! 4. **Valence-2 vertices** inside the surface (two quads folded flat
//!    around them) are dissolved, their two quads merged into one.
//!
//! Every operation keeps the mesh manifold, its orientation, its genus and
//! its boundary; dissolved vertices are left unreferenced for the caller to drop.

use std::collections::{HashMap, HashSet, VecDeque};

/// What [`make_all_quads`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AllQuadRepair {
    /// Non-quad faces before.
    pub non_quads_before: usize,
    /// Darts (dangling edges) folded into their face as its centre.
    pub darts: usize,
    /// Holes closed by a polygon before the conversion.
    pub holes: usize,
    /// Pairs of odd faces joined by a chord of midpoints.
    pub chords: usize,
    /// Vertices added (midpoints).
    pub added_vertices: usize,
    /// Interior vertices of valence 2 removed (their two quads merged).
    pub dissolved: usize,
    /// Non-quad faces left (0 unless a face had fewer than three distinct corners).
    pub non_quads_after: usize,
}

type Edge = (u32, u32);

fn key(a: u32, b: u32) -> Edge {
    (a.min(b), a.max(b))
}

/// Converts every face of `faces` to quads (see the module docs), adding
/// vertices to `positions`. `barrier` holds edges a chord should not cross
/// (features, as unordered vertex pairs); `on_split(a, b, m)` is told about
/// every edge `a–b` that gets the midpoint `m`. Boundary loops of `faces`
/// that do not run mostly along `is_boundary` edges (the input's boundary)
/// are holes the extraction left (face walks it had to drop): each is first
/// closed by one polygon.
pub fn make_all_quads(
    positions: &mut Vec<[f64; 3]>,
    faces: &mut Vec<Vec<u32>>,
    barrier: &HashSet<Edge>,
    is_boundary: &HashSet<Edge>,
    mut on_split: impl FnMut(u32, u32, u32),
) -> AllQuadRepair {
    let mut stats = AllQuadRepair { non_quads_before: faces.iter().filter(|f| f.len() != 4).count(), ..Default::default() };
    stats.holes = fill_holes(faces, is_boundary);
    if stats.non_quads_before == 0 && stats.holes == 0 {
        stats.dissolved = dissolve_valence_two(faces, barrier);
        return stats;
    }
    // Per face: its centre (a dart tip) and the corner the tip hangs from.
    let mut centre: HashMap<usize, (u32, u32)> = HashMap::new();
    for (i, face) in faces.iter_mut().enumerate() {
        while let Some(dart) = remove_dart(face) {
            stats.darts += 1;
            centre.insert(i, dart);
        }
    }
    // A dart walked as a face of its own, `[base, tip]`: the tip goes to the
    // centre of a non-quad face around its base.
    let mut dropped = vec![false; faces.len()];
    for i in 0..faces.len() {
        if faces[i].len() != 2 {
            continue;
        }
        let uses = |v: u32| faces.iter().filter(|f| f.contains(&v)).count();
        let (tip, base) = if uses(faces[i][1]) == 1 { (faces[i][1], faces[i][0]) } else { (faces[i][0], faces[i][1]) };
        if uses(tip) != 1 {
            continue;
        }
        let hosts = |min: usize| (0..faces.len()).find(|&j| j != i && faces[j].len() >= min && !centre.contains_key(&j) && faces[j].contains(&base));
        let host = hosts(5).or_else(|| hosts(4));
        if let Some(j) = host {
            centre.insert(j, (tip, base));
            dropped[i] = true;
            stats.darts += 1;
        }
    }
    let mut index = 0;
    faces.retain(|_| {
        index += 1;
        !dropped[index - 1]
    });
    let centre: HashMap<usize, (u32, u32)> = {
        let mut new_index = vec![usize::MAX; dropped.len()];
        let mut k = 0;
        for (i, &d) in dropped.iter().enumerate() {
            if !d {
                new_index[i] = k;
                k += 1;
            }
        }
        centre.into_iter().map(|(i, c)| (new_index[i], c)).collect()
    };
    // Odd faces, paired by chords.
    loop {
        let odd: Vec<usize> = (0..faces.len()).filter(|&i| faces[i].len() % 2 == 1).collect();
        let Some(&from) = odd.first() else { break };
        let path = shortest_chord(faces, from, barrier).or_else(|| shortest_chord(faces, from, &HashSet::new()));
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
    for (i, face) in faces.drain(..).enumerate() {
        match centre.get(&i) {
            Some(&(tip, base)) if face.len() % 2 == 0 && face.len() >= 4 => fan(&face, tip, base, &mut out),
            _ => split_even(positions, face, &mut edges, &mut out),
        }
    }
    *faces = out;
    stats.dissolved = dissolve_valence_two(faces, barrier);
    stats.non_quads_after = faces.iter().filter(|f| f.len() != 4).count();
    stats
}

/// Removes every interior vertex that only two quads share (its corners
/// there are flat, scaled Jacobian ≈ 0): `[v, a, x, b]` and `[v, b, y, a]`
/// become `[a, x, b, y]`. Vertices on a `barrier` edge stay (a feature
/// would lose its edges). The removed vertices are left unreferenced.
/// Returns how many were removed.
fn dissolve_valence_two(faces: &mut Vec<Vec<u32>>, barrier: &HashSet<Edge>) -> usize {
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
        if (a, b) != (a2, b2) || x == y || barrier.contains(&key(v, a)) || barrier.contains(&key(v, b)) {
            continue;
        }
        faces[i] = vec![a, x, b, y];
        dropped[j] = true;
        removed += 1;
    }
    let mut k = 0;
    faces.retain(|_| {
        k += 1;
        !dropped[k - 1]
    });
    removed
}

/// Closes every boundary loop that is not mostly along `is_boundary` edges
/// with one polygon (the loop reversed, so orientations agree). A loop
/// through a vertex twice (a pinch) is split there into simple loops, each
/// closed on its own, which also makes the pinch vertex manifold again.
/// Returns the number of polygons added.
fn fill_holes(faces: &mut Vec<Vec<u32>>, is_boundary: &HashSet<Edge>) -> usize {
    let mut directed: HashSet<Edge> = HashSet::new();
    for f in faces.iter() {
        for k in 0..f.len() {
            directed.insert((f[k], f[(k + 1) % f.len()]));
        }
    }
    let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            next.entry(a).or_default().push(b);
        }
    }
    for successors in next.values_mut() {
        successors.sort_unstable();
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut added = 0;
    for start in starts {
        // Walk unused boundary edges; whenever the walk revisits a vertex,
        // the part since its first visit is a simple loop.
        let mut walk: Vec<u32> = vec![start];
        loop {
            let v = *walk.last().expect("walk is never empty");
            let Some(w) = next.get_mut(&v).and_then(Vec::pop) else { break };
            match walk.iter().position(|&x| x == w) {
                Some(i) => {
                    let lap: Vec<u32> = walk.drain(i + 1..).collect();
                    let mut lap = [vec![w], lap].concat();
                    if close_hole(&mut lap, is_boundary) {
                        faces.push(lap);
                        added += 1;
                    }
                }
                None => walk.push(w),
            }
        }
    }
    added
}

/// Whether the boundary loop `lap` is a hole (fewer than half of its edges
/// along the input's boundary, at least three corners); if so, reverses it
/// into the polygon that closes it.
fn close_hole(lap: &mut Vec<u32>, is_boundary: &HashSet<Edge>) -> bool {
    if lap.len() < 3 {
        return false;
    }
    let along = (0..lap.len()).filter(|&k| is_boundary.contains(&key(lap[k], lap[(k + 1) % lap.len()]))).count();
    if 2 * along > lap.len() {
        return false;
    }
    lap.reverse();
    true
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
/// another odd face, never through a `barrier` edge or a boundary edge.
fn shortest_chord(faces: &[Vec<u32>], from: usize, barrier: &HashSet<Edge>) -> Option<Vec<Edge>> {
    let mut edge_faces: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (i, f) in faces.iter().enumerate() {
        for k in 0..f.len() {
            edge_faces.entry(key(f[k], f[(k + 1) % f.len()])).or_default().push(i);
        }
    }
    let mut parent: HashMap<usize, (usize, Edge)> = HashMap::new();
    let mut queue = VecDeque::from([from]);
    let mut seen = HashSet::from([from]);
    while let Some(i) = queue.pop_front() {
        if i != from && faces[i].len() % 2 == 1 {
            let mut path = Vec::new();
            let mut j = i;
            while j != from {
                let (p, e) = parent[&j];
                path.push(e);
                j = p;
            }
            return Some(path);
        }
        let f = &faces[i];
        for k in 0..f.len() {
            let e = key(f[k], f[(k + 1) % f.len()]);
            if barrier.contains(&e) {
                continue;
            }
            let neighbours = &edge_faces[&e];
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

/// Puts `m` between `a` and `b` in every face that has the edge `a–b`.
fn insert_midpoint(faces: &mut [Vec<u32>], a: u32, b: u32, m: u32) {
    for f in faces.iter_mut() {
        let n = f.len();
        if let Some(k) = (0..n).find(|&k| key(f[k], f[(k + 1) % n]) == key(a, b)) {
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
/// cutting off the quad whose worst corner is best; odd or tiny faces are kept.
fn split_even(positions: &[[f64; 3]], mut face: Vec<u32>, edges: &mut HashSet<Edge>, out: &mut Vec<Vec<u32>>) {
    while face.len() > 4 && face.len() % 2 == 0 {
        let n = face.len();
        let q = |s: usize| [face[s], face[(s + 1) % n], face[(s + 2) % n], face[(s + 3) % n]];
        let Some(best) = (0..n)
            .filter(|&i| face[i] != face[(i + 3) % n] && !edges.contains(&key(face[i], face[(i + 3) % n])))
            .max_by(|&i, &j| quad_quality(positions, q(i)).total_cmp(&quad_quality(positions, q(j))))
        else {
            break;
        };
        edges.insert(key(face[best], face[(best + 3) % n]));
        out.push((0..4).map(|k| face[(best + k) % n]).collect());
        // Keep p_best and p_best+3, drop the two corners in between.
        let drop = [(best + 1) % n, (best + 2) % n];
        face = (0..n).filter(|k| !drop.contains(k)).map(|k| face[k]).collect();
    }
    out.push(face);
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

    /// Two quads folded flat around an interior vertex of valence 2 (inside
    /// a grid) become one quad, and the vertex is no longer used.
    #[test]
    fn a_valence_two_vertex_is_dissolved() {
        let v = |x: u32, y: u32| y * 4 + x;
        let mut faces: Vec<Vec<u32>> = Vec::new();
        for y in 0..3 {
            for x in 0..3 {
                if (x, y) != (1, 1) {
                    faces.push(vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]);
                }
            }
        }
        // The centre cell split through an extra vertex 16 joined to two opposite corners.
        faces.push(vec![16, v(1, 1), v(2, 1), v(2, 2)]);
        faces.push(vec![16, v(2, 2), v(1, 2), v(1, 1)]);
        assert_eq!(dissolve_valence_two(&mut faces, &HashSet::new()), 1);
        assert_eq!(faces.len(), 9);
        assert!(faces.iter().all(|f| f.len() == 4 && !f.contains(&16)));
        let t = poly_topology(17, faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.euler_characteristic, t.boundary_loops), (1, 1));
    }

    /// A closed cube missing one face: the hole is closed by a quad.
    #[test]
    fn a_hole_is_closed() {
        let mut positions: Vec<[f64; 3]> = (0..8).map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64]).collect();
        let mut faces: Vec<Vec<u32>> =
            vec![vec![0, 2, 3, 1], vec![4, 5, 7, 6], vec![0, 1, 5, 4], vec![2, 6, 7, 3], vec![0, 4, 6, 2]];
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &HashSet::new(), |_, _, _| {});
        assert_eq!(stats.holes, 1);
        let t = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.boundary_loops, t.euler_characteristic), (0, 2));
    }

    /// A 3×3 grid of unit quads in the plane with the centre quad split into
    /// two triangles: the repair must leave only quads, still a disk.
    #[test]
    fn two_triangles_become_quads() {
        let mut positions: Vec<[f64; 3]> = (0..16).map(|i| [(i % 4) as f64, (i / 4) as f64, 0.0]).collect();
        let v = |x: u32, y: u32| y * 4 + x;
        let mut faces: Vec<Vec<u32>> = Vec::new();
        for y in 0..3 {
            for x in 0..3 {
                if (x, y) == (1, 1) {
                    faces.push(vec![v(1, 1), v(2, 1), v(2, 2)]);
                    faces.push(vec![v(1, 1), v(2, 2), v(1, 2)]);
                } else {
                    faces.push(vec![v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]);
                }
            }
        }
        let before = poly_topology(positions.len(), faces.iter().map(|f| &f[..]));
        let rim = boundary_edges(&faces);
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, |_, _, _| {});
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
        let stats = make_all_quads(&mut positions, &mut faces, &HashSet::new(), &rim, |_, _, _| {});
        assert_eq!(stats.darts, 1);
        assert_eq!(faces.len(), 3);
        assert!(faces.iter().all(|f| f.len() == 4 && f.contains(&6)));
    }
}
