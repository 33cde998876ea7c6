//! The reference beat period P: which periodicity of the motion is the music's beat.
//!
//! # The decision, and why
//!
//! Dance shows its rhythm at several metrical levels at once: the beat, the left-right
//! cycle of the feet (2 beats), the bar (2, 3 or 4 beats), the figure (4-8 beats). A
//! single signal's strongest periodicity lands on any of these, so P is chosen from three
//! kinds of evidence (README.md, "Rhythm of a dance", has the measurements):
//!
//! 1. **Salience per signal** (several signals, see [`crate::signals`]): for a trial
//!    period `p` (fractional frames), the comb contrast of the signal's windowed
//!    autocorrelation ([`crate::tempogram`]): the mean at the multiples `k p` minus the
//!    largest mean at the `d`-th subdivisions `(k - j/d) p`, d = 2..7 (a harmonic
//!    sieve). It is high when the signal repeats every `p` and *not* every `p / d`, so it
//!    marks a signal's fundamental period only.
//! 2. **Metrical support** (`support`): a beat period is supported by the salience at
//!    itself, and less by that at its bar levels (`2p` and `3p` at half weight, `4p`,
//!    two levels up, at a quarter) and its half-beat subdivision (a quarter). Unlike
//!    the octave folding used before, a bar of three supports its beat (a waltz's
//!    3-beat bar and 2-beat foot cycle both point at its beat), and a level the motion
//!    repeats at itself wins over one it merely divides: a dancer bouncing at 70 BPM is
//!    at 70, not 140.
//! 3. **Steps** (`steps.rs`, `step_agreement`): the step interval (half a foot's
//!    median cycle), 0.87-1.33 beats on every development dance that moves at its
//!    music's tempo, bounds the levels: full weight when a step takes one to two beats, a
//!    log-normal fall-off outside; absent when the feet do not step.
//! 4. **A weak tempo prior**, log-normal at [`DEFAULT_PRIOR_CENTER_BPM`] with
//!    [`DEFAULT_PRIOR_SIGMA_OCT`] octaves: it only breaks near ties.
//!
//! The score of a trial period is support x steps x prior; [`LevelEvidence`] says which
//! of them decided. [`crate::RhythmParams::tempo_range`] restricts the search to the
//! user's range and centres the prior inside it.
//!
//! The prior used to be centred at 155 BPM with 0.7 octave, which decided the octave on
//! its own: it put the salsa partners 60_10/61_10 at 180/176 BPM (83 % of beats within 2
//! frames) but 70-100 BPM motion at double tempo and waltzes at 120 BPM. Now the salsa
//! partners land at 91/88 BPM (their steps say 133-150 BPM, their figure 45, and the
//! support at 90 is six to seven times that at 180), 7.9 % apart, and their beats agree
//! at chance (23-24 % within 2 frames): a known shortfall of issue 11.

use crate::level::{self, LevelEvidence};
use crate::signals::Signal;
use crate::tempogram::{detrend, interp, is_local_max, windowed_acf};
use serde::Serialize;

/// Centre of the log-normal tempo prior, in BPM: the middle of the 100-120 BPM where
/// most dance music is.
pub const DEFAULT_PRIOR_CENTER_BPM: f64 = 110.0;
/// Spread of the tempo prior, in octaves: wide, so that it only breaks ties (one octave
/// off costs a factor 0.8, two octaves 0.41).
pub const DEFAULT_PRIOR_SIGMA_OCT: f64 = 1.5;
/// Fall-off of the step evidence outside its band, in octaves: the detected steps have
/// extra or missed moves (on the development dances that move at their music's tempo a
/// step takes 0.87-1.33 beats), while the levels it has to tell apart are 1 (half or
/// double) or 1.58 (a bar of three) octaves away.
pub const STEP_SIGMA_OCT: f64 = 0.5;
/// Upper end of the step evidence's band, in octaves of beats per step: a step every
/// second beat at most (1 octave), the longest hold of the common dance figures.
pub const MAX_BEATS_PER_STEP_OCT: f64 = 1.0;

/// One local maximum of the tempo score, for diagnostics and for the user's judgement.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TempoCandidate {
    /// Tempo in beats per minute.
    pub bpm: f64,
    /// Beat period in frames.
    pub period: f64,
    /// Octave-folded salience summed over the signals.
    pub salience: f64,
    /// Agreement with the step interval, in (0, 1] (1 without step evidence).
    pub steps: f64,
    /// Tempo prior at this tempo, in (0, 1].
    pub prior: f64,
    /// `salience * steps * prior`: the chosen candidate has the largest.
    pub score: f64,
}

/// Result of the tempo analysis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TempoEstimate {
    /// The reference beat period P, in frames.
    pub period: f64,
    /// Local maxima of the score, best first.
    pub candidates: Vec<TempoCandidate>,
    /// Per-signal metrical support at the chosen period (name, support).
    pub votes: Vec<(String, f64)>,
    /// Which evidence chose the level.
    pub level: LevelEvidence,
}

/// Settings of the tempo search, derived from [`crate::RhythmParams`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct TempoSearch {
    pub fps: f64,
    pub min_bpm: f64,
    pub max_bpm: f64,
    pub prior_center_bpm: f64,
    pub prior_sigma_oct: f64,
    /// Median step interval in frames, if the feet stepped.
    pub step_period: Option<f64>,
    /// The user bounded the search.
    pub user_range: bool,
}

/// Salience of one signal over the period grid.
struct Salience {
    /// Lag grid start (frames) and step.
    p0: f64,
    step: f64,
    values: Vec<f64>,
}

impl Salience {
    fn at(&self, p: f64) -> f64 {
        if p < self.p0 {
            return 0.0;
        }
        let x = (p - self.p0) / self.step;
        if x > (self.values.len() - 1) as f64 {
            return 0.0;
        }
        interp(&self.values, x)
    }
}

/// Sub-divisions checked by the harmonic sieve of [`comb_contrast`].
const SIEVE: std::ops::RangeInclusive<usize> = 2..=7;

/// Comb-contrast salience of an autocorrelation at period `p`, using multiples up to
/// `max_lag`: the mean correlation at the multiples of `p`, minus the largest mean
/// correlation at the `d`-th subdivisions between them (d = 2..7). A signal that repeats
/// every `q` scores high at `q` only: at `m q` (m = 2..7) the subdivisions by `m` hit the
/// peaks of `q` and cancel the multiples (a harmonic sieve), so folding octaves
/// afterwards cannot credit a 3- or 5-beat multiple to a wrong tempo class. At the true
/// period the subdivisions fall between the peaks (for a sinusoid their mean is
/// `-1/(d-1)`).
///
/// Each multiple counts with the weight [`lag_taper`] of its lag, so that the salience is
/// continuous in `p`: with every multiple up to `max_lag` counted in full, the number of
/// multiples changed by one at every `p = max_lag / k`, which made steps in the salience
/// and pulled the tempo towards multiples of `60 / max_lag` seconds (15 BPM with a 4 s
/// lag: 10 of 23 real dances came out within 0.5 % of one, about 2 by chance).
fn comb_contrast(acf: &[f64], p: f64, max_lag: f64) -> f64 {
    let mut on = 0.0;
    let mut sub = [0.0; 8];
    let mut count = 0.0;
    let mut k = 1.0;
    while k * p < max_lag {
        let w = lag_taper(k * p, max_lag);
        on += w * interp(acf, k * p);
        for d in SIEVE {
            let mean: f64 = (1..d)
                .map(|j| interp(acf, (k - j as f64 / d as f64) * p))
                .sum::<f64>()
                / (d - 1) as f64;
            sub[d] += w * mean;
        }
        count += w;
        k += 1.0;
    }
    if count == 0.0 {
        return 0.0;
    }
    let worst = SIEVE.map(|d| sub[d]).fold(f64::NEG_INFINITY, f64::max);
    (on - worst) / count
}

/// Weight of an autocorrelation lag in [`comb_contrast`]: 1 up to half of `max_lag`,
/// then a raised cosine down to 0 at `max_lag`.
fn lag_taper(lag: f64, max_lag: f64) -> f64 {
    let half = 0.5 * max_lag;
    if lag <= half {
        1.0
    } else if lag >= max_lag {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * (lag - half) / half).cos())
    }
}

/// Longest autocorrelation lag, seconds: lags up to half of it count in full (a full
/// salsa figure is ~2.5 s), then fade out (see [`lag_taper`]).
const MAX_LAG_SECONDS: f64 = 6.0;

/// The windowed autocorrelation the salience is read from, and its longest lag (frames):
/// at most half the clip.
fn signal_acf(signal: &[f64], fps: f64) -> (Vec<f64>, usize) {
    let max_lag = ((MAX_LAG_SECONDS * fps).round() as usize)
        .min(signal.len() / 2)
        .max(4);
    let x = detrend(signal, max_lag);
    let win = ((8.0 * fps).round() as usize).max(2 * max_lag);
    (windowed_acf(&x, max_lag, win), max_lag)
}

fn salience(signal: &[f64], fps: f64) -> Salience {
    let (acf, max_lag) = signal_acf(signal, fps);
    let p0 = 2.0;
    let step = 0.02 * (fps / 30.0).max(1.0);
    let n = ((max_lag as f64 - p0) / step).floor().max(0.0) as usize + 1;
    let values = (0..n)
        .map(|i| comb_contrast(&acf, p0 + i as f64 * step, max_lag as f64).max(0.0))
        .collect();
    Salience { p0, step, values }
}

/// The comb contrast of one signal at each of `bpms`, before the estimator clips it at
/// zero: how much more the signal repeats every beat than at the beat's subdivisions
/// (the autocorrelation is computed once for all of them). For the diagnosis of the beat
/// level (`examples/beat_salience.rs`): on real dances it is negative at every
/// beat-level tempo and positive only at the bar and figure periods (README, session
/// 12). `None` for a rate or a tempo that is not finite and positive, a beat shorter
/// than a frame, or a signal with a value that is not finite or shorter than 8 frames.
pub fn comb_salience(signal: &[f64], fps: f64, bpms: &[f64]) -> Option<Vec<f64>> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(fps) || signal.len() < 8 || signal.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let periods: Vec<f64> = bpms.iter().map(|&bpm| 60.0 * fps / bpm).collect();
    if bpms.iter().any(|&b| !positive(b)) || periods.iter().any(|&p| p < 1.0) {
        return None;
    }
    let (acf, max_lag) = signal_acf(signal, fps);
    Some(
        periods
            .iter()
            .map(|&p| comb_contrast(&acf, p, max_lag as f64))
            .collect(),
    )
}

/// Metrical support of the beat period `p` by one signal: its own salience at `p`, the
/// levels one step above it (the bar of two and the bar of three, `2p` and `3p`) at half
/// weight, the level two steps above (`4p`, a bar of four: two of two) at a quarter, and
/// the half-beat subdivision, one step below, at a quarter. Each metrical level away from
/// the beat counts half as much as the one nearer: a period the motion repeats at itself
/// wins over one it merely divides, and a bar of three (a waltz) supports its beat as a
/// bar of two does, which folding by octaves alone could not do.
///
/// The bar of four at half weight (as it was until session 16) made a waltz's bar support
/// the 4/3 level (four beats to the bar) as much as the beat (three): in 30 s windows of
/// the ballroom dances 5 of 17 waltz windows came out at 117-122 BPM, and 18 of 44
/// windows had their level right; with a quarter none of them and 24 of 44 (15 s
/// windows: 51 -> 63 of 143, 20 s: 25 -> 39 of 90; any weight from 0.15 to 0.35 gives
/// the same 24), with every whole-clip level unchanged (README.md, "Session 16";
/// `examples/invariance.rs`).
fn support(s: &Salience, p: f64) -> f64 {
    s.at(p) + 0.5 * (s.at(2.0 * p) + s.at(3.0 * p)) + 0.25 * (s.at(4.0 * p) + s.at(0.5 * p))
}

/// Agreement of the beat period `p` with the step interval `step` (see `steps.rs`): 1
/// when a step takes one to two beats (dancers step on every beat, or on most beats with
/// holds of a beat), and a log-normal fall-off of [`STEP_SIGMA_OCT`] octaves outside
/// that band. The bound is one-sided on purpose: a rumba stepping slow-quick-quick has
/// its beat above its step rate, a waltz stepping every beat at it, and a log-normal
/// centred on the step rate pulled the rumba R_4 from its 90 BPM periodicity to 60.
fn step_agreement(p: f64, step: Option<f64>) -> f64 {
    match step {
        Some(q) => {
            let beats_per_step = (q / p).log2();
            let outside = if beats_per_step < 0.0 {
                -beats_per_step
            } else {
                (beats_per_step - MAX_BEATS_PER_STEP_OCT).max(0.0)
            };
            let z = outside / STEP_SIGMA_OCT;
            (-0.5 * z * z).exp()
        }
        None => 1.0,
    }
}

/// The log-normal tempo prior at `bpm`: `exp(-0.5 ((log2 bpm - log2 center) / sigma_oct)^2)`,
/// in (0, 1] (shared with the music tracker of onbeat-music).
pub fn prior(bpm: f64, center: f64, sigma_oct: f64) -> f64 {
    let z = (bpm / center).log2() / sigma_oct;
    (-0.5 * z * z).exp()
}

/// One trial period on the grid: (period, metrical support, step agreement, prior).
type GridPoint = (f64, f64, f64, f64);

/// For each grid point, whether it is a local maximum of the metrical support (a plateau
/// counts once, at its first point; the grid's ends count when the support falls away
/// from them): the candidate levels.
fn support_peaks(scored: &[GridPoint]) -> Vec<bool> {
    (0..scored.len())
        .map(|i| scored[i].1 > 0.0 && is_local_max(scored.len(), i, |j| scored[j].1))
        .collect()
}

/// Estimate the reference beat period of a clip from its signals.
pub(crate) fn estimate(signals: &[Signal], search: &TempoSearch) -> TempoEstimate {
    let fps = search.fps;
    // Signals of weight 0 mark beats with their dips but have no vote.
    let sal: Vec<(&Signal, Salience)> = signals
        .iter()
        .filter(|s| s.weight > 0.0)
        .map(|s| (s, salience(&s.values, fps)))
        .collect();
    let p_min = 60.0 * fps / search.max_bpm;
    let p_max = 60.0 * fps / search.min_bpm;
    // Grid in log-period: 0.2 % steps, fine enough for a 4 % tolerance.
    let ratio: f64 = 1.002;
    let n = ((p_max / p_min).ln() / ratio.ln()).ceil() as usize + 1;
    let grid: Vec<f64> = (0..n).map(|i| p_min * ratio.powi(i as i32)).collect();
    let total: f64 = signals.iter().map(|s| s.weight).sum::<f64>().max(1e-12);
    let scored: Vec<GridPoint> = grid
        .iter()
        .map(|&p| {
            let m: f64 = sal
                .iter()
                .map(|(s, v)| s.weight * support(v, p))
                .sum::<f64>()
                / total;
            let st = step_agreement(p, search.step_period);
            let pr = prior(
                60.0 * fps / p,
                search.prior_center_bpm,
                search.prior_sigma_oct,
            );
            (p, m, st, pr)
        })
        .collect();
    let total_score = |x: &GridPoint| x.1 * x.2 * x.3;
    // The candidates are the peaks of the metrical support alone, each then scored with
    // the steps and the prior. The steps and the prior choose among the levels the motion
    // repeats at; taking the peaks of the product instead let their slopes move a level's
    // period (the prior's towards 110 BPM: 1-3 % on the development waltzes and rumbas).
    let is_peak = support_peaks(&scored);
    let peaks: Vec<GridPoint> = scored
        .iter()
        .zip(&is_peak)
        .filter(|(_, &peak)| peak)
        .map(|(x, _)| *x)
        .collect();
    let mut cands: Vec<TempoCandidate> = peaks
        .iter()
        .map(|x| TempoCandidate {
            bpm: 60.0 * fps / x.0,
            period: x.0,
            salience: x.1,
            steps: x.2,
            prior: x.3,
            score: total_score(x),
        })
        .collect();
    cands.sort_by(|a, b| b.score.total_cmp(&a.score));
    let period = match cands.first() {
        Some(c) if c.score > 0.0 => c.period,
        // No periodicity at all: fall back on the prior's centre, clamped to the range.
        _ => {
            60.0 * fps
                / search
                    .prior_center_bpm
                    .clamp(search.min_bpm, search.max_bpm)
        }
    };
    let votes = sal
        .iter()
        .map(|(s, v)| (s.name.to_string(), support(v, period)))
        .collect();
    let best_by = |f: fn(&GridPoint) -> f64| {
        peaks
            .iter()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .map_or(period, |x| x.0)
    };
    let p_support = best_by(|x| x.1);
    let p_steps = best_by(|x| x.1 * x.2);
    let differs = |a: f64, b: f64| (a / b - 1.0).abs() > 0.04;
    let decided = if differs(period, p_steps) {
        "prior"
    } else if differs(p_steps, p_support) {
        "steps"
    } else {
        "periodicity"
    };
    let level = LevelEvidence {
        decided_by: if search.user_range {
            format!("tempo range, {decided}")
        } else {
            decided.to_string()
        },
        step_bpm: search.step_period.map(|q| 60.0 * fps / q),
        periodicity_bpm: 60.0 * fps / p_support,
        with_steps_bpm: 60.0 * fps / p_steps,
        alternatives: level::alternatives(
            &scored
                .iter()
                .zip(&is_peak)
                .map(|(x, &peak)| (x.0, total_score(x), peak))
                .collect::<Vec<_>>(),
            period,
            cands.first().map_or(0.0, |c| c.score),
            fps,
        ),
    };
    cands.truncate(8);
    TempoEstimate {
        period,
        candidates: cands,
        votes,
        level,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The diagnostic salience is high at a sinusoid's period, low at its double tempo,
    /// and refuses what it cannot measure.
    #[test]
    fn comb_salience_marks_the_period_and_rejects_bad_input() {
        let fps = 30.0;
        let x: Vec<f64> = (0..600)
            .map(|i| (std::f64::consts::TAU * i as f64 / 20.0).sin())
            .collect();
        let both = comb_salience(&x, fps, &[90.0, 180.0]).expect("valid");
        let (at_period, at_double) = (both[0], both[1]);
        assert!(
            at_period > 0.5 && at_double < 0.0,
            "{at_period} {at_double}"
        );
        assert_eq!(comb_salience(&x, fps, &[90.0, -90.0]), None);
        assert_eq!(comb_salience(&x, f64::NAN, &[90.0]), None);
        assert_eq!(comb_salience(&x, fps, &[1e6]), None);
        assert_eq!(comb_salience(&x[..5], fps, &[90.0]), None);
        let mut bad = x.clone();
        bad[7] = f64::INFINITY;
        assert_eq!(comb_salience(&bad, fps, &[90.0]), None);
    }

    /// The salience has no step where a multiple of the period reaches the longest lag
    /// (`p = max_lag / k`): such steps made peaks at multiples of 60 / max_lag seconds
    /// BPM on real dances.
    #[test]
    fn comb_contrast_is_continuous_where_a_multiple_leaves_the_lag_range() {
        let max_lag = 180usize;
        let acf: Vec<f64> = (0..=max_lag)
            .map(|l| (0.29 * l as f64).cos() * (-(l as f64) / 90.0).exp())
            .collect();
        for k in 2..=9 {
            let p = max_lag as f64 / k as f64;
            let below = comb_contrast(&acf, p - 1e-7, max_lag as f64);
            let above = comb_contrast(&acf, p + 1e-7, max_lag as f64);
            assert!(
                (below - above).abs() < 1e-4,
                "k {k}: {below} below p = {p}, {above} above"
            );
        }
        assert_eq!(lag_taper(10.0, 180.0), 1.0);
        assert_eq!(lag_taper(180.0, 180.0), 0.0);
        assert!((lag_taper(135.0, 180.0) - 0.5).abs() < 1e-12);
    }

    /// A step every beat or every second beat is the beat's own evidence; a beat slower
    /// than the steps, or one with three beats to a step, is not.
    #[test]
    fn step_band_is_one_to_two_beats_per_step() {
        let q = 20.0;
        for p in [20.0, 15.0, 10.0] {
            assert_eq!(step_agreement(p, Some(q)), 1.0, "period {p}");
        }
        let slower = step_agreement(30.0, Some(q));
        let faster = step_agreement(6.0, Some(q));
        assert!(slower < 0.75 && faster < 0.75, "{slower} {faster}");
        assert!(step_agreement(40.0, Some(q)) < slower);
        assert_eq!(step_agreement(40.0, None), 1.0);
    }
}
