//! Cones whose angle would not be positive, and how they are spread.
//!
//! The Ricci flow's target at v is K̄_v = q_v·π/2 (paper §3.2), so its cone
//! angle is 2π − q_v·π/2 inside and π − q_v·π/2 on the boundary: a flat
//! metric exists only for q_v ≤ 3 inside and q_v ≤ 1 on the boundary
//! ([`max_possible_quarters`]). A smooth feature-aligned field can still put
//! a whole index of +1 on one vertex when nothing else is free: a flat
//! circular face of a CAD model fanned from its centre (abc4.stl, abc9.stl:
//! hubs of valence 126–127) has every triangle on the rim curve, so every
//! face is fixed tangent to the circle, and the field winds once around the
//! hub, the only vertex inside: q = 4, a cone of angle 0.
//!
//! Such a vertex keeps the quarter count nearest its own angle defect K_v
//! (0 for a flat hub), capped at the largest possible cone, and gives every
//! other quarter to a different neighbour, spread evenly by angle around it
//! (one period jump on each spoke edge; Σ q_v = 4χ is untouched, since a
//! change of one matching moves one quarter from one end of its edge to the
//! other, [`super::index`]). On the fanned disk the four quarters land on
//! the rim a quarter of the way round from each other, and each bends the
//! cap's side of the rim by π/2: the circle becomes a square, the classic
//! layout of a cylinder's cap. A neighbour is taken only over an interior
//! non-feature edge, only if its own cone stays possible, and only if the
//! feature sector it receives the quarter in keeps at least one quarter
//! turn ([`super::sectors`]).
//!
//! A cone one edge from a feature vertex whose index has the opposite sign
//! is a dipole the integer grid cannot hold: both must land on integer
//! points and the cone off the feature's iso-lines (rounding keeps it off
//! them, [`crate::param::quantize::CollisionGuard`]), so in a sector of one
//! quarter it needs a cell along both iso-lines, √2 cells from the corner,
//! across an edge no longer than a quad (stage 0's triangles are not). The
//! smooth field makes such pairs where the quarter count of a feature sector
//! is rounded one way at the vertex and the field turns back one ring out.
//! On abc6.stl every corner of a hexagonal chamfer band one cell wide has a
//! 103° band sector of one quarter and a valence-5 vertex beside it: the
//! rounding can put that cone nowhere inside the band, it lands outside and
//! the corner folds (min scaled Jacobian −0.03 → 0.43 once joined). On
//! idler_riser.STL two feature curves end inside a face (one sector of 360°)
//! with five quarters and a valence-3 vertex beside the end: joined, the
//! sector turns by its own four. [`cancel_dipoles_at_features`] joins the two
//! by one period jump on their edge: the cone disappears and the feature
//! vertex's sector holding the edge turns by a quarter more (or less, never
//! below one quarter); Σ q_v is unchanged.

use super::frames::corner_angle;
use super::sectors::{move_quarter_towards_tail, quarters_of_sector_holding};
use crate::error::Error;
use crate::features::Features;
use crate::mesh::{EdgeData, FaceData, HalfedgeId, SurfaceMesh, VertexData, VertexId};
use std::f64::consts::FRAC_PI_2;

/// The largest index q_v, in quarters, whose cone angle is positive: 3 at
/// an interior vertex (2π − q·π/2 > 0), 1 on the boundary (π − q·π/2 > 0;
/// `ricci::CurvatureTargets` docs).
pub(crate) fn max_possible_quarters(mesh: &SurfaceMesh, v: VertexId) -> i32 {
    if mesh.is_boundary_vertex(v) {
        1
    } else {
        3
    }
}

/// The field quantities a spread reads (the angles only to keep feature
/// sectors open).
pub(crate) struct SpreadInput<'a> {
    pub mesh: &'a SurfaceMesh,
    pub features: &'a Features,
    pub transport: &'a EdgeData<f64>,
    pub theta: &'a FaceData<f64>,
    /// Angle defect (interior) or geodesic curvature (boundary) per vertex.
    pub defects: &'a VertexData<f64>,
}

/// Spreads every impossible cone of `indices` onto its one-ring by changing
/// `matching` (see the [module docs](self)); updates `indices` and returns
/// the vertices spread. A vertex left impossible (no eligible neighbour) is
/// for [`impossible_cone_left`] to report.
pub(crate) fn spread_impossible_cones(input: &SpreadInput, matching: &mut EdgeData<i32>, indices: &mut VertexData<i32>) -> Vec<VertexId> {
    let mesh = input.mesh;
    let mut spread = Vec::new();
    for v in mesh.vertices() {
        if indices[v] <= max_possible_quarters(mesh, v) {
            continue;
        }
        let nearest_to_defect = (input.defects[v] / FRAC_PI_2).round() as i32;
        let keep = nearest_to_defect.clamp(0, max_possible_quarters(mesh, v));
        give_quarters_to_neighbours(input, v, indices[v] - keep, matching, indices);
        spread.push(v);
    }
    spread
}

/// The first cone the spread left impossible, as the error the Ricci flow
/// gives for its target (`ricci::CurvatureTargets`): a vertex whose
/// triangles offer no eligible spoke, such as a boundary spike sharper than
/// 45° on a single face (stage 0 splits those, `retess`; on the user's own
/// triangles it stays).
pub(crate) fn impossible_cone_left(mesh: &SurfaceMesh, indices: &VertexData<i32>) -> Result<(), Error> {
    match first_impossible_cone(mesh, indices) {
        Some(v) => Err(Error::ImpossibleCone {
            vertex: v.0,
            target: indices[v] as f64 * FRAC_PI_2,
            boundary: mesh.is_boundary_vertex(v),
        }),
        None => Ok(()),
    }
}

/// The first vertex whose index leaves no positive cone angle.
pub(crate) fn first_impossible_cone(mesh: &SurfaceMesh, indices: &VertexData<i32>) -> Option<VertexId> {
    mesh.vertices().find(|&v| indices[v] > max_possible_quarters(mesh, v))
}

/// Moves `count` quarters from `v` to distinct neighbours, each the eligible
/// spoke nearest to an even share of v's total angle.
fn give_quarters_to_neighbours(input: &SpreadInput, v: VertexId, count: i32, matching: &mut EdgeData<i32>, indices: &mut VertexData<i32>) {
    let mesh = input.mesh;
    // Spokes (outgoing, CCW) with the angle swept from the first one.
    let mut swept = 0.0;
    let mut spokes: Vec<(HalfedgeId, f64)> = Vec::new();
    for h in mesh.outgoing(v) {
        let e = mesh.edge(h);
        if !mesh.is_boundary_edge(e) && !input.features.is_feature[e] {
            spokes.push((h, swept));
        }
        if mesh.face(h).is_some() {
            swept += corner_angle(mesh, h);
        }
    }
    let circular_distance = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(swept.max(f64::MIN_POSITIVE));
        d.min(swept - d)
    };
    for share in 0..count {
        let aim = (share as f64 + 0.5) * swept / count as f64;
        spokes.sort_by(|a, b| circular_distance(a.1, aim).total_cmp(&circular_distance(b.1, aim)));
        let Some(taken) = spokes.iter().position(|&(h, _)| try_move_quarter(input, h, matching, indices)) else { return };
        // A neighbour takes at most one quarter: its spoke and every spoke tried before it are spent.
        spokes.drain(..=taken);
    }
}

/// Cancels every dipole of an interior cone and a feature vertex one edge
/// apart (see the [module docs](self)) by changing `matching` on the edge
/// between them; updates `indices` and returns the cones removed.
pub(crate) fn cancel_dipoles_at_features(
    input: &SpreadInput,
    matching: &mut EdgeData<i32>,
    indices: &mut VertexData<i32>,
) -> Vec<VertexId> {
    let mesh = input.mesh;
    let mut on_feature = VertexData::filled(mesh.vertex_count(), false);
    for &e in &input.features.edges {
        for v in mesh.edge_vertices(e) {
            on_feature[v] = true;
        }
    }
    let mut cancelled = Vec::new();
    for c in mesh.vertices() {
        if on_feature[c] || mesh.is_boundary_vertex(c) {
            continue;
        }
        // Nearest first: the shortest edge is the tightest pair.
        let mut spokes: Vec<HalfedgeId> = mesh
            .outgoing(c)
            .filter(|&h| {
                let w = mesh.head(h);
                let beside = on_feature[w] && !mesh.is_boundary_vertex(w) && !input.features.is_feature[mesh.edge(h)];
                beside && indices[c] * indices[w] < 0
            })
            .collect();
        let length = |h: HalfedgeId| (mesh.positions()[mesh.head(h)] - mesh.positions()[c]).norm();
        spokes.sort_by(|&a, &b| length(a).total_cmp(&length(b)));
        // The vertex of negative index takes the quarter (it goes to the spoke's head).
        if spokes.into_iter().any(|h| try_move_quarter(input, if indices[c] < 0 { mesh.twin(h) } else { h }, matching, indices)) {
            cancelled.push(c);
        }
    }
    cancelled
}

/// Moves one quarter from `tail(spoke)` to `w = head(spoke)` if `w`'s cone
/// stays possible and the feature sector of `w` that `spoke` lies in (if
/// any) keeps a quarter turn; returns whether it did.
fn try_move_quarter(input: &SpreadInput, spoke: HalfedgeId, matching: &mut EdgeData<i32>, indices: &mut VertexData<i32>) -> bool {
    let mesh = input.mesh;
    let (v, w) = (mesh.tail(spoke), mesh.head(spoke));
    if indices[w] + 1 > max_possible_quarters(mesh, w) {
        return false;
    }
    // Seen from w the spoke points into v: moving towards its tail gives w the quarter.
    let from_w = mesh.twin(spoke);
    move_quarter_towards_tail(mesh, matching, from_w);
    let sector_open = quarters_of_sector_holding(mesh, input.features, input.transport, input.theta, matching, from_w).is_none_or(|k| k >= 1);
    if !sector_open {
        move_quarter_towards_tail(mesh, matching, spoke);
        return false;
    }
    indices[v] -= 1;
    indices[w] += 1;
    true
}

