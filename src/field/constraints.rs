//! Hard alignment constraints: faces on a feature or boundary edge take that
//! edge's direction (paper §3.2: the field must follow the sharp features so
//! that the quad mesh's edges run along them).

use super::frames::wrap_quarter;
use crate::features::Features;
use crate::mesh::{EdgeData, FaceData, HalfedgeData, HalfedgeId, SurfaceMesh};
use std::f64::consts::PI;

/// Two feature edges of one face count as orthogonal (and the face takes a
/// cross compatible with both) when their angle is within this of 90°.
pub(crate) const ORTHOGONAL_TOLERANCE: f64 = 20.0 * PI / 180.0;

/// The fixed cross angle θ_f ∈ (−π/4, π/4] of every face that touches a
/// feature edge (`None` for free faces).
///
/// - One feature edge: θ_f = its angle, exactly (mod π/2).
/// - Several: the longest; if another one is within [`ORTHOGONAL_TOLERANCE`]
///   of orthogonal to it, the cross halfway between the two in the power
///   representation (arg(e^{4ia} + e^{4ib})/4), which is exactly aligned with
///   both when they are exactly orthogonal (a cube's corner triangles).
pub(crate) fn feature_constraints(
    mesh: &SurfaceMesh,
    features: &Features,
    angles: &HalfedgeData<f64>,
    lengths: &EdgeData<f64>,
) -> FaceData<Option<f64>> {
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let mut sharp: Vec<HalfedgeId> =
                    mesh.face_halfedges(f).into_iter().filter(|&h| features.is_feature[mesh.edge(h)]).collect();
                // Longest first; ties broken by halfedge id so the choice is deterministic.
                sharp.sort_by(|&a, &b| lengths[mesh.edge(b)].total_cmp(&lengths[mesh.edge(a)]).then(a.cmp(&b)));
                let &first = sharp.first()?;
                let a = angles[first];
                let partner = sharp[1..].iter().map(|&h| angles[h]).find(|&b| is_near_orthogonal(a, b));
                Some(match partner {
                    // Halfway in the 4-power: a + (the quarter-wrapped difference)/2.
                    Some(b) => wrap_quarter(a + wrap_quarter(b - a) / 2.0),
                    None => wrap_quarter(a),
                })
            })
            .collect(),
    )
}

/// True when lines at angles `a` and `b` meet within [`ORTHOGONAL_TOLERANCE`] of 90°.
fn is_near_orthogonal(a: f64, b: f64) -> bool {
    // Angle between the two lines in [0, π/2].
    let d = super::frames::wrap_pi(b - a).abs();
    let between = d.min(PI - d);
    (between - PI / 2.0).abs() <= ORTHOGONAL_TOLERANCE
}
