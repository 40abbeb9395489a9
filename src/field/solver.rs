//! The SPD solve behind the power-field system, factored once and reused
//! for every right-hand side (the constrained solve and each inverse
//! iteration step).
//!
//! TEMPORARY: until the crate's sparse LDLᵀ (`crate::sparse::Ldlt`) lands,
//! this is a Jacobi-preconditioned conjugate gradient. It is to be replaced
//! by `Ldlt::factor(.., PivotCheck::PositiveDefinite)` with the same
//! interface; nothing outside this file depends on how it solves.

use crate::error::Error;
use crate::sparse::CsMat;

/// A symmetric positive definite matrix prepared for repeated solves.
pub(crate) struct SpdSolver {
    matrix: CsMat<f64>,
    inverse_diagonal: Vec<f64>,
}

impl SpdSolver {
    /// Prepares `matrix` (full symmetric storage, CSC or CSR).
    ///
    /// # Errors
    /// [`Error::Internal`] when a diagonal entry is not positive (the
    /// assembly guarantees it is).
    pub(crate) fn factor(matrix: &CsMat<f64>) -> Result<Self, Error> {
        let n = matrix.rows();
        let mut diagonal = vec![0.0; n];
        for (value, (r, c)) in matrix.iter() {
            if r == c {
                diagonal[r] += *value;
            }
        }
        if let Some(i) = diagonal.iter().position(|&d| !(d > 0.0)) {
            return Err(Error::Internal { stage: "field", message: format!("non-positive diagonal at row {i}") });
        }
        Ok(SpdSolver { matrix: matrix.to_csr(), inverse_diagonal: diagonal.iter().map(|d| 1.0 / d).collect() })
    }

    /// Solves `matrix · x = b`.
    pub(crate) fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let mut x = vec![0.0; n];
        let mut r = b.to_vec();
        let b_norm = dot(b, b).sqrt();
        if b_norm == 0.0 {
            return x;
        }
        let mut z: Vec<f64> = r.iter().zip(&self.inverse_diagonal).map(|(r, d)| r * d).collect();
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        for _it in 0..(20 * n).max(100) {
            let ap = self.multiply(&p);
            let alpha = rz / dot(&p, &ap);
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            if dot(&r, &r).sqrt() <= 1e-14 * b_norm {
                if std::env::var("RQ_DEBUG").is_ok() { eprintln!("cg converged in {_it}"); }
                break;
            }
            for i in 0..n {
                z[i] = r[i] * self.inverse_diagonal[i];
            }
            let rz_next = dot(&r, &z);
            let beta = rz_next / rz;
            rz = rz_next;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        x
    }

    fn multiply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        for (row, vec) in self.matrix.outer_iterator().enumerate() {
            y[row] = vec.iter().map(|(c, v)| v * x[c]).sum();
        }
        y
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
