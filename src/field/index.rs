//! Matchings (period jumps) and vertex indices in integer quarter units.
//!
//! **Matching.** Across interior edge e, from f = face(h) to g = face(twin h)
//! with h = edge_halfedge(e), the integer
//!
//!   m_e = round((θ_g − θ_f − ρ_e) / (π/2)),   δ_e = θ_g − θ_f − ρ_e − m_e·π/2 ∈ [−π/4, π/4]
//!
//! is the rotation (in quarter turns) that best matches f's transported cross
//! to g's; δ_e is the residual turning of the field across e. The period jump
//! is p_e = m_e mod 4 (Bommes et al. 2009, "Mixed-integer quadrangulation", §3).
//!
//! **Index.** With K_v the angle defect (interior) or geodesic curvature
//! (boundary), the index of v in quarters is q_v = (2/π)(K_v + Σ δ) where
//! the sum runs over the crossings of v's fan, CCW (Ray et al. 2008 §5). It
//! is computed without rounding any field-dependent real:
//!
//! - interior: the θ's telescope, Σδ = −Σρ − (π/2)Σm, and K_v − Σρ = 2π·n_v
//!   (the holonomy of the loop around v equals its angle defect), so
//!   q_v = 4·n_v − Σm, with only the geometric n_v rounded;
//! - boundary, fan f_1 … f_k from the outgoing boundary edge (in f_1) to the
//!   incoming one (in f_k): with the crosses of f_1, f_k expressed against
//!   those edges, θ = a + c·π/2 + ε (c integer, ε the misalignment, zero for
//!   a hard-constrained face), q_v = 4·n_v + c_in − c_out − Σm where
//!   2π·n_v = K_v + a_in − a_out − Σρ (again purely geometric).
//!
//! Summed over all vertices, every m_e appears twice with opposite signs
//! (once in each endpoint's fan), every boundary (c, a) pair once at each
//! end of its edge with opposite signs, and Σ n_v = Σ K_v / 2π = χ: so
//! Σ q_v = 4χ holds exactly, in integers (Poincaré–Hopf).

use super::frames::directed_transport;
use crate::error::Error;
use crate::mesh::{EdgeData, FaceData, HalfedgeData, HalfedgeId, SurfaceMesh, VertexData, VertexId};
use std::f64::consts::{FRAC_PI_2, PI};

/// How far the geometric sums may be from a multiple of 2π before this is
/// reported as an internal error (they agree to rounding by construction).
const HOLONOMY_TOLERANCE: f64 = 1e-4;

/// The signed matching m_e of every interior edge (0 on boundary edges).
pub(crate) fn matchings(mesh: &SurfaceMesh, transport: &EdgeData<f64>, theta: &FaceData<f64>) -> EdgeData<i32> {
    EdgeData::from_vec(
        mesh.edges()
            .map(|e| match mesh.edge_faces(e) {
                (Some(f), Some(g)) => ((theta[g] - theta[f] - transport[e]) / FRAC_PI_2).round() as i32,
                _ => 0,
            })
            .collect(),
    )
}

/// The index q_v (in quarters) of every vertex; see the [module docs](self).
///
/// # Errors
/// [`Error::Internal`] when a vertex's holonomy is not a multiple of 2π to
/// [`HOLONOMY_TOLERANCE`] (a bug: it holds for any embedded mesh).
pub(crate) fn vertex_indices(
    mesh: &SurfaceMesh,
    angles: &HalfedgeData<f64>,
    transport: &EdgeData<f64>,
    theta: &FaceData<f64>,
    matching: &EdgeData<i32>,
    defects: &VertexData<f64>,
) -> Result<VertexData<i32>, Error> {
    let mut q = VertexData::filled(mesh.vertex_count(), 0);
    let mut fan: Vec<HalfedgeId> = Vec::new();
    for v in mesh.vertices() {
        fan.clear();
        fan.extend(mesh.outgoing(v));
        let mut holonomy = defects[v];
        let mut jumps = 0i32;
        // Crossing from face(h) CCW to the next face goes over prev(h).
        let mut cross = |c: HalfedgeId| {
            let (rho, sign) = directed_transport(mesh, transport, c);
            holonomy -= rho;
            jumps += sign * matching[mesh.edge(c)];
        };
        let mut offset = 0i32;
        if mesh.is_boundary_vertex(v) {
            // fan = [boundary b, h_1, …, h_k]: e_out = h_1 in f_1, e_in = twin(b) = prev(h_k) in f_k.
            let (out_edge, in_edge) = (fan[1], mesh.twin(fan[0]));
            for &h in &fan[1..fan.len() - 1] {
                cross(mesh.prev(h));
            }
            let quarter = |h: HalfedgeId| {
                let f = mesh.face(h).expect("interior halfedge");
                ((theta[f] - angles[h]) / FRAC_PI_2).round() as i32
            };
            holonomy += angles[in_edge] - angles[out_edge];
            offset = quarter(in_edge) - quarter(out_edge);
        } else {
            for &h in &fan {
                cross(mesh.prev(h));
            }
        }
        let turns = holonomy / (2.0 * PI);
        let n = turns.round();
        if (turns - n).abs() > HOLONOMY_TOLERANCE || !turns.is_finite() {
            return Err(holonomy_error(v, turns));
        }
        q[v] = 4 * n as i32 + offset - jumps;
    }
    Ok(q)
}

fn holonomy_error(v: VertexId, turns: f64) -> Error {
    Error::Internal { stage: "field", message: format!("holonomy around vertex {v} is {turns} turns, not an integer") }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::field::frames::{angle_defects_from_positions, face_frames, halfedge_angles, transport_angles};
    use crate::mesh::{IndexedMesh, Vec3};

    /// A fan of `n` triangles around vertex 0, lifted to a cone of height `h`.
    pub(in crate::field) fn fan(n: u32, h: f64) -> SurfaceMesh {
        let mut positions = vec![[0.0, 0.0, h]];
        for k in 0..n {
            let a = 2.0 * PI * k as f64 / n as f64;
            positions.push([a.cos(), a.sin(), 0.0]);
        }
        let triangles = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap()
    }

    /// θ_f such that the cross makes angle (k/4)·φ with the radial direction at
    /// azimuth φ of the face centroid: a field of index k/4 at the apex.
    fn winding_field(mesh: &SurfaceMesh, k: i32) -> FaceData<f64> {
        let frames = face_frames(mesh);
        let p = mesh.positions();
        FaceData::from_vec(
            mesh.faces()
                .map(|f| {
                    let c = mesh.face_vertices(f).iter().fold(Vec3::zeros(), |s, &v| s + p[v]) / 3.0;
                    let phi = c.y.atan2(c.x);
                    // Direction at angle k·φ/4 from the x axis, projected into the face.
                    let t = k as f64 * phi / 4.0;
                    let d = Vec3::new(t.cos(), t.sin(), 0.0);
                    let [e1, e2] = frames[f];
                    d.dot(&e2).atan2(d.dot(&e1))
                })
                .collect(),
        )
    }

    fn apex_index(mesh: &SurfaceMesh, theta: &FaceData<f64>) -> i32 {
        let angles = halfedge_angles(mesh, &face_frames(mesh));
        let transport = transport_angles(mesh, &angles);
        let m = matchings(mesh, &transport, theta);
        let q = vertex_indices(mesh, &angles, &transport, theta, &m, &angle_defects_from_positions(mesh)).unwrap();
        q[VertexId(0)]
    }

    #[test]
    fn flat_fan_index_is_the_winding_number() {
        let mesh = fan(16, 0.0);
        for k in [-2, -1, 0, 1, 2, 4] {
            assert_eq!(apex_index(&mesh, &winding_field(&mesh, k)), k, "winding {k}");
        }
    }

    #[test]
    fn cone_apex_with_an_edge_aligned_field_has_its_defect_as_index() {
        // Three faces around a cube-like corner (defect π/2): a field
        // following the rim of each face has index +1/4 at the apex.
        let mesh = SurfaceMesh::new(&IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            triangles: vec![[0, 1, 2], [0, 2, 3], [0, 3, 1]],
        })
        .unwrap();
        let angles = halfedge_angles(&mesh, &face_frames(&mesh));
        // θ_f along the face's edge leaving the apex (exactly orthogonal to the other apex edge).
        let theta = FaceData::from_vec(mesh.faces().map(|f| angles[mesh.face_halfedge(f)]).collect());
        assert_eq!(apex_index(&mesh, &theta), 1);
    }
}
