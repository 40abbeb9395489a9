//! The halfedge mesh core: construction, validation errors, navigation
//! invariants, geometry identities and topology, on generated and real meshes.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use ricciquad::mesh::shapes;
use ricciquad::mesh::*;
use std::f64::consts::PI;

/// Navigation identities every valid mesh satisfies.
fn check_invariants(mesh: &HalfedgeMesh) {
    for h in mesh.halfedges() {
        assert_eq!(mesh.twin(mesh.twin(h)), h);
        assert_ne!(mesh.twin(h), h);
        assert_eq!(mesh.prev(mesh.next(h)), h);
        assert_eq!(mesh.next(mesh.prev(h)), h);
        assert_eq!(mesh.edge(mesh.twin(h)), mesh.edge(h));
        assert_eq!(mesh.head(h), mesh.tail(mesh.twin(h)));
        assert_eq!(mesh.face(mesh.next(h)), mesh.face(h), "next stays in the face or boundary loop");
        if mesh.face(h).is_some() {
            assert_eq!(mesh.next(mesh.next(mesh.next(h))), h, "faces are triangles");
        }
    }
    for v in mesh.vertices() {
        assert!(mesh.outgoing(v).all(|h| mesh.tail(h) == v));
        let boundary_out = mesh.outgoing(v).filter(|&h| mesh.is_boundary_halfedge(h)).count();
        assert_eq!(boundary_out, mesh.is_boundary_vertex(v) as usize);
    }
    for f in mesh.faces() {
        assert!(mesh.face_halfedges(f).iter().all(|&h| mesh.face(h) == Some(f)));
    }
    let degree_sum: usize = mesh.vertices().map(|v| mesh.vertex_degree(v)).sum();
    assert_eq!(degree_sum, 2 * mesh.edge_count());
}

fn build(input: &IndexedMesh) -> SurfaceMesh {
    SurfaceMesh::new(input).expect("valid mesh")
}

#[test]
fn generated_shapes_have_the_expected_topology() {
    let cases = [
        ("tetrahedron", shapes::tetrahedron(), 2, 0, 0),
        ("cube", shapes::cube(3), 2, 0, 0),
        ("sphere", shapes::sphere(2), 2, 0, 0),
        ("torus", shapes::torus(24, 12, 2.0, 0.7), 0, 1, 0),
        ("square", shapes::square_grid(5), 1, 0, 1),
    ];
    for (name, input, chi, genus, loops) in cases {
        let mesh = build(&input);
        check_invariants(mesh.connectivity());
        let t = topology(mesh.connectivity());
        assert_eq!((t.euler_characteristic, t.genus, t.boundary_loops, t.components), (chi, genus, loops, 1), "{name}");
    }
}

#[test]
fn angle_defects_satisfy_gauss_bonnet() {
    for input in [shapes::cube(2), shapes::sphere(2), shapes::torus(20, 9, 3.0, 1.0), shapes::square_grid(4)] {
        let mesh = build(&input);
        let t = topology(mesh.connectivity());
        let angles = corner_angles(mesh.connectivity(), &mesh.edge_lengths());
        let total: f64 = angle_defects(mesh.connectivity(), &angles).as_slice().iter().sum();
        assert!((total - 2.0 * PI * t.euler_characteristic as f64).abs() < 1e-9, "{total}");
    }
}

#[test]
fn cube_geometry_is_exact() {
    let mesh = build(&shapes::cube(2));
    let angles = corner_angles(mesh.connectivity(), &mesh.edge_lengths());
    let defects = angle_defects(mesh.connectivity(), &angles);
    for v in mesh.vertices() {
        let p = mesh.positions()[v];
        let at_corner = p.iter().all(|&c| c == 0.0 || c == 1.0);
        let expected = if at_corner { PI / 2.0 } else { 0.0 };
        assert!((defects[v] - expected).abs() < 1e-12, "vertex {v}: {}", defects[v]);
    }
    let dihedral = dihedral_angles(mesh.connectivity(), &mesh.face_normals());
    let sharp = mesh.edges().filter(|&e| (dihedral[e] - PI / 2.0).abs() < 1e-12).count();
    let flat = mesh.edges().filter(|&e| dihedral[e].abs() < 1e-12).count();
    assert_eq!(sharp, 12 * 2, "each of the 12 cube edges is split in 2");
    assert_eq!(sharp + flat, mesh.edge_count());
    let area: f64 = face_areas(mesh.connectivity(), &mesh.edge_lengths()).as_slice().iter().sum();
    assert!((area - 6.0).abs() < 1e-12);
}

#[test]
fn cotan_weights_reproduce_linear_functions_in_the_plane() {
    // The cotan Laplacian of a linear function vanishes at interior vertices.
    let mesh = build(&shapes::square_grid(6));
    let w = cotan_weights(mesh.connectivity(), &mesh.edge_lengths());
    let f = |v: VertexId| {
        let p = mesh.positions()[v];
        2.0 * p.x - 3.0 * p.y
    };
    for v in mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)) {
        let lap: f64 = mesh.outgoing(v).map(|h| w[mesh.edge(h)] * (f(mesh.head(h)) - f(v))).sum();
        assert!(lap.abs() < 1e-12, "{lap}");
    }
}

#[test]
fn boundary_loops_walk_the_boundary() {
    let mesh = build(&shapes::square_grid(4));
    let loops = mesh.boundary_loops();
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].len(), 16);
    for &h in &loops[0] {
        assert!(mesh.is_boundary_halfedge(h));
        assert!(mesh.is_boundary_vertex(mesh.tail(h)));
    }
}

#[test]
fn several_components_are_counted() {
    let input = shapes::concatenate(&[shapes::cube(1), shapes::torus(12, 6, 2.0, 0.5), shapes::square_grid(2)]);
    let mesh = build(&input);
    let t = topology(mesh.connectivity());
    assert_eq!(t.components, 3);
    assert_eq!(t.genus, 1);
    assert_eq!(t.boundary_loops, 1);
    let (labels, count) = face_components(mesh.connectivity());
    assert_eq!(count, 3);
    assert_eq!(labels[FaceId(0)], 0);
}

#[test]
fn edge_flips_keep_the_mesh_valid() {
    let mut mesh = build(&shapes::sphere(1)).connectivity().clone();
    let before = topology(&mesh);
    let mut flipped = 0;
    for e in mesh.edges().step_by(3) {
        if mesh.flip_edge(e) {
            flipped += 1;
            check_invariants(&mesh);
        }
    }
    assert!(flipped > 0);
    assert_eq!(topology(&mesh), before);
    // Flipping twice in a row restores the edge's endpoints.
    let e = EdgeId(0);
    let ends = mesh.edge_vertices(e);
    assert!(mesh.flip_edge(e));
    assert_ne!(mesh.edge_vertices(e), ends);
    assert!(mesh.flip_edge(e));
    let mut a = ends;
    let mut b = mesh.edge_vertices(e);
    a.sort();
    b.sort();
    assert_eq!(a, b);
    // Boundary edges are never flipped.
    let mut disk = build(&shapes::square_grid(2)).connectivity().clone();
    let boundary_edge = disk.edges().find(|&e| disk.is_boundary_edge(e)).unwrap();
    assert!(!disk.flip_edge(boundary_edge));
}

fn expect_error(input: &IndexedMesh) -> MeshError {
    SurfaceMesh::new(input).expect_err("invalid mesh accepted")
}

#[test]
fn invalid_meshes_get_typed_errors_naming_the_element() {
    let tet = shapes::tetrahedron();

    assert_eq!(expect_error(&IndexedMesh::default()), MeshError::Empty);

    let mut out_of_range = tet.clone();
    out_of_range.triangles[2] = [1, 2, 9];
    assert!(matches!(expect_error(&out_of_range), MeshError::IndexOutOfRange { face: 2, index: 9, .. }));

    let mut nan = tet.clone();
    nan.positions[3][1] = f64::NAN;
    assert_eq!(expect_error(&nan), MeshError::NonFiniteCoordinate { vertex: 3 });

    let mut repeated = tet.clone();
    repeated.triangles[1] = [0, 1, 1];
    assert_eq!(expect_error(&repeated), MeshError::DegenerateFace { face: 1 });

    let mut collinear = shapes::square_grid(1);
    collinear.positions[3] = [2.0, 0.0, 0.0]; // corner (1,1) moved onto the line through (0,0), (1,0)
    let e = expect_error(&collinear);
    assert!(matches!(e, MeshError::DegenerateFace { .. }), "{e}");

    let mut duplicate = tet.clone();
    duplicate.triangles.push([2, 1, 0]);
    assert!(matches!(expect_error(&duplicate), MeshError::DuplicateFace { first: 0, second: 4 } | MeshError::DuplicateFace { first: 4, second: 0 }));

    // Three triangles on edge 0–1.
    let fan = IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0], [0.5, -1.0, 0.0], [0.5, 0.0, 1.0]],
        triangles: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    };
    let e = expect_error(&fan);
    assert_eq!(e, MeshError::NonManifoldEdge { a: 0, b: 1, faces: 3 });
    assert!(e.to_string().contains("edge 0–1 has 3 faces"), "{e}");

    let mut flipped = tet.clone();
    flipped.triangles[2] = [1, 3, 2];
    assert!(matches!(expect_error(&flipped), MeshError::InconsistentOrientation { .. }));

    // Two triangles touching at vertex 0 only.
    let bowtie = IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]],
        triangles: vec![[0, 1, 2], [0, 3, 4]],
    };
    assert_eq!(expect_error(&bowtie), MeshError::NonManifoldVertex { vertex: 0 });

    // Two closed fans sharing a vertex (two tetrahedra glued at a corner).
    let mut glued = shapes::concatenate(&[tet.clone(), shapes::transformed(&tet, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [-1.0, -1.0, -1.0])]);
    for t in glued.triangles.iter_mut() {
        for i in t.iter_mut() {
            if *i == 7 {
                *i = 0; // the second tetrahedron's (0,0,1)-corner sits at the origin
            }
        }
    }
    glued.positions.pop();
    assert_eq!(expect_error(&glued), MeshError::NonManifoldVertex { vertex: 0 });

    let mut isolated = tet.clone();
    isolated.positions.push([5.0, 5.0, 5.0]);
    assert_eq!(expect_error(&isolated), MeshError::IsolatedVertex { vertex: 4 });
    assert_eq!(isolated.remove_unreferenced_vertices(), 1);
    assert!(SurfaceMesh::new(&isolated).is_ok());
}

#[test]
fn shared_meshes_have_their_documented_counts() {
    if common::shared_meshes().is_none() {
        return;
    }
    for &(name, v, f, genus, loops) in common::SHARED_MESHES {
        let mesh = common::load_shared(name).unwrap();
        check_invariants(mesh.connectivity());
        let t = topology(mesh.connectivity());
        assert_eq!((mesh.vertex_count(), mesh.face_count()), (v, f), "{name}");
        assert_eq!((t.genus, t.boundary_loops, t.components), (genus, loops, 1), "{name}");
    }
}
