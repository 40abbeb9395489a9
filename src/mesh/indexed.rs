//! The unchecked indexed form of a triangle mesh, as file readers produce it.

use serde::{Deserialize, Serialize};

/// Vertex positions and triangles by vertex index (0-based), exactly as read.
/// Nothing is validated; [`SurfaceMesh::new`](super::SurfaceMesh::new) does that.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IndexedMesh {
    /// One `[x, y, z]` per vertex.
    pub positions: Vec<[f64; 3]>,
    /// One CCW `[i, j, k]` per triangle.
    pub triangles: Vec<[u32; 3]>,
}

/// A triangle that names one vertex twice: no area, whatever the positions.
pub fn has_repeated_vertex(t: &[u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[2] == t[0]
}

/// Corners of `t` collinear to rounding: twice its area at most 1e-14 of
/// its longest edge squared (a few ulps: the cross product of two parallel
/// edges rounds to that). The test every validation and repair uses for a
/// face of zero area.
pub fn is_collinear(positions: &[[f64; 3]], t: &[u32; 3]) -> bool {
    let [a, b, c] = t.map(|i| nalgebra::Vector3::from(positions[i as usize]));
    let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
    (b - a).cross(&(c - a)).norm() <= 1e-14 * longest
}

impl IndexedMesh {
    /// Removes vertices no triangle uses and renumbers the triangles.
    /// Returns how many were removed.
    pub fn remove_unreferenced_vertices(&mut self) -> usize {
        let mut used = vec![false; self.positions.len()];
        for t in &self.triangles {
            for &i in t {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
        }
        let mut new_index = vec![u32::MAX; self.positions.len()];
        let mut kept = Vec::with_capacity(self.positions.len());
        for (i, p) in self.positions.iter().enumerate() {
            if used[i] {
                new_index[i] = kept.len() as u32;
                kept.push(*p);
            }
        }
        let removed = self.positions.len() - kept.len();
        if removed > 0 {
            for t in &mut self.triangles {
                for i in t.iter_mut() {
                    if let Some(&n) = new_index.get(*i as usize) {
                        *i = n;
                    }
                }
            }
            self.positions = kept;
        }
        removed
    }
}
