//! Any bytes as an indexed mesh (vertices on a small integer lattice, so
//! coincident points, collinear corners and shared edges are common, plus
//! special values: NaN, ±∞, huge and tiny) through the mesh builder,
//! repair, intrinsic geometry and feature detection: no panic; a repaired
//! mesh must build; a built mesh has finite edge lengths and angles.
#![no_main]
use libfuzzer_sys::fuzz_target;
use ricciquad::features::{detect_features, FeatureOptions};
use ricciquad::mesh::{angle_defects, corner_angles, IndexedMesh, SurfaceMesh};
use ricciquad::repair::{repair, RepairOptions};

/// One coordinate from one byte: mostly a lattice value in [-8, 8), with a
/// few special values.
fn coordinate(b: u8) -> f64 {
    match b {
        0xF8 => f64::NAN,
        0xF9 => f64::INFINITY,
        0xFA => f64::NEG_INFINITY,
        0xFB => 1e300,
        0xFC => 1e-300,
        0xFD => 1e-9,
        0xFE => 1e9,
        0xFF => -0.0,
        _ => (b % 16) as f64 - 8.0 + (b / 16) as f64 * 1e-3,
    }
}

/// Bytes: vertex count `n` (first byte, at most 63), `3n` coordinate bytes,
/// then triangles of three bytes each, indices taken modulo `n + 1` (so
/// one past the end happens too).
fn mesh_from_bytes(data: &[u8]) -> Option<IndexedMesh> {
    let (&n, rest) = data.split_first()?;
    let n = (n % 64) as usize;
    if rest.len() < 3 * n {
        return None;
    }
    let (coords, faces) = rest.split_at(3 * n);
    let positions = coords.chunks_exact(3).map(|c| [coordinate(c[0]), coordinate(c[1]), coordinate(c[2])]).collect();
    let modulus = n as u32 + 1;
    let triangles = faces.chunks_exact(3).map(|t| [0, 1, 2].map(|k| t[k] as u32 % modulus)).collect();
    Some(IndexedMesh { positions, triangles })
}

fn exercise(mesh: &SurfaceMesh) {
    let lengths = mesh.edge_lengths();
    assert!(lengths.as_slice().iter().all(|l| l.is_finite() && *l > 0.0), "edge lengths of a valid mesh");
    let angles = corner_angles(mesh.connectivity(), &lengths);
    let defects = angle_defects(mesh.connectivity(), &angles);
    assert!(defects.as_slice().iter().all(|d| d.is_finite()), "angle defects of a valid mesh");
    let _ = detect_features(mesh, &FeatureOptions::default());
}

fuzz_target!(|data: &[u8]| {
    let Some(indexed) = mesh_from_bytes(data) else { return };
    if let Ok(mesh) = SurfaceMesh::new(&indexed) {
        exercise(&mesh);
    }
    if let Ok((fixed, _report)) = repair(&indexed, &RepairOptions::default()) {
        let mesh = SurfaceMesh::new(&fixed).unwrap_or_else(|e| panic!("repair output must build: {e}"));
        exercise(&mesh);
    }
});
