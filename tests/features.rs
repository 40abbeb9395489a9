//! Feature detection: sharp edges, boundary edges, corners and curves.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use ricciquad::features::*;
use ricciquad::mesh::{shapes, SurfaceMesh};

fn features_of(mesh: &SurfaceMesh, options: &FeatureOptions) -> Features {
    detect_features(mesh, options).expect("valid options")
}

/// The invariants documented in the `features` module.
fn check_invariants(mesh: &SurfaceMesh, f: &Features) {
    let mut uses = vec![0usize; mesh.edge_count()];
    for curve in &f.curves {
        for &e in &curve.edges {
            uses[e.idx()] += 1;
        }
        let inner = if curve.closed { &curve.vertices[..] } else { &curve.vertices[1..curve.vertices.len() - 1] };
        assert!(inner.iter().all(|&v| !f.is_corner(v)), "no corner inside a curve");
        if !curve.closed {
            assert!(f.is_corner(curve.vertices[0]) && f.is_corner(*curve.vertices.last().unwrap()));
            assert_eq!(curve.vertices.len(), curve.edges.len() + 1);
        } else {
            assert_eq!(curve.vertices.len(), curve.edges.len());
        }
        for (i, &e) in curve.edges.iter().enumerate() {
            let mut ends = mesh.edge_vertices(e);
            let mut expected = [curve.vertices[i], curve.vertices[(i + 1) % curve.vertices.len()]];
            ends.sort();
            expected.sort();
            assert_eq!(ends, expected, "curve edges join consecutive curve vertices");
        }
    }
    for e in mesh.edges() {
        assert_eq!(uses[e.idx()], f.is_feature[e] as usize, "each feature edge in exactly one curve");
        if mesh.is_boundary_edge(e) {
            assert!(f.is_feature[e]);
        }
    }
}

#[test]
fn cube_edges_and_corners() {
    let mesh = SurfaceMesh::new(&shapes::cube(3)).unwrap();
    let f = features_of(&mesh, &FeatureOptions::default());
    check_invariants(&mesh, &f);
    assert_eq!(f.edges.len(), 12 * 3);
    assert_eq!(f.corners.len(), 8);
    assert_eq!(f.curves.len(), 12);
    assert!(f.curves.iter().all(|c| c.edges.len() == 3 && !c.closed && !c.on_boundary));
}

#[test]
fn smooth_torus_has_no_features_and_square_has_its_boundary() {
    let torus = SurfaceMesh::new(&shapes::torus(48, 24, 2.0, 0.7)).unwrap();
    let f = features_of(&torus, &FeatureOptions::default());
    assert!(f.edges.is_empty() && f.corners.is_empty() && f.curves.is_empty());

    let square = SurfaceMesh::new(&shapes::square_grid(4)).unwrap();
    let f = features_of(&square, &FeatureOptions::default());
    check_invariants(&square, &f);
    assert_eq!(f.edges.len(), 16);
    assert_eq!(f.corners.len(), 4, "the square's corners turn by 90°");
    assert!(f.curves.iter().all(|c| c.on_boundary && c.edges.len() == 4));
}

#[test]
fn a_closed_feature_loop_without_corners() {
    // A cylinder-like band is not available, so use the boundary of a disk
    // with a larger turning threshold: its four corners turn by 90° < 100°.
    let square = SurfaceMesh::new(&shapes::square_grid(3)).unwrap();
    let f = features_of(&square, &FeatureOptions::default().with_angle_degrees(100.0));
    check_invariants(&square, &f);
    assert!(f.corners.is_empty());
    assert_eq!(f.curves.len(), 1);
    assert!(f.curves[0].closed && f.curves[0].edges.len() == 12);
}

#[test]
fn user_edges_replace_or_extend_detection() {
    let mesh = SurfaceMesh::new(&shapes::cube(1)).unwrap();
    // A face diagonal of the cube(1) mesh: find any non-sharp edge.
    let detected = features_of(&mesh, &FeatureOptions::default());
    let flat = mesh.edges().find(|&e| !detected.is_feature[e]).unwrap();
    let [a, b] = mesh.edge_vertices(flat);
    let text = format!("# a diagonal\n{} {}\n\n", a.0, b.0);
    let user = parse_feature_edges(&text).unwrap();
    assert_eq!(user, vec![[a.0, b.0]]);

    let extended = features_of(&mesh, &FeatureOptions::default().with_user_edges(user.clone(), false));
    assert_eq!(extended.edges.len(), detected.edges.len() + 1);
    check_invariants(&mesh, &extended);
    let replaced = features_of(&mesh, &FeatureOptions::default().with_user_edges(user, true));
    assert_eq!(replaced.edges, vec![flat]);
    check_invariants(&mesh, &replaced);
}

#[test]
fn bad_feature_input_is_an_error() {
    let mesh = SurfaceMesh::new(&shapes::cube(1)).unwrap();
    assert!(parse_feature_edges("1 2\nthree four\n").unwrap_err().to_string().contains("line 2"));
    let far = FeatureOptions::default().with_user_edges(vec![[0, 999]], false);
    assert_eq!(detect_features(&mesh, &far).unwrap_err().code(), "not_an_edge");
    for angle in [0.0, 180.0, f64::NAN, -5.0] {
        let bad = FeatureOptions::default().with_angle_degrees(angle);
        assert_eq!(detect_features(&mesh, &bad).unwrap_err().code(), "invalid_option");
    }
}

#[test]
fn short_curves_are_dropped_on_request() {
    // A cube's edge curves have 3 edges each but are long: always kept.
    let mesh = SurfaceMesh::new(&shapes::cube(3)).unwrap();
    let f = features_of(&mesh, &FeatureOptions::default().with_min_curve_edges(4));
    assert_eq!(f.edges.len(), 12 * 3, "long curves are kept whatever their edge count");
    // A small sharp bump on a flat grid is noise: its few short creases go.
    let mut bumped = shapes::square_grid(30);
    let centre = bumped.positions.iter().position(|p| (p[0] - 0.5).abs() < 1e-9 && (p[1] - 0.5).abs() < 1e-9).unwrap();
    bumped.positions[centre][2] = 0.05;
    let bumped = SurfaceMesh::new(&bumped).unwrap();
    let all = features_of(&bumped, &FeatureOptions::default().with_min_curve_edges(0));
    let sharp = |f: &Features| f.edges.iter().filter(|&&e| !bumped.is_boundary_edge(e)).count();
    assert!(sharp(&all) > 0, "the bump has sharp edges");
    let kept = features_of(&bumped, &FeatureOptions::default());
    assert_eq!(sharp(&kept), 0, "short sharp curves are dropped by default");
    let square = SurfaceMesh::new(&shapes::square_grid(2)).unwrap();
    let f = features_of(&square, &FeatureOptions::default().with_min_curve_edges(10));
    assert_eq!(f.edges.len(), 8, "boundary curves are always kept");
}

#[test]
fn shared_meshes_feature_invariants() {
    if common::shared_meshes().is_none() {
        return;
    }
    for &(name, ..) in common::SHARED_MESHES {
        let mesh = common::load_shared(name).unwrap();
        let f = features_of(&mesh, &FeatureOptions::default());
        check_invariants(&mesh, &f);
    }
}
