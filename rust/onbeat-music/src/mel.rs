//! A mel filterbank as librosa builds it by default (`librosa.filters.mel` with
//! `htk=False, norm="slaney"`): the Slaney mel scale (linear below 1 kHz, logarithmic
//! above), triangles between neighbouring mel points, each scaled to unit area so that
//! wide high bands do not outweigh narrow low ones.

/// Hz to Slaney mel.
fn hz_to_mel(f: f64) -> f64 {
    const F_SP: f64 = 200.0 / 3.0;
    const MIN_LOG_HZ: f64 = 1000.0;
    let min_log_mel = MIN_LOG_HZ / F_SP;
    let logstep = 6.4f64.ln() / 27.0;
    if f >= MIN_LOG_HZ {
        min_log_mel + (f / MIN_LOG_HZ).ln() / logstep
    } else {
        f / F_SP
    }
}

/// Slaney mel to Hz.
fn mel_to_hz(m: f64) -> f64 {
    const F_SP: f64 = 200.0 / 3.0;
    const MIN_LOG_HZ: f64 = 1000.0;
    let min_log_mel = MIN_LOG_HZ / F_SP;
    let logstep = 6.4f64.ln() / 27.0;
    if m >= min_log_mel {
        MIN_LOG_HZ * (logstep * (m - min_log_mel)).exp()
    } else {
        F_SP * m
    }
}

/// One band: its first FFT bin and its weights from there on (the non-zero run only,
/// so applying the bank costs one multiply per covered bin).
#[derive(Debug, Clone)]
pub(crate) struct Band {
    pub start: usize,
    pub weights: Vec<f32>,
}

/// `n_mels` bands over `0..rate/2` for an FFT of `n_fft` points; bands that cover no
/// bin (possible at the lowest frequencies of a short FFT) are dropped.
pub(crate) fn filterbank(rate: f64, n_fft: usize, n_mels: usize) -> Vec<Band> {
    let bins = n_fft / 2 + 1;
    let fft_freqs: Vec<f64> = (0..bins).map(|k| k as f64 * rate / n_fft as f64).collect();
    let (m_lo, m_hi) = (hz_to_mel(0.0), hz_to_mel(rate / 2.0));
    let pts: Vec<f64> = (0..n_mels + 2)
        .map(|i| mel_to_hz(m_lo + (m_hi - m_lo) * i as f64 / (n_mels + 1) as f64))
        .collect();
    let mut bands = Vec::with_capacity(n_mels);
    for m in 0..n_mels {
        let (a, b, c) = (pts[m], pts[m + 1], pts[m + 2]);
        let norm = 2.0 / (c - a);
        let w: Vec<f64> = fft_freqs
            .iter()
            .map(|&f| ((f - a) / (b - a)).min((c - f) / (c - b)).max(0.0) * norm)
            .collect();
        let Some(start) = w.iter().position(|v| *v > 0.0) else {
            continue;
        };
        let end = w.iter().rposition(|v| *v > 0.0).unwrap_or(start) + 1;
        bands.push(Band {
            start,
            weights: w[start..end].iter().map(|v| *v as f32).collect(),
        });
    }
    bands
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mel_scale_round_trips_and_matches_slaney_points() {
        for f in [0.0, 440.0, 1000.0, 4000.0, 11025.0] {
            assert!((mel_to_hz(hz_to_mel(f)) - f).abs() < 1e-9 * (1.0 + f));
        }
        // librosa.hz_to_mel(1000) == 15, hz_to_mel(4000) == 35.1637...
        assert!((hz_to_mel(1000.0) - 15.0).abs() < 1e-12);
        assert!((hz_to_mel(4000.0) - 35.163_760_3).abs() < 1e-6);
    }

    #[test]
    fn bands_cover_the_spectrum_in_order_with_unit_area() {
        let bank = filterbank(22050.0, 1024, 64);
        assert!(bank.len() >= 60);
        for w in bank.windows(2) {
            assert!(w[1].start >= w[0].start);
        }
        // Slaney norm: weights * bin width (Hz) sum to ~1 for bands spanning many bins.
        let df = 22050.0 / 1024.0;
        let last = bank.last().unwrap();
        let area: f64 = last.weights.iter().map(|v| *v as f64 * df).sum();
        assert!((area - 1.0).abs() < 0.05, "area {area}");
    }
}
