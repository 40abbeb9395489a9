//! From file bytes to a validated [`SurfaceMesh`]: the entry point of every
//! pipeline run (CLI, JavaScript, benchmarks).
//!
//! Every loader checks the parsed mesh against [`InputLimits`] before any
//! half-edge structure is built, so a huge (or maliciously large) file is a
//! typed [`MeshError::TooLarge`] (code `limit_exceeded`) rather than an
//! out-of-memory abort later in the pipeline.

use crate::error::Error;
use crate::io::{read_mesh, Format};
use crate::mesh::{IndexedMesh, MeshError, SurfaceMesh};

/// Size limits on an input mesh, checked right after parsing.
///
/// Memory: `ricciquad remesh` peaks at about 3 KB per input triangle
/// (≈ 290 MB per 100k), close to linear in the size (measured peak RSS on
/// fandisk subdivided to 130k and 361k triangles: 388 MB and 1.04 GB; the
/// largest single item is the LDLᵀ factor of the Poisson system), so the
/// default face limit corresponds to roughly 15 GB; lower it where memory
/// is tight (a browser tab).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct InputLimits {
    /// Most triangles accepted. Default 5 000 000.
    pub max_faces: usize,
    /// Most vertices accepted (counted as read, before unused ones are
    /// dropped). Default 15 000 000: three per face, so an unwelded
    /// triangle soup at the face limit still passes.
    pub max_vertices: usize,
}

impl InputLimits {
    /// The defaults: generous for any mesh a browser or a laptop can remesh.
    pub const DEFAULT: InputLimits = InputLimits { max_faces: 5_000_000, max_vertices: 15_000_000 };
    /// No limit at all (`usize::MAX`); the `u32` handle limit still applies.
    pub const NONE: InputLimits = InputLimits { max_faces: usize::MAX, max_vertices: usize::MAX };

    /// Sets [`Self::max_faces`].
    pub fn with_max_faces(mut self, max_faces: usize) -> Self {
        self.max_faces = max_faces;
        self
    }

    /// Sets [`Self::max_vertices`].
    pub fn with_max_vertices(mut self, max_vertices: usize) -> Self {
        self.max_vertices = max_vertices;
        self
    }

    /// Checks `mesh` against the limits.
    ///
    /// # Errors
    /// [`MeshError::TooLarge`] naming the count that is over its limit
    /// (faces are checked first).
    pub fn check(&self, mesh: &IndexedMesh) -> Result<(), MeshError> {
        let over = |what, count: usize, limit: usize| match count > limit {
            true => Err(MeshError::TooLarge { what, count, limit }),
            false => Ok(()),
        };
        over("faces", mesh.triangles.len(), self.max_faces)?;
        over("vertices", mesh.positions.len(), self.max_vertices)
    }
}

impl Default for InputLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Parses `bytes` (in `format`, or sniffed from the content when `None`),
/// drops vertices no face uses, and validates the result as a manifold,
/// consistently oriented triangle mesh. Applies [`InputLimits::DEFAULT`].
///
/// # Errors
/// [`Error::Parse`] when the bytes are not a mesh file; [`Error::Mesh`] when
/// the mesh is not a valid manifold surface (the message names the element)
/// or is over the default limits.
pub fn load_mesh(bytes: &[u8], format: Option<Format>) -> Result<SurfaceMesh, Error> {
    load_mesh_with_limits(bytes, format, &InputLimits::DEFAULT)
}

/// [`load_mesh`] with explicit [`InputLimits`].
///
/// # Errors
/// As [`load_mesh`]; [`MeshError::TooLarge`] when over `limits`.
pub fn load_mesh_with_limits(bytes: &[u8], format: Option<Format>, limits: &InputLimits) -> Result<SurfaceMesh, Error> {
    let mut indexed = read_mesh(bytes, format)?;
    limits.check(&indexed)?;
    indexed.remove_unreferenced_vertices();
    Ok(SurfaceMesh::new(&indexed)?)
}

/// Like [`load_mesh`], but repairs what [`crate::repair::repair`] can fix
/// first, and reports what it changed. Applies [`InputLimits::DEFAULT`].
///
/// # Errors
/// [`Error::Parse`] for a bad file; [`Error::Mesh`] for what repair cannot
/// fix (a non-orientable surface, or nothing left) or a mesh over the limits.
pub fn load_mesh_repaired(
    bytes: &[u8],
    format: Option<Format>,
    options: &crate::repair::RepairOptions,
) -> Result<(SurfaceMesh, crate::repair::RepairReport), Error> {
    load_mesh_repaired_with_limits(bytes, format, options, &InputLimits::DEFAULT)
}

/// [`load_mesh_repaired`] with explicit [`InputLimits`] (checked before repair).
///
/// # Errors
/// As [`load_mesh_repaired`]; [`MeshError::TooLarge`] when over `limits`.
pub fn load_mesh_repaired_with_limits(
    bytes: &[u8],
    format: Option<Format>,
    options: &crate::repair::RepairOptions,
    limits: &InputLimits,
) -> Result<(SurfaceMesh, crate::repair::RepairReport), Error> {
    let indexed = read_mesh(bytes, format)?;
    limits.check(&indexed)?;
    let (repaired, report) = crate::repair::repair(&indexed, options)?;
    Ok((SurfaceMesh::new(&repaired)?, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn limits_reject_the_count_that_is_over() {
        let cube = shapes::cube(2); // 48 faces, 26 vertices
        assert!(InputLimits::DEFAULT.check(&cube).is_ok());
        let err = InputLimits::DEFAULT.with_max_faces(47).check(&cube).unwrap_err();
        assert_eq!(err, MeshError::TooLarge { what: "faces", count: 48, limit: 47 });
        let err = InputLimits::DEFAULT.with_max_vertices(25).check(&cube).unwrap_err();
        assert_eq!(err, MeshError::TooLarge { what: "vertices", count: 26, limit: 25 });
        assert!(InputLimits::DEFAULT.with_max_faces(48).with_max_vertices(26).check(&cube).is_ok());
    }

    #[test]
    fn loaders_apply_the_limits_before_building_the_mesh() {
        let cube = shapes::cube(2);
        let obj = crate::io::write_obj(&cube.positions, &cube.triangles);
        let tight = InputLimits::DEFAULT.with_max_faces(10);
        let err = load_mesh_with_limits(obj.as_bytes(), Some(Format::Obj), &tight).unwrap_err();
        assert_eq!(err.code(), "limit_exceeded");
        let repair = crate::repair::RepairOptions::default();
        let err = load_mesh_repaired_with_limits(obj.as_bytes(), Some(Format::Obj), &repair, &tight).unwrap_err();
        assert_eq!(err.code(), "limit_exceeded");
        assert_eq!(load_mesh(obj.as_bytes(), Some(Format::Obj)).unwrap().face_count(), 48);
    }
}
