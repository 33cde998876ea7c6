//! Beats by dynamic programming around the reference period (Kim et al. 2003, in the
//! form of Ellis 2007's beat tracker).
//!
//! Each frame has a beat strength `o(t)` (see [`strength_envelope`]); a beat sequence
//! scores `sum o(b_i) - tightness * sum ln((b_{i+1} - b_i) / P)^2`. Intervals from `P/2`
//! to `2P` are allowed, so the tempo may drift and a beat may be placed where no
//! candidate is (a missing candidate is bridged at the cost of a low strength).

use crate::extrema::Extremum;

/// Beat strength per frame: pulses at the candidate extrema of the rhythm curve (their
/// prominence) and at the dips of each of `dip_signals` (for the joints' speed, the
/// moments a movement stops or turns, the "motion beats" of Kim et al.; for the hips'
/// height, the moments the weight lands), each source normalised by its median pulse and
/// clipped, so no single source dominates; then smoothed over three frames so that a
/// one-frame disagreement between sources still adds up.
pub(crate) fn strength_envelope(
    frames: usize,
    candidates: &[Extremum],
    dip_signals: &[&[f64]],
) -> Vec<f64> {
    let mut env = vec![0.0; frames];
    add_pulses(
        &mut env,
        &candidates
            .iter()
            .map(|c| (c.frame, c.strength))
            .collect::<Vec<_>>(),
    );
    for s in dip_signals {
        add_pulses(&mut env, &dips(s));
    }
    let mut out = vec![0.0; frames];
    for t in 0..frames {
        let a = if t > 0 { env[t - 1] } else { 0.0 };
        let c = if t + 1 < frames { env[t + 1] } else { 0.0 };
        out[t] = 0.25 * a + 0.5 * env[t] + 0.25 * c;
    }
    out
}

/// Local minima of a signal with their depth (mean rise to the neighbouring maxima).
fn dips(signal: &[f64]) -> Vec<(usize, f64)> {
    let scale = signal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let ex = crate::extrema::local_extrema(signal, 1e-9 * scale.max(1e-300));
    ex.iter()
        .filter(|e| !e.maximum)
        .map(|e| (e.frame, e.strength))
        .collect()
}

/// Add pulses normalised by their median strength and clipped at 3.
fn add_pulses(env: &mut [f64], pulses: &[(usize, f64)]) {
    let mut s: Vec<f64> = pulses.iter().map(|p| p.1).filter(|v| *v > 0.0).collect();
    if s.is_empty() {
        return;
    }
    s.sort_by(|a, b| a.total_cmp(b));
    let median = s[s.len() / 2];
    for &(f, v) in pulses {
        if f < env.len() {
            env[f] += (v / median).min(3.0);
        }
    }
}

/// The beat sequence maximising strength minus interval penalty. `period` in frames.
pub fn track(envelope: &[f64], period: f64, tightness: f64) -> Vec<usize> {
    track_local(envelope, &vec![period; envelope.len()], tightness)
}

/// [`track`] with a local beat period per frame (`periods[t]`, frames): the interval
/// ending at beat `t` is judged against the period at `t`. This lets a caller that knows
/// how the tempo changes (a music tracker following a ritardando) keep the same DP, where
/// one global period would penalise every interval of a drifting piece.
///
/// `periods` must have one positive entry per frame of `envelope`.
pub fn track_local(envelope: &[f64], periods: &[f64], tightness: f64) -> Vec<usize> {
    let n = envelope.len();
    assert_eq!(periods.len(), n, "one local period per envelope frame");
    if n == 0 {
        return Vec::new();
    }
    // Normalise the envelope to unit standard deviation so `tightness` has one meaning.
    let mean = envelope.iter().sum::<f64>() / n as f64;
    let sd = (envelope
        .iter()
        .map(|v| (v - mean) * (v - mean))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let o: Vec<f64> = envelope
        .iter()
        .map(|v| if sd > 1e-12 { v / sd } else { 0.0 })
        .collect();
    let mut score = vec![f64::NEG_INFINITY; n];
    let mut back: Vec<Option<usize>> = vec![None; n];
    // ln of every possible interval, once (the inner loop then needs no logarithm): at
    // most twice the longest period, and never longer than the envelope (a period of
    // 5 * 10^8 frames, from a clip stated at 10^9 fps, asked for an 8.7 GB table: Python
    // fuzz, `rhythm` seed 1 call 869526).
    let longest = periods.iter().fold(0.0f64, |m, p| m.max(*p));
    let reach = ((2.0 * longest).round() as usize).saturating_add(1).min(n);
    let ln_interval: Vec<f64> = (0..=reach).map(|d| (d.max(1) as f64).ln()).collect();
    for t in 0..n {
        let period = periods[t];
        let ln_period = period.ln();
        let lo = ((period / 2.0).round() as usize).max(1);
        let hi = ((2.0 * period).round() as usize).max(lo);
        let start_zone = (1.5 * period).ceil() as usize;
        let mut best = if t <= start_zone {
            0.0
        } else {
            f64::NEG_INFINITY
        };
        let mut arg = None;
        if t >= lo {
            let from = t.saturating_sub(hi);
            for (tau, &prev) in score.iter().enumerate().take(t - lo + 1).skip(from) {
                if prev == f64::NEG_INFINITY {
                    continue;
                }
                let r = ln_interval[t - tau] - ln_period;
                let v = prev - tightness * r * r;
                if v > best {
                    best = v;
                    arg = Some(tau);
                }
            }
        }
        if best > f64::NEG_INFINITY {
            score[t] = o[t] + best;
            back[t] = arg;
        }
    }
    // Last beat: the best score within the final 1.5 periods.
    let end_from = n.saturating_sub((1.5 * periods[n - 1]).ceil() as usize + 1);
    let mut last = None;
    let mut best = f64::NEG_INFINITY;
    for (t, &s) in score.iter().enumerate().skip(end_from) {
        if s > best {
            best = s;
            last = Some(t);
        }
    }
    let mut beats = Vec::new();
    let mut cur = last;
    while let Some(t) = cur {
        beats.push(t);
        cur = back[t];
    }
    beats.reverse();
    beats
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_a_regular_pulse_train_and_bridges_a_gap() {
        let mut env = vec![0.0; 200];
        for k in 0..20 {
            if k != 7 {
                env[5 + k * 10] = 1.0;
            }
        }
        let beats = track(&env, 10.0, 100.0);
        assert!(
            beats.contains(&75),
            "the missing beat is bridged: {beats:?}"
        );
        for k in 0..20 {
            assert!(beats.contains(&(5 + k * 10)), "{beats:?}");
        }
    }

    #[test]
    fn follows_a_drifting_tempo() {
        // Intervals growing from 10 to 13 frames.
        let mut env = vec![0.0; 400];
        let mut t = 3.0;
        let mut truth = Vec::new();
        while t < 395.0 {
            env[t as usize] = 1.0;
            truth.push(t as usize);
            t += 10.0 + 3.0 * t / 400.0;
        }
        let beats = track(&env, 11.5, 100.0);
        let hits = truth.iter().filter(|b| beats.contains(b)).count();
        assert!(
            hits as f64 >= 0.95 * truth.len() as f64,
            "{hits}/{}",
            truth.len()
        );
    }
}
