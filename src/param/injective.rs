//! Global fold removal after quantization: minimizing a regularized
//! barrier energy of the map's Jacobians over all free variables at once
//! (the untangling scheme of Garanzha, Kaporin, Kudryavtseva, Protais, Ray,
//! Sokolov 2021, "Foldover-free maps in 50 lines of code").
//!
//! After rounding, every integer variable is a constant, so the remaining
//! free variables can move without breaking a seam, cone or iso-line
//! constraint (they were eliminated, not penalized). Per face `t` let
//! `M_t = J_t T_t⁻¹` be the map's Jacobian relative to its target `T_t`
//! (the Poisson stage's target gradients), `D = det M_t`. The energy
//!
//!   E_ε = Σ_t a_t [(1 − θ)·|M_t|² + θ·(1 + D²)] / χ(D, ε),
//!   χ(D, ε) = (D + √(ε² + D²)) / 2,
//!
//! is finite for folded faces (χ > 0 for every D when ε > 0) and, as ε → 0,
//! becomes the barrier `|M|²/D + θ(D + 1/D)`, which is infinite for folds
//! and minimal at rotations. The outer loop shrinks ε from the current
//! worst determinant (the rule of the paper above, §4: ε drops faster
//! when the energy decreases more), the inner loop is L-BFGS with a
//! backtracking line search. Folds are resolved jointly across whole
//! regions, which single-vertex moves ([`super::untangle`]) cannot do.
//!
//! Only faces near folds are optimized: the free variables of the vertices
//! within [`REGION_RINGS`] rings of a flipped face move, everything else is
//! held, so the cost does not grow with the mesh when only a few folds
//! remain (and the map away from them stays the Poisson solution).

use super::constraints::Affine;
use super::poisson::FaceTerms;
use crate::cut::CutMesh;
use super::{signed_uv_area, winding_errors_of, Cone};
use crate::mesh::{FaceId, SurfaceMesh, VertexId};
use crate::sparse::dot;

/// Weight of the area term against the conformal term (2D value of the paper above).
const THETA: f64 = 1.0 / 128.0;
/// Rings of faces around every flipped face whose vertices may move.
const REGION_RINGS: usize = 5;
/// Outer ε rounds for unfolding the start of the homotopy: a fold there
/// that a few rounds do not open is pinned (by cones and iso-lines), and
/// the barrier after rounding gets the time instead.
const START_OUTER: usize = 10;
/// Outer ε iterations at most.
const MAX_OUTER: usize = 100;
/// L-BFGS iterations per outer iteration at most.
const MAX_INNER: usize = 60;
/// Outer rounds without progress of the worst determinant before giving up.
const STALL_ROUNDS: usize = 5;
/// L-BFGS memory.
const MEMORY: usize = 8;
/// L-BFGS iterations at an intermediate step of the homotopy.
const HOMOTOPY_INNER: usize = 15;
/// Points of the path `x(t)` checked for folds when choosing the region.
const HOMOTOPY_SAMPLES: usize = 16;

/// What [`remove_folds`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct InjectiveStats {
    /// Flipped (or degenerate) faces before.
    pub flipped_before: usize,
    /// Flipped (or degenerate) faces after.
    pub flipped_after: usize,
    /// Outer ε iterations.
    pub outer_iterations: usize,
    /// L-BFGS iterations in total.
    pub inner_iterations: usize,
    /// Faces in the optimized region.
    pub region_faces: usize,
    /// Free variables that moved.
    pub variables: usize,
    /// Interior vertices whose one-ring winds wrongly, before and after.
    pub miswound_before: usize,
    /// See `miswound_before`.
    pub miswound_after: usize,
}

/// One face's part of the problem.
struct FaceTerm {
    /// The face's rows (u and v of its three corners) in [`Problem::rows`].
    corners: [u32; 3],
    /// `T⁻ᵀ ∇φ_i`: `M = Σ_i uv_i ⊗ g_i`.
    g: [[f64; 2]; 3],
    /// The face's target area (its weight).
    weight: f64,
}

/// The region's problem: uv rows as affine functions of the moving variables.
struct Problem {
    /// Per cut-vertex row pair: for u and v, `(moving index, coefficient)` terms.
    rows: Vec<[Vec<(u32, f64)>; 2]>,
    /// Per row pair: the constant parts (with the held variables' values folded in).
    constants: Vec<[f64; 2]>,
    faces: Vec<FaceTerm>,
}

/// `χ(D, ε)` and `dχ/dD`.
fn chi(d: f64, eps: f64) -> (f64, f64) {
    let root = (eps * eps + d * d).sqrt();
    if d >= 0.0 {
        let c = 0.5 * (d + root);
        (c, c / root)
    } else {
        // Same value without cancellation: (d + √(ε²+d²))/2 = ε²/(2(√(ε²+d²) − d)).
        let c = 0.5 * eps * eps / (root - d);
        (c, c / root)
    }
}

impl Problem {
    fn uv(&self, x: &[f64]) -> Vec<[f64; 2]> {
        self.rows
            .iter()
            .zip(&self.constants)
            .map(|(row, c)| {
                [0, 1].map(|k| c[k] + row[k].iter().map(|&(i, a)| a * x[i as usize]).sum::<f64>())
            })
            .collect()
    }

    fn jacobian(&self, face: &FaceTerm, uv: &[[f64; 2]]) -> [[f64; 2]; 2] {
        let mut m = [[0.0; 2]; 2];
        for (i, &row) in face.corners.iter().enumerate() {
            let p = uv[row as usize];
            for r in 0..2 {
                for c in 0..2 {
                    m[r][c] += p[r] * face.g[i][c];
                }
            }
        }
        m
    }

    /// Smallest `det M` over the region's faces.
    fn min_det(&self, x: &[f64]) -> f64 {
        let uv = self.uv(x);
        self.faces.iter().map(|f| det(self.jacobian(f, &uv))).fold(f64::INFINITY, f64::min)
    }

    /// `E_ε(x)` and, when `gradient` is given, its gradient.
    fn energy(&self, x: &[f64], eps: f64, gradient: Option<&mut [f64]>) -> f64 {
        let uv = self.uv(x);
        let mut total = 0.0;
        let mut row_grad = gradient.as_ref().map(|_| vec![[0.0; 2]; uv.len()]);
        for face in &self.faces {
            let m = self.jacobian(face, &uv);
            let d = det(m);
            let (c, dc) = chi(d, eps);
            let frob = m.iter().flatten().map(|v| v * v).sum::<f64>();
            let numerator = (1.0 - THETA) * frob + THETA * (1.0 + d * d);
            total += face.weight * numerator / c;
            if let Some(rg) = row_grad.as_mut() {
                // ∂E/∂M = w [ (2(1−θ)M + 2θD·cof M)/χ − N·χ'(D)/χ² · cof M ].
                let cof = [[m[1][1], -m[1][0]], [-m[0][1], m[0][0]]];
                let along_cof = face.weight * (2.0 * THETA * d / c - numerator * dc / (c * c));
                let along_m = face.weight * 2.0 * (1.0 - THETA) / c;
                let dm = [0, 1].map(|r| [0, 1].map(|k| along_m * m[r][k] + along_cof * cof[r][k]));
                for (i, &row) in face.corners.iter().enumerate() {
                    for r in 0..2 {
                        rg[row as usize][r] += dm[r][0] * face.g[i][0] + dm[r][1] * face.g[i][1];
                    }
                }
            }
        }
        if let (Some(grad), Some(rg)) = (gradient, row_grad) {
            grad.iter_mut().for_each(|g| *g = 0.0);
            for (row, dr) in self.rows.iter().zip(&rg) {
                for k in 0..2 {
                    for &(i, a) in &row[k] {
                        grad[i as usize] += a * dr[k];
                    }
                }
            }
        }
        total
    }
}

fn det(m: [[f64; 2]; 2]) -> f64 {
    m[0][0] * m[1][1] - m[0][1] * m[1][0]
}


/// Removes folds of the map given by `expressions` (every cut-vertex
/// coordinate in free variables) at the free variables' `values`, moving
/// only the variables of vertices near flipped faces. `values` is indexed
/// by variable and updated in place; dependent entries are left stale (the
/// caller re-evaluates them).
pub fn remove_folds(
    mesh: &SurfaceMesh,
    cut: &CutMesh,
    terms: &FaceTerms,
    expressions: &[Affine],
    cones: &[Cone],
    values: &mut [f64],
) -> InjectiveStats {
    let mut stats = InjectiveStats::default();
    let flipped_faces = |coords: &[f64]| -> Vec<FaceId> { mesh.faces().filter(|&f| signed_uv_area(terms, coords, f) <= 0.0).collect() };
    let coords = coordinates(expressions, values);
    let forced: Vec<bool> = mesh.faces().map(|f| forced_degenerate(terms, expressions, f)).collect();
    stats.miswound_before = winding_errors_of(mesh, cut, cones, &coords).len();
    let flipped: Vec<FaceId> = flipped_faces(&coords).into_iter().filter(|f| !forced[f.idx()]).collect();
    stats.flipped_before = flipped.len();
    if flipped.is_empty() {
        return stats;
    }
    let region: Vec<FaceId> = grow_region(mesh, &flipped, REGION_RINGS).into_iter().filter(|f| !forced[f.idx()]).collect();
    let (moving, variables) = moving_variables(mesh, terms, expressions, &region, values.len(), |_| true);
    stats.region_faces = region.len();
    stats.variables = variables.len();
    if variables.is_empty() {
        stats.flipped_after = stats.flipped_before;
        return stats;
    }
    let problem = build_problem_from(terms, expressions, values, &region, &moving);
    let mut x: Vec<f64> = variables.iter().map(|&v| values[v as usize]).collect();
    let (outer, inner) = minimize(&problem, &mut x, MAX_OUTER);
    stats.outer_iterations = outer;
    stats.inner_iterations = inner;
    for (&v, &value) in variables.iter().zip(&x) {
        values[v as usize] = value;
    }
    let coords = coordinates(expressions, values);
    stats.flipped_after = flipped_faces(&coords).len();
    stats.miswound_after = winding_errors_of(mesh, cut, cones, &coords).len();
    stats
}

/// What [`round_by_homotopy`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct HomotopyStats {
    /// Steps in `t` taken.
    pub steps: usize,
    /// L-BFGS iterations in total.
    pub inner_iterations: usize,
    /// Faces in the optimized region.
    pub region_faces: usize,
    /// Whether the end (`t = 1`) was reached with every region face positive.
    pub reached: bool,
}

/// Moves the map from the continuous solution `start` to the rounded one
/// `end` (both by variable index, over the *continuous* stage's free
/// variables, in which `expressions` are written) along `x(t) = start +
/// t·(end − start)` — the least-squares solution for integer values moved
/// linearly — while keeping every face positive: the real variables of the
/// vertices near faces that fold somewhere on that path are re-optimized
/// at every step by the barrier energy with ε = 0 (infinite for folds), so
/// no face ever passes through zero area and no one-ring can change how
/// often it winds (which removing folds after the fact cannot promise).
/// Everything else follows `x(t)`. The integer variables (`is_integer`) are
/// never moved: they reach exactly their rounded values.
///
/// Returns the values at `t = 1` (the region's real variables optimized,
/// the rest equal to `end`), or `None` when the start itself has folds in
/// the region that the ε-barrier cannot remove, or a step fails to stay positive.
pub fn round_by_homotopy(
    mesh: &SurfaceMesh,
    terms: &FaceTerms,
    expressions: &[Affine],
    is_integer: &[bool],
    start: &[f64],
    end: &[f64],
    extra_seeds: &[FaceId],
) -> (Option<Vec<f64>>, HomotopyStats) {
    let mut stats = HomotopyStats::default();
    let mut seed = vec![false; mesh.face_count()];
    for &f in extra_seeds {
        seed[f.idx()] = true;
    }
    let forced: Vec<bool> = mesh.faces().map(|f| forced_degenerate(terms, expressions, f)).collect();
    // The coordinates are affine in the variables: interpolate them directly.
    let (from, to) = (coordinates(expressions, start), coordinates(expressions, end));
    for k in 0..=HOMOTOPY_SAMPLES {
        let t = k as f64 / HOMOTOPY_SAMPLES as f64;
        let coords: Vec<f64> = from.iter().zip(&to).map(|(a, b)| a + t * (b - a)).collect();
        for f in mesh.faces() {
            if !seed[f.idx()] && !forced[f.idx()] && signed_uv_area(terms, &coords, f) <= 0.0 {
                seed[f.idx()] = true;
            }
        }
    }
    let seeds: Vec<FaceId> = mesh.faces().filter(|f| seed[f.idx()]).collect();
    if seeds.is_empty() {
        stats.reached = true;
        return (Some(end.to_vec()), stats);
    }
    let region: Vec<FaceId> = grow_region(mesh, &seeds, REGION_RINGS).into_iter().filter(|f| !forced[f.idx()]).collect();
    stats.region_faces = region.len();
    let (moving, variables) =
        moving_variables(mesh, terms, expressions, &region, start.len(), |v| !is_integer[v as usize]);
    if variables.is_empty() {
        return (None, stats);
    }
    // t = 0: unfold what the continuous solution folds, if anything. Its
    // integer variables are not integers yet, so they may move too: the path
    // then starts from the unfolded map.
    let mut start = start.to_vec();
    {
        let (moving_all, all) = moving_variables(mesh, terms, expressions, &region, start.len(), |_| true);
        let problem = build_problem_from(terms, expressions, &start, &region, &moving_all);
        let mut x: Vec<f64> = all.iter().map(|&v| start[v as usize]).collect();
        if problem.min_det(&x) <= 0.0 {
            let (_, inner) = minimize(&problem, &mut x, START_OUTER);
            stats.inner_iterations += inner;
            if problem.min_det(&x) <= 0.0 {
                return (None, stats);
            }
            for (&v, &value) in all.iter().zip(&x) {
                start[v as usize] = value;
            }
        }
    }
    let at = |t: f64| -> Vec<f64> { start.iter().zip(end).map(|(a, b)| a + t * (b - a)).collect() };
    let mut x: Vec<f64> = variables.iter().map(|&v| start[v as usize]).collect();
    let delta: Vec<f64> = variables.iter().map(|&v| end[v as usize] - start[v as usize]).collect();
    let (mut t, mut dt) = (0.0f64, 1.0 / 8.0);
    while t < 1.0 {
        let next = (t + dt).min(1.0);
        let problem = build_problem_from(terms, expressions, &at(next), &region, &moving);
        // Predictor: follow the least-squares motion; else stay.
        let predicted: Vec<f64> = x.iter().zip(&delta).map(|(xi, di)| xi + (next - t) * di).collect();
        let candidate = if problem.min_det(&predicted) > 0.0 {
            Some(predicted)
        } else if problem.min_det(&x) > 0.0 {
            Some(x.clone())
        } else {
            None
        };
        match candidate {
            Some(c) => {
                x = c;
                // Intermediate steps only have to stay positive; the last one converges.
                let iterations = if next < 1.0 { HOMOTOPY_INNER } else { MAX_INNER };
                stats.inner_iterations += lbfgs(&problem, &mut x, 0.0, iterations);
                stats.steps += 1;
                t = next;
                dt = (2.0 * dt).min(0.25);
            }
            None => {
                dt *= 0.5;
                if dt < 1.0 / 4096.0 {
                    return (None, stats);
                }
            }
        }
    }
    let mut out = end.to_vec();
    for (&v, &value) in variables.iter().zip(&x) {
        out[v as usize] = value;
    }
    stats.reached = true;
    (Some(out), stats)
}

/// The variables that may move when optimizing `region`: those used by
/// corners of region vertices whose whole star is in the region (so faces
/// outside never change), and for which `movable` holds. Returns the
/// index of every variable among the moving ones (`u32::MAX`: held) and
/// the moving variables in that order.
fn moving_variables(
    mesh: &SurfaceMesh,
    terms: &FaceTerms,
    expressions: &[Affine],
    region: &[FaceId],
    variable_count: usize,
    movable: impl Fn(u32) -> bool,
) -> (Vec<u32>, Vec<u32>) {
    let mut in_region = vec![false; mesh.face_count()];
    for &f in region {
        in_region[f.idx()] = true;
    }
    let inner_vertex = |v: VertexId| mesh.outgoing(v).all(|h| mesh.face(h).is_none_or(|f| in_region[f.idx()]));
    let mut held = vec![false; variable_count];
    for f in mesh.faces() {
        let inside_face = in_region[f.idx()];
        for (k, &cv) in terms.corners[f].iter().enumerate() {
            let inside = inside_face && inner_vertex(mesh.face_vertices(f)[k]);
            for e in &expressions[2 * cv as usize..2 * cv as usize + 2] {
                for &(var, _) in &e.terms {
                    if !inside || !movable(var) {
                        held[var as usize] = true;
                    }
                }
            }
        }
    }
    let mut moving = vec![u32::MAX; variable_count];
    let mut variables: Vec<u32> = Vec::new();
    for &f in region {
        for &cv in &terms.corners[f] {
            for e in &expressions[2 * cv as usize..2 * cv as usize + 2] {
                for &(var, _) in &e.terms {
                    if !held[var as usize] && moving[var as usize] == u32::MAX {
                        moving[var as usize] = variables.len() as u32;
                        variables.push(var);
                    }
                }
            }
        }
    }
    (moving, variables)
}

/// Every cut-vertex coordinate (`expressions`) at the variables' `values`.
fn coordinates(expressions: &[Affine], values: &[f64]) -> Vec<f64> {
    expressions.iter().map(|e| e.eval(values)).collect()
}

/// True when a coordinate of face `f` is the same affine function at all
/// three corners (e.g. three vertices on one feature iso-line): its uv area
/// is zero whatever the variables do, so no optimization can open it and it
/// is left out of the barrier (the extraction skips it).
fn forced_degenerate(terms: &FaceTerms, expressions: &[Affine], f: FaceId) -> bool {
    let normalized = |e: &Affine| {
        let mut t = e.terms.clone();
        t.sort_by_key(|&(v, _)| v);
        (t, e.constant)
    };
    let corners = terms.corners[f];
    (0..2).any(|c| {
        let first = normalized(&expressions[2 * corners[0] as usize + c]);
        corners[1..].iter().all(|&cv| {
            let (t, k) = normalized(&expressions[2 * cv as usize + c]);
            (k - first.1).abs() < 1e-12
                && t.len() == first.0.len()
                && t.iter().zip(&first.0).all(|(a, b)| a.0 == b.0 && (a.1 - b.1).abs() < 1e-12)
        })
    })
}

/// The faces within `rings` face rings (through shared vertices) of `seeds`.
fn grow_region(mesh: &SurfaceMesh, seeds: &[FaceId], rings: usize) -> Vec<FaceId> {
    let mut depth = vec![usize::MAX; mesh.face_count()];
    let mut frontier: Vec<FaceId> = seeds.to_vec();
    for &f in seeds {
        depth[f.idx()] = 0;
    }
    let mut region = frontier.clone();
    for ring in 1..=rings {
        let mut next = Vec::new();
        for &f in &frontier {
            for v in mesh.face_vertices(f) {
                for h in mesh.outgoing(v) {
                    if let Some(g) = mesh.face(h) {
                        if depth[g.idx()] == usize::MAX {
                            depth[g.idx()] = ring;
                            next.push(g);
                        }
                    }
                }
            }
        }
        region.extend_from_slice(&next);
        frontier = next;
    }
    region
}

fn build_problem_from(
    terms: &FaceTerms,
    expressions: &[Affine],
    values: &[f64],
    region: &[FaceId],
    moving: &[u32],
) -> Problem {
    let mut row_of = vec![u32::MAX; expressions.len() / 2];
    let mut rows = Vec::new();
    let mut constants = Vec::new();
    let mut faces = Vec::with_capacity(region.len());
    for &f in region {
        let corners = terms.corners[f].map(|cv| {
            if row_of[cv as usize] == u32::MAX {
                row_of[cv as usize] = rows.len() as u32;
                let mut row: [Vec<(u32, f64)>; 2] = [Vec::new(), Vec::new()];
                let mut constant = [0.0; 2];
                for k in 0..2 {
                    let e = &expressions[2 * cv as usize + k];
                    constant[k] = e.constant;
                    for &(var, a) in &e.terms {
                        match moving[var as usize] {
                            u32::MAX => constant[k] += a * values[var as usize],
                            i => row[k].push((i, a)),
                        }
                    }
                }
                rows.push(row);
                constants.push(constant);
            }
            row_of[cv as usize]
        });
        // T maps frame coordinates to target uv (rows = target gradients of u, v).
        let t = terms.targets[f];
        let det_t = det(t);
        let inv_t = [[t[1][1] / det_t, -t[0][1] / det_t], [-t[1][0] / det_t, t[0][0] / det_t]];
        // g_i = T⁻ᵀ ∇φ_i, so that M = J T⁻¹ = Σ_i uv_i ⊗ g_i.
        let g = terms.gradients[f].map(|grad| {
            [0, 1].map(|c| inv_t[0][c] * grad[0] + inv_t[1][c] * grad[1])
        });
        faces.push(FaceTerm { corners, g, weight: terms.areas[f] * det_t.abs() });
    }
    // Normalize the weights (the energy's scale does not matter, its conditioning does).
    let total: f64 = faces.iter().map(|f| f.weight).sum();
    if total > 0.0 {
        for f in &mut faces {
            f.weight /= total;
        }
    }
    Problem { rows, constants, faces }
}

/// The outer ε loop around L-BFGS, at most `max_outer` rounds. Returns
/// (outer, inner) iteration counts.
fn minimize(problem: &Problem, x: &mut [f64], max_outer: usize) -> (usize, usize) {
    let mut d_min = problem.min_det(x);
    let mut eps = initial_epsilon(d_min);
    let mut energy_prev = problem.energy(x, eps, None);
    let (mut outer, mut inner) = (0, 0);
    let (mut best, mut best_at) = (d_min, 0);
    while outer < max_outer {
        outer += 1;
        inner += lbfgs(problem, x, eps, MAX_INNER);
        let energy = problem.energy(x, eps, None);
        d_min = problem.min_det(x);
        if d_min > best + 1e-3 * best.abs() {
            (best, best_at) = (d_min, outer);
        } else if outer - best_at >= STALL_ROUNDS {
            // The worst fold is no longer opening: it is pinned by held
            // variables (cones, iso-lines), more rounds would not help.
            break;
        }
        if d_min > 0.0 {
            // Unfolded: one more pass with the (now finite) barrier improves the shapes.
            inner += lbfgs(problem, x, eps.min(1e-3 * d_min), MAX_INNER);
            break;
        }
        // ε update of the paper above: a larger relative decrease σ shrinks ε faster.
        let sigma = (1.0 - energy / energy_prev).max(0.1);
        let mu = (1.0 - sigma) * chi(d_min, eps).0;
        // At least halved: when the energy rises as ε falls (σ at its floor)
        // the rule alone shrinks ε by only a few percent per round.
        eps = if d_min < mu { (2.0 * (mu * (mu - d_min)).sqrt()).min(0.5 * eps) } else { 1e-10 };
        energy_prev = problem.energy(x, eps, None);
    }
    (outer, inner)
}

fn initial_epsilon(d_min: f64) -> f64 {
    if d_min > 0.0 {
        1e-10
    } else {
        (2.0 * d_min.abs()).max(1e-3)
    }
}

/// L-BFGS with backtracking (Armijo) line search; returns the iterations done.
fn lbfgs(problem: &Problem, x: &mut [f64], eps: f64, max_iterations: usize) -> usize {
    let n = x.len();
    let mut grad = vec![0.0; n];
    let mut energy = problem.energy(x, eps, Some(&mut grad));
    let mut history: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)> = std::collections::VecDeque::new();
    let grad0 = dot(&grad, &grad).sqrt();
    let mut trial = vec![0.0; n];
    let mut trial_grad = vec![0.0; n];
    for iteration in 0..max_iterations {
        let gnorm = dot(&grad, &grad).sqrt();
        if !(gnorm > 1e-9 * grad0.max(1e-300)) {
            return iteration;
        }
        // Two-loop recursion: direction = −H·grad.
        let mut q = grad.clone();
        let mut alphas = Vec::with_capacity(history.len());
        for (s, y, rho) in history.iter().rev() {
            let a = rho * dot(s, &q);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= a * yi);
            alphas.push(a);
        }
        let gamma = history.back().map(|(s, y, _)| dot(s, y) / dot(y, y)).unwrap_or(1.0 / gnorm);
        q.iter_mut().for_each(|v| *v *= gamma);
        for ((s, y, rho), a) in history.iter().zip(alphas.iter().rev()) {
            let b = rho * dot(y, &q);
            q.iter_mut().zip(s).for_each(|(qi, si)| *qi += (a - b) * si);
        }
        let mut slope = -dot(&grad, &q);
        if !(slope < 0.0) {
            // Not a descent direction: restart from steepest descent.
            history.clear();
            q = grad.iter().map(|g| g / gnorm).collect();
            slope = -dot(&grad, &q);
        }
        let mut step = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for i in 0..n {
                trial[i] = x[i] - step * q[i];
            }
            let e = problem.energy(&trial, eps, Some(&mut trial_grad));
            if e.is_finite() && e <= energy + 1e-4 * step * slope {
                accepted = true;
                let s: Vec<f64> = (0..n).map(|i| trial[i] - x[i]).collect();
                let y: Vec<f64> = (0..n).map(|i| trial_grad[i] - grad[i]).collect();
                let sy = dot(&s, &y);
                if sy > 1e-300 {
                    history.push_back((s, y, 1.0 / sy));
                    if history.len() > MEMORY {
                        history.pop_front();
                    }
                }
                x.copy_from_slice(&trial);
                grad.copy_from_slice(&trial_grad);
                let decrease = energy - e;
                energy = e;
                if decrease <= 1e-10 * energy.abs() {
                    return iteration + 1;
                }
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            return iteration;
        }
    }
    max_iterations
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles sharing an edge, the free vertex folded over it.
    fn folded_pair() -> (Problem, Vec<f64>) {
        // Rows: 0 = (0,0), 1 = (1,0), 2 = (0,1) fixed; 3 = free (x0, x1).
        let fixed = |u: f64, v: f64| ([Vec::new(), Vec::new()], [u, v]);
        let (r0, c0) = fixed(0.0, 0.0);
        let (r1, c1) = fixed(1.0, 0.0);
        let (r2, c2) = fixed(0.0, 1.0);
        let rows = vec![r0, r1, r2, [vec![(0, 1.0)], vec![(1, 1.0)]]];
        let constants = vec![c0, c1, c2, [0.0, 0.0]];
        // Reference right triangles: g = ∇φ of the unit right triangle (0,0),(1,0),(0,1).
        let g = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
        // Face A = (0, 1, 2); face B = (1, 3, 2) wants 3 at (1, 1): its reference is (1,0),(1,1),(0,1).
        let g_b = [[0.0, -1.0], [1.0, 1.0], [-1.0, 0.0]];
        let faces = vec![
            FaceTerm { corners: [0, 1, 2], g, weight: 0.5 },
            FaceTerm { corners: [1, 3, 2], g: g_b, weight: 0.5 },
        ];
        (Problem { rows, constants, faces }, vec![0.2, 0.1])
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let (problem, x) = folded_pair();
        for eps in [1.0, 1e-2] {
            let mut grad = vec![0.0; 2];
            problem.energy(&x, eps, Some(&mut grad));
            for i in 0..2 {
                let h = 1e-6;
                let mut xp = x.clone();
                xp[i] += h;
                let mut xm = x.clone();
                xm[i] -= h;
                let fd = (problem.energy(&xp, eps, None) - problem.energy(&xm, eps, None)) / (2.0 * h);
                assert!((fd - grad[i]).abs() < 1e-5 * (1.0 + fd.abs()), "eps {eps} var {i}: {fd} vs {}", grad[i]);
            }
        }
    }

    #[test]
    fn unfolds_a_folded_vertex() {
        let (problem, mut x) = folded_pair();
        assert!(problem.min_det(&x) < 0.0);
        minimize(&problem, &mut x, MAX_OUTER);
        assert!(problem.min_det(&x) > 0.0, "still folded at {x:?}");
        assert!((x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 1e-3, "{x:?}");
    }
}
