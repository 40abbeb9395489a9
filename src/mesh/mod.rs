//! The triangle mesh every stage works on.
//!
//! - [`IndexedMesh`]: positions and triangles as read from a file, unchecked.
//! - [`HalfedgeMesh`]: validated manifold connectivity with typed handles
//!   ([`VertexId`], [`HalfedgeId`], [`EdgeId`], [`FaceId`]) and per-element
//!   containers ([`VertexData`], …).
//! - [`SurfaceMesh`]: connectivity plus vertex positions, the input of the pipeline.
//!
//! ```
//! use ricciquad::mesh::{IndexedMesh, SurfaceMesh, topology};
//! // A tetrahedron: closed, genus 0, χ = 2.
//! let tet = IndexedMesh {
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! };
//! let mesh = SurfaceMesh::new(&tet).unwrap();
//! let t = topology(mesh.connectivity());
//! assert_eq!((t.euler_characteristic, t.genus, t.boundary_loops), (2, 0, 0));
//! ```

mod caps;
mod needles;
mod error;
mod geometry;
mod halfedge;
mod ids;
mod indexed;
pub mod shapes;
mod topology;

pub use caps::{flip_caps, CAP_ANGLE};
pub use needles::{collapse_needles, NeedleCollapse, FOLDED_NEEDLE_RATIO, MAX_COLLAPSE_DEVIATION, FOLD_ANGLE, KINKED_NEEDLE_RATIO, KINK_ANGLE};
pub use error::MeshError;
pub use geometry::*;
pub use halfedge::{HalfedgeMesh, Outgoing};
pub use ids::{ids, EdgeData, EdgeId, ElementData, ElementId, FaceData, FaceId, HalfedgeData, HalfedgeId, VertexData, VertexId};
pub use indexed::{has_repeated_vertex, is_collinear, IndexedMesh};
pub use topology::{face_components, topology, Topology};

/// A validated manifold, consistently oriented triangle mesh with vertex positions.
#[derive(Clone, Debug)]
pub struct SurfaceMesh {
    connectivity: HalfedgeMesh,
    positions: VertexData<Vec3>,
}

impl SurfaceMesh {
    /// Validates `input` and builds its halfedge connectivity.
    ///
    /// # Errors
    /// Everything [`HalfedgeMesh::from_triangles`] rejects, plus
    /// [`MeshError::NonFiniteCoordinate`] and [`MeshError::DegenerateFace`]
    /// for a face whose corners are collinear (zero area relative to its
    /// longest edge, to rounding).
    pub fn new(input: &IndexedMesh) -> Result<Self, MeshError> {
        for (v, p) in input.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(MeshError::NonFiniteCoordinate { vertex: v });
            }
        }
        let connectivity = HalfedgeMesh::from_triangles(input.positions.len(), &input.triangles)?;
        let positions = VertexData::from_vec(input.positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect());
        if let Some(f) = input.triangles.iter().position(|t| is_collinear(&input.positions, t)) {
            return Err(MeshError::DegenerateFace { face: f });
        }
        Ok(SurfaceMesh { connectivity, positions })
    }

    /// Builds from already validated parts.
    ///
    /// # Panics
    /// If the number of positions differs from the number of vertices.
    pub fn from_parts(connectivity: HalfedgeMesh, positions: VertexData<Vec3>) -> Self {
        assert_eq!(connectivity.vertex_count(), positions.len(), "one position per vertex");
        SurfaceMesh { connectivity, positions }
    }

    /// The halfedge connectivity.
    pub fn connectivity(&self) -> &HalfedgeMesh {
        &self.connectivity
    }
    /// The vertex positions.
    pub fn positions(&self) -> &VertexData<Vec3> {
        &self.positions
    }
    /// The corner positions of every face, in face order (the triangle
    /// list a closest-point grid or surface samples are built from).
    pub fn face_triangles(&self) -> Vec<[Vec3; 3]> {
        self.faces().map(|f| self.face_vertices(f).map(|v| self.positions[v])).collect()
    }
    /// Edge lengths of the embedding.
    pub fn edge_lengths(&self) -> EdgeData<f64> {
        edge_lengths(&self.connectivity, &self.positions)
    }
    /// Unit face normals.
    pub fn face_normals(&self) -> FaceData<Vec3> {
        face_normals(&self.connectivity, &self.positions)
    }
    /// Length of the bounding box diagonal.
    pub fn bbox_diagonal(&self) -> f64 {
        let (lo, hi) = bounding_box(self.positions.as_slice());
        (hi - lo).norm()
    }
    /// The connected components as separate meshes, largest (most faces)
    /// first, each with the original id of every one of its vertices.
    /// A one-component mesh is returned as a single clone. O(V + F).
    pub fn split_components(&self) -> Vec<(SurfaceMesh, Vec<VertexId>)> {
        let (label, count) = face_components(&self.connectivity);
        let mut triangles: Vec<Vec<[u32; 3]>> = vec![Vec::new(); count];
        for f in self.connectivity.faces() {
            triangles[label[f] as usize].push(self.connectivity.face_vertices(f).map(|v| v.0));
        }
        let mut parts: Vec<(SurfaceMesh, Vec<VertexId>)> = triangles
            .into_iter()
            .map(|tris| {
                let mut local = vec![u32::MAX; self.vertex_count()];
                let mut original = Vec::new();
                let renumbered: Vec<[u32; 3]> = tris
                    .iter()
                    .map(|t| {
                        t.map(|v| {
                            if local[v as usize] == u32::MAX {
                                local[v as usize] = original.len() as u32;
                                original.push(VertexId(v));
                            }
                            local[v as usize]
                        })
                    })
                    .collect();
                let connectivity = HalfedgeMesh::from_triangles(original.len(), &renumbered)
                    .expect("a component of a valid mesh is valid");
                let positions = VertexData::from_vec(original.iter().map(|&v| self.positions[v]).collect());
                (SurfaceMesh { connectivity, positions }, original)
            })
            .collect();
        parts.sort_by_key(|(m, _)| std::cmp::Reverse(m.face_count()));
        parts
    }

    /// Back to indexed form.
    pub fn to_indexed(&self) -> IndexedMesh {
        IndexedMesh {
            positions: self.positions.as_slice().iter().map(|p| [p.x, p.y, p.z]).collect(),
            triangles: self.connectivity.triangles(),
        }
    }
}

impl std::ops::Deref for SurfaceMesh {
    type Target = HalfedgeMesh;
    fn deref(&self) -> &HalfedgeMesh {
        &self.connectivity
    }
}
