//! Periodicity of motion signals: a windowed, normalised autocorrelation (an
//! "autocorrelation tempogram" as audio beat trackers use, averaged over time).
//!
//! Why windowed and normalised: dancers drift in tempo and change the amplitude of their
//! movements; correlating short windows (a few seconds) and averaging the normalised
//! coefficients makes the periodicity estimate robust to both, where a single global
//! autocorrelation would smear peaks at long lags and be dominated by the loudest passage.

/// Subtract a centred moving average of `2 * half + 1` frames (shorter at the clip's
/// ends): removes drifts slower than the longest period of interest.
pub fn detrend(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    let mut prefix = vec![0.0; n + 1];
    for i in 0..n {
        prefix[i + 1] = prefix[i] + x[i];
    }
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(n);
            x[i] - (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// Normalised autocorrelation of `x` for lags `0..=max_lag`, pooled over windows of `win`
/// frames hopping by `win / 4` (covariances and norms summed over windows). Entry `l` is in [-1, 1]; entry 0 is 1 (or 0 for a signal
/// without variance).
pub fn windowed_acf(x: &[f64], max_lag: usize, win: usize) -> Vec<f64> {
    let n = x.len();
    let win = win.min(n).max(max_lag + 2);
    let hop = (win / 4).max(1);
    let mut acc = vec![0.0; max_lag + 1];
    let mut weight = vec![0.0; max_lag + 1];
    let mut start = 0;
    loop {
        let end = (start + win).min(n);
        let seg = &x[start..end];
        for (l, (a, w)) in acc.iter_mut().zip(weight.iter_mut()).enumerate() {
            if l + 2 > seg.len() {
                break;
            }
            let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
            for t in 0..seg.len() - l {
                let (u, v) = (seg[t], seg[t + l]);
                sxy += u * v;
                sxx += u * u;
                syy += v * v;
            }
            // Summing covariances and norms over windows (rather than averaging the
            // per-window coefficients) weights each window by its motion energy: a still
            // passage (a dancer waiting for the music) adds no noise to the estimate.
            let den = (sxx * syy).sqrt();
            if den > 1e-300 {
                *a += sxy;
                *w += den;
            }
        }
        if end >= n {
            break;
        }
        start += hop;
    }
    acc.iter()
        .zip(&weight)
        .map(|(a, w)| if *w > 0.0 { a / w } else { 0.0 })
        .collect()
}

/// Value of `f` at fractional index `x` by linear interpolation (0 outside).
pub fn interp(f: &[f64], x: f64) -> f64 {
    if x < 0.0 || f.is_empty() {
        return 0.0;
    }
    let i = x.floor() as usize;
    if i + 1 >= f.len() {
        return if i < f.len() { f[i] } else { 0.0 };
    }
    let t = x - i as f64;
    f[i] * (1.0 - t) + f[i + 1] * t
}

/// Whether entry `i` of a sequence of `n` values (`value(j)` the j-th) is a local
/// maximum: above its left neighbour and not below its right one, so a plateau counts
/// once, at its first point; the ends count when the values fall away from them.
pub fn is_local_max(n: usize, i: usize, value: impl Fn(usize) -> f64) -> bool {
    let v = value(i);
    (i == 0 || v > value(i - 1)) && (i + 1 == n || v >= value(i + 1))
}

/// Local maxima of `f` in `lo..=hi` (integer lags), refined by parabolic interpolation:
/// `(fractional lag, interpolated value)`.
pub fn peaks(f: &[f64], lo: usize, hi: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let hi = hi.min(f.len().saturating_sub(2));
    for l in lo.max(1)..=hi {
        let (a, b, c) = (f[l - 1], f[l], f[l + 1]);
        if b > a && b >= c {
            let den = a - 2.0 * b + c;
            let off = if den.abs() > 1e-300 {
                (0.5 * (a - c) / den).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            out.push((l as f64 + off, b - 0.25 * (a - c) * off));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acf_of_a_sine_peaks_at_its_period() {
        let x: Vec<f64> = (0..600)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / 12.5).sin())
            .collect();
        let acf = windowed_acf(&x, 40, 180);
        let p = peaks(&acf, 5, 40);
        let best = p.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map(|p| p.0);
        let first = p.first().map(|p| p.0).unwrap_or(0.0);
        assert!(
            (first - 12.5).abs() < 0.2,
            "first peak at {first}, best {best:?}"
        );
    }

    #[test]
    fn detrend_removes_a_ramp() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let d = detrend(&x, 5);
        assert!(d[10..90].iter().all(|v| v.abs() < 1e-9));
    }
}
