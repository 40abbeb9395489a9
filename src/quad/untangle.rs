//! Local untangling of small fold-overs before extraction.
//!
//! A fold-over (a triangle whose uv image is clockwise) covers part of the
//! parameter plane three times; a grid point inside it would be found three
//! times and tear holes into the quad mesh. Real parameterizations keep a
//! few small ones, so before extracting, every free vertex of a flipped
//! triangle is moved towards the average of its neighbours in uv (a
//! Laplacian step, tried at full, half and quarter length) whenever that
//! reduces the flipped triangles around it. The moves respect the map's
//! structure: the one-ring is gathered into one chart through the
//! transitions around the vertex and written back through them; a vertex
//! keeps every integer coordinate it has (cones and vertices on feature or
//! boundary iso-lines stay on them), so the result is still an integer-grid
//! map.

use super::grid_map::{GridMap, Transition};
use crate::mesh::{HalfedgeId, VertexId};

fn signed_area(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The faces around `v` as (outgoing halfedge, map from that face's chart to
/// the chart of the first face).
fn star_charts(map: &GridMap<'_>, v: VertexId) -> Vec<(HalfedgeId, Transition)> {
    let m = map.mesh;
    let mut out: Vec<(HalfedgeId, Transition)> = Vec::new();
    let mut to_reference = Transition::IDENTITY;
    let mut previous: Option<HalfedgeId> = None;
    for h in m.outgoing(v) {
        if m.is_boundary_halfedge(h) {
            previous = None;
            continue;
        }
        if previous.is_some() {
            // face(h) and face(p) share edge(h) (h = twin(prev(p))).
            let e = m.edge(h);
            let t = map.transition[e];
            // The edge's transition maps face(edge_halfedge) → the other face.
            let h_to_p = if m.face(m.edge_halfedge(e)) == m.face(h) { t } else { t.inverse() };
            to_reference = to_reference.compose(&h_to_p);
        } else if !out.is_empty() {
            // A boundary vertex's faces form one fan starting after the boundary.
            return out;
        }
        out.push((h, to_reference));
        previous = Some(h);
    }
    out
}

/// Moves free vertices of flipped triangles in `uv` (the snapped corner uvs
/// of `map`, indexed by interior halfedge) to reduce fold-overs; at most
/// `rounds` sweeps. Returns the number of flipped triangles left.
pub(crate) fn untangle(map: &GridMap<'_>, uv: &mut [[f64; 2]], rounds: usize) -> usize {
    let m = map.mesh;
    let flipped = |uv: &[[f64; 2]]| -> Vec<VertexId> {
        let mut vs: Vec<VertexId> = Vec::new();
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            if signed_area(uv[hs[0].idx()], uv[hs[1].idx()], uv[hs[2].idx()]) <= 0.0 {
                vs.extend(hs.map(|h| m.tail(h)));
            }
        }
        vs.sort_unstable();
        vs.dedup();
        vs
    };
    for _ in 0..rounds {
        let vertices = flipped(uv);
        if vertices.is_empty() {
            return 0;
        }
        let mut moved = false;
        for v in vertices {
            moved |= relax_vertex(map, uv, v);
        }
        if !moved {
            break;
        }
    }
    let m_faces = m.faces().filter(|&f| {
        let hs = m.face_halfedges(f);
        signed_area(uv[hs[0].idx()], uv[hs[1].idx()], uv[hs[2].idx()]) <= 0.0
    });
    m_faces.count()
}

/// One Laplacian step for `v` if it lowers the number of flipped triangles
/// around it (or keeps it and raises the smallest signed area).
fn relax_vertex(map: &GridMap<'_>, uv: &mut [[f64; 2]], v: VertexId) -> bool {
    let m = map.mesh;
    let star = star_charts(map, v);
    if star.is_empty() {
        return false;
    }
    // The ring in the reference chart: (head of h, the third corner).
    let ring: Vec<([f64; 2], [f64; 2])> =
        star.iter().map(|&(h, t)| (t.apply(uv[m.next(h).idx()]), t.apply(uv[m.prev(h).idx()]))).collect();
    let here = star[0].1.apply(uv[star[0].0.idx()]);
    let fixed = here.map(|c| c == c.round());
    if fixed[0] && fixed[1] {
        return false;
    }
    let score = |p: [f64; 2]| -> (usize, f64) {
        let areas = ring.iter().map(|&(a, b)| signed_area(p, a, b));
        let flipped = areas.clone().filter(|&x| x <= 0.0).count();
        (flipped, areas.fold(f64::INFINITY, f64::min))
    };
    let mut target = [0.0; 2];
    for (a, b) in &ring {
        target = [target[0] + a[0] + b[0], target[1] + a[1] + b[1]];
    }
    let n = 2.0 * ring.len() as f64;
    target = [target[0] / n, target[1] / n];
    let mut best = (here, score(here));
    for step in [1.0, 0.5, 0.25] {
        let mut p = [here[0] + step * (target[0] - here[0]), here[1] + step * (target[1] - here[1])];
        for k in 0..2 {
            if fixed[k] {
                p[k] = here[k];
            }
        }
        let s = score(p);
        if s.0 < best.1 .0 || (s.0 == best.1 .0 && s.1 > best.1 .1) {
            best = (p, s);
        }
    }
    if best.0 == here {
        return false;
    }
    // Write back into every face's own chart.
    for &(h, t) in &star {
        uv[h.idx()] = t.inverse().apply(best.0);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composition_applies_right_to_left() {
        let a = Transition { rotation: 1, translation: [1.0, 0.0] };
        let b = Transition { rotation: 2, translation: [0.0, 3.0] };
        let p = [0.25, -0.5];
        let q = a.compose(&b).apply(p);
        let r = a.apply(b.apply(p));
        assert!((q[0] - r[0]).abs() < 1e-12 && (q[1] - r[1]).abs() < 1e-12);
    }
}
