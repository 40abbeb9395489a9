//! Why a set of indexed triangles is not a valid manifold triangle mesh.

use std::fmt;

/// A defect found while building a [`HalfedgeMesh`](super::HalfedgeMesh) or a
/// [`SurfaceMesh`](super::SurfaceMesh). Every variant names the offending
/// element with the indices of the input, so a user can find it in the file.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MeshError {
    /// No faces at all.
    Empty,
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange { face: usize, index: u64, vertex_count: usize },
    /// A vertex coordinate is NaN or infinite.
    NonFiniteCoordinate { vertex: usize },
    /// A face repeats a vertex, or its three corners are collinear.
    DegenerateFace { face: usize },
    /// Two faces use the same three vertices.
    DuplicateFace { first: usize, second: usize },
    /// An edge is shared by more than two faces.
    NonManifoldEdge { a: u32, b: u32, faces: usize },
    /// The faces around a vertex do not form a single fan (a "bowtie").
    NonManifoldVertex { vertex: u32 },
    /// Two faces sharing an edge traverse it in the same direction: the
    /// orientation flips across it (or the surface is non-orientable).
    InconsistentOrientation { a: u32, b: u32 },
    /// A vertex is used by no face.
    IsolatedVertex { vertex: u32 },
    /// More elements than a `u32` handle can address, or than the configured limit.
    TooLarge { what: &'static str, count: usize, limit: usize },
}

impl MeshError {
    /// A stable machine-readable code for this class of defect.
    pub fn code(&self) -> &'static str {
        match self {
            MeshError::Empty => "empty",
            MeshError::IndexOutOfRange { .. } => "index_out_of_range",
            MeshError::NonFiniteCoordinate { .. } => "non_finite",
            MeshError::DegenerateFace { .. } => "degenerate_face",
            MeshError::DuplicateFace { .. } => "duplicate_face",
            MeshError::NonManifoldEdge { .. } => "non_manifold_edge",
            MeshError::NonManifoldVertex { .. } => "non_manifold_vertex",
            MeshError::InconsistentOrientation { .. } => "inconsistent_orientation",
            MeshError::IsolatedVertex { .. } => "isolated_vertex",
            MeshError::TooLarge { .. } => "limit_exceeded",
        }
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "the mesh has no faces"),
            MeshError::IndexOutOfRange { face, index, vertex_count } => write!(
                f,
                "face {face} refers to vertex {index}, but there are only {vertex_count} vertices"
            ),
            MeshError::NonFiniteCoordinate { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite coordinate")
            }
            MeshError::DegenerateFace { face } => {
                write!(f, "face {face} is degenerate (repeated or collinear vertices)")
            }
            MeshError::DuplicateFace { first, second } => {
                write!(f, "faces {first} and {second} use the same three vertices")
            }
            MeshError::NonManifoldEdge { a, b, faces } => {
                write!(f, "non-manifold edge between vertices {a} and {b}: edge {a}–{b} has {faces} faces")
            }
            MeshError::NonManifoldVertex { vertex } => write!(
                f,
                "non-manifold vertex {vertex}: its faces do not form a single fan"
            ),
            MeshError::InconsistentOrientation { a, b } => write!(
                f,
                "inconsistent orientation at edge {a}–{b}: both faces traverse it in the same direction"
            ),
            MeshError::IsolatedVertex { vertex } => write!(f, "vertex {vertex} is used by no face"),
            MeshError::TooLarge { what, count, limit } => {
                write!(f, "too many {what}: {count} (the limit is {limit})")
            }
        }
    }
}

impl std::error::Error for MeshError {}
