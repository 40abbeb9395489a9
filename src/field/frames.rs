//! Per-face tangent frames and the discrete Levi-Civita transport between
//! them (Ray et al. 2008 §3; Knöppel et al. 2013 §5.1; paper §2.2, Def. 2.3).
//!
//! Face `f` has the frame `e1` = unit vector along `face_halfedge(f)`,
//! `e2 = n × e1`. A tangent direction in `f` is an angle in that frame.
//! Crossing an interior edge, both faces are unfolded into a common plane
//! (rotated about the edge); a direction keeps its angle to the edge, which
//! is the whole transport: see [`transport_angles`].

use crate::mesh::{EdgeData, FaceData, HalfedgeData, HalfedgeId, HalfedgeMesh, SurfaceMesh, Vec3, VertexData};
use std::f64::consts::PI;

/// Wraps an angle into (−π, π].
#[inline]
pub(crate) fn wrap_pi(a: f64) -> f64 {
    let w = a - (2.0 * PI) * (a / (2.0 * PI)).round();
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// Wraps an angle into (−π/4, π/4], the canonical representative of a cross.
#[inline]
pub(crate) fn wrap_quarter(a: f64) -> f64 {
    let q = PI / 2.0;
    let w = a - q * (a / q).round();
    if w <= -q / 2.0 {
        w + q
    } else {
        w
    }
}

/// The orthonormal tangent frame `(e1, e2)` of every face (zero vectors for a
/// face of zero area, which [`SurfaceMesh::new`] rejects).
pub fn face_frames(mesh: &SurfaceMesh) -> FaceData<[Vec3; 2]> {
    let positions = mesh.positions();
    let normals = mesh.face_normals();
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let h = mesh.face_halfedge(f);
                let e1 =
                    (positions[mesh.head(h)] - positions[mesh.tail(h)]).try_normalize(0.0).unwrap_or_else(Vec3::zeros);
                [e1, normals[f].cross(&e1)]
            })
            .collect(),
    )
}

/// Angle of every interior halfedge's direction (tail → head) in its face's
/// frame; `face_halfedge(f)` has angle 0 exactly. Boundary halfedges get 0.
pub fn halfedge_angles(mesh: &SurfaceMesh, frames: &FaceData<[Vec3; 2]>) -> HalfedgeData<f64> {
    let positions = mesh.positions();
    let mut angles = HalfedgeData::filled(mesh.halfedge_count(), 0.0);
    for f in mesh.faces() {
        let [e1, e2] = frames[f];
        for h in mesh.face_halfedges(f) {
            if h == mesh.face_halfedge(f) {
                continue; // exactly 0 by definition of the frame
            }
            let d = positions[mesh.head(h)] - positions[mesh.tail(h)];
            angles[h] = d.dot(&e2).atan2(d.dot(&e1));
        }
    }
    angles
}

/// Transport angle ρ_e ∈ (−π, π] of every interior edge, from
/// f = face(edge_halfedge(e)) to g = face(twin(edge_halfedge(e))): a
/// direction at angle φ in f's frame is, after unfolding along e, at angle
/// φ + ρ_e in g's frame. With h = edge_halfedge(e), the edge direction is
/// angle(h) in f and angle(twin h) + π in g (the twin runs the other way), so
/// ρ_e = angle_g(twin h) + π − angle_f(h). Boundary edges get 0.
pub fn transport_angles(mesh: &HalfedgeMesh, angles: &HalfedgeData<f64>) -> EdgeData<f64> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| {
                if mesh.is_boundary_edge(e) {
                    return 0.0;
                }
                let h = mesh.edge_halfedge(e);
                wrap_pi(angles[mesh.twin(h)] + PI - angles[h])
            })
            .collect(),
    )
}

/// The transport across the edge of `h` in the direction face(h) → face(twin h):
/// ±ρ_e depending on whether `h` is the edge's reference halfedge.
#[inline]
pub(crate) fn directed_transport(mesh: &HalfedgeMesh, transport: &EdgeData<f64>, h: HalfedgeId) -> (f64, i32) {
    let e = mesh.edge(h);
    if mesh.edge_halfedge(e) == h {
        (transport[e], 1)
    } else {
        (-transport[e], -1)
    }
}

/// Corner angle at the tail of every interior halfedge, from positions with
/// atan2 (accurate for slivers, unlike acos of the law of cosines), and the
/// resulting angle defect per vertex: 2π − Σα inside, π − Σα on the boundary.
/// The field's index formula needs the defect to agree with the transport to
/// rounding, so both come from the same positions.
pub(crate) fn angle_defects_from_positions(mesh: &SurfaceMesh) -> VertexData<f64> {
    let mut defect =
        VertexData::from_vec(mesh.vertices().map(|v| if mesh.is_boundary_vertex(v) { PI } else { 2.0 * PI }).collect());
    for h in mesh.interior_halfedges() {
        defect[mesh.tail(h)] -= corner_angle(mesh, h);
    }
    defect
}

/// The corner angle at `tail(h)` in `face(h)` (between `h` and `prev(h)`),
/// from positions with atan2.
pub(crate) fn corner_angle(mesh: &SurfaceMesh, h: HalfedgeId) -> f64 {
    let positions = mesh.positions();
    let v = mesh.tail(h);
    let u = positions[mesh.head(h)] - positions[v];
    let w = positions[mesh.tail(mesh.prev(h))] - positions[v];
    u.cross(&w).norm().atan2(u.dot(&w))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_canonical_ranges() {
        for k in -5..=5 {
            let a = 0.3 + k as f64 * PI / 2.0;
            assert!((wrap_quarter(a) - 0.3).abs() < 1e-12);
            let b = 1.0 + 2.0 * PI * k as f64;
            assert!((wrap_pi(b) - 1.0).abs() < 1e-12);
        }
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_quarter(-PI / 4.0) - PI / 4.0).abs() < 1e-15);
    }
}
