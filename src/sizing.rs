//! The sizing field: a target edge length at every input vertex, from the
//! requested density, shortened where the surface bends (so that chords
//! stay within a deviation budget) and where feature curves run close to
//! each other (so that a strip between them is crossed by several edges),
//! then graded so that neighbouring sizes differ by at most [`GRADATION`]
//! times their distance.
//!
//! Two stages follow it, each with its own [`SizingRule`]: stage 0's
//! triangles ([`SizingRule::triangles`], `crate::retess`) and stage 5's
//! grid density ([`SizingRule::quads`], `crate::param::sizing`), so the
//! quad count of a default run is what the geometry asks for rather than
//! a fixed number per input vertex.

use crate::features::Features;
use crate::mesh::{dihedral_angles, lower_along_edges, SurfaceMesh, VertexData, VertexId};
use crate::quad::PrimitiveGrid;
use std::collections::HashMap;

/// Largest growth of the target length per unit distance: h(y) ≤ h(x) + g·|x − y|.
pub const GRADATION: f64 = 0.4;

/// No target is shorter than this fraction of the requested edge length:
/// a floor on the refinement at tiny features (their triangles may then be
/// poor, but the count stays bounded).
pub const MIN_SIZE_FRACTION: f64 = 1.0 / 64.0;

/// Curvature shortens the target to no less than this fraction of the
/// requested length: the quads that follow are of the requested length,
/// so triangles far finer would cost every later stage without bringing
/// the quads closer (on a coarse curved input, matching its facets to
/// within the deviation budget would otherwise take many times its
/// triangles).
pub const MIN_CURVATURE_SIZE_FRACTION: f64 = 0.25;

/// Curves that share a corner are apart by r·sin(α) at distance r from it:
/// their spacing counts only where r exceeds this multiple of the distance
/// (α < 19.5°), so right-angled and wider corners are not refined.
const SHARED_CORNER_RATIO: f64 = 3.0;

/// The longest chord that stays within `deviation` of a polyline or surface
/// that turns by `angle` (radians) across one edge, its neighbouring
/// samples `spacing` apart: a chord of length h across a single crease sags
/// ≈ h·angle/4; across many creases the polyline is a curve of curvature
/// κ = angle/spacing and a chord sags ≈ κh²/8. The first holds while
/// h ≤ 2·spacing, the second beyond; both meet there.
pub fn chord_length(angle: f64, spacing: f64, deviation: f64) -> f64 {
    if angle <= 1e-12 {
        return f64::INFINITY;
    }
    let single = 4.0 * deviation / angle;
    if single <= 2.0 * spacing {
        single
    } else {
        (8.0 * deviation * spacing / angle).sqrt()
    }
}

/// How a sizing field is derived: the longest edge, the chord deviation
/// budget, and the floors of its shortening.
#[derive(Clone, Copy, Debug)]
pub struct SizingRule {
    /// The length where nothing asks for less.
    pub edge_length: f64,
    /// Largest sag of a chord (model units).
    pub deviation: f64,
    /// Curvature shortens to no less than this fraction of `edge_length`.
    pub curvature_floor: f64,
    /// No size is below this fraction of `edge_length`.
    pub floor: f64,
    /// Edges across the gap between two close feature curves.
    pub edges_across: f64,
}

impl SizingRule {
    /// Stage 0's triangles: down to a quarter of the quad length where
    /// curvature asks, to 1/64 of it between close curves, one edge across
    /// the gap between two curves.
    pub fn triangles(edge_length: f64, deviation: f64) -> Self {
        SizingRule { edge_length, deviation, curvature_floor: MIN_CURVATURE_SIZE_FRACTION, floor: MIN_SIZE_FRACTION, edges_across: 1.0 }
    }
    /// Stage 5's grid: quads down to a quarter of `edge_length` (at most
    /// 16 times the density), two quads across the gap between two curves
    /// (with one, the rounding puts both curves on neighbouring grid lines
    /// or, off by one, on the same line, and the strip collapses).
    pub fn quads(edge_length: f64, deviation: f64) -> Self {
        SizingRule { edge_length, deviation, curvature_floor: MIN_CURVATURE_SIZE_FRACTION, floor: MIN_CURVATURE_SIZE_FRACTION, edges_across: 2.0 }
    }
}

/// Target edge length per input vertex; see the [module docs](self).
pub fn input_sizes(mesh: &SurfaceMesh, features: &Features, rule: &SizingRule) -> VertexData<f64> {
    let SizingRule { edge_length, deviation, .. } = *rule;
    let positions = mesh.positions();
    let mut size = VertexData::filled(mesh.vertex_count(), edge_length);
    let curvature_floor = edge_length * rule.curvature_floor;
    let lower = |size: &mut VertexData<f64>, v: VertexId, h: f64| {
        let h = h.max(curvature_floor);
        if h < size[v] {
            size[v] = h;
        }
    };

    // Surface curvature across every smooth interior edge.
    let dihedral = dihedral_angles(mesh.connectivity(), &mesh.face_normals());
    let centroid = |f| {
        let [a, b, c] = mesh.face_vertices(f).map(|v| positions[v]);
        (a + b + c) / 3.0
    };
    for e in mesh.edges() {
        if features.is_feature[e] {
            continue;
        }
        let (Some(f), Some(g)) = mesh.edge_faces(e) else { continue };
        let h = chord_length(dihedral[e], (centroid(f) - centroid(g)).norm(), deviation);
        for v in mesh.edge_vertices(e) {
            lower(&mut size, v, h);
        }
    }

    // Curvature of the feature curves at their inner vertices.
    for curve in &features.curves {
        let n = curve.vertices.len();
        let inner = if curve.closed { 0..n } else { 1..n.saturating_sub(1) };
        for i in inner {
            let v = curve.vertices[i];
            let prev = positions[curve.vertices[(i + n - 1) % n]];
            let next = positions[curve.vertices[(i + 1) % n]];
            let (incoming, outgoing) = (positions[v] - prev, next - positions[v]);
            let turn = incoming.cross(&outgoing).norm().atan2(incoming.dot(&outgoing));
            let spacing = 0.5 * (incoming.norm() + outgoing.norm());
            lower(&mut size, v, chord_length(turn, spacing, deviation));
        }
    }

    feature_spacing(mesh, features, edge_length, rule.edges_across, &mut size);

    let floor = edge_length * rule.floor;
    for h in size.as_mut_slice() {
        *h = h.max(floor);
    }
    grade(mesh, &mut size);
    size
}

/// Lowers the size at every inner curve vertex to its distance from the
/// nearest other feature: another curve (except near a corner they share,
/// see [`SHARED_CORNER_RATIO`]) or a far part of its own curve (one that is
/// more than twice as far along the curve as in space: the curve came back).
fn feature_spacing(mesh: &SurfaceMesh, features: &Features, edge_length: f64, edges_across: f64, size: &mut VertexData<f64>) {
    let positions = mesh.positions();
    // Each feature edge as a segment, with its curve and the arc length of its ends.
    let mut segments = Vec::new();
    let mut segment_curve = Vec::new();
    let mut segment_arc = Vec::new();
    let mut vertex_arc: HashMap<VertexId, (usize, f64)> = HashMap::new();
    let mut curve_length = Vec::with_capacity(features.curves.len());
    for (c, curve) in features.curves.iter().enumerate() {
        let n = curve.vertices.len();
        let mut arc = 0.0;
        for (i, _) in curve.edges.iter().enumerate() {
            let (a, b) = (curve.vertices[i], curve.vertices[(i + 1) % n]);
            let length = (positions[b] - positions[a]).norm();
            segments.push([positions[a], positions[b]]);
            segment_curve.push(c);
            segment_arc.push((arc, arc + length));
            if i > 0 || curve.closed {
                vertex_arc.insert(a, (c, arc));
            }
            arc += length;
        }
        curve_length.push(arc);
    }
    if segments.is_empty() {
        return;
    }
    let ends: Vec<[Option<VertexId>; 2]> = features
        .curves
        .iter()
        .map(|c| if c.closed { [None, None] } else { [c.vertices.first().copied(), c.vertices.last().copied()] })
        .collect();
    let grid = PrimitiveGrid::segments(segments.clone());
    for (&v, &(c, s)) in &vertex_arc {
        let p = positions[v];
        for k in grid.within(&p, edge_length.min(size[v] * edges_across)) {
            let [a, b] = segments[k];
            let d = (crate::quad::closest_on_segment(&p, &a, &b) - p).norm();
            if d >= size[v] * edges_across || d <= 0.0 {
                continue;
            }
            let other = segment_curve[k];
            let counts = if other == c {
                let (s0, s1) = segment_arc[k];
                let mut along = (s - s0).abs().min((s - s1).abs());
                if features.curves[c].closed {
                    along = along.min(curve_length[c] - along);
                }
                along > 2.0 * d
            } else {
                let shared = ends[c].iter().flatten().filter(|x| ends[other].contains(&Some(**x)));
                shared.into_iter().all(|&corner| (positions[corner] - p).norm() > SHARED_CORNER_RATIO * d)
            };
            if counts {
                size[v] = d / edges_across;
            }
        }
    }
}

/// Grades the sizes along the mesh edges (Dijkstra from every vertex):
/// afterwards h(v) ≤ h(u) + [`GRADATION`]·|uv| for every edge.
fn grade(mesh: &SurfaceMesh, size: &mut VertexData<f64>) {
    let weights = mesh.edge_lengths().map(|&l| GRADATION * l);
    lower_along_edges(mesh.connectivity(), &weights, mesh.vertices(), size);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_length_meets_both_models_at_their_seam() {
        let (angle, deviation) = (0.2, 1e-3);
        let seam_spacing = 2.0 * deviation / angle; // where 4ε/θ = 2·spacing
        let single = chord_length(angle, seam_spacing * 1.0001, deviation);
        let smooth = chord_length(angle, seam_spacing * 0.9999, deviation);
        assert!((single - smooth).abs() < 1e-3 * single, "{single} vs {smooth}");
        // A circle of radius R sampled finely: chord ≈ √(8εR).
        let radius = 1.0;
        let spacing = 0.001;
        let h = chord_length(spacing / radius, spacing, deviation);
        assert!((h - (8.0 * deviation * radius).sqrt()).abs() < 1e-9);
        assert_eq!(chord_length(0.0, 1.0, deviation), f64::INFINITY);
    }

    #[test]
    fn grading_bounds_the_growth_along_edges() {
        let cube = crate::mesh::shapes::cube(4);
        let mesh = SurfaceMesh::new(&cube).unwrap();
        let mut size = VertexData::filled(mesh.vertex_count(), 1.0);
        size[VertexId(0)] = 0.01;
        grade(&mesh, &mut size);
        let p = mesh.positions();
        for e in mesh.edges() {
            let [a, b] = mesh.edge_vertices(e);
            let l = (p[a] - p[b]).norm();
            assert!(size[a] <= size[b] + GRADATION * l + 1e-12);
            assert!(size[b] <= size[a] + GRADATION * l + 1e-12);
        }
        assert!(size.as_slice().iter().any(|&h| h < 1.0 && h > 0.01));
    }
}
