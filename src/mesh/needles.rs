//! Needles on a crease: a triangle with one edge much shorter than the
//! other two, where two near-duplicate vertices make a crease run twice.
//!
//! A tessellator can leave two near-duplicate vertices on a crease, one on
//! each face, joined by a short edge with a needle on either side of it
//! (block.obj's hole rims: duplicates 0.02–0.05 apart). Two shapes double
//! the crease:
//!
//! - *folded*: the needles lie between two copies of the crease, one
//!   through each duplicate, folded back onto one face (170° against it).
//!   Both ends of the doubled stretch read as corners (three sharp edges
//!   meet there);
//! - *kinked*: the crease runs through both duplicates and the short edge
//!   between them, which points backwards along it (a dihedral angle of
//!   50–60° between the two needles, which are too flat to be folded and
//!   have corners of 170–178°, under [`super::CAP_ANGLE`]). Both ends turn
//!   by nearly 180° and read as corners.
//!
//! Either way the closed rim breaks into fragments, those shorter than
//! [`FeatureOptions::min_curve_edges`](crate::features::FeatureOptions::min_curve_edges)
//! are dropped as noise, and the rim is no iso-line of the
//! parameterization. Collapsing the needle's short edge removes the needle
//! and its partner across that edge; the crease runs once, through the
//! surviving vertex.

use super::{HalfedgeId, IndexedMesh, SurfaceMesh, Vec3, VertexId};

/// Two faces meet in a fold when their normals are further apart than this
/// (a dihedral angle of 150°: a real knife edge is rarer than a fold, and
/// the needle test below makes the collapse local).
pub const FOLD_ANGLE: f64 = 150.0 * std::f64::consts::PI / 180.0;

/// A folded triangle is a needle when its shortest edge is below this
/// fraction of its second shortest.
pub const FOLDED_NEEDLE_RATIO: f64 = 0.25;

/// A triangle whose shortest edge is below this fraction of its second
/// shortest is a kinked needle when that edge is sharper than
/// [`KINK_ANGLE`]; stricter than [`FOLDED_NEEDLE_RATIO`] because a kink is
/// also what a real crease looks like where it meets a short edge.
pub const KINKED_NEEDLE_RATIO: f64 = 0.1;

/// The dihedral angle across a kinked needle's short edge (the default
/// feature angle: the short edge would be a sharp edge).
pub const KINK_ANGLE: f64 = 35.0 * std::f64::consts::PI / 180.0;

/// The faces around the removed vertex may turn by at most this much when
/// it moves onto the survivor.
const MAX_NORMAL_TURN: f64 = 30.0 * std::f64::consts::PI / 180.0;

/// The most a collapse may move the surface, as a fraction of the bounding
/// box diagonal: stage 0's deviation budget (`RetessOptions::max_deviation`).
/// block.obj's doubled rims move it by up to 0.09%; groups.obj's needles
/// are long kinks in a coarse fan whose collapse would move it by up to 1%
/// (2% after several nearby ones), which the quality report would then not
/// see, measuring against the collapsed mesh.
pub const MAX_COLLAPSE_DEVIATION: f64 = 0.001;

/// Passes over the faces at most (a collapse locks its neighbourhood for the
/// rest of its pass).
const MAX_PASSES: usize = 4;

/// The result of [`collapse_needles`].
#[derive(Clone, Debug)]
pub struct NeedleCollapse {
    pub mesh: SurfaceMesh,
    /// Number of edges collapsed (0: `mesh` is the input, unchanged).
    pub collapses: usize,
    /// Index in `mesh` of every input vertex; a removed vertex maps to the
    /// vertex it was merged into.
    pub new_index: Vec<u32>,
    /// The input vertex of every vertex of `mesh` (it keeps its position).
    pub kept: Vec<VertexId>,
}

impl NeedleCollapse {
    /// No collapse: `mesh` itself, every vertex kept.
    pub fn none(mesh: SurfaceMesh) -> Self {
        let n = mesh.vertex_count() as u32;
        NeedleCollapse { mesh, collapses: 0, new_index: (0..n).collect(), kept: (0..n).map(VertexId).collect() }
    }
}

/// `mesh` with the short edge of every folded needle ([`FOLD_ANGLE`],
/// [`FOLDED_NEEDLE_RATIO`]) and every kinked one ([`KINK_ANGLE`],
/// [`KINKED_NEEDLE_RATIO`]) collapsed onto one of its ends where that is safe: the
/// edge is interior and off the boundary, its ends share no neighbour but
/// the two apexes beside it (the link condition, so the result stays
/// manifold), and no face around the removed end turns by more than 30°.
/// The survivor keeps its position; it is the end that turns its faces
/// least, and a vertex with `fixed[v]` (the end of a user's feature edge) is
/// never removed.
pub fn collapse_needles(mesh: SurfaceMesh, fixed: &[bool], max_deviation: f64) -> NeedleCollapse {
    let mut current = NeedleCollapse::none(mesh);
    for _ in 0..MAX_PASSES {
        let merges = needle_merges(&current.mesh, |v| fixed[current.kept[v.0 as usize].0 as usize], max_deviation);
        if merges.is_empty() {
            break;
        }
        let Some(next) = apply_merges(&current.mesh, &merges) else { break };
        current = NeedleCollapse {
            collapses: current.collapses + merges.len(),
            new_index: current.new_index.iter().map(|&i| next.new_index[i as usize]).collect(),
            kept: next.kept.iter().map(|&v| current.kept[v.0 as usize]).collect(),
            mesh: next.mesh,
        };
    }
    current
}

/// One pass: (removed, survivor) pairs, no two touching the same
/// neighbourhood, so that every check holds for all of them together.
fn needle_merges(mesh: &SurfaceMesh, is_fixed: impl Fn(VertexId) -> bool, max_deviation: f64) -> Vec<(VertexId, VertexId)> {
    let normals = mesh.face_normals();
    let lengths = mesh.edge_lengths();
    let mut locked = vec![false; mesh.vertex_count()];
    let mut merges = Vec::new();
    for f in mesh.faces() {
        // The angle between this face's normal and the one across side `h`.
        let bend = |h: HalfedgeId| mesh.face(mesh.twin(h)).map_or(0.0, |g| normals[f].angle(&normals[g]));
        let mut by_length = mesh.face_halfedges(f);
        by_length.sort_by(|&a, &b| lengths[mesh.edge(a)].total_cmp(&lengths[mesh.edge(b)]));
        let short = by_length[0];
        let ratio = lengths[mesh.edge(short)] / lengths[mesh.edge(by_length[1])];
        let folded = ratio < FOLDED_NEEDLE_RATIO && by_length.iter().any(|&h| bend(h) > FOLD_ANGLE);
        let kinked = ratio < KINKED_NEEDLE_RATIO && bend(short) > KINK_ANGLE;
        if !(folded || kinked) {
            continue;
        }
        let (a, b) = (mesh.tail(short), mesh.head(short));
        if locked[a.0 as usize] || locked[b.0 as usize] || mesh.is_boundary_vertex(a) || mesh.is_boundary_vertex(b) {
            continue;
        }
        if !satisfies_link_condition(mesh, short) {
            continue;
        }
        let candidates = [(b, a), (a, b)].into_iter().filter(|&(removed, _)| !is_fixed(removed));
        let best = candidates
            .filter_map(|(removed, survivor)| collapse_effect(mesh, &normals, removed, survivor).map(|t| (t, removed, survivor)))
            .filter(|&(effect, _, _)| effect.turn < MAX_NORMAL_TURN && effect.deviation <= max_deviation)
            .map(|(effect, removed, survivor)| (effect.turn, removed, survivor))
            .min_by(|x, y| x.0.total_cmp(&y.0));
        if let Some((_, removed, survivor)) = best {
            for v in [removed, survivor].into_iter().chain(mesh.vertex_neighbors(removed)).chain(mesh.vertex_neighbors(survivor)) {
                locked[v.0 as usize] = true;
            }
            merges.push((removed, survivor));
        }
    }
    merges
}

/// The ends of `h` share exactly the two apexes of the faces beside it.
fn satisfies_link_condition(mesh: &SurfaceMesh, h: HalfedgeId) -> bool {
    let (a, b) = (mesh.tail(h), mesh.head(h));
    let apexes = [mesh.tail(mesh.prev(h)), mesh.tail(mesh.prev(mesh.twin(h)))];
    mesh.vertex_neighbors(a).filter(|&v| mesh.vertex_neighbors(b).any(|w| w == v)).all(|v| apexes.contains(&v))
}

/// What moving `removed` onto `survivor` does to the faces around it that
/// stay (those without `survivor`).
#[derive(Clone, Copy, Debug)]
struct CollapseEffect {
    /// The largest angle by which one of them turns.
    turn: f64,
    /// How far the removed vertex's old position lies from them: the most
    /// the surface moves (it is piecewise linear, and every other vertex
    /// stays).
    deviation: f64,
}

/// The [`CollapseEffect`] of moving `removed` onto `survivor`; `None` when
/// a face would become degenerate.
fn collapse_effect(
    mesh: &SurfaceMesh,
    normals: &super::FaceData<Vec3>,
    removed: VertexId,
    survivor: VertexId,
) -> Option<CollapseEffect> {
    let p = mesh.positions();
    let mut effect = CollapseEffect { turn: 0.0, deviation: f64::INFINITY };
    for f in mesh.vertex_faces(removed) {
        let corners = mesh.face_vertices(f);
        if corners.contains(&survivor) {
            continue;
        }
        let moved = corners.map(|v| if v == removed { p[survivor] } else { p[v] });
        let [x, y, z] = moved;
        let normal = (y - x).cross(&(z - x)).try_normalize(1e-300)?;
        effect.turn = effect.turn.max(normal.angle(&normals[f]));
        let closest = crate::quad::closest_on_triangle(&p[removed], &moved);
        effect.deviation = effect.deviation.min((closest - p[removed]).norm());
    }
    // No face stays: the removed vertex's fan was only the two needles.
    if effect.deviation.is_infinite() {
        effect.deviation = (p[removed] - p[survivor]).norm();
    }
    Some(effect)
}

/// `mesh` with every `(removed, survivor)` pair merged and the removed
/// vertices dropped; `None` if the result is not a valid mesh (a new
/// triangle collinear to rounding), and the caller keeps what it had.
fn apply_merges(mesh: &SurfaceMesh, merges: &[(VertexId, VertexId)]) -> Option<NeedleCollapse> {
    let mut target: Vec<u32> = (0..mesh.vertex_count() as u32).collect();
    for &(removed, survivor) in merges {
        target[removed.0 as usize] = survivor.0;
    }
    let mut new_index = vec![u32::MAX; mesh.vertex_count()];
    let mut kept = Vec::new();
    for v in mesh.vertices() {
        if target[v.0 as usize] == v.0 {
            new_index[v.0 as usize] = kept.len() as u32;
            kept.push(v);
        }
    }
    for v in mesh.vertices() {
        new_index[v.0 as usize] = new_index[target[v.0 as usize] as usize];
    }
    let triangles = mesh
        .connectivity()
        .triangles()
        .into_iter()
        .map(|t| t.map(|v| new_index[v as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .collect();
    let positions = kept.iter().map(|&v| mesh.positions()[v]).map(|x| [x.x, x.y, x.z]).collect();
    let mesh = SurfaceMesh::new(&IndexedMesh { positions, triangles }).ok()?;
    Some(NeedleCollapse { mesh, collapses: merges.len(), new_index, kept })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{detect_features, FeatureOptions};
    use crate::mesh::dihedral_angles;

    /// A crease along the x axis from A (0) to B (1) between a top face
    /// (z = 0, towards +y, apex T = 2) and a side face (y = 0, towards −z,
    /// apex S = 3). It runs twice: through P (4) on the crease and through
    /// its near-duplicate Q (5), 0.02 away and just inside the solid, with
    /// the needles P-A-Q and Q-B-P between the copies folded back against
    /// the top face. After P–Q collapses the crease is A-P-B alone.
    fn doubled_crease() -> SurfaceMesh {
        SurfaceMesh::new(&IndexedMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [1.0, 0.0, -1.0],
                [1.0, 0.0, 0.0],
                [1.0, 0.02, -0.002],
            ],
            triangles: vec![[0, 4, 2], [4, 1, 2], [4, 0, 5], [5, 1, 4], [5, 0, 3], [1, 5, 3]],
        })
        .unwrap()
    }

    fn interior_sharp_edges(mesh: &SurfaceMesh) -> usize {
        let f = detect_features(mesh, &FeatureOptions::default().with_min_curve_edges(0)).unwrap();
        mesh.edges().filter(|&e| f.is_feature[e] && !mesh.is_boundary_edge(e)).count()
    }

    fn largest_dihedral(mesh: &SurfaceMesh) -> f64 {
        dihedral_angles(mesh.connectivity(), &mesh.face_normals()).iter().fold(0.0, |m, (_, &d)| f64::max(m, d))
    }

    #[test]
    fn a_folded_needle_on_a_crease_is_collapsed_and_the_crease_runs_once() {
        let mesh = doubled_crease();
        assert_eq!(interior_sharp_edges(&mesh), 4);
        assert!(largest_dihedral(&mesh) > FOLD_ANGLE);
        let collapsed = collapse_needles(mesh, &[false; 6], f64::INFINITY);
        assert_eq!(collapsed.collapses, 1);
        assert_eq!((collapsed.mesh.vertex_count(), collapsed.mesh.face_count()), (5, 4));
        assert_eq!(interior_sharp_edges(&collapsed.mesh), 2);
        assert!(largest_dihedral(&collapsed.mesh) < FOLD_ANGLE);
        // Q survives (moving P onto it turns the top faces by 0.2°, moving
        // Q onto P the side faces by 1.2°); every vertex maps onto a kept
        // one, and kept vertices keep their place.
        assert_eq!(collapsed.new_index[5], collapsed.new_index[4]);
        for (new, &old) in collapsed.kept.iter().enumerate() {
            assert_eq!(collapsed.new_index[old.0 as usize], new as u32);
            assert_eq!(collapsed.mesh.positions()[VertexId(new as u32)], doubled_crease().positions()[old]);
        }
        assert_eq!(collapsed.kept[collapsed.new_index[4] as usize], VertexId(5));
    }

    /// A tent with its ridge L (4) – P (0) – Q (1) – R (5) along the x axis
    /// (53° across it); P–Q is 0.03 long, between the needles P-Q-A and
    /// Q-P-B. The short ridge edge collapses (a real crease through a short
    /// edge loses nothing: the ridge stays straight) and a fan of four
    /// faces around one vertex is left.
    #[test]
    fn a_kinked_needle_is_collapsed() {
        let h = 0.5;
        let mesh = SurfaceMesh::new(&IndexedMesh {
            positions: vec![[0.985, 0.0, 0.0], [1.015, 0.0, 0.0], [1.0, 1.0, h], [1.0, -1.0, h], [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
            triangles: vec![[0, 1, 2], [1, 0, 3], [1, 5, 2], [0, 2, 4], [0, 4, 3], [1, 3, 5]],
        })
        .unwrap();
        let ridge = crate::features::find_edge(&mesh, 0, 1).unwrap();
        assert!(dihedral_angles(mesh.connectivity(), &mesh.face_normals())[ridge] > KINK_ANGLE);
        assert!(largest_dihedral(&mesh) < FOLD_ANGLE, "kinked, not folded");
        let collapsed = collapse_needles(mesh, &[false; 6], f64::INFINITY);
        assert_eq!(collapsed.collapses, 1);
        assert_eq!((collapsed.mesh.vertex_count(), collapsed.mesh.face_count()), (5, 4));
        assert_eq!(collapsed.new_index[0], collapsed.new_index[1]);
    }

    /// Moving P onto Q moves the surface by P's distance to Q's new fan
    /// (about 0.02, Q's offset from the crease): a budget below that keeps
    /// the needle, one above it collapses it.
    #[test]
    fn a_collapse_that_would_move_the_surface_too_far_is_not_made() {
        assert_eq!(collapse_needles(doubled_crease(), &[false; 6], 0.01).collapses, 0);
        assert_eq!(collapse_needles(doubled_crease(), &[false; 6], 0.03).collapses, 1);
    }

    #[test]
    fn a_fixed_vertex_survives_and_a_clean_mesh_comes_back_unchanged() {
        let mut fixed = [false; 6];
        fixed[4] = true;
        let collapsed = collapse_needles(doubled_crease(), &fixed, f64::INFINITY);
        assert_eq!(collapsed.collapses, 1);
        assert_eq!(collapsed.kept[collapsed.new_index[5] as usize], VertexId(4));
        let triangles = collapsed.mesh.connectivity().triangles();
        let again = collapse_needles(collapsed.mesh, &[false; 5], f64::INFINITY);
        assert_eq!((again.collapses, again.mesh.connectivity().triangles()), (0, triangles));
        assert_eq!(again.new_index, (0..5).collect::<Vec<u32>>());
    }
}
