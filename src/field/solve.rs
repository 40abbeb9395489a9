//! The power-field system: minimize the smoothness energy of z_f = e^{4iθ_f}
//!
//!   E(z) = Σ_{interior e=(f,g)} w_e |z_g − r_e z_f|²  +  Σ_f k_f |z_f − c_f|²,
//!
//! r_e = e^{4iρ_e} (transport, [`super::frames::transport_angles`]), over the
//! free faces with the constrained faces fixed (Ray et al. 2008 §4; Knöppel
//! et al. 2013 §5–6). The second sum holds the soft alignment terms
//! ([`SoftTargets`]): principal curvature, k_f = λ m_f, and orientation
//! strokes, k_f = λ_s m_f on the faces a stroke crosses. Its normal
//! equations A z = b have a Hermitian positive (semi)definite A, solved in the real form: each complex entry a becomes
//! the 2×2 block [[Re a, −Im a], [Im a, Re a]], which makes the real matrix
//! symmetric. Per connected set of free faces:
//!
//! - *driven* (it borders a fixed face, or a soft target pulls it):
//!   A is positive definite and z = A⁻¹ b;
//! - *undriven* (no features, no soft target): the smoothest unit field is the
//!   eigenvector of A z = μ M z with the smallest μ, found by inverse
//!   iteration with A + εM (ε tiny, to make it definite) — the same
//!   factorization as the driven solve, since the blocks are decoupled.

use super::frames::directed_transport;
use crate::error::Error;
use crate::mesh::{EdgeData, FaceData, FaceId, SurfaceMesh};
use crate::sparse::{Ldlt, PivotCheck, TriMat};
use nalgebra::Complex;

/// Shift ε (in units of the normalized mass) of the undriven eigenproblem:
/// small against the smallest eigenvalue of any sensible mesh (≈ (h/R)²),
/// large enough that A + εM factors stably.
const EIGEN_SHIFT: f64 = 1e-8;
/// Inverse iteration stops when the unit iterate changes by less than this.
const EIGEN_TOLERANCE: f64 = 1e-10;
/// … or when the eigenvalue estimate changes by less than this, relatively,
/// in one step. Where the smallest eigenvalues cluster (surfaces without
/// features: eight, sphere, torus) the estimate creeps down by 1e-5 per
/// step for a hundred steps while the singularities wander between equally
/// smooth places. Measured: stopping at 1e-6 ran into the 100-step cap on
/// eight.off and sphere.obj; at 1e-4 eight's field energy is 3% above the
/// capped run's (278.7 vs 269.6; on eight subdivided to 100k triangles 1%
/// *below* it) with the same singularity counts; the quad meshes of eight,
/// sphere and torus still meet every quality bound (minimum scaled Jacobian
/// 0.41 → 0.46, 0.47 → 0.58, 0.61 → 0.56); and the field stage at 100k
/// triangles takes 1.4 s instead of 4.3 s.
const EIGEN_QUOTIENT_TOLERANCE: f64 = 1e-4;
/// Steps always taken, so the start's high frequencies are damped.
const MIN_EIGEN_STEPS: usize = 8;

/// Everything the solve needs, precomputed by the caller.
pub(crate) struct PowerProblem<'a> {
    pub mesh: &'a SurfaceMesh,
    /// ρ_e per edge.
    pub transport: &'a EdgeData<f64>,
    /// w_e per edge (0 on the boundary).
    pub weights: &'a EdgeData<f64>,
    /// m_f = A_f / mean area.
    pub mass: &'a FaceData<f64>,
    /// θ_f of the fixed faces.
    pub fixed: &'a FaceData<Option<f64>>,
    /// The soft alignment terms (curvature, strokes).
    pub soft: &'a SoftTargets,
    /// Maximum number of inverse iteration steps.
    pub max_iterations: usize,
}

/// The soft alignment terms Σ_f k_f |z_f − c_f|², held as what they add to
/// the normal equations: k_f on the diagonal and k_f c_f on the right-hand
/// side. Terms on one face add up to one of the same form,
/// k|z − c|² + k'|z − c'|² = (k + k')|z − (kc + k'c')/(k + k')|² + const,
/// so one weight and one pull per face hold every source of targets.
pub(crate) struct SoftTargets {
    weight: FaceData<f64>,
    pull: FaceData<Complex<f64>>,
}

impl SoftTargets {
    /// No soft term on any of `faces` faces.
    pub fn new(faces: usize) -> Self {
        SoftTargets { weight: FaceData::filled(faces, 0.0), pull: FaceData::filled(faces, Complex::new(0.0, 0.0)) }
    }

    /// Adds k |z_f − c|² (k ≥ 0).
    pub fn add(&mut self, f: FaceId, k: f64, c: Complex<f64>) {
        self.weight[f] += k;
        self.pull[f] += c * k;
    }

    /// Whether the terms on `f` pull z_f away from 0 (a zero target only
    /// damps, and leaves the smoothest field to the eigenproblem).
    fn drives(&self, f: FaceId) -> bool {
        self.pull[f].norm() > 0.0
    }
}

/// Solves for z on every face (fixed faces get e^{4iθ}).
///
/// # Errors
/// [`Error::Linear`] when the LDLᵀ meets a non-positive pivot (the
/// assembled matrix is positive definite by construction, so this signals a
/// degenerate input such as faces of zero area).
pub(crate) fn solve_power_field(p: &PowerProblem) -> Result<FaceData<Complex<f64>>, Error> {
    let mesh = p.mesh;
    let mut z: FaceData<Complex<f64>> = FaceData::from_vec(
        mesh.faces()
            .map(|f| p.fixed[f].map_or(Complex::new(0.0, 0.0), |t| Complex::from_polar(1.0, 4.0 * t)))
            .collect(),
    );
    let slot = free_slots(p.fixed);
    let free: Vec<FaceId> = mesh.faces().filter(|&f| p.fixed[f].is_none()).collect();
    if free.is_empty() {
        return Ok(z);
    }
    let (component, driven) = free_components(p, &slot, free.len());

    let n = free.len();
    // 16 entries per interior edge between free faces, 4 per diagonal: an
    // exact-enough reservation instead of doubling (which can leave half unused).
    let mut triplets = TriMat::with_capacity((2 * n, 2 * n), 16 * mesh.edge_count() + 8 * n);
    let mut rhs = vec![Complex::new(0.0, 0.0); n];
    let mut add = |i: usize, j: usize, a: Complex<f64>| {
        triplets.add_triplet(2 * i, 2 * j, a.re);
        triplets.add_triplet(2 * i, 2 * j + 1, -a.im);
        triplets.add_triplet(2 * i + 1, 2 * j, a.im);
        triplets.add_triplet(2 * i + 1, 2 * j + 1, a.re);
    };
    for e in mesh.edges() {
        if mesh.is_boundary_edge(e) {
            continue;
        }
        let h = mesh.edge_halfedge(e);
        let (Some(f), Some(g)) = (mesh.face(h), mesh.face(mesh.twin(h))) else { continue };
        let (rho, _) = directed_transport(mesh, p.transport, h);
        let r = Complex::from_polar(1.0, 4.0 * rho);
        let w = p.weights[e];
        // ∂E/∂z̄ of w|z_g − r z_f|²: w(z_f − r̄ z_g) for f and w(z_g − r z_f) for g.
        match (slot[f.idx()], slot[g.idx()]) {
            (Some(i), Some(j)) => {
                add(i, i, Complex::new(w, 0.0));
                add(j, j, Complex::new(w, 0.0));
                add(i, j, -r.conj() * w);
                add(j, i, -r * w);
            }
            (Some(i), None) => {
                add(i, i, Complex::new(w, 0.0));
                rhs[i] += r.conj() * z[g] * w;
            }
            (None, Some(j)) => {
                add(j, j, Complex::new(w, 0.0));
                rhs[j] += r * z[f] * w;
            }
            (None, None) => {}
        }
    }
    for (i, &f) in free.iter().enumerate() {
        if p.soft.weight[f] > 0.0 {
            add(i, i, Complex::new(p.soft.weight[f], 0.0));
            rhs[i] += p.soft.pull[f];
        }
        if !driven[component[i]] {
            add(i, i, Complex::new(EIGEN_SHIFT * p.mass[f], 0.0));
        }
    }
    // The triplets are the largest temporary (three arrays of 16 entries per
    // interior edge): gone before the factorization allocates L.
    let matrix = triplets.to_csc();
    drop(triplets);
    let solver = Ldlt::factor(&matrix, PivotCheck::PositiveDefinite)?;
    drop(matrix);
    let flat = |c: &[Complex<f64>]| c.iter().flat_map(|z| [z.re, z.im]).collect::<Vec<f64>>();
    let unflat = |x: &[f64]| x.chunks_exact(2).map(|p| Complex::new(p[0], p[1])).collect::<Vec<_>>();

    let mut x = unflat(&solver.solve(&flat(&rhs)));
    if driven.iter().any(|d| !d) {
        inverse_iteration(p, &solver, &free, &component, &driven, &rhs, &mut x, flat, unflat);
    }
    for (i, &f) in free.iter().enumerate() {
        z[f] = x[i];
    }
    Ok(z)
}

/// Inverse iteration on the undriven components: x ← (A + εM)⁻¹ M x,
/// normalized per component. The start is a pseudo-random unit z per face,
/// hashed from the face id: intrinsic (independent of the embedding, so a
/// rigid motion gives the same field) and generic, so that on a symmetric
/// surface with a repeated smallest eigenvalue (a round sphere has a
/// 9-dimensional one) it does not single out a special member such as the
/// field with two index-1 poles.
#[allow(clippy::too_many_arguments)]
fn inverse_iteration(
    p: &PowerProblem,
    solver: &Ldlt,
    free: &[FaceId],
    component: &[usize],
    driven: &[bool],
    rhs: &[Complex<f64>],
    x: &mut [Complex<f64>],
    flat: impl Fn(&[Complex<f64>]) -> Vec<f64>,
    unflat: impl Fn(&[f64]) -> Vec<Complex<f64>>,
) {
    let components = driven.len();
    let undriven = |i: usize| !driven[component[i]];
    for (i, xi) in x.iter_mut().enumerate() {
        if undriven(i) {
            *xi = Complex::from_polar(1.0, hashed_angle(free[i].0));
        }
    }
    normalize(p, free, component, driven, x, components);
    let mut previous_quotient = f64::INFINITY;
    for step in 0..p.max_iterations {
        let b: Vec<Complex<f64>> =
            (0..free.len()).map(|i| if undriven(i) { x[i] * p.mass[free[i]] } else { rhs[i] }).collect();
        let mut y = unflat(&solver.solve(&flat(&b)));
        // Rayleigh quotient estimate: y ≈ x / (μ + ε), so μ ≈ ⟨x, Mx⟩ / ⟨x, My⟩ − ε.
        let (mut xmx, mut xmy) = (0.0, 0.0);
        for i in (0..free.len()).filter(|&i| undriven(i)) {
            let m = p.mass[free[i]];
            xmx += m * x[i].norm_sqr();
            xmy += m * (x[i].conj() * y[i]).re;
        }
        let quotient = xmx / xmy - EIGEN_SHIFT;
        normalize(p, free, component, driven, &mut y, components);
        let mut change = 0.0;
        let mut total = 0.0;
        for i in (0..free.len()).filter(|&i| undriven(i)) {
            let m = p.mass[free[i]];
            change += m * (y[i] - x[i]).norm_sqr();
            total += m;
        }
        x.copy_from_slice(&y);
        // The vector converges slowly within a nearly repeated eigenvalue
        // (symmetric surfaces), where any member is as smooth; the quotient
        // (the energy) converges quadratically faster, so it decides too.
        let settled = (quotient - previous_quotient).abs() <= EIGEN_QUOTIENT_TOLERANCE * quotient.abs();
        if change <= EIGEN_TOLERANCE * EIGEN_TOLERANCE * total || (step >= MIN_EIGEN_STEPS && settled) {
            break;
        }
        previous_quotient = quotient;
    }
}

/// An angle in [0, 2π) from a 64-bit mix of `id` (SplitMix64's finalizer).
fn hashed_angle(id: u32) -> f64 {
    let mut x = (id as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU
}

/// Scales each undriven component to mass-weighted mean |z|² = 1.
fn normalize(
    p: &PowerProblem,
    free: &[FaceId],
    component: &[usize],
    driven: &[bool],
    x: &mut [Complex<f64>],
    components: usize,
) {
    let mut norm = vec![0.0; components];
    let mut mass = vec![0.0; components];
    for (i, &f) in free.iter().enumerate() {
        norm[component[i]] += p.mass[f] * x[i].norm_sqr();
        mass[component[i]] += p.mass[f];
    }
    for (i, xi) in x.iter_mut().enumerate() {
        let c = component[i];
        if !driven[c] && norm[c] > 0.0 {
            *xi *= (mass[c] / norm[c]).sqrt();
        }
    }
}

/// Position of every free face among the unknowns.
fn free_slots(fixed: &FaceData<Option<f64>>) -> Vec<Option<usize>> {
    let mut next = 0;
    fixed
        .as_slice()
        .iter()
        .map(|t| {
            t.is_none().then(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}

/// Connected components of the free faces (through edges between free
/// faces), by unknown, and whether each is driven.
fn free_components(p: &PowerProblem, slot: &[Option<usize>], n: usize) -> (Vec<usize>, Vec<bool>) {
    let mesh = p.mesh;
    let mut label = vec![usize::MAX; n];
    let mut driven = Vec::new();
    let mut stack = Vec::new();
    for seed in mesh.faces() {
        let Some(s) = slot[seed.idx()] else { continue };
        if label[s] != usize::MAX {
            continue;
        }
        let c = driven.len();
        let mut is_driven = false;
        label[s] = c;
        stack.push(seed);
        while let Some(f) = stack.pop() {
            is_driven |= p.soft.drives(f);
            for h in mesh.face_halfedges(f) {
                let Some(g) = mesh.face(mesh.twin(h)) else { continue };
                match slot[g.idx()] {
                    Some(j) if label[j] == usize::MAX => {
                        label[j] = c;
                        stack.push(g);
                    }
                    Some(_) => {}
                    None => is_driven = true,
                }
            }
        }
        driven.push(is_driven);
    }
    (label, driven)
}
