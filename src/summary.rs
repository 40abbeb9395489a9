//! Summaries of pipeline results as plain serializable records: the JSON the
//! CLI prints and the objects the JavaScript API returns.

use crate::features::Features;
use crate::mesh::{topology, SurfaceMesh};
use crate::repair::WeldReport;
use serde::Serialize;

/// What `ricciquad info` prints: counts, topology and features of the input.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshInfo {
    pub vertices: usize,
    pub faces: usize,
    pub edges: usize,
    pub components: usize,
    pub genus: i64,
    pub boundary_loops: usize,
    pub feature_edges: usize,
    pub feature_curves: usize,
    pub feature_corners: usize,
    pub bbox_diagonal: f64,
    /// What the load's weld merged and dropped
    /// ([`crate::input::LoadedMesh::weld`]); `None` for a mesh that was not
    /// loaded from a file (set it with [`MeshInfo::with_weld`]).
    pub weld: Option<WeldReport>,
}

impl MeshInfo {
    /// Sets [`Self::weld`].
    pub fn with_weld(mut self, weld: WeldReport) -> Self {
        self.weld = Some(weld);
        self
    }
}

/// Summarizes `mesh` and its `features`.
pub fn mesh_info(mesh: &SurfaceMesh, features: &Features) -> MeshInfo {
    let t = topology(mesh.connectivity());
    MeshInfo {
        vertices: mesh.vertex_count(),
        faces: mesh.face_count(),
        edges: mesh.edge_count(),
        components: t.components,
        genus: t.genus,
        boundary_loops: t.boundary_loops,
        feature_edges: features.edges.len(),
        feature_curves: features.curves.len(),
        feature_corners: features.corners.len(),
        bbox_diagonal: mesh.bbox_diagonal(),
        weld: None,
    }
}
