//! Cut graph and cut mesh: the result is a disk through every cone, on
//! constructed meshes of every topology class and on the shared meshes.

mod common;

use common::orient;
use ricciquad::cut::{cut_to_disk, CutMesh};
use ricciquad::mesh::{topology, IndexedMesh, SurfaceMesh, Vec3, VertexId};
use std::collections::HashMap;

/// The surface of the cube [0, n]³, each face an n × n grid of split squares.
fn cube(n: u32) -> SurfaceMesh {
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut vertex = |p: [i64; 3], positions: &mut Vec<[f64; 3]>| {
        *index.entry(p).or_insert_with(|| {
            positions.push(p.map(|c| c as f64));
            (positions.len() - 1) as u32
        })
    };
    for axis in 0..3 {
        for side in [0, n as i64] {
            for i in 0..n as i64 {
                for j in 0..n as i64 {
                    let at = |a: i64, b: i64| {
                        let mut p = [0; 3];
                        p[axis] = side;
                        p[(axis + 1) % 3] = a;
                        p[(axis + 2) % 3] = b;
                        p
                    };
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)].map(|p| vertex(p, &mut positions));
                    triangles.push([q[0], q[1], q[2]]);
                    triangles.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    let h = n as f64 / 2.0;
    orient(&positions, &mut triangles, |_| Vec3::new(h, h, h));
    SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap()
}

/// A torus of revolution (radii 3 and 1) on an m × k grid.
fn torus(m: usize, k: usize) -> SurfaceMesh {
    SurfaceMesh::new(&ricciquad::mesh::shapes::torus(m, k, 3.0, 1.0)).unwrap()
}

/// A flat annulus (radii 1 and 2) on an m × k polar grid: two boundary loops.
fn annulus(m: u32, k: u32) -> SurfaceMesh {
    let mut positions = Vec::new();
    for i in 0..m {
        for j in 0..=k {
            let a = i as f64 / m as f64 * std::f64::consts::TAU;
            let r = 1.0 + j as f64 / k as f64;
            positions.push([r * a.cos(), r * a.sin(), 0.0]);
        }
    }
    let id = |i: u32, j: u32| (i % m) * (k + 1) + j;
    let mut triangles = Vec::new();
    for i in 0..m {
        for j in 0..k {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    orient(&positions, &mut triangles, |c| c - Vec3::z());
    SurfaceMesh::new(&IndexedMesh { positions, triangles }).unwrap()
}

fn assert_disk_through(mesh: &SurfaceMesh, cones: &[VertexId]) -> usize {
    let cut = cut_to_disk(mesh, &mesh.edge_lengths(), cones).expect("cut");
    let disk = CutMesh::new(mesh, &cut).expect("disk");
    let t = topology(&disk.disk);
    assert_eq!((t.components, t.euler_characteristic, t.boundary_loops), (1, 1, 1));
    // Every cone lies on the cut or the boundary: the disk's boundary passes through it.
    for &c in cones {
        let on_cut = mesh.outgoing(c).any(|h| cut.is_cut[mesh.edge(h)] || mesh.is_boundary_edge(mesh.edge(h)));
        assert!(on_cut, "cone {c} is inside the disk");
    }
    // Each seam side maps back to the same original vertices.
    for s in &disk.seams {
        let [a, b] = mesh.edge_vertices(s.edge);
        assert_eq!([disk.origin[s.side_a[0] as usize], disk.origin[s.side_a[1] as usize]], [a, b]);
        assert_eq!([disk.origin[s.side_b[0] as usize], disk.origin[s.side_b[1] as usize]], [a, b]);
        assert_ne!(s.side_a, s.side_b, "a seam edge must separate its two sides");
    }
    // Dangling branches were pruned: every cut vertex of cut-degree 1 is a cone.
    for v in mesh.vertices() {
        let degree = mesh.outgoing(v).filter(|&h| cut.is_cut[mesh.edge(h)]).count();
        if degree == 1 && !mesh.is_boundary_vertex(v) {
            assert!(cones.contains(&v), "dangling cut branch ends at {v}, not a cone");
        }
    }
    cut.edges().count()
}

#[test]
fn cube_cut_through_its_eight_corners_is_a_disk() {
    let mesh = cube(4);
    let corners: Vec<VertexId> =
        mesh.vertices().filter(|&v| mesh.positions()[v].iter().all(|&c| c == 0.0 || c == 4.0)).collect();
    assert_eq!(corners.len(), 8);
    let edges = assert_disk_through(&mesh, &corners);
    // A Steiner tree of the 8 corners needs at least 7 cube edges of 4 mesh edges.
    assert!(edges >= 28, "cut has {edges} edges");
}

#[test]
fn torus_cut_has_two_loops_and_is_a_disk() {
    let mesh = torus(24, 12);
    let edges = assert_disk_through(&mesh, &[]);
    // Two shortest homology loops: at least the meridian (12) and the inner equator (24) minus sharing.
    assert!(edges >= 24, "cut has {edges} edges");
    assert!(edges < 24 * 12, "cut has {edges} edges");
}

#[test]
fn torus_with_cones_is_a_disk() {
    let mesh = torus(24, 12);
    assert_disk_through(&mesh, &[VertexId(5), VertexId(100), VertexId(200)]);
}

#[test]
fn annulus_cut_joins_its_two_boundary_loops() {
    let mesh = annulus(24, 4);
    let edges = assert_disk_through(&mesh, &[]);
    assert_eq!(edges, 4, "the shortest radial path joins the loops");
}

#[test]
fn sphere_like_surface_without_cones_is_rejected() {
    let mesh = cube(2);
    assert!(cut_to_disk(&mesh, &mesh.edge_lengths(), &[]).is_err());
}

#[test]
fn shared_meshes_are_cut_to_disks() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes");
    if !std::path::Path::new(dir).exists() {
        eprintln!("skipped: {dir} not found");
        return;
    }
    for name in ["torus.off", "sphere.obj", "fandisk.off", "joint.off", "camelhead.off", "fertility.off"] {
        let bytes = std::fs::read(format!("{dir}/{name}")).unwrap();
        let mesh = match ricciquad::input::load_mesh(&bytes, None) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("skipped {name}: {e}");
                continue;
            }
        };
        // Cones at a few spread-out vertices stand in for the cross field's singularities.
        let cones: Vec<VertexId> = (0..8).map(|i| VertexId((i * mesh.vertex_count() / 8) as u32)).collect();
        let edges = assert_disk_through(&mesh, &cones);
        eprintln!("{name}: {edges} cut edges");
    }
}
