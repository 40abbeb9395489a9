//! Grid points, iso-line arcs and faces of an integer-grid map (QEx-style
//! extraction; see the [module docs](super)).
//!
//! Robustness comes from deciding every combinatorial question once:
//!
//! - uv coordinates within [`SNAP`] of an integer are that integer, so a
//!   vertex on an iso-line is *exactly* on it in every chart (transitions map
//!   integers to integers exactly);
//! - "is the line `u = i` on this side of a vertex" is a comparison of two
//!   floats, exact;
//! - where an iso-line crosses an edge, and whether the crossing is a grid
//!   point, is computed once per edge in the chart of its first face
//!   (`face(edge_halfedge(e))`) and carried to the other face by the
//!   transition — both faces see the same node;
//! - a face owns only the grid points strictly between two crossings of one
//!   of its iso-lines;
//! - a triangle whose image has zero area has no inside, so its sides are one
//!   curve: its long edge (or one of two coincident edges) is covered by the
//!   rest of it, and the ends of a zero-length edge are one node
//!   ([`Builder::cover_flat_triangles`], [`Builder::merge_coincident_vertices`]).

use super::grid_map::{GridMap, Transition};
use super::QuadMesh;
use crate::mesh::{EdgeData, EdgeId, FaceId, HalfedgeId, VertexId};
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;

const NONE: u32 = u32::MAX;

/// A uv coordinate this close to an integer is snapped to it (grid units).
pub(crate) const SNAP: f64 = 1e-6;

/// Upper bound on the number of iso-line crossings of one edge; a larger
/// count means the map is scaled absurdly and would exhaust memory.
const MAX_CROSSINGS_PER_EDGE: f64 = 1.0e6;

/// Sweeps of [`super::untangle`] over the vertices of fold-overs.
const UNTANGLE_ROUNDS: usize = 20;

/// Why a [`GridMap`] cannot be extracted from. These are broken invariants of
/// stage 5, hence internal errors once converted into [`crate::Error`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum QuadError {
    /// A container does not have one entry per element.
    WrongLength { what: &'static str, expected: usize, found: usize },
    /// A uv coordinate is NaN or infinite.
    NonFiniteUv { halfedge: HalfedgeId },
    /// A transition has `k ≥ 4` or a translation that is not an integer.
    BadTransition { edge: EdgeId, rotation: u8, translation: [f64; 2] },
    /// An edge crosses more iso-lines than memory allows (the map is scaled absurdly).
    TooManyGridLines { edge: EdgeId, count: f64 },
}

impl fmt::Display for QuadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QuadError::WrongLength { what, expected, found } => {
                write!(f, "grid map: {what} has {found} entries, expected {expected}")
            }
            QuadError::NonFiniteUv { halfedge } => write!(f, "grid map: uv of corner {halfedge} is not finite"),
            QuadError::BadTransition { edge, rotation, translation } => write!(
                f,
                "grid map: transition of edge {edge} (k = {rotation}, t = {translation:?}) is not R^k + integer"
            ),
            QuadError::TooManyGridLines { edge, count } => {
                write!(f, "grid map: edge {edge} crosses {count:.3e} iso-lines")
            }
        }
    }
}

impl std::error::Error for QuadError {}

impl From<QuadError> for crate::Error {
    fn from(e: QuadError) -> Self {
        crate::Error::Internal { stage: "quad", message: e.to_string() }
    }
}

/// Where a quad vertex was found on the input.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum GridPointSource {
    /// At an input vertex.
    Vertex { vertex: VertexId },
    /// On an edge, at parameter `t` from tail to head of `edge_halfedge(edge)`.
    Edge { edge: EdgeId, t: f64 },
    /// Inside a face, at `uv` in that face's chart.
    Face { face: FaceId, uv: [f64; 2] },
    /// Added by [`Extraction::make_all_quads`] (an edge midpoint).
    Inserted,
}

/// What extraction could not make perfect; every count is 0 for a valid
/// integer-grid map without fold-overs.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ExtractionDefects {
    /// Triangles of the input map whose uv image is clockwise or degenerate
    /// (fold-overs), before untangling.
    pub flipped_input_triangles: usize,
    /// Fold-overs left after untangling; extracted through, but a grid point
    /// inside one may leave a hole.
    pub flipped_triangles: usize,
    /// Triangles whose uv image has zero area.
    pub degenerate_triangles: usize,
    /// Interior edges whose corner uvs on the two sides are not related by the
    /// edge's transition (to 1e-6): the map is not continuous there.
    pub inconsistent_transitions: usize,
    /// Vertices whose corners disagree on how many integer coordinates they have.
    pub inconsistent_vertices: usize,
    /// Iso-lines that do not cross a triangle's boundary exactly twice.
    pub inconsistent_lines: usize,
    /// Iso-lines that end at a point that is not a grid point (e.g. on a
    /// boundary that is not an iso-line).
    pub dangling_lines: usize,
    /// Non-grid points where more than two iso-line pieces meet.
    pub branching_points: usize,
    /// Grid points no iso-line reaches (dropped from the output).
    pub isolated_grid_points: usize,
    /// Face walks that ran into an unmatched edge (dropped from the output).
    pub open_faces: usize,
    /// Faces that are not quadrilaterals (kept in [`QuadMesh::polygons`]).
    pub non_quads: usize,
    /// What [`Extraction::make_all_quads`] changed (all zero when it did not run).
    pub repair: super::AllQuadRepair,
    /// What [`Extraction::relax_bad_quads`] changed.
    pub relaxation: super::Relaxation,
}

impl ExtractionDefects {
    /// True when every count is zero.
    pub fn is_clean(&self) -> bool {
        *self == ExtractionDefects::default()
    }
}

/// The result of [`extract`].
#[derive(Clone, Debug, Serialize)]
pub struct Extraction {
    /// The extracted polygon mesh.
    pub mesh: QuadMesh,
    /// Per output vertex: where it lies on the input.
    pub sources: Vec<GridPointSource>,
    /// Every quad edge that runs along input edges, as its two vertices and
    /// the first input edge it follows (for feature and boundary lookups).
    pub along_input_edges: Vec<([u32; 2], EdgeId)>,
    /// What went wrong, if anything.
    pub defects: ExtractionDefects,
    /// The topology of the input mesh (Euler characteristic and boundary
    /// loops): what [`Extraction::make_all_quads`] restores when it closes holes.
    #[serde(skip)]
    pub input_topology: super::TargetTopology,
}

impl Extraction {
    /// The quad edges running along input edges marked in `marked` (e.g. the
    /// feature edges), as vertex pairs: the stop curves of
    /// [`motorcycle_graph`](super::motorcycle_graph).
    pub fn quad_edges_along(&self, marked: &EdgeData<bool>) -> Vec<[u32; 2]> {
        self.along_input_edges.iter().filter(|(_, e)| marked[*e]).map(|(q, _)| *q).collect()
    }

    /// Relaxes badly shaped quads ([`relax_bad_quads`](super::relax_bad_quads)):
    /// vertices on quad edges along marked input edges (the features,
    /// boundary included) slide along them, feature corners (`corners`, and
    /// any vertex on three or more feature quad edges) and vertices of
    /// non-quad faces stay; records what was done in [`ExtractionDefects::relaxation`].
    pub fn relax_bad_quads(&mut self, input: &crate::mesh::SurfaceMesh, features: &EdgeData<bool>, corners: &[VertexId]) {
        use super::Freedom;
        let mut line: Vec<Vec<u32>> = vec![Vec::new(); self.mesh.positions.len()];
        for [a, b] in self.quad_edges_along(features) {
            line[a as usize].push(b);
            line[b as usize].push(a);
        }
        let mut freedom: Vec<Freedom> = line
            .iter()
            .map(|l| match l.as_slice() {
                [] => Freedom::Free,
                &[a, b] => Freedom::Line([a, b]),
                _ => Freedom::Fixed,
            })
            .collect();
        for p in &self.mesh.polygons {
            for &v in p {
                freedom[v as usize] = Freedom::Fixed;
            }
        }
        // A corner where two feature curves meet has two feature quad edges,
        // like a vertex inside one curve, but must not slide off the corner.
        let corners: std::collections::HashSet<VertexId> = corners.iter().copied().collect();
        for (v, source) in self.sources.iter().enumerate() {
            if matches!(source, GridPointSource::Vertex { vertex } if corners.contains(vertex)) {
                freedom[v] = Freedom::Fixed;
            }
        }
        // A boundary vertex whose boundary edges are not along input edges stays.
        let mut count: HashMap<(u32, u32), u32> = HashMap::new();
        for f in self.mesh.faces() {
            for k in 0..f.len() {
                let (a, b) = (f[k], f[(k + 1) % f.len()]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        for (&(a, b), &c) in &count {
            if c == 1 {
                for v in [a, b] {
                    if freedom[v as usize] == Freedom::Free {
                        freedom[v as usize] = Freedom::Fixed;
                    }
                }
            }
        }
        let p = input.positions();
        let segments = input.edges().filter(|&e| features[e]).map(|e| input.edge_vertices(e).map(|v| p[v])).collect();
        self.defects.relaxation = super::relax_bad_quads(&mut self.mesh, input, &freedom, segments);
    }

    /// Makes every face a quad by local surgery ([`make_all_quads`](super::make_all_quads)),
    /// keeping chords off the quad edges along input edges marked in
    /// `barrier` (the features) where possible and closing holes first
    /// (boundary loops not along the input's `boundary` edges); records what was done in
    /// [`ExtractionDefects::repair`].
    pub fn make_all_quads(&mut self, barrier: &EdgeData<bool>, boundary: &EdgeData<bool>) {
        let pairs = |marked: &EdgeData<bool>| -> std::collections::HashSet<(u32, u32)> {
            self.quad_edges_along(marked).iter().map(|&[a, b]| (a.min(b), a.max(b))).collect()
        };
        let (walls, rim) = (pairs(barrier), pairs(boundary));
        let mut faces: Vec<Vec<u32>> = self.mesh.faces().map(|f| f.to_vec()).collect();
        let mut split: Vec<(u32, u32, u32)> = Vec::new();
        let target = Some(self.input_topology);
        let repair = super::make_all_quads(&mut self.mesh.positions, &mut faces, &walls, &rim, target, |a, b, m| {
            split.push((a, b, m))
        });
        if repair == super::AllQuadRepair::default() {
            return;
        }
        self.sources.resize(self.mesh.positions.len(), GridPointSource::Inserted);
        for (a, b, m) in split {
            if let Some(k) = self.along_input_edges.iter().position(|(q, _)| (q[0], q[1]) == (a, b) || (q[0], q[1]) == (b, a)) {
                let ([p, q], e) = self.along_input_edges[k];
                self.along_input_edges[k] = ([p, m], e);
                self.along_input_edges.push(([m, q], e));
            }
        }
        self.mesh.quads.clear();
        self.mesh.polygons.clear();
        for f in faces {
            match <[u32; 4]>::try_from(f.as_slice()) {
                Ok(q) => self.mesh.quads.push(q),
                Err(_) => self.mesh.polygons.push(f),
            }
        }
        self.defects.non_quads = self.mesh.polygons.len();
        self.defects.repair = repair;
        self.drop_unreferenced_vertices();
    }

    /// Renumbers the vertices that faces use (the repair can leave some
    /// unreferenced), keeping `sources` and `along_input_edges` in step.
    fn drop_unreferenced_vertices(&mut self) {
        let mut used = vec![false; self.mesh.positions.len()];
        for f in self.mesh.faces() {
            for &v in f {
                used[v as usize] = true;
            }
        }
        if used.iter().all(|&u| u) {
            return;
        }
        let mut index = vec![NONE; used.len()];
        let mut next = 0u32;
        for (v, &u) in used.iter().enumerate() {
            if u {
                index[v] = next;
                next += 1;
            }
        }
        let keep = |v: usize| used[v];
        self.mesh.positions = self.mesh.positions.iter().enumerate().filter(|&(v, _)| keep(v)).map(|(_, p)| *p).collect();
        self.sources = self.sources.iter().enumerate().filter(|&(v, _)| keep(v)).map(|(_, s)| *s).collect();
        for q in &mut self.mesh.quads {
            *q = q.map(|v| index[v as usize]);
        }
        for p in &mut self.mesh.polygons {
            p.iter_mut().for_each(|v| *v = index[*v as usize]);
        }
        self.along_input_edges.retain(|([a, b], _)| used[*a as usize] && used[*b as usize]);
        for ([a, b], _) in &mut self.along_input_edges {
            (*a, *b) = (index[*a as usize], index[*b as usize]);
        }
    }
}

/// Extracts the quad mesh of an integer-grid map. O(F + E + grid points·log).
///
/// # Errors
/// [`QuadError`] when the map's containers have the wrong length, a uv is
/// not finite, a transition is not `R^k` plus an integer translation, or an
/// edge crosses more than 10⁶ iso-lines. Geometric defects (fold-overs,
/// lines ending nowhere, non-quad faces) are not errors: they are counted
/// in [`Extraction::defects`].
pub fn extract(map: &GridMap<'_>) -> Result<Extraction, QuadError> {
    validate(map)?;
    let mut b = Builder::new(map);
    b.defects.inconsistent_transitions = inconsistent_transitions(map);
    b.untangle();
    b.vertex_nodes();
    b.merge_coincident_vertices();
    b.edge_events()?;
    b.cover_flat_triangles();
    b.face_arcs();
    b.along_edge_arcs();
    Ok(b.finish())
}

fn validate(map: &GridMap<'_>) -> Result<(), QuadError> {
    let m = map.mesh;
    let check = |what, expected: usize, found: usize, at_least: bool| {
        let ok = if at_least { found >= expected } else { found == expected };
        if ok {
            Ok(())
        } else {
            Err(QuadError::WrongLength { what, expected, found })
        }
    };
    check("positions", m.vertex_count(), map.positions.len(), false)?;
    check("uv", m.interior_halfedge_count(), map.uv.len(), true)?;
    check("transition", m.edge_count(), map.transition.len(), false)?;
    for h in m.interior_halfedges() {
        if !map.uv[h].iter().all(|c| c.is_finite()) {
            return Err(QuadError::NonFiniteUv { halfedge: h });
        }
    }
    for (e, t) in map.transition.iter() {
        let integral = t.translation.iter().all(|c| c.is_finite() && (c - c.round()).abs() <= 1e-6);
        if t.rotation >= 4 || !integral {
            return Err(QuadError::BadTransition { edge: e, rotation: t.rotation, translation: t.translation });
        }
    }
    Ok(())
}

/// Interior edges whose two sides' corners disagree with the transition.
fn inconsistent_transitions(map: &GridMap<'_>) -> usize {
    let m = map.mesh;
    m.edges()
        .filter(|&e| {
            let h = m.edge_halfedge(e);
            let t = m.twin(h);
            if m.is_boundary_halfedge(t) {
                return false;
            }
            let tr = map.transition[e];
            // tail(h) is uv[h] on this side, uv[next(t)] on the other; head(h) uv[next(h)] / uv[t].
            [(map.uv[h], map.uv[m.next(t)]), (map.uv[m.next(h)], map.uv[t])].iter().any(|&(a, b)| {
                let q = tr.apply(a);
                (q[0] - b[0]).abs() > SNAP || (q[1] - b[1]).abs() > SNAP
            })
        })
        .count()
}

fn snap(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= SNAP {
        r
    } else {
        x
    }
}

/// `Some(x)` for an (already snapped) integral coordinate.
fn integral(x: f64) -> Option<i64> {
    (x == x.round()).then_some(x as i64)
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Counter-clockwise angle on the surface from `reference` to `d`, both in a
/// chart of orientation `sigma` (−1 for a flipped triangle, whose chart is
/// mirrored against the surface).
fn surface_angle(reference: [f64; 2], d: [f64; 2], sigma: f64) -> f64 {
    (sigma * cross(reference, d)).atan2(dot(reference, d))
}

/// A point where the grid graph has a node.
struct Node {
    position: [f64; 3],
    grid: bool,
    source: GridPointSource,
}

/// One end of an iso-line piece at a node, with its place in the node's
/// counter-clockwise order: `(slot, angle)` sorted lexicographically.
#[derive(Clone, Copy)]
struct End {
    node: u32,
    slot: u32,
    angle: f64,
    arc: u32,
    side: u8,
}

/// A straight iso-line piece inside one triangle or along one edge.
#[derive(Clone, Copy)]
struct Arc {
    /// The input edge it runs along, or NONE.
    along: u32,
    /// The side whose dart has the outside of the surface on its left
    /// (boundary edges), or 2.
    outside_side: u8,
}

/// An iso-line crossing of an edge, in the chart of the edge's first face.
#[derive(Clone, Copy)]
struct Event {
    node: u32,
    p: [f64; 2],
    on: [Option<i64>; 2],
}

/// A node on a triangle's boundary as seen from inside that triangle.
#[derive(Clone, Copy)]
struct BoundaryPoint {
    node: u32,
    p: [f64; 2],
    on: [Option<i64>; 2],
    slot: u32,
    reference: [f64; 2],
}

struct Builder<'a> {
    map: &'a GridMap<'a>,
    uv: Vec<[f64; 2]>,
    /// Index of each halfedge among the outgoing halfedges of its tail.
    outgoing_index: Vec<u32>,
    vertex_node: Vec<u32>,
    event_start: Vec<u32>,
    events: Vec<Event>,
    /// Per edge: the long edge of a flat triangle, whose iso-line runs along
    /// its two short edges instead ([`Self::cover_flat_triangles`]).
    covered: Vec<bool>,
    /// Per node: the node and slot it is forwarded to (a covered edge's).
    forward: Vec<Option<(u32, u32)>>,
    nodes: Vec<Node>,
    ends: Vec<End>,
    arcs: Vec<Arc>,
    defects: ExtractionDefects,
}

impl<'a> Builder<'a> {
    fn new(map: &'a GridMap<'a>) -> Self {
        let m = map.mesh;
        let uv = m.interior_halfedges().map(|h| map.uv[h].map(snap)).collect();
        let mut outgoing_index = vec![0u32; m.halfedge_count()];
        for v in m.vertices() {
            for (i, h) in m.outgoing(v).enumerate() {
                outgoing_index[h.idx()] = i as u32;
            }
        }
        Builder {
            map,
            uv,
            outgoing_index,
            vertex_node: vec![NONE; m.vertex_count()],
            event_start: Vec::new(),
            events: Vec::new(),
            covered: vec![false; m.edge_count()],
            forward: Vec::new(),
            nodes: Vec::new(),
            ends: Vec::new(),
            arcs: Vec::new(),
            defects: ExtractionDefects::default(),
        }
    }

    /// Counts the fold-overs of the input and untangles what it can.
    fn untangle(&mut self) {
        let m = self.map.mesh;
        let uv = &self.uv;
        self.defects.flipped_input_triangles = m
            .faces()
            .filter(|&f| {
                let c = m.face_halfedges(f).map(|h| uv[h.idx()]);
                cross(sub(c[1], c[0]), sub(c[2], c[0])) <= 0.0
            })
            .count();
        if self.defects.flipped_input_triangles > 0 {
            super::untangle::untangle(self.map, &mut self.uv, UNTANGLE_ROUNDS);
        }
    }

    fn corner(&self, h: HalfedgeId) -> [f64; 2] {
        self.uv[h.idx()]
    }

    fn position(&self, v: VertexId) -> [f64; 3] {
        let p = self.map.positions[v];
        [p.x, p.y, p.z]
    }

    fn add_node(&mut self, position: [f64; 3], grid: bool, source: GridPointSource) -> u32 {
        self.nodes.push(Node { position, grid, source });
        self.forward.push(None);
        (self.nodes.len() - 1) as u32
    }

    fn add_arc(&mut self, a: (u32, u32, f64), b: (u32, u32, f64), along: u32, outside_side: u8) {
        let arc = self.arcs.len() as u32;
        self.arcs.push(Arc { along, outside_side });
        let resolve = |(node, slot, angle): (u32, u32, f64)| {
            let (node, slot) = self.resolve(node, slot);
            (node, slot, angle)
        };
        let (a, b) = (resolve(a), resolve(b));
        self.ends.push(End { node: a.0, slot: a.1, angle: a.2, arc, side: 0 });
        self.ends.push(End { node: b.0, slot: b.1, angle: b.2, arc, side: 1 });
    }

    /// A node for every vertex on an iso-line; a grid point when both of its
    /// coordinates are integers.
    fn vertex_nodes(&mut self) {
        let m = self.map.mesh;
        for v in m.vertices() {
            let mut first: Option<usize> = None;
            for h in m.outgoing(v).filter(|&h| !m.is_boundary_halfedge(h)) {
                let c = self.corner(h);
                let n = c.iter().filter(|x| integral(**x).is_some()).count();
                match first {
                    None => first = Some(n),
                    Some(f) if f != n => {
                        self.defects.inconsistent_vertices += 1;
                        break;
                    }
                    _ => {}
                }
            }
            if let Some(n @ 1..) = first {
                let id = self.add_node(self.position(v), n == 2, GridPointSource::Vertex { vertex: v });
                self.vertex_node[v.idx()] = id;
            }
        }
    }

    /// Every iso-line crossing of every edge, computed in the chart of the
    /// edge's first face and sorted from tail to head.
    fn edge_events(&mut self) -> Result<(), QuadError> {
        let m = self.map.mesh;
        self.event_start.reserve(m.edge_count() + 1);
        for e in m.edges() {
            self.event_start.push(self.events.len() as u32);
            let h = m.edge_halfedge(e);
            let (a, b) = (self.corner(h), self.corner(m.next(h)));
            let count = (a[0] - b[0]).abs() + (a[1] - b[1]).abs();
            if count > MAX_CROSSINGS_PER_EDGE {
                return Err(QuadError::TooManyGridLines { edge: e, count });
            }
            let (pa, pb) = (self.position(m.tail(h)), self.position(m.head(h)));
            for (t, p, on) in edge_crossings(a, b) {
                let grid = on[0].is_some() && on[1].is_some();
                let position = std::array::from_fn(|i| pa[i] + t * (pb[i] - pa[i]));
                let node = self.add_node(position, grid, GridPointSource::Edge { edge: e, t });
                self.events.push(Event { node, p, on });
            }
        }
        self.event_start.push(self.events.len() as u32);
        Ok(())
    }

    /// The indices of edge `e`'s events in `events`.
    fn event_range(&self, e: EdgeId) -> std::ops::Range<usize> {
        self.event_start[e.idx()] as usize..self.event_start[e.idx() + 1] as usize
    }

    /// The slot of an event on `edge(h)` as seen from `face(h)`: 1 from the
    /// edge's own halfedge, 3 from its twin.
    fn edge_slot(&self, h: HalfedgeId) -> u32 {
        let m = self.map.mesh;
        if m.edge_halfedge(m.edge(h)) == h {
            1
        } else {
            3
        }
    }

    /// Event `k` (of `edge(h)`) in the chart of `face(h)`.
    fn event_in_chart_of(&self, k: usize, h: HalfedgeId) -> ([f64; 2], [Option<i64>; 2]) {
        let m = self.map.mesh;
        let (ev, e) = (&self.events[k], m.edge(h));
        if m.edge_halfedge(e) == h {
            (ev.p, ev.on)
        } else {
            transform_event(ev, &self.map.transition[e])
        }
    }

    /// Makes the vertices of every cluster joined by zero-length edges (in
    /// uv) one node: two input vertices the map sends to the same point (the
    /// ends of a short CAD edge rounded onto one grid point) are one quad
    /// vertex. Their outgoing halfedges get one counter-clockwise order, as
    /// around the vertex the edge collapse would leave (rotating past a
    /// zero-length edge continues around its other end), which gives the
    /// merged node its slots. Clusters on the boundary are left alone.
    fn merge_coincident_vertices(&mut self) {
        let m = self.map.mesh;
        let uv = &self.uv;
        let zero = |h: HalfedgeId| !m.is_boundary_halfedge(h) && uv[h.idx()] == uv[m.next(h).idx()];
        let mut parent: Vec<u32> = (0..m.vertex_count() as u32).collect();
        let mut any = false;
        for e in m.edges() {
            let h = m.edge_halfedge(e);
            if zero(h) && !m.is_boundary_edge(e) {
                super::topology::union(&mut parent, m.tail(h).0, m.head(h).0);
                any = true;
            }
        }
        if !any {
            return;
        }
        let mut members: HashMap<u32, Vec<VertexId>> = HashMap::new();
        for v in m.vertices() {
            members.entry(super::topology::find(&mut parent, v.0)).or_default().push(v);
        }
        for cluster in members.into_values().filter(|c| c.len() > 1) {
            let node = cluster.iter().map(|&v| self.vertex_node[v.idx()]).find(|&n| n != NONE);
            if node.is_none() || cluster.iter().any(|&v| m.is_boundary_vertex(v)) {
                continue;
            }
            let inside = |w: VertexId| cluster.contains(&w);
            // The next outgoing halfedge counter-clockwise around the cluster.
            let turn = |h: HalfedgeId| {
                let mut g = m.twin(m.prev(h));
                for _ in 0..m.halfedge_count() {
                    if !(inside(m.head(g)) && zero(g)) {
                        break;
                    }
                    g = m.twin(m.prev(m.twin(g)));
                }
                g
            };
            let Some(start) = cluster.iter().flat_map(|&v| m.outgoing(v)).find(|&h| !(inside(m.head(h)) && zero(h))) else {
                continue;
            };
            let (mut h, mut rank) = (start, 0u32);
            loop {
                self.outgoing_index[h.idx()] = rank;
                rank += 1;
                h = turn(h);
                if h == start || rank as usize > m.halfedge_count() {
                    break;
                }
            }
            for &v in &cluster {
                self.vertex_node[v.idx()] = node.unwrap_or(NONE);
            }
        }
    }

    /// Identifies the two sides of every *flat* triangle, one whose uv image
    /// has zero area. On raw CAD input these are common, not accidental:
    /// three consecutive vertices of a curved feature curve (a hole's rim,
    /// fanned) all lie on the curve's integer iso-line, and the two ends of a
    /// short edge are rounded onto one grid point. Left alone, an iso-line
    /// would run along both sides of the triangle, a double path whose ends
    /// branch and whose grid points exist twice, and the lines crossing it
    /// would end on one side and start again on the other: the face walks
    /// around it stay open and leave holes (QEx, Ebke et al. 2013, needs
    /// every triangle to have a proper uv image; a zero-area one has no
    /// inside, so its sides are one curve in the parameter plane). One edge
    /// is therefore *covered* by the rest of the triangle: the long edge by
    /// the two short ones and the middle vertex (a corner strictly between
    /// the other two), or, where one edge has zero length, one of the two
    /// coincident edges by the other. Every node of the covered edge is
    /// forwarded to the node at the same grid coordinates on the cover, in
    /// the slot the flat triangle has there ([`Self::resolve`]), and the
    /// covered edge carries no iso-line piece of its own
    /// ([`Self::along_edge_arcs`]).
    fn cover_flat_triangles(&mut self) {
        let m = self.map.mesh;
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            let c = hs.map(|h| self.corner(h));
            if cross(sub(c[1], c[0]), sub(c[2], c[0])) != 0.0 {
                continue;
            }
            // (covered halfedge, halfedges of the cover, middle corner)
            let between = |k: usize| {
                let (a, b) = (c[(k + 1) % 3], c[(k + 2) % 3]);
                let t = dot(sub(c[k], a), sub(b, a));
                t > 0.0 && t < dot(sub(b, a), sub(b, a))
            };
            let cover = if let Some(k) = (0..3).find(|&k| between(k)) {
                (hs[(k + 1) % 3], vec![hs[k], hs[(k + 2) % 3]], Some(hs[k]))
            } else if let Some(k) = (0..3).find(|&k| c[k] == c[(k + 1) % 3] && c[k] != c[(k + 2) % 3]) {
                let (one, other) = (hs[(k + 1) % 3], hs[(k + 2) % 3]);
                if self.covered[m.edge(one).idx()] {
                    (other, vec![one], None)
                } else {
                    (one, vec![other], None)
                }
            } else {
                continue;
            };
            self.cover(cover.0, &cover.1, cover.2);
        }
    }

    /// Covers `edge(covered)` by the halfedges `path` and the corner at
    /// `tail(middle)`, all of one flat triangle (see [`Self::cover_flat_triangles`]).
    /// Nothing is done when the edge is on the boundary, already covered, or
    /// a node of it has no single counterpart on the cover.
    fn cover(&mut self, covered: HalfedgeId, path: &[HalfedgeId], middle: Option<HalfedgeId>) {
        let m = self.map.mesh;
        let e = m.edge(covered);
        if self.covered[e.idx()] || m.is_boundary_edge(e) || path.iter().any(|&h| m.edge(h) == e) {
            return;
        }
        // Only a flat triangle between its neighbours is one curve: the face
        // across the covered edge must lie on the far side of it (the right
        // of the flat triangle's halfedge), as at a rim. One folded back onto
        // the cover's side makes the triangle part of a fold-over, which the
        // faces' orientations (`sigma` in `face_arcs`) handle instead
        // (covering there moved spot.obj's re-tessellated grid off the
        // surface). The cover's own neighbours are not asked: on raw CAD
        // maps with many folds, covering anyway still closes the rims.
        if !self.neighbour_on_the_right(covered) {
            return;
        }
        let mut points: Vec<([Option<i64>; 2], u32, u32)> = Vec::new();
        for &h in path {
            let side = self.edge_slot(h);
            for j in self.event_range(m.edge(h)) {
                points.push((self.event_in_chart_of(j, h).1, self.events[j].node, side));
            }
        }
        if let Some(h) = middle {
            let node = self.vertex_node[m.tail(h).idx()];
            if node != NONE {
                points.push((self.corner(h).map(integral), node, 2 * self.outgoing_index[h.idx()] + 1));
            }
        }
        let range = self.event_range(e);
        let mut targets = Vec::with_capacity(range.len());
        for j in range.clone() {
            let on = self.event_in_chart_of(j, covered).1;
            let mut same = points.iter().filter(|p| p.0 == on);
            match (same.next(), same.next()) {
                (Some(&(_, node, slot)), None) => targets.push((node, slot)),
                // All or nothing: a partly covered edge would keep half a double path.
                _ => return,
            }
        }
        for (j, target) in range.zip(targets) {
            self.forward[self.events[j].node as usize] = Some(target);
        }
        self.covered[e.idx()] = true;
    }

    /// Whether the corner of `face(twin(h))` opposite the edge lies strictly
    /// to the right of `h` in the chart of `face(h)` (boundary: true).
    fn neighbour_on_the_right(&self, h: HalfedgeId) -> bool {
        let m = self.map.mesh;
        let t = m.twin(h);
        if m.is_boundary_halfedge(t) {
            return true;
        }
        let e = m.edge(h);
        // The edge's transition maps the chart of face(edge_halfedge(e)) to the other face's.
        let to_here = if m.edge_halfedge(e) == h { self.map.transition[e].inverse() } else { self.map.transition[e] };
        let opposite = to_here.apply(self.corner(m.prev(t)));
        let (a, b) = (self.corner(h), self.corner(m.next(h)));
        cross(sub(b, a), sub(opposite, a)) < 0.0
    }

    /// The node and slot an end at `(node, slot)` really belongs to: a node
    /// of a covered edge is forwarded to its cover (possibly covered in turn).
    fn resolve(&self, mut node: u32, mut slot: u32) -> (u32, u32) {
        for _ in 0..self.nodes.len() {
            match self.forward[node as usize] {
                Some(next) => (node, slot) = next,
                None => break,
            }
        }
        (node, slot)
    }

    /// The nodes on the boundary of face `hs` (its halfedges), in its chart.
    fn boundary_points(&mut self, hs: [HalfedgeId; 3], out: &mut Vec<BoundaryPoint>) {
        let m = self.map.mesh;
        out.clear();
        for (k, &h) in hs.iter().enumerate() {
            let c = self.corner(h);
            let reference = sub(self.corner(hs[(k + 1) % 3]), c);
            let node = self.vertex_node[m.tail(h).idx()];
            if node != NONE {
                let on = c.map(integral);
                if on.iter().any(Option::is_some) {
                    let slot = 2 * self.outgoing_index[h.idx()] + 1;
                    out.push(BoundaryPoint { node, p: c, on, slot, reference });
                }
            }
            let e = m.edge(h);
            let side = self.edge_slot(h);
            for k in self.event_range(e) {
                let (p, on) = self.event_in_chart_of(k, h);
                out.push(BoundaryPoint { node: self.events[k].node, p, on, slot: side, reference });
            }
        }
    }

    /// The iso-line pieces inside every face, with the face's interior grid points.
    fn face_arcs(&mut self) {
        let m = self.map.mesh;
        let mut bps = Vec::new();
        let mut interior: HashMap<[i64; 2], u32> = HashMap::new();
        for f in m.faces() {
            let hs = m.face_halfedges(f);
            let c = hs.map(|h| self.corner(h));
            let area = cross(sub(c[1], c[0]), sub(c[2], c[0]));
            let sigma = if area < 0.0 {
                self.defects.flipped_triangles += 1;
                -1.0
            } else {
                if area == 0.0 {
                    self.defects.degenerate_triangles += 1;
                    continue;
                }
                1.0
            };
            self.boundary_points(hs, &mut bps);
            interior.clear();
            for axis in 0..2 {
                let o = 1 - axis;
                let lo = c.iter().map(|p| p[axis]).fold(f64::INFINITY, f64::min);
                let hi = c.iter().map(|p| p[axis]).fold(f64::NEG_INFINITY, f64::max);
                let mut i = lo.floor() as i64 + 1;
                while (i as f64) < hi {
                    let mut on_line = bps.iter().filter(|bp| bp.on[axis] == Some(i));
                    let (Some(&p0), Some(&p1), None) = (on_line.next(), on_line.next(), on_line.next()) else {
                        self.defects.inconsistent_lines += 1;
                        i += 1;
                        continue;
                    };
                    let (p0, p1) = if p0.p[o] <= p1.p[o] { (p0, p1) } else { (p1, p0) };
                    let mut up = [0.0; 2];
                    up[o] = 1.0;
                    let down = [-up[0], -up[1]];
                    let mut prev = (p0.node, p0.slot, surface_angle(p0.reference, up, sigma));
                    let mut j = p0.p[o].floor() as i64 + 1;
                    while (j as f64) < p1.p[o] {
                        let mut g = [0i64; 2];
                        g[axis] = i;
                        g[o] = j;
                        let node = match interior.get(&g) {
                            Some(&n) => n,
                            None => {
                                let n = self.face_node(f, hs, c, [g[0] as f64, g[1] as f64]);
                                interior.insert(g, n);
                                n
                            }
                        };
                        self.add_arc(prev, (node, 0, surface_angle([1.0, 0.0], down, sigma)), NONE, 2);
                        prev = (node, 0, surface_angle([1.0, 0.0], up, sigma));
                        j += 1;
                    }
                    self.add_arc(prev, (p1.node, p1.slot, surface_angle(p1.reference, down, sigma)), NONE, 2);
                    i += 1;
                }
            }
        }
    }

    /// A grid point inside face `f` at chart point `p`, pulled back barycentrically.
    fn face_node(&mut self, f: FaceId, hs: [HalfedgeId; 3], c: [[f64; 2]; 3], p: [f64; 2]) -> u32 {
        let m = self.map.mesh;
        let area = cross(sub(c[1], c[0]), sub(c[2], c[0]));
        let l1 = cross(sub(c[2], c[0]), sub(p, c[0])) / -area;
        let l2 = cross(sub(c[1], c[0]), sub(p, c[0])) / area;
        let l = [1.0 - l1 - l2, l1, l2];
        let x = hs.map(|h| self.position(m.tail(h)));
        let position = std::array::from_fn(|i| l[0] * x[0][i] + l[1] * x[1][i] + l[2] * x[2][i]);
        self.add_node(position, true, GridPointSource::Face { face: f, uv: p })
    }

    /// Iso-line pieces lying on input edges (boundary, feature and other
    /// edges whose both ends are on the same iso-line), from tail to head.
    fn along_edge_arcs(&mut self) {
        let m = self.map.mesh;
        for e in m.edges() {
            let h = m.edge_halfedge(e);
            let (a, b) = (self.corner(h), self.corner(m.next(h)));
            let on_line = (0..2).filter(|&ax| a[ax] == b[ax] && integral(a[ax]).is_some()).count();
            if on_line != 1 || self.covered[e.idx()] {
                continue;
            }
            let (tail, head) = (self.vertex_node[m.tail(h).idx()], self.vertex_node[m.head(h).idx()]);
            if tail == NONE || head == NONE {
                self.defects.inconsistent_vertices += 1;
                continue;
            }
            if tail == head {
                // A zero-length edge inside a merged cluster.
                continue;
            }
            let outside_side = if m.is_boundary_edge(e) { 1 } else { 2 };
            let mut prev = (tail, 2 * self.outgoing_index[h.idx()], 0.0);
            for k in self.event_range(e) {
                let node = self.events[k].node;
                self.add_arc(prev, (node, 2, 0.0), e.0, outside_side);
                prev = (node, 0, 0.0);
            }
            let twin = m.twin(h);
            self.add_arc(prev, (head, 2 * self.outgoing_index[twin.idx()], 0.0), e.0, outside_side);
        }
    }

    /// Glues arcs into quad edges at non-grid nodes, walks the faces, and
    /// numbers the grid points that carry an edge.
    fn finish(mut self) -> Extraction {
        let node_count = self.nodes.len();
        self.ends.sort_by(|x, y| (x.node, x.slot).cmp(&(y.node, y.slot)).then(x.angle.total_cmp(&y.angle)));
        let mut start = vec![0u32; node_count + 1];
        for e in &self.ends {
            start[e.node as usize + 1] += 1;
        }
        for i in 0..node_count {
            start[i + 1] += start[i];
        }
        let mut arc_end = vec![[0u32; 2]; self.arcs.len()];
        for (g, e) in self.ends.iter().enumerate() {
            arc_end[e.arc as usize][e.side as usize] = g as u32;
        }
        for n in 0..node_count {
            let degree = start[n + 1] - start[n];
            if self.forward[n].is_some() {
                continue;
            }
            if self.nodes[n].grid && degree == 0 {
                self.defects.isolated_grid_points += 1;
            }
            if !self.nodes[n].grid && degree == 1 {
                self.defects.dangling_lines += 1;
            }
            if !self.nodes[n].grid && degree > 2 {
                self.defects.branching_points += 1;
            }
        }

        // Dart twins: from a grid end along the chain to the grid end it reaches.
        let mut twin = vec![NONE; self.ends.len()];
        for (g, t) in twin.iter_mut().enumerate() {
            if self.nodes[self.ends[g].node as usize].grid {
                *t = self.walk_chain(g as u32, &start, &arc_end);
            }
        }

        let mut index = vec![NONE; node_count];
        let mut positions = Vec::new();
        let mut sources = Vec::new();
        for n in 0..node_count {
            if self.nodes[n].grid && start[n + 1] > start[n] {
                index[n] = positions.len() as u32;
                positions.push(self.nodes[n].position);
                sources.push(self.nodes[n].source);
            }
        }

        let mut along_input_edges = Vec::new();
        for (g, &t) in twin.iter().enumerate() {
            if t != NONE && (g as u32) < t {
                let along = self.arcs[self.ends[g].arc as usize].along;
                if along != NONE {
                    let (a, b) = (self.ends[g].node as usize, self.ends[t as usize].node as usize);
                    along_input_edges.push(([index[a], index[b]], EdgeId(along)));
                }
            }
        }

        let mut quads = Vec::new();
        let mut polygons = Vec::new();
        let mut visited = vec![false; self.ends.len()];
        let mut face = Vec::new();
        for s in 0..self.ends.len() {
            if visited[s] || twin[s] == NONE {
                continue;
            }
            face.clear();
            let (mut g, mut open, mut outside) = (s, false, false);
            loop {
                visited[g] = true;
                face.push(index[self.ends[g].node as usize]);
                let arc = self.arcs[self.ends[g].arc as usize];
                outside |= arc.outside_side == self.ends[g].side;
                let t = twin[g];
                if t == NONE {
                    open = true;
                    break;
                }
                let n = self.ends[t as usize].node as usize;
                let (lo, degree) = (start[n], start[n + 1] - start[n]);
                // Arriving at n through end t, the face on our left continues
                // along the end just before t in counter-clockwise order.
                g = (lo + (t - lo + degree - 1) % degree) as usize;
                if g == s {
                    break;
                }
                if visited[g] {
                    open = true;
                    break;
                }
            }
            if open {
                self.defects.open_faces += 1;
            } else if outside {
                // A boundary loop of the surface, not a face.
            } else if face.len() == 4 {
                quads.push([face[0], face[1], face[2], face[3]]);
            } else {
                polygons.push(face.clone());
            }
        }
        self.defects.non_quads = polygons.len();
        let m = self.map.mesh;
        let input_topology = super::TargetTopology {
            euler_characteristic: m.vertex_count() as i64 - m.edge_count() as i64 + m.face_count() as i64,
            boundary_loops: m.boundary_loops().len(),
        };
        Extraction {
            mesh: QuadMesh { positions, quads, polygons },
            sources,
            along_input_edges,
            defects: self.defects,
            input_topology,
        }
    }

    /// Follows the chain of arcs leaving end `g` through non-grid nodes (each
    /// with exactly two ends) to the grid end it arrives at; NONE when the
    /// chain dangles or branches.
    fn walk_chain(&self, g: u32, start: &[u32], arc_end: &[[u32; 2]]) -> u32 {
        let mut current = g as usize;
        for _ in 0..=self.arcs.len() {
            let end = self.ends[current];
            let other = arc_end[end.arc as usize][1 - end.side as usize];
            let n = self.ends[other as usize].node as usize;
            if self.nodes[n].grid {
                return other;
            }
            if start[n + 1] - start[n] != 2 {
                return NONE;
            }
            current = if start[n] == other { start[n] as usize + 1 } else { start[n] as usize };
        }
        NONE
    }
}

/// An edge event seen from the edge's second face.
fn transform_event(ev: &Event, t: &Transition) -> ([f64; 2], [Option<i64>; 2]) {
    let mut p = t.apply(ev.p);
    let swapped = t.rotation % 2 == 1;
    let mut on = [None; 2];
    for ax in 0..2 {
        let source = if swapped { 1 - ax } else { ax };
        if ev.on[source].is_some() {
            p[ax] = p[ax].round();
            on[ax] = Some(p[ax] as i64);
        }
    }
    (p, on)
}

/// The iso-line crossings strictly inside segment `a`–`b` (a chart edge), as
/// `(t, point, integer coordinates)` sorted by `t`. A crossing within
/// [`SNAP`] of a grid point is that grid point; a line carrying a grid point
/// crosses the segment nowhere else (a straight segment crosses a straight
/// line once), which keeps the classification consistent when one line meets
/// the segment at a grazing angle.
fn edge_crossings(a: [f64; 2], b: [f64; 2]) -> Vec<(f64, [f64; 2], [Option<i64>; 2])> {
    let mut grid: Vec<[i64; 2]> = Vec::new();
    let mut lines: Vec<(f64, [f64; 2], usize, i64)> = Vec::new();
    let along = a[0] == b[0] || a[1] == b[1];
    for axis in 0..2 {
        let o = 1 - axis;
        let (lo, hi) = (a[axis].min(b[axis]), a[axis].max(b[axis]));
        let mut i = lo.floor() as i64 + 1;
        while (i as f64) < hi {
            let t = (i as f64 - a[axis]) / (b[axis] - a[axis]);
            let other = a[o] + t * (b[o] - a[o]);
            if (other - other.round()).abs() <= SNAP {
                let mut g = [0i64; 2];
                g[axis] = i;
                g[o] = other.round() as i64;
                // Off an iso-line, a second grid point on the same line
                // would be a second crossing of that line: keep the first.
                let taken = grid.iter().any(|q| if along { q == &g } else { q[0] == g[0] || q[1] == g[1] });
                if !taken {
                    grid.push(g);
                }
            } else {
                let mut p = [0.0; 2];
                p[axis] = i as f64;
                p[o] = other;
                lines.push((t, p, axis, i));
            }
            i += 1;
        }
    }
    lines.retain(|&(_, _, axis, i)| !grid.iter().any(|g| g[axis] == i));
    let d = sub(b, a);
    let len2 = dot(d, d);
    let mut out: Vec<(f64, [f64; 2], [Option<i64>; 2])> = grid
        .iter()
        .map(|g| {
            let p = [g[0] as f64, g[1] as f64];
            let t = (dot(sub(p, a), d) / len2).clamp(0.0, 1.0);
            (t, p, [Some(g[0]), Some(g[1])])
        })
        .collect();
    for (t, p, axis, i) in lines {
        let mut on = [None; 2];
        on[axis] = Some(i);
        out.push((t, p, on));
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::HalfedgeData;

    /// The extraction of the unit square's own 4×4 grid (every quad vertex an
    /// input vertex, the boundary a feature) with vertex (1, 1) dragged
    /// towards the corner (0, 0), which makes the corner quad bad. The corner
    /// has two feature quad edges, like a vertex inside a feature line, but
    /// as an input corner it must not slide along either of them.
    #[test]
    fn relaxation_keeps_feature_corners_in_place() {
        use crate::mesh::{shapes, SurfaceMesh};
        let input = SurfaceMesh::new(&shapes::square_grid(4)).unwrap();
        let v = |x: u32, y: u32| y * 5 + x;
        let mut positions: Vec<[f64; 3]> = input.positions().as_slice().iter().map(|p| [p.x, p.y, p.z]).collect();
        positions[v(1, 1) as usize] = [0.02, 0.03, 0.0];
        let quads = (0..16).map(|c| (c % 4, c / 4)).map(|(x, y)| [v(x, y), v(x + 1, y), v(x + 1, y + 1), v(x, y + 1)]).collect();
        let boundary = EdgeData::from_vec(input.edges().map(|e| input.is_boundary_edge(e)).collect());
        let along_input_edges = input
            .edges()
            .filter(|&e| boundary[e])
            .map(|e| (input.edge_vertices(e).map(|w| w.0), e))
            .collect();
        let mut extraction = Extraction {
            mesh: QuadMesh { positions, quads, polygons: Vec::new() },
            sources: (0..25).map(|i| GridPointSource::Vertex { vertex: VertexId(i) }).collect(),
            along_input_edges,
            defects: ExtractionDefects::default(),
            input_topology: crate::quad::TargetTopology { euler_characteristic: 1, boundary_loops: 1 },
        };
        extraction.relax_bad_quads(&input, &boundary, &[VertexId(v(0, 0))]);
        assert!(extraction.defects.relaxation.moves > 0, "{:?}", extraction.defects.relaxation);
        assert_eq!(extraction.mesh.positions[v(0, 0) as usize], [0.0, 0.0, 0.0], "the corner stays");
    }

    #[test]
    fn transitions_compose_with_their_inverse() {
        for k in 0..4 {
            let t = Transition { rotation: k, translation: [3.0, -2.0] };
            let p = [0.3, 1.7];
            let q = t.inverse().apply(t.apply(p));
            assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12, "k = {k}");
        }
        let quarter = Transition { rotation: 1, translation: [0.0, 0.0] };
        assert_eq!(quarter.rotate([1.0, 0.0]), [0.0, 1.0]);
    }

    #[test]
    fn crossings_of_a_diagonal_are_grid_points_only() {
        // (0.5, 0.5) → (2.5, 2.5) passes through (1,1) and (2,2) and nothing else.
        let c = edge_crossings([0.5, 0.5], [2.5, 2.5]);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].2, [Some(1), Some(1)]);
        assert_eq!(c[1].2, [Some(2), Some(2)]);
        assert!((c[0].0 - 0.25).abs() < 1e-12);
    }

    #[test]
    fn crossings_are_sorted_and_classified() {
        // (0.2, 0.1) → (2.2, 0.6): crosses u = 1 and u = 2, no v line.
        let c = edge_crossings([0.2, 0.1], [2.2, 0.6]);
        assert_eq!(c.iter().map(|x| x.2).collect::<Vec<_>>(), vec![[Some(1), None], [Some(2), None]]);
        assert!(c[0].0 < c[1].0);
        // Along the iso-line u = 1 from v = 0.5 to 3.5: grid points (1,1), (1,2), (1,3).
        let c = edge_crossings([1.0, 0.5], [1.0, 3.5]);
        assert_eq!(c.len(), 3);
        assert!(c.iter().all(|x| x.2[0] == Some(1) && x.2[1].is_some()));
    }

    #[test]
    fn a_grazing_line_is_one_grid_point() {
        // Nearly vertical segment grazing (1, 1): v = 1 crossing is 1e-9 from u = 1.
        let c = edge_crossings([1.0 - 1e-9, 0.5], [1.0 + 1e-7, 1.5]);
        let grid: Vec<_> = c.iter().filter(|x| x.2[0].is_some() && x.2[1].is_some()).collect();
        assert_eq!(grid.len(), 1);
        assert_eq!(c.len(), 1, "no separate crossing of u = 1 or v = 1");
    }

    /// Extracts from the map that sends input vertex `i` to `uv[i]` (no
    /// seams, every transition the identity).
    fn extract_planar(positions: &[[f64; 3]], uv: &[[f64; 2]], triangles: Vec<[u32; 3]>) -> Extraction {
        use crate::mesh::{IndexedMesh, SurfaceMesh};
        let mesh = SurfaceMesh::new(&IndexedMesh { positions: positions.to_vec(), triangles }).expect("a valid test mesh");
        let corners = HalfedgeData::from_vec(mesh.halfedges().map(|h| uv[mesh.tail(h).idx()]).collect());
        let transition = EdgeData::filled(mesh.edge_count(), Transition::IDENTITY);
        let map = GridMap { mesh: mesh.connectivity(), positions: mesh.positions(), uv: &corners, transition: &transition };
        extract(&map).expect("a valid grid map")
    }

    /// The square [0, 3]² with the iso-line u = 1 running through a flat
    /// triangle P, Q, M: all three corners on u = 1 (a fanned rim's three
    /// consecutive vertices on their feature line), M between P and Q, so
    /// the line runs both along P–Q and along P–M–Q. The grid points (1, 1)
    /// and (1, 2) must be found once and every face closed: the 3 × 3 grid.
    #[test]
    fn a_flat_triangle_on_an_iso_line_is_one_line() {
        let uv = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0], [1.0, 0.0], [1.0, 3.0], [1.0, 1.5]];
        let mut positions: Vec<[f64; 3]> = uv.iter().map(|p| [p[0], p[1], 0.0]).collect();
        positions[6] = [0.8, 1.5, 0.0];
        let [a, b, c, d, p, q, m] = [0, 1, 2, 3, 4, 5, 6];
        let triangles = vec![[p, b, c], [p, c, q], [p, q, m], [a, p, m], [a, m, d], [d, m, q]];
        let result = extract_planar(&positions, &uv, triangles);
        assert_eq!((result.defects.open_faces, result.defects.branching_points), (0, 0), "{:?}", result.defects);
        assert_eq!((result.mesh.positions.len(), result.mesh.quads.len()), (16, 9));
        assert!(result.mesh.polygons.is_empty(), "{:?}", result.mesh.polygons);
        let t = super::super::poly_topology(16, result.mesh.faces());
        assert!(t.is_oriented_manifold());
        assert_eq!((t.euler_characteristic, t.boundary_loops), (1, 1));
    }

    /// The same square with a short input edge M–N whose two ends the map
    /// sends to one grid point (1, 1), inside the surface: the two flat
    /// triangles on M–N collapse, M and N are one quad vertex, and the
    /// coincident edges to the third corners are one line each.
    #[test]
    fn the_ends_of_a_zero_length_edge_are_one_grid_point() {
        let uv = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0], [1.0, 1.0], [1.0, 1.0], [2.5, 0.5], [0.5, 2.5]];
        let mut positions: Vec<[f64; 3]> = uv.iter().map(|p| [p[0], p[1], 0.0]).collect();
        positions[5] = [1.2, 1.2, 0.0];
        let [a, b, c, d, m, n, r, s] = [0, 1, 2, 3, 4, 5, 6, 7];
        // M–N with R on its right and S on its left; each of M, N fanned to the square's corners.
        let triangles = vec![[m, r, n], [m, n, s], [a, b, r], [a, r, m], [b, c, r], [r, c, n], [n, c, s], [c, d, s], [s, d, m], [d, a, m]];
        let result = extract_planar(&positions, &uv, triangles);
        assert_eq!(result.defects.open_faces, 0, "{:?}", result.defects);
        assert_eq!((result.mesh.positions.len(), result.mesh.quads.len()), (16, 9), "{:?}", result.mesh);
        let t = super::super::poly_topology(16, result.mesh.faces());
        assert!(t.is_oriented_manifold());
        assert_eq!((t.euler_characteristic, t.boundary_loops), (1, 1));
    }
}
