//! Why a factorization or a solve failed.

use std::fmt;

/// A failure of the sparse LDLᵀ, carrying the evidence (which pivot, which entry).
///
/// Indices are always those of the caller's matrix (the *original* numbering),
/// never the internal fill-reducing permutation.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SparseError {
    /// The matrix is `rows × cols` with `rows != cols`.
    NotSquare { rows: usize, cols: usize },
    /// [`PivotCheck::PositiveDefinite`](super::PivotCheck) met a pivot that is
    /// not (numerically) positive: `value <= tolerance` or NaN. `pivot` is the
    /// row/column of the original matrix being eliminated.
    NotPositiveDefinite { pivot: usize, value: f64 },
    /// [`PivotCheck::NonZero`](super::PivotCheck) met a pivot with
    /// `|value| <= tolerance` (the matrix is singular or nearly so, or needs
    /// pivoting this factorization does not do).
    ZeroPivot { pivot: usize },
    /// `refactor` was given a matrix whose sparsity pattern (shape, column
    /// pointers or row indices) differs from the one analyzed.
    PatternMismatch,
    /// The stored entry at `(row, col)` is NaN or infinite.
    NonFinite { row: usize, col: usize },
    /// A right-hand side has `got` entries where the matrix dimension is `expected`.
    DimensionMismatch { expected: usize, got: usize },
    /// The dimension does not fit the factorization's 32-bit row indices.
    TooLarge { dim: usize },
}

impl SparseError {
    /// A stable machine-readable code, e.g. `"not_positive_definite"`.
    pub fn code(&self) -> &'static str {
        match self {
            SparseError::NotSquare { .. } => "not_square",
            SparseError::NotPositiveDefinite { .. } => "not_positive_definite",
            SparseError::ZeroPivot { .. } => "zero_pivot",
            SparseError::PatternMismatch => "pattern_mismatch",
            SparseError::NonFinite { .. } => "non_finite_entry",
            SparseError::DimensionMismatch { .. } => "dimension_mismatch",
            SparseError::TooLarge { .. } => "matrix_too_large",
        }
    }
}

impl fmt::Display for SparseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SparseError::NotSquare { rows, cols } => {
                write!(f, "matrix is {rows}×{cols}, expected a square matrix")
            }
            SparseError::NotPositiveDefinite { pivot, value } => write!(
                f,
                "matrix is not positive definite: pivot of row {pivot} is {value:e}"
            ),
            SparseError::ZeroPivot { pivot } => {
                write!(f, "zero pivot at row {pivot}: matrix is singular or needs pivoting")
            }
            SparseError::PatternMismatch => {
                write!(f, "sparsity pattern differs from the one the factorization was analyzed for")
            }
            SparseError::NonFinite { row, col } => {
                write!(f, "matrix entry ({row}, {col}) is not finite")
            }
            SparseError::DimensionMismatch { expected, got } => {
                write!(f, "right-hand side has {got} entries, expected {expected}")
            }
            SparseError::TooLarge { dim } => {
                write!(f, "matrix dimension {dim} exceeds the supported maximum {}", u32::MAX - 1)
            }
        }
    }
}

impl std::error::Error for SparseError {}
