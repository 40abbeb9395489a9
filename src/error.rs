//! The crate-wide error: one enum over every failure class, each with a
//! human message ([`std::fmt::Display`]) and a stable machine-readable
//! [`Error::code`]. Stage errors convert into it with `From`.

use crate::io::ParseError;
use crate::mesh::MeshError;
use crate::sparse::SparseError;
use std::fmt;

/// Everything that can go wrong between a file and a quad mesh.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Error {
    /// The input bytes are not a mesh file of the expected format.
    Parse(ParseError),
    /// The mesh is not a valid manifold triangle mesh.
    Mesh(MeshError),
    /// An option has a wrong name, type or value.
    InvalidOption { name: String, message: String },
    /// A linear solve failed (for example a non-positive pivot where SPD was expected).
    Linear(SparseError),
    /// Every component is smaller than the remeshing threshold
    /// (`RemeshOptions::min_component_faces`): a valid surface, but too few
    /// triangles to carry a cross field and a quad grid (a single triangle).
    TooSmall { largest_faces: usize, min_faces: usize },
    /// A target cone angle is not positive (K̄_v ≥ 2π inside, ≥ π on the
    /// boundary), so no flat metric has it: e.g. a cross field of index +1
    /// at the centre of a fan whose every face is fixed to a feature edge,
    /// or a boundary spike sharper than 45° (no quad corner there).
    ImpossibleCone { vertex: u32, target: f64, boundary: bool },
    /// A point of an orientation stroke ([`crate::field::FieldOptions::strokes`])
    /// lies farther from the surface than `tolerance` (5% of the bounding-box
    /// diagonal): a stroke drawn in the wrong place or in other units.
    /// `stroke` and `point` are 0-based indices.
    StrokeOffSurface { stroke: usize, point: usize, distance: f64, tolerance: f64 },
    /// A feature edge given as a vertex-index pair (user feature edges, a
    /// session's feature edits) whose two vertices are not joined by an edge
    /// of the input.
    NotAnEdge { vertices: [u32; 2] },
    /// The requested quad count is too coarse for the component's cones and
    /// feature curves: the integer grid collapsed at it (`reason`, what the
    /// extraction could not close), below the count the default sizing asks
    /// for (`suggested`, a quad per input vertex), which is the count to
    /// try instead. Counts for the whole input, as `--faces` takes them.
    DensityTooCoarse { requested: usize, suggested: usize, reason: String },
    /// A stage's iteration did not reach its tolerance.
    NotConverged { stage: &'static str, iterations: usize, residual: f64 },
    /// A stage's result broke an invariant it guarantees; a bug, please file an issue.
    Internal { stage: &'static str, message: String },
}

/// Class of an error, which fixes the command line's exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorClass {
    /// Bad input or options: exit code 2.
    Input,
    /// A numerical method did not converge: exit code 3.
    Numerical,
    /// A bug: exit code 4.
    Internal,
}

impl Error {
    /// A stable machine-readable code, e.g. `"non_manifold_edge"`.
    pub fn code(&self) -> &'static str {
        match self {
            Error::Parse(_) => "parse_error",
            Error::Mesh(e) => e.code(),
            Error::InvalidOption { .. } => "invalid_option",
            Error::TooSmall { .. } => "too_small",
            Error::ImpossibleCone { .. } => "impossible_cone",
            Error::StrokeOffSurface { .. } => "stroke_off_surface",
            Error::NotAnEdge { .. } => "not_an_edge",
            Error::DensityTooCoarse { .. } => "density_too_coarse",
            Error::Linear(e) => e.code(),
            Error::NotConverged { .. } => "not_converged",
            Error::Internal { .. } => "internal",
        }
    }

    /// Which class this error belongs to.
    pub fn class(&self) -> ErrorClass {
        match self {
            Error::Parse(_)
            | Error::Mesh(_)
            | Error::InvalidOption { .. }
            | Error::TooSmall { .. }
            | Error::ImpossibleCone { .. }
            | Error::StrokeOffSurface { .. }
            | Error::NotAnEdge { .. }
            | Error::DensityTooCoarse { .. } => ErrorClass::Input,
            Error::Linear(_) | Error::NotConverged { .. } => ErrorClass::Numerical,
            Error::Internal { .. } => ErrorClass::Internal,
        }
    }

    /// The command line's exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self.class() {
            ErrorClass::Input => 2,
            ErrorClass::Numerical => 3,
            ErrorClass::Internal => 4,
        }
    }

    /// Shorthand for [`Error::InvalidOption`].
    pub fn invalid_option(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidOption { name: name.into(), message: message.into() }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse(e) => write!(f, "{e}"),
            Error::Mesh(e) => write!(f, "{e}"),
            Error::InvalidOption { name, message } => write!(f, "option {name}: {message}"),
            Error::TooSmall { largest_faces, min_faces } => write!(
                f,
                "nothing to remesh: the largest component has {largest_faces} faces, fewer than the {min_faces} needed (see --min-component-faces)"
            ),
            Error::ImpossibleCone { vertex, target, boundary } => {
                let (place, total) = if *boundary { ("boundary vertex", 1.0) } else { ("vertex", 2.0) };
                write!(
                    f,
                    "target curvature {target:.6} at {place} {vertex} leaves a cone angle of {:.3}π ≤ 0, which no flat metric has",
                    total - target / std::f64::consts::PI
                )
            }
            Error::StrokeOffSurface { stroke, point, distance, tolerance } => write!(
                f,
                "stroke {stroke}, point {point}: {distance:.6} from the surface, farther than {tolerance:.6} (5% of the bounding-box diagonal)"
            ),
            Error::NotAnEdge { vertices: [i, j] } => {
                write!(f, "feature edge [{i}, {j}]: vertices {i} and {j} are not joined by an edge of the input")
            }
            Error::DensityTooCoarse { requested, suggested, reason } => write!(
                f,
                "a grid of {requested} quads is too coarse for this model's cones and feature curves ({reason}); the default sizing asks for {suggested} quads"
            ),
            Error::Linear(e) => write!(f, "linear solve failed: {e}"),
            Error::NotConverged { stage, iterations, residual } => write!(
                f,
                "{stage} did not converge: residual {residual:.3e} after {iterations} iterations"
            ),
            Error::Internal { stage, message } => {
                write!(f, "internal error in {stage}: {message} (this is a bug; please file an issue)")
            }
        }
    }
}

impl std::error::Error for Error {}

impl From<ParseError> for Error {
    fn from(e: ParseError) -> Self {
        Error::Parse(e)
    }
}
impl From<MeshError> for Error {
    fn from(e: MeshError) -> Self {
        Error::Mesh(e)
    }
}
impl From<SparseError> for Error {
    fn from(e: SparseError) -> Self {
        Error::Linear(e)
    }
}
