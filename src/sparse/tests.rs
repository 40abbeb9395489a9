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
    for seed_n in [12usize, 40] {
        let a = random_laplacian(seed_n, 2 * seed_n, 1.0, &mut rng);
        let ldlt = Ldlt::factor(&a, PivotCheck::PositiveDefinite).unwrap();
        let sym = ldlt.symbolic();
        let full = brute_force_fill(&a, sym.permutation());
        let (colptr, rowind) = ldlt.l_structure();
        let mut rows = crate::sparse::symbolic::RowPatterns::new(seed_n);
        for j in 0..seed_n {
            let expected: Vec<u32> = (j + 1..seed_n).filter(|&r| full[r][j]).map(|r| r as u32).collect();
            assert_eq!(&rowind[colptr[j]..colptr[j + 1]], expected.as_slice(), "column {j}");
            // Row j's pattern (walked by the numeric phase) holds the same entries, transposed.
            let parents: Vec<u32> = sym.etree().map(|p| p.map_or(u32::MAX, |p| p as u32)).collect();
            let mut row: Vec<u32> = rows.of_row(j, &sym.c_row[sym.c_ptr[j]..sym.c_ptr[j + 1]], |i| parents[i]).to_vec();
            row.sort_unstable();
            let expected_row: Vec<u32> = (0..j).filter(|&c| full[j][c]).map(|c| c as u32).collect();
            assert_eq!(row, expected_row, "row {j}");
        }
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
    let mut t = TriMat::new((5, 5));
    for (i, v) in [2.0, 3.0, 1.0, -4.0, 5.0].into_iter().enumerate() {
        t.add_triplet(i, i, v);
    }
    let err = Ldlt::factor(&t.to_csc(), PivotCheck::PositiveDefinite).unwrap_err();
    assert_eq!(err, SparseError::NotPositiveDefinite { pivot: 3, value: -4.0 });
    assert_eq!(err.code(), "not_positive_definite");
}

#[test]
fn indefinite_schur_complement_names_the_second_pivot() {
    // [[1, 2], [2, 1]]: both diagonals positive, the second pivot is 1 − 4 = −3.
    let mut t = TriMat::new((2, 2));
    for (i, j, v) in [(0, 0, 1.0), (1, 1, 1.0), (0, 1, 2.0), (1, 0, 2.0)] {
        t.add_triplet(i, j, v);
    }
    let a = t.to_csc();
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

#[test]
fn quasi_definite_kkt_is_solved_with_nonzero_check() {
    // [[H, Bᵀ], [B, −εI]] with H SPD, B a sparse random m × n block.
    let mut rng = Rng(23);
    let (n, m, eps) = (120, 30, 1e-2);
    let h = random_laplacian(n, 400, 1.0, &mut rng);
    let mut t = TriMat::new((n + m, n + m));
    for (j, vec) in h.outer_iterator().enumerate() {
        for (i, &v) in vec.iter() {
            t.add_triplet(i, j, v);
        }
    }
    for r in 0..m {
        for _ in 0..4 {
            let c = rng.below(n);
            let v = rng.unit() + 0.5;
            t.add_triplet(n + r, c, v);
            t.add_triplet(c, n + r, v);
        }
        t.add_triplet(n + r, n + r, -eps);
    }
    let k = t.to_csc();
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
    let mut t = TriMat::new((1, 1));
    t.add_triplet(0, 0, f64::INFINITY);
    assert_eq!(solve_spd(&t.to_csc(), &[1.0]).unwrap_err(), SparseError::NonFinite { row: 0, col: 0 });
}

#[test]
fn edge_cases_empty_and_one_by_one() {
    let empty: CsMat<f64> = CsMat::zero((0, 0));
    let ldlt = Ldlt::factor(&empty, PivotCheck::PositiveDefinite).unwrap();
    assert_eq!((ldlt.dim(), ldlt.nnz_l()), (0, 0));
    assert!(ldlt.solve(&[]).is_empty());

    let mut t = TriMat::new((1, 1));
    t.add_triplet(0, 0, 4.0);
    assert_eq!(solve_spd(&t.to_csc(), &[2.0]).unwrap(), vec![0.5]);

    let mut t = TriMat::new((1, 1));
    t.add_triplet(0, 0, 0.0);
    assert_eq!(Ldlt::factor(&t.to_csc(), PivotCheck::NonZero).unwrap_err(), SparseError::ZeroPivot { pivot: 0 });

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
