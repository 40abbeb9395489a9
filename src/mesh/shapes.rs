//! Generated meshes with known topology and geometry, for tests, doctests
//! and benchmarks. Every shape is consistently oriented with outward normals.

use super::indexed::IndexedMesh;
use std::f64::consts::PI;

/// The regular-ish tetrahedron on (0,0,0), e_x, e_y, e_z. χ = 2.
pub fn tetrahedron() -> IndexedMesh {
    IndexedMesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    }
}

/// The unit square [0,1]² in the plane z = 0 as an `n × n` grid of quads,
/// each split into two triangles along alternating diagonals. A disk: χ = 1.
pub fn square_grid(n: usize) -> IndexedMesh {
    let n = n.max(1);
    let index = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.extend([[a, b, c], [a, c, d]]);
            } else {
                triangles.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    IndexedMesh { positions, triangles }
}

/// The surface of the cube [0,1]³ with every face an `n × n` grid of
/// triangulated squares (shared vertices along the cube's edges). χ = 2.
pub fn cube(n: usize) -> IndexedMesh {
    let n = n.max(1);
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut lookup = std::collections::HashMap::new();
    let mut vertex = |p: [usize; 3]| -> u32 {
        *lookup.entry(p).or_insert_with(|| {
            positions.push(p.map(|c| c as f64 / n as f64));
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(12 * n * n);
    // Each face: a fixed axis at 0 or n, and two in-face axes ordered so the normal points out.
    for axis in 0..3 {
        for side in [0, n] {
            let (mut s, mut t) = ((axis + 1) % 3, (axis + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut s, &mut t);
            }
            let at = |i: usize, j: usize| {
                let mut p = [0usize; 3];
                p[axis] = side;
                p[s] = i;
                p[t] = j;
                p
            };
            for j in 0..n {
                for i in 0..n {
                    let (a, b, c, d) =
                        (vertex(at(i, j)), vertex(at(i + 1, j)), vertex(at(i + 1, j + 1)), vertex(at(i, j + 1)));
                    triangles.extend([[a, b, c], [a, c, d]]);
                }
            }
        }
    }
    IndexedMesh { positions, triangles }
}

/// A torus of revolution around the z axis: tube centre radius `major`,
/// tube radius `minor`, with `around` segments along the big circle and
/// `tube` segments along the small one. χ = 0, genus 1.
pub fn torus(around: usize, tube: usize, major: f64, minor: f64) -> IndexedMesh {
    let (around, tube) = (around.max(3), tube.max(3));
    let index = |i: usize, j: usize| ((i % around) * tube + (j % tube)) as u32;
    let mut positions = Vec::with_capacity(around * tube);
    for i in 0..around {
        let phi = 2.0 * PI * i as f64 / around as f64;
        for j in 0..tube {
            let psi = 2.0 * PI * j as f64 / tube as f64;
            let r = major + minor * psi.cos();
            positions.push([r * phi.cos(), r * phi.sin(), minor * psi.sin()]);
        }
    }
    let mut triangles = Vec::with_capacity(2 * around * tube);
    for i in 0..around {
        for j in 0..tube {
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
            triangles.extend([[a, b, c], [a, c, d]]);
        }
    }
    IndexedMesh { positions, triangles }
}

/// The unit sphere as a subdivided octahedron with vertices projected onto
/// the sphere; `levels` rounds of 1-to-4 subdivision. χ = 2.
pub fn sphere(levels: usize) -> IndexedMesh {
    let mut mesh = IndexedMesh {
        positions: vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]],
        triangles: vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
    };
    for _ in 0..levels {
        let mut midpoint = std::collections::HashMap::new();
        let mut triangles = Vec::with_capacity(4 * mesh.triangles.len());
        for t in mesh.triangles.clone() {
            let mut mid = |a: u32, b: u32| -> u32 {
                *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (p, q) = (mesh.positions[a as usize], mesh.positions[b as usize]);
                    let m = [p[0] + q[0], p[1] + q[1], p[2] + q[2]];
                    let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                    mesh.positions.push(m.map(|c| c / len));
                    (mesh.positions.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (mid(t[0], t[1]), mid(t[1], t[2]), mid(t[2], t[0]));
            triangles.extend([[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]);
        }
        mesh.triangles = triangles;
    }
    mesh
}

/// Several meshes as one: positions concatenated, indices offset.
pub fn concatenate(parts: &[IndexedMesh]) -> IndexedMesh {
    let mut out = IndexedMesh::default();
    for part in parts {
        let offset = out.positions.len() as u32;
        out.positions.extend_from_slice(&part.positions);
        out.triangles.extend(part.triangles.iter().map(|t| t.map(|i| i + offset)));
    }
    out
}

/// Applies `p ↦ rotation · p + translation` to every position
/// (`rotation` row-major).
pub fn transformed(mesh: &IndexedMesh, rotation: [[f64; 3]; 3], translation: [f64; 3]) -> IndexedMesh {
    let apply = |p: &[f64; 3]| {
        let mut q = translation;
        for (r, row) in rotation.iter().enumerate() {
            q[r] += row[0] * p[0] + row[1] * p[1] + row[2] * p[2];
        }
        q
    };
    IndexedMesh { positions: mesh.positions.iter().map(apply).collect(), triangles: mesh.triangles.clone() }
}

/// Splits every triangle into `k²` by cutting each edge into `k` equal
/// segments (`k = 2` is the classic 1→4 midpoint split). New vertices are
/// linear interpolations, so the surface — and every sharp crease and corner
/// of a CAD mesh — stays exactly where it was; only the resolution changes.
/// Vertices on a shared edge are shared, so a manifold oriented input stays
/// manifold and oriented, with the same χ. `k = 0` is taken as 1 (a copy).
/// O(k²·F) vertices and triangles.
pub fn subdivide(mesh: &IndexedMesh, k: usize) -> IndexedMesh {
    let k = k.max(1);
    let mut positions = mesh.positions.clone();
    let lerp = |p: [f64; 3], q: [f64; 3], t: f64| [0, 1, 2].map(|c| p[c] + t * (q[c] - p[c]));
    // First of the k − 1 interior vertices of each undirected edge (min, max),
    // numbered from its smaller endpoint.
    let mut edge_start: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    for t in &mesh.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let key = (a.min(b), a.max(b));
            edge_start.entry(key).or_insert_with(|| {
                let start = positions.len() as u32;
                let (p, q) = (mesh.positions[key.0 as usize], mesh.positions[key.1 as usize]);
                positions.extend((1..k).map(|s| lerp(p, q, s as f64 / k as f64)));
                start
            });
        }
    }
    // The vertex `s` segments from `from` towards `to` on edge (from, to), 0 < s < k.
    let on_edge = |from: u32, to: u32, s: usize| -> u32 {
        let start = edge_start[&(from.min(to), from.max(to))];
        let steps = if from < to { s } else { k - s };
        start + steps as u32 - 1
    };
    let mut triangles = Vec::with_capacity(k * k * mesh.triangles.len());
    let mut grid = vec![0u32; (k + 1) * (k + 1)];
    for &[a, b, c] in &mesh.triangles {
        let (pa, pb, pc) = (mesh.positions[a as usize], mesh.positions[b as usize], mesh.positions[c as usize]);
        // Lattice point (i, j) is a + i/k·(b − a) + j/k·(c − a), for i + j ≤ k.
        for j in 0..=k {
            for i in 0..=k - j {
                grid[j * (k + 1) + i] = match (i, j) {
                    (0, 0) => a,
                    (i, 0) if i == k => b,
                    (0, j) if j == k => c,
                    (i, 0) => on_edge(a, b, i),
                    (0, j) => on_edge(a, c, j),
                    (i, j) if i + j == k => on_edge(b, c, j),
                    (i, j) => {
                        let (u, v) = (i as f64 / k as f64, j as f64 / k as f64);
                        positions.push([0, 1, 2].map(|d| pa[d] + u * (pb[d] - pa[d]) + v * (pc[d] - pa[d])));
                        (positions.len() - 1) as u32
                    }
                };
            }
        }
        let at = |i: usize, j: usize| grid[j * (k + 1) + i];
        for j in 0..k {
            for i in 0..k - j {
                // Same orientation as (a, b, c): (i, j) → (i+1, j) → (i, j+1) is counter-clockwise.
                triangles.push([at(i, j), at(i + 1, j), at(i, j + 1)]);
                if i + j + 1 < k {
                    triangles.push([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
    }
    IndexedMesh { positions, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{topology, SurfaceMesh};

    fn area(mesh: &IndexedMesh) -> f64 {
        mesh.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                let (u, v) = ([0, 1, 2].map(|d| b[d] - a[d]), [0, 1, 2].map(|d| c[d] - a[d]));
                let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
                0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
            })
            .sum()
    }

    #[test]
    fn subdivide_keeps_topology_area_and_counts() {
        for (base, genus) in [(tetrahedron(), 0), (torus(8, 6, 2.0, 0.5), 1), (square_grid(3), 0)] {
            let base_topology = topology(SurfaceMesh::new(&base).unwrap().connectivity());
            for k in 1..=4 {
                let fine = subdivide(&base, k);
                assert_eq!(fine.triangles.len(), k * k * base.triangles.len());
                // Manifold and consistently oriented, or SurfaceMesh::new would reject it.
                let mesh = SurfaceMesh::new(&fine).unwrap();
                let t = topology(mesh.connectivity());
                assert_eq!((t.genus, t.boundary_loops), (genus, base_topology.boundary_loops), "k = {k}");
                assert_eq!(t.euler_characteristic, base_topology.euler_characteristic);
                assert!((area(&fine) - area(&base)).abs() < 1e-9 * area(&base));
            }
        }
    }

    #[test]
    fn subdivide_keeps_the_input_vertices_in_place() {
        let base = cube(2);
        let fine = subdivide(&base, 3);
        assert_eq!(&fine.positions[..base.positions.len()], &base.positions[..]);
        // Every new vertex lies on the cube's surface (one coordinate at 0 or 1).
        assert!(fine.positions.iter().all(|p| p.iter().any(|&c| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12)));
    }
}
