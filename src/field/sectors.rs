//! Feature sectors that the field would collapse, and how they are opened.
//!
//! Around a vertex on feature curves, the feature edges split the fan into
//! *sectors*. In the parameterization a sector becomes a wedge of k·π/2
//! between two iso-lines, where
//!
//!   k_s = round((Σ_{faces of s} α_f − Σ_{crossings inside s} δ_c) / (π/2)),
//!
//! α_f the corner angles at the vertex and δ_c the field's residual turning
//! across the non-feature edges inside the sector ([`super::index`] docs).
//! A sector narrower than 45° that the field crosses without turning has
//! k_s = 0: both of its feature curves would become the same iso-line and
//! everything between them would fold flat (on fandisk, two creases leaving
//! one vertex 21.6° apart). Every sector needs k_s ≥ 1 (Bommes et al. 2009,
//! "Mixed-integer quadrangulation", §4: sharp corners map to multiples of
//! π/2, at least one).
//!
//! The fix changes the matching across one of the sector's two feature edges
//! by one quarter: the iso-line of that edge is then the *other* coordinate
//! of the sector's chart, so the wedge opens to π/2. The index moves by one
//! quarter at both ends of the edge: the corner becomes a cone of one
//! quarter more angle, the edge's other end one of a quarter less (its
//! sector inside bends by π/2). The edge chosen is the one the sector's face
//! beside it is less aligned with (the face a wedge of one triangle was
//! fixed to the other edge's direction), so the misfit stays in that face.

use super::frames::{corner_angle, directed_transport, wrap_quarter};
use crate::features::Features;
use crate::mesh::{EdgeData, EdgeId, FaceData, HalfedgeData, HalfedgeId, SurfaceMesh};
use std::f64::consts::FRAC_PI_2;

/// Opens every collapsed sector (see the [module docs](self)) at interior
/// vertices by changing `matching` (the rounded one; k_s reads only the
/// crossings inside a sector, so this is applied once) on one of its
/// feature edges. Returns the edges changed. Sectors at boundary vertices
/// are left alone (their corners come from the boundary's own turning).
pub(crate) fn open_collapsed_sectors(
    mesh: &SurfaceMesh,
    features: &Features,
    angles: &HalfedgeData<f64>,
    transport: &EdgeData<f64>,
    theta: &FaceData<f64>,
    matching: &mut EdgeData<i32>,
) -> Vec<EdgeId> {
    let mut changed = Vec::new();
    let mut fan: Vec<HalfedgeId> = Vec::new();
    for v in mesh.vertices() {
        if mesh.is_boundary_vertex(v) {
            continue;
        }
        fan.clear();
        fan.extend(mesh.outgoing(v));
        let sharp: Vec<usize> = (0..fan.len()).filter(|&i| features.is_feature[mesh.edge(fan[i])]).collect();
        if sharp.len() < 2 {
            continue;
        }
        for (s, &start) in sharp.iter().enumerate() {
            let end = sharp[(s + 1) % sharp.len()];
            let faces: Vec<HalfedgeId> = (0..(end + fan.len() - start) % fan.len()).map(|d| fan[(start + d) % fan.len()]).collect();
            if !faces.is_empty() && sector_quarters(mesh, transport, theta, matching, &faces) == 0 {
                changed.push(open_sector(mesh, angles, theta, matching, &faces));
            }
        }
    }
    changed
}

/// k_s of the sector whose faces are `face(h)` for the outgoing halfedges
/// `sector` (CCW; the first is the sector's first feature edge).
fn sector_quarters(
    mesh: &SurfaceMesh,
    transport: &EdgeData<f64>,
    theta: &FaceData<f64>,
    matching: &EdgeData<i32>,
    sector: &[HalfedgeId],
) -> i32 {
    let mut wedge = 0.0;
    for (i, &h) in sector.iter().enumerate() {
        wedge += corner_angle(mesh, h);
        if i + 1 < sector.len() {
            wedge -= residual_turning(mesh, transport, theta, matching, mesh.prev(h));
        }
    }
    (wedge / FRAC_PI_2).round() as i32
}

/// δ of crossing halfedge `c` from `face(c)` to the face beyond it.
fn residual_turning(mesh: &SurfaceMesh, transport: &EdgeData<f64>, theta: &FaceData<f64>, matching: &EdgeData<i32>, c: HalfedgeId) -> f64 {
    let (from, to) = (mesh.face(c).expect("interior edge"), mesh.face(mesh.twin(c)).expect("interior edge"));
    let (rho, sign) = directed_transport(mesh, transport, c);
    theta[to] - theta[from] - rho - (sign * matching[mesh.edge(c)]) as f64 * FRAC_PI_2
}

/// Changes the matching across the sector's feature edge its face is less
/// aligned with, so that the index of `v` drops by one quarter (q_v =
/// 4n_v − Σ sign·m over v's crossings, [`super::index`]); returns the edge.
fn open_sector(mesh: &SurfaceMesh, angles: &HalfedgeData<f64>, theta: &FaceData<f64>, matching: &mut EdgeData<i32>, sector: &[HalfedgeId]) -> EdgeId {
    let (first, last) = (sector[0], sector[sector.len() - 1]);
    let face = |h: HalfedgeId| mesh.face(h).expect("interior vertex");
    let misfit = |h: HalfedgeId| wrap_quarter(angles[h] - theta[face(h)]).abs();
    // The closing feature edge, seen from the sector's last face.
    let closing = mesh.prev(last);
    // Its crossing at v is the halfedge pointing into v.
    let into_v = if misfit(first) > misfit(closing) { mesh.twin(first) } else { closing };
    let edge = mesh.edge(into_v);
    matching[edge] += if mesh.edge_halfedge(edge) == into_v { 1 } else { -1 };
    edge
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{detect_features, FeatureOptions};
    use crate::field::frames::{angle_defects_from_positions, face_frames, halfedge_angles, transport_angles};
    use crate::field::index::tests::fan;
    use crate::field::index::{matchings, vertex_indices};
    use crate::mesh::{Vec3, VertexId};

    /// A flat disk fanned into 16 triangles of 22.5° around vertex 0, with
    /// two neighbouring spokes as feature edges, and a constant field (no
    /// turning anywhere): the one-triangle sector between the spokes has
    /// k = 0 and is opened, the other (337.5° → four quarters) is not; the
    /// centre's index drops from 0 to −1 (90° + 360° around it).
    #[test]
    fn a_narrow_sector_opens_to_a_quarter_turn() {
        let mesh = fan(16, 0.0);
        let options = FeatureOptions::default().with_user_edges(vec![[0, 1], [0, 2]], true);
        let features = detect_features(&mesh, &options).unwrap();
        let frames = face_frames(&mesh);
        let angles = halfedge_angles(&mesh, &frames);
        let transport = transport_angles(&mesh, &angles);
        // The x axis in every face's frame.
        let x = Vec3::new(1.0, 0.0, 0.0);
        let theta = FaceData::from_vec(mesh.faces().map(|f| wrap_quarter(x.dot(&frames[f][1]).atan2(x.dot(&frames[f][0])))).collect());
        let mut matching = matchings(&mesh, &transport, &theta);
        let defects = angle_defects_from_positions(&mesh);
        let centre = |m: &EdgeData<i32>| vertex_indices(&mesh, &angles, &transport, &theta, m, &defects).unwrap()[VertexId(0)];
        assert_eq!(centre(&matching), 0);
        let opened = open_collapsed_sectors(&mesh, &features, &angles, &transport, &theta, &mut matching);
        assert_eq!(opened.len(), 1);
        assert!(features.is_feature[opened[0]]);
        assert_eq!(centre(&matching), -1);
    }
}
