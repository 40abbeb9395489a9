//! Any bytes through the PLY reader: no panic, and a successful read only
//! names existing vertices.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = ricciquad::io::read_ply(data) {
        let n = m.positions.len();
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
    }
});
