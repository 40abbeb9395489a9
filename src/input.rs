//! From file bytes to a validated [`SurfaceMesh`]: the entry point of every
//! pipeline run (CLI, JavaScript, benchmarks).

use crate::error::Error;
use crate::io::{read_mesh, Format};
use crate::mesh::SurfaceMesh;

/// Parses `bytes` (in `format`, or sniffed from the content when `None`),
/// drops vertices no face uses, and validates the result as a manifold,
/// consistently oriented triangle mesh.
///
/// # Errors
/// [`Error::Parse`] when the bytes are not a mesh file; [`Error::Mesh`] when
/// the mesh is not a valid manifold surface (the message names the element).
pub fn load_mesh(bytes: &[u8], format: Option<Format>) -> Result<SurfaceMesh, Error> {
    let mut indexed = read_mesh(bytes, format)?;
    indexed.remove_unreferenced_vertices();
    Ok(SurfaceMesh::new(&indexed)?)
}

/// Like [`load_mesh`], but repairs what [`crate::repair::repair`] can fix
/// first, and reports what it changed.
///
/// # Errors
/// [`Error::Parse`] for a bad file; [`Error::Mesh`] for what repair cannot
/// fix (a non-orientable surface, or nothing left).
pub fn load_mesh_repaired(
    bytes: &[u8],
    format: Option<Format>,
    options: &crate::repair::RepairOptions,
) -> Result<(SurfaceMesh, crate::repair::RepairReport), Error> {
    let indexed = read_mesh(bytes, format)?;
    let (repaired, report) = crate::repair::repair(&indexed, options)?;
    Ok((SurfaceMesh::new(&repaired)?, report))
}
