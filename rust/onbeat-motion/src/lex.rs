//! Byte-level helpers shared by the text readers: a line splitter that accepts LF, CRLF,
//! lone CR and any mix of them, whitespace tokenizing, and float parsing straight from
//! bytes. Nothing here allocates: the readers parse megabytes of numbers and a per-line
//! `String` would dominate their time.

/// Lines of a byte buffer with their 1-based line numbers, terminators removed.
pub(crate) struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    pub(crate) fn new(data: &'a [u8]) -> Self {
        Lines {
            data,
            pos: 0,
            line: 0,
        }
    }

    /// Number of the last line returned (0 before the first).
    pub(crate) fn line(&self) -> usize {
        self.line
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        let data = self.data;
        if self.pos >= data.len() {
            return None;
        }
        let start = self.pos;
        let end = data[start..]
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .map_or(data.len(), |i| start + i);
        let mut next = end;
        if next < data.len() {
            next += if data[next] == b'\r' && data.get(next + 1) == Some(&b'\n') {
                2
            } else {
                1
            };
        }
        self.pos = next;
        self.line += 1;
        Some((self.line, &data[start..end]))
    }
}

#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// The whitespace-separated tokens of a line.
#[inline]
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| is_space(b)).filter(|t| !t.is_empty())
}

/// True when the line holds only whitespace.
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|&b| is_space(b))
}

/// A token as text for messages (lossy for non-UTF-8 bytes).
pub(crate) fn text(token: &[u8]) -> String {
    String::from_utf8_lossy(token).into_owned()
}

/// Why a token is not a usable number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NumberError {
    /// Not a number at all.
    Syntax,
    /// NaN or infinite.
    NotFinite,
}

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a finite f64 from a token.
///
/// Plain decimals with at most 15 significant digits and a small exponent (all of mocap)
/// take Clinger's exact fast path: an integer mantissa below 2^53 times or divided by an
/// exactly representable power of ten is one correctly rounded operation, so the result
/// is bit-identical to `str::parse`. Everything else falls back to `str::parse`.
#[inline]
pub(crate) fn parse_f64(tok: &[u8]) -> Result<f64, NumberError> {
    if let Some(v) = fast_path(tok) {
        return Ok(v);
    }
    let s = std::str::from_utf8(tok).map_err(|_| NumberError::Syntax)?;
    let v: f64 = s.parse().map_err(|_| NumberError::Syntax)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(NumberError::NotFinite)
    }
}

#[inline]
fn fast_path(tok: &[u8]) -> Option<f64> {
    let mut i = 0;
    let n = tok.len();
    let negative = match tok.first()? {
        b'-' => {
            i += 1;
            true
        }
        b'+' => {
            i += 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0usize;
    let mut scale: i32 = 0;
    let mut any = false;
    while i < n && tok[i].is_ascii_digit() {
        any = true;
        if mantissa == 0 && tok[i] == b'0' {
            i += 1;
            continue;
        }
        mantissa = mantissa * 10 + u64::from(tok[i] - b'0');
        digits += 1;
        if digits > 15 {
            return None;
        }
        i += 1;
    }
    if i < n && tok[i] == b'.' {
        i += 1;
        while i < n && tok[i].is_ascii_digit() {
            any = true;
            if !(mantissa == 0 && tok[i] == b'0') {
                mantissa = mantissa * 10 + u64::from(tok[i] - b'0');
                digits += 1;
                if digits > 15 {
                    return None;
                }
            }
            scale -= 1;
            i += 1;
        }
    }
    if !any {
        return None;
    }
    if i < n && (tok[i] == b'e' || tok[i] == b'E') {
        i += 1;
        let mut exp_negative = false;
        if i < n && (tok[i] == b'-' || tok[i] == b'+') {
            exp_negative = tok[i] == b'-';
            i += 1;
        }
        let mut exp: i32 = 0;
        let mut exp_digits = 0;
        while i < n && tok[i].is_ascii_digit() {
            exp = exp * 10 + i32::from(tok[i] - b'0');
            exp_digits += 1;
            if exp_digits > 4 {
                return None;
            }
            i += 1;
        }
        if exp_digits == 0 {
            return None;
        }
        scale += if exp_negative { -exp } else { exp };
    }
    if i != n {
        return None;
    }
    let m = mantissa as f64;
    let v = if mantissa == 0 {
        0.0
    } else if (0..=22).contains(&scale) {
        m * POW10[scale as usize]
    } else if (-22..0).contains(&scale) {
        m / POW10[(-scale) as usize]
    } else {
        return None;
    };
    Some(if negative { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_matches_std_parse() {
        for s in [
            "0",
            "-0",
            "1",
            "-1.5",
            "3.14159",
            ".5",
            "5.",
            "+2.25",
            "1e3",
            "1.5E-3",
            "-2.5e+2",
            "7.62852e-016",
            "0.000000",
            "123456789.123456",
            "0.1",
            "0.3",
            "1e-22",
            "9e22",
            "1.53547e-011",
            "-1.6201e-014",
            ".0083333",
            "105.214241",
        ] {
            let want: f64 = s.parse().unwrap();
            let got = parse_f64(s.as_bytes()).unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{s}");
        }
        // long mantissas and big exponents take the fallback and still agree
        for s in ["0.12345678901234567890", "1e300", "2.2250738585072014e-308"] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(parse_f64(s.as_bytes()).unwrap(), want, "{s}");
        }
    }

    #[test]
    fn rejects_non_numbers_and_non_finite() {
        for s in ["", "-", ".", "e5", "1e", "1.2.3", "abc", "1,5", "--1"] {
            assert_eq!(parse_f64(s.as_bytes()), Err(NumberError::Syntax), "{s}");
        }
        for s in ["nan", "NaN", "inf", "-inf", "infinity", "1e400"] {
            assert_eq!(parse_f64(s.as_bytes()), Err(NumberError::NotFinite), "{s}");
        }
    }

    #[test]
    fn lines_accept_every_ending() {
        let data = b"a\r\nb\nc\rd\r\n\ne";
        let lines: Vec<_> = Lines::new(data).collect();
        let want: Vec<(usize, &[u8])> = vec![
            (1, b"a"),
            (2, b"b"),
            (3, b"c"),
            (4, b"d"),
            (5, b""),
            (6, b"e"),
        ];
        assert_eq!(lines, want);
    }
}
