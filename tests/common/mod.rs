//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

pub mod acceptance;

/// The defaults with an explicit quad count, as `--faces` gives one.
pub fn with_faces(faces: usize) -> ricciquad::pipeline::RemeshOptions {
    let mut options = ricciquad::pipeline::RemeshOptions::default();
    options.param = options.param.with_target_faces(faces);
    options
}

/// The shared test meshes folder (`../shared/meshes` next to the repository),
/// or `None` (with a note on stderr) when it is not there.
pub fn shared_meshes() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes"));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("note: {} is missing; skipping the tests on shared meshes", dir.display());
        None
    }
}

/// Loads a shared mesh by file name, or `None` when the folder is missing.
pub fn load_shared(name: &str) -> Option<ricciquad::mesh::SurfaceMesh> {
    let path = shared_meshes()?.join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let format = ricciquad::io::Format::from_path(name);
    Some(ricciquad::input::load_mesh(&bytes, format).unwrap_or_else(|e| panic!("{name}: {e}")))
}

/// A small file from `tests/data`.
pub fn test_data(name: &str) -> Vec<u8> {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// Every shared mesh with the counts documented in its SOURCES.md:
/// (file, V, F, genus, boundary loops).
pub const SHARED_MESHES: &[(&str, usize, usize, i64, usize)] = &[
    ("fandisk.off", 7229, 14454, 0, 0),
    ("rockerarm.obj", 10044, 20088, 1, 0),
    ("block.obj", 2132, 4272, 3, 0),
    ("joint.off", 4381, 8766, 2, 0),
    ("smooth_feature.off", 6177, 12350, 0, 0),
    ("bunny.off", 3485, 6966, 0, 0),
    ("spot.obj", 2930, 5856, 0, 0),
    ("camelhead.off", 11381, 22704, 0, 1),
    ("beetle.off", 19887, 38656, 0, 11),
    ("fertility.off", 4494, 9000, 4, 0),
    ("eight.off", 5544, 11092, 2, 0),
    ("kitten.off", 2500, 5000, 1, 0),
    ("sphere.obj", 382, 760, 0, 0),
    ("torus.off", 1200, 2400, 1, 0),
];

/// A small xorshift generator: test inputs that are a function of the seed.
pub struct XorShift(pub u64);

impl XorShift {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    /// Uniform in [−1, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    /// `n` random bytes.
    pub fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

/// Orients every triangle so that its normal points away from `inside(p)`.
pub fn orient(
    positions: &[[f64; 3]],
    triangles: &mut [[u32; 3]],
    inside: impl Fn(ricciquad::mesh::Vec3) -> ricciquad::mesh::Vec3,
) {
    use ricciquad::mesh::Vec3;
    for t in triangles.iter_mut() {
        let p = t.map(|i| Vec3::from(positions[i as usize]));
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let c = (p[0] + p[1] + p[2]) / 3.0;
        if n.dot(&(c - inside(c))) < 0.0 {
            t.swap(1, 2);
        }
    }
}

/// A closed cylinder of radius 1 and height 1 with `around` side columns
/// and `rows` side rows, each end capped by a fan of `around` triangles
/// from a hub (how CAD exporters tessellate a circular face): every cap
/// triangle touches the 90° rim. Vertex ids: ring j (0 = bottom) position
/// i is `j·around + i`; the hubs are the last two vertices (bottom, top).
pub fn fanned_cylinder(around: u32, rows: u32) -> ricciquad::mesh::IndexedMesh {
    let mut mesh = ricciquad::mesh::IndexedMesh::default();
    for j in 0..=rows {
        for i in 0..around {
            let a = 2.0 * std::f64::consts::PI * i as f64 / around as f64;
            mesh.positions.push([a.cos(), a.sin(), j as f64 / rows as f64]);
        }
    }
    let (bottom, top) = ((rows + 1) * around, (rows + 1) * around + 1);
    mesh.positions.push([0.0, 0.0, 0.0]);
    mesh.positions.push([0.0, 0.0, 1.0]);
    let id = |i: u32, j: u32| j * around + i % around;
    for i in 0..around {
        for j in 0..rows {
            mesh.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            mesh.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
        mesh.triangles.push([bottom, id(i + 1, 0), id(i, 0)]);
        mesh.triangles.push([top, id(i, rows), id(i + 1, rows)]);
    }
    mesh
}
