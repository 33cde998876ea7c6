//! Generated files: small and valid most of the time, with the structural extremes a
//! mutation of a real file rarely produces (deep hierarchies, many joints, headers that
//! announce far more or fewer frames than follow, odd channel sets).

use crate::mutate::random_number;
use crate::rng::Rng;
use std::fmt::Write;

/// The BVH keywords: what the mutator inserts (the bvh target's dictionary), the six
/// channel names among them what generated files use.
pub const BVH_KEYWORDS: &[&str] = &[
    "HIERARCHY",
    "ROOT",
    "JOINT",
    "End",
    "Site",
    "End Site",
    "OFFSET",
    "CHANNELS",
    "{",
    "}",
    "MOTION",
    "Frames:",
    "Frame Time:",
    "Xposition",
    "Yposition",
    "Zposition",
    "Xrotation",
    "Yrotation",
    "Zrotation",
    "CHANNELS 6",
    "CHANNELS 64",
    "CHANNELS 65",
    "OFFSET 0 0",
    "Frames: 1000000000000",
];

/// The six channel names (`Xposition` .. `Zrotation`) of [`BVH_KEYWORDS`].
const BVH_CHANNELS: &[&str] = BVH_KEYWORDS.split_at(13).1.split_at(6).0;

/// A value for a data slot: usually an ordinary number, sometimes an interesting one.
fn value(rng: &mut Rng) -> String {
    if rng.one_in(40) {
        String::from_utf8_lossy(&random_number(rng)).into_owned()
    } else {
        format!("{:.4}", (rng.unit() - 0.5) * 360.0)
    }
}

/// Parents of `n` joints (parent index < child index): a random tree, a chain (deep
/// hierarchy) or a star (wide one).
fn tree(n: usize, rng: &mut Rng) -> Vec<Option<usize>> {
    let shape = rng.below(4);
    (0..n)
        .map(|i| match (i, shape) {
            (0, _) => None,
            (_, 0) => Some(i - 1),
            (_, 1) => Some(0),
            _ => Some(rng.below(i)),
        })
        .collect()
}

/// A BVH file: random skeleton, channels, frame header and motion lines.
pub fn bvh(rng: &mut Rng) -> Vec<u8> {
    let joints = if rng.one_in(400) {
        rng.range(200, 5_000)
    } else {
        rng.range(1, 30)
    };
    let parents = tree(joints, rng);
    let mut children = vec![Vec::new(); joints];
    for (i, p) in parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p].push(i);
        }
    }
    let mut channels = vec![Vec::new(); joints];
    for (j, ch) in channels.iter_mut().enumerate() {
        let k = match rng.below(8) {
            0 => 0,
            1 => rng.range(1, 6),
            _ if j == 0 => 6,
            _ => 3,
        };
        let mut names: Vec<&str> = if k == 6 || j == 0 {
            BVH_CHANNELS.to_vec()
        } else {
            BVH_CHANNELS[3..].to_vec()
        };
        // A random order, then the first k.
        for a in (1..names.len()).rev() {
            names.swap(a, rng.below(a + 1));
        }
        names.truncate(k);
        *ch = names;
    }
    let mut out = String::from("HIERARCHY\n");
    // Depth-first without recursion (the chains can be 5000 deep).
    let mut stack: Vec<(usize, bool)> = vec![(0, false)];
    while let Some((j, closing)) = stack.pop() {
        if closing {
            if children[j].is_empty() && !rng.one_in(3) {
                let _ = writeln!(
                    out,
                    "End Site\n{{\nOFFSET {} {} {}\n}}",
                    value(rng),
                    value(rng),
                    value(rng)
                );
            }
            out.push_str("}\n");
            continue;
        }
        let kw = if j == 0 { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{kw} j{j}\n{{");
        let _ = writeln!(out, "OFFSET {} {} {}", value(rng), value(rng), value(rng));
        let _ = writeln!(
            out,
            "CHANNELS {} {}",
            channels[j].len(),
            channels[j].join(" ")
        );
        stack.push((j, true));
        for &c in children[j].iter().rev() {
            stack.push((c, false));
        }
    }
    let total: usize = channels.iter().map(Vec::len).sum();
    let frames = if total > 2000 { 0 } else { rng.range(0, 6) };
    let announced = match rng.below(10) {
        0 => String::from_utf8_lossy(&random_number(rng)).into_owned(),
        1 => format!("{}", frames + rng.range(1, 3)),
        2 => format!("{}", frames.saturating_sub(1)),
        3 => "1000000000000".into(),
        _ => frames.to_string(),
    };
    let frame_time = match rng.below(12) {
        0 => String::from_utf8_lossy(&random_number(rng)).into_owned(),
        1 => "0".into(),
        _ => ".0083333".into(),
    };
    let _ = writeln!(out, "MOTION\nFrames: {announced}\nFrame Time: {frame_time}");
    for _ in 0..frames {
        let count = if rng.one_in(15) {
            total + rng.range(0, 2) - 1.min(total)
        } else {
            total
        };
        let line: Vec<String> = (0..count).map(|_| value(rng)).collect();
        out.push_str(&line.join(" "));
        out.push('\n');
    }
    out.into_bytes()
}

const ASF_DOFS: &[&str] = &["rx", "ry", "rz", "tx", "ty", "tz", "l"];

/// An ASF file: units, root, random bones with dofs and limits, a hierarchy.
pub fn asf(rng: &mut Rng) -> Vec<u8> {
    let bones = if rng.one_in(400) {
        rng.range(200, 3000)
    } else {
        rng.range(1, 30)
    };
    let parents = tree(bones + 1, rng);
    let mut out = String::from(":version 1.10\n:name FUZZ\n:units\n  mass 1.0\n");
    let _ = writeln!(
        out,
        "  length {}",
        if rng.one_in(10) {
            value(rng)
        } else {
            "0.45".into()
        }
    );
    let _ = writeln!(out, "  angle {}", if rng.one_in(4) { "rad" } else { "deg" });
    out.push_str(":documentation\n  generated\n:root\n");
    out.push_str(if rng.one_in(8) {
        "   order RX RY RZ TX TY TZ\n   axis ZYX\n"
    } else {
        "   order TX TY TZ RX RY RZ\n   axis XYZ\n"
    });
    let _ = writeln!(
        out,
        "   position 0 0 0\n   orientation {} 0 0\n:bonedata",
        value(rng)
    );
    for b in 1..=bones {
        let _ = writeln!(out, "  begin\n     id {b}\n     name b{b}");
        let _ = writeln!(
            out,
            "     direction {} {} {}",
            value(rng),
            value(rng),
            value(rng)
        );
        let _ = writeln!(out, "     length {}", value(rng));
        let _ = writeln!(
            out,
            "     axis {} {} {} XYZ",
            value(rng),
            value(rng),
            value(rng)
        );
        let k = rng.below(4);
        if k > 0 {
            let dofs: Vec<&str> = (0..k).map(|_| *rng.pick(ASF_DOFS)).collect();
            let _ = writeln!(out, "     dof {}", dofs.join(" "));
            let limits = if rng.one_in(10) { rng.below(k + 2) } else { k };
            for l in 0..limits {
                let lead = if l == 0 {
                    "     limits "
                } else {
                    "            "
                };
                let _ = writeln!(out, "{lead}({} {})", value(rng), value(rng));
            }
        }
        out.push_str("  end\n");
    }
    out.push_str(":hierarchy\n  begin\n");
    let mut children = vec![Vec::new(); bones + 1];
    for (i, p) in parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p].push(i);
        }
    }
    for (p, kids) in children.iter().enumerate() {
        if kids.is_empty() {
            continue;
        }
        let name = if p == 0 {
            "root".to_string()
        } else {
            format!("b{p}")
        };
        let kids: Vec<String> = kids.iter().map(|k| format!("b{k}")).collect();
        let _ = writeln!(out, "    {name} {}", kids.join(" "));
    }
    out.push_str("  end\n");
    out.into_bytes()
}

/// An AMC file for bones named `bones` with `dofs[i]` values each (the root first, 6):
/// frame numbers in order (or not), sometimes a wrong value count.
pub fn amc(bones: &[(String, usize)], rng: &mut Rng) -> Vec<u8> {
    let mut out = String::from("#!OML:ASF fuzz.asf\n:FULLY-SPECIFIED\n");
    out.push_str(if rng.one_in(6) {
        ":RADIANS\n"
    } else {
        ":DEGREES\n"
    });
    let frames = rng.range(0, 5);
    for f in 1..=frames {
        let number = match rng.below(15) {
            0 => String::from_utf8_lossy(&random_number(rng)).into_owned(),
            1 => (f + 1).to_string(),
            _ => f.to_string(),
        };
        let _ = writeln!(out, "{number}");
        for (name, k) in bones {
            if rng.one_in(60) {
                continue;
            }
            let k = if rng.one_in(60) { k + 1 } else { *k };
            let vals: Vec<String> = (0..k).map(|_| value(rng)).collect();
            let _ = writeln!(out, "{name} {}", vals.join(" "));
        }
    }
    out.into_bytes()
}

/// A numeric CSV matrix: rows of numbers, sometimes ragged, with comments and blanks.
pub fn csv(rng: &mut Rng) -> Vec<u8> {
    let rows = rng.range(0, 40);
    let cols = rng.range(1, 12);
    let mut out = String::new();
    if rng.one_in(4) {
        out.push_str("# comment\n");
    }
    for _ in 0..rows {
        let n = if rng.one_in(20) {
            rng.range(0, cols + 1)
        } else {
            cols
        };
        let vals: Vec<String> = (0..n).map(|_| value(rng)).collect();
        out.push_str(&vals.join(if rng.one_in(30) { ";" } else { "," }));
        out.push_str(if rng.one_in(20) { "\r\n" } else { "\n" });
        if rng.one_in(15) {
            out.push('\n');
        }
    }
    out.into_bytes()
}
