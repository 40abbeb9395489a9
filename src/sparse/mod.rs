//! Sparse linear algebra. (Being written: this stub fixes the interface.)
pub use sprs::{CsMat, TriMat};

#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SparseError {
    NotSquare { rows: usize, cols: usize },
}
impl std::fmt::Display for SparseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}
impl std::error::Error for SparseError {}
impl SparseError {
    pub fn code(&self) -> &'static str {
        "linear_solver"
    }
}
