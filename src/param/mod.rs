//! Stage 4b–5 — the feature-aligned seamless integer-grid parameterization
//! (paper §3.3–§3.4, pipeline steps 2–4).
//!
//! ```text
//!  cross field θ ─► period jumps, indices ─► cones ─► cut (crate::cut) ─► comb θ̃
//!  Ricci u ──────► conformal lengths ─► immersion (layout) ─► CG start value
//!  θ̃, e^u, scale ─► Poisson + seam/feature/gauge constraints ─► continuous uv
//!                 ─► greedy rounding (MIQ) ─► fold-free path / barrier ─► integer-grid map
//! ```
//!
//! 1. **Cones and cut.** The period jumps of the field across every edge
//!    and its index at every vertex are recomputed from the face angles
//!    ([`comb`]), so that the cones, the cut and the combing agree by
//!    construction. The cut ([`crate::cut`]) runs through every cone.
//! 2. **Combing.** A rotation index per face makes the field consistent
//!    across every uncut edge (paper: the new cross field F̃ on the
//!    parameter domain); what remains on a seam edge is its rotation
//!    `R^k`, with `uv_B = R^k·uv_A + t` from `face(h)`'s chart to `face(twin h)`'s.
//! 3. **Immersion** ([`layout`]): see "Design choice" below.
//! 4. **Poisson** ([`poisson`]): Σ_t A_t |∇(u,v) − s_t F̃_t|² (MIQ's energy,
//!    whose normal equations are the paper's `L f = div F`) under the seam
//!    constraints `x_B = R^k x_A + t`, the feature constraints of paper
//!    Eq. 9 (as hard constraints: u or v constant along each feature and
//!    boundary edge, whichever the field is aligned with there) and a gauge
//!    point, all eliminated ([`constraints`]) to a reduced SPD system.
//! 5. **Quantization** ([`quantize`]): the free integer variables
//!    (translations, cone coordinates, iso-values) are rounded greedily one
//!    at a time, least energy increase first, each rounding updating the
//!    others exactly as a re-solve would (Bommes, Zimmer, Kobbelt 2009, §4,
//!    done by sequential conditioning on one factorization); a rounding that
//!    would make two nearby cones coincide, or put a cone on a nearby
//!    feature iso-line, goes to the other neighbouring integer
//!    ([`quantize::CollisionGuard`]). Rounded values are substituted as
//!    constants and the map solved once more, so the integer constraints
//!    hold exactly in the final map.
//! 6. **Fold-free rounding** ([`injective`]): where that map folds (or a
//!    one-ring winds wrongly), it is reached instead from the continuous
//!    solution along a path on which a barrier energy keeps every face
//!    positive; folds still left are opened by the ε-regularized barrier
//!    over a region around them, then by single-vertex moves into their
//!    one-ring kernels ([`untangle`]). All of these move only real
//!    variables, so every constraint stays exact.
//!
//! **Target map and grid density.** The Ricci metric `e^{u}|dx|` is flat, so
//! its developing map has `|∇φ| = e^{u}`: where `u` is large the flat picture
//! is stretched and more grid cells land on the same surface area. The
//! target Jacobian of face `t` is therefore `J_t = (s/ρ)·R(−θ̃_t)·A_t`, with
//! `A_t` the linear map from the 3D triangle to the same triangle with the
//! flat metric's lengths `e^{(u_i+u_j)/2} l̄_ij` (paper §3.2), `R(−θ̃_t)`
//! turning the combed cross onto the u and v axes, `ρ` the area-weighted RMS
//! of `√det A_t` (so the mean density is `s`), and the global
//! `s = sqrt(target_faces / area)` or `1 / edge_length`. Using the whole map
//! `A_t` rather than its scale `e^{ū_t}` alone puts the exact cone angles of
//! the flat metric into the target around every cone (measured: fewer folds
//! at valence-5 cones on fandisk).
//!
//! # Design choice: the immersion
//!
//! The Ricci flow's final metric lives on its own intrinsic Delaunay
//! triangulation (same vertices, possibly flipped edges). The cut, the seams
//! and the parameterization are all on the *input* triangulation (the quad
//! extraction needs uv per input corner), so we do **not** lay out the
//! intrinsic triangulation: its cut would run along intrinsic edges that are
//! not input edges, and an input triangle could straddle it. Instead the
//! immersion unfolds the input triangles with the conformal lengths
//! `e^{(u_i+u_j)/2}·l̄_ij` (the vertex scaling of paper §3.2, which *is* the
//! flat metric wherever no flip happened) breadth-first across uncut edges.
//! Where flips happened the result is only approximately isometric; that is
//! fine because the immersion serves as the starting value of the Poisson
//! solve (paper §4, Fig. 9), while the Poisson solve itself — not the
//! immersion — is what makes the map seamless and feature aligned. The
//! conformal factors enter the Poisson energy directly through `s_t`.

pub mod cg;
pub mod comb;
pub mod constraints;
pub mod injective;
pub mod layout;
pub mod poisson;
pub mod quantize;
pub mod sizing;
pub mod untangle;
mod transition;

pub use transition::Transition;

use crate::cut::{cut_to_disk, CutGraph, CutMesh};
use crate::error::Error;
use crate::features::Features;
use crate::field::CrossField;
use crate::ricci::ConformalMetric;
use crate::mesh::{
    angle_defects, corner_angles, EdgeData, EdgeId, FaceData, FaceId, HalfedgeData, HalfedgeId, SurfaceMesh, VertexData,
    VertexId,
};
use cg::{conjugate_gradient, CgTrace};
use crate::clock::Stopwatch;
use comb::{FaceFrames, wrap};
use constraints::Eliminator;
use poisson::{all_values, assemble, rotate, rotation, DirectSolver, FaceTerms};
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;

/// How the parameterization is computed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ParamOptions {
    /// Target number of quads (the parameter-domain area in grid cells).
    /// Default `None`: the input's vertex count. Must be ≥ 1.
    pub target_faces: Option<usize>,
    /// Target quad edge length in model units; overrides `target_faces`.
    /// Default `None`. Must be > 0.
    pub edge_length: Option<f64>,
    /// Round translations, cones and iso-values to integers. Default true.
    pub quantize: bool,
    /// Unused since rounding is done by sequential conditioning on one
    /// factorization ([`quantize`]); kept so existing callers still build. Default 8.
    pub rounding_batches: usize,
    /// Maximum stiffening iterations to remove flipped triangles (before the
    /// local fold removal). Default 0: measured on the shared meshes, the
    /// global re-solves with stiffened faces undo as many folds as they fix.
    pub stiffening_iterations: usize,
    /// Maximum Gauss–Seidel sweeps of the local fold removal after
    /// stiffening ([`untangle`]). Default 60; 0 turns it off.
    pub untangle_sweeps: usize,
    /// Also run the CG comparison of paper Fig. 9 (Ricci start vs zero start).
    /// Default false.
    pub compare_cg: bool,
    /// Relative residual at which the CG comparison stops. Default 1e-8.
    pub cg_tolerance: f64,
}

impl ParamOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: ParamOptions = ParamOptions {
        target_faces: None,
        edge_length: None,
        quantize: true,
        rounding_batches: 8,
        stiffening_iterations: 0,
        untangle_sweeps: 60,
        compare_cg: false,
        cg_tolerance: 1e-8,
    };
    /// Sets [`Self::target_faces`].
    pub fn with_target_faces(mut self, faces: usize) -> Self {
        self.target_faces = Some(faces);
        self
    }
    /// Sets [`Self::edge_length`].
    pub fn with_edge_length(mut self, length: f64) -> Self {
        self.edge_length = Some(length);
        self
    }
    /// Sets [`Self::quantize`].
    pub fn with_quantize(mut self, quantize: bool) -> Self {
        self.quantize = quantize;
        self
    }
    /// Sets [`Self::rounding_batches`].
    pub fn with_rounding_batches(mut self, batches: usize) -> Self {
        self.rounding_batches = batches;
        self
    }
    /// Sets [`Self::stiffening_iterations`].
    pub fn with_stiffening_iterations(mut self, iterations: usize) -> Self {
        self.stiffening_iterations = iterations;
        self
    }
    /// Sets [`Self::compare_cg`].
    pub fn with_compare_cg(mut self, compare: bool) -> Self {
        self.compare_cg = compare;
        self
    }
}

impl Default for ParamOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A cone of the cross field (an interior vertex of non-zero index).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Cone {
    /// The vertex.
    pub vertex: VertexId,
    /// Index in quarter turns (+1: valence 3, −1: valence 5).
    pub index_quarters: i32,
}

/// One feature (or boundary) edge seen from one of its faces: which
/// coordinate is constant along it in that face's chart, and its value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IsoEdge {
    /// Index into [`Features::curves`].
    pub curve: usize,
    /// The edge.
    pub edge: EdgeId,
    /// The face whose chart is meant.
    pub face: FaceId,
    /// 0: `u` is constant along the edge; 1: `v` is.
    pub coordinate: u8,
    /// The constant value (an integer after quantization).
    pub value: f64,
}

/// Milliseconds per sub-step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ParamTimings {
    /// Period jumps, indices, cut graph and cut mesh.
    pub cut_ms: f64,
    /// Combing and the immersion.
    pub layout_ms: f64,
    /// Building constraints and the first continuous solve.
    pub solve_ms: f64,
    /// Rounding, its re-solve and the fold-free path to the rounded map.
    pub quantize_ms: f64,
    /// Removing the folds left: stiffening (off by default), the barrier
    /// over a region around them, single-vertex moves.
    pub stiffen_ms: f64,
    /// Everything, including the CG comparison.
    pub total_ms: f64,
}

/// The CG comparison of paper Fig. 9 on the continuous reduced system.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CgComparison {
    /// Started from the Ricci-flow immersion (rotated and scaled onto the
    /// field, projected onto the constraints).
    pub ricci_start: CgTrace,
    /// Started from zero.
    pub zero_start: CgTrace,
    /// Error of the Ricci start in the energy norm, ‖x₀ − x*‖_K / ‖x*‖_K
    /// (x* the direct solution; the zero start's is 1 by definition): the
    /// quantity CG minimizes, so below 1 means a head start.
    pub ricci_start_error: f64,
    /// Iterations each start needs to reach the relative residuals of
    /// [`CG_MILESTONES`] (`None`: not reached).
    pub milestones: Vec<CgMilestone>,
}

/// Iterations of both starts to one relative residual.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct CgMilestone {
    /// Relative residual ‖b − Kx‖/‖b‖.
    pub tolerance: f64,
    /// Iterations from the Ricci start.
    pub ricci_start: Option<usize>,
    /// Iterations from zero.
    pub zero_start: Option<usize>,
}

/// The relative residuals at which [`CgComparison::milestones`] are taken:
/// the Ricci start's advantage is large at the accuracy a viewer or a
/// rounding step needs and shrinks to a few percent of the iterations at
/// 1e-10 (CG's rate does not depend on the start, only its head start does).
pub const CG_MILESTONES: [f64; 4] = [1e-2, 1e-3, 1e-4, 1e-6];

/// ‖x − y‖_K = √((x − y)ᵀ K (x − y)).
fn energy_norm_distance(k: &sprs::CsMat<f64>, x: &[f64], y: &[f64]) -> f64 {
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let mut kd = vec![0.0; d.len()];
    crate::sparse::symmetric_multiply(k, &d, &mut kd);
    crate::sparse::dot(&d, &kd).max(0.0).sqrt()
}

/// What [`Parameterization::measure`] finds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ParamChecks {
    /// Faces whose uv triangle has signed area ≤ 0.
    pub flipped_triangles: usize,
    /// Interior vertices whose uv corner angles do not add up to 2π − q·π/2
    /// (q the cone index, 0 elsewhere): the one-ring covers the plane more or
    /// less than once, a fold that no signed area shows.
    pub winding_errors: usize,
    /// Max over seam corners of |uv_B − (R^k uv_A + t)|, and over uncut edges of |uv_B − uv_A|.
    pub seam_error: f64,
    /// Max distance to the nearest integer of translations, cone uv and iso-values.
    pub integer_error: f64,
    /// Max over iso edges of |uv[c] − value| at both ends.
    pub feature_error: f64,
    /// Area-weighted mean of σ1/σ2 − 1 (clamped at 1000 per face) over unflipped faces (0: conformal).
    pub angle_distortion_mean: f64,
    /// Area-weighted mean of |ln(σ1σ2/ρ)|, ρ the mean area scale (0: equiareal).
    pub area_distortion_mean: f64,
}

/// Everything else the solve reports.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ParamDiagnostics {
    /// The checks of the final map.
    pub checks: ParamChecks,
    /// Global grid density `s` (grid cells per model unit).
    pub scale: f64,
    /// Number of integer variables that were rounded.
    pub rounded_variables: usize,
    /// Free variables of the first reduced system.
    pub free_variables: usize,
    /// Stiffening iterations done.
    pub stiffening_iterations: usize,
    /// Gauss–Seidel sweeps of the local fold removal.
    pub untangle_sweeps: usize,
    /// Flipped triangles of the continuous (unrounded) solution.
    pub flipped_continuous: usize,
    /// Flipped triangles after rounding and the fold-free path, before the
    /// remaining folds are removed.
    pub flipped_rounded: usize,
    /// Total length of the cut (input metric).
    pub cut_length: f64,
    /// Per sub-step times.
    pub timings: ParamTimings,
    /// The CG comparison, when asked for. The pipeline solves it on a
    /// component's first pass only and carries it to the pass it keeps.
    pub cg: Option<CgComparison>,
    /// The fold-free path from the continuous to the rounded map, when the
    /// rounded least-squares map folded ([`injective::round_by_homotopy`]).
    pub homotopy: Option<injective::HomotopyStats>,
    /// The barrier fold removal, when folds were left ([`injective::remove_folds`]).
    pub fold_removal: Option<injective::InjectiveStats>,
    /// Interior cones found here but not among the field's singularities, or
    /// vice versa (0 when both agree; set by [`parameterize`]).
    pub field_cone_mismatch: usize,
}

/// A seamless integer-grid map of the input mesh; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct Parameterization {
    /// uv of every face corner on the input mesh: `uv[h]` for an interior
    /// halfedge `h` is the corner at `tail(h)` in `face(h)`. Boundary halfedges: unused (0).
    pub uv: HalfedgeData<[f64; 2]>,
    /// Seam (cut) edges.
    pub is_seam: EdgeData<bool>,
    /// For every interior edge with `h = edge_halfedge(e)`: the map from
    /// `face(h)`'s chart to `face(twin(h))`'s. Identity on non-seam edges.
    pub transition: EdgeData<Transition>,
    /// The cones (interior vertices of non-zero field index).
    pub cones: Vec<Cone>,
    /// Per feature edge and side face: the constant coordinate and its value.
    pub iso_edges: Vec<IsoEdge>,
    /// The cut graph.
    pub cut: CutGraph,
    /// The cut mesh (corner → cut vertex, seams, disk connectivity).
    pub cut_mesh: CutMesh,
    /// The immersion: planar position of every cut-mesh vertex under the
    /// Ricci metric (before rotation and scaling onto the field).
    pub layout: Vec<[f64; 2]>,
    /// Diagnostics.
    pub diagnostics: ParamDiagnostics,
}

/// Computes the seamless integer-grid map from the cross field and the
/// Ricci flow's flat cone metric (the pipeline's stage 4–5); see the
/// [module docs](self). Uses the field's face angles and period jumps (the
/// singularities are recomputed from both with the same convention, so the
/// cut, the combing and the constraints agree exactly; the jumps are the
/// field's own because it opens collapsed feature sectors by one jump,
/// which rounding the angles would undo) and the metric's conformal factors `u`.
///
/// # Errors
/// As [`parameterize_with_angles`].
pub fn parameterize(
    mesh: &SurfaceMesh,
    features: &Features,
    field: &CrossField,
    metric: &ConformalMetric,
    options: &ParamOptions,
) -> Result<Parameterization, Error> {
    parameterize_refined(mesh, features, field, metric, options, None)
}

/// [`parameterize`] with the grid density of face `f` multiplied by
/// `refinement[f]` (see [`sizing::refinement_factors`]) before the density
/// is normalized to the requested number of quads: where a factor is above
/// 1 the quads are smaller, elsewhere slightly larger.
///
/// # Errors
/// As [`parameterize_with_angles`]; [`Error::InvalidOption`] if
/// `refinement` does not have one positive finite factor per face.
pub fn parameterize_refined(
    mesh: &SurfaceMesh,
    features: &Features,
    field: &CrossField,
    metric: &ConformalMetric,
    options: &ParamOptions,
    refinement: Option<&FaceData<f64>>,
) -> Result<Parameterization, Error> {
    if let Some(r) = refinement {
        if r.len() != mesh.face_count() || !r.iter().all(|(_, &x)| x.is_finite() && x > 0.0) {
            let message = format!("needs one positive finite factor per face ({} faces, {} factors)", mesh.face_count(), r.len());
            return Err(Error::InvalidOption { name: "refinement".into(), message });
        }
    }
    let mut p = parameterize_with_matchings(mesh, features, &field.angle, Some(&field.period_jump), &metric.u, options, refinement)?;
    let ours: Vec<VertexId> = p.cones.iter().map(|c| c.vertex).collect();
    let theirs: Vec<VertexId> =
        field.singularities.iter().filter(|s| !mesh.is_boundary_vertex(s.vertex)).map(|s| s.vertex).collect();
    p.diagnostics.field_cone_mismatch = ours.iter().filter(|v| !theirs.contains(v)).count()
        + theirs.iter().filter(|v| !ours.contains(v)).count();
    Ok(p)
}

/// Computes the parameterization from the parts of the upstream results it
/// needs: the cross field's face angles `theta` (in the frame
/// `e1 = unit(face_halfedge(f))`, `e2 = n × e1`) and the Ricci flow's
/// conformal factors `u` (`l_ij = e^{(u_i+u_j)/2} l̄_ij`; all zeros = the
/// input metric, which is plain MIQ).
///
/// # Errors
/// [`Error::InvalidOption`] for bad options or mismatched input sizes;
/// everything [`cut_to_disk`] and [`CutMesh::new`] report;
/// [`Error::NotConverged`] if a linear solve fails; [`Error::Internal`] if
/// the combed field is inconsistent on an uncut edge or the final map
/// breaks an exact constraint (bugs).
pub fn parameterize_with_angles(
    mesh: &SurfaceMesh,
    features: &Features,
    theta: &FaceData<f64>,
    u: &VertexData<f64>,
    options: &ParamOptions,
) -> Result<Parameterization, Error> {
    parameterize_with_matchings(mesh, features, theta, None, u, options, None)
}

/// [`parameterize_with_angles`] with the period jumps given (the cross
/// field's, which may differ from the rounded rotation where a feature
/// sector was opened) or, with `None`, rounded from `theta`.
fn parameterize_with_matchings(
    mesh: &SurfaceMesh,
    features: &Features,
    theta: &FaceData<f64>,
    given_jumps: Option<&EdgeData<u8>>,
    u: &VertexData<f64>,
    options: &ParamOptions,
    refinement: Option<&FaceData<f64>>,
) -> Result<Parameterization, Error> {
    let total = Stopwatch::start();
    check_inputs(mesh, features, theta, u, options)?;
    let mut timings = ParamTimings::default();

    // 1. Period jumps, indices, cones, cut.
    let watch = Stopwatch::start();
    let lengths = mesh.edge_lengths();
    let frames = FaceFrames::new(mesh, mesh.positions());
    let transport = comb::transport_angles(mesh, mesh.positions(), &frames);
    let (jump, residual) = comb::period_jumps(mesh, theta, &transport, given_jumps);
    let defects = angle_defects(mesh, &corner_angles(mesh, &lengths));
    let index = comb::vertex_indices(mesh, &defects, &residual);
    let cones: Vec<Cone> =
        mesh.vertices().filter(|&v| index[v] != 0).map(|v| Cone { vertex: v, index_quarters: index[v] }).collect();
    let cone_ids: Vec<VertexId> = cones.iter().map(|c| c.vertex).collect();
    let cut = cut_to_disk(mesh, &lengths, &cone_ids)?;
    let cut_mesh = CutMesh::new(mesh, &cut)?;
    timings.cut_ms = watch.elapsed_ms();

    // 2. Comb and lay out.
    let watch = Stopwatch::start();
    let (k_face, r_edge) = comb::comb(mesh, &jump, |e| !cut.is_cut[e] && !mesh.is_boundary_edge(e));
    if let Some(e) = mesh.edges().find(|&e| !cut.is_cut[e] && !mesh.is_boundary_edge(e) && r_edge[e] != 0) {
        return Err(Error::Internal { stage: "param", message: format!("combed field jumps across uncut edge {e}") });
    }
    let theta_combed = FaceData::from_vec(mesh.faces().map(|f| theta[f] + k_face[f] as f64 * FRAC_PI_2).collect());
    let face_lengths = layout::conformal_face_lengths(mesh, &lengths, u);
    let immersion = layout::immerse(&cut_mesh, &face_lengths);
    timings.layout_ms = watch.elapsed_ms();

    // 3. Energy terms and constraints.
    let watch = Stopwatch::start();
    let (terms, scale) = face_terms(mesh, &frames, &cut_mesh, &theta_combed, &face_lengths, options, refinement);
    let seam_rotation: Vec<u8> = cut_mesh.seams.iter().map(|s| (4 - r_edge[s.edge]) % 4).collect();
    let vertex_vars = 2 * cut_mesh.vertex_count();
    let mut elim = Eliminator::new(vertex_vars);
    let t_base = elim.len() as u32;
    for _ in 0..2 * cut_mesh.seams.len() {
        elim.add_variable(true);
    }
    for c in &cones {
        for h in mesh.outgoing(c.vertex).filter(|&h| !mesh.is_boundary_halfedge(h)) {
            let cv = cut_mesh.corner_vertex[h];
            elim.set_integer(2 * cv);
            elim.set_integer(2 * cv + 1);
        }
    }
    let mut iso_edges = iso_assignment(mesh, features, &frames, &theta_combed, &r_edge);
    let iso_vars: Vec<[u32; 2]> = iso_edges.iter().map(|iso| iso_variables(mesh, &cut_mesh, iso)).collect();
    for vars in &iso_vars {
        elim.set_integer(vars[0]);
        elim.set_integer(vars[1]);
    }
    // Gauge: one cone corner (or cut vertex 0) at the origin.
    let gauge = cones
        .first()
        .and_then(|c| mesh.outgoing(c.vertex).find(|&h| !mesh.is_boundary_halfedge(h)))
        .map(|h| cut_mesh.corner_vertex[h])
        .unwrap_or(0);
    elim.add_row(&[(2 * gauge, 1.0)], 0.0)?;
    elim.add_row(&[(2 * gauge + 1, 1.0)], 0.0)?;
    for (s, seam) in cut_mesh.seams.iter().enumerate() {
        let r = rotation(seam_rotation[s]);
        for end in 0..2 {
            let (a, b) = (seam.side_a[end], seam.side_b[end]);
            for c in 0..2 {
                // x_B,c − Σ_d R[c][d]·x_A,d − t_c = 0
                let row = [
                    (2 * b + c as u32, 1.0),
                    (2 * a, -r[c][0]),
                    (2 * a + 1, -r[c][1]),
                    (t_base + 2 * s as u32 + c as u32, -1.0),
                ];
                elim.add_row(&row, 0.0)?;
            }
        }
    }
    for vars in &iso_vars {
        elim.add_row(&[(vars[0], 1.0), (vars[1], -1.0)], 0.0)?;
    }
    let mut weights = FaceData::filled(mesh.face_count(), 1.0);
    let reduced = assemble(&terms, &mut elim, vertex_vars, &weights);
    let free_variables = reduced.free.len();
    let mut solver = DirectSolver::default();
    let mut y = solver.solve(&reduced)?;
    timings.solve_ms = watch.elapsed_ms();
    let flipped_continuous = {
        let values = all_values(&mut elim, &reduced, &y);
        mesh.faces().filter(|&f| signed_uv_area(&terms, &values, f) <= 0.0).count()
    };

    let cg = if options.compare_cg {
        let start = immersion_start(&cut_mesh, &immersion, &terms, &reduced, &seam_rotation, t_base);
        let ricci_start_error = energy_norm_distance(&reduced.matrix, &start, &y) / energy_norm_distance(&reduced.matrix, &vec![0.0; y.len()], &y);
        let max_iterations = (20 * reduced.rhs.len() + 1000).min(20_000);
        let mut from_ricci = start;
        let ricci_start = conjugate_gradient(&reduced.matrix, &reduced.rhs, &mut from_ricci, options.cg_tolerance, max_iterations);
        let mut from_zero = vec![0.0; reduced.rhs.len()];
        let zero_start = conjugate_gradient(&reduced.matrix, &reduced.rhs, &mut from_zero, options.cg_tolerance, max_iterations);
        let milestones = CG_MILESTONES
            .iter()
            .map(|&tolerance| CgMilestone {
                tolerance,
                ricci_start: ricci_start.iterations_to(tolerance),
                zero_start: zero_start.iterations_to(tolerance),
            })
            .collect();
        Some(CgComparison { ricci_start, zero_start, ricci_start_error, milestones })
    } else {
        None
    };

    // 4. Quantization: greedy rounding in batches.
    let watch = Stopwatch::start();
    let mut values = all_values(&mut elim, &reduced, &y);
    let mut rounded_variables = 0;
    let mut homotopy = None;
    if options.quantize {
        let integer_free: Vec<u32> = (0..elim.len() as u32).filter(|&v| elim.is_free(v) && elim.is_integer(v)).collect();
        let columns: Vec<usize> = integer_free.iter().map(|&v| reduced.column[v as usize] as usize).collect();
        let y_int: Vec<f64> = columns.iter().map(|&c| y[c]).collect();
        let mut position = vec![u32::MAX; elim.len()];
        for (k, &v) in integer_free.iter().enumerate() {
            position[v as usize] = k as u32;
        }
        let guard = quantize::CollisionGuard::new(&terms, &reduced.expressions, &position, &values);
        let rounded = quantize::round_by_conditioning(
            &columns,
            &y_int,
            |b, count| solver.solve_again_many(b, count),
            reduced.rhs.len(),
            &guard,
        )?;
        for (&v, &value) in integer_free.iter().zip(&rounded) {
            if elim.add_row(&[(v, 1.0)], value)? {
                rounded_variables += 1;
            }
        }
        let continuous = std::mem::take(&mut values);
        let rounded_reduced = assemble(&terms, &mut elim, vertex_vars, &weights);
        y = solver.solve(&rounded_reduced)?;
        values = all_values(&mut elim, &rounded_reduced, &y);
        // 4b. Where the rounded solution folds, reach it from the continuous
        // one without ever passing a face through zero area (see [`injective`]).
        let miswound = winding_errors_of(mesh, &cut_mesh, &cones, &values);
        let folded = mesh.faces().any(|f| signed_uv_area(&terms, &values, f) <= 0.0);
        if folded || !miswound.is_empty() {
            let is_integer: Vec<bool> = (0..elim.len() as u32).map(|v| elim.is_integer(v)).collect();
            let seeds: Vec<FaceId> = miswound.iter().flat_map(|&v| mesh.outgoing(v).filter_map(|h| mesh.face(h))).collect();
            let (reached, stats) =
                injective::round_by_homotopy(mesh, &terms, &reduced.expressions, &is_integer, &continuous, &values, &seeds);
            homotopy = Some(stats);
            if let Some(reached) = reached {
                values = elim.evaluate(&reached);
            }
        }
    }
    timings.quantize_ms = watch.elapsed_ms();
    let flipped_rounded = mesh.faces().filter(|&f| signed_uv_area(&terms, &values, f) <= 0.0).count();

    // 5. Stiffening: multiply the weight of flipped faces and re-solve.
    let watch = Stopwatch::start();
    let mut stiffening_iterations = 0;
    for _ in 0..options.stiffening_iterations {
        let flipped: Vec<FaceId> = mesh.faces().filter(|&f| signed_uv_area(&terms, &values, f) <= 0.0).collect();
        if flipped.is_empty() {
            break;
        }
        for &f in &flipped {
            // Capped: unbounded weights make the system numerically singular.
            weights[f] = (weights[f] * 10.0).min(1e4);
            for h in mesh.face_halfedges(f) {
                if let Some(g) = mesh.face(mesh.twin(h)) {
                    weights[g] = (weights[g] * 2.0).min(1e4);
                }
            }
        }
        let reduced = assemble(&terms, &mut elim, vertex_vars, &weights);
        y = solver.solve(&reduced)?;
        values = all_values(&mut elim, &reduced, &y);
        stiffening_iterations += 1;
    }
    // 5b. Folds still left: the barrier over a region around them (see
    // [`injective`]), then moves of single vertices into their one-ring
    // kernels (see [`untangle`]) for what it leaves.
    let mut fold_removal = None;
    let mut untangle_sweeps = 0;
    let folded = |values: &[f64]| mesh.faces().any(|f| signed_uv_area(&terms, values, f) <= 0.0);
    if folded(&values) {
        let expressions: Vec<constraints::Affine> = (0..vertex_vars as u32).map(|v| elim.resolve(v)).collect();
        fold_removal = Some(injective::remove_folds(mesh, &cut_mesh, &terms, &expressions, &cones, &mut values));
        values = elim.evaluate(&values);
        if options.untangle_sweeps > 0 && folded(&values) {
            let cone_index = cone_indices(mesh, &cones);
            let untangler = untangle::Untangler::new(mesh, &cut_mesh, &terms, &weights, &expressions, elim.len(), &cone_index);
            untangle_sweeps = untangler.run(&mut values, options.untangle_sweeps).sweeps;
            values = elim.evaluate(&values);
        }
    }
    timings.stiffen_ms = watch.elapsed_ms();

    // 6. The result on the input mesh.
    let mut uv = HalfedgeData::filled(mesh.halfedge_count(), [0.0, 0.0]);
    for h in mesh.interior_halfedges() {
        let cv = cut_mesh.corner_vertex[h] as usize;
        uv[h] = [values[2 * cv], values[2 * cv + 1]];
    }
    let mut transition = EdgeData::filled(mesh.edge_count(), Transition::default());
    for (s, seam) in cut_mesh.seams.iter().enumerate() {
        let t = t_base as usize + 2 * s;
        transition[seam.edge] = Transition { rotation: seam_rotation[s], translation: [values[t], values[t + 1]] };
    }
    for (iso, vars) in iso_edges.iter_mut().zip(&iso_vars) {
        iso.value = values[vars[0] as usize];
    }
    let cut_length = cut.length(&lengths);
    let mut result = Parameterization {
        uv,
        is_seam: cut.is_cut.clone(),
        transition,
        cones,
        iso_edges,
        cut,
        cut_mesh,
        layout: immersion,
        diagnostics: ParamDiagnostics {
            checks: ParamChecks::default(),
            scale,
            rounded_variables,
            free_variables,
            stiffening_iterations,
            untangle_sweeps,
            flipped_continuous,
            flipped_rounded,
            cut_length,
            timings,
            cg,
            field_cone_mismatch: 0,
            homotopy,
            fold_removal,
        },
    };
    result.diagnostics.checks = result.measure(mesh);
    result.diagnostics.timings.total_ms = total.elapsed_ms();
    Ok(result)
}

fn check_inputs(
    mesh: &SurfaceMesh,
    features: &Features,
    theta: &FaceData<f64>,
    u: &VertexData<f64>,
    options: &ParamOptions,
) -> Result<(), Error> {
    if theta.len() != mesh.face_count() || !theta.as_slice().iter().all(|t| t.is_finite()) {
        return Err(Error::invalid_option("field", "needs one finite angle per face"));
    }
    if u.len() != mesh.vertex_count() || !u.as_slice().iter().all(|x| x.is_finite()) {
        return Err(Error::invalid_option("metric", "needs one finite conformal factor per vertex"));
    }
    if features.is_feature.len() != mesh.edge_count() {
        return Err(Error::invalid_option("features", "computed for another mesh"));
    }
    if options.target_faces == Some(0) {
        return Err(Error::invalid_option("faces", "must be at least 1"));
    }
    if let Some(l) = options.edge_length {
        if !(l > 0.0 && l.is_finite()) {
            return Err(Error::invalid_option("edge-length", "must be a positive length"));
        }
    }
    Ok(())
}

/// Per-face gradients, areas, corner cut-vertices and target gradients; and the global scale `s`.
fn face_terms(
    mesh: &SurfaceMesh,
    frames: &FaceFrames,
    cut: &CutMesh,
    theta: &FaceData<f64>,
    flat_lengths: &FaceData<[f64; 3]>,
    options: &ParamOptions,
    refinement: Option<&FaceData<f64>>,
) -> (FaceTerms, f64) {
    let mut corners = Vec::with_capacity(mesh.face_count());
    let mut gradients = Vec::with_capacity(mesh.face_count());
    let mut areas = Vec::with_capacity(mesh.face_count());
    let mut shape = Vec::with_capacity(mesh.face_count());
    let mut density = Vec::with_capacity(mesh.face_count());
    for f in mesh.faces() {
        let hs = mesh.face_halfedges(f);
        corners.push(hs.map(|h| cut.corner_vertex[h]));
        let p = mesh.face_vertices(f).map(|v| mesh.positions()[v]);
        let q = [[0.0, 0.0], frames.coords(f, p[1] - p[0]), frames.coords(f, p[2] - p[0])];
        let twice_area = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]);
        // ∇φ_i = perp(q_{i+2} − q_{i+1}) / 2A, perp(x, y) = (−y, x): points from the opposite edge to corner i.
        let grad = |i: usize| {
            let (a, b) = (q[(i + 1) % 3], q[(i + 2) % 3]);
            [-(b[1] - a[1]) / twice_area, (b[0] - a[0]) / twice_area]
        };
        gradients.push([grad(0), grad(1), grad(2)]);
        areas.push(0.5 * twice_area);
        let mut a = flat_map(q, flat_lengths[f]);
        // A refined face gets a proportionally denser grid: its target map
        // is scaled, so the normalization below sees its raised density.
        let factor = refinement.map_or(1.0, |r| r[f]);
        a = a.map(|row| row.map(|x| x * factor));
        density.push((a[0][0] * a[1][1] - a[0][1] * a[1][0]).abs().sqrt());
        shape.push(a);
    }
    let area: f64 = areas.iter().sum();
    let rms = (areas.iter().zip(&density).map(|(a, d)| a * d * d).sum::<f64>() / area).sqrt();
    let scale = match (options.edge_length, options.target_faces) {
        (Some(l), _) => 1.0 / l,
        (None, faces) => (faces.unwrap_or(mesh.vertex_count()) as f64 / area).sqrt(),
    };
    let targets = mesh
        .faces()
        .map(|f| {
            let s = scale / rms;
            let (c, si) = (theta[f].cos(), theta[f].sin());
            // J = s·R(−θ̃)·A: rows are the target gradients of u and v.
            let r = [[c, si], [-si, c]];
            let a = shape[f.idx()];
            let mut j = [[0.0; 2]; 2];
            for i in 0..2 {
                for k in 0..2 {
                    j[i][k] = s * (r[i][0] * a[0][k] + r[i][1] * a[1][k]);
                }
            }
            j
        })
        .collect();
    let terms = FaceTerms {
        corners: FaceData::from_vec(corners),
        gradients: FaceData::from_vec(gradients),
        areas: FaceData::from_vec(areas),
        targets: FaceData::from_vec(targets),
    };
    (terms, scale)
}

/// The linear map from a face's frame coordinates (`q`, corner 0 at the
/// origin, corner 1 on the x axis) to the same triangle with the flat
/// metric's edge lengths `l` (`face_halfedges` order), placed the same way.
fn flat_map(q: [[f64; 2]; 3], l: [f64; 3]) -> [[f64; 2]; 2] {
    let alpha = crate::mesh::angle_from_lengths(l[0], l[2], l[1]);
    let p1 = [l[0], 0.0];
    let p2 = [l[2] * alpha.cos(), l[2] * alpha.sin()];
    let det = q[1][0] * q[2][1] - q[1][1] * q[2][0];
    let inv = [[q[2][1] / det, -q[2][0] / det], [-q[1][1] / det, q[1][0] / det]];
    // A = [p1 p2]·[q1 q2]⁻¹.
    [
        [p1[0] * inv[0][0] + p2[0] * inv[1][0], p1[0] * inv[0][1] + p2[0] * inv[1][1]],
        [p1[1] * inv[0][0] + p2[1] * inv[1][0], p1[1] * inv[0][1] + p2[1] * inv[1][1]],
    ]
}

/// For every feature edge and each face beside it: which coordinate the
/// combed field makes constant along the edge (paper Eq. 9's choice of u or
/// v). It is read off the side whose cross is better aligned with the edge
/// and carried to the other side through the combed rotation `r_edge`
/// (odd: the coordinates swap), so the two sides never disagree — they
/// would where a sector was opened, whose face keeps its cross at a quarter
/// turn minus the wedge angle from the edge ([`crate::field`]).
fn iso_assignment(
    mesh: &SurfaceMesh,
    features: &Features,
    frames: &FaceFrames,
    theta: &FaceData<f64>,
    r_edge: &EdgeData<u8>,
) -> Vec<IsoEdge> {
    let mut out = Vec::new();
    for (curve, c) in features.curves.iter().enumerate() {
        for &e in &c.edges {
            let h = mesh.edge_halfedge(e);
            let [a, b] = mesh.edge_vertices(e);
            let d = mesh.positions()[b] - mesh.positions()[a];
            // (face, |cos|, |sin|) of the edge direction against each side's cross.
            let sides: Vec<(FaceId, f64, f64)> = [h, mesh.twin(h)]
                .into_iter()
                .filter_map(|side| mesh.face(side))
                .map(|f| {
                    let delta = wrap(frames.angle_of(f, d) - theta[f]);
                    (f, delta.cos().abs(), delta.sin().abs())
                })
                .collect();
            let misfit = |&(_, c, s): &(FaceId, f64, f64)| c.min(s);
            let Some(best) = sides.iter().min_by(|x, y| misfit(x).total_cmp(&misfit(y))) else { continue };
            // Along the u axis (θ̃ mod π) v is constant, and vice versa.
            let best_coordinate = if best.1 >= best.2 { 1u8 } else { 0 };
            for &(f, _, _) in &sides {
                let coordinate = if f == best.0 || r_edge[e] % 2 == 0 { best_coordinate } else { 1 - best_coordinate };
                out.push(IsoEdge { curve, edge: e, face: f, coordinate, value: 0.0 });
            }
        }
    }
    out
}

/// The variables of the constant coordinate at both ends of an iso edge, in its face's chart.
fn iso_variables(mesh: &SurfaceMesh, cut: &CutMesh, iso: &IsoEdge) -> [u32; 2] {
    let h = mesh.edge_halfedge(iso.edge);
    let side = if mesh.face(h) == Some(iso.face) { h } else { mesh.twin(h) };
    let (p, q) = (cut.corner_vertex[side], cut.corner_vertex[mesh.next(side)]);
    [2 * p + iso.coordinate as u32, 2 * q + iso.coordinate as u32]
}

/// True when the uv corner angles at interior vertex `v` add up to
/// 2π − q·π/2 for its cone index `q` (boundary vertices: always true);
/// `corner_uv(h)` is the uv of the corner at `tail(h)` in `face(h)`.
/// Positive triangles around a point can also cover the plane twice, or a
/// valence-5 cone's fan only a quarter turn: folds no signed area shows.
pub(crate) fn winds_once(mesh: &SurfaceMesh, v: VertexId, index_quarters: i32, corner_uv: impl Fn(HalfedgeId) -> [f64; 2]) -> bool {
    if mesh.is_boundary_vertex(v) {
        return true;
    }
    let total: f64 = mesh
        .outgoing(v)
        .map(|h| {
            let (p, a, b) = (corner_uv(h), corner_uv(mesh.next(h)), corner_uv(mesh.prev(h)));
            let (x, y) = ([a[0] - p[0], a[1] - p[1]], [b[0] - p[0], b[1] - p[1]]);
            (x[0] * y[1] - x[1] * y[0]).atan2(x[0] * y[0] + x[1] * y[1])
        })
        .sum();
    (total - (std::f64::consts::TAU - FRAC_PI_2 * index_quarters as f64)).abs() < 1.0
}

/// Every vertex's cone index in quarter turns (0 off the cones).
fn cone_indices(mesh: &SurfaceMesh, cones: &[Cone]) -> VertexData<i32> {
    let mut index = VertexData::filled(mesh.vertex_count(), 0i32);
    for c in cones {
        index[c.vertex] = c.index_quarters;
    }
    index
}

/// The interior vertices whose one-ring winds wrongly under the cut-vertex
/// coordinates `values` (see [`winds_once`]).
fn winding_errors_of(mesh: &SurfaceMesh, cut: &CutMesh, cones: &[Cone], values: &[f64]) -> Vec<VertexId> {
    let index = cone_indices(mesh, cones);
    let corner = |h: HalfedgeId| {
        let cv = cut.corner_vertex[h] as usize;
        [values[2 * cv], values[2 * cv + 1]]
    };
    mesh.vertices().filter(|&v| !winds_once(mesh, v, index[v], corner)).collect()
}

/// Twice the signed uv area of face `f` under `values`.
fn signed_uv_area(terms: &FaceTerms, values: &[f64], f: FaceId) -> f64 {
    let p = terms.corners[f].map(|cv| [values[2 * cv as usize], values[2 * cv as usize + 1]]);
    (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0])
}

/// The CG starting value from the immersion: the layout rotated and scaled
/// onto the combed field (least squares over faces), translated so the gauge
/// vertex sits at the origin, read off at the free variables.
fn immersion_start(
    cut: &CutMesh,
    immersion: &[[f64; 2]],
    terms: &FaceTerms,
    reduced: &poisson::Reduced,
    seam_rotation: &[u8],
    t_base: u32,
) -> Vec<f64> {
    // Per face the layout's Jacobian J = Σ_i P_i ⊗ ∇φ_i; fit a similarity A (aI + bR90) with A·J ≈ target.
    let (mut num_a, mut num_b, mut den) = (0.0, 0.0, 0.0);
    for f in (0..terms.areas.len()).map(|i| FaceId(i as u32)) {
        let mut j = [[0.0; 2]; 2];
        for (i, &cv) in terms.corners[f].iter().enumerate() {
            let p = immersion[cv as usize];
            for r in 0..2 {
                for c in 0..2 {
                    j[r][c] += p[r] * terms.gradients[f][i][c];
                }
            }
        }
        let g = terms.targets[f];
        let area = terms.areas[f];
        // <aJ + bR90·J, G> minimized over (a, b): a = Σ<J,G>/Σ|J|², b = Σ<R90 J, G>/Σ|J|², R90 J = [−row1; row0].
        for c in 0..2 {
            num_a += area * (j[0][c] * g[0][c] + j[1][c] * g[1][c]);
            num_b += area * (-j[1][c] * g[0][c] + j[0][c] * g[1][c]);
            den += area * (j[0][c] * j[0][c] + j[1][c] * j[1][c]);
        }
    }
    let (a, b) = if den > 0.0 { (num_a / den, num_b / den) } else { (0.0, 0.0) };
    let mapped: Vec<[f64; 2]> = immersion.iter().map(|p| [a * p[0] - b * p[1], b * p[0] + a * p[1]]).collect();
    // Translate so that the origin of the gauge matches: use the constant part of the expressions.
    let mut values = vec![0.0; reduced.column.len()];
    for (cv, p) in mapped.iter().enumerate() {
        values[2 * cv] = p[0];
        values[2 * cv + 1] = p[1];
    }
    let gauge = (0..cut.vertex_count()).find(|&cv| reduced.expressions[2 * cv].terms.is_empty());
    if let Some(g) = gauge {
        let shift = mapped[g];
        for cv in 0..cut.vertex_count() {
            values[2 * cv] -= shift[0];
            values[2 * cv + 1] -= shift[1];
        }
    }
    for (s, seam) in cut.seams.iter().enumerate() {
        let (pa, pb) = (seam.side_a[0] as usize, seam.side_b[0] as usize);
        let rotated = rotate(seam_rotation[s], [values[2 * pa], values[2 * pa + 1]]);
        let t = t_base as usize + 2 * s;
        values[t] = values[2 * pb] - rotated[0];
        values[t + 1] = values[2 * pb + 1] - rotated[1];
    }
    project_onto_free(reduced, &values)
}

/// The free variables whose expressions come closest, in least squares, to
/// the cut-vertex coordinates `values` (seam translations included): a few
/// conjugate-gradient steps on the normal equations EᵀE y = Eᵀ(values − d),
/// started from the mean of every free variable's copies. Reading only the
/// free variable's own coordinate would snap a whole feature curve to the
/// value at its first vertex. Plain CG on purpose: the Jacobi-preconditioned
/// [`conjugate_gradient`] gets less far in the same 50 steps here (measured:
/// rockerarm's start error 0.19 → 0.73, joint's 0.06 → 0.08), and the
/// matrix-free products need no `MᵀM`.
fn project_onto_free(reduced: &poisson::Reduced, values: &[f64]) -> Vec<f64> {
    let n = reduced.free.len();
    let coordinates = reduced.expressions.len();
    let column = |v: u32| reduced.column[v as usize] as usize;
    // E y (coordinates) and Eᵀ r (free variables).
    let apply = |y: &[f64]| -> Vec<f64> {
        reduced.expressions.iter().map(|e| e.terms.iter().map(|&(v, c)| c * y[column(v)]).sum()).collect()
    };
    let apply_transpose = |r: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; n];
        for (i, e) in reduced.expressions.iter().enumerate() {
            for &(v, c) in &e.terms {
                out[column(v)] += c * r[i];
            }
        }
        out
    };
    let target: Vec<f64> = (0..coordinates).map(|i| values[i] - reduced.expressions[i].constant).collect();
    let rhs = apply_transpose(&target);
    let mut weight = vec![0.0; n];
    for e in &reduced.expressions {
        for &(v, c) in &e.terms {
            weight[column(v)] += c * c;
        }
    }
    let mut y: Vec<f64> = (0..n).map(|j| if weight[j] > 0.0 { rhs[j] / weight[j] } else { values[reduced.free[j] as usize] }).collect();
    let normal = |y: &[f64]| apply_transpose(&apply(y));
    let mut r: Vec<f64> = normal(&y).iter().zip(&rhs).map(|(a, b)| b - a).collect();
    let mut p = r.clone();
    let mut rr = crate::sparse::dot(&r, &r);
    for _ in 0..PROJECTION_STEPS {
        if rr <= 1e-24 * crate::sparse::dot(&rhs, &rhs) {
            break;
        }
        let q = normal(&p);
        let alpha = rr / crate::sparse::dot(&p, &q);
        for j in 0..n {
            y[j] += alpha * p[j];
            r[j] -= alpha * q[j];
        }
        let next = crate::sparse::dot(&r, &r);
        for j in 0..n {
            p[j] = r[j] + (next / rr) * p[j];
        }
        rr = next;
    }
    y
}

/// Conjugate-gradient steps of [`project_onto_free`] (its normal matrix is
/// close to diagonal: mostly copies of one variable).
const PROJECTION_STEPS: usize = 50;

impl Parameterization {
    /// Measures the exact constraints, flips and distortion of the map on `mesh`.
    pub fn measure(&self, mesh: &SurfaceMesh) -> ParamChecks {
        let mut checks = ParamChecks::default();
        let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
        let int_err = |x: f64| (x - x.round()).abs();
        for e in mesh.edges() {
            let h = mesh.edge_halfedge(e);
            let t = mesh.twin(h);
            if mesh.is_boundary_halfedge(h) || mesh.is_boundary_halfedge(t) {
                continue;
            }
            let tr = self.transition[e];
            for (a, b) in [(self.uv[h], self.uv[mesh.next(t)]), (self.uv[mesh.next(h)], self.uv[t])] {
                checks.seam_error = checks.seam_error.max(dist(tr.apply(a), b));
            }
            if self.is_seam[e] {
                checks.integer_error = checks.integer_error.max(int_err(tr.translation[0])).max(int_err(tr.translation[1]));
            }
        }
        for c in &self.cones {
            for h in mesh.outgoing(c.vertex).filter(|&h| !mesh.is_boundary_halfedge(h)) {
                checks.integer_error = checks.integer_error.max(int_err(self.uv[h][0])).max(int_err(self.uv[h][1]));
            }
        }
        for iso in &self.iso_edges {
            let h = mesh.edge_halfedge(iso.edge);
            let side = if mesh.face(h) == Some(iso.face) { h } else { mesh.twin(h) };
            checks.integer_error = checks.integer_error.max(int_err(iso.value));
            for corner in [side, mesh.next(side)] {
                checks.feature_error = checks.feature_error.max((self.uv[corner][iso.coordinate as usize] - iso.value).abs());
            }
        }
        checks.winding_errors = self.winding_errors(mesh).len();
        // Flips and distortion from the per-face Jacobian in the face frame.
        let frames = FaceFrames::new(mesh, mesh.positions());
        let mut jacobians = Vec::with_capacity(mesh.face_count());
        for f in mesh.faces() {
            let hs = mesh.face_halfedges(f);
            let p = mesh.face_vertices(f).map(|v| mesh.positions()[v]);
            let q1 = frames.coords(f, p[1] - p[0]);
            let q2 = frames.coords(f, p[2] - p[0]);
            let w = hs.map(|h| self.uv[h]);
            let (d1, d2) = ([w[1][0] - w[0][0], w[1][1] - w[0][1]], [w[2][0] - w[0][0], w[2][1] - w[0][1]]);
            // J·[q1 q2] = [d1 d2]  ⇒  J = [d1 d2]·[q1 q2]⁻¹.
            let det_q = q1[0] * q2[1] - q1[1] * q2[0];
            let inv = [[q2[1] / det_q, -q2[0] / det_q], [-q1[1] / det_q, q1[0] / det_q]];
            let j = [
                [d1[0] * inv[0][0] + d2[0] * inv[1][0], d1[0] * inv[0][1] + d2[0] * inv[1][1]],
                [d1[1] * inv[0][0] + d2[1] * inv[1][0], d1[1] * inv[0][1] + d2[1] * inv[1][1]],
            ];
            jacobians.push((j, 0.5 * det_q));
        }
        let (mut area_sum, mut scaled_sum) = (0.0, 0.0);
        for (j, area) in &jacobians {
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det <= 0.0 {
                checks.flipped_triangles += 1;
            } else {
                area_sum += area;
                scaled_sum += area * det;
            }
        }
        let rho = if area_sum > 0.0 { scaled_sum / area_sum } else { 1.0 };
        let (mut angle, mut area_d) = (0.0, 0.0);
        for (j, area) in &jacobians {
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det <= 0.0 {
                continue;
            }
            let frob = j.iter().flatten().map(|x| x * x).sum::<f64>();
            // σ1² + σ2² = |J|², σ1σ2 = det ⇒ σ1/σ2 + σ2/σ1 = |J|²/det.
            let ratio_sum = frob / det;
            let s1_over_s2 = 0.5 * (ratio_sum + (ratio_sum * ratio_sum - 4.0).max(0.0).sqrt());
            // Clamped so that one nearly degenerate face cannot swamp the mean.
            angle += area * (s1_over_s2 - 1.0).min(1e3);
            area_d += area * (det / rho).ln().abs();
        }
        if area_sum > 0.0 {
            checks.angle_distortion_mean = angle / area_sum;
            checks.area_distortion_mean = area_d / area_sum;
        }
        checks
    }

    /// The interior vertices whose one-ring does not cover the plane exactly
    /// as its cone index says (see [`ParamChecks::winding_errors`]).
    pub fn winding_errors(&self, mesh: &SurfaceMesh) -> Vec<VertexId> {
        let index = cone_indices(mesh, &self.cones);
        mesh.vertices().filter(|&v| !winds_once(mesh, v, index[v], |h| self.uv[h])).collect()
    }

    /// Checks the exact constraints: transitions `R^k x + t` with integer `t`,
    /// cones on integer points and iso edges on integer iso-lines, to 1e-9.
    /// Flipped triangles are counted (see [`Self::measure`]), not rejected.
    ///
    /// # Errors
    /// [`Error::Internal`] naming the first violated constraint class.
    pub fn validate(&self, mesh: &SurfaceMesh) -> Result<ParamChecks, Error> {
        let checks = self.measure(mesh);
        let fail = |what: &str, value: f64| Error::Internal { stage: "param", message: format!("{what} {value:.3e} > 1e-9") };
        if checks.seam_error > 1e-9 {
            return Err(fail("seam error", checks.seam_error));
        }
        if checks.integer_error > 1e-9 {
            return Err(fail("integer error", checks.integer_error));
        }
        if checks.feature_error > 1e-9 {
            return Err(fail("feature error", checks.feature_error));
        }
        Ok(checks)
    }
}

