//! Principal curvature directions per face, as 4-power targets for the
//! optional curvature-alignment term.
//!
//! The shape operator of each face is fitted by least squares to the change
//! of the vertex normals along its three edges, S·d_j ≈ Δn_j (Rusinkiewicz
//! 2004, "Estimating curvatures and their derivatives on triangle meshes",
//! §3, without the per-vertex averaging). In the face frame S = [[a, b], [b, c]];
//! its principal directions are at angle φ with e^{2iφ} ∝ w = (a − c) + 2ib and
//! the anisotropy is |κ1 − κ2| = |w|. Both principal directions give the same
//! 4th power e^{4iφ} = w²/|w|², so the target is w²/|w| — the anisotropy times
//! the cross of principal directions (Knöppel et al. 2013 §6, curvature
//! alignment), divided by the mean curvature magnitude √(κ1² + κ2²).
//!
//! A per-face fit is noisy on scanned meshes, so the targets are then
//! averaged [`SMOOTHING_ROUNDS`] times with their edge neighbours, each
//! transported into the face first (in the 4-power, where the average of
//! disagreeing directions shrinks: low confidence gets low weight).

use super::frames::directed_transport;
use crate::mesh::{EdgeData, FaceData, SurfaceMesh, Vec3, VertexData};
use nalgebra::{Complex, Matrix3, Vector3};

/// Rounds of neighbour averaging of the raw per-face targets.
pub(crate) const SMOOTHING_ROUNDS: usize = 2;

/// Per-face 4-power curvature target c_f with |c_f| = anisotropy / mean
/// curvature magnitude, clamped to at most 1 (so a few very sharp faces do not dominate).
pub(crate) fn curvature_targets(
    mesh: &SurfaceMesh,
    frames: &FaceData<[Vec3; 2]>,
    transport: &EdgeData<f64>,
) -> FaceData<Complex<f64>> {
    let positions = mesh.positions();
    let vertex_normals = angle_weighted_normals(mesh);
    // Per face: (4-power target, curvature magnitude √(κ1² + κ2²)).
    let fitted: Vec<(Complex<f64>, f64)> = mesh
        .faces()
        .map(|f| {
            let [e1, e2] = frames[f];
            let vs = mesh.face_vertices(f);
            // Normal equations of the 6 equations in (a, b, c).
            let mut m = Matrix3::zeros();
            let mut rhs = Vector3::zeros();
            for j in 0..3 {
                let (p, q) = (vs[j], vs[(j + 1) % 3]);
                let d = positions[q] - positions[p];
                let dn = vertex_normals[q] - vertex_normals[p];
                let (u, v) = (d.dot(&e1), d.dot(&e2));
                let (nu, nv) = (dn.dot(&e1), dn.dot(&e2));
                // a·u + b·v = nu ;  b·u + c·v = nv
                let r1 = Vector3::new(u, v, 0.0);
                let r2 = Vector3::new(0.0, u, v);
                m += r1 * r1.transpose() + r2 * r2.transpose();
                rhs += r1 * nu + r2 * nv;
            }
            match m.try_inverse() {
                Some(inv) => {
                    let s = inv * rhs;
                    let w = Complex::new(s[0] - s[2], 2.0 * s[1]);
                    let n = w.norm();
                    let magnitude = (s[0] * s[0] + 2.0 * s[1] * s[1] + s[2] * s[2]).sqrt();
                    if n > 0.0 && n.is_finite() && magnitude.is_finite() {
                        (w * w / n, magnitude)
                    } else {
                        (Complex::new(0.0, 0.0), 0.0)
                    }
                }
                None => (Complex::new(0.0, 0.0), 0.0),
            }
        })
        .collect();
    // Scale by the mean curvature magnitude, not the mean anisotropy, so the
    // targets compare with the unit crosses of constrained faces and nearly
    // umbilic regions (where the anisotropy is fitting noise) pull weakly.
    let mean = fitted.iter().map(|c| c.1).sum::<f64>() / fitted.len().max(1) as f64;
    let raw = FaceData::from_vec(fitted.into_iter().map(|c| c.0).collect());
    let raw = smooth(mesh, transport, raw, SMOOTHING_ROUNDS).into_vec();
    FaceData::from_vec(
        raw.into_iter()
            .map(|c| {
                if mean > 0.0 {
                    let c = c / mean;
                    if c.norm() > 1.0 {
                        c / c.norm()
                    } else {
                        c
                    }
                } else {
                    Complex::new(0.0, 0.0)
                }
            })
            .collect(),
    )
}

/// Averages every face's value with its edge neighbours', transported into it.
fn smooth(
    mesh: &SurfaceMesh,
    transport: &EdgeData<f64>,
    mut c: FaceData<Complex<f64>>,
    rounds: usize,
) -> FaceData<Complex<f64>> {
    for _ in 0..rounds {
        c = FaceData::from_vec(
            mesh.faces()
                .map(|f| {
                    let mut sum = c[f];
                    let mut count = 1.0;
                    for h in mesh.face_halfedges(f) {
                        let t = mesh.twin(h);
                        if let Some(g) = mesh.face(t) {
                            // Crossing twin(h) goes from g into f.
                            let (rho, _) = directed_transport(mesh, transport, t);
                            sum += c[g] * Complex::from_polar(1.0, 4.0 * rho);
                            count += 1.0;
                        }
                    }
                    sum / count
                })
                .collect(),
        );
    }
    c
}

/// Unit vertex normals, the face normals weighted by the corner angle.
fn angle_weighted_normals(mesh: &SurfaceMesh) -> VertexData<Vec3> {
    let positions = mesh.positions();
    let face_normals = mesh.face_normals();
    let mut normals = VertexData::filled(mesh.vertex_count(), Vec3::zeros());
    for h in mesh.interior_halfedges() {
        let v = mesh.tail(h);
        let u = positions[mesh.head(h)] - positions[v];
        let w = positions[mesh.tail(mesh.prev(h))] - positions[v];
        let angle = u.cross(&w).norm().atan2(u.dot(&w));
        if let Some(f) = mesh.face(h) {
            normals[v] += face_normals[f] * angle;
        }
    }
    normals.map(|n| n.try_normalize(0.0).unwrap_or_else(Vec3::zeros))
}
