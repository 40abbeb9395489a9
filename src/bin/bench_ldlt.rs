//! Benchmark of `ricciquad::sparse::Ldlt` against `sprs-ldl` (same AMD
//! ordering), native or wasm32-wasip1. See `bench/README.md` for commands.
//!
//! Problems: the 5-point grid Laplacian + 1e-2·I at 100×100 and 316×316
//! unknowns, the cotan Laplacian of `beetle.off` + 1e-6·I, and the cotan
//! Laplacian + 1e-6·I of `fandisk.off` with every triangle split 5 × 5
//! (`mesh::shapes::subdivide`, 361k triangles, ~180k unknowns: the size of
//! the pipeline's largest stages), also as the 2n × 2n matrix with every
//! entry `w` replaced by a 2 × 2 block (the cross field's pattern). For each,
//! the median over several runs (after one warm-up run) of: analysis (ordering + symbolic), numeric
//! factorization, solve, and their sum; then a refactor (numeric only, same
//! pattern) as a Newton loop does it. Prints a table and one JSON line.
//!
//! Usage: `bench_ldlt [--runs N] [--mesh PATH] [--big-mesh PATH] [--only TEXT]
//! [--ours-only]` (default meshes `../shared/meshes/beetle.off` and
//! `../shared/meshes/fandisk.off`, relative to the working directory;
//! `--only` keeps the problems whose name contains TEXT, `--ours-only` skips
//! sprs-ldl, e.g. to measure the peak memory of our factorization alone).
//!
//! sprs-ldl is LGPL: it is linked only into this binary, which needs the
//! `bench-sprs-ldl` feature, never into the library or the CLI.

use ricciquad::mesh::{cotan_weights, shapes, IndexedMesh, SurfaceMesh};
use ricciquad::sparse::{CsMat, Ldlt, LdltSymbolic, PivotCheck, TriMat};
use std::time::Instant;

fn main() {
    let mut runs = 7usize;
    let mut mesh_path = String::from("../shared/meshes/beetle.off");
    let mut big_mesh_path = String::from("../shared/meshes/fandisk.off");
    let mut only = String::new();
    let mut ours_only = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).unwrap_or(runs).max(1),
            "--mesh" => mesh_path = args.next().unwrap_or(mesh_path),
            "--big-mesh" => big_mesh_path = args.next().unwrap_or(big_mesh_path),
            "--only" => only = args.next().unwrap_or_default(),
            "--ours-only" => ours_only = true,
            other => {
                eprintln!(
                    "unknown argument {other}; usage: bench_ldlt [--runs N] [--mesh PATH] [--big-mesh PATH] [--only TEXT] [--ours-only]"
                );
                std::process::exit(2);
            }
        }
    }

    // Problems are built lazily, so `--only` skips building the big ones.
    type Build<'a> = Box<dyn Fn() -> Result<CsMat<f64>, String> + 'a>;
    let builders: Vec<(&str, Build)> = vec![
        ("grid 100x100", Box::new(|| Ok(grid_laplacian(100, 100, 1e-2)))),
        ("grid 316x316", Box::new(|| Ok(grid_laplacian(316, 316, 1e-2)))),
        ("beetle cotan", Box::new(|| mesh_laplacian(&mesh_path, 1, 1e-6))),
        ("fandisk5 cotan", Box::new(|| mesh_laplacian(&big_mesh_path, 5, 1e-6))),
        ("fandisk5 2x2", Box::new(|| mesh_laplacian(&big_mesh_path, 5, 1e-6).map(|a| blocks_2x2(&a)))),
    ];
    let mut problems: Vec<(String, CsMat<f64>)> = Vec::new();
    for (name, build) in builders.iter().filter(|(name, _)| name.contains(only.as_str())) {
        match build() {
            Ok(a) => problems.push((name.to_string(), a)),
            Err(e) => eprintln!("note: skipping {name} ({e})"),
        }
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
        let timings = bench_pair(a, &b, runs, ours_only);
        for r in &timings {
            println!(
                "{:<14} {:>7} {:>9} {:<9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>9.2} {:>9.1e}",
                name, n, r.nnz_l, r.solver, r.analyze, r.factor, r.solve, r.total, r.refactor, r.residual
            );
        }
        let sym = LdltSymbolic::analyze(a).expect("analyze");
        println!(
            "{:<14} ours: {} supernodes, {} stored entries of L and D ({:.3} × (nnz(L) + n))",
            "",
            sym.supernode_count(),
            sym.stored_entries(),
            sym.stored_entries() as f64 / (sym.nnz_l() + n) as f64
        );
        if let [ours, theirs] = &timings[..] {
            println!(
                "{:<14} ratio ours/sprs-ldl: total {:.2}, refactor {:.2}",
                "",
                ours.total / theirs.total,
                ours.refactor / theirs.refactor
            );
        }
        for r in &timings {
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

/// One run of one solver: analyze, factor, solve, refactor times, the
/// solution and nnz(L).
type Run = ([f64; 4], Vec<f64>, usize);

/// A solver under test: its name and one timed run.
type Solver = (&'static str, fn(&CsMat<f64>, &[f64]) -> Run);

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs both solvers (only ours if `ours_only`) `runs` times, alternating,
/// after one untimed warm-up run each. Alternating keeps a change in machine
/// load from favouring one solver; the warm-up matters under V8, where a wasm
/// function starts in the baseline compiler and is swapped for optimized
/// code only at a later call.
fn bench_pair(a: &CsMat<f64>, b: &[f64], runs: usize, ours_only: bool) -> Vec<Timing> {
    let all: [Solver; 2] = [("ours", run_ours), ("sprs-ldl", run_sprs_ldl)];
    let solvers = &all[..if ours_only { 1 } else { 2 }];
    for (_, run) in solvers {
        run(a, b);
    }
    let mut samples: Vec<Vec<Run>> = vec![Vec::new(); solvers.len()];
    for _ in 0..runs {
        for (s, (_, run)) in samples.iter_mut().zip(solvers) {
            s.push(run(a, b));
        }
    }
    let summarize = |name: &'static str, s: &[Run]| {
        let col = |i: usize| median(s.iter().map(|r| r.0[i]).collect());
        let (_, x, nnz_l) = &s[s.len() - 1];
        Timing {
            solver: name,
            nnz_l: *nnz_l,
            analyze: col(0),
            factor: col(1),
            solve: col(2),
            total: median(s.iter().map(|r| r.0[0] + r.0[1] + r.0[2]).collect()),
            refactor: col(3),
            residual: relative_residual(a, x, b),
        }
    };
    solvers.iter().zip(&samples).map(|((name, _), s)| summarize(name, s)).collect()
}

fn run_ours(a: &CsMat<f64>, b: &[f64]) -> Run {
    let t = Instant::now();
    let sym = LdltSymbolic::analyze(a).expect("analyze");
    let t_analyze = ms(t);
    let t = Instant::now();
    let mut ldlt = Ldlt::from_symbolic(sym, a, PivotCheck::PositiveDefinite).expect("factor");
    let t_factor = ms(t);
    let t = Instant::now();
    let x = ldlt.solve(b);
    let t_solve = ms(t);
    let t = Instant::now();
    ldlt.refactor(a).expect("refactor");
    let t_refactor = ms(t);
    ([t_analyze, t_factor, t_solve, t_refactor], x, ldlt.nnz_l())
}

fn run_sprs_ldl(a: &CsMat<f64>, b: &[f64]) -> Run {
    use sprs::{PermOwned, SymmetryCheck};
    use sprs_ldl::LdlSymbolic;
    // The same AMD ordering as ours, from the same crate (sprs-ldl's own
    // AMD option needs SuiteSparse's C library).
    let t = Instant::now();
    let indptr = a.proper_indptr();
    let (perm, _, _) = amd::order::<usize>(a.rows(), &indptr, a.indices(), &amd::Control::default()).expect("amd");
    let sym = LdlSymbolic::new_perm(a.view(), PermOwned::new(perm), SymmetryCheck::DontCheckSymmetry);
    let t_analyze = ms(t);
    let t = Instant::now();
    let mut ldl = sym.factor(a.view()).expect("sprs-ldl factor");
    let t_factor = ms(t);
    let t = Instant::now();
    let x = ldl.solve(b);
    let t_solve = ms(t);
    let t = Instant::now();
    ldl.update(a.view()).expect("sprs-ldl update");
    let t_refactor = ms(t);
    ([t_analyze, t_factor, t_solve, t_refactor], x, ldl.nnz())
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

/// Cotan Laplacian (paper Eq. 7 weights) plus `shift · I` of an OFF mesh
/// with every triangle split `k × k` (`k = 1`: the mesh itself).
fn mesh_laplacian(path: &str, k: usize, shift: f64) -> Result<CsMat<f64>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut indexed = parse_off(&text)?;
    if k > 1 {
        indexed = shapes::subdivide(&indexed, k);
    }
    let mesh = SurfaceMesh::new(&indexed).map_err(|e| e.to_string())?;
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

/// The `2n × 2n` matrix `a ⊗ S`, `S = [[1, ½], [½, 1]]`: each entry `w` of
/// `a` becomes the full 2 × 2 block `w·S` (unknowns `2i`, `2i + 1` for vertex
/// `i`), the pattern of the cross field's system (same graph, twice the
/// unknowns, coupled 2 × 2 blocks, so four times the entries of `L`). `w·I₂`
/// would decouple into two copies of `a`; `S` is SPD, so `a ⊗ S` is SPD.
fn blocks_2x2(a: &CsMat<f64>) -> CsMat<f64> {
    let n = a.rows();
    let mut t = TriMat::with_capacity((2 * n, 2 * n), 4 * a.nnz());
    for (j, col) in a.outer_iterator().enumerate() {
        for (i, &v) in col.iter() {
            for (r, c, s) in [(0, 0, 1.0), (1, 1, 1.0), (0, 1, 0.5), (1, 0, 0.5)] {
                t.add_triplet(2 * i + r, 2 * j + c, v * s);
            }
        }
    }
    t.to_csc()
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
