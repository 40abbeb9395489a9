//! The constrained Poisson problem of paper §3.4 in the form of Bommes,
//! Zimmer, Kobbelt 2009 (MIQ, Eq. 3–5): per face `t`,
//! `E = Σ_t w_t·A_t·(|∇u − g_u,t|² + |∇v − g_v,t|²)`, with the target
//! gradients `g_u = s_t (cos θ̃_t, sin θ̃_t)`, `g_v = s_t (−sin θ̃_t, cos θ̃_t)`
//! from the combed field and the grid density `s_t`, and `w_t` the
//! stiffening weight (1 until flips are being removed). Its normal
//! equations `L x = div F` are the paper's Poisson equation.
//!
//! Variables: `(u, v)` per cut-mesh vertex (indices `2c`, `2c + 1`), then a
//! translation `t_e = (t_u, t_v)` per seam edge. Constraints (eliminated by
//! [`Eliminator`]): `x_B = R^k x_A + t_e` at both ends of every seam edge,
//! `u` or `v` equal at both ends of every feature edge, one gauge point at
//! the origin. Integer variables: cone coordinates, the constant coordinate
//! of feature-edge ends, all translations.

use super::constraints::{Affine, Eliminator};
use crate::error::Error;
use crate::mesh::{FaceData, FaceId};
use crate::sparse::{CsMat, Ldlt, PivotCheck, TriMat};

pub use super::transition::{rotate, rotation};

/// Per-face data of the energy.
#[derive(Clone, Debug)]
pub struct FaceTerms {
    /// Cut-mesh vertex of each corner (`face_halfedges` order).
    pub corners: FaceData<[u32; 3]>,
    /// Gradient of each corner's hat function in the face frame.
    pub gradients: FaceData<[[f64; 2]; 3]>,
    /// Face area.
    pub areas: FaceData<f64>,
    /// Target gradients `[g_u, g_v]` in the face frame.
    pub targets: FaceData<[[f64; 2]; 2]>,
}

/// The free-variable least-squares system `K y = r` after elimination.
pub struct Reduced {
    /// Column of every free variable (`u32::MAX` for dependent ones).
    pub column: Vec<u32>,
    /// The free variable of every column.
    pub free: Vec<u32>,
    /// SPD matrix in full symmetric storage.
    pub matrix: CsMat<f64>,
    /// Right-hand side.
    pub rhs: Vec<f64>,
    /// Every cut-vertex coordinate (variables `0..2·cut vertices`) in free variables.
    pub expressions: Vec<Affine>,
}

/// Builds the reduced system for the current eliminations and weights:
/// `K = Mᵀ L M`, `r = Mᵀ (b − L d)` with `x = M y + d` the cut-vertex
/// coordinates in the free variables `y`, `L` the (unreduced, block-diagonal
/// in u and v) stiffness matrix and `b` the divergence of the target field.
/// Sparse products rather than per-face expansion: a seam vertex whose
/// translation depends on many cones (a deep cut tree) would otherwise emit
/// `terms²` triplets for every face around it.
pub fn assemble(terms: &FaceTerms, elim: &mut Eliminator, vertex_vars: usize, weights: &FaceData<f64>) -> Reduced {
    let mut column = vec![u32::MAX; elim.len()];
    let mut free = Vec::new();
    for v in 0..elim.len() as u32 {
        if elim.is_free(v) {
            column[v as usize] = free.len() as u32;
            free.push(v);
        }
    }
    let expressions: Vec<Affine> = (0..vertex_vars as u32).map(|v| elim.resolve(v)).collect();
    let n = free.len();
    // Unreduced stiffness L and linear term b over the cut-vertex coordinates.
    let mut stiffness = TriMat::with_capacity((vertex_vars, vertex_vars), 18 * terms.areas.len());
    let mut linear = vec![0.0; vertex_vars];
    for f in (0..terms.areas.len()).map(|i| FaceId(i as u32)) {
        let weight = weights[f] * terms.areas[f];
        let grads = terms.gradients[f];
        for c in 0..2 {
            let target = terms.targets[f][c];
            let vars = terms.corners[f].map(|cv| 2 * cv as usize + c);
            for i in 0..3 {
                linear[vars[i]] += weight * (grads[i][0] * target[0] + grads[i][1] * target[1]);
                for j in 0..3 {
                    stiffness.add_triplet(vars[i], vars[j], weight * (grads[i][0] * grads[j][0] + grads[i][1] * grads[j][1]));
                }
            }
        }
    }
    // Every temporary goes as soon as its product exists: this runs again
    // after each rounding batch, while the previous factorization is alive.
    let l: CsMat<f64> = stiffness.to_csr();
    drop(stiffness);
    let mut m = TriMat::with_capacity((vertex_vars, n), expressions.iter().map(|e| e.terms.len()).sum());
    let mut constant = vec![0.0; vertex_vars];
    for (row, e) in expressions.iter().enumerate() {
        constant[row] = e.constant;
        for &(v, c) in &e.terms {
            m.add_triplet(row, column[v as usize] as usize, c);
        }
    }
    let m: CsMat<f64> = m.to_csr();
    let mt: CsMat<f64> = m.transpose_view().to_csr();
    let lm = &l * &m;
    drop(m);
    let mut k: CsMat<f64> = &mt * &lm;
    drop(lm);
    // r = Mᵀ (b − L d).
    let mut ld = vec![0.0; vertex_vars];
    for (i, row) in l.outer_iterator().enumerate() {
        ld[i] = row.iter().map(|(j, &v)| v * constant[j]).sum();
    }
    let mut rhs = vec![0.0; n];
    for (i, row) in mt.outer_iterator().enumerate() {
        rhs[i] = row.iter().map(|(j, &v)| v * (linear[j] - ld[j])).sum();
    }
    // A free variable with no energy (it appears in no face) stays at 0.
    let empty: Vec<usize> = (0..n).filter(|&i| k.get(i, i).is_none_or(|d| d.abs() < 1e-300)).collect();
    if !empty.is_empty() {
        let mut extra = TriMat::new((n, n));
        for &i in &empty {
            extra.add_triplet(i, i, 1.0);
        }
        k = &k + &extra.to_csr();
    }
    Reduced { column, free, matrix: k.to_csc(), rhs, expressions }
}

/// The direct solver of the reduced systems: the crate's sparse LDLᵀ,
/// keeping the last factorization so that a system with the same pattern
/// (the stiffening iterations only change weights) is only refactored.
#[derive(Default)]
pub struct DirectSolver {
    ldlt: Option<Ldlt>,
}

impl DirectSolver {
    /// Solves `K y = r`.
    ///
    /// # Errors
    /// [`Error::Linear`] when `K` is not positive definite.
    pub fn solve(&mut self, reduced: &Reduced) -> Result<Vec<f64>, Error> {
        if let Some(ldlt) = self.ldlt.as_mut() {
            if ldlt.symbolic().matches_pattern(&reduced.matrix) && ldlt.refactor(&reduced.matrix).is_ok() {
                return Ok(ldlt.try_solve(&reduced.rhs)?);
            }
        }
        let ldlt = match Ldlt::factor(&reduced.matrix, PivotCheck::PositiveDefinite) {
            Ok(l) => l,
            // A (near-)null direction of the energy, e.g. a translation no face
            // pins down: regularize the diagonal by 1e-9 of its mean. The
            // constraints stay exact (they are eliminated, not penalized).
            // The relative pivot test can also trip on a large but well-posed
            // translation block; the matrix is SPD by construction, so accept
            // any non-zero pivot then.
            Err(_) => Ldlt::factor(&regularized(&reduced.matrix, 1e-9), PivotCheck::NonZero)?,
        };
        let y = ldlt.try_solve(&reduced.rhs)?;
        self.ldlt = Some(ldlt);
        Ok(y)
    }
}

impl DirectSolver {
    /// Solves `count` column-major right-hand sides `b` in place with the
    /// last factorization (of the last [`Self::solve`]d matrix), reading it
    /// once for all of them ([`Ldlt::try_solve_many_in_place`]).
    ///
    /// # Errors
    /// [`Error::Internal`] before any factorization; [`Error::Linear`] on a size mismatch.
    pub fn solve_again_many(&self, b: &mut [f64], count: usize) -> Result<(), Error> {
        let ldlt = self
            .ldlt
            .as_ref()
            .ok_or_else(|| Error::Internal { stage: "param", message: "no factorization to reuse".into() })?;
        Ok(ldlt.try_solve_many_in_place(b, count)?)
    }
}

/// `K + ε·mean(diag K)·I`.
fn regularized(k: &CsMat<f64>, epsilon: f64) -> CsMat<f64> {
    let n = k.rows();
    let mean = (0..n).map(|i| k.get(i, i).copied().unwrap_or(0.0)).sum::<f64>() / n.max(1) as f64;
    let mut extra = TriMat::new((n, n));
    for i in 0..n {
        extra.add_triplet(i, i, epsilon * mean.max(f64::MIN_POSITIVE));
    }
    let sum: CsMat<f64> = k + &extra.to_csc();
    sum.to_csc()
}

/// Values of all variables from the free ones.
pub fn all_values(elim: &mut Eliminator, reduced: &Reduced, y: &[f64]) -> Vec<f64> {
    let mut free_values = vec![0.0; elim.len()];
    for (col, &v) in reduced.free.iter().enumerate() {
        free_values[v as usize] = y[col];
    }
    elim.evaluate(&free_values)
}
