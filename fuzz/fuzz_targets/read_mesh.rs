//! Any bytes through format sniffing and the reader it picks; a successful
//! read must also survive an exact round trip through the OBJ writer.
#![no_main]
use libfuzzer_sys::fuzz_target;
use ricciquad::io::{read_mesh, write_obj, Format};

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = read_mesh(data, None) {
        let n = m.positions.len();
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
        let back = read_mesh(write_obj(&m.positions, &m.triangles).as_bytes(), Some(Format::Obj))
            .expect("written OBJ must read back");
        assert_eq!(back.triangles, m.triangles);
        // NaN payloads are not kept by text (all NaN print as "NaN").
        let bits = |p: &[[f64; 3]]| {
            p.iter().flatten().map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() }).collect::<Vec<_>>()
        };
        assert_eq!(bits(&back.positions), bits(&m.positions));
    }
});
