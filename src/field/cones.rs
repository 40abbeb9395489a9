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

use super::frames::corner_angle;
use super::sectors::{move_quarter_towards_tail, quarters_of_sector_holding};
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
/// for [`super::CrossField::validate`] to report.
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

