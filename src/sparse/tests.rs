//! Unit tests of the sparse LDLᵀ: solutions checked by their residual,
//! structure checked against a brute-force symbolic elimination.

use super::*;

/// SplitMix64: a tiny deterministic generator, so tests need no dependency.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Weighted Laplacian of a random graph on `n` vertices with about `m`
/// edges, plus `shift · I`: SPD for `shift > 0`.
fn random_laplacian(n: usize, m: usize, shift: f64, rng: &mut Rng) -> CsMat<f64> {
    let mut t = TriMat::new((n, n));
    for i in 0..n {
        t.add_triplet(i, i, shift);
    }
    for _ in 0..m {
        let (i, j) = (rng.below(n), rng.below(n));
        if i != j {
            let w = 0.1 + rng.unit();
            t.add_triplet(i, i, w);
            t.add_triplet(j, j, w);
            t.add_triplet(i, j, -w);
            t.add_triplet(j, i, -w);
        }
    }
    t.to_csc()
}

/// The `n × n` matrix with the given `(row, col, value)` entries, in CSC.
fn matrix(n: usize, entries: &[(usize, usize, f64)]) -> CsMat<f64> {
    let mut t = TriMat::new((n, n));
    for &(i, j, v) in entries {
        t.add_triplet(i, j, v);
    }
    t.to_csc()
}

/// 5-point Laplacian of an `nx × ny` grid plus `shift · I`.
fn grid_laplacian(nx: usize, ny: usize, shift: f64) -> CsMat<f64> {
    let n = nx * ny;
    let mut t = TriMat::new((n, n));
    let id = |x: usize, y: usize| y * nx + x;
    for y in 0..ny {
        for x in 0..nx {
            let i = id(x, y);
            t.add_triplet(i, i, shift);
            let mut link = |j: usize| {
                t.add_triplet(i, i, 1.0);
                t.add_triplet(j, j, 1.0);
                t.add_triplet(i, j, -1.0);
                t.add_triplet(j, i, -1.0);
            };
            if x + 1 < nx {
                link(id(x + 1, y));
            }
            if y + 1 < ny {
                link(id(x, y + 1));
            }
        }
    }
    t.to_csc()
}

fn mat_vec(a: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.rows()];
    for (outer, vec) in a.outer_iterator().enumerate() {
        for (inner, &v) in vec.iter() {
            let (r, c) = if a.is_csc() { (inner, outer) } else { (outer, inner) };
            y[r] += v * x[c];
        }
    }
    y
}

fn relative_residual(a: &CsMat<f64>, x: &[f64], b: &[f64]) -> f64 {
    let ax = mat_vec(a, x);
    let r: f64 = ax.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt();
    let nb: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    r / nb.max(f64::MIN_POSITIVE)
}

fn random_rhs(n: usize, rng: &mut Rng) -> Vec<f64> {
    (0..n).map(|_| rng.unit() - 0.5).collect()
}

#[test]
fn random_spd_laplacians_solve_to_small_residual() {
    let mut rng = Rng(7);
    for &(n, m) in &[(1, 0), (2, 1), (5, 8), (60, 150), (400, 1200)] {
        let a = random_laplacian(n, m, 1e-2, &mut rng);
        let b = random_rhs(n, &mut rng);
        let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
        let x = ldlt.solve(&b);
        let res = relative_residual(&a, &x, &b);
        assert!(res < 1e-10, "n = {n}: residual {res:e}");
        assert_eq!(ldlt.inertia(), Inertia { positive: n, negative: 0 });
    }
}

/// Many right-hand sides at once give what one solve each gives (to
/// rounding: the operations are the same, in another order), on a grid with
/// wide supernodes and on a random pattern; 0 columns is a no-op and a
/// wrong length an error.
#[test]
fn many_right_hand_sides_solve_like_one_at_a_time() {
    let mut rng = Rng(11);
    for a in [grid_laplacian(30, 20, 1e-2), random_laplacian(300, 900, 1e-2, &mut rng)] {
        let n = a.rows();
        let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
        for count in [1, 3, 16] {
            let columns: Vec<Vec<f64>> = (0..count).map(|_| random_rhs(n, &mut rng)).collect();
            let mut block: Vec<f64> = columns.concat();
            ldlt.try_solve_many_in_place(&mut block, count).unwrap();
            for (c, b) in columns.iter().enumerate() {
                let one = ldlt.solve(b);
                let many = &block[c * n..(c + 1) * n];
                let diff = one.iter().zip(many).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
                let size = one.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                assert!(diff <= 1e-12 * size, "n = {n}, {count} columns, column {c}: {diff:e}");
                assert!(relative_residual(&a, many, b) < 1e-10);
            }
        }
        ldlt.try_solve_many_in_place(&mut [], 0).unwrap();
        assert!(matches!(ldlt.try_solve_many_in_place(&mut vec![0.0; n + 1], 1), Err(SparseError::DimensionMismatch { .. })));
    }
}

#[test]
fn csr_input_gives_the_same_solution() {
    let mut rng = Rng(11);
    let a = random_laplacian(80, 250, 0.5, &mut rng);
    let b = random_rhs(80, &mut rng);
    let x_csc = solve_spd(&a, &b).unwrap();
    let a_csr = a.to_csr();
    assert!(!a_csr.is_csc());
    let x_csr = solve_spd(&a_csr, &b).unwrap();
    for (p, q) in x_csc.iter().zip(&x_csr) {
        assert!((p - q).abs() < 1e-12 * (1.0 + p.abs()));
    }
}

#[test]
fn grid_laplacian_is_solved_with_less_fill_than_the_band() {
    let (nx, ny) = (30, 30);
    let a = grid_laplacian(nx, ny, 1e-2);
    let n = nx * ny;
    let mut rng = Rng(3);
    let b = random_rhs(n, &mut rng);
    let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
    assert!(relative_residual(&a, &ldlt.solve(&b), &b) < 1e-10);
    // The natural (banded) order fills the whole band: about n · nx entries.
    assert!(ldlt.nnz_l() < n * nx / 2, "nnz(L) = {} with AMD", ldlt.nnz_l());
}

/// Brute-force symbolic Cholesky of the permuted pattern: node k's
/// neighbours above k form a clique after eliminating k.
fn brute_force_fill(a: &CsMat<f64>, perm: &[u32]) -> Vec<Vec<bool>> {
    let n = a.rows();
    let mut iperm = vec![0usize; n];
    for (k, &p) in perm.iter().enumerate() {
        iperm[p as usize] = k;
    }
    let mut s = vec![vec![false; n]; n];
    for (j, vec) in a.outer_iterator().enumerate() {
        for (i, _) in vec.iter() {
            s[iperm[i]][iperm[j]] = true;
            s[iperm[j]][iperm[i]] = true;
        }
    }
    for k in 0..n {
        let below: Vec<usize> = (k + 1..n).filter(|&r| s[r][k]).collect();
        for &p in &below {
            for &q in &below {
                s[p][q] = true;
            }
        }
    }
    s
}

#[test]
fn structure_of_l_matches_brute_force_elimination() {
    let mut rng = Rng(5);
    for seed_n in [12usize, 40, 150] {
        let a = random_laplacian(seed_n, 2 * seed_n, 1.0, &mut rng);
        let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
        let sym = ldlt.symbolic();
        let full = brute_force_fill(&a, sym.permutation());
        let (colptr, rowind, values) = ldlt.l_columns();
        let mut structural = 0;
        for j in 0..seed_n {
            let expected: Vec<u32> = (j + 1..seed_n).filter(|&r| full[r][j]).map(|r| r as u32).collect();
            structural += expected.len();
            let (rows, vals) = (&rowind[colptr[j]..colptr[j + 1]], &values[colptr[j]..colptr[j + 1]]);
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {j} rows ascending");
            // The stored pattern holds every structural nonzero; the rest
            // are amalgamation zeros, which no update may reach.
            for r in &expected {
                assert!(rows.contains(r), "column {j} lacks row {r}");
            }
            for (r, v) in rows.iter().zip(vals) {
                if !expected.contains(r) {
                    assert_eq!(*v, 0.0, "explicit zero ({r}, {j})");
                }
            }
        }
        assert_eq!(ldlt.nnz_l(), structural, "nnz(L) counts the structural nonzeros");
        assert!(sym.stored_entries() >= structural + seed_n);
        // The etree parent of j is the first off-diagonal row of column j.
        for (j, p) in sym.etree().enumerate() {
            let first = (j + 1..seed_n).find(|&r| full[r][j]);
            assert_eq!(p, first, "parent of {j}");
        }
    }
}

#[test]
fn permutation_is_a_permutation() {
    let mut rng = Rng(9);
    let a = random_laplacian(100, 300, 1.0, &mut rng);
    let sym = LdltSymbolic::analyze(&a).unwrap();
    let mut seen = vec![false; 100];
    for &p in sym.permutation() {
        assert!(!seen[p as usize]);
        seen[p as usize] = true;
    }
    assert!(seen.iter().all(|&s| s));
}

#[test]
fn refactor_with_new_values_reuses_storage_and_solves() {
    let mut rng = Rng(13);
    let a1 = random_laplacian(200, 600, 0.1, &mut rng);
    let mut ldlt = Ldlt::factor(&a1, PivotCheck::PositiveDefinite).unwrap();
    let d_ptr = ldlt.d().as_ptr();
    for step in 0..3 {
        // Same pattern, new values: scale off-diagonals, keep diagonal dominance.
        let mut a2 = a1.clone();
        let factor = 0.5 + 0.2 * step as f64;
        for (outer, mut vec) in a2.outer_iterator_mut().enumerate() {
            for (inner, v) in vec.iter_mut() {
                if inner != outer {
                    *v *= factor;
                }
            }
        }
        ldlt.refactor(&a2).unwrap();
        assert_eq!(ldlt.d().as_ptr(), d_ptr, "refactor must not reallocate");
        let b = random_rhs(200, &mut rng);
        assert!(relative_residual(&a2, &ldlt.solve(&b), &b) < 1e-10);
    }
}

#[test]
fn from_symbolic_shares_one_analysis() {
    let mut rng = Rng(17);
    let a = random_laplacian(50, 120, 1.0, &mut rng);
    let sym = std::sync::Arc::new(LdltSymbolic::analyze(&a).unwrap());
    let f1 = Ldlt::from_symbolic(sym.clone(), &a, PivotCheck::PositiveDefinite).unwrap();
    let f2 = Ldlt::from_symbolic(sym.clone(), &a, PivotCheck::NonZero).unwrap();
    assert!(std::sync::Arc::ptr_eq(f1.symbolic(), f2.symbolic()));
    assert_eq!(f1.d(), f2.d());
}

#[test]
fn refactor_rejects_a_different_pattern() {
    let mut rng = Rng(19);
    let a = random_laplacian(30, 60, 1.0, &mut rng);
    let other = grid_laplacian(5, 6, 1.0);
    let mut ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!(ldlt.refactor(&other), Err(SparseError::PatternMismatch));
    // Invalidated: solves give NaN rather than a stale answer.
    assert!(ldlt.solve(&vec![1.0; 30]).iter().all(|v| v.is_nan()));
    ldlt.refactor(&a).unwrap();
    let b = random_rhs(30, &mut rng);
    assert!(relative_residual(&a, &ldlt.solve(&b), &b) < 1e-10);
    let sym = LdltSymbolic::analyze(&a).unwrap();
    assert_eq!(
        Ldlt::from_symbolic(sym, &grid_laplacian(2, 2, 1.0), PivotCheck::NonZero).unwrap_err(),
        SparseError::PatternMismatch
    );
}

#[test]
fn indefinite_diagonal_reports_the_negative_pivot() {
    let a = matrix(5, &[(0, 0, 2.0), (1, 1, 3.0), (2, 2, 1.0), (3, 3, -4.0), (4, 4, 5.0)]);
    let err = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap_err();
    assert_eq!(err, SparseError::NotPositiveDefinite { pivot: 3, value: -4.0 });
    assert_eq!(err.code(), "not_positive_definite");
}

#[test]
fn indefinite_schur_complement_names_the_second_pivot() {
    // [[1, 2], [2, 1]]: both diagonals positive, the second pivot is 1 − 4 = −3.
    let a = matrix(2, &[(0, 0, 1.0), (1, 1, 1.0), (0, 1, 2.0), (1, 0, 2.0)]);
    let second = LdltSymbolic::analyze(&a).unwrap().permutation()[1] as usize;
    match Ldlt::factor(&a, PivotCheck::PositiveDefinite) {
        Err(SparseError::NotPositiveDefinite { pivot, value }) => {
            assert_eq!(pivot, second);
            assert!((value + 3.0).abs() < 1e-14);
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
    // It is nonsingular, so NonZero factors it, with inertia (1, 1).
    let ldlt = Ldlt::factor(&a, PivotCheck::NonZero).unwrap();
    assert_eq!(ldlt.inertia(), Inertia { positive: 1, negative: 1 });
    let x = ldlt.solve(&[3.0, 3.0]);
    assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14);
}

#[test]
fn singular_laplacian_is_detected() {
    // A path graph Laplacian without shift has the constant null vector.
    let a = grid_laplacian(20, 1, 0.0);
    for check in [PivotCheck::PositiveDefinite, PivotCheck::NonZero] {
        let err = Ldlt::factor(&a, check).unwrap_err();
        assert!(matches!(
            err,
            SparseError::NotPositiveDefinite { .. } | SparseError::ZeroPivot { .. }
        ));
    }
}

/// The symmetric quasi-definite `[[H, Bᵀ], [B, −C]]`: `H` given (`n × n`),
/// `B` with `per_row` entries `coupling(rng)` in random columns of each of
/// its `m` rows, and `−C` diagonal with entries `diagonal(rng)` (negative
/// for a quasi-definite matrix).
fn quasi_definite(
    h: &CsMat<f64>,
    m: usize,
    per_row: usize,
    coupling: impl Fn(&mut Rng) -> f64,
    diagonal: impl Fn(&mut Rng) -> f64,
    rng: &mut Rng,
) -> CsMat<f64> {
    let n = h.rows();
    let mut t = TriMat::new((n + m, n + m));
    for (j, col) in h.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            t.add_triplet(i, j, v);
        }
    }
    for r in 0..m {
        for _ in 0..per_row {
            let c = rng.below(n);
            let v = coupling(rng);
            t.add_triplet(n + r, c, v);
            t.add_triplet(c, n + r, v);
        }
        t.add_triplet(n + r, n + r, diagonal(rng));
    }
    t.to_csc()
}

#[test]
fn quasi_definite_kkt_is_solved_with_nonzero_check() {
    // [[H, Bᵀ], [B, −εI]] with H SPD, B a sparse random m × n block.
    let mut rng = Rng(23);
    let (n, m, eps) = (120, 30, 1e-2);
    let h = random_laplacian(n, 400, 1.0, &mut rng);
    let k = quasi_definite(&h, m, 4, |rng| rng.unit() + 0.5, |_| -eps, &mut rng);
    assert!(matches!(
        Ldlt::factor(&k, PivotCheck::PositiveDefinite),
        Err(SparseError::NotPositiveDefinite { .. })
    ));
    let ldlt = Ldlt::factor(&k, PivotCheck::NonZero).unwrap();
    assert_eq!(ldlt.inertia(), Inertia { positive: n, negative: m });
    let b = random_rhs(n + m, &mut rng);
    let x = ldlt.solve(&b);
    let res = relative_residual(&k, &x, &b);
    assert!(res < 1e-10, "KKT residual {res:e}");
}

#[test]
fn not_square_is_rejected() {
    let a: CsMat<f64> = CsMat::new_csc((2, 3), vec![0, 1, 2, 2], vec![0, 1], vec![1.0, 1.0]);
    let err = LdltSymbolic::analyze(&a).unwrap_err();
    assert_eq!(err, SparseError::NotSquare { rows: 2, cols: 3 });
    assert_eq!(Ldlt::factor(&a, PivotCheck::NonZero).unwrap_err(), err);
    assert_eq!(solve_spd(&a, &[1.0, 2.0]).unwrap_err(), err);
}

#[test]
fn non_finite_entries_are_located() {
    let mut t = TriMat::new((3, 3));
    for (i, j, v) in [(0, 0, 2.0), (1, 1, 2.0), (2, 2, 2.0), (2, 1, f64::NAN), (1, 2, 1.0)] {
        t.add_triplet(i, j, v);
    }
    let csc = t.to_csc();
    assert_eq!(solve_spd(&csc, &[1.0; 3]).unwrap_err(), SparseError::NonFinite { row: 2, col: 1 });
    let csr = t.to_csr();
    assert_eq!(solve_spd(&csr, &[1.0; 3]).unwrap_err(), SparseError::NonFinite { row: 2, col: 1 });
    assert_eq!(solve_spd(&matrix(1, &[(0, 0, f64::INFINITY)]), &[1.0]).unwrap_err(), SparseError::NonFinite { row: 0, col: 0 });
}

#[test]
fn edge_cases_empty_and_one_by_one() {
    let empty: CsMat<f64> = CsMat::zero((0, 0));
    let ldlt = Ldlt::factor(&empty, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!((ldlt.dim(), ldlt.nnz_l()), (0, 0));
    assert!(ldlt.solve(&[]).is_empty());

    assert_eq!(solve_spd(&matrix(1, &[(0, 0, 4.0)]), &[2.0]).unwrap(), vec![0.5]);
    let zero = matrix(1, &[(0, 0, 0.0)]);
    assert_eq!(Ldlt::factor(&zero, PivotCheck::NonZero).unwrap_err(), SparseError::ZeroPivot { pivot: 0 });

    // No stored entries at all: every pivot is a structural zero.
    let hollow: CsMat<f64> = CsMat::zero((3, 3));
    assert!(matches!(
        Ldlt::factor(&hollow, PivotCheck::PositiveDefinite),
        Err(SparseError::NotPositiveDefinite { value, .. }) if value == 0.0
    ));
}

#[test]
fn dimension_mismatch_is_an_error_in_try_solve() {
    let a = grid_laplacian(3, 3, 1.0);
    let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!(ldlt.try_solve(&[1.0; 4]).unwrap_err(), SparseError::DimensionMismatch { expected: 9, got: 4 });
    assert_eq!(solve_spd(&a, &[1.0; 10]).unwrap_err(), SparseError::DimensionMismatch { expected: 9, got: 10 });
}

#[test]
#[should_panic(expected = "right-hand side has 2 entries, expected 9")]
fn solve_panics_on_a_wrong_length() {
    let ldlt = Ldlt::factor(&grid_laplacian(3, 3, 1.0), PivotCheck::PositiveDefinite).unwrap();
    let _ = ldlt.solve(&[1.0, 2.0]);
}

#[test]
fn duplicate_triplets_are_summed() {
    let mut t = TriMat::new((2, 2));
    for (i, j, v) in [(0, 0, 1.0), (0, 0, 1.0), (1, 1, 3.0), (0, 1, 0.5), (1, 0, 0.5), (0, 1, 0.5), (1, 0, 0.5)] {
        t.add_triplet(i, j, v);
    }
    let a = csc_from_triplets(2, &t);
    assert_eq!(a.nnz(), 4);
    // [[2, 1], [1, 3]] x = [3, 4] has x = (1, 1).
    let x = solve_spd(&a, &[3.0, 4.0]).unwrap();
    assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14);
}

#[test]
fn error_codes_are_distinct_and_messages_nonempty() {
    let all = [
        SparseError::NotSquare { rows: 1, cols: 2 },
        SparseError::NotPositiveDefinite { pivot: 0, value: -1.0 },
        SparseError::ZeroPivot { pivot: 0 },
        SparseError::PatternMismatch,
        SparseError::NonFinite { row: 0, col: 0 },
        SparseError::DimensionMismatch { expected: 1, got: 2 },
        SparseError::TooLarge { dim: usize::MAX },
    ];
    let codes: std::collections::HashSet<_> = all.iter().map(|e| e.code()).collect();
    assert_eq!(codes.len(), all.len());
    for e in &all {
        assert!(!e.to_string().is_empty());
        assert!(e.code().chars().all(|c| c.is_ascii_lowercase() || c == '_'));
    }
}

// ---- Supernodal factorization ------------------------------------------------

/// `a ⊗ b` for a sparse `a` and a dense symmetric `b` (`p × p`): every entry
/// of `a` becomes a dense block, so the columns of `L` come in groups with
/// equal structure, i.e. wide supernodes.
fn kron_dense(a: &CsMat<f64>, b: &[&[f64]]) -> CsMat<f64> {
    let (n, p) = (a.rows(), b.len());
    let mut t = TriMat::new((n * p, n * p));
    for (j, col) in a.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            for (r, row) in b.iter().enumerate() {
                for (c, &w) in row.iter().enumerate() {
                    t.add_triplet(p * i + r, p * j + c, v * w);
                }
            }
        }
    }
    t.to_csc()
}

/// Dense LDLᵀ (no pivoting) of `PAPᵀ` in the factorization's order:
/// returns `(L, d)` with `L` row-major, unit diagonal.
fn dense_reference(a: &CsMat<f64>, perm: &[u32]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let n = a.rows();
    let mut iperm = vec![0usize; n];
    for (k, &p) in perm.iter().enumerate() {
        iperm[p as usize] = k;
    }
    let mut c = vec![vec![0.0; n]; n];
    for (j, col) in a.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            c[iperm[i]][iperm[j]] += v;
        }
    }
    let mut l = vec![vec![0.0; n]; n];
    let mut d = vec![0.0; n];
    for j in 0..n {
        d[j] = c[j][j] - (0..j).map(|t| l[j][t] * l[j][t] * d[t]).sum::<f64>();
        l[j][j] = 1.0;
        for i in j + 1..n {
            l[i][j] = (c[i][j] - (0..j).map(|t| l[i][t] * l[j][t] * d[t]).sum::<f64>()) / d[j];
        }
    }
    (l, d)
}

/// Widths of the supernodes, and the number of explicit zeros relaxed
/// amalgamation added (stored entries minus the structural ones minus the
/// unused upper triangles of the diagonal blocks).
fn supernode_stats(sym: &LdltSymbolic) -> (Vec<usize>, usize) {
    let widths: Vec<usize> = (0..sym.supernode_count()).map(|s| sym.supernode(s).1).collect();
    let upper: usize = widths.iter().map(|k| k * (k - 1) / 2).sum();
    (widths.clone(), sym.stored_entries() - upper - sym.nnz_l() - sym.dim())
}

#[test]
fn supernodal_factor_matches_a_dense_reference() {
    let mut rng = Rng(29);
    let s3: [&[f64]; 3] = [&[2.0, 0.5, 0.25], &[0.5, 2.0, 0.5], &[0.25, 0.5, 2.0]];
    let cases = [
        random_laplacian(90, 200, 0.1, &mut rng),
        grid_laplacian(9, 11, 1e-2),
        kron_dense(&random_laplacian(40, 90, 0.5, &mut rng), &s3),
    ];
    for a in &cases {
        let ldlt = Ldlt::factor(a, PivotCheck::PositiveDefinite).unwrap();
        let (l, d) = dense_reference(a, ldlt.symbolic().permutation());
        for (k, (&ours, &theirs)) in ldlt.d().iter().zip(&d).enumerate() {
            assert!((ours - theirs).abs() <= 1e-12 * theirs.abs(), "d[{k}] = {ours} vs {theirs}");
        }
        let (colptr, rowind, values) = ldlt.l_columns();
        let mut seen = 0;
        for j in 0..a.rows() {
            for q in colptr[j]..colptr[j + 1] {
                let i = rowind[q] as usize;
                assert!((values[q] - l[i][j]).abs() <= 1e-12 * (1.0 + l[i][j].abs()), "L[{i}, {j}]");
                seen += (l[i][j] != 0.0) as usize;
            }
        }
        // Every nonzero of the dense L is in the stored pattern.
        let dense_nonzeros: usize = (0..a.rows()).map(|i| (0..i).filter(|&j| l[i][j] != 0.0).count()).sum();
        assert_eq!(seen, dense_nonzeros);
    }
}

#[test]
fn supernodes_of_many_sizes_solve_to_small_residual() {
    let mut rng = Rng(31);
    let s2: [&[f64]; 2] = [&[1.0, 0.5], &[0.5, 1.0]];
    let s4: [&[f64]; 4] = [&[3.0, 1.0, 0.0, 0.5], &[1.0, 3.0, 1.0, 0.0], &[0.0, 1.0, 3.0, 1.0], &[0.5, 0.0, 1.0, 3.0]];
    let cases = [
        ("sparse random", random_laplacian(3000, 4500, 1e-3, &mut rng)),
        ("dense-ish random", random_laplacian(300, 6000, 1e-3, &mut rng)),
        ("grid", grid_laplacian(70, 60, 1e-4)),
        ("grid ⊗ 2×2", kron_dense(&grid_laplacian(40, 30, 1e-2), &s2)),
        ("random ⊗ 4×4", kron_dense(&random_laplacian(200, 500, 0.1, &mut rng), &s4)),
    ];
    let (mut widest, mut amalgamated) = (0, 0);
    for (name, a) in &cases {
        let n = a.rows();
        let ldlt = Ldlt::factor(a, PivotCheck::PositiveDefinite).unwrap();
        let (widths, zeros) = supernode_stats(ldlt.symbolic());
        assert_eq!(widths.iter().sum::<usize>(), n);
        widest = widest.max(*widths.iter().max().unwrap());
        amalgamated += zeros;
        let b = random_rhs(n, &mut rng);
        let res = relative_residual(a, &ldlt.solve(&b), &b);
        assert!(res < 1e-10, "{name}: residual {res:e}");
        assert_eq!(ldlt.inertia(), Inertia { positive: n, negative: 0 }, "{name}");
    }
    // The cases exercise wide supernodes (several panels) and amalgamation.
    assert!(widest > 2 * 32, "widest supernode {widest}");
    assert!(amalgamated > 0);
}

#[test]
fn refactor_gives_the_same_factors_as_a_fresh_factorization() {
    let mut rng = Rng(37);
    let a1 = grid_laplacian(50, 40, 1e-2);
    let mut ldlt = Ldlt::factor(&a1, PivotCheck::PositiveDefinite).unwrap();
    // New edge weights (symmetric, a function of the edge), diagonal
    // dominant again: the same pattern, other values.
    let mut a2 = a1.clone();
    let mut diag = vec![1e-2; a2.rows()];
    for (j, mut col) in a2.outer_iterator_mut().enumerate() {
        for (i, v) in col.iter_mut() {
            if i != j {
                *v *= 1.0 + ((i.min(j) * 31 + i.max(j) * 17) % 13) as f64 / 10.0;
                diag[j] += v.abs();
            }
        }
    }
    for (j, mut col) in a2.outer_iterator_mut().enumerate() {
        for (i, v) in col.iter_mut() {
            if i == j {
                *v = diag[j] * (1.0 + 0.1 * rng.unit());
            }
        }
    }
    ldlt.refactor(&a2).unwrap();
    let fresh = Ldlt::from_symbolic(ldlt.symbolic().clone(), &a2, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!(ldlt.d(), fresh.d());
    assert_eq!(ldlt.l_columns(), fresh.l_columns());
    let b = random_rhs(a2.rows(), &mut rng);
    assert!(relative_residual(&a2, &ldlt.solve(&b), &b) < 1e-10);
}

#[test]
fn failing_pivots_name_the_original_row_anywhere_in_the_order() {
    let a = grid_laplacian(30, 30, 1e-2);
    let n = a.rows();
    let sym = std::sync::Arc::new(LdltSymbolic::analyze(&a).unwrap());
    let perm = sym.permutation().to_vec();
    let mut ldlt = Ldlt::from_symbolic(sym.clone(), &a, PivotCheck::PositiveDefinite).unwrap();
    // The last supernode (the top separator) is wide: fail inside it too.
    let (f, k, _, _) = sym.supernode(sym.supernode_count() - 1);
    assert!(k > 8);
    for pos in [0, 1, n / 3, n / 2, f, f + k / 2, n - 1] {
        let v = perm[pos] as usize;
        // A negative diagonal at v leaves the pivots before v alone (they
        // belong to a leading block of the SPD matrix) and makes v's negative.
        let mut bad = a.clone();
        for (j, mut col) in bad.outer_iterator_mut().enumerate() {
            for (i, x) in col.iter_mut() {
                if i == v && j == v {
                    *x = -1.0;
                }
            }
        }
        match ldlt.refactor(&bad) {
            Err(SparseError::NotPositiveDefinite { pivot, value }) => {
                assert_eq!(pivot, v, "position {pos}");
                assert!(value < 0.0);
            }
            other => panic!("position {pos}: expected NotPositiveDefinite, got {other:?}"),
        }
        assert!(ldlt.d().iter().all(|x| x.is_nan()));
        assert!(ldlt.solve(&vec![1.0; n]).iter().all(|x| x.is_nan()));
        // Zeroing v's row and column (explicit zeros, same pattern) makes
        // its pivot exactly zero: NonZero names it.
        let mut hollow = a.clone();
        for (j, mut col) in hollow.outer_iterator_mut().enumerate() {
            for (i, x) in col.iter_mut() {
                if i == v || j == v {
                    *x = 0.0;
                }
            }
        }
        let err = Ldlt::from_symbolic(sym.clone(), &hollow, PivotCheck::NonZero).unwrap_err();
        assert_eq!(err, SparseError::ZeroPivot { pivot: v }, "position {pos}");
        ldlt.refactor(&a).unwrap();
    }
    let b = vec![1.0; n];
    assert!(relative_residual(&a, &ldlt.solve(&b), &b) < 1e-10);
}

#[test]
fn quasi_definite_with_supernodes_has_the_right_inertia() {
    // [[H ⊗ S, Bᵀ], [B, −C]] with H a grid Laplacian: wide supernodes that
    // mix positive and negative pivots.
    let mut rng = Rng(41);
    let s2: [&[f64]; 2] = [&[1.0, 0.5], &[0.5, 1.0]];
    let h = kron_dense(&grid_laplacian(20, 20, 0.1), &s2);
    let (n, m) = (h.rows(), 150);
    let kkt = quasi_definite(&h, m, 6, |rng| rng.unit() - 0.5, |rng| -0.1 - rng.unit(), &mut rng);
    let ldlt = Ldlt::factor(&kkt, PivotCheck::NonZero).unwrap();
    assert_eq!(ldlt.inertia(), Inertia { positive: n, negative: m });
    let b = random_rhs(n + m, &mut rng);
    let res = relative_residual(&kkt, &ldlt.solve(&b), &b);
    assert!(res < 1e-10, "KKT residual {res:e}");
}

#[test]
fn many_disconnected_components_are_factored_independently() {
    let mut rng = Rng(43);
    let mut blocks = Vec::new();
    let mut n = 0;
    for c in 0..60 {
        // Components of sizes 1 to 40, some isolated vertices.
        let size = 1 + (c * 7) % 40;
        blocks.push((n, random_laplacian(size, 3 * size, 0.05, &mut rng)));
        n += size;
    }
    let mut t2 = TriMat::new((n, n));
    for (offset, a) in &blocks {
        for (j, col) in a.outer_iterator().enumerate() {
            for (i, &v) in col.iter() {
                t2.add_triplet(offset + i, offset + j, v);
            }
        }
    }
    let a = t2.to_csc();
    let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
    let roots = ldlt.symbolic().etree().filter(|p| p.is_none()).count();
    assert!(roots >= blocks.len(), "{roots} etree roots for {} components", blocks.len());
    let b = random_rhs(n, &mut rng);
    assert!(relative_residual(&a, &ldlt.solve(&b), &b) < 1e-10);
    assert_eq!(ldlt.inertia().positive, n);
}

#[test]
fn two_by_two_matrices() {
    // Coupled: one supernode of two columns (or two of one), L₂₁ = 1/2.
    let a = matrix(2, &[(0, 0, 2.0), (1, 1, 2.0), (0, 1, 1.0), (1, 0, 1.0)]);
    let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!(ldlt.nnz_l(), 1);
    assert_eq!(ldlt.l_columns().2, vec![0.5]);
    assert_eq!(ldlt.d(), &[2.0, 1.5]);
    let x = ldlt.solve(&[3.0, 3.0]);
    assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 1.0).abs() < 1e-15);
    // Decoupled: no entry of L at all.
    let ldlt = Ldlt::factor(&matrix(2, &[(0, 0, 4.0), (1, 1, -2.0)]), PivotCheck::NonZero).unwrap();
    assert_eq!(ldlt.nnz_l(), 0);
    assert_eq!(ldlt.inertia(), Inertia { positive: 1, negative: 1 });
    assert_eq!(ldlt.solve(&[2.0, 2.0]), vec![0.5, -1.0]);
}
