//! Beats files: one beat time in seconds per line, in the first column.
//!
//! Read as they are: plain lists (`.txt`, `.beats`), CSV (`,` or `;` separated, an
//! optional header line), Audacity label tracks (`start<TAB>end<TAB>label`, with the
//! `\`-lines of spectral labels skipped) and the common `.beats` format of beat-tracking
//! data sets (`time<space>beat-in-bar`, whose second column, when it is a whole number,
//! marks the downbeats as 1). `#` starts a comment; blank lines are skipped.

use std::path::Path;

use crate::error::MusicError;

/// Extensions read as beats files (lower case).
pub const BEATS_EXTENSIONS: &[&str] = &["txt", "beats", "csv"];

/// Whether `path`'s extension is one of [`BEATS_EXTENSIONS`].
pub fn is_beats_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| BEATS_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        .unwrap_or(false)
}

/// Beats read from a file.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BeatsFile {
    /// Beat times, seconds, strictly increasing.
    pub beat_times: Vec<f64>,
    /// Downbeats (beats whose second column is 1), when the file numbers beats in bars.
    pub downbeat_times: Vec<f64>,
}

/// Read and check a beats file.
pub fn read_beats_file(path: &Path) -> Result<BeatsFile, MusicError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| MusicError::Unreadable {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    parse_beats(&text, &name)
}

/// Parse beats text (`name` is used in the errors).
pub fn parse_beats(text: &str, name: &str) -> Result<BeatsFile, MusicError> {
    let err = |line: usize, reason: String| MusicError::BeatsFile {
        path: name.to_string(),
        line,
        reason,
    };
    let mut beats: Vec<f64> = Vec::new();
    let mut downs = Vec::new();
    let mut numbered = true;
    let mut seen_data = false;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let line = line.trim_start_matches('\u{feff}');
        if line.is_empty() || line.starts_with('\\') {
            continue;
        }
        let mut cols = line
            .split(|c: char| c == ',' || c == ';' || c == '\t' || c.is_whitespace())
            .filter(|c| !c.is_empty());
        let first = cols.next().unwrap_or("");
        let t: f64 = match first.trim_matches('"').parse() {
            Ok(t) => t,
            // A CSV header (the first non-comment line, not a number) is skipped.
            Err(_) if !seen_data && beats.is_empty() && first.chars().any(char::is_alphabetic) => {
                seen_data = true;
                continue;
            }
            Err(_) => {
                return Err(err(
                    line_no,
                    format!("`{first}` is not a time in seconds (first column)"),
                ))
            }
        };
        seen_data = true;
        if !t.is_finite() || t < 0.0 {
            return Err(err(
                line_no,
                format!("beat time {t} must be finite and >= 0 s"),
            ));
        }
        if let Some(&prev) = beats.last() {
            if t <= prev {
                return Err(err(
                    line_no,
                    format!("beat time {t} s is not after the previous beat ({prev} s)"),
                ));
            }
        }
        // The second column: beat-in-bar numbers mark downbeats (1); an Audacity end
        // time or a label is not one.
        match cols.next().map(|c| c.parse::<f64>()) {
            Some(Ok(k)) if k.fract() == 0.0 && k >= 1.0 => {
                if k == 1.0 {
                    downs.push(t);
                }
            }
            _ => numbered = false,
        }
        beats.push(t);
    }
    if beats.len() < 2 {
        return Err(err(
            text.lines().count().max(1),
            format!("{} beat(s) found; at least 2 are needed", beats.len()),
        ));
    }
    if !numbered {
        downs.clear();
    }
    Ok(BeatsFile {
        beat_times: beats,
        downbeat_times: downs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_plain_csv_audacity_and_numbered_beats() {
        let plain = parse_beats("# beats\n0.5\n1.0\n\n1.5  # third\n", "a.txt").unwrap();
        assert_eq!(plain.beat_times, vec![0.5, 1.0, 1.5]);
        assert!(plain.downbeat_times.is_empty());
        let csv = parse_beats("time,label\n0.25,a\n0.75,b\n", "a.csv").unwrap();
        assert_eq!(csv.beat_times, vec![0.25, 0.75]);
        let aud = parse_beats(
            "0.100000\t0.100000\tbeat\n\\\t100\t2000\n0.600000\t0.600000\t2\n",
            "l.txt",
        )
        .unwrap();
        assert_eq!(aud.beat_times, vec![0.1, 0.6]);
        assert!(
            aud.downbeat_times.is_empty(),
            "an end time is no beat number"
        );
        let numbered = parse_beats("0.5 1\n1.0 2\n1.5 3\n2.0 1\n", "x.beats").unwrap();
        assert_eq!(numbered.downbeat_times, vec![0.5, 2.0]);
    }

    #[test]
    fn bad_lines_are_named() {
        let e = parse_beats("0.5\nabc\n", "b.txt").unwrap_err();
        assert_eq!(
            e.to_string(),
            "`b.txt` line 2: `abc` is not a time in seconds (first column)"
        );
        let e = parse_beats("0.5\n0.4\n", "b.txt").unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("not after"),
            "{e}"
        );
        let e = parse_beats("0.5\nnan\n", "b.txt").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = parse_beats("-1\n", "b.txt").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = parse_beats("# nothing\n", "b.txt").unwrap_err();
        assert!(e.to_string().contains("0 beat(s)"), "{e}");
    }
}
