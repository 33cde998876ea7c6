//! Candidate rhythm points: the local extrema of the rhythm curve.
//!
//! A flat run (plateau) counts once, at its middle frame. The strength of an extremum is
//! its prominence: the mean rise to the neighbouring extrema of the other kind, so a
//! ripple on a slope scores low and a full swing scores high.

/// A local extremum of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Frame number (0-based).
    pub frame: usize,
    /// True for a maximum, false for a minimum.
    pub maximum: bool,
    /// Prominence (same unit as the curve, >= 0).
    pub strength: f64,
}

/// Local extrema of `curve`, ignoring changes smaller than `tolerance` (so that rounding
/// noise on a constant curve does not make extrema). The first and last frames are not
/// extrema (their neighbourhood is unknown).
pub fn local_extrema(curve: &[f64], tolerance: f64) -> Vec<Extremum> {
    let n = curve.len();
    let mut out: Vec<Extremum> = Vec::new();
    if n < 3 {
        return out;
    }
    // Direction of the last significant change: +1 up, -1 down, 0 none yet.
    let mut dir = 0i8;
    let mut run_start = 0usize; // start of the current flat run at the running level
    let mut level = curve[0];
    for (i, &value) in curve.iter().enumerate().skip(1) {
        let d = value - level;
        if d.abs() <= tolerance {
            continue;
        }
        let new_dir = if d > 0.0 { 1 } else { -1 };
        if dir != 0 && new_dir != dir {
            // `level` was reached at run_start and held until i-1: extremum in the middle.
            let frame = (run_start + (i - 1)) / 2;
            out.push(Extremum {
                frame,
                maximum: dir > 0,
                strength: 0.0,
            });
        }
        dir = new_dir;
        level = value;
        run_start = i;
        // Follow a monotone run: the run start moves with every significant step.
    }
    for k in 0..out.len() {
        let v = curve[out[k].frame];
        let left = if k > 0 {
            curve[out[k - 1].frame]
        } else {
            curve[0]
        };
        let right = if k + 1 < out.len() {
            curve[out[k + 1].frame]
        } else {
            curve[n - 1]
        };
        out[k].strength = 0.5 * ((v - left).abs() + (v - right).abs());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_extrema_alternate_at_half_periods() {
        let curve: Vec<f64> = (0..200)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / 20.0).sin())
            .collect();
        let ex = local_extrema(&curve, 1e-9);
        assert!(ex.len() >= 18, "{}", ex.len());
        for w in ex.windows(2) {
            assert_ne!(w[0].maximum, w[1].maximum);
            assert!((w[1].frame as i64 - w[0].frame as i64 - 10).abs() <= 1);
        }
        // Interior extrema swing fully between -1 and 1.
        assert!(ex[1..ex.len() - 1]
            .iter()
            .all(|e| (e.strength - 2.0).abs() < 0.05));
    }

    #[test]
    fn plateau_counts_once_in_its_middle() {
        let curve = [0.0, 1.0, 2.0, 2.0, 2.0, 1.0, 0.0];
        let ex = local_extrema(&curve, 1e-9);
        assert_eq!(ex.len(), 1);
        assert_eq!(ex[0].frame, 3);
        assert!(ex[0].maximum);
    }

    #[test]
    fn constant_curve_has_none() {
        assert!(local_extrema(&[1.0; 50], 1e-9).is_empty());
    }
}
