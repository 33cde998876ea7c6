//! The fuzzed parsers: for each, its seeds (excerpts of the real files in
//! $ONBEAT_DATA or `../shared/data`, a few frames each so that one input parses in microseconds), its
//! generator, its keywords for the mutator, and the call. Accepted motions also go through
//! `validate` and forward kinematics, as every loader's caller does next.

use crate::gen;
use crate::music;
use crate::mutate;
use crate::rng::Rng;
use onbeat_motion::{parse_amc, parse_asf, parse_bvh, Asf, LoadOptions, Motion};
use std::path::PathBuf;
use std::sync::OnceLock;

/// One fuzzed parser.
pub struct Target {
    pub name: &'static str,
    /// Real-file excerpts (empty when the shared data is not there).
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// A fresh generated input.
    pub generate: fn(&mut Rng) -> Vec<u8>,
    /// Keywords the mutator inserts.
    pub dictionary: &'static [&'static str],
    /// How an input is mutated: [`mutate::mutate`] (text) or [`mutate::mutate_binary`].
    pub mutate: fn(&[u8], &[&str], &mut Rng) -> Vec<u8>,
    /// Runs the parser; true when it accepted the input.
    pub call: fn(&[u8]) -> bool,
}

/// Every target, in the order scripts/fuzz runs them.
pub const TARGETS: &[Target] = &[
    Target {
        name: "bvh",
        seeds: bvh_seeds,
        generate: gen::bvh,
        dictionary: gen::BVH_KEYWORDS,
        mutate: mutate::mutate,
        call: call_bvh,
    },
    Target {
        name: "asf",
        seeds: asf_seeds,
        generate: gen::asf,
        dictionary: &[
            ":version",
            ":name",
            ":units",
            ":documentation",
            ":root",
            ":bonedata",
            ":hierarchy",
            "begin",
            "end",
            "id",
            "name",
            "direction",
            "length",
            "axis",
            "dof",
            "limits",
            "order",
            "position",
            "orientation",
            "mass",
            "angle",
            "deg",
            "rad",
            "XYZ",
            "ZYX",
            "XXY",
            "rx",
            "ry",
            "rz",
            "tx",
            "ty",
            "tz",
            "l",
            "(",
            ")",
            "(-inf inf)",
            "root",
            "lfemur",
            "(1 2 3)",
        ],
        mutate: mutate::mutate,
        call: call_asf,
    },
    Target {
        name: "amc",
        seeds: amc_seeds,
        generate: generate_amc,
        dictionary: &[
            ":FULLY-SPECIFIED",
            ":DEGREES",
            ":RADIANS",
            "root",
            "lfemur",
            "ltibia",
            "lowerback",
            "head",
            "rhand",
            "1",
            "2",
            "#",
        ],
        mutate: mutate::mutate,
        call: call_amc,
    },
    Target {
        name: "csv",
        seeds: csv_seeds,
        generate: gen::csv,
        dictionary: &[",", "#", "nan", "inf", "\n", "1e999", ",,", " "],
        mutate: mutate::mutate,
        call: call_csv,
    },
    Target {
        name: "beats-plain",
        seeds: music::plain_seeds,
        generate: music::generate_plain,
        dictionary: music::BEATS_DICTIONARY,
        mutate: mutate::mutate,
        call: music::call_beats,
    },
    Target {
        name: "beats-csv",
        seeds: music::csv_seeds,
        generate: music::generate_csv,
        dictionary: music::BEATS_DICTIONARY,
        mutate: mutate::mutate,
        call: music::call_beats,
    },
    Target {
        name: "beats-audacity",
        seeds: music::audacity_seeds,
        generate: music::generate_audacity,
        dictionary: music::BEATS_DICTIONARY,
        mutate: mutate::mutate,
        call: music::call_beats,
    },
    Target {
        name: "beats-numbered",
        seeds: music::numbered_seeds,
        generate: music::generate_numbered,
        dictionary: music::BEATS_DICTIONARY,
        mutate: mutate::mutate,
        call: music::call_beats,
    },
    Target {
        name: "wav",
        seeds: music::wav_seeds,
        generate: music::wav,
        dictionary: &[],
        mutate: mutate::mutate_binary,
        call: music::call_wav,
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

fn data_dir() -> PathBuf {
    onbeat_testdata::data_root()
}

pub(crate) fn read(rel: &str) -> Option<Vec<u8>> {
    std::fs::read(data_dir().join(rel)).ok()
}

fn lines(data: &[u8]) -> Vec<&[u8]> {
    data.split(|b| *b == b'\n').collect()
}

/// A BVH file cut to its hierarchy and `frames` motion lines, the header rewritten.
pub fn bvh_excerpt(data: &[u8], frames: usize) -> Vec<u8> {
    let mut out = Vec::new();
    let mut motion_lines = None;
    for line in lines(data) {
        if let Some(left) = motion_lines {
            if left == 0 {
                break;
            }
            motion_lines = Some(left - 1);
        }
        let trimmed = String::from_utf8_lossy(line);
        if trimmed.trim_start().starts_with("Frames:") {
            out.extend_from_slice(format!("Frames: {frames}").as_bytes());
        } else {
            out.extend_from_slice(line);
        }
        out.push(b'\n');
        if trimmed.trim_start().starts_with("Frame Time") {
            motion_lines = Some(frames);
        }
    }
    out
}

/// An AMC file cut to its header and `frames` frames.
pub fn amc_excerpt(data: &[u8], frames: usize) -> Vec<u8> {
    let mut out = Vec::new();
    let mut seen = 0;
    for line in lines(data) {
        let is_frame_number = line
            .iter()
            .take_while(|b| !b.is_ascii_whitespace())
            .all(u8::is_ascii_digit)
            && line.first().is_some_and(u8::is_ascii_digit);
        if is_frame_number {
            seen += 1;
            if seen > frames {
                break;
            }
        }
        out.extend_from_slice(line);
        out.push(b'\n');
    }
    out
}

fn bvh_seeds() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for f in ["002_01.bvh", "131_01.bvh", "60_10_scaled.bvh"] {
        if let Some(data) = read(&format!("cmu/{f}")) {
            for frames in [1, 2, 4] {
                out.push(bvh_excerpt(&data, frames));
            }
        }
    }
    out
}

fn asf_seeds() -> Vec<Vec<u8>> {
    ["02.asf", "35.asf", "05.asf", "93.asf"]
        .iter()
        .filter_map(|f| read(&format!("cmu/{f}")))
        .collect()
}

/// The skeletons AMC inputs are read against: the real ASFs, else two generated ones.
fn amc_skeletons() -> &'static [Asf] {
    static ASFS: OnceLock<Vec<Asf>> = OnceLock::new();
    ASFS.get_or_init(|| {
        let mut out: Vec<Asf> = ["02.asf", "35.asf"]
            .iter()
            .filter_map(|f| read(&format!("cmu/{f}")))
            .filter_map(|d| parse_asf(&d, "seed.asf").ok())
            .collect();
        let mut rng = Rng::new(42);
        let mut tries = 0;
        while out.len() < 4 && tries < 1000 {
            tries += 1;
            if let Ok(asf) = parse_asf(&gen::asf(&mut rng), "generated.asf") {
                if asf.bones.len() < 100 {
                    out.push(asf);
                }
            }
        }
        out
    })
}

fn amc_seeds() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for (skeleton, f) in [(0u8, "02_01.amc"), (1, "35_01.amc")] {
        if let Some(data) = read(&format!("cmu/{f}")) {
            for frames in [1, 2, 3] {
                let mut seed = vec![skeleton];
                seed.extend(amc_excerpt(&data, frames));
                out.push(seed);
            }
        }
    }
    out
}

/// An AMC input: its first byte picks the skeleton, the rest is the file.
fn generate_amc(rng: &mut Rng) -> Vec<u8> {
    let skeletons = amc_skeletons();
    let k = rng.below(skeletons.len());
    let asf = &skeletons[k];
    let mut bones = vec![("root".to_string(), asf.root_order.len())];
    bones.extend(
        asf.bones
            .iter()
            .filter(|b| !b.dofs.is_empty())
            .map(|b| (b.name.clone(), b.dofs.len())),
    );
    let mut out = vec![k as u8];
    out.extend(gen::amc(&bones, rng));
    out
}

fn csv_seeds() -> Vec<Vec<u8>> {
    let Some(data) = read("gpdm/walk_02_01_pos_y.csv") else {
        return Vec::new();
    };
    let rows = lines(&data);
    [1, 3, 8]
        .iter()
        .map(|&n| {
            rows.iter()
                .take(n)
                .flat_map(|r| r.iter().copied().chain([b'\n']))
                .collect()
        })
        .collect()
}

/// What the loaders' callers do with an accepted motion: validate, then FK (kept to
/// motions of bounded size so one input stays fast).
fn use_motion(motion: &Motion) {
    if motion.validate().is_ok() && motion.frames() * motion.skeleton.len() <= 200_000 {
        let p = motion.positions();
        std::hint::black_box(p.frames());
    }
}

/// Whether a parser accepted its input: what it made is used (so that nothing is
/// optimised away), an error is formatted (its message must not panic either).
fn accepted<T, R, E: std::fmt::Display>(result: Result<T, E>, use_it: impl FnOnce(T) -> R) -> bool {
    match result {
        Ok(made) => {
            std::hint::black_box(use_it(made));
            true
        }
        Err(e) => {
            std::hint::black_box(e.to_string());
            false
        }
    }
}

fn call_bvh(data: &[u8]) -> bool {
    accepted(parse_bvh(data, "fuzz.bvh", &LoadOptions::default()), |m| {
        use_motion(&m)
    })
}

fn call_asf(data: &[u8]) -> bool {
    accepted(parse_asf(data, "fuzz.asf"), |asf| {
        std::hint::black_box(asf.bones.len())
    })
}

fn call_amc(data: &[u8]) -> bool {
    let skeletons = amc_skeletons();
    let Some((&k, text)) = data.split_first() else {
        return false;
    };
    let asf = &skeletons[k as usize % skeletons.len()];
    accepted(
        parse_amc(text, "fuzz.amc", asf, &LoadOptions::default()),
        |m| use_motion(&m),
    )
}

fn call_csv(data: &[u8]) -> bool {
    // read_matrix_csv reads text: non-UTF-8 is an I/O error before the parser.
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    accepted(onbeat_gpdm::parse_matrix_csv(text, "fuzz.csv"), |m| {
        std::hint::black_box(m.nrows())
    })
}
