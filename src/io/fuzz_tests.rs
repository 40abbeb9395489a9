//! Deterministic mutation fuzzing of every reader: the readers must return
//! `Ok` or `Err` on any byte sequence, never panic, never hang. The inputs
//! are valid files of each format with random edits (byte flips, inserted
//! tokens, deletions, truncation), plus random bytes behind each magic.

use super::{ply, read_mesh, stl, Format};

/// xorshift64: tiny, deterministic, good enough to choose mutations.
pub(crate) struct XorShift(pub(crate) u64);

impl XorShift {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Tokens that stress number parsing, index checks and counts.
const NASTY: &[&[u8]] = &[
    b"-1",
    b"0",
    b"4294967295",
    b"4294967296",
    b"18446744073709551616",
    b"99999999999999999999999",
    b"nan",
    b"-inf",
    b"1e999",
    b"/",
    b"//",
    b"\\\n",
    b"#",
    b"\r\n",
    b"\n",
    b" ",
    b"\xff",
    b"\xc3",
    b"\0",
    b"endsolid",
    b"facet",
    b"element",
    b"list",
    b"end_header\n",
    b"3",
    b"255",
];

pub(crate) fn seeds() -> Vec<Vec<u8>> {
    let tri = stl::tests::square();
    vec![
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nf 1/1 2/1 3/1\nf -4//1 -3//1 -1//1 -2//1\n".to_vec(),
        b"OFF\n4 2 0\n0 0 0\n1 0 0 # c\n0 1 0\n0 0 1\n3 0 1 2\n4 0 1 2 3 1 0 0\n".to_vec(),
        b"COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n".to_vec(),
        b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n".to_vec(),
        stl::tests::binary_stl(b"solid binary", &tri),
        ply::tests::sample("ascii"),
        ply::tests::sample("binary_little_endian"),
        ply::tests::sample("binary_big_endian"),
    ]
}

pub(crate) fn mutate(rng: &mut XorShift, seed: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(7) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] = rng.next() as u8;
            }
            2 => {
                let tok = NASTY[rng.below(NASTY.len())];
                b.splice(at..at, tok.iter().copied());
            }
            3 => {
                let end = (at + 1 + rng.below(16)).min(b.len());
                if at < end {
                    b.drain(at..end);
                }
            }
            4 => b.truncate(at),
            5 if !b.is_empty() => {
                let from = rng.below(b.len());
                let end = (from + 1 + rng.below(64)).min(b.len());
                let chunk = b[from..end].to_vec();
                b.splice(at..at, chunk);
            }
            _ => {
                // Overwrite a little-endian u32 with an extreme value (binary counts).
                if at + 4 <= b.len() {
                    let v = [0u32, 1, 2, 0x7fff_ffff, u32::MAX][rng.below(5)];
                    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
    b
}

/// Every way of reading `bytes`; panicking is the failure.
pub(crate) fn read_all_ways(bytes: &[u8]) {
    let _ = read_mesh(bytes, None);
    for f in Format::ALL {
        if let Ok(m) = read_mesh(bytes, Some(f)) {
            // A successful read never yields an index past the vertices.
            let n = m.positions.len() as u64;
            assert!(m.triangles.iter().flatten().all(|&i| u64::from(i) < n), "{f}: index out of range in Ok result");
        }
    }
}

/// Iterations: small by default; `RICCIQUAD_FUZZ_ITERS` raises it for a long run.
fn iterations(default: usize) -> usize {
    std::env::var("RICCIQUAD_FUZZ_ITERS").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

#[test]
fn mutated_files_never_panic() {
    let seeds = seeds();
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    for seed in &seeds {
        read_all_ways(seed);
        assert!(read_mesh(seed, None).is_ok(), "seed must be valid: {:?}", String::from_utf8_lossy(seed));
    }
    for _ in 0..iterations(3000) {
        let seed = &seeds[rng.below(seeds.len())];
        read_all_ways(&mutate(&mut rng, seed));
    }
}

#[test]
fn random_bytes_behind_magics_never_panic() {
    let mut rng = XorShift(12345);
    let magics: [&[u8]; 6] = [b"", b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n", b"OFF\n", b"solid x\n", b"v ", b"ply\nformat ascii 1.0\n"];
    for _ in 0..iterations(1500) {
        let mut b = magics[rng.below(magics.len())].to_vec();
        for _ in 0..rng.below(300) {
            b.push(rng.next() as u8);
        }
        read_all_ways(&b);
    }
}
