//! Downbeats where the meter can be found.
//!
//! Bars are heard as a repeating accent pattern: the bar's first beat is louder (the
//! kick, the bass note, the chord change). For meter m in {3, 4} and each phase, the
//! contrast is the mean onset strength near the beats at that phase minus the mean at the
//! other beats, over their spread; the best (m, phase) is kept when its contrast is clear
//! ([`MIN_CONTRAST`]) and clearly better than the other meter's, else no meter is reported
//! (beats are never changed by this).

/// Smallest standardised contrast accepted as a meter.
pub const MIN_CONTRAST: f64 = 1.0;

/// (meter, downbeat times) from the envelope, the beat frames and their times.
pub(crate) fn find(env: &[f64], frames: &[usize], times: &[f64]) -> (Option<usize>, Vec<f64>) {
    if frames.len() < 12 {
        return (None, Vec::new());
    }
    // Accent of a beat: the envelope's max within +-2 frames.
    let acc: Vec<f64> = frames
        .iter()
        .map(|&f| {
            let a = f.saturating_sub(2);
            let b = (f + 3).min(env.len());
            env[a..b].iter().cloned().fold(0.0, f64::max)
        })
        .collect();
    let mut best: Option<(usize, usize, f64)> = None;
    let mut per_meter = [f64::NEG_INFINITY; 5];
    for m in [3usize, 4] {
        for phase in 0..m {
            let (on, off): (Vec<f64>, Vec<f64>) = {
                let mut on = Vec::new();
                let mut off = Vec::new();
                for (i, v) in acc.iter().enumerate() {
                    if i % m == phase {
                        on.push(*v);
                    } else {
                        off.push(*v);
                    }
                }
                (on, off)
            };
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let var =
                |v: &[f64], m: f64| v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
            let (mo, mf) = (mean(&on), mean(&off));
            let sd = ((var(&on, mo) / on.len() as f64) + (var(&off, mf) / off.len() as f64))
                .sqrt()
                .max(1e-12);
            let c = (mo - mf) / sd;
            per_meter[m] = per_meter[m].max(c);
            if best.is_none_or(|b| c > b.2) {
                best = Some((m, phase, c));
            }
        }
    }
    match best {
        Some((m, phase, c)) if c >= MIN_CONTRAST => {
            let other = if m == 3 { per_meter[4] } else { per_meter[3] };
            if c - other < 0.5 * MIN_CONTRAST && m == 3 {
                // A 4/4 accent pattern also lifts every third beat now and then; prefer
                // 4 unless 3 is clearly better.
                return (None, Vec::new());
            }
            let downs = times
                .iter()
                .enumerate()
                .filter(|(i, _)| i % m == phase)
                .map(|(_, t)| *t)
                .collect();
            (Some(m), downs)
        }
        _ => (None, Vec::new()),
    }
}
