//! Dense kernels of the supernodal factorization and solves, in plain Rust
//! over slices (no BLAS: the crate builds for wasm32 without dependencies).
//!
//! Matrices are column-major with a leading dimension. The loops run down
//! contiguous columns with 4 × 4 register blocks (four columns of the result,
//! four terms of the sum), so LLVM vectorizes them over rows with whatever
//! vector width the target has (SSE2, AVX, wasm simd128) and each loaded
//! entry feeds four multiply–adds.

/// Doubles of the `A` panel that one pass over the result keeps in cache
/// (256 KiB, the order of a core's L2): the sum over `t` is split into
/// blocks of about this many entries of `A`.
const PANEL_CACHE: usize = 32 * 1024;

/// `U −= A D Bᵀ` on the lower trapezoid, where `B` is the first `ncols` rows
/// of `A`: `u[i + j·ldu] −= Σ_t a[i + t·lda] · d[t] · a[j + t·lda]` for
/// `j < ncols`, `j <= i < nrows`, `t < d.len()`.
///
/// This is both the update of a supernode by a descendant (`A` the
/// descendant's rows that the supernode holds) and the trailing update of a
/// supernode's own columns by an already factored panel. Entries of `U`
/// just above the diagonal within a 4 × 4 block may be overwritten too;
/// callers keep nothing there (it is the unused upper triangle of a
/// diagonal block, or workspace).
pub(crate) fn sub_ldlt_product(u: &mut [f64], ldu: usize, a: &[f64], lda: usize, d: &[f64], nrows: usize, ncols: usize) {
    let kk = d.len();
    if nrows == 0 || ncols == 0 || kk == 0 {
        return;
    }
    debug_assert!(ncols <= nrows && ncols <= ldu && nrows <= lda);
    let kb = (PANEL_CACHE / nrows).clamp(4, 512) & !3;
    let mut t0 = 0;
    while t0 < kk {
        let t1 = (t0 + kb).min(kk);
        let mut j0 = 0;
        while j0 + 4 <= ncols {
            columns4(u, ldu, a, lda, d, t0..t1, j0, nrows);
            j0 += 4;
        }
        while j0 < ncols {
            column1(&mut u[j0 * ldu + j0..j0 * ldu + nrows], a, lda, d, t0..t1, j0, nrows);
            j0 += 1;
        }
        t0 = t1;
    }
}

/// Columns `j0..j0 + 4` of [`sub_ldlt_product`], rows `j0..nrows`, terms `ts`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn columns4(u: &mut [f64], ldu: usize, a: &[f64], lda: usize, d: &[f64], ts: std::ops::Range<usize>, j0: usize, nrows: usize) {
    let len = nrows - j0;
    let (c0, rest) = u[j0 * ldu + j0..].split_at_mut(ldu);
    let (c1, rest) = rest.split_at_mut(ldu);
    let (c2, c3) = rest.split_at_mut(ldu);
    let (c0, c1, c2, c3) = (&mut c0[..len], &mut c1[..len], &mut c2[..len], &mut c3[..len]);
    let col = |t: usize| &a[t * lda + j0..t * lda + nrows];
    // w[q] = d_t · a[j0 + q, t]: row j0 + q of D Bᵀ.
    let w = |t: usize| {
        let b = &a[t * lda + j0..t * lda + j0 + 4];
        [d[t] * b[0], d[t] * b[1], d[t] * b[2], d[t] * b[3]]
    };
    let mut t = ts.start;
    while t + 4 <= ts.end {
        let (a0, a1, a2, a3) = (col(t), col(t + 1), col(t + 2), col(t + 3));
        let (w0, w1, w2, w3) = (w(t), w(t + 1), w(t + 2), w(t + 3));
        for i in 0..len {
            let (x0, x1, x2, x3) = (a0[i], a1[i], a2[i], a3[i]);
            c0[i] -= x0 * w0[0] + x1 * w1[0] + x2 * w2[0] + x3 * w3[0];
            c1[i] -= x0 * w0[1] + x1 * w1[1] + x2 * w2[1] + x3 * w3[1];
            c2[i] -= x0 * w0[2] + x1 * w1[2] + x2 * w2[2] + x3 * w3[2];
            c3[i] -= x0 * w0[3] + x1 * w1[3] + x2 * w2[3] + x3 * w3[3];
        }
        t += 4;
    }
    while t < ts.end {
        let a0 = col(t);
        let w0 = w(t);
        for i in 0..len {
            let x0 = a0[i];
            c0[i] -= x0 * w0[0];
            c1[i] -= x0 * w0[1];
            c2[i] -= x0 * w0[2];
            c3[i] -= x0 * w0[3];
        }
        t += 1;
    }
}

/// Column `j0` of [`sub_ldlt_product`] (`c` its rows `j0..nrows`), terms `ts`.
#[inline(always)]
fn column1(c: &mut [f64], a: &[f64], lda: usize, d: &[f64], ts: std::ops::Range<usize>, j0: usize, nrows: usize) {
    let len = nrows - j0;
    let c = &mut c[..len];
    let col = |t: usize| &a[t * lda + j0..t * lda + nrows];
    let w = |t: usize| d[t] * a[t * lda + j0];
    let mut t = ts.start;
    while t + 4 <= ts.end {
        let (a0, a1, a2, a3) = (col(t), col(t + 1), col(t + 2), col(t + 3));
        let (w0, w1, w2, w3) = (w(t), w(t + 1), w(t + 2), w(t + 3));
        for i in 0..len {
            c[i] -= a0[i] * w0 + a1[i] * w1 + a2[i] * w2 + a3[i] * w3;
        }
        t += 4;
    }
    while t < ts.end {
        let (a0, w0) = (col(t), w(t));
        for i in 0..len {
            c[i] -= a0[i] * w0;
        }
        t += 1;
    }
}

/// `y −= A x` for the `y.len() × x.len()` matrix `A` (column-major, leading
/// dimension `lda`): the off-diagonal part of a forward solve.
pub(crate) fn sub_mat_vec(y: &mut [f64], a: &[f64], lda: usize, x: &[f64]) {
    let len = y.len();
    let col = |t: usize| &a[t * lda..t * lda + len];
    let mut t = 0;
    while t + 4 <= x.len() {
        let (a0, a1, a2, a3) = (col(t), col(t + 1), col(t + 2), col(t + 3));
        let (x0, x1, x2, x3) = (x[t], x[t + 1], x[t + 2], x[t + 3]);
        for i in 0..len {
            y[i] -= a0[i] * x0 + a1[i] * x1 + a2[i] * x2 + a3[i] * x3;
        }
        t += 4;
    }
    while t < x.len() {
        let (a0, x0) = (col(t), x[t]);
        for i in 0..len {
            y[i] -= a0[i] * x0;
        }
        t += 1;
    }
}

/// `Σ_i a[i] · b[i]` with four independent partial sums, so the loop
/// vectorizes (a single running sum is a serial dependency LLVM may not
/// reassociate).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut s = [0.0f64; 4];
    let (ac, bc) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for q in 0..4 {
            s[q] += x[q] * y[q];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ar.iter().zip(br) {
        tail += x * y;
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}
