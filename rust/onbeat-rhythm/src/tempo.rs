//! The reference beat period P: which periodicity of the motion is the music's beat.
//!
//! # The decision, and why
//!
//! Dance shows its rhythm at several metrical levels at once: a salsa dancer's basic
//! figure repeats every 8 beats, each foot lifts about every 2 beats, the hips sway every
//! 4; a charleston dancer swings the arms on every beat and kicks every 4. A single
//! signal's strongest periodicity therefore lands on any of these levels, and naive
//! period estimates jump between them. We settle the level in two steps:
//!
//! 1. **Salience per signal** (several signals, see [`crate::signals`]): for a trial
//!    period `p` (fractional frames), the comb contrast of the signal's windowed
//!    autocorrelation ([`crate::tempogram`]): the mean at the multiples `k p` minus the
//!    largest mean at the `d`-th subdivisions `(k - j/d) p`, d = 2..7 (a harmonic
//!    sieve). It is high when the signal repeats every `p` and *not* every `p / d`, so it
//!    marks a signal's fundamental period only, with none of the bias towards long lags
//!    of the raw autocorrelation. (With halves alone, a 120 BPM dancer's 3-beat multiple
//!    credited the 160 BPM class; with d up to 3, a 180 BPM dancer's 5-beat multiple
//!    credited 144 BPM.)
//! 2. **Octave folding and a tempo prior**: the saliences of all signals at `p 2^k`
//!    (k = -4..4) are summed into one score per tempo *class*, so the 8-beat figure, the
//!    2-beat step and the 1-beat swing all vote for the same class. The octave inside the
//!    class is chosen by a log-normal prior on tempo, centred at
//!    [`DEFAULT_PRIOR_CENTER_BPM`] with [`DEFAULT_PRIOR_SIGMA_OCT`] octaves of spread, as
//!    audio beat trackers do (Ellis 2007; librosa centres at 120 BPM with one octave).
//!
//! We centre the prior higher than audio trackers, at 155 BPM, because the motion,
//! unlike audio, rarely shows the beat level itself, and the classes that the folded
//! salience leaves open are an octave apart: with the centre at 155 BPM the chosen
//! octave is, in effect, 110-220 BPM (the prior's spread, 0.7 octave, only decides
//! between classes of similar salience). Measured on the CMU dances at 30 fps
//! (`cargo run --release -p onbeat-rhythm --example dances`):
//!
//! - salsa 60_10 / 61_10 (partners): the folded salience peaks in the 176-196 BPM class
//!   on the speed, hands, feet and hip signals (the ST-PCA curve at 168-172); the clips'
//!   strongest regular events are a figure of 72-87 frames and foot lifts every ~18,
//!   i.e. a 90-100 BPM pulse if read literally, while salsa music runs at 160-220 BPM
//!   with steps on the beats. Result: 180 / 176 BPM. A centre of 120 (librosa's) picks
//!   the 90 BPM octave.
//! - charleston1/2: arms swing on every beat at 180-197 BPM, the feet kick every 4 beats,
//!   the hips bounce twice per beat (every ~5 frames in charleston1); the 90-100 BPM
//!   octave has the same folded salience and loses on the prior, the 350-400 BPM one is
//!   outside the default search range (40-320 BPM).
//! - lambada: hips and feet repeat every ~27 frames in a 54-frame figure (67 / 33 BPM);
//!   the class is 133 BPM (4 beats per figure), its octaves 67 and 266 lose on the prior.
//!
//! A centre of 155 keeps a 120 BPM bounce at 120 (not 240) and a 180-210 BPM one where
//! it is. The price: a motion that truly moves once per beat below ~110 BPM (a slow
//! hip-hop bounce at 90) is reported at double tempo unless the user gives
//! [`crate::RhythmParams::tempo_range`], which restricts the search to the user's range
//! and centres the prior inside it.

use crate::signals::Signal;
use crate::tempogram::{detrend, interp, windowed_acf};
use serde::Serialize;

/// Centre of the log-normal tempo prior, in BPM: the middle of the 100-120 BPM where
/// most dance music is.
pub const DEFAULT_PRIOR_CENTER_BPM: f64 = 110.0;
/// Spread of the tempo prior, in octaves: wide, so that it only breaks ties (one octave
/// off costs a factor 0.8, two octaves 0.41).
pub const DEFAULT_PRIOR_SIGMA_OCT: f64 = 1.5;
/// Spread of the step evidence, in octaves: the median step interval of the development
/// dances lies within 0.66-1.5 beats (about +-0.6 octave), while the levels it has to
/// tell apart are 1 (half/double) or 1.58 (a bar of three) octaves away.
pub const STEP_SIGMA_OCT: f64 = 0.5;

/// One local maximum of the tempo score, for diagnostics and for the user's judgement.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TempoCandidate {
    /// Tempo in beats per minute.
    pub bpm: f64,
    /// Beat period in frames.
    pub period: f64,
    /// Octave-folded salience summed over the signals.
    pub salience: f64,
    /// Agreement with the median step interval, in (0, 1] (1 without step evidence).
    pub steps: f64,
    /// Tempo prior at this tempo, in (0, 1].
    pub prior: f64,
    /// `salience * steps * prior`: the chosen candidate has the largest.
    pub score: f64,
}

/// Which evidence chose the metrical level: the tempo the periodicities alone would
/// choose, with the steps added, and with the prior added (the result).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LevelEvidence {
    /// "periodicity" (the motion's repetitions alone), "steps" (the step interval moved
    /// the choice to another level), "prior" (a near tie broken by the tempo prior),
    /// prefixed by "tempo range, " when the user's range bounded the search.
    pub decided_by: String,
    /// The tempo of the median step interval, BPM, if the feet stepped.
    pub step_bpm: Option<f64>,
    /// The best tempo by metrical support alone, BPM.
    pub periodicity_bpm: f64,
    /// The best tempo by support and steps, BPM.
    pub with_steps_bpm: f64,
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
fn comb_contrast(acf: &[f64], p: f64, max_lag: f64) -> f64 {
    let mut on = 0.0;
    let mut sub = [0.0; 8];
    let mut count = 0.0;
    let mut k = 1.0;
    while k * p <= max_lag {
        on += interp(acf, k * p);
        for d in SIEVE {
            let mean: f64 = (1..d)
                .map(|j| interp(acf, (k - j as f64 / d as f64) * p))
                .sum::<f64>()
                / (d - 1) as f64;
            sub[d] += mean;
        }
        count += 1.0;
        k += 1.0;
    }
    if count == 0.0 {
        return 0.0;
    }
    let worst = SIEVE.map(|d| sub[d]).fold(f64::NEG_INFINITY, f64::max);
    (on - worst) / count
}

fn salience(signal: &[f64], fps: f64, frames: usize) -> Salience {
    // Longest lag: 4 s (a full salsa figure is ~2.5 s), at most half the clip.
    let max_lag = ((4.0 * fps).round() as usize).min(frames / 2).max(4);
    let x = detrend(signal, max_lag);
    let win = ((8.0 * fps).round() as usize).max(2 * max_lag);
    let acf = windowed_acf(&x, max_lag, win);
    let p0 = 2.0;
    let step = 0.02 * (fps / 30.0).max(1.0);
    let n = ((max_lag as f64 - p0) / step).floor().max(0.0) as usize + 1;
    let values = (0..n)
        .map(|i| comb_contrast(&acf, p0 + i as f64 * step, max_lag as f64).max(0.0))
        .collect();
    Salience { p0, step, values }
}

/// Metrical support of the beat period `p` by one signal: its own salience at `p`, the
/// bar and figure levels above it (2, 3 and 4 beats) at half weight, the half-beat
/// subdivision at a quarter. Each level away from the beat counts half as much as the
/// one nearer: a period the motion repeats at itself wins over one it merely divides,
/// and a bar of three (a waltz) supports its beat as a bar of two or four does, which
/// folding by octaves alone could not do.
fn support(s: &Salience, p: f64) -> f64 {
    s.at(p) + 0.5 * (s.at(2.0 * p) + s.at(3.0 * p) + s.at(4.0 * p)) + 0.25 * s.at(0.5 * p)
}

/// Agreement of the beat period `p` with the median step interval (see
/// [`crate::steps`]): a log-normal weight, [`STEP_SIGMA_OCT`] octaves wide.
fn step_agreement(p: f64, step: Option<f64>) -> f64 {
    match step {
        Some(q) => {
            let z = (p / q).log2() / STEP_SIGMA_OCT;
            (-0.5 * z * z).exp()
        }
        None => 1.0,
    }
}

fn prior(bpm: f64, center: f64, sigma_oct: f64) -> f64 {
    let z = (bpm / center).log2() / sigma_oct;
    (-0.5 * z * z).exp()
}

/// One trial period on the grid: (period, metrical support, step agreement, prior).
type GridPoint = (f64, f64, f64, f64);

/// Estimate the reference beat period of a clip from its signals.
pub(crate) fn estimate(signals: &[Signal], search: &TempoSearch, frames: usize) -> TempoEstimate {
    let fps = search.fps;
    let sal: Vec<(&Signal, Salience)> = signals
        .iter()
        .map(|s| (s, salience(&s.values, fps, frames)))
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
    let mut cands: Vec<TempoCandidate> = Vec::new();
    for i in 0..scored.len() {
        let s = total_score(&scored[i]);
        let left = if i > 0 {
            total_score(&scored[i - 1])
        } else {
            f64::NEG_INFINITY
        };
        let right = if i + 1 < scored.len() {
            total_score(&scored[i + 1])
        } else {
            f64::NEG_INFINITY
        };
        if s > left && s >= right {
            let (p, m, st, pr) = scored[i];
            cands.push(TempoCandidate {
                bpm: 60.0 * fps / p,
                period: p,
                salience: m,
                steps: st,
                prior: pr,
                score: s,
            });
        }
    }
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
        scored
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
    };
    cands.truncate(8);
    TempoEstimate {
        period,
        candidates: cands,
        votes,
        level,
    }
}
