//! Mutations of text files at the level the parsers read them: tokens and lines, plus a
//! few byte-level ones (bad UTF-8, NUL, CR, stray braces).

use crate::rng::Rng;

/// Largest input the mutators produce: bounds the time of one input.
pub const MAX_INPUT: usize = 1 << 20;

/// Numbers that break naive parsers: non-finite, out of range, at type limits, denormal,
/// negative zero, integer overflow as text, signs and exponents alone.
pub const INTERESTING_NUMBERS: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "infinity",
    "1e308",
    "1e309",
    "-1e309",
    "1e-320",
    "-0",
    "0",
    "1",
    "-1",
    "2",
    "3",
    "6",
    "64",
    "65",
    "255",
    "1000000000000",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999999999999999999999",
    "9223372036854775807",
    "-9223372036854775808",
    "0.0",
    "1.5",
    "-2.5",
    ".",
    "-",
    "+",
    "e",
    "1e",
    "0x10",
    "1,5",
    "--1",
    "1..2",
];

/// Byte spans of the whitespace-separated tokens of `data`.
pub fn token_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, b) in data.iter().enumerate() {
        match (b.is_ascii_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, data.len()));
    }
    out
}

/// Byte spans of the lines of `data` (without the newline).
pub fn line_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, b) in data.iter().enumerate() {
        if *b == b'\n' {
            out.push((s, i));
            s = i + 1;
        }
    }
    if s < data.len() {
        out.push((s, data.len()));
    }
    out
}

fn looks_numeric(tok: &[u8]) -> bool {
    matches!(tok.first(), Some(b'0'..=b'9' | b'-' | b'+' | b'.'))
}

fn replace(data: &[u8], (s, e): (usize, usize), with: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() - (e - s) + with.len());
    out.extend_from_slice(&data[..s]);
    out.extend_from_slice(with);
    out.extend_from_slice(&data[e..]);
    out
}

/// A number a mutation puts in place of another: an interesting one, a long digit
/// string, or a random value of random magnitude.
pub fn random_number(rng: &mut Rng) -> Vec<u8> {
    match rng.below(6) {
        0..=2 => rng.pick(INTERESTING_NUMBERS).as_bytes().to_vec(),
        3 => {
            let n = rng.range(20, 400);
            let mut s = vec![b'9'; n];
            if rng.one_in(2) {
                s.insert(rng.below(n), b'.');
            }
            s
        }
        4 => format!("{}", rng.next_u64() as i64).into_bytes(),
        _ => {
            let exp = rng.range(0, 40) as i32 - 20;
            format!("{:e}", (rng.unit() - 0.5) * 10f64.powi(exp)).into_bytes()
        }
    }
}

/// Applies one random mutation; `dictionary` holds the format's keywords.
pub fn mutate_once(data: &[u8], dictionary: &[&str], rng: &mut Rng) -> Vec<u8> {
    let toks = token_spans(data);
    let lines = line_spans(data);
    match rng.below(13) {
        // A number replaced.
        0..=2 => {
            let numeric: Vec<_> = toks
                .iter()
                .copied()
                .filter(|&(s, e)| looks_numeric(&data[s..e]))
                .collect();
            let Some(&span) = (!numeric.is_empty()).then(|| rng.pick(&numeric)) else {
                return data.to_vec();
            };
            replace(data, span, &random_number(rng))
        }
        // A token deleted.
        3 if !toks.is_empty() => replace(data, *rng.pick(&toks), b""),
        // A token duplicated.
        4 if !toks.is_empty() => {
            let (s, e) = *rng.pick(&toks);
            let mut with = data[s..e].to_vec();
            with.push(b' ');
            with.extend_from_slice(&data[s..e]);
            replace(data, (s, e), &with)
        }
        // A keyword inserted before a token or replacing one.
        5 | 6 if !toks.is_empty() && !dictionary.is_empty() => {
            let (s, e) = *rng.pick(&toks);
            let kw = rng.pick(dictionary).as_bytes();
            if rng.one_in(2) {
                replace(data, (s, e), kw)
            } else {
                let mut with = kw.to_vec();
                with.push(if rng.one_in(3) { b'\n' } else { b' ' });
                replace(data, (s, s), &with)
            }
        }
        // A line repeated (rarely many times: long runs, more lines than announced).
        7 if !lines.is_empty() => {
            let (s, e) = *rng.pick(&lines);
            let times = if rng.one_in(20) {
                rng.range(100, 3000)
            } else {
                rng.range(1, 4)
            };
            // Bounded by MAX_INPUT before the copies are made: a long line repeated 3000
            // times asked the allocator for gigabytes (the long CSV run aborted on it, in
            // the harness, not in a parser).
            let times = times.min(MAX_INPUT / (e - s + 1)).max(1);
            let mut with = Vec::new();
            for _ in 0..times {
                with.extend_from_slice(&data[s..e]);
                with.push(b'\n');
            }
            with.extend_from_slice(&data[s..e]);
            replace(data, (s, e), &with)
        }
        // A run of lines deleted.
        8 if !lines.is_empty() => {
            let a = rng.below(lines.len());
            let b = (a + rng.range(1, 8)).min(lines.len() - 1);
            let end = (lines[b].1 + 1).min(data.len());
            replace(data, (lines[a].0, end), b"")
        }
        // Two lines swapped.
        9 if lines.len() > 1 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            let (a, b) = (a.min(b), a.max(b));
            if a == b {
                return data.to_vec();
            }
            let mut out = data[..lines[a].0].to_vec();
            out.extend_from_slice(&data[lines[b].0..lines[b].1]);
            out.extend_from_slice(&data[lines[a].1..lines[b].0]);
            out.extend_from_slice(&data[lines[a].0..lines[a].1]);
            out.extend_from_slice(&data[lines[b].1..]);
            out
        }
        // Truncated anywhere.
        10 => data[..rng.below(data.len() + 1)].to_vec(),
        // Bytes inserted or overwritten: control characters, bad UTF-8, punctuation.
        11 => {
            const BYTES: &[u8] = b"\0\xff\xc3\r\t\n{}:#,;\" ";
            let mut out = data.to_vec();
            for _ in 0..rng.range(1, 4) {
                let b = if rng.one_in(4) {
                    rng.next_u64() as u8
                } else {
                    *rng.pick(BYTES)
                };
                let at = rng.below(out.len() + 1);
                if rng.one_in(2) && at < out.len() {
                    out[at] = b;
                } else {
                    out.insert(at, b);
                }
            }
            out
        }
        // Line endings changed throughout (CRLF, CR only).
        _ => {
            let mut out = Vec::with_capacity(data.len() + lines.len());
            let cr_only = rng.one_in(2);
            for &b in data {
                if b == b'\n' {
                    if !cr_only {
                        out.push(b'\r');
                        out.push(b'\n');
                    } else {
                        out.push(b'\r');
                    }
                } else {
                    out.push(b);
                }
            }
            out
        }
    }
}

/// One to eight stacked mutations, the result capped at [`MAX_INPUT`] bytes.
pub fn mutate(data: &[u8], dictionary: &[&str], rng: &mut Rng) -> Vec<u8> {
    let mut out = data.to_vec();
    let rounds = if rng.one_in(3) { rng.range(2, 8) } else { 1 };
    for _ in 0..rounds {
        out = mutate_once(&out, dictionary, rng);
        out.truncate(MAX_INPUT);
    }
    out
}

/// Values binary header fields are set to: zero, one, sign and width limits.
const INTERESTING_U32: &[u32] = &[
    0,
    1,
    2,
    3,
    8,
    16,
    0x7F,
    0x80,
    0xFF,
    0x7FFF,
    0x8000,
    0xFFFF,
    0x1_0000,
    0x7FFF_FFFF,
    0x8000_0000,
    0xFFFF_FFFE,
    0xFFFF_FFFF,
];

/// Applies one random mutation to a binary file (a WAV): bit flips, bytes and
/// little-endian 16/32-bit fields set to limit values (mostly in the first 64 bytes,
/// where the headers are), ranges deleted, duplicated or filled with random bytes, a
/// chunk header inserted, or the file cut.
pub fn mutate_binary_once(data: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = data.to_vec();
    let at = |rng: &mut Rng, len: usize| {
        if rng.one_in(4) || len <= 64 {
            rng.below(len.max(1))
        } else {
            rng.below(64)
        }
    };
    match rng.below(9) {
        0 if !out.is_empty() => {
            let i = at(rng, out.len()).min(out.len() - 1);
            out[i] ^= 1 << rng.below(8);
        }
        1 if !out.is_empty() => {
            let i = at(rng, out.len()).min(out.len() - 1);
            out[i] = *rng.pick(INTERESTING_U32) as u8;
        }
        2 | 3 if out.len() >= 4 => {
            let i = at(rng, out.len()).min(out.len() - 4);
            let v = *rng.pick(INTERESTING_U32);
            if rng.one_in(2) {
                out[i..i + 2].copy_from_slice(&(v as u16).to_le_bytes());
            } else {
                out[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        4 if !out.is_empty() => {
            let a = rng.below(out.len());
            let b = (a + rng.range(1, 256)).min(out.len());
            out.drain(a..b);
        }
        5 if !out.is_empty() => {
            let a = rng.below(out.len());
            let b = (a + rng.range(1, 256)).min(out.len());
            let copy = out[a..b].to_vec();
            let to = rng.below(out.len() + 1);
            out.splice(to..to, copy);
        }
        6 => {
            let to = at(rng, out.len()).min(out.len());
            const IDS: [&[u8; 4]; 6] = [b"data", b"fmt ", b"LIST", b"RIFF", b"WAVE", b"fact"];
            let mut chunk = rng.pick(&IDS).to_vec();
            chunk.extend_from_slice(&rng.pick(INTERESTING_U32).to_le_bytes());
            out.splice(to..to, chunk);
        }
        7 if !out.is_empty() => {
            let a = rng.below(out.len());
            let b = (a + rng.range(1, 64)).min(out.len());
            for x in &mut out[a..b] {
                *x = rng.next_u64() as u8;
            }
        }
        _ => out.truncate(rng.below(out.len() + 1)),
    }
    out
}

/// One to eight stacked binary mutations, the result capped at [`MAX_INPUT`] bytes.
pub fn mutate_binary(data: &[u8], _dictionary: &[&str], rng: &mut Rng) -> Vec<u8> {
    let mut out = data.to_vec();
    let rounds = if rng.one_in(3) { rng.range(2, 8) } else { 1 };
    for _ in 0..rounds {
        out = mutate_binary_once(&out, rng);
        out.truncate(MAX_INPUT);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_cover_the_tokens_and_lines() {
        let text = b"ab  c\n\nd e";
        let toks: Vec<&[u8]> = token_spans(text)
            .into_iter()
            .map(|(s, e)| &text[s..e])
            .collect();
        assert_eq!(toks, [&b"ab"[..], b"c", b"d", b"e"]);
        assert_eq!(line_spans(text), [(0, 5), (6, 6), (7, 10)]);
    }

    #[test]
    fn a_repeated_long_line_stays_bounded() {
        // Regression: the long CSV run aborted when a line of ~1 MB was repeated up to
        // 3000 times (gigabytes) before the result was cut to MAX_INPUT.
        let line = vec![b'7'; MAX_INPUT - 10];
        let mut rng = Rng::new(3);
        for _ in 0..400 {
            let out = mutate_once(&line, &[","], &mut rng);
            assert!(out.len() <= 2 * MAX_INPUT + 16, "{} bytes", out.len());
        }
    }

    #[test]
    fn same_seed_same_mutants() {
        let seed = b"HIERARCHY\nROOT a\n{\nOFFSET 1 2 3\n}\nMOTION\nFrames: 1\n";
        let run = |s| {
            let mut rng = Rng::new(s);
            (0..200)
                .map(|_| mutate(seed, &["ROOT", "}"], &mut rng))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }
}
