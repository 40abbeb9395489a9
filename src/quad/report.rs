//! The quality report of an extracted quad mesh against its input (issue 6
//! acceptance metrics): counts, irregular vertices, element quality (scaled
//! Jacobian, corner angles, aspect ratio), orientation against the input
//! normals, two-sided Hausdorff distance and feature preservation.
//!
//! Every metric is a small function on one quad (or one point set), so each
//! can be checked on hand-made quads; [`quality_report`] assembles them.

use super::spatial::PrimitiveGrid;
use super::topology::{poly_topology, PolyTopology};
use super::QuadMesh;
use crate::mesh::{EdgeId, FaceData, SurfaceMesh, Vec3};
use serde::Serialize;
use std::collections::{BTreeMap, HashSet};

/// Feature samples must lie this close to a quad edge, relative to the
/// input's bounding-box diagonal (issue 6: 0.5 %).
pub const FEATURE_TOLERANCE: f64 = 0.005;

/// Min, mean, first percentile and max of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// Smallest value (0 when empty).
    pub min: f64,
    /// 1st percentile: the value below which 1 % of the sample lies.
    pub p01: f64,
    /// Mean value.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

/// Summarizes `values` (reordered in place). NaNs sort last.
pub fn summarize(values: &mut [f64]) -> Summary {
    if values.is_empty() {
        return Summary::default();
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Summary {
        count: n,
        min: values[0],
        p01: values[(n - 1) / 100],
        mean: values.iter().sum::<f64>() / n as f64,
        max: values[n - 1],
    }
}

/// Two-sided Hausdorff distance between two surfaces, from point samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct HausdorffDistance {
    /// max over quad-mesh samples of the distance to the input.
    pub quad_to_input: f64,
    /// max over input samples of the distance to the quad mesh.
    pub input_to_quad: f64,
    /// The larger of the two.
    pub two_sided: f64,
    /// `two_sided` divided by the input's bounding-box diagonal.
    pub relative: f64,
    /// Mean of both sample sets' distances, relative to the diagonal.
    pub mean_relative: f64,
}

/// Fraction of feature samples near a quad edge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FeaturePreservation {
    /// Points sampled along the input's feature edges.
    pub samples: usize,
    /// Samples within the tolerance of a quad-mesh edge.
    pub within: usize,
    /// `within / samples` (1 when there are no features).
    pub fraction: f64,
    /// The tolerance used, absolute.
    pub tolerance: f64,
    /// Largest sample distance relative to the diagonal.
    pub max_relative: f64,
}

/// The quality report; see the [module docs](self).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct QualityReport {
    /// Vertices used by a face.
    pub vertices: usize,
    /// All faces.
    pub faces: usize,
    /// Quadrilaterals.
    pub quads: usize,
    /// Faces that are not quadrilaterals.
    pub non_quads: usize,
    /// Manifoldness, orientation, boundary loops, genus.
    pub topology: PolyTopology,
    /// Interior vertices by number of incident faces, valence 4 left out.
    pub irregular_interior: BTreeMap<usize, usize>,
    /// Boundary vertices by number of incident faces, valence 2 left out.
    pub irregular_boundary: BTreeMap<usize, usize>,
    /// Per quad: the smallest corner's scaled Jacobian.
    pub scaled_jacobian: Summary,
    /// Per corner: |angle − 90°|, degrees.
    pub angle_deviation_deg: Summary,
    /// Per quad: longest over shortest edge.
    pub aspect_ratio: Summary,
    /// Boundary vertices lying on another boundary edge (to 1e-9 of the
    /// diagonal): a vertex of one face in the middle of another's edge.
    pub t_junctions: usize,
    /// Quads whose normal points against the nearest input face's normal.
    pub flipped_quads: usize,
    /// Distance between the quad mesh and the input.
    pub hausdorff: HausdorffDistance,
    /// Feature edges followed by quad edges.
    pub feature_preservation: FeaturePreservation,
    /// The input's bounding-box diagonal (the length unit of the relative numbers).
    pub bbox_diagonal: f64,
}

fn to_vec3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The quad's unit normal by Newell's method (the area vector of the
/// polygon, well defined for non-planar quads); zero for a degenerate quad.
pub fn quad_normal(p: &[Vec3; 4]) -> Vec3 {
    let mut n = Vec3::zeros();
    for i in 0..4 {
        n += p[i].cross(&p[(i + 1) % 4]);
    }
    let len = n.norm();
    if len > 0.0 {
        n / len
    } else {
        n
    }
}

/// Scaled Jacobian of a quad: the minimum over its corners of
/// `n · (e₁ × e₂) / (|e₁| |e₂|)`, with `e₁`, `e₂` the corner's edges (to the
/// next and previous vertex) and `n` the [`quad_normal`]. 1 for a square,
/// ≤ 0 at a reflex or folded corner.
pub fn scaled_jacobian(p: &[Vec3; 4]) -> f64 {
    let n = quad_normal(p);
    (0..4)
        .map(|i| {
            let (e1, e2) = (p[(i + 1) % 4] - p[i], p[(i + 3) % 4] - p[i]);
            let scale = e1.norm() * e2.norm();
            if scale > 0.0 {
                n.dot(&e1.cross(&e2)) / scale
            } else {
                -1.0
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// |corner angle − 90°| at each of the four corners, degrees.
pub fn corner_angle_deviations(p: &[Vec3; 4]) -> [f64; 4] {
    std::array::from_fn(|i| {
        let (e1, e2) = (p[(i + 1) % 4] - p[i], p[(i + 3) % 4] - p[i]);
        let angle = e1.angle(&e2).to_degrees();
        (angle - 90.0).abs()
    })
}

/// Longest edge over shortest edge (infinite for a zero-length edge).
pub fn aspect_ratio(p: &[Vec3; 4]) -> f64 {
    let lengths: Vec<f64> = (0..4).map(|i| (p[(i + 1) % 4] - p[i]).norm()).collect();
    let (lo, hi) = lengths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// The quad mesh's faces as triangles (quads split along 0–2, polygons as fans).
fn quad_triangles(quad: &QuadMesh) -> Vec<[Vec3; 3]> {
    let mut out = Vec::with_capacity(2 * quad.face_count());
    for f in quad.faces() {
        for i in 1..f.len().saturating_sub(1) {
            out.push([f[0], f[i], f[i + 1]].map(|v| to_vec3(quad.positions[v as usize])));
        }
    }
    out
}

/// Sample points of the quad mesh: vertices, edge midpoints, face centroids.
fn samples<'a>(positions: &[Vec3], faces: impl Iterator<Item = &'a [u32]>) -> Vec<Vec3> {
    let mut out: Vec<Vec3> = positions.to_vec();
    for f in faces {
        let n = f.len();
        let mut centroid = Vec3::zeros();
        for i in 0..n {
            let (a, b) = (positions[f[i] as usize], positions[f[(i + 1) % n] as usize]);
            out.push((a + b) / 2.0);
            centroid += a;
        }
        out.push(centroid / n as f64);
    }
    out
}

/// Largest and mean distance from `points` to the surface in `grid`.
fn directed_distance(points: &[Vec3], grid: &PrimitiveGrid) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0;
    for p in points {
        let d = grid.closest(p).map_or(f64::INFINITY, |c| c.distance);
        max = max.max(d);
        sum += d;
    }
    (max, sum / points.len().max(1) as f64)
}

/// Two-sided sampled Hausdorff distance between `quad` and `input`.
pub fn hausdorff_distance(quad: &QuadMesh, input: &SurfaceMesh) -> HausdorffDistance {
    let diagonal = input.bbox_diagonal();
    let input_grid = input_grid(input);
    let quad_positions: Vec<Vec3> = quad.positions.iter().map(|&p| to_vec3(p)).collect();
    let quad_samples = samples(&quad_positions, quad.faces());
    hausdorff_with(&quad_samples, &input_grid, quad, input, diagonal)
}

fn hausdorff_with(
    quad_samples: &[Vec3],
    input_grid: &PrimitiveGrid,
    quad: &QuadMesh,
    input: &SurfaceMesh,
    diagonal: f64,
) -> HausdorffDistance {
    let (forward, forward_mean) = directed_distance(quad_samples, input_grid);
    let (at_vertices, at_centroids) = input_sample_distances(quad, input);
    let input_samples = at_vertices.len() + at_centroids.len();
    let backward = at_vertices.iter().chain(&at_centroids).fold(0.0f64, |m, &d| m.max(d));
    let backward_sum: f64 = at_vertices.iter().chain(&at_centroids).sum();
    let two_sided = forward.max(backward);
    let n = (quad_samples.len() + input_samples).max(1) as f64;
    let mean = (forward_mean * quad_samples.len() as f64 + backward_sum) / n;
    HausdorffDistance {
        quad_to_input: forward,
        input_to_quad: backward,
        two_sided,
        relative: two_sided / diagonal,
        mean_relative: mean / diagonal,
    }
}

/// Distances from the input's samples to `quad`: at every vertex, and at
/// every face centroid (edge midpoints would double the queries and add
/// little on a triangle mesh).
fn input_sample_distances(quad: &QuadMesh, input: &SurfaceMesh) -> (Vec<f64>, Vec<f64>) {
    let quad_grid = PrimitiveGrid::triangles(quad_triangles(quad));
    let distance = |q: &Vec3| quad_grid.closest(q).map_or(f64::INFINITY, |c| c.distance);
    let p = input.positions();
    let at_vertices = p.as_slice().iter().map(distance).collect();
    let at_centroids = input
        .faces()
        .map(|f| {
            let [a, b, c] = input.face_vertices(f).map(|v| p[v]);
            distance(&((a + b + c) / 3.0))
        })
        .collect();
    (at_vertices, at_centroids)
}

/// How far each input face lies from `quad`: the largest distance of its
/// centroid and its corners (the input side of the Hausdorff distance, per
/// face), which says where [`crate::param::sizing`] should refine.
pub fn input_face_distances(quad: &QuadMesh, input: &SurfaceMesh) -> FaceData<f64> {
    let (at_vertices, at_centroids) = input_sample_distances(quad, input);
    FaceData::from_vec(
        input
            .faces()
            .map(|f| input.face_vertices(f).iter().fold(at_centroids[f.idx()], |m, v| m.max(at_vertices[v.idx()])))
            .collect(),
    )
}

/// The closest-point grid over the input's faces (indices are face ids).
pub(super) fn input_grid(input: &SurfaceMesh) -> PrimitiveGrid {
    let p = input.positions();
    PrimitiveGrid::triangles(input.faces().map(|f| input.face_vertices(f).map(|v| p[v])).collect())
}

/// Samples four points on each feature edge and counts those within
/// `tolerance` of an edge of `quad`.
pub fn feature_preservation(
    quad: &QuadMesh,
    input: &SurfaceMesh,
    features: &[EdgeId],
    tolerance: f64,
) -> FeaturePreservation {
    let diagonal = input.bbox_diagonal();
    let mut edges = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let segments: Vec<[Vec3; 2]> = edges
        .iter()
        .map(|&(a, b)| [to_vec3(quad.positions[a as usize]), to_vec3(quad.positions[b as usize])])
        .collect();
    let grid = PrimitiveGrid::segments(segments);
    let p = input.positions();
    let (mut samples, mut within, mut max) = (0, 0, 0.0f64);
    for &e in features {
        let [a, b] = input.edge_vertices(e).map(|v| p[v]);
        for t in [0.125, 0.375, 0.625, 0.875] {
            let q = a + (b - a) * t;
            let d = grid.closest(&q).map_or(f64::INFINITY, |c| c.distance);
            samples += 1;
            within += usize::from(d <= tolerance);
            max = max.max(d);
        }
    }
    FeaturePreservation {
        samples,
        within,
        fraction: if samples == 0 { 1.0 } else { within as f64 / samples as f64 },
        tolerance,
        max_relative: max / diagonal,
    }
}

/// Boundary vertices of `quad` that lie on a boundary edge they are not an
/// end of (within `tolerance`): T-junctions, which topology alone shows only
/// as extra boundary.
pub fn t_junctions(quad: &QuadMesh, tolerance: f64) -> usize {
    let mut directed = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            directed.insert((f[i], f[(i + 1) % f.len()]));
        }
    }
    let boundary: Vec<(u32, u32)> = directed.iter().copied().filter(|&(a, b)| !directed.contains(&(b, a))).collect();
    let p = |v: u32| to_vec3(quad.positions[v as usize]);
    let grid = PrimitiveGrid::segments(boundary.iter().map(|&(a, b)| [p(a), p(b)]).collect());
    let mut vertices: Vec<u32> = boundary.iter().flat_map(|&(a, b)| [a, b]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
        .iter()
        .filter(|&&v| {
            grid.within(&p(v), tolerance).iter().any(|&k| {
                let (a, b) = boundary[k];
                a != v && b != v && (p(a) - p(v)).norm() > tolerance && (p(b) - p(v)).norm() > tolerance
            })
        })
        .count()
}

/// Vertices by number of incident faces, interior and boundary apart.
fn valences(quad: &QuadMesh) -> (BTreeMap<usize, usize>, BTreeMap<usize, usize>) {
    let n = quad.positions.len();
    let mut count = vec![0usize; n];
    let mut directed = HashSet::new();
    for f in quad.faces() {
        for i in 0..f.len() {
            count[f[i] as usize] += 1;
            directed.insert((f[i], f[(i + 1) % f.len()]));
        }
    }
    let mut boundary = vec![false; n];
    for &(a, b) in &directed {
        if !directed.contains(&(b, a)) {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
        }
    }
    let (mut interior_map, mut boundary_map) = (BTreeMap::new(), BTreeMap::new());
    for v in 0..n {
        match (boundary[v], count[v]) {
            (_, 0) | (false, 4) | (true, 2) => {}
            (false, c) => *interior_map.entry(c).or_insert(0) += 1,
            (true, c) => *boundary_map.entry(c).or_insert(0) += 1,
        }
    }
    (interior_map, boundary_map)
}

/// The full report of `quad` against `input`, whose feature edges are
/// `features`. O((V + F) · cost of a closest-point query).
pub fn quality_report(quad: &QuadMesh, input: &SurfaceMesh, features: &[EdgeId]) -> QualityReport {
    let diagonal = input.bbox_diagonal();
    let topology = poly_topology(quad.positions.len(), quad.faces());
    let (irregular_interior, irregular_boundary) = valences(quad);
    let input_grid = input_grid(input);
    let normals = input.face_normals();
    let (mut jacobians, mut angles, mut aspects) = (Vec::new(), Vec::new(), Vec::new());
    let mut flipped_quads = 0;
    for q in &quad.quads {
        let p = q.map(|v| to_vec3(quad.positions[v as usize]));
        jacobians.push(scaled_jacobian(&p));
        angles.extend(corner_angle_deviations(&p));
        aspects.push(aspect_ratio(&p));
        let centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        if let Some(c) = input_grid.closest(&centre) {
            if quad_normal(&p).dot(&normals.as_slice()[c.index]) < 0.0 {
                flipped_quads += 1;
            }
        }
    }
    let quad_positions: Vec<Vec3> = quad.positions.iter().map(|&p| to_vec3(p)).collect();
    let quad_samples = samples(&quad_positions, quad.faces());
    QualityReport {
        vertices: topology.vertices,
        faces: quad.face_count(),
        quads: quad.quads.len(),
        non_quads: quad.polygons.len(),
        topology,
        irregular_interior,
        irregular_boundary,
        scaled_jacobian: summarize(&mut jacobians),
        angle_deviation_deg: summarize(&mut angles),
        aspect_ratio: summarize(&mut aspects),
        t_junctions: t_junctions(quad, 1e-9 * diagonal),
        flipped_quads,
        hausdorff: hausdorff_with(&quad_samples, &input_grid, quad, input, diagonal),
        feature_preservation: feature_preservation(quad, input, features, FEATURE_TOLERANCE * diagonal),
        bbox_diagonal: diagonal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::IndexedMesh;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }
    const SQUARE: [[f64; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

    fn square() -> [Vec3; 4] {
        SQUARE.map(to_vec3)
    }

    #[test]
    fn a_square_is_perfect() {
        let p = square();
        assert!((scaled_jacobian(&p) - 1.0).abs() < 1e-12);
        assert!(corner_angle_deviations(&p).iter().all(|d| d.abs() < 1e-9));
        assert_eq!(aspect_ratio(&p), 1.0);
        assert_eq!(quad_normal(&p), v(0.0, 0.0, 1.0));
    }

    #[test]
    fn a_rhombus_and_a_dart_are_worse() {
        // Rhombus with 60° / 120° corners: SJ = sin 60°, deviation 30°.
        let s = 3f64.sqrt() / 2.0;
        let rhombus = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(1.5, s, 0.0), v(0.5, s, 0.0)];
        assert!((scaled_jacobian(&rhombus) - s).abs() < 1e-12);
        assert!(corner_angle_deviations(&rhombus).iter().all(|d| (d - 30.0).abs() < 1e-9));
        // A dart (one reflex corner) has a negative scaled Jacobian.
        let dart = [v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(0.5, 0.5, 0.0), v(0.0, 2.0, 0.0)];
        assert!(scaled_jacobian(&dart) < 0.0);
        let thin = [v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(4.0, 1.0, 0.0), v(0.0, 1.0, 0.0)];
        assert_eq!(aspect_ratio(&thin), 4.0);
    }

    #[test]
    fn a_t_junction_is_found() {
        // Two unit quads on the left, one 1 × 2 quad on the right: vertex 2
        // at (1, 1) sits in the middle of the right quad's edge.
        let positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
        ];
        let quad = QuadMesh { positions, quads: vec![[0, 1, 2, 3], [3, 2, 4, 5], [1, 6, 7, 4]], polygons: vec![] };
        assert_eq!(t_junctions(&quad, 1e-9), 1);
        let fine = QuadMesh { quads: vec![[0, 1, 2, 3], [3, 2, 4, 5]], ..quad };
        assert_eq!(t_junctions(&fine, 1e-9), 0);
    }

    #[test]
    fn summary_percentile() {
        let mut values: Vec<f64> = (0..=200).map(|i| i as f64).rev().collect();
        let s = summarize(&mut values);
        assert_eq!((s.count, s.min, s.p01, s.max), (201, 0.0, 2.0, 200.0));
        assert!((s.mean - 100.0).abs() < 1e-12);
    }

    fn unit_square_input() -> SurfaceMesh {
        SurfaceMesh::new(&IndexedMesh { positions: SQUARE.to_vec(), triangles: vec![[0, 1, 2], [0, 2, 3]] }).unwrap()
    }

    #[test]
    fn report_on_the_square_itself() {
        let input = unit_square_input();
        let quad = QuadMesh { positions: SQUARE.to_vec(), quads: vec![[0, 1, 2, 3]], polygons: vec![] };
        let features: Vec<EdgeId> = input.edges().filter(|&e| input.is_boundary_edge(e)).collect();
        let r = quality_report(&quad, &input, &features);
        assert_eq!((r.vertices, r.quads, r.flipped_quads), (4, 1, 0));
        assert!(r.hausdorff.two_sided < 1e-12);
        assert_eq!(r.feature_preservation.samples, 16);
        assert_eq!(r.feature_preservation.fraction, 1.0);
        assert_eq!(r.irregular_boundary.get(&1), Some(&4), "four corners on one quad");
        // The diagonal edge is not a feature of the quad mesh: its samples are 0.35·… away.
        let diagonal: Vec<EdgeId> = input.edges().filter(|&e| !input.is_boundary_edge(e)).collect();
        let f = feature_preservation(&quad, &input, &diagonal, 0.01);
        assert_eq!(f.within, 0);
    }

    #[test]
    fn a_lifted_flipped_quad_is_measured() {
        let input = unit_square_input();
        let lifted: Vec<[f64; 3]> = SQUARE.iter().map(|p| [p[0], p[1], 0.1]).collect();
        let quad = QuadMesh { positions: lifted, quads: vec![[0, 3, 2, 1]], polygons: vec![] };
        let r = quality_report(&quad, &input, &[]);
        assert_eq!(r.flipped_quads, 1);
        assert!((r.hausdorff.two_sided - 0.1).abs() < 1e-12);
        assert!((r.hausdorff.relative - 0.1 / 2f64.sqrt()).abs() < 1e-12);
    }
}
