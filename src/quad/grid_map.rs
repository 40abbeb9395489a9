//! The integer-grid map the quad stage reads: stage 5's parameterization
//! seen on the input mesh (uv per face corner, a transition per edge).
//! Extraction ([`super::extract`]) and the untangling it runs first
//! ([`super::untangle`]) both read it; neither depends on the other's types.

use crate::mesh::{EdgeData, HalfedgeData, HalfedgeMesh, Vec3, VertexData};

pub use crate::param::Transition;

/// The integer-grid map to extract from: the extraction's view of stage 5's
/// `Parameterization` on the input mesh.
#[derive(Clone, Copy, Debug)]
pub struct GridMap<'a> {
    /// The input connectivity.
    pub mesh: &'a HalfedgeMesh,
    /// The input positions, one per vertex.
    pub positions: &'a VertexData<Vec3>,
    /// uv of every face corner: `uv[h]` is the corner at `tail(h)` in `face(h)`
    /// (interior halfedges; boundary entries, if present, are ignored).
    pub uv: &'a HalfedgeData<[f64; 2]>,
    /// For every edge, with `h = edge_halfedge(e)`: chart of `face(h)` →
    /// chart of `face(twin(h))`. Identity off the cut; ignored on the boundary.
    pub transition: &'a EdgeData<Transition>,
}
