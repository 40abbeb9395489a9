//! The whole method in one call: [`remesh`] runs every stage on every
//! connected component, times each stage, validates the output, and keeps
//! each stage's result for the viewer. A [`Session`] runs it again and
//! again on one mesh, redoing only the stages whose inputs changed;
//! `remesh` is a session used once, and this file holds the stage
//! functions both call.
//!
//! ```text
//!  SurfaceMesh ─┬─ component 0 ─► features ─► field ─► ricci ─► param ─► extraction ─► report ─┐
//!               ├─ component 1 ─► …                                                             ├─► merged QuadMesh
//!               └─ tiny ones: dropped or copied as triangles (RemeshOptions::small_components) ─┘
//! ```
//!
//! Invariants of a successful [`RemeshResult`] (checked before returning,
//! unless [`RemeshOptions::validate_output`] is off): every face is a quad;
//! every coordinate is finite;
//! the mesh is an oriented manifold; each component has the genus and the
//! number of boundary loops of its input component.

use crate::clock::Stopwatch;
use crate::error::Error;
use crate::features::{FeatureOptions, Features};
use crate::field::{CrossField, FieldOptions, FieldSummary};
use crate::mesh::{collapse_needles, flip_caps, topology, EdgeData, NeedleCollapse, MAX_COLLAPSE_DEVIATION, EdgeId, FaceData, SurfaceMesh, VertexId};
use crate::param::sizing::{grid_sizing, refine};
use crate::param::{parameterize_refined, CgComparison, ParamDiagnostics, ParamOptions, Parameterization};
use crate::quad::{ExtractionDefects, 
    extract, input_face_distances, motorcycle_graph, poly_topology, quality_report, Extraction, GridMap, MotorcycleGraph, QualityReport,
    QuadMesh,
};
use crate::repair::RepairReport;
use crate::retess::{retessellate, RetessOptions, RetessReport};
use crate::ricci::{ricci_flow, ConformalMetric, CurvatureTargets, RicciDiagnostics, RicciOptions};
use crate::summary::MeshInfo;
use serde::Serialize;

mod session;
pub use session::{Session, SESSION_RETESS_TOLERANCE};

/// What to do with components below [`RemeshOptions::min_component_faces`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SmallComponents {
    /// Leave them out of the output (reported).
    Drop,
    /// Copy their triangles into the output unchanged (reported; the output
    /// is then not all quads).
    Copy,
}

/// Options of every stage, with the defaults of each.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RemeshOptions {
    /// Feature detection (stage 1).
    pub features: FeatureOptions,
    /// Re-tessellate every component before the cross field (stage 0,
    /// [`crate::retess`]): isotropic triangles of about the quad edge
    /// length, features kept, so that raw exports (needles, fans of
    /// valence 100+) give the later stages good triangles. `false` (CLI
    /// `--keep-triangulation`) runs the paper's method on the input's own
    /// triangles. Default true.
    pub retessellate: bool,
    /// Cross field (stage 2).
    pub field: FieldOptions,
    /// Ricci flow (stage 3).
    pub ricci: RicciOptions,
    /// Cut, layout and parameterization (stages 4–5). Its `target_faces`
    /// is for the whole mesh and is shared among components by area.
    pub param: ParamOptions,
    /// Components with fewer faces are not remeshed. Default 20.
    pub min_component_faces: usize,
    /// What happens to them. Default [`SmallComponents::Drop`].
    pub small_components: SmallComponents,
    /// Check the output (all quads, manifold, genus) and fail with
    /// [`Error::Internal`] naming what is wrong. Default true.
    pub validate_output: bool,
    /// When the first quad mesh of a component is farther from the input
    /// than this fraction of the bounding-box diagonal (input-to-quad
    /// sampled Hausdorff distance), stages 5–6 run again, up to 3 times,
    /// with the grid refined where it missed ([`crate::param::sizing`]);
    /// `None` never refines. Default `Some(0.008)`, under the 1% a quad mesh is accepted at.
    pub refine_hausdorff: Option<f64>,
    /// The grid is sized up front so that a quad edge over a curved part
    /// sags at most this fraction of the bounding-box diagonal (κh²/8) and
    /// two quads cross the strip between close feature curves
    /// ([`crate::param::sizing::grid_sizing`]); without an explicit quad
    /// count the component gets the quads this asks for. `None`: a uniform
    /// density. Default `Some(0.0025)`: a quarter of the 1% a quad mesh is
    /// accepted at (a quad's centre sags about twice its edge's chord).
    pub grid_deviation: Option<f64>,
    /// When a component's best quad mesh (after refinement) still misses a
    /// quality bound, the whole method from the cross field on runs once
    /// more with the field aligned to principal curvature at this weight
    /// ([`FieldOptions::curvature_alignment`]), and the result that misses
    /// fewer bounds is kept ([`CurvatureRetry`]). Curvature-aligned cones
    /// sit where the surface bends, so a protrusion that a smooth field's
    /// flat metric shrinks (spot's muzzle, at half the mean grid density)
    /// gets its share of quads. `None`, or the weight the field already
    /// uses, never retries. Default `Some(0.1)`.
    pub retry_curvature_alignment: Option<f64>,
    /// When a component's best quad mesh (after refinement and the
    /// curvature retry) still misses a quality bound, stages 5–6 run again
    /// on the same field and metric at the quad counts of
    /// [`RETRY_DENSITIES`], until one meets every bound, and the result
    /// that misses fewer bounds is kept ([`DensityRetry`]). Where the
    /// integer grid lands on a feature-dense part (block.obj's ten hole
    /// rims at about 30 quads each) decides which rims it follows; a grid 8%
    /// finer lands differently. Default true.
    pub retry_densities: bool,
    /// Stage 0's target edge length in model units. `None` (the default):
    /// the quad edge length the density asks for. A [`Session`] re-run keeps
    /// stage 0's triangles while the density's edge length stays within
    /// [`SESSION_RETESS_TOLERANCE`] of the one they were made at; a fresh
    /// run with this set to that length
    /// ([`crate::retess::RetessReport::edge_length`]) is the same run.
    pub retess_edge_length: Option<f64>,
}

/// Quad-count factors of [`RemeshOptions::retry_densities`], in the
/// order they are tried: a few percent finer first (the quality report
/// rarely suffers from more quads), then coarser.
pub const RETRY_DENSITIES: [f64; 6] = [1.04, 1.08, 1.12, 1.16, 0.96, 0.92];

impl RemeshOptions {
    /// The defaults of every stage.
    pub const DEFAULT: RemeshOptions = RemeshOptions {
        features: FeatureOptions::DEFAULT,
        retessellate: true,
        field: FieldOptions::DEFAULT,
        ricci: RicciOptions::DEFAULT,
        param: ParamOptions::DEFAULT,
        min_component_faces: 20,
        small_components: SmallComponents::Drop,
        validate_output: true,
        refine_hausdorff: Some(0.008),
        grid_deviation: Some(0.0025),
        retry_curvature_alignment: Some(0.1),
        retry_densities: true,
        retess_edge_length: None,
    };
}

impl Default for RemeshOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Fewest target quads a remeshed component gets from the area share of
/// [`ParamOptions::target_faces`] (unless the whole target is smaller).
pub const MIN_COMPONENT_TARGET_FACES: usize = 48;

/// The stages, in order, as reported to a progress observer.
pub const STAGES: [&str; 6] = ["features", "cross_field", "ricci", "param", "extraction", "report"];

/// One progress event: `stage` of component `component` (of `components`)
/// has just finished. Refinement passes
/// ([`RemeshOptions::refine_hausdorff`]) run between a component's
/// `extraction` and `report` events and report nothing themselves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Progress {
    pub stage: &'static str,
    pub component: usize,
    pub components: usize,
    /// Fraction of the whole run done, in [0, 1] (stages weighted equally).
    pub fraction: f64,
    /// Milliseconds since the run started.
    pub elapsed_ms: f64,
    /// The Ricci flow's final residual, on its event.
    pub residual: Option<f64>,
}

/// Milliseconds per stage. Parameterization sub-steps come from its own timer.
/// A stage that did not run (stage 0 turned off; in a [`Session`], a stage
/// whose result was reused) has no entry, and none in the JSON report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageTimings {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub features: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub retessellation: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_field: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ricci: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantization: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub param: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report: Option<f64>,
    /// Wall time of the whole run (always there).
    pub total: f64,
}

impl StageTimings {
    /// The JSON names of the entries, in the pipeline's order (`total` last).
    pub const NAMES: [&'static str; 12] = [
        "features",
        "retessellation",
        "cross_field",
        "ricci",
        "cut",
        "layout",
        "poisson",
        "quantization",
        "param",
        "extraction",
        "report",
        "total",
    ];

    /// The stage entries in the order of [`Self::NAMES`] (without `total`).
    fn stages_mut(&mut self) -> [&mut Option<f64>; 11] {
        [
            &mut self.features,
            &mut self.retessellation,
            &mut self.cross_field,
            &mut self.ricci,
            &mut self.cut,
            &mut self.layout,
            &mut self.poisson,
            &mut self.quantization,
            &mut self.param,
            &mut self.extraction,
            &mut self.report,
        ]
    }

    /// Adds `other`'s times: a stage that ran in either ran in the sum.
    fn add(&mut self, other: &StageTimings) {
        let mut other = *other;
        for (mine, theirs) in self.stages_mut().into_iter().zip(other.stages_mut()) {
            *mine = match (*mine, *theirs) {
                (Some(a), Some(b)) => Some(a + b),
                (a, b) => a.or(b),
            };
        }
        self.total += other.total;
    }
}

/// Counts of the detected features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct FeatureSummary {
    pub edges: usize,
    pub curves: usize,
    pub corners: usize,
}

impl FeatureSummary {
    fn of(features: &Features) -> Self {
        FeatureSummary { edges: features.edges.len(), curves: features.curves.len(), corners: features.corners.len() }
    }
}

/// What stages 1–5 report about one component.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageReports {
    pub features: FeatureSummary,
    pub cross_field: FieldSummary,
    pub ricci: RicciDiagnostics,
    pub param: ParamDiagnostics,
}

/// The report of one remeshed component.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ComponentReport {
    /// Faces of the input component.
    pub input_faces: usize,
    /// Needles on a crease (folded or kinked) whose short edge was collapsed
    /// before the features were detected ([`crate::mesh::collapse_needles`]),
    /// with stage 0 off only (0 otherwise: stage 0 removes needles itself); the
    /// component's stage outputs are on the collapsed mesh
    /// ([`ComponentStages::original_vertices`] maps its vertices back).
    pub collapsed_needles: usize,
    /// Cap triangles (a corner over 179°) whose long edge was flipped
    /// before the features were detected ([`crate::mesh::flip_caps`]), after
    /// the needles were collapsed.
    pub flipped_caps: usize,
    /// What the re-tessellation (stage 0) did, when it ran
    /// ([`RemeshOptions::retessellate`]); the stages from the cross field on
    /// ran on its mesh.
    pub retessellation: Option<RetessReport>,
    #[serde(flatten)]
    pub stages: StageReports,
    /// The grid's up-front sizing.
    pub grid: GridReport,
    pub quad: QualityReport,
    /// What the extraction could not make perfect, and the local all-quad
    /// repair of its non-quad faces ([`crate::quad::make_all_quads`]).
    pub extraction: ExtractionDefects,
    /// The refinement passes, when the first quad mesh was farther from the
    /// input than [`RemeshOptions::refine_hausdorff`] allows (empty otherwise).
    pub refinement: Vec<Refinement>,
    /// The curvature-aligned retry, when the first result missed a quality
    /// bound ([`RemeshOptions::retry_curvature_alignment`]). When it is
    /// kept, every stage report from `cross_field` on and `refinement`
    /// describe the retry.
    pub curvature_retry: Option<CurvatureRetry>,
    /// The density retry, when the result after the curvature retry still
    /// missed a quality bound ([`RemeshOptions::retry_densities`]). When a
    /// try is kept, `param`, `quad` and `extraction` describe it.
    pub density_retry: Option<DensityRetry>,
    pub timings_ms: StageTimings,
}

/// How a component's grid was sized up front ([`RemeshOptions::grid_deviation`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GridReport {
    /// Quads of a uniform grid at the requested density (the area over the
    /// requested edge length squared).
    pub requested_quads: f64,
    /// Quads the parameterization was asked for: the sizing field's count,
    /// or the requested one when the user gave a count.
    pub quads: f64,
    /// The largest density factor of a face (1: nothing needed more).
    pub max_factor: f64,
    /// Faces whose density the sizing raised.
    pub sized_faces: usize,
}

/// What the density retry of a component did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DensityRetry {
    /// Quality bounds the result before the retry missed.
    pub missed_before: usize,
    /// One entry per quad count tried, in order.
    pub tries: Vec<DensityTry>,
    /// The factor of the kept try (`None`: the result before is kept).
    pub kept: Option<f64>,
}

/// One quad count of the density retry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DensityTry {
    /// The factor on the target quad count ([`RETRY_DENSITIES`]).
    pub factor: f64,
    /// Quality bounds its quad mesh missed (`None` when a stage failed).
    pub missed: Option<usize>,
    /// Its input-to-quad Hausdorff distance relative to the diagonal.
    pub hausdorff: Option<f64>,
    /// Why a stage failed, if one did.
    pub error: Option<String>,
}

/// What the curvature-aligned retry of a component did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvatureRetry {
    /// The field's curvature-alignment weight in the retry.
    pub curvature_alignment: f64,
    /// Quality bounds the first result missed ([`QuadPass::missed_bounds`]).
    pub missed_before: usize,
    /// The same for the retry (`None` when it failed).
    pub missed_after: Option<usize>,
    /// Why the retry failed, if it did (the first result is kept).
    pub error: Option<String>,
    /// Whether the retry's result replaced the first one.
    pub kept: bool,
}

/// What one refinement pass of a component did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Refinement {
    /// Input faces whose grid density is raised (by this and earlier passes).
    pub refined_faces: usize,
    /// The largest density factor on a face.
    pub max_factor: f64,
    /// Input-to-quad sampled Hausdorff distance before the pass, relative
    /// to the bounding-box diagonal.
    pub hausdorff_before: f64,
    /// The same after it (`None` if the pass failed).
    pub hausdorff_after: Option<f64>,
    /// Whether the pass's quad mesh replaced the previous one: valid, fewer
    /// quality bounds missed, or as many and closer (if not, the next pass
    /// refines the same misses more strongly).
    pub kept: bool,
}

/// A component that was not remeshed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct SkippedComponent {
    pub faces: usize,
    pub action: SmallComponents,
}

/// The report of a whole run: what `--report REPORT.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RemeshReport {
    /// Counts and topology of the input.
    pub input: MeshInfo,
    /// What repair changed, when it ran.
    pub repair: Option<RepairReport>,
    /// Stage reports of the largest component (the only one, usually),
    /// flattened into this record: `features`, `cross_field`, `ricci`, `param`.
    #[serde(flatten)]
    pub stages: StageReports,
    /// Quality of the whole merged output.
    pub quad: QualityReport,
    /// Stage times summed over components, and the total.
    pub timings_ms: StageTimings,
    /// One entry per remeshed component, largest first.
    pub components: Vec<ComponentReport>,
    /// Components too small to remesh.
    pub skipped_components: Vec<SkippedComponent>,
}

/// Every stage's output for one component, for the viewer and for tests.
#[derive(Clone, Debug)]
pub struct ComponentStages {
    /// The component as read, a mesh of its own, after the needle
    /// collapses and cap flips ([`ComponentReport::collapsed_needles`]).
    pub input: SurfaceMesh,
    /// Original vertex id of each vertex of `input`.
    pub original_vertices: Vec<VertexId>,
    /// The features detected on `input` (the quality report measures
    /// against these and `input`).
    pub input_features: Features,
    /// The mesh stages 2–6 ran on: `input` re-tessellated (stage 0), or
    /// `input` itself when that is off.
    pub mesh: SurfaceMesh,
    /// The features on `mesh`.
    pub features: Features,
    pub field: CrossField,
    pub metric: ConformalMetric,
    pub param: Parameterization,
    pub extraction: Extraction,
    pub motorcycle: MotorcycleGraph,
    /// Offset of this component's vertices in the merged quad mesh.
    pub quad_vertex_offset: usize,
}

/// The result of [`remesh`].
#[derive(Clone, Debug)]
pub struct RemeshResult {
    /// The merged quad mesh of all components.
    pub quad_mesh: QuadMesh,
    pub report: RemeshReport,
    /// Per remeshed component, every stage's output.
    pub stages: Vec<ComponentStages>,
}
/// Runs the whole method on `mesh`; `progress` is called after every stage
/// of every component. This is a [`Session`] used once, so that a session's
/// re-run and a fresh run are the same code.
///
/// # Errors
/// The first stage error of any component (invalid options, a field or
/// metric that cannot be computed, a solve that fails, Ricci flow that does
/// not converge), [`Error::TooSmall`] when no component is large enough,
/// and [`Error::Internal`] when the output fails validation.
pub fn remesh(
    mesh: &SurfaceMesh,
    options: &RemeshOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RemeshResult, Error> {
    Session::new(mesh.clone()).remesh_with_progress(options, progress)
}

/// A component ready for feature detection.
#[derive(Clone, Debug)]
struct CleanComponent {
    mesh: SurfaceMesh,
    /// The input vertex of each of its vertices.
    original_vertices: Vec<VertexId>,
    /// The user's feature edges (added and removed) in its numbering.
    feature_options: FeatureOptions,
    collapsed_needles: usize,
    flipped_caps: usize,
}

/// `part` with the triangulation defects that double a crease removed,
/// before the features are detected: caps are flipped
/// ([`crate::mesh::flip_caps`]) and, with `collapse_needles_first` (stage 0
/// off), needles on a crease are collapsed before that
/// ([`crate::mesh::collapse_needles`]). With stage 0 on the needles
/// stay: its re-tessellation removes them along the constrained curves, and
/// collapsing them before the detection fragments the creases they lie on
/// (plate_holes.STL: 17 rim loops became 106 short pieces, 14 of them then
/// dropped as too short) — the features are those of the user's triangles.
/// A cap is different: its normal is a fraction of a percent of height off
/// a crease, so both of its short edges read as sharp and the crease runs
/// twice, which stage 0 would keep. `in_part` are the feature options in
/// the part's own numbering (vertex `i` is input vertex
/// `original_vertices[i]`). The ends of a user's (or a removed) feature
/// edge are never removed and its edges never flipped, so every edited edge
/// of the component is still an edge afterwards.
fn clean_triangulation(
    part: SurfaceMesh,
    original_vertices: &[VertexId],
    in_part: &FeatureOptions,
    collapse_needles_first: bool,
) -> CleanComponent {
    let mut fixed = vec![false; part.vertex_count()];
    for &v in in_part.edited_edges().flatten() {
        fixed[v as usize] = true;
    }
    let collapse = if collapse_needles_first {
        let max_deviation = MAX_COLLAPSE_DEVIATION * part.bbox_diagonal();
        collapse_needles(part, &fixed, max_deviation)
    } else {
        NeedleCollapse::none(part)
    };
    let feature_options = in_part.renumbered(|i| Some(collapse.new_index[i as usize]));
    let kept_edges: Vec<[u32; 2]> = feature_options.edited_edges().copied().collect();
    let (mesh, flipped_caps) = flip_caps(collapse.mesh, &kept_edges);
    CleanComponent {
        mesh,
        original_vertices: collapse.kept.iter().map(|v| original_vertices[v.0 as usize]).collect(),
        feature_options,
        collapsed_needles: collapse.collapses,
        flipped_caps,
    }
}

/// Stage 0 of a component: `input` re-tessellated at `edge_length` with its
/// features kept (creases over `crease_degrees` constrained too), or with
/// `None` the input itself. Returns the mesh and features stages 2–6 run on.
fn stage0(
    input: &SurfaceMesh,
    input_features: &Features,
    crease_degrees: f64,
    edge_length: Option<f64>,
) -> Result<(SurfaceMesh, Features, Option<RetessReport>), Error> {
    match edge_length {
        Some(length) => {
            let retess_options = RetessOptions::with_edge_length(length).with_crease_degrees(crease_degrees);
            let r = retessellate(input, input_features, &retess_options)?;
            Ok((r.mesh, r.features, Some(r.report)))
        }
        None => Ok((input.clone(), input_features.clone(), None)),
    }
}

/// The grid of a component's stages 5–6: its density factors and the
/// options that ask for them.
struct Grid {
    factors: FaceData<f64>,
    options: ParamOptions,
    report: GridReport,
}

/// Sizes the grid of `mesh` up front ([`crate::param::sizing::grid_sizing`],
/// chords within [`RemeshOptions::grid_deviation`] of the `diagonal`). A
/// run without an explicit quad count takes the quads the sizing field asks
/// for (the requested edge length, or a quad per input vertex, is the
/// longest edge); an explicit count keeps its number, the field only
/// distributes it.
fn size_grid(
    mesh: &SurfaceMesh,
    features: &Features,
    options: &RemeshOptions,
    param_options: &ParamOptions,
    diagonal: f64,
) -> Grid {
    let edge_length = quad_edge_length(mesh, param_options);
    let requested = surface_area(mesh) / (edge_length * edge_length);
    let uniform = || Grid {
        factors: FaceData::from_vec(vec![1.0; mesh.face_count()]),
        options: param_options.clone(),
        report: GridReport { requested_quads: requested, quads: requested, max_factor: 1.0, sized_faces: 0 },
    };
    let Some(deviation) = options.grid_deviation else { return uniform() };
    let sizing = grid_sizing(mesh, features, edge_length, deviation * diagonal);
    let explicit_count = options.param.target_faces.is_some() && options.param.edge_length.is_none();
    let quads = if explicit_count { requested } else { sizing.quads };
    let report = GridReport {
        requested_quads: requested,
        quads,
        max_factor: sizing.factors.iter().fold(1.0, |m, (_, &x)| m.max(x)),
        sized_faces: sizing.factors.iter().filter(|(_, &x)| x > 1.0).count(),
    };
    let options = ParamOptions { edge_length: None, ..param_options.clone() }.with_target_faces((quads.round() as usize).max(1));
    Grid { factors: sizing.factors, options, report }
}

/// The quad edge length `options` ask for on `mesh`: the given one, or
/// √(area / target quads) (the default target: a quad per vertex).
fn quad_edge_length(mesh: &SurfaceMesh, options: &ParamOptions) -> f64 {
    options.edge_length.unwrap_or_else(|| {
        let quads = options.target_faces.unwrap_or(mesh.vertex_count()).max(1);
        (surface_area(mesh) / quads as f64).sqrt()
    })
}

/// What the quality report measures against: the component as the user
/// gave it (after the needle collapses and cap flips) and its detected
/// feature edges, never the re-tessellated mesh.
struct Reference<'a> {
    mesh: &'a SurfaceMesh,
    feature_edges: &'a [EdgeId],
}

/// Stage 3 on `field`'s cones (the field itself is stage 2,
/// [`crate::field::compute_cross_field`]), with its time.
fn metric_of(mesh: &SurfaceMesh, field: &CrossField, ricci_options: &RicciOptions) -> Result<(ConformalMetric, f64), Error> {
    let lap = Stopwatch::start();
    // Paper §3.2: cone curvature K̄_v = q_v·π/2 from the field's quarter indices.
    let targets = CurvatureTargets::from_quarter_indices(mesh.connectivity(), &field.vertex_index);
    let metric = ricci_flow(mesh, &targets, ricci_options)?;
    Ok((metric, lap.elapsed_ms()))
}

/// Stages 4–6 of one component on one field and metric: the first quad
/// pass, then refinement passes while the quads miss the input by more
/// than [`RemeshOptions::refine_hausdorff`]. The returned pass is the best
/// one; its timings are those of every pass.
#[allow(clippy::too_many_arguments)]
fn quad_passes(
    mesh: &SurfaceMesh,
    features: &Features,
    field: &CrossField,
    metric: &ConformalMetric,
    options: &RemeshOptions,
    grid: &Grid,
    reference: &Reference,
    report_stage: &mut dyn FnMut(&'static str, Option<f64>),
) -> Result<(QuadPass, Vec<Refinement>), Error> {
    let param_options = &grid.options;
    let sizing = &grid.factors;
    let mut pass = quad_pass(mesh, features, field, metric, options, param_options, Some(sizing), reference, report_stage)?;
    // A refinement pass skips the CG comparison ([`QuadPass::keep_first_cg`]).
    let first_cg = pass.param.diagnostics.cg.clone();
    let param_options = &param_options.clone().with_compare_cg(false);
    // Distances are relative to the input's diagonal, as in the quality report.
    let diagonal = reference.mesh.bbox_diagonal();
    // Where the quads cut across a thin or sharply bent part, more passes
    // with the grid refined there (param::sizing), each kept only if it
    // misses fewer quality bounds (QuadPass::improves_on).
    let mut refinement = Vec::new();
    if let Some(limit) = options.refine_hausdorff {
        let mut factors = FaceData::from_vec(vec![1.0; mesh.face_count()]);
        while refinement.len() < MAX_REFINEMENT_PASSES && pass.quad.hausdorff.input_to_quad > limit * diagonal {
            let distances = input_face_distances(&pass.extraction.mesh, mesh);
            factors = refine(mesh, &factors, &distances, REFINE_TARGET * limit * diagonal);
            let combined = FaceData::from_vec(mesh.faces().map(|f| factors[f] * sizing[f]).collect());
            let mut summary = Refinement {
                refined_faces: mesh.faces().filter(|&f| factors[f] > 1.0).count(),
                max_factor: factors.iter().fold(1.0, |m, (_, &x)| m.max(x)),
                hausdorff_before: pass.quad.hausdorff.input_to_quad / diagonal,
                hausdorff_after: None,
                kept: false,
            };
            // A refinement pass reports no stage of its own: progress stays
            // at "extraction" until the final report is chosen.
            let mut silent = |_: &'static str, _: Option<f64>| {};
            if let Ok(next) = quad_pass(mesh, features, field, metric, options, param_options, Some(&combined), reference, &mut silent) {
                summary.hausdorff_after = Some(next.quad.hausdorff.input_to_quad / diagonal);
                pass.timings.add(&next.timings);
                summary.kept = next.improves_on(&pass);
                if summary.kept {
                    pass = QuadPass { timings: pass.timings, ..next };
                    pass.keep_first_cg(&first_cg);
                }
            }
            // A pass that is not kept still raises the factors for the next
            // one: the same misses, refined more strongly.
            refinement.push(summary);
        }
    }
    Ok((pass, refinement))
}

/// The density retry ([`RemeshOptions::retry_densities`]): stages 5–6 on
/// the chosen `field` and `metric` at each of [`RETRY_DENSITIES`] times the
/// target quad count (or the target edge length over its square root),
/// stopping at the first result that meets every bound; a try replaces
/// `chosen` when it improves on it ([`QuadPass::improves_on`]). Every try's
/// time is added to `spent`.
#[allow(clippy::too_many_arguments)]
fn retry_densities(
    mesh: &SurfaceMesh,
    features: &Features,
    field: &CrossField,
    metric: &ConformalMetric,
    chosen: &mut QuadPass,
    spent: &mut StageTimings,
    options: &RemeshOptions,
    grid: &Grid,
    reference: &Reference,
) -> DensityRetry {
    let param_options = &grid.options;
    let mut retry = DensityRetry { missed_before: chosen.missed_bounds(), tries: Vec::new(), kept: None };
    let target = param_options.target_faces.unwrap_or(mesh.vertex_count());
    let diagonal = reference.mesh.bbox_diagonal();
    // Like a refinement pass, a try reports no stage of its own.
    let mut silent = |_: &'static str, _: Option<f64>| {};
    for factor in RETRY_DENSITIES {
        let scaled = match param_options.edge_length {
            Some(length) => param_options.clone().with_edge_length(length / factor.sqrt()),
            None => param_options.clone().with_target_faces(((target as f64 * factor).round() as usize).max(1)),
        };
        match quad_pass(mesh, features, field, metric, options, &scaled, Some(&grid.factors), reference, &mut silent) {
            Ok(pass) => {
                retry.tries.push(DensityTry {
                    factor,
                    missed: Some(pass.missed_bounds()),
                    hausdorff: Some(pass.quad.hausdorff.input_to_quad / diagonal),
                    error: None,
                });
                spent.add(&pass.timings);
                if pass.improves_on(chosen) {
                    retry.kept = Some(factor);
                    *chosen = pass;
                }
            }
            Err(error) => retry.tries.push(DensityTry { factor, missed: None, hausdorff: None, error: Some(error.to_string()) }),
        }
        if chosen.is_acceptable() {
            break;
        }
    }
    retry
}

/// Stages 5–6 of one component at one grid density: what a refinement
/// pass redoes.
struct QuadPass {
    param: Parameterization,
    extraction: Extraction,
    motorcycle: MotorcycleGraph,
    quad: QualityReport,
    /// Whether the quad mesh passes [`validate_quads`].
    valid: bool,
    /// Only the parameterization's, extraction's and report's entries.
    timings: StageTimings,
}

impl QuadPass {
    /// Gives a later pass that replaces a component's first one the first
    /// pass's CG comparison (paper Fig. 9): only the first pass solves it,
    /// since a refinement pass or a retry solves a system of the same kind
    /// and the comparison costs more than the rest of a pass.
    fn keep_first_cg(&mut self, first: &Option<CgComparison>) {
        if self.param.diagnostics.cg.is_none() {
            self.param.diagnostics.cg = first.clone();
        }
    }

    /// Whether `self` (a refined pass) should replace `first`: valid where
    /// the first is not (an invalid mesh is an internal error, whatever its
    /// quality), else valid whenever the first is, then fewer of the quality
    /// bounds missed ([`QuadPass::missed_bounds`]), then fewer flipped quads,
    /// then closer to the input.
    fn improves_on(&self, first: &QuadPass) -> bool {
        let rank = |p: &QuadPass| (p.missed_bounds(), p.quad.flipped_quads);
        let closer = self.quad.hausdorff.input_to_quad < first.quad.hausdorff.input_to_quad;
        if self.valid != first.valid {
            return self.valid;
        }
        rank(self) < rank(first) || (rank(self) == rank(first) && closer)
    }

    /// Valid and within every quality bound.
    fn is_acceptable(&self) -> bool {
        self.valid && self.missed_bounds() == 0
    }

    /// How many of the quality bounds a quad mesh is accepted at it misses:
    /// no flipped quad, minimum scaled Jacobian above 0.2, two-sided
    /// Hausdorff distance below 1% of the diagonal, at least 95% of the
    /// feature samples on quad edges. A refinement that fixes the distance
    /// but folds a quad is no better.
    fn missed_bounds(&self) -> usize {
        let q = &self.quad;
        [
            q.flipped_quads > 0,
            q.scaled_jacobian.min <= ACCEPTABLE_SCALED_JACOBIAN,
            q.hausdorff.relative >= ACCEPTABLE_HAUSDORFF,
            q.feature_preservation.fraction < ACCEPTABLE_FEATURE_FRACTION,
        ]
        .into_iter()
        .filter(|&missed| missed)
        .count()
    }
}

/// The quality bounds of [`QuadPass::missed_bounds`].
const ACCEPTABLE_SCALED_JACOBIAN: f64 = 0.2;
const ACCEPTABLE_HAUSDORFF: f64 = 0.01;
const ACCEPTABLE_FEATURE_FRACTION: f64 = 0.95;

/// Checks a user's [`RemeshOptions::refine_hausdorff`] value: 0 turns the
/// refinement off, otherwise a fraction of the diagonal below 1 (also
/// [`RemeshOptions::grid_deviation`]: 0 a uniform grid).
///
/// # Errors
/// The reason, for a negative, non-finite or ≥ 1 value.
pub fn fraction_or_off(fraction: f64) -> Result<Option<f64>, String> {
    if fraction == 0.0 {
        Ok(None)
    } else if fraction > 0.0 && fraction < 1.0 {
        Ok(Some(fraction))
    } else {
        Err(format!("must be 0 (off) or a fraction of the diagonal in (0, 1), got {fraction}"))
    }
}

/// Checks a user's [`RemeshOptions::retry_curvature_alignment`] weight: 0
/// turns the retry off, otherwise a finite positive weight.
///
/// # Errors
/// The reason, for a negative or non-finite value.
pub fn retry_weight(weight: f64) -> Result<Option<f64>, String> {
    if weight == 0.0 {
        Ok(None)
    } else if weight > 0.0 && weight.is_finite() {
        Ok(Some(weight))
    } else {
        Err(format!("must be 0 (off) or a finite curvature-alignment weight > 0, got {weight}"))
    }
}

/// Refinement passes at most (each reruns stages 5–6).
const MAX_REFINEMENT_PASSES: usize = 3;

/// Refinement aims each refined face at this share of
/// [`RemeshOptions::refine_hausdorff`] (a margin: the density factors are
/// estimates).
const REFINE_TARGET: f64 = 0.7;

#[allow(clippy::too_many_arguments)]
fn quad_pass(
    mesh: &SurfaceMesh,
    features: &Features,
    field: &CrossField,
    metric: &ConformalMetric,
    options: &RemeshOptions,
    param_options: &ParamOptions,
    refinement: Option<&FaceData<f64>>,
    reference: &Reference,
    report_stage: &mut dyn FnMut(&'static str, Option<f64>),
) -> Result<QuadPass, Error> {
    let mut timings = StageTimings::default();
    let mut lap = Stopwatch::start();
    let mut split = || {
        let ms = lap.elapsed_ms();
        lap = Stopwatch::start();
        ms
    };
    let param = parameterize_refined(mesh, features, field, metric, param_options, refinement)?;
    if options.validate_output {
        // The stage's own guarantees (seams R^k + integer t, integer cones and
        // iso-values, to 1e-9), so a violation is reported where it arises.
        param.validate(mesh)?;
    }
    timings.param = Some(split());
    let sub = &param.diagnostics.timings;
    (timings.cut, timings.layout, timings.poisson, timings.quantization) =
        (Some(sub.cut_ms), Some(sub.layout_ms), Some(sub.solve_ms), Some(sub.quantize_ms + sub.stiffen_ms));
    report_stage("param", None);

    let map = GridMap {
        mesh: mesh.connectivity(),
        positions: mesh.positions(),
        uv: &param.uv,
        transition: &param.transition,
    };
    let mut extraction = extract(&map)?;
    let boundary = EdgeData::from_vec(mesh.edges().map(|e| mesh.is_boundary_edge(e)).collect());
    extraction.make_all_quads(&features.is_feature, &boundary);
    extraction.relax_bad_quads(mesh, &features.is_feature, &features.corners);
    timings.extraction = Some(split());
    report_stage("extraction", None);

    let feature_quad_edges = extraction.quad_edges_along(&features.is_feature);
    let motorcycle = motorcycle_graph(&extraction.mesh, &feature_quad_edges);
    let quad = quality_report(&extraction.mesh, reference.mesh, reference.feature_edges);
    let valid = validate_quads(&extraction.mesh, mesh, &quad).is_ok();
    timings.report = Some(split());
    Ok(QuadPass { param, extraction, motorcycle, quad, valid, timings })
}

/// The output invariants of the [module docs](self), checked on data the
/// extraction did not build itself (a fresh topology pass over the faces).
/// Checks the invariants of a returned quad mesh against its input
/// component: all quads, finite, an oriented manifold, as many connected
/// components as the input, the same genus and boundary loops, no T-junction.
///
/// # Errors
/// [`Error::Internal`] (stage `extraction`) naming the first invariant broken.
fn validate_quads(quad: &QuadMesh, input: &SurfaceMesh, quality: &QualityReport) -> Result<(), Error> {
    let fail = |message: String| Err(Error::Internal { stage: "extraction", message });
    if quad.quads.is_empty() {
        return fail("no quad was extracted".into());
    }
    if !quad.polygons.is_empty() {
        return fail(format!("{} faces are not quads", quad.polygons.len()));
    }
    // A NaN anywhere upstream must never reach a returned mesh silently.
    if let Some(v) = quad.positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return fail(format!("quad vertex {v} has a NaN or infinite coordinate"));
    }
    let t = poly_topology(quad.positions.len(), quad.faces());
    if !t.is_oriented_manifold() {
        return fail(format!(
            "the quad mesh is not an oriented manifold ({} non-manifold edges, {} non-manifold vertices, {} misoriented edges)",
            t.non_manifold_edges, t.non_manifold_vertices, t.misoriented_edges
        ));
    }
    let expected = topology(input.connectivity());
    // An extra closed piece leaves the genus formula unchanged (a sphere adds
    // 2 to both 2·components and χ), so the count is checked on its own:
    // every remeshed component must give exactly one output component.
    if t.components != expected.components {
        return fail(format!(
            "the quad mesh has {} connected components, the input {}",
            t.components, expected.components
        ));
    }
    if (t.genus, t.boundary_loops) != (expected.genus, expected.boundary_loops) {
        return fail(format!(
            "the quad mesh has genus {} and {} boundary loops, the input {} and {}",
            t.genus, t.boundary_loops, expected.genus, expected.boundary_loops
        ));
    }
    if quality.t_junctions > 0 {
        return fail(format!("the quad mesh has {} T-junctions", quality.t_junctions));
    }
    Ok(())
}

/// Appends `part` to `merged`; returns the vertex offset it got.
fn append(merged: &mut QuadMesh, part: &QuadMesh) -> usize {
    let offset = merged.positions.len();
    let shift = offset as u32;
    merged.positions.extend_from_slice(&part.positions);
    merged.quads.extend(part.quads.iter().map(|q| q.map(|i| i + shift)));
    merged.polygons.extend(part.polygons.iter().map(|p| p.iter().map(|i| i + shift).collect()));
    offset
}

fn surface_area(mesh: &SurfaceMesh) -> f64 {
    crate::mesh::face_areas(mesh.connectivity(), &mesh.edge_lengths()).as_slice().iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    /// The six quads of the unit cube's surface, outward, shifted by `dx`.
    fn quad_cube(dx: f64) -> QuadMesh {
        let positions = (0..8).map(|i| [(i & 1) as f64 + dx, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]).collect();
        let quads = vec![[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        QuadMesh { positions, quads, polygons: Vec::new() }
    }

    #[test]
    fn validation_rejects_an_extra_output_component() {
        let input = SurfaceMesh::new(&shapes::tetrahedron()).unwrap();
        let one = quad_cube(0.0);
        validate_quads(&one, &input, &QualityReport::default()).expect("one closed genus-0 component is valid");
        let mut two = quad_cube(0.0);
        append(&mut two, &quad_cube(3.0));
        let err = validate_quads(&two, &input, &QualityReport::default()).unwrap_err();
        assert_eq!(err.code(), "internal");
        assert!(err.to_string().contains("2 connected components"), "{err}");
    }
}
