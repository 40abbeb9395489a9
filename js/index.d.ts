// Type declarations of the `ricciquad` package (every entry point: Node,
// browsers and bundlers share one API). `Symbol.dispose` needs TypeScript
// 5.2 or later.
/// <reference lib="esnext.disposable" />

/** A mesh file format the readers understand. */
export type MeshFormat = 'obj' | 'off' | 'stl' | 'ply';

/**
 * A triangle mesh as typed arrays: the same data a file holds, without the
 * file. Converted to OFF text inside the package and read like any file, so
 * it is validated the same way (manifold, oriented, no degenerate faces —
 * unless `repair` is set).
 */
export interface TriangleArrays {
  /** Vertex positions, `x y z` per vertex (length 3·vertices), model units. Every value finite. */
  positions: Float32Array | Float64Array | ArrayLike<number>;
  /** Triangle corners, 3 vertex indices per face (0-based, each < vertex count), counter-clockwise seen from outside. */
  indices: Uint32Array | Uint16Array | Int32Array | ArrayLike<number>;
}

/**
 * What `remesh` and `meshInfo` read:
 * - a `string`: the file's text (OBJ, OFF or ASCII PLY/STL);
 * - a `Uint8Array` (Node's `Buffer` included), an `ArrayBuffer` or any
 *   typed-array view: the file's bytes (binary STL/PLY included);
 * - {@link TriangleArrays}: `{ positions, indices }`.
 */
export type MeshInput = string | Uint8Array | ArrayBuffer | ArrayBufferView | TriangleArrays;

/**
 * Options of reading a mesh and detecting its features; the camelCase of
 * the command line's input flags. `undefined` or `null` for a key means its
 * default. An unknown key, a wrong type or a value out of range throws
 * (`code: "invalid_option"`), so a typo never produces a plausible wrong mesh.
 */
export interface InputOptions {
  /**
   * File format (CLI `--format`). Default: sniffed from the content.
   * Must be left out (or `"off"`) for a {@link TriangleArrays} input.
   */
  format?: MeshFormat;
  /**
   * Dihedral angle between face normals, in degrees, above which an edge
   * is a sharp feature edge; also the turning angle above which a vertex of
   * a feature curve is a corner (CLI `--feature-angle`).
   * Default 35. Range: (0, 180), exclusive.
   */
  featureAngle?: number;
  /**
   * User feature edges as text: one `i j` pair of 0-based vertex indices per
   * line (CLI `--features FILE`, the file's content). Default: none.
   */
  features?: string;
  /**
   * With `features`: replace the detected sharp edges instead of adding to
   * them; boundary edges are features either way (CLI `--replace-features`).
   * Default false.
   */
  replaceFeatures?: boolean;
  /**
   * Drop detected sharp curves with fewer edges than this; boundary curves
   * and curves with user edges are always kept (CLI `--min-curve-edges`).
   * Default 6 (short curves on scanned meshes are noise); 0 keeps all.
   * Range: integer ≥ 0.
   */
  minCurveEdges?: number;
  /**
   * Repair the input (drop degenerate, duplicate and non-manifold faces,
   * orient consistently, split pinched vertices) instead of rejecting it
   * (CLI `--repair`); the report's `repair` says what changed. Default false.
   */
  repair?: boolean;
  /**
   * Vertices closer than this fraction of the bounding-box diagonal are
   * merged on load, whatever the format (CAD exports write shared corners
   * with rounding noise, which would leave cracks); faces this collapses are
   * dropped. `input.weld` (`meshInfo`'s `weld`) says what changed (CLI
   * `--weld-tolerance`). Default 1e-9; 0 merges exact duplicates only.
   * Range: [0, 1).
   */
  weldTolerance?: number;
}

/** Options of {@link remesh}: the camelCase of `ricciquad remesh`'s flags. */
export interface RemeshOptions extends InputOptions {
  /**
   * Target number of quads in the output, for the whole mesh (shared among
   * components by area); the result is close to, not exactly, this number
   * (CLI `--faces`). Default: the grid sizing's count (about a quad per input vertex, more where `gridDeviation` asks). Range: integer ≥ 1.
   * Ignored when `edgeLength` is given.
   */
  faces?: number;
  /**
   * Target quad edge length in model units; overrides `faces`
   * (CLI `--edge-length`). Default: none. Range: > 0.
   */
  edgeLength?: number;
  /**
   * Weight λ of the principal-curvature alignment term of the cross field,
   * relative to its smoothness energy (CLI `--curvature-alignment`).
   * Default 0 (off). Range: ≥ 0, finite; 0.1–1 follows the curvature of organic models.
   */
  curvatureAlignment?: number;
  /**
   * Orientation strokes the cross field follows: polylines drawn near the
   * surface, each flat `x y z` per point (at least 2 points, finite), in
   * model units (CLI `--strokes FILE`). Each face a stroke crosses is pulled
   * toward the stroke's tangent (a soft term, weight 10 against the
   * smoothness); faces on features keep their feature direction. A point
   * farther than 5% of the bounding-box diagonal from the surface throws
   * `code: "stroke_off_surface"`. Default: none.
   */
  strokes?: (Float64Array | number[])[];
  /**
   * Connected components with fewer faces are not remeshed
   * (CLI `--min-component-faces`). Default 20. Range: integer ≥ 0.
   */
  minComponentFaces?: number;
  /**
   * Refine the grid where the quads miss the input by more than this
   * fraction of the bounding-box diagonal (sampled input-to-quad distance):
   * the parameterization and extraction run again, up to 3 times, with a
   * denser grid there and the same total number of quads (CLI
   * `--refine-hausdorff`). What each pass did is in
   * `report.components[i].refinement`. Default 0.008; 0 never refines.
   * Range: 0 or in (0, 1).
   */
  refineHausdorff?: number;
  /**
   * Size the grid up front: where a quad edge over a curved part would
   * sag more than this fraction of the bounding-box diagonal (κh²/8), or
   * where fewer than two quads would cross the strip between two close
   * feature curves, the grid is made denser. Without `faces`, a component
   * gets the quads this asks for (at least a quad per input vertex, or
   * the count `edgeLength` gives); with `faces`, the count is kept and only
   * distributed. What it did is in `report.components[i].grid`. Default
   * 0.0025; 0 a uniform grid (CLI `--grid-deviation`). Range: 0 or in (0, 1).
   */
  gridDeviation?: number;
  /**
   * When a component's quads still miss a quality bound after refinement
   * (a flipped quad, scaled Jacobian ≤ 0.2, Hausdorff distance ≥ 1% of the
   * diagonal, or under 95% of the features on quad edges), the method runs
   * once more from the cross field on, with the field aligned to principal
   * curvature at this weight, and the result that misses fewer bounds is
   * kept (CLI `--retry-curvature-alignment`). What happened is in
   * `report.components[i].curvature_retry`. Default 0.1; 0 never retries.
   * Range: ≥ 0.
   */
  retryCurvatureAlignment?: number;
  /**
   * When a component's quads still miss a quality bound after the
   * curvature retry, the parameterization and extraction run again on the
   * same field and metric at 1.04, 1.08, 1.12, 1.16, 0.96 and 0.92 times
   * the quad count, until
   * one meets every bound, and the result that misses fewer bounds is kept
   * (CLI `--no-retry-densities` turns it off). What happened is in
   * `report.components[i].density_retry`. Default true.
   */
  retryDensities?: boolean;
  /**
   * Re-tessellate every component first (stage 0): isotropic triangles of
   * about the quad edge length, feature curves and boundaries kept as
   * constrained polylines, every vertex on the input. The stages from the
   * cross field on then run on those triangles; the quality report still
   * measures against the input. What it did is in
   * `report.components[i].retessellation`. `false` runs the paper's method
   * on the input's own triangles (CLI `--keep-triangulation`). Default true.
   */
  retessellate?: boolean;
  /**
   * What happens to those small components (CLI `--small-components`):
   * `"drop"` leaves them out, `"copy"` copies their triangles unchanged (the
   * output is then not all quads). Both are listed in
   * `report.skipped_components`. Default `"drop"`.
   */
  smallComponents?: 'drop' | 'copy';
  /**
   * Check the output before returning it — every face a quad, an oriented
   * manifold, each component with its input's genus and boundary loops —
   * and throw (`code: "internal"`) naming what is wrong (the CLI's
   * `--no-validate` is `validate: false`). Default true.
   */
  validate?: boolean;
  /**
   * Also run the conjugate-gradient comparison of paper Fig. 9 (CG on the
   * parameterization system started from the Ricci-flow layout vs from
   * zero); fills `report.param.cg`. Costs two extra solves. Default false.
   */
  compareCg?: boolean;
}

/** One progress event: a stage of one component has just finished. */
export interface ProgressEvent {
  /** The stage that finished. */
  stage: 'features' | 'cross_field' | 'ricci' | 'param' | 'extraction' | 'report' | (string & {});
  /** Fraction of the whole run done, in [0, 1] (stages weighted equally). */
  fraction: number;
  /** The Ricci flow's final curvature residual max |K̄ − K| (radians), on its event; otherwise null. */
  residual: number | null;
  /** 0-based index of the component being remeshed. */
  component: number;
  /** Number of components being remeshed. */
  components: number;
  /** Milliseconds since the run started. */
  elapsedMs: number;
}

/** Counts, topology and features of a mesh; identical to `ricciquad info`'s JSON. */
export interface MeshInfo {
  /** Vertices. */
  vertices: number;
  /** Faces (triangles). */
  faces: number;
  /** Undirected edges. */
  edges: number;
  /** Connected components. */
  components: number;
  /** Genus (sum over components). */
  genus: number;
  /** Boundary loops. */
  boundary_loops: number;
  /** Feature edges (sharp and boundary). */
  feature_edges: number;
  /** Feature curves: chains of feature edges between corners. */
  feature_curves: number;
  /** Feature corners: curve ends and sharp turns. */
  feature_corners: number;
  /** Length of the bounding box's diagonal, model units. */
  bbox_diagonal: number;
  /** What the load's weld changed (see `weldTolerance`). */
  weld: WeldReport;
  /** What repair changed, when `repair: true`. */
  repair?: RepairReport;
}

/** What the weld on load changed (see `weldTolerance`). */
export interface WeldReport {
  /** The tolerance used, a fraction of the bounding-box diagonal. */
  tolerance: number;
  /** Vertices used by a face that were merged into another one. */
  merged_vertices: number;
  /** Faces with two corners on one vertex (merged by the weld, or named twice in the file), removed: they have no area and removing them opens no hole. */
  dropped_faces: number;
  /** Coincident vertices kept apart because merging them would pinch two fans of faces. */
  kept_apart: number;
  /** Faces turned over after the weld so that every component is consistently oriented (towards the side most of its faces had); 0 with `repair: true`, whose report counts them. */
  reoriented_faces: number;
  /** Faces with three distinct but collinear corners (zero area) taken out by splitting the neighbour across their long edge at the middle corner; 0 with `repair: true`, which drops them. */
  collinear_faces: number;
}

/** What `repair: true` changed; all zero when the input was already valid. */
export interface RepairReport {
  /** Faces dropped for a NaN or infinite coordinate. */
  dropped_non_finite_faces: number;
  /** Vertices merged beyond the load's weld (0 at the same tolerance). */
  welded_vertices: number;
  /** Faces of zero area dropped. */
  dropped_degenerate_faces: number;
  /** Repeated faces dropped. */
  dropped_duplicate_faces: number;
  /** Faces dropped so that every edge has at most two faces. */
  dropped_non_manifold_faces: number;
  /** Faces flipped to orient each component consistently. */
  reoriented_faces: number;
  /** Non-manifold vertices split into one per fan. */
  split_vertices: number;
  /** Vertices no face used, removed. */
  removed_unreferenced_vertices: number;
}

/** Counts of the detected features. */
export interface FeatureSummary {
  /** Feature edges (sharp and boundary). */
  edges: number;
  /** Feature curves. */
  curves: number;
  /** Feature corners. */
  corners: number;
}

/** A singularity of the cross field. */
export interface SingularityRecord {
  /** Vertex index in the input (of the component, for a component report). */
  vertex: number;
  /** Index as a fraction of a turn: +0.25 (valence 3), −0.25 (valence 5), … */
  index: number;
}

/** The 4-RoSy cross field (paper §3.1). */
export interface FieldSummary {
  /** Every singular vertex with its index. */
  singularities: SingularityRecord[];
  /** Σ of the indices; equals the Euler characteristic χ. */
  index_sum: number;
  /** Singularities of index +1/4. */
  valence3: number;
  /** Singularities of index −1/4. */
  valence5: number;
  /** Singularities of any other index. */
  other: number;
  /** Smoothness energy Σ w_e |u_g − e^{4iρ_e} u_f|² of the power field (dimensionless). */
  energy: number;
  /** Feature sectors narrower than 45° the field crossed without turning, opened to a quarter turn (one period jump each). */
  opened_sectors: number;
  /** Vertices whose cone angle would have been ≤ 0 (e.g. the hub of a fanned circular face), their index spread onto their one-ring (one period jump per spoke). */
  spread_cones: number;
  /** Interior cones one edge from a feature vertex of opposite index (a dipole closer than a quad), joined to it by one period jump each. */
  cancelled_dipoles: number;
}

/** How the dynamic discrete Ricci flow went (paper §3.2, Fig. 9). */
export interface RicciDiagnostics {
  /** Newton iterations taken. */
  iterations: number;
  /** max_v |K̄_v − K_v| (radians) before the first iteration and after each one. */
  residuals: number[];
  /** Milliseconds since the start at which each entry of `residuals` was reached. */
  times_ms: number[];
  /** Metric-preserving flips that made the input intrinsically Delaunay. */
  initial_flips: number;
  /** Ptolemy flips during the flow (accepted steps only). */
  flow_flips: number;
  /** `initial_flips + flow_flips`. */
  flips: number;
  /** Symbolic analyses of the Newton matrix (a new one only after flips changed the connectivity). */
  symbolic_analyses: number;
  /** Backtracking halvings of the line search over all iterations. */
  line_search_halvings: number;
  /** Smallest conformal factor u_v (after the gauge). */
  u_min: number;
  /** Largest conformal factor u_v (after the gauge). */
  u_max: number;
  /** Area distortion: max_v / min_v of the area scale e^{2u_v} (≥ 1). */
  area_scale_ratio: number;
  /** |Σ K̄ − 2πχ| of the curvature targets (radians). */
  gauss_bonnet_error: number;
  /** Total milliseconds. */
  ms: number;
}

/** Checks of the final seamless parameterization. */
export interface ParamChecks {
  /** Faces whose uv triangle has signed area ≤ 0 (0 for a valid map). */
  flipped_triangles: number;
  /** Interior vertices whose uv one-ring covers the plane more or less than once (0 for a valid map). */
  winding_errors: number;
  /** Max mismatch across seams (grid units; ≈ 0). */
  seam_error: number;
  /** Max distance of translations, cone uv and iso-values to the nearest integer (grid units; ≈ 0). */
  integer_error: number;
  /** Max distance of feature edges from their iso-line (grid units; ≈ 0). */
  feature_error: number;
  /** Area-weighted mean of σ1/σ2 − 1 over unflipped faces (0: conformal). */
  angle_distortion_mean: number;
  /** Area-weighted mean of |ln(σ1σ2/ρ)|, ρ the mean area scale (0: equiareal). */
  area_distortion_mean: number;
}

/** Milliseconds per parameterization sub-step. */
export interface ParamTimings {
  /** Period jumps, indices, cut graph and cut mesh. */
  cut_ms: number;
  /** Combing and the immersion. */
  layout_ms: number;
  /** Constraints and the first continuous solve. */
  solve_ms: number;
  /** Rounding batches with their re-solves. */
  quantize_ms: number;
  /** Stiffening iterations. */
  stiffen_ms: number;
  /** Everything. */
  total_ms: number;
}

/** One conjugate-gradient run of the comparison of paper Fig. 9. */
export interface CgTrace {
  /** Iterations done. */
  iterations: number;
  /** True when the relative residual fell below the tolerance. */
  converged: boolean;
  /** ‖b − A x_i‖ / ‖b‖ after iteration i (entry 0: the starting value). */
  residuals: number[];
  /** Milliseconds since the start when each residual was reached. */
  times_ms: number[];
}

/** The CG comparison of paper Fig. 9 on the continuous system. */
export interface CgComparison {
  /** From the Ricci-flow immersion (fitted onto the field, projected onto the constraints). */
  ricci_start: CgTrace;
  /** From zero. */
  zero_start: CgTrace;
  /** Energy-norm error of the Ricci start relative to the zero start's (below 1: a head start). */
  ricci_start_error: number;
  /** Iterations of both starts to relative residuals 1e-2, 1e-3, 1e-4, 1e-6 (null: not reached). */
  milestones: { tolerance: number; ricci_start: number | null; zero_start: number | null }[];
}

/** The seamless integer-grid parameterization (paper §3.3–3.4). */
export interface ParamDiagnostics {
  /** Checks of the final map. */
  checks: ParamChecks;
  /** Global grid density: grid cells per model unit. */
  scale: number;
  /** Integer variables that were rounded. */
  rounded_variables: number;
  /** Free variables of the first reduced system. */
  free_variables: number;
  /** Stiffening iterations done (≤ 10). */
  stiffening_iterations: number;
  /** Total length of the cut graph, model units. */
  cut_length: number;
  /** Per sub-step times. */
  timings: ParamTimings;
  /** The CG comparison (Ricci start vs zero start) on the component's first pass; null unless `compareCg: true`. */
  cg: CgComparison | null;
  /** Flipped triangles of the continuous map, and after rounding and the fold-free path. */
  flipped_continuous: number;
  flipped_rounded: number;
  /** The fold-free path from the continuous to the rounded map; null when the rounded map did not fold. */
  homotopy: { steps: number; inner_iterations: number; region_faces: number; reached: boolean } | null;
  /** The barrier removal of the folds left; null when none were left. */
  fold_removal: {
    flipped_before: number;
    flipped_after: number;
    outer_iterations: number;
    inner_iterations: number;
    region_faces: number;
    variables: number;
    miswound_before: number;
    miswound_after: number;
  } | null;
  /** Interior cones found by the parameterization but not among the field's singularities, or vice versa (0 when they agree). */
  field_cone_mismatch: number;
}

/** Manifoldness, orientation and topology of the output polygon mesh. */
export interface PolyTopology {
  /** Vertices used by at least one face. */
  vertices: number;
  /** Vertices no face uses. */
  unreferenced_vertices: number;
  /** Faces. */
  faces: number;
  /** Undirected edges. */
  edges: number;
  /** Edges with exactly one face. */
  boundary_edges: number;
  /** Edges with more than two faces (0 for a valid output). */
  non_manifold_edges: number;
  /** Edges traversed twice in the same direction (0 for a valid output). */
  misoriented_edges: number;
  /** Vertices whose faces form more than one fan (0 for a valid output). */
  non_manifold_vertices: number;
  /** Faces repeating a vertex or with fewer than three vertices. */
  degenerate_faces: number;
  /** Connected components (through shared vertices). */
  components: number;
  /** Boundary loops. */
  boundary_loops: number;
  /** χ = V − E + F over the used vertices. */
  euler_characteristic: number;
  /** (2·components − boundary_loops − χ) / 2. */
  genus: number;
}

/** Count, min, 1st percentile, mean and max of a per-element quantity. */
export interface Summary {
  /** Number of values. */
  count: number;
  /** Smallest value (0 when empty). */
  min: number;
  /** 1st percentile: 1 % of the values lie below it. */
  p01: number;
  /** Mean value. */
  mean: number;
  /** Largest value. */
  max: number;
}

/** Two-sided Hausdorff distance between output and input, from point samples. */
/**
 * Two-sided Hausdorff distance, sampled both ways: every vertex of both
 * surfaces and area-uniform points on both (20 per face, 100 000 to
 * 400 000 per surface), each against the other surface.
 */
export interface HausdorffDistance {
  /** Max over output samples of the distance to the input, model units. */
  quad_to_input: number;
  /** Max over input samples of the distance to the output, model units. */
  input_to_quad: number;
  /** The larger of the two, model units. */
  two_sided: number;
  /** `two_sided` / the input's bounding-box diagonal. */
  relative: number;
  /** Mean distance over every eighth point of both sample sets / the diagonal. */
  mean_relative: number;
}

/** How well quad edges follow the input's feature edges. */
export interface FeaturePreservation {
  /** Points sampled along the input's feature edges. */
  samples: number;
  /** Samples within `tolerance` of a quad edge. */
  within: number;
  /** `within / samples`, in [0, 1] (1 when there are no features). */
  fraction: number;
  /** The tolerance, model units (0.5 % of the bounding-box diagonal). */
  tolerance: number;
  /** Largest sample distance / the diagonal. */
  max_relative: number;
}

/** Quality of the output quad mesh against its input. */
export interface QualityReport {
  /** Vertices used by a face. */
  vertices: number;
  /** All faces. */
  faces: number;
  /** Quadrilaterals. */
  quads: number;
  /** Faces that are not quadrilaterals: 0 unless `smallComponents: "copy"` kept triangles (or `validate: false`); they are in `RemeshResult.polygons`. */
  non_quads: number;
  /** Manifoldness, orientation, boundary loops, genus. */
  topology: PolyTopology;
  /** Interior vertices by valence (number of incident faces), valence 4 left out: `{ "3": 8, "5": 2 }`. */
  irregular_interior: Record<string, number>;
  /** Boundary vertices by valence, valence 2 left out. */
  irregular_boundary: Record<string, number>;
  /** Per quad: the smallest corner's scaled Jacobian, in [−1, 1] (1: a square corner). */
  scaled_jacobian: Summary;
  /** Per corner: |angle − 90°|, degrees. */
  angle_deviation_deg: Summary;
  /** Per quad: longest over shortest edge (≥ 1). */
  aspect_ratio: Summary;
  /** Boundary vertices lying on another boundary edge (0 for a conforming mesh). */
  t_junctions: number;
  /** Quads whose normal points against the nearest input face's normal. */
  flipped_quads: number;
  /** Distance between the output and the input. */
  hausdorff: HausdorffDistance;
  /** Feature edges followed by quad edges. */
  feature_preservation: FeaturePreservation;
  /** The input's bounding-box diagonal, model units (the unit of the relative numbers). */
  bbox_diagonal: number;
}

/**
 * Milliseconds per stage (summed over components), and the total. A stage
 * that did not run has no entry: stage 0 when `retessellate` is false, and
 * in a {@link Session} every stage whose cached result was reused (a
 * density-only re-run has no `features`, `retessellation`, `cross_field`
 * or `ricci`).
 */
export interface StageTimings {
  /** Needle collapses, cap flips and feature detection. */
  features?: number;
  /** Stage 0. */
  retessellation?: number;
  cross_field?: number;
  ricci?: number;
  cut?: number;
  layout?: number;
  poisson?: number;
  quantization?: number;
  param?: number;
  extraction?: number;
  report?: number;
  /** Wall time of the whole run (always there). */
  total: number;
}

/** The report of one remeshed component. */
export interface ComponentReport {
  /** Faces of the input component. */
  input_faces: number;
  /** Needles on a crease whose short edge was collapsed before feature detection, with `retessellate: false` only (stage 0 removes needles itself; 0 otherwise) (folded: shortest edge under a quarter of the next, over 150° against a neighbour; kinked: under a tenth, sharper than 35°): near-duplicate vertices on a crease would double it. */
  collapsed_needles: number;
  /** Cap triangles (a corner over 179°) whose long edge was flipped before feature detection: a cap on a crease would double it. */
  flipped_caps: number;
  features: FeatureSummary;
  cross_field: FieldSummary;
  ricci: RicciDiagnostics;
  param: ParamDiagnostics;
  /** The grid's up-front sizing (see `gridDeviation`): quads of a uniform grid at the requested density, quads asked of the parameterization, the largest density factor and the faces it raised. */
  grid: { requested_quads: number; quads: number; max_factor: number; sized_faces: number };
  quad: QualityReport;
  /** What the extraction could not make perfect (counts of fold-over effects) and what the local repairs changed. */
  extraction: {
    repair: { non_quads_before: number; duplicates: number; fragments: number; holes: number; darts: number; chords: number; added_vertices: number; pinches: number; dissolved: number; non_quads_after: number };
    relaxation: { bad_before: number; bad_after: number; moves: number };
    [defect: string]: unknown;
  };
  /** One entry per refinement pass (see `refineHausdorff`); empty when the first quad mesh was close enough. Distances are relative to the bounding-box diagonal. */
  refinement: { refined_faces: number; max_factor: number; hausdorff_before: number; hausdorff_after: number | null; kept: boolean }[];
  /** The curvature-aligned retry (see `retryCurvatureAlignment`), null when the first result met every bound. `missed_before`/`missed_after`: quality bounds missed by the first result and by the retry (null if it failed, with `error` saying why). When `kept`, the stage reports from `cross_field` on describe the retry. */
  curvature_retry: { curvature_alignment: number; missed_before: number; missed_after: number | null; error: string | null; kept: boolean } | null;
  /** The density retry (see `retryDensities`), null when the result after the curvature retry met every bound. `missed_before`: bounds missed before it; `tries`: each quad-count `factor` tried, with the bounds its result `missed` and its `hausdorff` distance (null when a stage failed, with `error` saying why); `kept`: the factor of the kept try, or null. When a try is kept, `param`, `quad` and `extraction` describe it. */
  density_retry: { missed_before: number; tries: { factor: number; missed: number | null; hausdorff: number | null; error: string | null }[]; kept: number | null } | null;
  /** The re-tessellation (see `retessellate`), null when it did not run: triangle counts and smallest angle (degrees) before and after, `small_angle_triangles` (an angle under 20° not between two feature curves meeting at a corner), `exempt_small_angle_triangles` (small angles only at such corners), `opened_spikes` (boundary tips sharper than 50° without an interior edge off the feature curves, given one by splitting the edge opposite their widest corner), the target `edge_length`, its two-sided `hausdorff` distance to the input relative to the diagonal, and its time `ms`. */
  retessellation: { triangles_before: number; triangles_after: number; min_angle_before: number; min_angle_after: number; small_angle_triangles: number; exempt_small_angle_triangles: number; opened_spikes: number; edge_length: number; hausdorff: number; ms: number } | null;
  timings_ms: StageTimings;
}

/** A component too small to remesh (see `minComponentFaces`). */
export interface SkippedComponent {
  /** Its faces. */
  faces: number;
  /** What happened to it. */
  action: 'drop' | 'copy';
}

/** The report of a whole run; identical to `ricciquad remesh --report`'s JSON. */
export interface RemeshReport {
  /** Counts and topology of the input (after repair, if any). */
  input: MeshInfo;
  /** What repair changed; null unless `repair: true`. */
  repair: RepairReport | null;
  /** Features of the largest component (the only one, usually). */
  features: FeatureSummary;
  /** Cross field of the largest component. */
  cross_field: FieldSummary;
  /** Ricci flow of the largest component. */
  ricci: RicciDiagnostics;
  /** Parameterization of the largest component. */
  param: ParamDiagnostics;
  /** Quality of the whole merged output. */
  quad: QualityReport;
  /** Stage times summed over components, and the total, in milliseconds. */
  timings_ms: StageTimings;
  /** One entry per remeshed component, largest first. */
  components: ComponentReport[];
  /** Components too small to remesh. */
  skipped_components: SkippedComponent[];
}

/**
 * The quad mesh `remesh` made. `positions`, `quads` and `report` are plain
 * JS copies and stay valid after `free()`. Release the wasm memory with
 * `free()` or a `using` declaration; an unreleased result is collected
 * eventually, but the wasm heap never shrinks.
 */
export declare class RemeshResult implements Disposable {
  private constructor();
  /** Vertex positions, `x y z` per vertex (length 3·vertexCount), model units. */
  readonly positions: Float64Array;
  /** Quad corners, 4 vertex indices per quad (0-based), counter-clockwise seen from outside. */
  readonly quads: Uint32Array;
  /**
   * Faces that are not quads, flattened (empty unless `smallComponents:
   * "copy"` kept triangles or `validate: false` let a bad face through).
   */
  readonly polygons: Uint32Array;
  /** Polygon k is `polygons.subarray(polygonOffsets[k], polygonOffsets[k + 1])`; length: polygons + 1 (or 0). */
  readonly polygonOffsets: Uint32Array;
  /** What every stage did and the output's quality. */
  readonly report: RemeshReport;
  /** `positions.length / 3`. */
  readonly vertexCount: number;
  /** `quads.length / 4`. */
  readonly quadCount: number;
  /**
   * The quad mesh as Wavefront OBJ text (`v` lines, then 1-based `f` lines),
   * as `ricciquad remesh -o` writes it. After `free()` (and for a worker
   * result) the same lines are written from the arrays.
   */
  toOBJ(): string;
  /** Releases the wasm memory; the arrays and report stay usable. Safe to call twice. */
  free(): void;
  /** Same as `free()`, for `using result = remesh(…)`. */
  [Symbol.dispose](): void;
}

/** An error from ricciquad: an `Error` (or `TypeError`/`RangeError` for bad options) with a stable code. */
export interface RicciquadError extends Error {
  /**
   * Stable code: `"invalid_option"`, `"parse_error"`, `"non_manifold_edge"`,
   * `"not_an_edge"`, `"stroke_off_surface"`, `"impossible_cone"`,
   * `"density_too_coarse"`, `"not_converged"`, `"internal"`,
   * `"not_initialized"`, … (the command line's codes, plus
   * `"not_initialized"` for a browser call before `init()` and
   * `"session_freed"` for a call on a freed session).
   */
  code: string;
  /** For `"invalid_option"`: the offending key (`"faces"`, `"input.indices"`, …). */
  option?: string;
  /** For `"density_too_coarse"`: the quad count asked for (`faces`, or the one `edgeLength` gives). */
  requested?: number;
  /** For `"density_too_coarse"`: the default sizing's count (a quad per input vertex), one to use instead. */
  suggested?: number;
  /** True when a Rust panic trapped the instance (a bug; please report it). */
  panic?: boolean;
}

/** The options of {@link Session.remesh}: those of `remesh` without the reading ones (given to `createSession`) and without `strokes` (see {@link Session.setStrokes}). */
export type SessionRemeshOptions = Omit<RemeshOptions, keyof InputOptions | 'strokes'>;

/** A feature edge as a pair of 0-based input vertex indices (after the load's weld, as `features` counts them). */
export type VertexPair = readonly [number, number];

/** What {@link Session.editFeatures} changes. */
export interface FeatureEdits {
  /** Edges that become features. */
  add?: readonly VertexPair[];
  /** Edges that stop being features (boundary edges always stay features). An edge in `add` and `remove` ends removed. */
  remove?: readonly VertexPair[];
  /** Forget every earlier edit first. Default false. */
  clear?: boolean;
}

/**
 * A remeshing session ({@link createSession}): one mesh, read, welded and
 * with its features detected once, remeshed again and again. Every stage's
 * result is kept per component, and a `remesh` re-runs only from the first
 * stage an input change affects: feature edits → from the features;
 * `retessellate` → from stage 0; `curvatureAlignment` or strokes → from the
 * cross field; the density (`faces`, `edgeLength`, `gridDeviation`, …) →
 * the parameterization and extraction only (stage 0 keeps its triangles
 * while the quad edge length stays within √2 of the one they were made
 * at). The result is the one a fresh `remesh` with the same inputs gives;
 * `report.timings_ms` lists only the stages that ran. Holds wasm memory:
 * call `free()` or use `using`.
 */
export declare class Session implements Disposable {
  private constructor();
  /**
   * Remeshes. `options` omitted: the last call's (the defaults the first time).
   * @throws {RicciquadError} as `remesh`; `"session_freed"` after `free()`.
   */
  remesh(options?: SessionRemeshOptions, onProgress?: (event: ProgressEvent) => void): RemeshResult;
  /**
   * Edits the features for the next `remesh`, on top of the detected ones and of earlier edits.
   * @throws {RicciquadError} `"not_an_edge"` naming the first pair that is not an edge of the input (then nothing changes); `"invalid_option"` for a malformed pair.
   */
  editFeatures(edits: FeatureEdits): void;
  /**
   * Sets the orientation strokes (replacing earlier ones; `[]`: none), as the `strokes` option of `remesh`.
   * @throws {RicciquadError} `"stroke_off_surface"` for a point farther than 5% of the bounding-box diagonal from the surface, `"invalid_option"` for a malformed stroke; the strokes are then unchanged.
   */
  setStrokes(strokes: (Float64Array | number[])[]): void;
  /** Releases the session's wasm memory; its results stay usable. Safe to call twice. */
  free(): void;
  /** Same as `free()`, for `using session = createSession(…)`. */
  [Symbol.dispose](): void;
}

/**
 * Reads a mesh (welded, validated) and detects its features, returning a
 * {@link Session} that remeshes it again and again. Takes the
 * {@link InputOptions}; the remeshing options go to {@link Session.remesh}.
 *
 * @throws {RicciquadError} as `meshInfo` (`"not_an_edge"` for a `features` pair that is not an edge).
 */
export function createSession(input: MeshInput, options?: InputOptions): Session;

/**
 * Where the wasm module comes from in a browser: a URL (string, `URL` or
 * `Request`), a fetched `Response`, its bytes, or a compiled module. Default:
 * `ricciquad_bg.wasm` next to the package's `dist/ricciquad.js`, which Vite
 * and webpack resolve on their own; with esbuild, import
 * `ricciquad/ricciquad_bg.wasm` with the `file` loader and pass its URL.
 */
export type WasmSource = string | URL | Request | Response | BufferSource | WebAssembly.Module;

/**
 * Loads the wasm module. In a browser it fetches, compiles and
 * instantiates it (once; later calls return the same promise) and must be
 * awaited before `remesh`. In Node it reads the module from disk
 * synchronously; `remesh` would do that on its own, so it is optional there
 * and `wasm` is ignored.
 */
export function init(wasm?: WasmSource): Promise<void>;

/**
 * Remeshes a triangle mesh into a feature-aligned quad mesh: features →
 * cross field → Ricci flow → cut and layout → seamless parameterization →
 * quad extraction, on every connected component. Synchronous: it blocks the
 * thread for the whole run (seconds for 10⁴–10⁵ faces); in a page use
 * {@link remeshInWorker}.
 *
 * @param input The mesh (see {@link MeshInput}).
 * @param options See {@link RemeshOptions}; all optional.
 * @param onProgress Called after every stage of every component.
 * @throws {RicciquadError} `"invalid_option"` for bad options or input
 *   arrays, `"parse_error"` for an unreadable file, a mesh error code
 *   (`"non_manifold_edge"`, …) for an invalid mesh without `repair`,
 *   `"not_converged"` when a numerical stage fails, `"internal"` when the
 *   output fails validation.
 */
export function remesh(input: MeshInput, options?: RemeshOptions, onProgress?: (event: ProgressEvent) => void): RemeshResult;

/** Control of {@link remeshInWorker}. */
export interface WorkerControl {
  /** Called on the calling thread after every stage of every component. An exception rejects the run. */
  onProgress?: (event: ProgressEvent) => void;
  /** Aborting terminates the worker at once and rejects with `signal.reason` (an `AbortError` DOMException by default). */
  signal?: AbortSignal;
  /**
   * Browsers: the worker script, when a bundler did not keep
   * `ricciquad/worker` next to the package (default: `worker.js` resolved
   * against the package's `js/browser.js`), or a function creating the
   * module `Worker`. Ignored in Node.
   */
  worker?: string | URL | (() => Worker);
  /** Browsers: where the wasm module is, as for {@link init}. Ignored in Node. */
  wasm?: WasmSource;
}

/**
 * {@link remesh} on a fresh worker (a module Worker in browsers, a
 * `worker_threads` Worker in Node), so the calling thread stays
 * responsive. Each call starts its own worker and terminates it when
 * settled. `init()` is not needed first. The result's arrays were moved out
 * of the worker; its `free()` has nothing to release, and `toOBJ()` writes
 * the text from the arrays.
 *
 * @throws {RicciquadError} as `remesh` (as a rejection).
 */
export function remeshInWorker(input: MeshInput, options?: RemeshOptions, control?: WorkerControl): Promise<RemeshResult>;

/**
 * Reads, validates and summarizes a mesh without remeshing it; the same
 * object as `ricciquad info`. Takes the {@link InputOptions} only.
 *
 * @throws {RicciquadError} as `remesh`'s reading part.
 */
export function meshInfo(input: MeshInput, options?: InputOptions): MeshInfo;

/** The version of the wasm module (the crate's, equal to the package's). */
export function version(): string;
