//! Stage 3 — dynamic discrete Ricci flow: a conformal change of the input
//! metric that is flat everywhere except at prescribed cones (paper §2.1,
//! §3.2, Algorithm 1).
//!
//! **Unknowns.** A conformal factor u_v per vertex; edge lengths are
//! l_ij = e^{(u_i+u_j)/2}·l̄_ij (vertex scaling with the ½ of Luo 2004 and
//! Springborn, Schröder, Pinkall 2008; the paper's e^{u_i} l̄ e^{u_j} is the
//! same with u doubled). A uniform shift u + c scales every length by e^c.
//!
//! **Solver.** Newton's method on the convex energy E(u) whose gradient is
//! K(u) − K̄ (closed form with Milnor's Lobachevsky function, see
//! `intrinsic.rs`) and whose Hessian is the cotangent Laplacian with weights
//! ½(cot α + cot β) (paper Eq. 7): solve H δu = K̄ − K with one vertex
//! pinned, backtrack on E (Armijo), stop when max_v |K̄_v − K_v| < tolerance.
//! Once a Hessian has been factored, later steps first try conjugate
//! gradients preconditioned with those factors (an inexact Newton step),
//! and factor anew only when that does not converge quickly (`linear.rs`).
//!
//! **Dynamic part.** The input is first made intrinsically Delaunay by
//! metric-preserving flips; then after every trial step the triangulation is
//! flipped back to Delaunay for the current metric with Ptolemy's relation on
//! the base lengths l̄ (Gillespie, Springborn, Crane 2021), so the energy is
//! the globally convex one of Springborn 2020 and triangle inequalities never
//! fail. The vertex set never changes; the final intrinsic triangulation and
//! its lengths are part of the output.
//!
//! **Invariants needed:** targets with one value per vertex, cone angles
//! positive and Σ K̄ = 2πχ to 1e-12 (checked). **Given:** on success, every
//! |K̄_v − K_v| < tolerance on `triangulation` with `lengths`, all finite, and
//! the triangulation is intrinsically Delaunay (interior edges).
//!
//! ```
//! use ricciquad::mesh::{IndexedMesh, SurfaceMesh, VertexData};
//! use ricciquad::ricci::{ricci_flow, CurvatureTargets, RicciOptions};
//! // A tetrahedron with its curvature moved to a regular tetrahedron's: π at each corner.
//! let tet = IndexedMesh {
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! };
//! let mesh = SurfaceMesh::new(&tet).unwrap();
//! let targets = CurvatureTargets { target: VertexData::filled(4, std::f64::consts::PI) };
//! let metric = ricci_flow(&mesh, &targets, &RicciOptions::DEFAULT).unwrap();
//! let l = metric.lengths.as_slice();
//! assert!(l.iter().all(|x| (x - l[0]).abs() < 1e-8 * l[0])); // all edges equal
//! ```

// `!(x < tol)` is deliberate throughout: it is true for NaN, which must
// count as "not converged" / "invalid", unlike `x >= tol`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod intrinsic;
mod linear;
mod lobachevsky;
mod options;
mod targets;

pub use lobachevsky::lobachevsky;
pub use options::{Gauge, RicciOptions};
pub use targets::{farthest_quarter_cones, farthest_vertices, CurvatureTargets};

use crate::error::Error;
use crate::mesh::{EdgeData, HalfedgeMesh, SurfaceMesh, VertexData, VertexId};
use crate::clock::Stopwatch;
use intrinsic::{triangle_angles, FlipKind, IntrinsicTriangulation};
use linear::{HessianPattern, NewtonSolver};
use serde::Serialize;
use std::f64::consts::PI;

const STAGE: &str = "ricci flow";
/// Armijo sufficient-decrease constant of the line search.
const ARMIJO: f64 = 1e-4;
/// Smallest step fraction tried before declaring a stall.
const MIN_STEP: f64 = 1e-10;

/// How the flow went; what `ricciquad ricci` prints (paper Fig. 9 plots
/// `residuals` against `times_ms`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RicciDiagnostics {
    /// Newton iterations taken.
    pub iterations: usize,
    /// max_v |K̄_v − K_v| before the first iteration and after each one.
    pub residuals: Vec<f64>,
    /// Milliseconds since the start at which each entry of `residuals` was reached.
    pub times_ms: Vec<f64>,
    /// Metric-preserving flips that made the input intrinsically Delaunay.
    pub initial_flips: usize,
    /// Ptolemy flips during the flow (accepted steps only).
    pub flow_flips: usize,
    /// `initial_flips + flow_flips`.
    pub flips: usize,
    /// Symbolic analyses of the Newton matrix (a new one only after flips
    /// changed the connectivity; otherwise the analysis is reused).
    pub symbolic_analyses: usize,
    /// Numeric factorizations of the Newton matrix (the others of the
    /// `iterations` were solved by CG preconditioned with earlier factors).
    pub factorizations: usize,
    /// Conjugate gradient iterations, over all attempts.
    pub cg_iterations: usize,
    /// Backtracking halvings over all iterations.
    pub line_search_halvings: usize,
    /// min_v u_v (after the gauge).
    pub u_min: f64,
    /// max_v u_v (after the gauge).
    pub u_max: f64,
    /// Area distortion: max_v / min_v of the area scale e^{2u_v}.
    pub area_scale_ratio: f64,
    /// |Σ K̄ − 2πχ| of the targets.
    pub gauss_bonnet_error: f64,
    /// Total milliseconds.
    pub ms: f64,
}

/// The flat cone metric found by [`ricci_flow`]; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct ConformalMetric {
    /// Conformal factor per original vertex, normalized by the gauge.
    pub u: VertexData<f64>,
    /// The intrinsic Delaunay triangulation the metric lives on: same
    /// vertices as the input, connectivity changed by flips (it may contain
    /// self-loops and multi-edges); edge ids are its own.
    pub triangulation: HalfedgeMesh,
    /// Base lengths l̄ on `triangulation` (Penner coordinates of the input's
    /// conformal class): `lengths[e] = e^{(u_i+u_j)/2} · base_lengths[e]`.
    pub base_lengths: EdgeData<f64>,
    /// Final edge lengths on `triangulation`: the flat cone metric.
    pub lengths: EdgeData<f64>,
    /// The targets the metric reaches.
    pub targets: CurvatureTargets,
    /// Iterations, residual history, flips, distortion.
    pub diagnostics: RicciDiagnostics,
}

impl ConformalMetric {
    /// Curvature K_v of the output metric (interior 2π − Σθ, boundary π − Σθ).
    pub fn curvature(&self) -> VertexData<f64> {
        let m = &self.triangulation;
        let mut k = VertexData::from_vec(m.vertices().map(|v| if m.is_boundary_vertex(v) { PI } else { 2.0 * PI }).collect());
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            let (alpha, _) = triangle_angles(hs.map(|h| self.lengths[m.edge(h)]));
            for i in 0..3 {
                k[m.tail(hs[(i + 2) % 3])] -= alpha[i];
            }
        }
        k
    }

    /// max_v |K̄_v − K_v| of the output.
    pub fn max_curvature_error(&self) -> f64 {
        let k = self.curvature();
        k.iter().map(|(v, &kv)| (kv - self.targets.target[v]).abs()).fold(0.0, f64::max)
    }

    /// Checks the guarantees of the [module docs](self): finite positive
    /// lengths satisfying every triangle inequality, every interior edge
    /// intrinsically Delaunay (cos α + cos β ≥ 0 up to 1e-9), and curvature
    /// within `tolerance`.
    ///
    /// # Errors
    /// [`Error::Internal`] naming the broken invariant.
    pub fn validate(&self, tolerance: f64) -> Result<(), Error> {
        let m = &self.triangulation;
        let internal = |message: String| Error::Internal { stage: STAGE, message };
        if self.lengths.len() != m.edge_count() || self.u.len() != m.vertex_count() {
            return Err(internal("container sizes do not match the triangulation".into()));
        }
        for f in m.faces() {
            let [a, b, c] = m.face_halfedges(f).map(|h| self.lengths[m.edge(h)]);
            if !(a > 0.0 && b > 0.0 && c > 0.0 && a.is_finite() && b.is_finite() && c.is_finite()) {
                return Err(internal(format!("face {f} has a non-positive or non-finite length")));
            }
            if a > b + c || b > a + c || c > a + b {
                return Err(internal(format!("face {f} violates the triangle inequality")));
            }
        }
        for e in m.edges() {
            let h = m.edge_halfedge(e);
            let t = m.twin(h);
            if m.is_boundary_halfedge(h) || m.is_boundary_halfedge(t) || m.face(h) == m.face(t) {
                continue;
            }
            let cosine = |g| {
                let (a, b, c) = (self.lengths[m.edge(m.next(g))], self.lengths[m.edge(m.prev(g))], self.lengths[e]);
                (a * a + b * b - c * c) / (2.0 * a * b)
            };
            if cosine(h) + cosine(t) < -1e-9 {
                return Err(internal(format!("edge {e} is not Delaunay")));
            }
        }
        let error = self.max_curvature_error();
        if !(error < tolerance) {
            return Err(internal(format!("curvature error {error:.3e} exceeds {tolerance:.1e}")));
        }
        Ok(())
    }
}

/// Runs the dynamic discrete Ricci flow from the input metric of `mesh` to
/// the flat metric with curvature `targets`; see the [module docs](self).
///
/// # Errors
/// - [`Error::InvalidOption`] for targets that fail [`CurvatureTargets::check`]
///   (count, Gauss–Bonnet) or bad options (tolerance ≤ 0, pinned vertex out
///   of range);
/// - [`Error::ImpossibleCone`] for a target cone angle ≤ 0, checked before
///   any solve (no flat metric has it; the flow would diverge);
/// - [`Error::NotConverged`] when `max_iterations` pass, the line search
///   stalls, or the metric stops being finite (e.g. with flips disabled on a
///   mesh with slivers);
/// - [`Error::Linear`] when the Newton matrix is not numerically positive
///   definite (a degenerate metric).
pub fn ricci_flow(mesh: &SurfaceMesh, targets: &CurvatureTargets, options: &RicciOptions) -> Result<ConformalMetric, Error> {
    let clock = Stopwatch::start();
    let connectivity = mesh.connectivity();
    let n = connectivity.vertex_count();
    if !(options.tolerance > 0.0) {
        return Err(Error::invalid_option("tolerance", "must be positive"));
    }
    let pinned = match options.gauge {
        Gauge::Pin(v) if v.idx() >= n => {
            return Err(Error::invalid_option("gauge", format!("vertex {v} out of range")));
        }
        Gauge::Pin(v) => v,
        _ => VertexId(0),
    };
    targets.check(connectivity, options.gauss_bonnet_tolerance)?;
    let gauss_bonnet_error = targets.gauss_bonnet_error(connectivity);
    let target = &targets.target;
    let flip_limit = 50 * connectivity.edge_count() + 1000;
    let not_converged = |iterations: usize, residual: f64| Error::NotConverged { stage: STAGE, iterations, residual };

    let mut u = VertexData::filled(n, 0.0);
    let mut state = IntrinsicTriangulation::new(connectivity.clone(), mesh.edge_lengths());
    let initial_flips = if options.flips {
        state.make_delaunay(&u, FlipKind::Euclidean, flip_limit).ok_or_else(|| not_converged(0, f64::INFINITY))?
    } else {
        0
    };
    let mut current = state.evaluate(&u, target);
    let mut residuals = vec![current.residual];
    let mut times_ms = vec![clock.elapsed_ms()];
    let (mut flow_flips, mut halvings, mut iterations) = (0, 0, 0);
    let mut solver = NewtonSolver::new();
    // Rebuilt only after steps whose flips changed the connectivity.
    let mut pattern: Option<HessianPattern> = None;
    let mut pattern_changed = true;

    while !(current.residual < options.tolerance) {
        if iterations >= options.max_iterations || !current.residual.is_finite() {
            return Err(not_converged(iterations, current.residual));
        }
        iterations += 1;
        // Newton step: H δu = −(K − K̄) on the vertices other than `pinned`.
        if pattern_changed {
            pattern = None;
        }
        let pattern = pattern.get_or_insert_with(|| HessianPattern::new(&state.mesh, pinned));
        let hessian = pattern.assemble(&state.cotan_weights(&u));
        let rhs: Vec<f64> = connectivity.vertices().filter(|&v| v != pinned).map(|v| -current.gradient[v]).collect();
        // Forcing term of the inexact Newton step (see `linear`): a linear
        // residual of at most 0.1·‖g‖∞·‖g‖₂, below the quadratic term it
        // competes with, but never asked below a hundredth of the tolerance.
        let norm = rhs.iter().map(|g| g * g).sum::<f64>().sqrt();
        let eta = (1e-2_f64).min(0.1 * current.residual).max(1e-2 * options.tolerance / norm);
        let reduced = solver.solve(&hessian, &rhs, pattern_changed, eta)?;
        // The pinned vertex has no row (index out of range): δu = 0 there.
        let direction = pattern.index.map(|&i| reduced.get(i).copied().unwrap_or(0.0));
        let slope: f64 = direction.as_slice().iter().zip(current.gradient.as_slice()).map(|(d, g)| d * g).sum();
        if !(slope < 0.0) {
            return Err(not_converged(iterations, current.residual));
        }

        // Backtracking on E, each trial flipped to Delaunay for its own metric.
        let mut step = 1.0;
        let accepted = loop {
            let trial_u = VertexData::from_vec(u.as_slice().iter().zip(direction.as_slice()).map(|(a, d)| a + step * d).collect());
            let mut trial = state.clone();
            let flips = if options.flips { trial.make_delaunay(&trial_u, FlipKind::Ptolemy, flip_limit) } else { Some(0) };
            if let Some(flips) = flips {
                let eval = trial.evaluate(&trial_u, target);
                let decrease = eval.energy - current.energy;
                // Near the solution E changes by less than its rounding; then
                // accept a step that shrinks the residual instead. The
                // rounding of a sum of n terms grows like √n·ε·Σ|term|
                // (random-walk bound): with a fixed 1e-14·Σ|term| the full
                // Newton steps of a 231k-face mesh were rejected as "energy
                // went up" for 15 iterations, each halved 3–5 times.
                let terms = connectivity.face_count().max(1) as f64;
                let rounding = 1e-14_f64.max(4.0 * f64::EPSILON * terms.sqrt()) * current.magnitude.max(eval.magnitude);
                let sufficient = decrease <= ARMIJO * step * slope;
                let flat_but_better = decrease <= rounding && eval.residual < current.residual;
                // Stay among metrics whose triangles all exist (the Hessian
                // is singular on degenerate ones): a damped Newton method.
                let valid = eval.degenerate_faces <= current.degenerate_faces;
                if valid && eval.residual.is_finite() && (sufficient || flat_but_better) {
                    break Some((trial, trial_u, eval, flips));
                }
            }
            step *= 0.5;
            halvings += 1;
            if step < MIN_STEP {
                break None;
            }
        };
        let Some((trial, trial_u, eval, flips)) = accepted else {
            return Err(not_converged(iterations, current.residual));
        };
        pattern_changed = flips > 0;
        flow_flips += flips;
        state = trial;
        u = trial_u;
        current = eval;
        residuals.push(current.residual);
        times_ms.push(clock.elapsed_ms());
    }

    apply_gauge(&mut u, &state, options.gauge);
    let lengths = state.lengths(&u);
    let u_min = u.as_slice().iter().copied().fold(f64::INFINITY, f64::min);
    let u_max = u.as_slice().iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let diagnostics = RicciDiagnostics {
        iterations,
        residuals,
        times_ms,
        initial_flips,
        flow_flips,
        flips: initial_flips + flow_flips,
        symbolic_analyses: solver.analyses,
        factorizations: solver.factorizations,
        cg_iterations: solver.cg_iterations,
        line_search_halvings: halvings,
        u_min,
        u_max,
        area_scale_ratio: (2.0 * (u_max - u_min)).exp(),
        gauss_bonnet_error,
        ms: clock.elapsed_ms(),
    };
    Ok(ConformalMetric {
        u,
        triangulation: state.mesh,
        base_lengths: state.base,
        lengths,
        targets: targets.clone(),
        diagnostics,
    })
}

/// Shifts u by the constant the gauge asks for (K and E do not change).
fn apply_gauge(u: &mut VertexData<f64>, state: &IntrinsicTriangulation, gauge: Gauge) {
    let shift = match gauge {
        Gauge::ZeroMean => -u.as_slice().iter().sum::<f64>() / u.len() as f64,
        Gauge::Pin(v) => -u[v],
        // Area scales by e^{2c} under u + c.
        Gauge::UnitArea => -0.5 * state.area(u).ln(),
    };
    u.as_mut_slice().iter_mut().for_each(|x| *x += shift);
}
