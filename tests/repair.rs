//! Input repair: each defect class is fixed and counted, and the result is
//! a valid manifold mesh.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use ricciquad::mesh::{shapes, topology, IndexedMesh, MeshError, SurfaceMesh};
use ricciquad::input::LoadOptions;
use ricciquad::repair::{repair, RepairOptions, RepairReport};

fn repaired(input: &IndexedMesh) -> (SurfaceMesh, RepairReport) {
    let (mesh, report) = repair(input, &RepairOptions::default()).expect("repairable");
    (SurfaceMesh::new(&mesh).expect("repair yields a valid mesh"), report)
}

#[test]
fn a_valid_mesh_is_left_alone() {
    let cube = shapes::cube(2);
    let (mesh, report) = repaired(&cube);
    assert!(report.is_clean(), "{report:?}");
    assert_eq!(mesh.to_indexed(), SurfaceMesh::new(&cube).unwrap().to_indexed());
}

#[test]
fn split_seams_are_welded() {
    // Give every face its own three vertices: a "triangle soup", like STL without welding.
    let cube = shapes::cube(1);
    let soup = IndexedMesh {
        positions: cube.triangles.iter().flat_map(|t| t.map(|i| cube.positions[i as usize])).collect(),
        triangles: (0..cube.triangles.len() as u32).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect(),
    };
    let (mesh, report) = repaired(&soup);
    assert_eq!(mesh.vertex_count(), 8);
    assert_eq!(report.welded_vertices, soup.positions.len() - 8);
    assert_eq!(topology(mesh.connectivity()).genus, 0);
}

#[test]
fn near_coincident_vertices_weld_within_tolerance_only() {
    let mut square = shapes::square_grid(2);
    let n = square.positions.len() as u32;
    square.positions.push([0.5 + 1e-12, 0.5, 0.0]); // a twin of the centre vertex 4
    for t in square.triangles.iter_mut().take(2) {
        for i in t.iter_mut() {
            if *i == 4 {
                *i = n;
            }
        }
    }
    assert!(SurfaceMesh::new(&square).is_err());
    let (mesh, report) = repaired(&square);
    assert_eq!((mesh.vertex_count(), report.welded_vertices), (9, 1));
    let exact_only = repair(&square, &RepairOptions::default().with_weld_tolerance(0.0)).unwrap().1;
    assert_eq!(exact_only.welded_vertices, 0);
}

#[test]
fn degenerate_duplicate_and_flipped_faces() {
    let mut tet = shapes::tetrahedron();
    tet.triangles[1] = [0, 3, 1]; // flipped
    tet.triangles.push([2, 1, 0]); // duplicate of face 0
    tet.triangles.push([3, 3, 1]); // repeated vertex
    let (mesh, report) = repaired(&tet);
    assert_eq!(mesh.face_count(), 4);
    assert_eq!((report.reoriented_faces, report.dropped_duplicate_faces, report.dropped_degenerate_faces), (1, 1, 1));
}

#[test]
fn non_manifold_edges_and_vertices() {
    // Three triangles on one edge: the third is dropped.
    let fan = IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]],
        triangles: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    };
    let (mesh, report) = repaired(&fan);
    assert_eq!((mesh.face_count(), report.dropped_non_manifold_faces), (2, 1));
    // Two triangles sharing only a vertex: it is split.
    let bowtie = IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]],
        triangles: vec![[0, 1, 2], [0, 3, 4]],
    };
    let (mesh, report) = repaired(&bowtie);
    assert_eq!((mesh.vertex_count(), report.split_vertices), (6, 1));
    assert_eq!(topology(mesh.connectivity()).components, 2);
}

#[test]
fn nan_vertices_drop_their_faces_and_a_moebius_strip_stays_an_error() {
    let mut square = shapes::square_grid(3);
    square.positions[0][2] = f64::NAN;
    let touching = square.triangles.iter().filter(|t| t.contains(&0)).count();
    let (mesh, report) = repaired(&square);
    assert_eq!(report.dropped_non_finite_faces, touching);
    assert_eq!(mesh.face_count(), square.triangles.len() - touching);

    // A Möbius strip: a band of 5 quads closed with a half twist.
    let k = 5;
    let mut positions = Vec::new();
    for i in 0..k {
        let t = i as f64 / k as f64 * std::f64::consts::TAU;
        let twist = t / 2.0;
        for s in [-0.3, 0.3] {
            let r = 1.0 + s * twist.cos();
            positions.push([r * t.cos(), r * t.sin(), s * twist.sin()]);
        }
    }
    let mut triangles = Vec::new();
    for i in 0..k {
        let (a, b) = (2 * i as u32, 2 * i as u32 + 1);
        let (c, d) = if i + 1 < k { (a + 2, b + 2) } else { (1, 0) }; // the half twist swaps the sides
        triangles.extend([[a, c, d], [a, d, b]]);
    }
    let err = repair(&IndexedMesh { positions, triangles }, &RepairOptions::default()).unwrap_err();
    assert!(matches!(err, MeshError::InconsistentOrientation { .. }), "{err}");
}

#[test]
fn shared_meshes_need_no_repair_or_repair_to_their_documented_topology() {
    let Some(dir) = common::shared_meshes() else { return };
    for &(name, _, _, genus, loops) in common::SHARED_MESHES {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let options = LoadOptions::DEFAULT.with_repair(Some(RepairOptions::default()));
        let loaded = ricciquad::input::load_mesh_with_options(&bytes, None, &options).unwrap();
        let (mesh, report) = (loaded.mesh, loaded.repair.unwrap());
        let t = topology(mesh.connectivity());
        assert!(report.is_clean(), "{name}: {report:?}");
        // Beetle's two coincident vertex pairs would pinch two fans each if
        // merged: the load's weld keeps them apart.
        let kept_apart = if name == "beetle.off" { 2 } else { 0 };
        assert_eq!((loaded.weld.merged_vertices, loaded.weld.kept_apart), (0, kept_apart), "{name}: {:?}", loaded.weld);
        assert_eq!((t.genus, t.boundary_loops), (genus, loops), "{name}");
    }
}

/// Loads `mesh` written as OBJ text with the default options (no repair).
fn load_obj(mesh: &IndexedMesh) -> Result<ricciquad::input::LoadedMesh, ricciquad::Error> {
    let text = ricciquad::io::write_obj(&mesh.positions, &mesh.triangles);
    ricciquad::input::load_mesh_with_options(text.as_bytes(), Some(ricciquad::io::Format::Obj), &LoadOptions::DEFAULT)
}

/// `mesh` with the faces `reversed(f)` selects turned over.
fn with_reversed(mesh: &IndexedMesh, reversed: impl Fn(usize) -> bool) -> IndexedMesh {
    let triangles = mesh.triangles.iter().enumerate().map(|(f, &[a, b, c])| if reversed(f) { [a, c, b] } else { [a, b, c] }).collect();
    IndexedMesh { positions: mesh.positions.clone(), triangles }
}

/// Every load turns reversed faces back without `--repair`, towards the
/// side most faces of the component had: a sphere with a third of its
/// faces reversed loads as the sphere, and with all but five reversed as
/// the sphere turned inside out (five faces turned). A Möbius strip has no
/// consistent side and stays an error.
#[test]
fn reversed_faces_are_turned_back_on_every_load_towards_the_majority() {
    let sphere = shapes::sphere(3);
    let some = with_reversed(&sphere, |f| f % 3 == 1);
    assert!(matches!(SurfaceMesh::new(&some), Err(MeshError::InconsistentOrientation { .. })));
    let loaded = load_obj(&some).expect("a sphere with reversed faces loads");
    assert_eq!(loaded.weld.reoriented_faces, (0..sphere.triangles.len()).filter(|f| f % 3 == 1).count());
    assert_eq!(loaded.mesh.to_indexed().triangles, sphere.triangles, "the faces as the sphere has them");

    let most = with_reversed(&sphere, |f| f >= 5);
    let loaded = load_obj(&most).expect("a mostly reversed sphere loads");
    assert_eq!(loaded.weld.reoriented_faces, 5);
    assert_eq!(loaded.mesh.to_indexed().triangles, with_reversed(&sphere, |_| true).triangles, "inside out, as most faces were");

    let clean = load_obj(&sphere).unwrap();
    assert_eq!(clean.weld.reoriented_faces, 0);
}

/// Zero-area faces are taken out on every load without opening the
/// surface: the flat face mending a T-junction (tests/data/t_junction.obj)
/// by splitting its neighbour at the middle corner, an STL facet with two
/// equal corners by dropping it. Both files were `degenerate_face` before.
#[test]
fn zero_area_faces_are_taken_out_on_load_without_opening_the_surface() {
    let bytes = common::test_data("t_junction.obj");
    let loaded = ricciquad::input::load_mesh_with_options(&bytes, None, &LoadOptions::DEFAULT).expect("the square loads");
    assert_eq!(loaded.weld.collinear_faces, 1);
    let t = topology(loaded.mesh.connectivity());
    assert_eq!((loaded.mesh.vertex_count(), loaded.mesh.face_count(), t.boundary_loops, t.genus), (5, 3, 1, 0));

    let cube = shapes::cube(2);
    let facet = |t: [[f64; 3]; 3]| {
        let corners: String = t.iter().map(|p| format!("      vertex {} {} {}\n", p[0], p[1], p[2])).collect();
        format!("  facet normal 0 0 0\n    outer loop\n{corners}    endloop\n  endfacet\n")
    };
    let mut stl = String::from("solid cube\n");
    for t in &cube.triangles {
        stl += &facet(t.map(|i| cube.positions[i as usize]));
    }
    let [a, b, _] = cube.triangles[0].map(|i| cube.positions[i as usize]);
    stl += &facet([a, a, b]);
    stl += "endsolid cube\n";
    let loaded = ricciquad::input::load_mesh_with_options(stl.as_bytes(), Some(ricciquad::io::Format::Stl), &LoadOptions::DEFAULT)
        .expect("the cube with a facet of two equal corners loads");
    assert_eq!(loaded.weld.dropped_faces, 1);
    assert_eq!(loaded.mesh.face_count(), cube.triangles.len());
    assert_eq!(topology(loaded.mesh.connectivity()).boundary_loops, 0);
}
