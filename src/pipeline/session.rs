//! A remeshing session: one loaded mesh, remeshed again and again while
//! the user edits its features, draws strokes or changes the density, with
//! every stage's result kept so that a run redoes only the stages whose
//! inputs changed.
//!
//! It lives under `pipeline/` because it *is* the pipeline's driver:
//! [`remesh`](super::remesh) is a session used once. The stage functions
//! and the second-try logic (refinement, curvature and density retries)
//! stay in `pipeline.rs`; this file only decides which of them run again,
//! so a session's re-run and a fresh run are one implementation and give
//! the same result.
//!
//! What each stage's result depends on, so what a run redoes, is the
//! table of [`Session`]'s docs (also in docs/ARCHITECTURE.md).

use super::{
    append, metric_of, Grid, quad_edge_length, quad_passes, quality_report, retry_densities, size_grid, stage0, surface_area,
    validate_quads, ComponentReport, ComponentStages, CurvatureRetry, FeatureSummary, Progress, QuadMesh, QuadPass,
    Reference, RemeshOptions, RemeshReport, RemeshResult, SkippedComponent, SmallComponents, StageReports, StageTimings,
    MIN_COMPONENT_TARGET_FACES, STAGES,
};
use super::{clean_triangulation, CleanComponent};
use crate::clock::Stopwatch;
use crate::error::Error;
use crate::features::{detect_features, find_edge, FeatureOptions, Features};
use crate::field::{check_strokes, compute_cross_field, CrossField, FieldOptions};
use crate::mesh::{SurfaceMesh, VertexId};
use crate::param::ParamOptions;
use crate::retess::RetessReport;
use crate::ricci::{ConformalMetric, RicciOptions};
use crate::summary::mesh_info;
use std::collections::{BTreeSet, HashMap};

/// How far (as a factor either way) the quad edge length the density asks
/// for may move from the one stage 0's triangles were made at before a
/// session re-tessellates: √2, a factor 2 in quad count. Within it the
/// triangles still fit the grid (stage 0 sizes them between a quarter of
/// the quad length and the quad length, shortened to the deviation budget
/// anyway), and a density change stays a parameterization-only re-run;
/// beyond it, stage 0 and every stage after it run again.
pub const SESSION_RETESS_TOLERANCE: f64 = std::f64::consts::SQRT_2;

/// A loaded mesh with the user's feature edits, strokes and every stage's
/// cached result per component.
///
/// # What each stage's result depends on
///
/// The caches nest in the order of the stages, so recomputing a stage drops
/// everything after it (the dependency rule is the shape of the types):
///
/// | stage | cached on | re-runs when |
/// |---|---|---|
/// | needle collapses, cap flips, features (per component) | `Part::cache` | the feature options in the component's own numbering change: angle, minimum curve length, user edges, edits ([`Session::edit_features`]) of this component |
/// | stage 0 | `Prepared::base` | the features re-ran, `retessellate` changed, or the edge length the density asks for left [`SESSION_RETESS_TOLERANCE`] of the one the triangles were made at |
/// | cross field + Ricci flow | `Base::fields` (one entry per field options: the first field and the curvature retry's) | stage 0 re-ran, the field options changed (strokes: the options' plus [`Session::set_strokes`]), or the Ricci options changed (flow only) |
/// | grid sizing, parameterization, extraction, report, with refinement and the retries | nothing | every run (the density, the grid deviation, the refinement and retry options and the parameterization options act only here) |
///
/// Whether the curvature retry runs depends on the first quad pass, so a
/// density change can start it; its field is then computed and kept for as
/// long as each run uses it (a run drops the fields it did not use).
///
/// ```
/// use ricciquad::mesh::{shapes, SurfaceMesh};
/// use ricciquad::pipeline::{RemeshOptions, Session};
/// let mut session = Session::new(SurfaceMesh::new(&shapes::cube(4)).unwrap());
/// let mut options = RemeshOptions::default();
/// options.param = options.param.with_target_faces(96);
/// let first = session.remesh(&options).unwrap();
/// options.param = options.param.with_target_faces(150);
/// let denser = session.remesh(&options).unwrap(); // parameterization and extraction only
/// assert!(first.report.timings_ms.cross_field.is_some());
/// assert!(denser.report.timings_ms.cross_field.is_none());
/// ```
#[derive(Clone, Debug)]
pub struct Session {
    mesh: SurfaceMesh,
    parts: Vec<Part>,
    total_area: f64,
    /// Feature edges the user added, as sorted input vertex pairs.
    added: BTreeSet<[u32; 2]>,
    /// Feature edges the user removed, as sorted input vertex pairs.
    removed: BTreeSet<[u32; 2]>,
    strokes: Vec<Vec<[f64; 3]>>,
    /// The strokes the last run checked against the mesh.
    checked_strokes: Option<Vec<Vec<[f64; 3]>>>,
    /// The features of the whole input (for its summary and a
    /// multi-component quality report), keyed by their options.
    input_features: Option<(FeatureOptions, Features)>,
    last_options: Option<RemeshOptions>,
}

/// One connected component of the input and its cached stages.
#[derive(Clone, Debug)]
struct Part {
    mesh: SurfaceMesh,
    /// Input vertex of each of its vertices.
    original_vertices: Vec<VertexId>,
    /// The inverse of `original_vertices`.
    local: HashMap<u32, u32>,
    area: f64,
    /// Stage 1, keyed by the feature options in the part's numbering and
    /// whether stage 0 runs (which decides the needle collapses).
    cache: Option<((FeatureOptions, bool), Prepared)>,
}

/// A component cleaned and with its features detected.
#[derive(Clone, Debug)]
struct Prepared {
    clean: CleanComponent,
    input_features: Features,
    /// Stage 0, keyed by its edge length (`None`: turned off).
    base: Option<(Option<f64>, Base)>,
}

/// The mesh and features stages 2–6 run on.
#[derive(Clone, Debug)]
struct Base {
    mesh: SurfaceMesh,
    features: Features,
    report: Option<RetessReport>,
    /// Stages 2–3 per field options.
    fields: Vec<FieldEntry>,
}

/// A cross field and the metric of its cones.
#[derive(Clone, Debug)]
struct FieldEntry {
    options: FieldOptions,
    field: CrossField,
    ricci: RicciOptions,
    metric: ConformalMetric,
    /// Used by the current run; entries the last run did not use are dropped.
    used: bool,
}

impl Session {
    /// A session on `mesh` (loaded and validated, e.g. by
    /// [`crate::input::load_mesh`]), without edits or strokes. O(V + F):
    /// the components are split here, once.
    pub fn new(mesh: SurfaceMesh) -> Session {
        let parts: Vec<Part> = mesh
            .split_components()
            .into_iter()
            .map(|(part, original_vertices)| Part {
                local: original_vertices.iter().enumerate().map(|(i, v)| (v.0, i as u32)).collect(),
                area: surface_area(&part),
                mesh: part,
                original_vertices,
                cache: None,
            })
            .collect();
        let total_area = parts.iter().map(|p| p.area).sum();
        Session {
            mesh,
            parts,
            total_area,
            added: BTreeSet::new(),
            removed: BTreeSet::new(),
            strokes: Vec::new(),
            checked_strokes: None,
            input_features: None,
            last_options: None,
        }
    }

    /// The mesh the session remeshes.
    pub fn mesh(&self) -> &SurfaceMesh {
        &self.mesh
    }

    /// Makes the edges `add` features and the edges `remove` not, given as
    /// pairs of input vertex indices (either order), on top of the
    /// detection and of earlier edits; an edge in both ends removed.
    /// Boundary edges always stay features. The next run re-runs from the
    /// features, in the components the edits touch.
    ///
    /// # Errors
    /// [`Error::NotAnEdge`] naming the first pair that is not an edge of the
    /// input; then no edit is applied.
    pub fn edit_features(&mut self, add: &[[u32; 2]], remove: &[[u32; 2]]) -> Result<(), Error> {
        if let Some(&[i, j]) = add.iter().chain(remove).find(|&&[i, j]| find_edge(&self.mesh, i, j).is_none()) {
            return Err(Error::NotAnEdge { vertices: [i, j] });
        }
        let sorted = |[i, j]: [u32; 2]| [i.min(j), i.max(j)];
        for &pair in add {
            self.removed.remove(&sorted(pair));
            self.added.insert(sorted(pair));
        }
        for &pair in remove {
            self.added.remove(&sorted(pair));
            self.removed.insert(sorted(pair));
        }
        Ok(())
    }

    /// Forgets every feature edit: the features are the detected ones again.
    pub fn clear_feature_edits(&mut self) {
        self.added.clear();
        self.removed.clear();
    }

    /// The edits so far: the added and the removed edges, as sorted pairs.
    pub fn feature_edits(&self) -> (Vec<[u32; 2]>, Vec<[u32; 2]>) {
        (self.added.iter().copied().collect(), self.removed.iter().copied().collect())
    }

    /// Sets the orientation strokes (replacing earlier ones; empty: none),
    /// polylines in space near the surface ([`FieldOptions::strokes`]);
    /// they are used on top of the strokes of the options of each run.
    ///
    /// # Errors
    /// As [`check_strokes`]: [`Error::InvalidOption`] for a malformed
    /// stroke, [`Error::StrokeOffSurface`] for a point too far from the
    /// surface; then the strokes are unchanged.
    pub fn set_strokes(&mut self, strokes: Vec<Vec<[f64; 3]>>) -> Result<(), Error> {
        check_strokes(&self.mesh, &strokes)?;
        self.strokes = strokes;
        Ok(())
    }

    /// The strokes set with [`Self::set_strokes`].
    pub fn strokes(&self) -> &[Vec<[f64; 3]>] {
        &self.strokes
    }

    /// The options of the last successful run, as the caller gave them.
    pub fn last_options(&self) -> Option<&RemeshOptions> {
        self.last_options.as_ref()
    }

    /// `options` with the session's inputs applied: the added edges join
    /// the user edges, the removed ones the removed edges, the strokes
    /// follow the options' own.
    pub fn effective_options(&self, options: &RemeshOptions) -> RemeshOptions {
        let mut effective = options.clone();
        let features = &mut effective.features;
        if !self.added.is_empty() {
            match &mut features.user_edges {
                Some(edges) => edges.extend(self.added.iter().copied()),
                None => {
                    // Without user edges "replace" has nothing to replace with.
                    features.user_edges = Some(self.added.iter().copied().collect());
                    features.replace_detected = false;
                }
            }
        }
        features.removed_edges.extend(self.removed.iter().copied());
        effective.field.strokes.extend(self.strokes.iter().cloned());
        effective
    }

    /// [`Self::remesh_with_progress`] without progress events.
    ///
    /// # Errors
    /// As [`super::remesh`].
    pub fn remesh(&mut self, options: &RemeshOptions) -> Result<RemeshResult, Error> {
        self.remesh_with_progress(options, &mut |_| {})
    }

    /// Runs the method with `options` (plus the session's edits and
    /// strokes, [`Self::effective_options`]), from the first stage whose
    /// inputs changed since the stage last ran (the table of [`Session`]);
    /// the result equals [`super::remesh`]'s on the same
    /// inputs. Stages that did not run have no entry in
    /// [`RemeshReport::timings_ms`]. `progress` gets every stage's event,
    /// reused or not, in the order a fresh run sends them.
    ///
    /// # Errors
    /// As [`super::remesh`]; after an error the cached stages that did not
    /// fail are kept.
    pub fn remesh_with_progress(
        &mut self,
        options: &RemeshOptions,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<RemeshResult, Error> {
        let effective = self.effective_options(options);
        if self.checked_strokes.as_ref() != Some(&effective.field.strokes) {
            check_strokes(&self.mesh, &effective.field.strokes)?;
            self.checked_strokes = Some(effective.field.strokes.clone());
        }
        let clock = Stopwatch::start();
        let mesh = &self.mesh;
        let input_features =
            cached(&mut self.input_features, effective.features.clone(), |features| detect_features(mesh, features))?;
        let input = mesh_info(mesh, input_features);
        let (large, small): (Vec<&mut Part>, Vec<&mut Part>) =
            self.parts.iter_mut().partition(|p| p.mesh.face_count() >= effective.min_component_faces);
        if large.is_empty() {
            let largest_faces = small.iter().map(|p| p.mesh.face_count()).max().unwrap_or(0);
            return Err(Error::TooSmall { largest_faces, min_faces: effective.min_component_faces });
        }

        let count = large.len();
        let mut merged = QuadMesh::default();
        let mut stages = Vec::with_capacity(count);
        let mut reports = Vec::with_capacity(count);
        let mut timings = StageTimings::default();
        for (index, part) in large.into_iter().enumerate() {
            let mut param_options = effective.param.clone();
            if param_options.edge_length.is_none() {
                // Resolved here, on the input: the default (a quad per input
                // vertex) would otherwise count the re-tessellated vertices.
                let target = param_options.target_faces.unwrap_or(mesh.vertex_count());
                let share = part.area / self.total_area;
                // A small part next to a huge one would get a share of a few
                // quads and extract none: give every component a floor.
                let floor = MIN_COMPONENT_TARGET_FACES.min(target);
                param_options = param_options.with_target_faces(((target as f64 * share).round() as usize).max(floor));
            }
            let mut report_stage = |stage: &'static str, residual: Option<f64>| {
                let done = index * STAGES.len() + STAGES.iter().position(|s| *s == stage).unwrap_or(0) + 1;
                progress(&Progress {
                    stage,
                    component: index,
                    components: count,
                    fraction: done as f64 / (count * STAGES.len()) as f64,
                    elapsed_ms: clock.elapsed_ms(),
                    residual,
                });
            };
            let coarse = below_default_density(&effective.param, mesh.vertex_count(), self.total_area);
            let too_coarse = |error| read_as_too_coarse(error, coarse);
            let (component, report) = part.remesh(&effective, &param_options, &mut report_stage).map_err(too_coarse)?;
            if effective.validate_output {
                validate_quads(&component.extraction.mesh, &component.mesh, &report.quad).map_err(too_coarse)?;
            }
            timings.add(&report.timings_ms);
            let offset = append(&mut merged, &component.extraction.mesh);
            stages.push(ComponentStages { quad_vertex_offset: offset, ..component });
            reports.push(report);
        }
        let mut skipped = Vec::new();
        for part in small {
            if effective.small_components == SmallComponents::Copy {
                append(&mut merged, &QuadMesh::from_triangles(&part.mesh));
            }
            skipped.push(SkippedComponent { faces: part.mesh.face_count(), action: effective.small_components });
        }

        let report_clock = Stopwatch::start();
        let quad = if count == 1 && skipped.is_empty() {
            reports[0].quad.clone()
        } else {
            let quad = quality_report(&merged, mesh, &input_features.edges);
            timings.add(&StageTimings { report: Some(report_clock.elapsed_ms()), ..StageTimings::default() });
            quad
        };
        timings.total = clock.elapsed_ms();
        let report = RemeshReport {
            input,
            repair: None,
            stages: reports[0].stages.clone(),
            quad,
            timings_ms: timings,
            components: reports,
            skipped_components: skipped,
        };
        self.last_options = Some(options.clone());
        Ok(RemeshResult { quad_mesh: merged, report, stages })
    }
}

impl Part {
    /// Stages 0–6 on this component, each from its cache when its inputs
    /// are those it last ran with.
    fn remesh(
        &mut self,
        options: &RemeshOptions,
        param_options: &ParamOptions,
        report_stage: &mut dyn FnMut(&'static str, Option<f64>),
    ) -> Result<(ComponentStages, ComponentReport), Error> {
        let clock = Stopwatch::start();
        let mut spent = StageTimings::default();
        let input_faces = self.mesh.face_count();

        // Keyed in the component's own numbering: an edit elsewhere leaves it alone.
        let mut local = options.features.renumbered(|i| self.local.get(&i).copied());
        // Without "replace", no user edges and none in this component detect
        // the same features: one key, so an edit elsewhere is no change here.
        if !local.replace_detected && local.user_edges.as_ref().is_some_and(Vec::is_empty) {
            local.user_edges = None;
        }
        let (part, original_vertices) = (&self.mesh, &self.original_vertices);
        let prepared = cached(&mut self.cache, (local, options.retessellate), |(local, retessellate)| {
            let lap = Stopwatch::start();
            let clean = clean_triangulation(part.clone(), original_vertices, local, !retessellate);
            let input_features = detect_features(&clean.mesh, &clean.feature_options)?;
            spent.features = Some(lap.elapsed_ms());
            Ok(Prepared { clean, input_features, base: None })
        })?;
        let Prepared { clean, input_features, base } = prepared;

        let stage0_length = match (options.retessellate, options.retess_edge_length) {
            (false, _) => None,
            (true, Some(length)) => Some(length),
            (true, None) => {
                // Resolved on the cleaned input: a fresh run's length, unless
                // the triangles at hand were made at one close enough.
                let wanted = quad_edge_length(&clean.mesh, param_options);
                let made_at = base.as_ref().and_then(|(length, _)| *length);
                Some(made_at.filter(|&h| (wanted / h).max(h / wanted) <= SESSION_RETESS_TOLERANCE).unwrap_or(wanted))
            }
        };
        let base = cached(base, stage0_length, |&length| {
            let lap = Stopwatch::start();
            let (mesh, features, report) =
                stage0(&clean.mesh, input_features, clean.feature_options.angle_degrees, length)?;
            spent.retessellation = length.map(|_| lap.elapsed_ms());
            Ok(Base { mesh, features, report, fields: Vec::new() })
        })?;
        report_stage("features", None);
        let Base { mesh, features, report: retess_report, fields } = base;
        for entry in fields.iter_mut() {
            entry.used = false;
        }
        let reference = Reference { mesh: &clean.mesh, feature_edges: &input_features.edges };
        let grid = size_grid(mesh, features, options, param_options, clean.mesh.bbox_diagonal());

        let first = field_entry(fields, mesh, features, &options.field, &options.ricci, &mut spent, report_stage)?;
        let entry = &fields[first];
        let (mut pass, mut refinement) =
            quad_passes(mesh, features, &entry.field, &entry.metric, options, &grid, &reference, report_stage)?;
        spent.add(&pass.timings);
        let mut chosen = first;
        // The retries skip the CG comparison ([`QuadPass::keep_first_cg`]).
        let first_cg = pass.param.diagnostics.cg.clone();
        let grid = Grid { options: grid.options.with_compare_cg(false), ..grid };

        let mut curvature_retry = None;
        let retry_weight = options.retry_curvature_alignment.filter(|&w| w != options.field.curvature_alignment);
        if let (Some(weight), false) = (retry_weight, pass.is_acceptable()) {
            let mut retry = CurvatureRetry {
                curvature_alignment: weight,
                missed_before: pass.missed_bounds(),
                missed_after: None,
                error: None,
                kept: false,
            };
            // Like a refinement pass, the retry reports no stage of its own.
            let mut silent = |_: &'static str, _: Option<f64>| {};
            let field_options = options.field.clone().with_curvature_alignment(weight);
            let second = field_entry(fields, mesh, features, &field_options, &options.ricci, &mut spent, &mut silent)
                .and_then(|index| {
                    let entry = &fields[index];
                    let passes =
                        quad_passes(mesh, features, &entry.field, &entry.metric, options, &grid, &reference, &mut silent)?;
                    Ok((index, passes))
                });
            match second {
                Ok((index, (second_pass, second_refinement))) => {
                    spent.add(&second_pass.timings);
                    retry.missed_after = Some(second_pass.missed_bounds());
                    retry.kept = second_pass.improves_on(&pass);
                    if retry.kept {
                        (pass, refinement, chosen) = (second_pass, second_refinement, index);
                    }
                }
                Err(error) => retry.error = Some(error.to_string()),
            }
            curvature_retry = Some(retry);
        }
        let entry = &fields[chosen];
        let mut density_retry = None;
        if options.retry_densities && !pass.is_acceptable() {
            density_retry = Some(retry_densities(
                mesh,
                features,
                &entry.field,
                &entry.metric,
                &mut pass,
                &mut spent,
                options,
                &grid,
                &reference,
            ));
        }
        report_stage("report", None);
        pass.keep_first_cg(&first_cg);
        let QuadPass { param, extraction, motorcycle, quad, .. } = pass;
        let timings = StageTimings { total: clock.elapsed_ms(), ..spent };

        let report = ComponentReport {
            input_faces,
            collapsed_needles: clean.collapsed_needles,
            flipped_caps: clean.flipped_caps,
            retessellation: retess_report.clone(),
            stages: StageReports {
                features: FeatureSummary::of(features),
                cross_field: entry.field.summary(),
                ricci: entry.metric.diagnostics.clone(),
                param: param.diagnostics.clone(),
            },
            grid: grid.report,
            quad,
            extraction: extraction.defects.clone(),
            refinement,
            curvature_retry,
            density_retry,
            timings_ms: timings,
        };
        let stages = ComponentStages {
            input: clean.mesh.clone(),
            original_vertices: clean.original_vertices.clone(),
            input_features: input_features.clone(),
            mesh: mesh.clone(),
            features: features.clone(),
            field: entry.field.clone(),
            metric: entry.metric.clone(),
            param,
            extraction,
            motorcycle,
            quad_vertex_offset: 0,
        };
        fields.retain(|e| e.used);
        Ok((stages, report))
    }
}

/// The requested and the default quad count of the whole input, `(requested,
/// default)`, when `options` ask for a density (a quad count, or an edge
/// length over the input's `total_area`) below the default, a quad per
/// input vertex. Every component gets the same share of both (by area), so
/// the comparison is the same for each of them.
fn below_default_density(options: &ParamOptions, input_vertices: usize, total_area: f64) -> Option<(usize, usize)> {
    let requested = match (options.edge_length, options.target_faces) {
        (Some(length), _) => total_area / (length * length),
        (None, Some(faces)) => faces as f64,
        (None, None) => return None,
    };
    (requested < input_vertices as f64).then(|| (requested.round() as usize, input_vertices))
}

/// `error`, or [`Error::DensityTooCoarse`] when it is the extraction's
/// failure to close the integer grid into a valid quad mesh (no quad, a
/// face that is not a quad, a broken topology) on a component asked for
/// fewer quads than the default (`coarse`, from [`below_default_density`]).
/// There the grid is coarser than the cones and feature curves it must
/// keep apart, and the rounding merges them (docs/ARCHITECTURE.md, "Current
/// limits"): a count to raise, not a bug. At the default density or finer
/// the same failure stays [`Error::Internal`].
fn read_as_too_coarse(error: Error, coarse: Option<(usize, usize)>) -> Error {
    match (error, coarse) {
        (Error::Internal { stage: "extraction", message }, Some((requested, suggested))) => {
            Error::DensityTooCoarse { requested, suggested, reason: message }
        }
        (error, _) => error,
    }
}

/// Stages 2–3 with `field_options` and `ricci_options` on `mesh`: the index
/// of the entry of `fields` holding them, computed (and timed in `spent`)
/// only where the cached entry's options differ. Sends the `cross_field`
/// and `ricci` events, each when its stage is done or found.
fn field_entry(
    fields: &mut Vec<FieldEntry>,
    mesh: &SurfaceMesh,
    features: &Features,
    field_options: &FieldOptions,
    ricci_options: &RicciOptions,
    spent: &mut StageTimings,
    report_stage: &mut dyn FnMut(&'static str, Option<f64>),
) -> Result<usize, Error> {
    let index = match fields.iter().position(|e| e.options == *field_options) {
        Some(index) => {
            report_stage("cross_field", None);
            let entry = &mut fields[index];
            if entry.ricci != *ricci_options {
                let (metric, ms) = metric_of(mesh, &entry.field, ricci_options)?;
                spent.add(&StageTimings { ricci: Some(ms), ..StageTimings::default() });
                (entry.ricci, entry.metric) = (ricci_options.clone(), metric);
            }
            index
        }
        None => {
            let lap = Stopwatch::start();
            let field = compute_cross_field(mesh, features, field_options)?;
            spent.add(&StageTimings { cross_field: Some(lap.elapsed_ms()), ..StageTimings::default() });
            report_stage("cross_field", None);
            let (metric, ms) = metric_of(mesh, &field, ricci_options)?;
            spent.add(&StageTimings { ricci: Some(ms), ..StageTimings::default() });
            let entry = FieldEntry { options: field_options.clone(), field, ricci: ricci_options.clone(), metric, used: false };
            fields.push(entry);
            fields.len() - 1
        }
    };
    fields[index].used = true;
    report_stage("ricci", fields[index].metric.diagnostics.residuals.last().copied());
    Ok(index)
}

/// The value in `slot` when it was computed for `key`, else `compute(&key)`'s,
/// stored with `key` (a failed compute leaves the slot empty).
fn cached<K: PartialEq, V>(
    slot: &mut Option<(K, V)>,
    key: K,
    compute: impl FnOnce(&K) -> Result<V, Error>,
) -> Result<&mut V, Error> {
    let value = match slot.take() {
        Some((k, v)) if k == key => v,
        _ => compute(&key)?,
    };
    Ok(&mut slot.insert((key, value)).1)
}
