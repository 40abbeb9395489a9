//! Stage 4a — the cut graph and the cut mesh (paper §3.3, pipeline step 2).
//!
//! The surface is sliced along a graph `L` so that what remains, `M̃ = M − L`,
//! is one topological disk that can be laid flat. `L` is built on the *input*
//! mesh, in three parts:
//!
//! 1. **Tree–cotree** (Eppstein 2003): a shortest-path tree `T` of the primal
//!    graph (Dijkstra on edge lengths), then a spanning tree `T*` of the dual
//!    graph that avoids `T` where it can. Every edge *not* crossed by `T*`
//!    is cut (paper Eq. 8: `G_cut = {e | ē ∉ T*}`); cutting along them leaves
//!    the faces glued along the edges of `T*` only, i.e. a tree of triangles,
//!    which is a disk. With `T` a shortest-path tree, the 2g edges in neither
//!    tree close short homology loops through `T`.
//! 2. **Pruning**: a cut edge ending at a vertex of cut-degree 1 (counting the
//!    mesh boundary) is glued back; gluing a dangling edge keeps the disk a
//!    disk. What survives are the homology loops, the boundary loops and the
//!    paths joining the boundary loops to each other and to the loops.
//! 3. **Cones**: a Dijkstra shortest path from every cone to the current cut
//!    (paper: "the shortest path γ from p_k to the cut graph"), nearest cone
//!    first, so that later cones may attach to earlier cone paths. A cone
//!    must lie on the cut: the combed cross field is only consistent on a
//!    domain whose interior vertices all have index 0.
//!
//! Invariants of the result, checked by [`CutMesh::new`]: the cut mesh is a
//! connected manifold with χ = 1 and one boundary loop (a disk); every cone
//! is a vertex of the cut or of the boundary.
//!
//! ```
//! use ricciquad::mesh::{IndexedMesh, SurfaceMesh, VertexId};
//! use ricciquad::cut::{cut_to_disk, CutMesh};
//! // A tetrahedron with three cones: the cut is a two-edge path through them.
//! let tet = IndexedMesh {
//!     positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
//! };
//! let mesh = SurfaceMesh::new(&tet).unwrap();
//! let cut = cut_to_disk(&mesh, &mesh.edge_lengths(), &[VertexId(1), VertexId(2), VertexId(3)]).unwrap();
//! assert_eq!(cut.edges().count(), 2);
//! let disk = CutMesh::new(&mesh, &cut).unwrap();
//! assert_eq!(disk.vertex_count(), 5);
//! ```

use crate::error::Error;
use crate::mesh::{face_components, topology, EdgeData, EdgeId, HalfedgeData, HalfedgeId, HalfedgeMesh, VertexData, VertexId};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The cut graph `L` on the input mesh; see the [module docs](self).
#[derive(Clone, Debug, PartialEq)]
pub struct CutGraph {
    /// Per edge: is it cut? Only interior edges are marked; the mesh
    /// boundary is a boundary of the cut mesh as well but carries no seam.
    pub is_cut: EdgeData<bool>,
    /// The cones the cut passes through (each is a cut vertex, or on the boundary).
    pub cones: Vec<VertexId>,
    /// Number of cut edges that came from the tree–cotree loops and boundary
    /// connections (after pruning), before the cone paths were added.
    pub loop_edges: usize,
}

impl CutGraph {
    /// The cut edges in increasing id order. O(E).
    pub fn edges(&self) -> impl Iterator<Item = EdgeId> + '_ {
        self.is_cut.iter().filter(|(_, &c)| c).map(|(e, _)| e)
    }
    /// Total length of the cut edges under `lengths`.
    pub fn length(&self, lengths: &EdgeData<f64>) -> f64 {
        self.edges().map(|e| lengths[e]).sum()
    }
}

/// Cuts `mesh` into a topological disk through every cone (tree–cotree,
/// pruning, then shortest cone paths; see the [module docs](self)).
/// `lengths` are the edge lengths Dijkstra uses (the input metric, as in the
/// paper). O((V + cones·V) log V) in the worst case; the incremental
/// Dijkstra only revisits vertices whose distance to the cut shrinks.
///
/// # Errors
/// [`Error::InvalidOption`] (on `MESH`) when the mesh has more than one
/// connected component, or a cone id is out of range;
/// [`Error::InvalidOption`] (on `MESH`) for a closed genus-0 mesh without
/// cones, which no cut turns into a disk through vertices (it needs at least
/// one cut edge); [`Error::Internal`] if the result is not a disk (a bug).
pub fn cut_to_disk(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>, cones: &[VertexId]) -> Result<CutGraph, Error> {
    let (_, components) = face_components(mesh);
    if components != 1 {
        return Err(Error::invalid_option("MESH", format!("has {components} connected components; the cut needs one")));
    }
    if let Some(c) = cones.iter().find(|c| c.idx() >= mesh.vertex_count()) {
        return Err(Error::invalid_option("cones", format!("vertex {c} does not exist")));
    }
    let root = cones.first().copied().unwrap_or(VertexId(0));
    let (tree, _) = shortest_path_tree(mesh, lengths, root);
    let dual = dual_spanning_tree(mesh, &tree);
    // Paper Eq. 8: every edge whose dual edge is not in the dual tree (the boundary included).
    let mut cut = EdgeData::from_vec(mesh.edges().map(|e| !dual[e]).collect());
    prune(mesh, &mut cut);
    let loop_edges = mesh.edges().filter(|&e| cut[e] && !mesh.is_boundary_edge(e)).count();
    connect_cones(mesh, lengths, &mut cut, cones);
    let is_cut = EdgeData::from_vec(mesh.edges().map(|e| cut[e] && !mesh.is_boundary_edge(e)).collect());
    let graph = CutGraph { is_cut, cones: cones.to_vec(), loop_edges };
    let t = topology(mesh);
    if t.boundary_loops == 0 && t.genus == 0 && graph.edges().next().is_none() {
        return Err(Error::invalid_option("MESH", "a closed genus-0 surface needs at least two cones to be cut open"));
    }
    Ok(graph)
}

/// A heap entry ordered by distance, smallest first.
#[derive(Clone, Copy, PartialEq)]
struct Entry {
    distance: f64,
    vertex: VertexId,
}
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.distance.total_cmp(&self.distance).then_with(|| other.vertex.cmp(&self.vertex))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Dijkstra state: distances and the halfedge each vertex was reached by.
struct Dijkstra {
    distance: VertexData<f64>,
    via: VertexData<Option<HalfedgeId>>,
    heap: BinaryHeap<Entry>,
}

impl Dijkstra {
    fn new(mesh: &HalfedgeMesh) -> Self {
        Dijkstra {
            distance: VertexData::filled(mesh.vertex_count(), f64::INFINITY),
            via: VertexData::filled(mesh.vertex_count(), None),
            heap: BinaryHeap::new(),
        }
    }
    /// Makes `v` a source (distance 0).
    fn add_source(&mut self, v: VertexId) {
        if self.distance[v] > 0.0 {
            self.distance[v] = 0.0;
            self.via[v] = None;
            self.heap.push(Entry { distance: 0.0, vertex: v });
        }
    }
    /// Relaxes until the heap is empty. Distances only ever shrink, so adding
    /// sources later and running again updates the tree incrementally.
    fn run(&mut self, mesh: &HalfedgeMesh, lengths: &EdgeData<f64>) {
        while let Some(Entry { distance, vertex }) = self.heap.pop() {
            if distance > self.distance[vertex] {
                continue;
            }
            for h in mesh.outgoing(vertex) {
                let w = mesh.head(h);
                let d = distance + lengths[mesh.edge(h)].max(0.0);
                if d < self.distance[w] {
                    self.distance[w] = d;
                    self.via[w] = Some(h);
                    self.heap.push(Entry { distance: d, vertex: w });
                }
            }
        }
    }
}

/// Shortest-path tree from `root`: per edge, is it a tree edge; and the distances.
fn shortest_path_tree(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>, root: VertexId) -> (EdgeData<bool>, VertexData<f64>) {
    let mut d = Dijkstra::new(mesh);
    d.add_source(root);
    d.run(mesh, lengths);
    let mut tree = EdgeData::filled(mesh.edge_count(), false);
    for v in mesh.vertices() {
        if let Some(h) = d.via[v] {
            tree[mesh.edge(h)] = true;
        }
    }
    (tree, d.distance)
}

/// Union–find over faces with path halving.
struct UnionFind(Vec<u32>);
impl UnionFind {
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let grand = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = grand;
            x = grand;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.0[ra as usize] = rb;
        true
    }
}

/// A spanning tree of the dual graph (per edge: is its dual edge in the tree).
/// Edges of the primal tree are used only where the others do not suffice:
/// on a closed surface they never are needed; with boundary a primal tree
/// path between two boundary points can separate faces.
fn dual_spanning_tree(mesh: &HalfedgeMesh, primal: &EdgeData<bool>) -> EdgeData<bool> {
    let mut uf = UnionFind((0..mesh.face_count() as u32).collect());
    let mut dual = EdgeData::filled(mesh.edge_count(), false);
    for pass_tree_edges in [false, true] {
        for e in mesh.edges() {
            if primal[e] != pass_tree_edges {
                continue;
            }
            if let (Some(f), Some(g)) = mesh.edge_faces(e) {
                if uf.union(f.0, g.0) {
                    dual[e] = true;
                }
            }
        }
    }
    dual
}

/// Number of cut edges at every vertex.
fn cut_degrees(mesh: &HalfedgeMesh, cut: &EdgeData<bool>) -> VertexData<u32> {
    let mut degree = VertexData::filled(mesh.vertex_count(), 0u32);
    for e in mesh.edges().filter(|&e| cut[e]) {
        for v in mesh.edge_vertices(e) {
            degree[v] += 1;
        }
    }
    degree
}

/// Glues back dangling cut edges until none is left (step 2 of the module docs).
fn prune(mesh: &HalfedgeMesh, cut: &mut EdgeData<bool>) {
    let mut degree = cut_degrees(mesh, cut);
    let mut stack: Vec<VertexId> = mesh.vertices().filter(|&v| degree[v] == 1).collect();
    while let Some(v) = stack.pop() {
        if degree[v] != 1 {
            continue;
        }
        // A boundary vertex has two boundary cut edges, so `e` is interior.
        let Some(h) = mesh.outgoing(v).find(|&h| cut[mesh.edge(h)]) else { continue };
        cut[mesh.edge(h)] = false;
        degree[v] -= 1;
        let w = mesh.head(h);
        degree[w] -= 1;
        if degree[w] == 1 {
            stack.push(w);
        }
    }
}

/// Adds a shortest path from every cone to the cut (step 3 of the module docs).
fn connect_cones(mesh: &HalfedgeMesh, lengths: &EdgeData<f64>, cut: &mut EdgeData<bool>, cones: &[VertexId]) {
    let mut d = Dijkstra::new(mesh);
    let degree = cut_degrees(mesh, cut);
    let mut any_source = false;
    for v in mesh.vertices().filter(|&v| degree[v] > 0) {
        d.add_source(v);
        any_source = true;
    }
    if !any_source {
        match cones.first() {
            Some(&c) => d.add_source(c),
            None => return,
        }
    }
    loop {
        d.run(mesh, lengths);
        let nearest = cones
            .iter()
            .copied()
            .filter(|&c| d.distance[c] > 0.0 && d.distance[c].is_finite())
            .min_by(|&a, &b| d.distance[a].total_cmp(&d.distance[b]));
        let Some(cone) = nearest else { break };
        let mut v = cone;
        while let Some(h) = d.via[v] {
            cut[mesh.edge(h)] = true;
            d.add_source(v);
            v = mesh.tail(h);
        }
        d.add_source(v);
    }
}

/// One cut edge seen from both of its sides: the cut-mesh vertices of its
/// two endpoints on the side of `face(h)` and on the side of `face(twin(h))`,
/// with `h = edge_halfedge(edge)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeamEdge {
    /// The cut edge.
    pub edge: EdgeId,
    /// Cut-mesh vertices of `[tail(h), head(h)]` in `face(h)`.
    pub side_a: [u32; 2],
    /// Cut-mesh vertices of the same two original vertices, `[tail(h), head(h)]`, in `face(twin(h))`.
    pub side_b: [u32; 2],
}

/// The cut mesh `M̃`: the input mesh sliced open along a [`CutGraph`].
///
/// Around every original vertex, the corners between two consecutive cut
/// (or boundary) edges form one *wedge*; each wedge is one vertex of the cut
/// mesh. A vertex on no cut edge is one cut-mesh vertex; a cut vertex of
/// cut-degree d (not on the boundary) becomes d of them.
#[derive(Clone, Debug)]
pub struct CutMesh {
    /// Per interior halfedge `h`: the cut-mesh vertex of the corner at
    /// `tail(h)` in `face(h)`. `u32::MAX` on boundary halfedges.
    pub corner_vertex: HalfedgeData<u32>,
    /// Per cut-mesh vertex: the original vertex it came from.
    pub origin: Vec<VertexId>,
    /// The cut edges, each with its two sides.
    pub seams: Vec<SeamEdge>,
    /// The cut mesh as its own connectivity (a disk). Face `f` is the input's
    /// face `f`, its corners listed in the order of the input's
    /// `face_halfedges(f)`.
    pub disk: HalfedgeMesh,
}

impl CutMesh {
    /// Slices `mesh` along `cut` and checks that the result is a disk.
    ///
    /// # Errors
    /// [`Error::Internal`] when the cut mesh is not a single disk (χ = 1, one
    /// boundary loop): [`cut_to_disk`] guarantees it, so this is a bug.
    pub fn new(mesh: &HalfedgeMesh, cut: &CutGraph) -> Result<CutMesh, Error> {
        let separates = |e: EdgeId| cut.is_cut[e] || mesh.is_boundary_edge(e);
        let mut corner_vertex = HalfedgeData::filled(mesh.halfedge_count(), u32::MAX);
        let mut origin = Vec::with_capacity(mesh.vertex_count());
        for v in mesh.vertices() {
            let fan: Vec<HalfedgeId> = mesh.outgoing(v).collect();
            // Start the CCW sweep at a separating edge so no wedge wraps around.
            let start = fan.iter().position(|&h| separates(mesh.edge(h))).unwrap_or(0);
            let mut pending = true;
            for i in 0..fan.len() {
                let h = fan[(start + i) % fan.len()];
                if i > 0 && separates(mesh.edge(h)) {
                    pending = true;
                }
                if mesh.is_boundary_halfedge(h) {
                    continue;
                }
                if pending {
                    origin.push(v);
                    pending = false;
                }
                // The corner of h lies between edge(h) and edge(prev(h)), the next edge CCW.
                corner_vertex[h] = (origin.len() - 1) as u32;
            }
        }
        let triangles: Vec<[u32; 3]> = mesh.faces().map(|f| mesh.face_halfedges(f).map(|h| corner_vertex[h])).collect();
        let disk = HalfedgeMesh::from_triangles(origin.len(), &triangles)
            .map_err(|e| Error::Internal { stage: "cut", message: format!("cut mesh is not manifold: {e}") })?;
        let t = topology(&disk);
        if t.components != 1 || t.euler_characteristic != 1 || t.boundary_loops != 1 {
            return Err(Error::Internal {
                stage: "cut",
                message: format!(
                    "cut mesh is not a disk: {} components, χ = {}, {} boundary loops",
                    t.components, t.euler_characteristic, t.boundary_loops
                ),
            });
        }
        let seams = cut
            .edges()
            .map(|e| {
                let h = mesh.edge_halfedge(e);
                let t = mesh.twin(h);
                SeamEdge {
                    edge: e,
                    side_a: [corner_vertex[h], corner_vertex[mesh.next(h)]],
                    side_b: [corner_vertex[mesh.next(t)], corner_vertex[t]],
                }
            })
            .collect();
        Ok(CutMesh { corner_vertex, origin, seams, disk })
    }

    /// Number of cut-mesh vertices.
    pub fn vertex_count(&self) -> usize {
        self.origin.len()
    }
}
