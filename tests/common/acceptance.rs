//! The acceptance checks of a remeshed output, on the OBJ text it wrote,
//! read back with this module's own parser and measured with its own edge,
//! orientation and Euler counts: nothing from the extraction's data
//! structures. Shared by `tests/remesh.rs` (the shared meshes) and
//! `tests/wild.rs` (the raw exports).

use ricciquad::features::{detect_features, FeatureOptions};
use ricciquad::mesh::{SurfaceMesh, Vec3};
use ricciquad::quad::{feature_preservation, hausdorff_distance, quad_normal, scaled_jacobian, PrimitiveGrid, QuadMesh, FEATURE_TOLERANCE};
use std::collections::HashMap;

/// Polygons read back from OBJ text by this test's own parser.
pub struct Polygons {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<Vec<u32>>,
}

pub fn parse_obj(text: &str) -> Polygons {
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let p: Vec<f64> = words.take(3).map(|w| w.parse().expect("coordinate")).collect();
                positions.push([p[0], p[1], p[2]]);
            }
            Some("f") => faces.push(
                words.map(|w| w.split('/').next().unwrap().parse::<u32>().expect("index") - 1).collect(),
            ),
            _ => {}
        }
    }
    Polygons { positions, faces }
}

/// Topology of the polygons: (non-manifold edges, misoriented edges, genus, boundary loops, components).
pub fn topology(p: &Polygons) -> (usize, usize, i64, usize, usize) {
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    let mut undirected: HashMap<(u32, u32), usize> = HashMap::new();
    for f in &p.faces {
        for i in 0..f.len() {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            *directed.entry((a, b)).or_default() += 1;
            *undirected.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let non_manifold = undirected.values().filter(|&&n| n > 2).count();
    let misoriented = directed.values().filter(|&&n| n > 1).count();
    // Union-find over vertices through face edges: components; and over boundary edges: loops.
    fn find(parent: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while parent[r] != r {
            r = parent[r];
        }
        let mut y = x;
        while parent[y] != r {
            let next = parent[y];
            parent[y] = r;
            y = next;
        }
        r
    }
    let n = p.positions.len();
    let used: std::collections::HashSet<u32> = p.faces.iter().flatten().copied().collect();
    let mut parent: Vec<usize> = (0..n).collect();
    for &(a, b) in undirected.keys() {
        let (ra, rb) = (find(&mut parent, a as usize), find(&mut parent, b as usize));
        parent[ra] = rb;
    }
    let components = used.iter().map(|&v| find(&mut parent, v as usize)).collect::<std::collections::HashSet<_>>().len();
    let boundary: Vec<(u32, u32)> = undirected.iter().filter(|(_, &c)| c == 1).map(|(&e, _)| e).collect();
    let mut bparent: Vec<usize> = (0..n).collect();
    for &(a, b) in &boundary {
        let (ra, rb) = (find(&mut bparent, a as usize), find(&mut bparent, b as usize));
        bparent[ra] = rb;
    }
    let loops = boundary.iter().map(|&(a, _)| find(&mut bparent, a as usize)).collect::<std::collections::HashSet<_>>().len();
    let chi = used.len() as i64 - undirected.len() as i64 + p.faces.len() as i64;
    let genus = (2 * components as i64 - loops as i64 - chi) / 2;
    (non_manifold, misoriented, genus, loops, components)
}

/// The input's triangles as corner positions.
pub fn input_triangles(mesh: &SurfaceMesh) -> Vec<[Vec3; 3]> {
    mesh.faces().map(|f| mesh.face_vertices(f).map(|v| mesh.positions()[v])).collect()
}

/// All quads, manifold, oriented, one component, the given genus and boundary loops.
pub fn check_valid(name: &str, polys: &Polygons, genus: i64, loops: usize) {
    assert!(!polys.faces.is_empty(), "{name}: no faces");
    let non_quads = polys.faces.iter().filter(|f| f.len() != 4).count();
    assert_eq!(non_quads, 0, "{name}: {non_quads} faces are not quads");
    let (non_manifold, misoriented, out_genus, out_loops, components) = topology(polys);
    assert_eq!(non_manifold, 0, "{name}: non-manifold edges");
    assert_eq!(misoriented, 0, "{name}: inconsistently oriented edges");
    assert_eq!(components, 1, "{name}: components");
    assert_eq!((out_genus, out_loops), (genus, loops), "{name}: genus and boundary loops");
}

/// The quality bounds, measured on a valid output `polys` of `mesh`.
#[derive(Clone, Copy, Debug)]
pub struct Quality {
    pub min_scaled_jacobian: f64,
    /// Quads facing against the input triangle closest to their centroid.
    pub flipped: usize,
    /// Two-sided Hausdorff distance relative to the input's diagonal.
    pub hausdorff: f64,
    /// Share of the input's feature samples near a quad edge (1 without features).
    pub features: f64,
}

impl Quality {
    /// Within every bound: min SJ > 0.2, no flipped quad, Hausdorff < 1%, features ≥ 95%.
    pub fn is_acceptable(&self) -> bool {
        self.min_scaled_jacobian > 0.2 && self.flipped == 0 && self.hausdorff < 0.01 && self.features >= 0.95
    }
}

/// Measures [`Quality`] of the quads `polys` against `mesh`, whose
/// features are detected with `features`.
pub fn quality(polys: &Polygons, mesh: &SurfaceMesh, features: &FeatureOptions) -> Quality {
    let pos = |i: u32| Vec3::from(polys.positions[i as usize]);
    let quads: Vec<[u32; 4]> = polys.faces.iter().map(|f| [f[0], f[1], f[2], f[3]]).collect();
    let min_scaled_jacobian = quads.iter().map(|q| scaled_jacobian(&q.map(pos))).fold(f64::INFINITY, f64::min);

    // Flipped quads: against the normal of the input triangle closest to the
    // centroid (exact point–triangle distance; the triangle with the nearest
    // centroid can sit across a thin part).
    let triangles = input_triangles(mesh);
    let grid = PrimitiveGrid::triangles(triangles.clone());
    let flipped = quads
        .iter()
        .filter(|q| {
            let p = q.map(pos);
            let c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
            let [a, b, t] = triangles[grid.closest(&c).expect("input triangles").index];
            quad_normal(&p).dot(&(b - a).cross(&(t - a))) <= 0.0
        })
        .count();

    let reread = QuadMesh { positions: polys.positions.clone(), quads, polygons: Vec::new() };
    let hausdorff = hausdorff_distance(&reread, mesh).relative;
    let features = detect_features(mesh, features).expect("features");
    let kept = feature_preservation(&reread, mesh, &features.edges, FEATURE_TOLERANCE * mesh.bbox_diagonal());
    let features = if kept.samples == 0 { 1.0 } else { kept.fraction };
    Quality { min_scaled_jacobian, flipped, hausdorff, features }
}

/// Asserts every bound of [`Quality::is_acceptable`], naming the one missed.
pub fn assert_acceptable(name: &str, q: &Quality) {
    assert!(q.min_scaled_jacobian > 0.2, "{name}: min scaled Jacobian {}", q.min_scaled_jacobian);
    assert_eq!(q.flipped, 0, "{name}: flipped quads");
    assert!(q.hausdorff < 0.01, "{name}: Hausdorff {} of the diagonal", q.hausdorff);
    assert!(q.features >= 0.95, "{name}: feature fraction {}", q.features);
}

