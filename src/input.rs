//! From file bytes to a validated [`SurfaceMesh`]: the entry point of every
//! pipeline run (CLI, JavaScript, benchmarks).
//!
//! Every loader checks the parsed mesh against [`InputLimits`] before any
//! half-edge structure is built, so a huge (or maliciously large) file is a
//! typed [`MeshError::TooLarge`] (code `limit_exceeded`) rather than an
//! out-of-memory abort later in the pipeline.
//!
//! Every loader then welds vertices closer than a tolerance relative to the
//! bounding-box diagonal ([`crate::repair::weld_vertices`], default
//! [`DEFAULT_WELD_TOLERANCE`] = 1e-9), whatever the format: CAD exports
//! write the corners of adjacent facets with coordinates that differ by
//! rounding noise (1e-16), which an exact weld leaves as cracks and pinched
//! vertices. Faces with two corners on one vertex (collapsed by the weld,
//! or so in the file) are dropped and counted in the
//! [`WeldReport`]. The welded surface is then oriented consistently,
//! each component towards the side most of its faces had
//! ([`crate::repair::orient_consistently`]): exporters and hand edits
//! leave reversed faces, and turning them back loses nothing. Only a
//! non-orientable surface (a Möbius strip) is `inconsistent_orientation`.
//! Faces of zero area with three distinct corners (a mended T-junction, a
//! thin facet float32 rounded flat) are taken out by splitting their
//! neighbour at the middle corner ([`crate::repair::split_collinear_faces`]),
//! which keeps the surface closed.

use crate::error::Error;
use crate::io::{read_mesh, Format};
use crate::mesh::{IndexedMesh, MeshError, SurfaceMesh};
use crate::repair::{is_edge_manifold, orient_consistently, repair, split_collinear_faces, weld_vertices, RepairOptions, RepairReport, WeldReport};

pub use crate::repair::{weld_tolerance, DEFAULT_WELD_TOLERANCE};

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

/// How to load a mesh: limits, weld tolerance and whether to repair.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct LoadOptions {
    /// Checked right after parsing. Default [`InputLimits::DEFAULT`].
    pub limits: InputLimits,
    /// Vertices closer than this fraction of the bounding-box diagonal are
    /// welded (0: exactly coincident ones only). Default
    /// [`DEFAULT_WELD_TOLERANCE`]; check a user's value with [`weld_tolerance`].
    pub weld_tolerance: f64,
    /// Repair what [`crate::repair::repair`] can fix (after the weld)
    /// instead of rejecting it. Default `None`: invalid input is an error.
    pub repair: Option<RepairOptions>,
}

impl LoadOptions {
    /// The defaults: default limits, weld at 1e-9 of the diagonal, no repair.
    pub const DEFAULT: LoadOptions =
        LoadOptions { limits: InputLimits::DEFAULT, weld_tolerance: DEFAULT_WELD_TOLERANCE, repair: None };

    /// Sets [`Self::limits`].
    pub fn with_limits(mut self, limits: InputLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Sets [`Self::weld_tolerance`].
    pub fn with_weld_tolerance(mut self, tolerance: f64) -> Self {
        self.weld_tolerance = tolerance;
        self
    }

    /// Sets [`Self::repair`].
    pub fn with_repair(mut self, repair: Option<RepairOptions>) -> Self {
        self.repair = repair;
        self
    }
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A loaded mesh and what loading changed.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    pub mesh: SurfaceMesh,
    /// What the weld merged and dropped.
    pub weld: WeldReport,
    /// What repair changed (`None` without [`LoadOptions::repair`]).
    pub repair: Option<RepairReport>,
}

/// Parses `bytes` (in `format`, or sniffed from the content when `None`),
/// checks `options.limits`, welds, drops vertices no face uses, repairs when
/// asked, and validates the result as a manifold, consistently oriented
/// triangle mesh. The entry of every other loader.
///
/// # Errors
/// [`Error::Parse`] when the bytes are not a mesh file; [`Error::Mesh`] when
/// the mesh is not a valid manifold surface (the message names the element),
/// is over the limits, or repair cannot fix it; [`Error::InvalidOption`] for
/// a weld tolerance outside [0, 1).
pub fn load_mesh_with_options(bytes: &[u8], format: Option<Format>, options: &LoadOptions) -> Result<LoadedMesh, Error> {
    let tolerance = weld_tolerance(options.weld_tolerance).map_err(|m| Error::invalid_option("weld_tolerance", m))?;
    let mut indexed = read_mesh(bytes, format)?;
    options.limits.check(&indexed)?;
    let mut weld = weld_vertices(&mut indexed, tolerance);
    let repair = match &options.repair {
        Some(repair_options) => {
            let (repaired, report) = repair(&indexed, repair_options)?;
            indexed = repaired;
            Some(report)
        }
        None => {
            indexed.remove_unreferenced_vertices();
            // Reversed faces are common in exports and lose nothing when
            // turned back; on a mesh with worse defects (an edge of three
            // faces, a repeated corner) the validation below names those.
            if is_edge_manifold(&indexed.triangles) {
                weld.reoriented_faces = orient_consistently(&mut indexed.triangles)?;
                weld.collinear_faces = split_collinear_faces(&mut indexed);
            }
            None
        }
    };
    Ok(LoadedMesh { mesh: SurfaceMesh::new(&indexed)?, weld, repair })
}

/// [`load_mesh_with_options`] with the defaults ([`LoadOptions::DEFAULT`]),
/// returning the mesh alone.
///
/// # Errors
/// As [`load_mesh_with_options`].
pub fn load_mesh(bytes: &[u8], format: Option<Format>) -> Result<SurfaceMesh, Error> {
    load_mesh_with_limits(bytes, format, &InputLimits::DEFAULT)
}

/// [`load_mesh`] with explicit [`InputLimits`].
///
/// # Errors
/// As [`load_mesh`]; [`MeshError::TooLarge`] when over `limits`.
pub fn load_mesh_with_limits(bytes: &[u8], format: Option<Format>, limits: &InputLimits) -> Result<SurfaceMesh, Error> {
    Ok(load_mesh_with_options(bytes, format, &LoadOptions::DEFAULT.with_limits(*limits))?.mesh)
}

/// Like [`load_mesh`], but repairs what [`crate::repair::repair`] can fix
/// first, and reports what it changed. Welds at `options.weld_tolerance`.
/// Applies [`InputLimits::DEFAULT`].
///
/// # Errors
/// [`Error::Parse`] for a bad file; [`Error::Mesh`] for what repair cannot
/// fix (a non-orientable surface, or nothing left) or a mesh over the limits.
pub fn load_mesh_repaired(
    bytes: &[u8],
    format: Option<Format>,
    options: &RepairOptions,
) -> Result<(SurfaceMesh, RepairReport), Error> {
    load_mesh_repaired_with_limits(bytes, format, options, &InputLimits::DEFAULT)
}

/// [`load_mesh_repaired`] with explicit [`InputLimits`] (checked before repair).
///
/// # Errors
/// As [`load_mesh_repaired`]; [`MeshError::TooLarge`] when over `limits`.
pub fn load_mesh_repaired_with_limits(
    bytes: &[u8],
    format: Option<Format>,
    options: &RepairOptions,
    limits: &InputLimits,
) -> Result<(SurfaceMesh, RepairReport), Error> {
    let load = LoadOptions { limits: *limits, weld_tolerance: options.weld_tolerance, repair: Some(options.clone()) };
    let loaded = load_mesh_with_options(bytes, format, &load)?;
    Ok((loaded.mesh, loaded.repair.unwrap_or_default()))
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

    #[test]
    fn every_format_welds_rounding_noise_and_reports_it() {
        // A cube as a soup whose corners differ by 1e-16, written as OBJ.
        let cube = shapes::cube(2);
        let mut positions = Vec::new();
        for (f, t) in cube.triangles.iter().enumerate() {
            for (c, &i) in t.iter().enumerate() {
                let noise = if (f + c) % 2 == 0 { 1e-16 } else { -1e-16 };
                positions.push(cube.positions[i as usize].map(|x| x + noise));
            }
        }
        let triangles: Vec<[u32; 3]> = (0..cube.triangles.len() as u32).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect();
        let obj = crate::io::write_obj(&positions, &triangles);
        let loaded = load_mesh_with_options(obj.as_bytes(), Some(Format::Obj), &LoadOptions::DEFAULT).unwrap();
        assert_eq!(loaded.mesh.vertex_count(), 26);
        assert_eq!(loaded.weld.merged_vertices, 3 * 48 - 26);
        assert_eq!(loaded.weld.tolerance, DEFAULT_WELD_TOLERANCE);
        let exact = LoadOptions::DEFAULT.with_weld_tolerance(0.0);
        if let Ok(cracked) = load_mesh_with_options(obj.as_bytes(), Some(Format::Obj), &exact) {
            let t = crate::mesh::topology(cracked.mesh.connectivity());
            assert!(t.boundary_loops > 0 || t.components > 1, "an exact weld leaves cracks: {t:?}");
        }
        for bad in [-1.0, 1.0, f64::NAN] {
            let err = load_mesh_with_options(obj.as_bytes(), None, &LoadOptions::DEFAULT.with_weld_tolerance(bad)).unwrap_err();
            assert_eq!(err.code(), "invalid_option");
        }
    }
}
