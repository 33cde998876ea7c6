//! Damaged files give errors, never panics: every truncation point and random byte
//! corruptions of real clips.

mod common;

use onbeat_motion::{parse_amc, parse_asf, parse_bvh, LoadOptions};

/// A small deterministic generator (no test dependency needed): xorshift64*.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Cut points: every byte of the header region, then evenly spread over the rest.
fn cuts(len: usize, header: usize) -> Vec<usize> {
    let mut out: Vec<usize> = (0..header.min(len)).collect();
    out.extend((0..300).map(|k| header + k * (len - header) / 300));
    out
}

fn corrupt(data: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut d = data.to_vec();
    let junk: &[u8] = b"{}#:.-+eE \r\n\t0123456789nanxyzXYZ";
    for _ in 0..1 + rng.below(4) {
        let i = rng.below(d.len());
        d[i] = junk[rng.below(junk.len())];
    }
    d
}

#[test]
fn damaged_bvh_never_panics() {
    let opts = LoadOptions::default();
    let data = common::read("131_01.bvh");
    let header = data.windows(6).position(|w| w == b"MOTION").unwrap() + 100;
    for cut in cuts(data.len(), header) {
        let r = parse_bvh(&data[..cut], "cut.bvh", &opts);
        if cut < data.len() - 2 {
            assert!(r.is_err(), "cut at {cut} accepted");
        }
    }
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let small = common::read("002_03.bvh");
    for _ in 0..300 {
        let _ = parse_bvh(&corrupt(&small, &mut rng), "bad.bvh", &opts);
    }
    // A header that announces absurdly many frames is an error, not an allocation abort.
    let text = String::from_utf8(data).unwrap();
    let huge = text.replacen("Frames: 994", "Frames: 99999999999999", 1);
    assert!(parse_bvh(huge.as_bytes(), "huge.bvh", &opts).is_err());
}

#[test]
fn damaged_asf_and_amc_never_panic() {
    let opts = LoadOptions::default();
    let asf_data = common::read("35.asf");
    let amc_data = common::read("35_18.amc");
    let asf = parse_asf(&asf_data, "35.asf").unwrap();
    for cut in cuts(asf_data.len(), 0) {
        let _ = parse_asf(&asf_data[..cut], "cut.asf");
    }
    for cut in cuts(amc_data.len(), 400) {
        let _ = parse_amc(&amc_data[..cut], "cut.amc", &asf, &opts);
    }
    let mut rng = Rng(42);
    for _ in 0..300 {
        let _ = parse_asf(&corrupt(&asf_data, &mut rng), "bad.asf");
        let _ = parse_amc(&corrupt(&amc_data, &mut rng), "bad.amc", &asf, &opts);
    }
}
