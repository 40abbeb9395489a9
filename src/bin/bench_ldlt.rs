//! Benchmark of `ricciquad::sparse::Ldlt` against `sprs-ldl` (same AMD
//! ordering), native or wasm32-wasip1. See `bench/README.md` for commands.
//!
//! Problems: the 5-point grid Laplacian + 1e-2·I at 100×100 and 316×316
//! unknowns, and the cotan Laplacian of `beetle.off` + 1e-6·I. For each,
//! the median over several runs of: analysis (ordering + symbolic), numeric
//! factorization, solve, and their sum; then a refactor (numeric only, same
//! pattern) as a Newton loop does it. Prints a table and one JSON line.
//!
//! Usage: `bench_ldlt [--runs N] [--mesh PATH]` (default mesh
//! `../shared/meshes/beetle.off`, relative to the working directory).
//!
//! sprs-ldl is LGPL: it is linked only into this binary, which needs the
//! `bench-sprs-ldl` feature, never into the library or the CLI.

use ricciquad::mesh::{cotan_weights, IndexedMesh, SurfaceMesh};
use ricciquad::sparse::{CsMat, Ldlt, LdltSymbolic, PivotCheck, TriMat};
use std::time::Instant;

fn main() {
    let mut runs = 7usize;
    let mut mesh_path = String::from("../shared/meshes/beetle.off");
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).unwrap_or(runs).max(1),
            "--mesh" => mesh_path = args.next().unwrap_or(mesh_path),
            other => {
                eprintln!("unknown argument {other}; usage: bench_ldlt [--runs N] [--mesh PATH]");
                std::process::exit(2);
            }
        }
    }

    let mut problems: Vec<(String, CsMat<f64>)> = vec![
        ("grid 100x100".into(), grid_laplacian(100, 100, 1e-2)),
        ("grid 316x316".into(), grid_laplacian(316, 316, 1e-2)),
    ];
    match beetle_laplacian(&mesh_path, 1e-6) {
        Ok(a) => problems.push(("beetle cotan".into(), a)),
        Err(e) => eprintln!("note: skipping the mesh problem ({mesh_path}: {e})"),
    }

    let target = if cfg!(target_arch = "wasm32") { "wasm32" } else { "native" };
    println!("LDLᵀ benchmark ({target}), median of {runs} runs, times in ms");
    println!(
        "{:<14} {:>7} {:>9} {:<9} {:>8} {:>8} {:>8} {:>8} {:>9} {:>9}",
        "problem", "n", "nnz(L)", "solver", "analyze", "factor", "solve", "total", "refactor", "residual"
    );
    let mut json = Vec::new();
    for (name, a) in &problems {
        let n = a.rows();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5).collect();
        let ours = bench_ours(a, &b, runs);
        let theirs = bench_sprs_ldl(a, &b, runs);
        for r in [&ours, &theirs] {
            println!(
                "{:<14} {:>7} {:>9} {:<9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>9.2} {:>9.1e}",
                name, n, r.nnz_l, r.solver, r.analyze, r.factor, r.solve, r.total, r.refactor, r.residual
            );
        }
        println!(
            "{:<14} ratio ours/sprs-ldl: total {:.2}, refactor {:.2}",
            "",
            ours.total / theirs.total,
            ours.refactor / theirs.refactor
        );
        for r in [&ours, &theirs] {
            json.push(format!(
                "{{\"problem\":\"{name}\",\"n\":{n},\"solver\":\"{}\",\"nnz_l\":{},\"analyze_ms\":{:.3},\"factor_ms\":{:.3},\"solve_ms\":{:.3},\"total_ms\":{:.3},\"refactor_ms\":{:.3},\"residual\":{:e}}}",
                r.solver, r.nnz_l, r.analyze, r.factor, r.solve, r.total, r.refactor, r.residual
            ));
        }
    }
    println!("{{\"target\":\"{target}\",\"runs\":{runs},\"results\":[{}]}}", json.join(","));
}

/// Medians of one solver on one problem (milliseconds).
struct Timing {
    solver: &'static str,
    nnz_l: usize,
    analyze: f64,
    factor: f64,
    solve: f64,
    total: f64,
    refactor: f64,
    residual: f64,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `once` (returning analyze, factor, solve, refactor times) `runs` times.
fn medians(runs: usize, mut once: impl FnMut() -> [f64; 4]) -> [f64; 5] {
    let samples: Vec<[f64; 4]> = (0..runs).map(|_| once()).collect();
    let col = |i: usize| median(samples.iter().map(|s| s[i]).collect());
    let total = median(samples.iter().map(|s| s[0] + s[1] + s[2]).collect());
    [col(0), col(1), col(2), total, col(3)]
}

fn bench_ours(a: &CsMat<f64>, b: &[f64], runs: usize) -> Timing {
    let mut x = Vec::new();
    let mut nnz_l = 0;
    let [analyze, factor, solve, total, refactor] = medians(runs, || {
        let t = Instant::now();
        let sym = LdltSymbolic::analyze(a).expect("analyze");
        let t_analyze = ms(t);
        let t = Instant::now();
        let mut ldlt = Ldlt::from_symbolic(sym, a, PivotCheck::PositiveDefinite).expect("factor");
        let t_factor = ms(t);
        let t = Instant::now();
        x = ldlt.solve(b);
        let t_solve = ms(t);
        let t = Instant::now();
        ldlt.refactor(a).expect("refactor");
        let t_refactor = ms(t);
        nnz_l = ldlt.nnz_l();
        [t_analyze, t_factor, t_solve, t_refactor]
    });
    Timing { solver: "ours", nnz_l, analyze, factor, solve, total, refactor, residual: relative_residual(a, &x, b) }
}

fn bench_sprs_ldl(a: &CsMat<f64>, b: &[f64], runs: usize) -> Timing {
    use sprs::{PermOwned, SymmetryCheck};
    use sprs_ldl::LdlSymbolic;
    let n = a.rows();
    let mut x = Vec::new();
    let mut nnz_l = 0;
    let [analyze, factor, solve, total, refactor] = medians(runs, || {
        // The same AMD ordering as ours, from the same crate (sprs-ldl's own
        // AMD option needs SuiteSparse's C library).
        let t = Instant::now();
        let indptr = a.proper_indptr();
        let (perm, _, _) = amd::order::<usize>(n, &indptr, a.indices(), &amd::Control::default()).expect("amd");
        let sym = LdlSymbolic::new_perm(a.view(), PermOwned::new(perm), SymmetryCheck::DontCheckSymmetry);
        let t_analyze = ms(t);
        let t = Instant::now();
        let mut ldl = sym.factor(a.view()).expect("sprs-ldl factor");
        let t_factor = ms(t);
        let t = Instant::now();
        x = ldl.solve(b);
        let t_solve = ms(t);
        let t = Instant::now();
        ldl.update(a.view()).expect("sprs-ldl update");
        let t_refactor = ms(t);
        nnz_l = ldl.nnz();
        [t_analyze, t_factor, t_solve, t_refactor]
    });
    Timing { solver: "sprs-ldl", nnz_l, analyze, factor, solve, total, refactor, residual: relative_residual(a, &x, b) }
}

fn relative_residual(a: &CsMat<f64>, x: &[f64], b: &[f64]) -> f64 {
    // Symmetric full storage: the CSC/CSR distinction does not matter.
    let mut ax = vec![0.0; a.rows()];
    for (j, col) in a.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            ax[i] += v * x[j];
        }
    }
    let r: f64 = ax.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum::<f64>().sqrt();
    r / b.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// 5-point Laplacian of an `nx × ny` grid plus `shift · I`.
fn grid_laplacian(nx: usize, ny: usize, shift: f64) -> CsMat<f64> {
    let n = nx * ny;
    let mut t = TriMat::with_capacity((n, n), 5 * n);
    for y in 0..ny {
        for x in 0..nx {
            let i = y * nx + x;
            let mut diag = shift;
            for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                if xx >= 0 && yy >= 0 && (xx as usize) < nx && (yy as usize) < ny {
                    t.add_triplet(i, yy as usize * nx + xx as usize, -1.0);
                    diag += 1.0;
                }
            }
            t.add_triplet(i, i, diag);
        }
    }
    t.to_csc()
}

/// Cotan Laplacian (paper Eq. 7 weights) of an OFF mesh plus `shift · I`.
fn beetle_laplacian(path: &str, shift: f64) -> Result<CsMat<f64>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let mesh = SurfaceMesh::new(&parse_off(&text)?).map_err(|e| e.to_string())?;
    let lengths = mesh.edge_lengths();
    let w = cotan_weights(mesh.connectivity(), &lengths);
    let n = mesh.vertex_count();
    let mut t = TriMat::with_capacity((n, n), n + 4 * mesh.edge_count());
    for v in 0..n {
        t.add_triplet(v, v, shift);
    }
    for e in mesh.edges() {
        let [i, j] = mesh.edge_vertices(e).map(|v| v.idx());
        let we = w.as_slice()[e.idx()];
        t.add_triplet(i, i, we);
        t.add_triplet(j, j, we);
        t.add_triplet(i, j, -we);
        t.add_triplet(j, i, -we);
    }
    Ok(t.to_csc())
}

/// A minimal OFF reader (the crate's `io` module is written separately):
/// header, counts, positions, then polygons fanned into triangles.
fn parse_off(text: &str) -> Result<IndexedMesh, String> {
    let mut tokens = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(str::split_whitespace);
    if tokens.next() != Some("OFF") {
        return Err("missing OFF header".into());
    }
    let mut num = |what: &str| -> Result<f64, String> {
        tokens.next().and_then(|t| t.parse().ok()).ok_or_else(|| format!("bad or missing {what}"))
    };
    let (nv, nf) = (num("vertex count")? as usize, num("face count")? as usize);
    num("edge count")?;
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        positions.push([num("x")?, num("y")?, num("z")?]);
    }
    let mut triangles = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k = num("polygon size")? as usize;
        let ids: Vec<u32> = (0..k).map(|_| num("index").map(|v| v as u32)).collect::<Result<_, _>>()?;
        for c in 1..k.saturating_sub(1) {
            triangles.push([ids[0], ids[c], ids[c + 1]]);
        }
    }
    Ok(IndexedMesh { positions, triangles })
}
