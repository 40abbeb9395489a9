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
//!
//! Left there, the cone of a quarter less sits on a crease, usually a
//! straight one: its sector on the opened side turns by π/2 in the map while
//! it is flat on the surface, and the single quad left in it has a corner of
//! nearly 180° (fandisk: scaled Jacobian 0.003). So the same quarter is also
//! added along the shortest path of non-feature edges from that end into
//! the open surface, staying in the sector it entered by at every curve
//! vertex it passes. At each vertex on the way the two changes cancel, the
//! bent sector gets its quarter back, and the cone lands at the path's end,
//! an ordinary vertex of valence 3 off every curve (in a narrow wedge: a
//! zigzag across it to where it is wide enough to hold such a vertex).
//!
//! The path cannot be sent out of the opened sector instead. Which sector
//! at the far end bends is not chosen here: the parameterization reads a
//! feature edge's iso coordinate on the side whose cross is better aligned
//! with it (`param::iso_assignment`), which for the edge chosen above is
//! the side away from the sector, so the sector that bends at the far end
//! is the one on the opened side. A quarter put into the other sector there
//! would leave that one bent and bend a second one; a path that crosses to
//! the other side of a crease at a curve vertex would bend the sectors it
//! leaves and enters. Nor can the other bounding edge be taken to send the
//! path elsewhere: the sector's face is aligned with that edge, as the face
//! across it is, so which side the iso coordinate is read on would be a tie
//! and the sector might not open at all. So the cone always lands in the
//! patch of the opened sector, near its tip where the wedge is narrowest.
//! Asking for more room there (the end's whole one-ring off the curves, or
//! one to two edge lengths to every curve) was tried on fandisk's 21.6°
//! wedge and moved its quads both ways (min scaled Jacobian 0.315 with the
//! shortest path, 0.109, −0.254 and 0.329 with those rules; the
//! re-tessellated fandisk kept its folds under every rule, which come from
//! the rounding elsewhere), so the shortest path is kept.

use super::frames::{corner_angle, directed_transport, wrap_quarter};
use crate::features::Features;
use crate::mesh::{EdgeData, EdgeId, FaceData, HalfedgeData, HalfedgeId, SurfaceMesh, VertexData};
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
    for v in mesh.vertices() {
        if mesh.is_boundary_vertex(v) {
            continue;
        }
        let fan: Vec<HalfedgeId> = mesh.outgoing(v).collect();
        let sharp: Vec<HalfedgeId> = fan.iter().copied().filter(|&h| features.is_feature[mesh.edge(h)]).collect();
        if sharp.len() < 2 {
            continue;
        }
        for &start in &sharp {
            let faces = sector_starting_at(mesh, features, start);
            if sector_quarters(mesh, transport, theta, matching, &faces) == 0 {
                changed.push(open_sector(mesh, features, angles, theta, matching, &faces));
            }
        }
    }
    changed
}

/// The sector of an interior vertex that starts at its outgoing feature
/// halfedge `start`: `start` and the outgoing halfedges CCW after it up to
/// (not including) the next feature edge; their faces are the sector's.
fn sector_starting_at(mesh: &SurfaceMesh, features: &Features, start: HalfedgeId) -> Vec<HalfedgeId> {
    let mut sector = vec![start];
    let mut h = turn_ccw(mesh, start);
    while h != start && !features.is_feature[mesh.edge(h)] {
        sector.push(h);
        h = turn_ccw(mesh, h);
    }
    sector
}

/// k_s of the sector of `tail(h)` whose faces include `face(h)`, for an
/// outgoing non-feature halfedge `h`; `None` when `tail(h)` is on the
/// boundary or on no feature edge (it has no sectors).
pub(super) fn quarters_of_sector_holding(
    mesh: &SurfaceMesh,
    features: &Features,
    transport: &EdgeData<f64>,
    theta: &FaceData<f64>,
    matching: &EdgeData<i32>,
    h: HalfedgeId,
) -> Option<i32> {
    if mesh.is_boundary_vertex(mesh.tail(h)) {
        return None;
    }
    let mut start = h;
    while !features.is_feature[mesh.edge(start)] {
        start = turn_cw(mesh, start);
        if start == h {
            return None;
        }
    }
    Some(sector_quarters(mesh, transport, theta, matching, &sector_starting_at(mesh, features, start)))
}

/// The next outgoing halfedge CCW around `tail(h)` (across `face(h)`).
fn turn_ccw(mesh: &SurfaceMesh, h: HalfedgeId) -> HalfedgeId {
    mesh.twin(mesh.prev(h))
}

/// The next outgoing halfedge CW around `tail(h)`.
fn turn_cw(mesh: &SurfaceMesh, h: HalfedgeId) -> HalfedgeId {
    mesh.next(mesh.twin(h))
}

/// Moves one quarter of index from `head(h)` to `tail(h)` by changing the
/// matching of h's edge by one (q_v = 4n_v − Σ sign·m over v's crossings,
/// [`super::index`]; an interior edge is a crossing at both ends, with
/// opposite signs, so Σ q_v is unchanged).
pub(super) fn move_quarter_towards_tail(mesh: &SurfaceMesh, matching: &mut EdgeData<i32>, h: HalfedgeId) {
    let e = mesh.edge(h);
    matching[e] += if mesh.edge_halfedge(e) == h { 1 } else { -1 };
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
/// 4n_v − Σ sign·m over v's crossings, [`super::index`]), and along the
/// path that moves the compensating cone off the curves (module docs);
/// returns the feature edge.
fn open_sector(mesh: &SurfaceMesh, features: &Features, angles: &HalfedgeData<f64>, theta: &FaceData<f64>, matching: &mut EdgeData<i32>, sector: &[HalfedgeId]) -> EdgeId {
    let (first, last) = (sector[0], sector[sector.len() - 1]);
    let face = |h: HalfedgeId| mesh.face(h).expect("interior vertex");
    let misfit = |h: HalfedgeId| wrap_quarter(angles[h] - theta[face(h)]).abs();
    // The closing feature edge, seen from the sector's last face.
    let closing = mesh.prev(last);
    // Its crossing at v is the halfedge pointing into v.
    let into_v = if misfit(first) > misfit(closing) { mesh.twin(first) } else { closing };
    let edge = mesh.edge(into_v);
    let onward = path_off_the_curves(mesh, features, into_v, into_v == closing);
    for h in std::iter::once(into_v).chain(onward) {
        move_quarter_towards_tail(mesh, matching, h);
    }
    edge
}

/// How many edges from a curve the cone of an opened sector may be put.
const MAX_CONE_PATH_EDGES: usize = 12;

/// The halfedges, each pointing back towards `w = tail(into_v)`, of the
/// shortest path of non-feature edges from `w` to a vertex off every
/// feature curve that starts in `w`'s sector on the opened side (CCW from
/// `into_v` when `ccw`, else CW) and leaves every vertex it passes in the
/// sector it entered by; empty when there is none within
/// [`MAX_CONE_PATH_EDGES`].
///
/// Every path edge is a 90° misfit between the field and the map's chart,
/// hence the shortest path and the cap (module docs for why the path).
fn path_off_the_curves(mesh: &SurfaceMesh, features: &Features, into_v: HalfedgeId, ccw: bool) -> Vec<HalfedgeId> {
    let is_feature = |h: HalfedgeId| features.is_feature[mesh.edge(h)] || mesh.is_boundary_halfedge(h) || mesh.is_boundary_halfedge(mesh.twin(h));
    // The outgoing non-feature halfedges met turning from `from` (excluded) until a feature edge.
    let sector_from = |from: HalfedgeId, turn: fn(&SurfaceMesh, HalfedgeId) -> HalfedgeId, out: &mut Vec<HalfedgeId>| {
        let mut h = turn(mesh, from);
        while !is_feature(h) && h != from {
            out.push(h);
            h = turn(mesh, h);
        }
    };
    // `is_feature` counts boundary edges, so this excludes boundary vertices too.
    let off_curves = |x| mesh.outgoing(x).all(|h| !is_feature(h));
    // toward_w[x]: the halfedge from x to the vertex it was reached from.
    let mut toward_w: VertexData<Option<HalfedgeId>> = VertexData::filled(mesh.vertex_count(), None);
    let w = mesh.tail(into_v);
    let mut layer = Vec::new();
    sector_from(into_v, if ccw { turn_ccw } else { turn_cw }, &mut layer);
    for _ in 0..MAX_CONE_PATH_EDGES {
        let mut next_layer = Vec::new();
        for &h in &layer {
            let x = mesh.head(h);
            if x == w || toward_w[x].is_some() {
                continue;
            }
            toward_w[x] = Some(mesh.twin(h));
            if off_curves(x) {
                let mut path = Vec::new();
                let mut at = x;
                while let Some(back) = toward_w[at] {
                    path.push(back);
                    at = mesh.head(back);
                }
                return path;
            }
            // x lies on a curve: stay in the sector the path came in by.
            sector_from(mesh.twin(h), turn_ccw, &mut next_layer);
            sector_from(mesh.twin(h), turn_cw, &mut next_layer);
        }
        layer = next_layer;
    }
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{detect_features, FeatureOptions};
    use crate::field::frames::{angle_defects_from_positions, face_frames, halfedge_angles, transport_angles};
    use crate::field::index::tests::fan;
    use crate::field::index::{matchings, vertex_indices};
    use crate::mesh::{IndexedMesh, Vec3, VertexData, VertexId};

    /// Opens the collapsed sectors of a flat `mesh` with the user feature
    /// `edges` under a constant field (the x axis everywhere, no turning):
    /// the features, the opened edges and the indices before and after.
    fn open_under_constant_field(mesh: &SurfaceMesh, edges: Vec<[u32; 2]>) -> (Features, Vec<EdgeId>, VertexData<i32>, VertexData<i32>) {
        let features = detect_features(mesh, &FeatureOptions::default().with_user_edges(edges, true)).unwrap();
        let frames = face_frames(mesh);
        let angles = halfedge_angles(mesh, &frames);
        let transport = transport_angles(mesh, &angles);
        let x = Vec3::new(1.0, 0.0, 0.0);
        let theta = FaceData::from_vec(mesh.faces().map(|f| wrap_quarter(x.dot(&frames[f][1]).atan2(x.dot(&frames[f][0])))).collect());
        let mut matching = matchings(mesh, &transport, &theta);
        let defects = angle_defects_from_positions(mesh);
        let indices = |m: &EdgeData<i32>| vertex_indices(mesh, &angles, &transport, &theta, m, &defects).unwrap();
        let before = indices(&matching);
        let opened = open_collapsed_sectors(mesh, &features, &angles, &transport, &theta, &mut matching);
        (features, opened, before, indices(&matching))
    }

    /// A flat disk fanned into 16 triangles of 22.5° around vertex 0, with
    /// two neighbouring spokes as feature edges: the one-triangle sector
    /// between the spokes has k = 0 and is opened, the other (337.5° → four
    /// quarters) is not; the centre's index drops from 0 to −1 (90° + 360°
    /// around it). The spokes end on the boundary, so the compensating cone
    /// stays there.
    #[test]
    fn a_narrow_sector_opens_to_a_quarter_turn() {
        let mesh = fan(16, 0.0);
        let (features, opened, before, after) = open_under_constant_field(&mesh, vec![[0, 1], [0, 2]]);
        assert_eq!(before[VertexId(0)], 0);
        assert_eq!(opened.len(), 1);
        assert!(features.is_feature[opened[0]]);
        assert_eq!(after[VertexId(0)], -1);
    }

    /// A 9×9 grid squashed to half height, so that its diagonals make 26.6°
    /// with its rows, with two creases from the centre to the boundary: along
    /// the row and along the diagonal. Opening the wedge between them leaves
    /// the compensating cone (+1) at an interior vertex off both creases, not
    /// at the crease vertex next to the centre, and every crease vertex keeps
    /// index 0.
    #[test]
    fn the_cone_an_opened_sector_leaves_moves_off_the_curves() {
        let id = |i: i32, j: i32| ((i + 4) * 9 + (j + 4)) as u32;
        let positions = (-4..=4).flat_map(|i| (-4..=4).map(move |j| [i as f64, 0.5 * j as f64, 0.0])).collect();
        let triangles = (-4..4)
            .flat_map(|i| (-4..4).flat_map(move |j| [[id(i, j), id(i + 1, j), id(i + 1, j + 1)], [id(i, j), id(i + 1, j + 1), id(i, j + 1)]]))
            .collect();
        let mesh = SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap();
        let creases = (0..4).flat_map(|k| [[id(k, 0), id(k + 1, 0)], [id(k, k), id(k + 1, k + 1)]]).collect();
        let (features, opened, before, after) = open_under_constant_field(&mesh, creases);
        assert_eq!(opened.len(), 1);
        let interior_cones = |q: &VertexData<i32>| -> Vec<(VertexId, i32)> {
            mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v) && q[v] != 0).map(|v| (v, q[v])).collect()
        };
        assert!(interior_cones(&before).is_empty());
        let cones = interior_cones(&after);
        assert_eq!(cones.len(), 2, "{cones:?}");
        assert!(cones.contains(&(VertexId(id(0, 0)), -1)), "{cones:?}");
        let &(moved, quarter) = cones.iter().find(|c| c.0 != VertexId(id(0, 0))).unwrap();
        assert_eq!(quarter, 1);
        assert!(mesh.outgoing(moved).all(|h| !features.is_feature[mesh.edge(h)]), "the cone {moved:?} is on a crease");
    }
}
