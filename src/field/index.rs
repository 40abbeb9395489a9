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
    Error::Internal {
        stage: "field",
        message: format!("holonomy around vertex {v} is {turns} turns, not an integer"),
    }
}
