//! Closest-point queries against many triangles or segments: a uniform grid
//! of buckets (each primitive listed in every cell its bounding box touches),
//! searched in growing rings of cells around the query until no closer
//! primitive can exist. Used by the quality report for Hausdorff distances,
//! feature preservation and "closest input face" lookups; sized to about one
//! cell per primitive, so memory stays linear (300k triangles ≈ a few MB).

use crate::mesh::Vec3;

/// The nearest primitive to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPrimitive {
    /// Index of the primitive in the list the grid was built from.
    pub index: usize,
    /// The closest point on it.
    pub point: Vec3,
    /// Distance from the query to `point`.
    pub distance: f64,
}

#[derive(Clone, Debug)]
enum Primitives {
    Triangles(Vec<[Vec3; 3]>),
    Segments(Vec<[Vec3; 2]>),
}

/// A bucket grid over triangles or segments; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct PrimitiveGrid {
    primitives: Primitives,
    origin: Vec3,
    cell: f64,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    items: Vec<u32>,
    /// Each primitive's bounding box: a primitive whose box is no closer
    /// than the best distance found needs no exact test.
    boxes: Vec<(Vec3, Vec3)>,
}

impl PrimitiveGrid {
    /// A grid over triangles. O(n) cells and entries for well-shaped input.
    pub fn triangles(triangles: Vec<[Vec3; 3]>) -> Self {
        let boxes = triangles.iter().map(|t| bbox(t)).collect();
        Self::build(Primitives::Triangles(triangles), boxes)
    }

    /// A grid over segments.
    pub fn segments(segments: Vec<[Vec3; 2]>) -> Self {
        let boxes = segments.iter().map(|s| bbox(s)).collect();
        Self::build(Primitives::Segments(segments), boxes)
    }

    /// Number of primitives.
    pub fn len(&self) -> usize {
        match &self.primitives {
            Primitives::Triangles(t) => t.len(),
            Primitives::Segments(s) => s.len(),
        }
    }

    /// True when there is no primitive.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn build(primitives: Primitives, boxes: Vec<(Vec3, Vec3)>) -> Self {
        let n = boxes.len();
        let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
        let mut extent_sum = 0.0;
        for (a, b) in &boxes {
            lo = lo.inf(a);
            hi = hi.sup(b);
            extent_sum += (b - a).max();
        }
        if n == 0 {
            lo = Vec3::zeros();
            hi = Vec3::zeros();
        }
        let diagonal = (hi - lo).norm();
        // About one primitive per cell; never more than 4n + 64 cells.
        let mut cell = (extent_sum / n.max(1) as f64).max(diagonal * 1e-6).max(f64::MIN_POSITIVE);
        let dims_for = |cell: f64| -> [usize; 3] { std::array::from_fn(|i| ((hi[i] - lo[i]) / cell) as usize + 1) };
        let mut dims = dims_for(cell);
        while dims.iter().product::<usize>() > 4 * n + 64 {
            cell *= 1.25;
            dims = dims_for(cell);
        }
        let mut grid =
            PrimitiveGrid { primitives, origin: lo, cell, dims, cell_start: Vec::new(), items: Vec::new(), boxes: Vec::new() };
        let cells = dims.iter().product::<usize>();
        let mut count = vec![0u32; cells + 1];
        for (a, b) in &boxes {
            grid.for_cells(a, b, |c| count[c + 1] += 1);
        }
        for i in 0..cells {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[cells] as usize];
        for (k, (a, b)) in boxes.iter().enumerate() {
            grid.for_cells(a, b, |c| {
                items[fill[c] as usize] = k as u32;
                fill[c] += 1;
            });
        }
        grid.cell_start = count;
        grid.items = items;
        grid.boxes = boxes;
        grid
    }

    fn cell_of(&self, p: &Vec3) -> [usize; 3] {
        std::array::from_fn(|i| {
            let x = ((p[i] - self.origin[i]) / self.cell).floor();
            (x.max(0.0) as usize).min(self.dims[i] - 1)
        })
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    fn for_cells(&self, a: &Vec3, b: &Vec3, mut f: impl FnMut(usize)) {
        let (ca, cb) = (self.cell_of(a), self.cell_of(b));
        for z in ca[2]..=cb[2] {
            for y in ca[1]..=cb[1] {
                for x in ca[0]..=cb[0] {
                    f(self.cell_index([x, y, z]));
                }
            }
        }
    }

    /// The squared distance from `p` to primitive `k`'s bounding box, a
    /// lower bound on its squared distance to the primitive.
    fn box_distance_squared(&self, k: usize, p: &Vec3) -> f64 {
        let (lo, hi) = &self.boxes[k];
        // Plain comparisons, not `f64::max`: on wasm32 that is a call into
        // libm (its NaN rule is not the instruction's), and this is the
        // innermost test of every closest-point query. A point below `lo`
        // and above `hi` at once cannot happen, so one branch per axis.
        (0..3)
            .map(|i| {
                let gap = if p[i] < lo[i] { lo[i] - p[i] } else if p[i] > hi[i] { p[i] - hi[i] } else { 0.0 };
                gap * gap
            })
            .sum()
    }

    /// The primitives listed in `cell`.
    fn cell_items(&self, cell: usize) -> &[u32] {
        &self.items[self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize]
    }

    /// Primitive `k` as the answer for `p` when it is closer than `bound`
    /// (its bounding box is tested first).
    fn if_closer(&self, k: usize, p: &Vec3, bound: f64) -> Option<ClosestPrimitive> {
        if self.box_distance_squared(k, p) >= bound * bound {
            return None;
        }
        let point = self.distance_to(k, p);
        let distance = (point - p).norm();
        (distance < bound).then_some(ClosestPrimitive { index: k, point, distance })
    }

    fn distance_to(&self, k: usize, p: &Vec3) -> Vec3 {
        match &self.primitives {
            Primitives::Triangles(t) => closest_on_triangle(p, &t[k]),
            Primitives::Segments(s) => closest_on_segment(p, &s[k][0], &s[k][1]),
        }
    }

    /// A lower bound on the distance from `p` to anything outside the block
    /// of cells within Chebyshev distance `r` of cell `c`: the distance from
    /// `p`'s projection onto the grid box to the nearest side of the block
    /// that still has cells beyond it (projection onto a box is
    /// non-expansive, so this bounds the distance from `p` too).
    fn unexplored_bound(&self, p: &Vec3, c: [usize; 3], r: usize) -> f64 {
        let mut bound = f64::INFINITY;
        for i in 0..3 {
            let lo = self.origin[i];
            let x = p[i].clamp(lo, lo + self.dims[i] as f64 * self.cell);
            if c[i] > r {
                bound = bound.min(x - (lo + (c[i] - r) as f64 * self.cell));
            }
            if c[i] + r + 1 < self.dims[i] {
                bound = bound.min(lo + (c[i] + r + 1) as f64 * self.cell - x);
            }
        }
        bound.max(0.0)
    }

    /// The nearest primitive to `p`; `None` when there is none.
    ///
    /// Searches the rings of cells at Chebyshev distance r = 0, 1, … around
    /// the cell of `p` (projected onto the grid box) and stops once the best
    /// distance found is within the distance to the unexplored cells.
    pub fn closest(&self, p: &Vec3) -> Option<ClosestPrimitive> {
        self.closest_where(p, |_| true)
    }

    /// The nearest primitive to `p` among those whose index `accept`s;
    /// `None` when there is none. The search of [`Self::closest`], skipping
    /// the others (the re-tessellation projects a vertex onto the faces of
    /// its own patch, or the segments of its own curve, this way).
    pub fn closest_where(&self, p: &Vec3, accept: impl Fn(usize) -> bool) -> Option<ClosestPrimitive> {
        self.search(p, accept, -1.0)
    }

    /// A primitive within `radius` of `p` (the first one found, not
    /// necessarily the nearest), or the nearest one when none is that
    /// close: what a directed Hausdorff maximum needs to know of a sample
    /// once `radius` is the largest distance found so far.
    pub fn closest_unless_within(&self, p: &Vec3, radius: f64) -> Option<ClosestPrimitive> {
        self.closest_where_unless_within(p, |_| true, radius)
    }

    /// [`Self::closest_unless_within`] among the primitives `accept`ed (a
    /// point already on a primitive, within a rounding `radius`, needs no
    /// further search for its projection).
    pub fn closest_where_unless_within(
        &self,
        p: &Vec3,
        accept: impl Fn(usize) -> bool,
        radius: f64,
    ) -> Option<ClosestPrimitive> {
        self.search(p, accept, radius)
    }

    /// The search of [`Self::closest_where`], stopping early at a primitive
    /// within `enough` of `p`.
    fn search(&self, p: &Vec3, accept: impl Fn(usize) -> bool, enough: f64) -> Option<ClosestPrimitive> {
        if self.is_empty() {
            return None;
        }
        let c = self.cell_of(p);
        let mut best: Option<ClosestPrimitive> = None;
        let max_ring = *self.dims.iter().max().unwrap();
        for r in 0..=max_ring {
            let lo: [usize; 3] = std::array::from_fn(|i| c[i].saturating_sub(r));
            let hi: [usize; 3] = std::array::from_fn(|i| (c[i] + r).min(self.dims[i] - 1));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let ring = [x, y, z].iter().zip(&c).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
                        if ring != r {
                            continue;
                        }
                        let cell = self.cell_index([x, y, z]);
                        for &k in self.cell_items(cell) {
                            if !accept(k as usize) {
                                continue;
                            }
                            let bound = best.map_or(f64::INFINITY, |b| b.distance);
                            if let Some(hit) = self.if_closer(k as usize, p, bound) {
                                best = Some(hit);
                                if hit.distance <= enough {
                                    return best;
                                }
                            }
                        }
                    }
                }
            }
            if best.is_some_and(|b| b.distance <= self.unexplored_bound(p, c, r)) {
                break;
            }
        }
        best
    }
}

impl PrimitiveGrid {
    /// The nearest primitive to `p`, given a `hint` primitive near it (the
    /// answer for the previous of a run of nearby queries: the samples of
    /// one triangle, in order). The hint's distance `d` bounds the answer,
    /// so only the cells of the box `p ± d` can hold a closer primitive:
    /// one with a point `x` closer than `d` is listed in the cell of `x`,
    /// and that cell lies in the box. When `d` is small next to a cell this
    /// visits 1–8 cells instead of the 27 of the first two rings; a box of
    /// more cells falls back to [`Self::closest`]. The answer is exact.
    pub fn closest_near(&self, p: &Vec3, hint: Option<usize>) -> Option<ClosestPrimitive> {
        let Some(k) = hint.filter(|&k| k < self.len()) else { return self.closest(p) };
        let q = self.distance_to(k, p);
        let mut best = ClosestPrimitive { index: k, point: q, distance: (q - p).norm() };
        let reach = Vec3::repeat(best.distance);
        let (lo, hi) = (self.cell_of(&(p - reach)), self.cell_of(&(p + reach)));
        if (0..3).map(|i| hi[i] - lo[i] + 1).product::<usize>() > 27 {
            return self.closest(p);
        }
        self.for_cells(&(p - reach), &(p + reach), |cell| {
            for &k in self.cell_items(cell) {
                if let Some(hit) = self.if_closer(k as usize, p, best.distance) {
                    best = hit;
                }
            }
        });
        Some(best)
    }

    /// Distance from `p` to primitive `k` (an index into the list the grid
    /// was built from): a cheap upper bound on the distance to the nearest
    /// one, for early breaks in Hausdorff loops.
    pub fn distance_to_primitive(&self, k: usize, p: &Vec3) -> f64 {
        (self.distance_to(k, p) - p).norm()
    }

    /// Every primitive within `radius` of `p` (each listed once, in
    /// increasing index order).
    pub fn within(&self, p: &Vec3, radius: f64) -> Vec<usize> {
        let mut out = Vec::new();
        if self.is_empty() {
            return out;
        }
        let r = Vec3::repeat(radius);
        self.for_cells(&(p - r), &(p + r), |cell| {
            for &k in self.cell_items(cell) {
                if (self.distance_to(k as usize, p) - p).norm() <= radius {
                    out.push(k as usize);
                }
            }
        });
        out.sort_unstable();
        out.dedup();
        out
    }
}

fn bbox(points: &[Vec3]) -> (Vec3, Vec3) {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in &points[1..] {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// The closest point to `p` on segment `a`–`b`.
pub(crate) fn closest_on_segment(p: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let d = b - a;
    let len2 = d.norm_squared();
    if len2 == 0.0 {
        return *a;
    }
    let t = ((p - a).dot(&d) / len2).clamp(0.0, 1.0);
    a + d * t
}

/// The closest point to `p` on triangle `t`, by the region of the
/// triangle's Voronoi diagram `p` projects into (vertex, edge, or face;
/// Ericson, "Real-Time Collision Detection", §5.1.5). A degenerate triangle
/// falls back to its three edges.
pub(crate) fn closest_on_triangle(p: &Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let sum = va + vb + vc;
    if sum == 0.0 || !sum.is_finite() {
        let candidates = [closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)];
        return candidates.into_iter().min_by(|x, y| (x - p).norm().total_cmp(&(y - p).norm())).unwrap();
    }
    a + ab * (vb / sum) + ac * (vc / sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn closest_point_on_a_triangle_by_region() {
        let t = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        assert!((closest_on_triangle(&v(0.2, 0.2, 3.0), &t) - v(0.2, 0.2, 0.0)).norm() < 1e-12);
        assert_eq!(closest_on_triangle(&v(-1.0, -1.0, 0.0), &t), v(0.0, 0.0, 0.0));
        assert_eq!(closest_on_triangle(&v(0.5, -2.0, 0.0), &t), v(0.5, 0.0, 0.0));
        let q = closest_on_triangle(&v(1.0, 1.0, 0.0), &t);
        assert!((q - v(0.5, 0.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn grid_search_matches_brute_force() {
        // A bumpy sheet of triangles and pseudo-random queries around it.
        let mut tris = Vec::new();
        let h = |x: f64, y: f64| 0.3 * (3.0 * x).sin() * (2.0 * y).cos();
        for j in 0..20 {
            for i in 0..20 {
                let (x, y) = (i as f64 * 0.1, j as f64 * 0.1);
                let p = |x: f64, y: f64| v(x, y, h(x, y));
                tris.push([p(x, y), p(x + 0.1, y), p(x + 0.1, y + 0.1)]);
                tris.push([p(x, y), p(x + 0.1, y + 0.1), p(x, y + 0.1)]);
            }
        }
        let grid = PrimitiveGrid::triangles(tris.clone());
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..600 {
            let p = if i % 2 == 0 {
                v(rnd() * 3.0 - 0.5, rnd() * 3.0 - 0.5, rnd() * 2.0 - 1.0)
            } else {
                let (x, y) = (rnd() * 2.0, rnd() * 2.0);
                v(x, y, h(x, y) + 0.02 * (rnd() - 0.5))
            };
            let brute = tris.iter().map(|t| (closest_on_triangle(&p, t) - p).norm()).fold(f64::INFINITY, f64::min);
            let found = grid.closest(&p).unwrap();
            assert!((found.distance - brute).abs() < 1e-12, "{p:?}: {} vs {brute}", found.distance);
            // Any hint, near or far, gives the same exact distance; near
            // the sheet (where hints are used) and away from it.
            for hint in [found.index, (found.index + 1) % tris.len(), tris.len() / 2] {
                let near = grid.closest_near(&p, Some(hint)).unwrap();
                assert!((near.distance - brute).abs() < 1e-12, "{p:?}, hint {hint}: {} vs {brute}", near.distance);
            }
        }
    }

    #[test]
    fn segments_too() {
        let grid =
            PrimitiveGrid::segments(vec![[v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0)], [v(0.0, 5.0, 0.0), v(0.0, 6.0, 0.0)]]);
        let c = grid.closest(&v(0.5, 1.0, 0.0)).unwrap();
        assert_eq!(c.index, 0);
        assert!((c.distance - 1.0).abs() < 1e-12);
        let c = grid.closest(&v(0.2, 5.5, 0.0)).unwrap();
        assert_eq!(c.index, 1);
        assert_eq!(grid.within(&v(0.0, 2.5, 0.0), 2.6), vec![0, 1]);
        assert_eq!(grid.within(&v(0.0, 2.5, 0.0), 2.4), Vec::<usize>::new());
    }
}
