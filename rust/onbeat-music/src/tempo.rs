//! Tempo from an autocorrelation tempogram with a log-normal prior (librosa's
//! `feature.tempo`), and a local tempo curve that follows tempo changes.
//!
//! - **Tempogram**: the onset envelope's autocorrelation in Hann-weighted windows of
//!   [`WINDOW_SECONDS`], every [`COLUMN_SECONDS`], each column normalised by its lag-0
//!   value (librosa's `norm=np.inf`). Computed by FFT, so its cost is a few small FFTs
//!   per second of music.
//! - **Global tempo**: the column mean, scored `ln(1 + 1e6 * acf) + ln prior(bpm)` on a
//!   fine log-tempo grid (librosa takes the argmax over integer lags; interpolating the
//!   ACF between lags removes the 1-2 % quantisation of a 86 fps lag grid). The prior is
//!   onbeat-rhythm's log-normal [`onbeat_rhythm::tempo::prior`], centred by default at
//!   librosa's 120 BPM with one octave of spread. Between the best level and the
//!   levels 3/2 and 4/3 away, which group the same pulses in threes, the one whose half
//!   beat is in the autocorrelation too wins a near tie ([`crate::regroup`]).
//! - **Local tempo**: a Viterbi path through the columns over tempi within
//!   [`LOCAL_SPAN_OCT`] of the global tempo, scoring each column's ACF at the tempo,
//!   weighted by [`LEVEL_SIGMA_OCT`] around the global tempo, minus a penalty on the
//!   squared change of log tempo between columns. Steady music gives a flat path; a
//!   ritardando a falling one. The weight keeps the path at the global tempo's metrical
//!   level: the ACF of a 4 s window grows towards short lags, and without it the path
//!   ran to the span's fast edge (1.32x) on 10 of 79 real recordings whose global tempo
//!   was right (`scripts/music-measure-real`).

use realfft::RealFftPlanner;

use onbeat_rhythm::level::{alternatives, LevelAlternative};

use crate::params::ValidMusicParams;
use crate::regroup;

/// Length of a tempogram window, seconds (librosa: 384 hops of 23 ms = 8.9 s).
pub const WINDOW_SECONDS: f64 = 8.0;
/// Spacing of the tempogram columns, seconds.
pub const COLUMN_SECONDS: f64 = 0.5;
/// Half-width of the local tempo search around the global tempo, octaves.
pub const LOCAL_SPAN_OCT: f64 = 0.4;
/// Window of the local tempo columns, seconds: shorter than the global one so a
/// ritardando over a few bars is seen.
pub const LOCAL_WINDOW_SECONDS: f64 = 4.0;
/// Spread, in octaves, of the log-normal weight on the local tempo's ACF around the
/// global tempo: half the search span, so that a tempo change the music shows in every
/// column is followed (the renders' ramps of 90-130 BPM lie within 0.27 octave of their
/// global tempo; their beats are unchanged with the weight at 0.1-0.3 octave) while a
/// neighbouring peak at 4/3 or 5/4 of the tempo (0.32-0.42 octave) weighs 0.11-0.33 of
/// one at the global tempo and no longer pulls the path off the level.
pub const LEVEL_SIGMA_OCT: f64 = 0.2;
/// Penalty on the squared change of log2 tempo between consecutive columns (per
/// column); 400 makes a 5 % jump cost as much as a perfect ACF peak (1.0) gains.
const CHANGE_PENALTY: f64 = 400.0;
/// Log-tempo grid step, octaves (0.25 %).
const GRID_OCT: f64 = 0.0036;

/// The tempo analysis of an onset envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct Tempo {
    /// Global tempo, BPM.
    pub bpm: f64,
    /// Local maxima of the global score (bpm, score), at most 8: the chosen tempo first,
    /// then by score (the chosen one may be a regrouping of the best: [`crate::regroup`]).
    pub candidates: Vec<(f64, f64)>,
    /// The other metrical levels (double, half, 3/2...) inside the tempo range, best
    /// first, each with its score over the chosen tempo's: the tempogram's level is the
    /// tracker's least certain decision, and a user who hears the song at another level
    /// takes it with the alternative's `tempo_range`.
    pub alternatives: Vec<LevelAlternative>,
    /// The tempogram's best level (BPM) when the half beat chose a level 3/2 or 4/3 away
    /// from it instead ([`crate::regroup`]); `None` when the best level is the tempo.
    pub regrouped_from: Option<f64>,
    /// Times (s, from the envelope's frame 0) of the local tempo columns.
    pub column_times: Vec<f64>,
    /// Local tempo at each column, BPM.
    pub local_bpm: Vec<f64>,
}

/// Autocorrelation columns: `cols[c][lag]`, lag 0..=max_lag, normalised by lag 0.
fn tempogram(env: &[f64], fps: f64, window_s: f64, max_lag: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let n = env.len();
    let win = ((window_s * fps).round() as usize).max(max_lag + 2);
    let step = ((COLUMN_SECONDS * fps).round() as usize).max(1);
    let nfft = (2 * win).next_power_of_two();
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(nfft);
    let inv = planner.plan_fft_inverse(nfft);
    let mut buf = fwd.make_input_vec();
    let mut spec = fwd.make_output_vec();
    let hann: Vec<f64> = (0..win)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / win as f64).cos())
        .collect();
    let mut cols = Vec::new();
    let mut times = Vec::new();
    let mut centre = 0usize;
    while centre < n.max(1) {
        let start = centre as isize - (win / 2) as isize;
        buf.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..win {
            let s = start + i as isize;
            if s >= 0 && (s as usize) < n {
                buf[i] = env[s as usize] * hann[i];
            }
        }
        fwd.process(&mut buf, &mut spec)
            .expect("sizes from the plan");
        for c in spec.iter_mut() {
            *c = realfft::num_complex::Complex::new(c.norm_sqr(), 0.0);
        }
        inv.process(&mut spec, &mut buf)
            .expect("sizes from the plan");
        let z = buf[0];
        let col: Vec<f64> = (0..=max_lag)
            .map(|l| if z > 1e-300 { buf[l] / z } else { 0.0 })
            .collect();
        cols.push(col);
        times.push(centre as f64 / fps);
        centre += step;
    }
    (cols, times)
}

fn lerp(f: &[f64], x: f64) -> f64 {
    onbeat_rhythm::tempogram::interp(f, x)
}

/// Tempo analysis of `env` (at `fps`) under `params`: the global tempo, then the local
/// path around it.
pub fn estimate(env: &[f64], fps: f64, params: &ValidMusicParams) -> Tempo {
    let Global {
        bpm,
        candidates,
        scored,
        regrouped_from,
    } = global_scored(env, fps, params);
    let alternatives = level_alternatives(&scored, bpm);
    let (min_bpm, max_bpm) = params.tempo_range();
    let (column_times, local_bpm) = if params.follow_tempo() {
        local_path(env, fps, bpm, min_bpm, max_bpm)
    } else {
        (vec![0.0], vec![bpm])
    };
    Tempo {
        bpm,
        candidates,
        alternatives,
        regrouped_from,
        column_times,
        local_bpm,
    }
}

/// The metrical alternatives to `bpm` on the global score grid `(bpm, score, peak)`:
/// onbeat-rhythm's rule for a motion's levels (the best peak within 4 % of each relation,
/// else the nearest grid point), on periods in seconds. The scores are logarithms (of the
/// tempogram's autocorrelation and the prior), so each is compared as `exp(score -
/// chosen)`: its autocorrelation times prior over the chosen tempo's (at most 1: a
/// regrouping that scored higher before the half beat chose the beat shows as 1).
fn level_alternatives(scored: &[(f64, f64, bool)], bpm: f64) -> Vec<LevelAlternative> {
    let Some(chosen) = scored
        .iter()
        .min_by(|a, b| (a.0 - bpm).abs().total_cmp(&(b.0 - bpm).abs()))
        .map(|g| g.1)
    else {
        return Vec::new();
    };
    let grid: Vec<(f64, f64, bool)> = scored
        .iter()
        .rev()
        .map(|&(b, score, peak)| (60.0 / b, (score - chosen).exp(), peak))
        .collect();
    alternatives(&grid, 60.0 / bpm, 1.0, 1.0)
}

/// The global tempo (BPM) and the local maxima of its score (bpm, score), the chosen
/// tempo first.
pub(crate) fn global(env: &[f64], fps: f64, params: &ValidMusicParams) -> (f64, Vec<(f64, f64)>) {
    let g = global_scored(env, fps, params);
    (g.bpm, g.candidates)
}

/// The global tempo's analysis.
struct Global {
    /// The chosen tempo, BPM.
    bpm: f64,
    /// The score's local maxima (bpm, score), the chosen one first.
    candidates: Vec<(f64, f64)>,
    /// The whole score grid `(bpm, score, local maximum)`, by rising tempo.
    scored: Vec<(f64, f64, bool)>,
    /// The best-scoring level when the half beat chose a regrouping of it instead.
    regrouped_from: Option<f64>,
}

/// [`global`] with its whole score grid.
fn global_scored(env: &[f64], fps: f64, params: &ValidMusicParams) -> Global {
    let (min_bpm, max_bpm) = params.tempo_range();
    let (center, sigma) = params.prior();
    let max_lag = (60.0 * fps / min_bpm).ceil() as usize + 2;
    // Global: mean tempogram with the prior.
    let (cols, _) = tempogram(env, fps, WINDOW_SECONDS, max_lag);
    let mut mean = vec![0.0; max_lag + 1];
    for c in &cols {
        for (m, v) in mean.iter_mut().zip(c) {
            *m += v / cols.len() as f64;
        }
    }
    let n_grid = ((max_bpm / min_bpm).log2() / GRID_OCT).ceil() as usize + 1;
    let grid: Vec<f64> = (0..n_grid)
        .map(|i| min_bpm * 2f64.powf(i as f64 * GRID_OCT))
        .filter(|b| *b <= max_bpm * 1.000001)
        .collect();
    let acf = |b: f64, beats: f64| lerp(&mean, beats * 60.0 * fps / b).max(0.0);
    let prior = |b: f64| onbeat_rhythm::tempo::prior(b, center, sigma).ln();
    let score: Vec<f64> = grid
        .iter()
        .map(|&b| (1e6 * acf(b, 1.0)).ln_1p() + prior(b))
        .collect();
    let peak: Vec<bool> = (0..grid.len())
        .map(|i| onbeat_rhythm::tempogram::is_local_max(grid.len(), i, |j| score[j]))
        .collect();
    let mut candidates: Vec<usize> = (0..grid.len()).filter(|&i| peak[i]).collect();
    candidates.sort_by(|&a, &b| score[b].total_cmp(&score[a]));
    // The beat among the best level and its regroupings, by the half beat.
    let best = candidates.first().copied();
    let chosen = best.map(|best| {
        regroup::choose(best, &grid, &score, &peak, |i| {
            let b = grid[i];
            (1e6 * (acf(b, 1.0) + regroup::HALF_BEAT_WEIGHT * acf(b, 0.5))).ln_1p() + prior(b)
        })
    });
    if let Some(c) = chosen {
        candidates.retain(|&i| i != c);
        candidates.insert(0, c);
    }
    candidates.truncate(8);
    let bpm = chosen.map(|c| grid[c]).unwrap_or(center);
    let regrouped_from = best.filter(|&b| Some(b) != chosen).map(|b| grid[b]);
    let candidates = candidates.iter().map(|&i| (grid[i], score[i])).collect();
    let scored = (0..grid.len())
        .map(|i| (grid[i], score[i], peak[i]))
        .collect();
    Global {
        bpm,
        candidates,
        scored,
        regrouped_from,
    }
}

/// The Viterbi local tempo path around `global` BPM.
pub(crate) fn local_path(
    env: &[f64],
    fps: f64,
    global: f64,
    min_bpm: f64,
    max_bpm: f64,
) -> (Vec<f64>, Vec<f64>) {
    let lo = (global * 2f64.powf(-LOCAL_SPAN_OCT)).max(min_bpm);
    let hi = (global * 2f64.powf(LOCAL_SPAN_OCT)).min(max_bpm);
    let max_lag = (60.0 * fps / lo).ceil() as usize + 2;
    let (cols, times) = tempogram(env, fps, LOCAL_WINDOW_SECONDS, max_lag);
    let nb = ((hi / lo).log2() / GRID_OCT).ceil() as usize + 1;
    let bins: Vec<f64> = (0..nb)
        .map(|i| lo * 2f64.powf(i as f64 * GRID_OCT))
        .collect();
    let level = |b: f64| (-0.5 * ((b / global).log2() / LEVEL_SIGMA_OCT).powi(2)).exp();
    let obs = |c: &[f64], b: f64| lerp(c, 60.0 * fps / b) * level(b);
    // Transitions only within +-MAX_STEP bins (a 6 % change per column is beyond any
    // musical tempo change; it bounds the cost at O(columns x bins x 2 MAX_STEP)).
    const MAX_STEP: usize = 16;
    let mut score: Vec<f64> = bins.iter().map(|&b| obs(&cols[0], b)).collect();
    let mut back: Vec<Vec<u16>> = Vec::with_capacity(cols.len());
    back.push((0..nb as u16).collect());
    let step_cost: Vec<f64> = (0..=MAX_STEP)
        .map(|k| CHANGE_PENALTY * (k as f64 * GRID_OCT).powi(2))
        .collect();
    for c in &cols[1..] {
        let mut next = vec![f64::NEG_INFINITY; nb];
        let mut arg = vec![0u16; nb];
        for j in 0..nb {
            let from = j.saturating_sub(MAX_STEP);
            let to = (j + MAX_STEP).min(nb - 1);
            for i in from..=to {
                let v = score[i] - step_cost[i.abs_diff(j)];
                if v > next[j] {
                    next[j] = v;
                    arg[j] = i as u16;
                }
            }
            next[j] += obs(c, bins[j]);
        }
        score = next;
        back.push(arg);
    }
    let mut j = (0..nb)
        .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        .unwrap_or(0);
    let mut path = vec![0.0; cols.len()];
    for c in (0..cols.len()).rev() {
        path[c] = bins[j];
        j = back[c][j] as usize;
    }
    (times, path)
}

impl Tempo {
    /// Local beat period in frames for each of `frames` frames at `fps` (log-linear
    /// interpolation between the columns).
    pub fn periods(&self, frames: usize, fps: f64) -> Vec<f64> {
        let n = self.column_times.len();
        (0..frames)
            .map(|t| {
                let time = t as f64 / fps;
                let bpm = if n == 1 {
                    self.local_bpm[0]
                } else {
                    let dt = self.column_times[1] - self.column_times[0];
                    let x = (time / dt).clamp(0.0, (n - 1) as f64);
                    let i = (x.floor() as usize).min(n - 2);
                    let u = x - i as f64;
                    (self.local_bpm[i].ln() * (1.0 - u) + self.local_bpm[i + 1].ln() * u).exp()
                };
                60.0 * fps / bpm
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pulses of height `h` every `60 / bpm` s from `t0`, added to `env` at `fps`.
    fn pulses(env: &mut [f64], fps: f64, bpm: f64, t0: f64, h: f64) {
        let mut t = t0;
        while ((t * fps).round() as usize) < env.len() {
            env[(t * fps).round() as usize] += h;
            t += 60.0 / bpm;
        }
    }

    /// Two pulse trains of equal strength, at 120 and 157 BPM (a 1.31 ratio, near the
    /// edge of the local span): with the global tempo at 120 the local path stays there
    /// instead of running to the faster train, whose 4 s autocorrelation is as high.
    #[test]
    fn the_local_path_keeps_the_global_level() {
        let fps = 86.0;
        let mut env = vec![0.0; (40.0 * fps) as usize];
        pulses(&mut env, fps, 120.0, 0.1, 1.0);
        pulses(&mut env, fps, 157.0, 0.3, 1.0);
        let (_, path) = local_path(&env, fps, 120.0, 40.0, 240.0);
        for b in &path {
            assert!(
                (b / 120.0 - 1.0).abs() < 0.04,
                "local tempo {b:.1}: {path:?}"
            );
        }
    }

    /// A steady ramp from 90 to 130 BPM is still followed around its global tempo.
    #[test]
    fn the_local_path_follows_a_ramp() {
        let fps = 86.0;
        let len = 40.0;
        let mut env = vec![0.0; (len * fps) as usize];
        let bpm = |t: f64| 90.0 + 40.0 * t / len;
        let mut t = 0.2;
        while t < len - 0.1 {
            env[(t * fps).round() as usize] = 1.0;
            t += 60.0 / bpm(t);
        }
        let (times, path) = local_path(&env, fps, 110.0, 40.0, 240.0);
        for (time, b) in times.iter().zip(&path) {
            if *time > 4.0 && *time < len - 4.0 {
                let want = bpm(*time);
                assert!(
                    (b / want - 1.0).abs() < 0.05,
                    "at {time:.1} s: {b:.1}, want {want:.1}"
                );
            }
        }
    }

    /// An envelope of `bars` repeats of `pattern` (heights per `per_beat`-th of a beat)
    /// at `bpm`, each pulse a 3-frame bump.
    fn groove(bpm: f64, per_beat: usize, pattern: &[f64], seconds: f64) -> Vec<f64> {
        let fps = 86.0;
        let mut env = vec![0.0; (seconds * fps) as usize];
        let step = 60.0 / bpm / per_beat as f64;
        let mut k = 0;
        loop {
            let at = 0.2 + k as f64 * step;
            let i = (at * fps).round() as usize;
            if i + 1 >= env.len() {
                break;
            }
            let h = pattern[k % pattern.len()];
            env[i] += h;
            env[i - 1] += 0.5 * h;
            env[i + 1] += 0.5 * h;
            k += 1;
        }
        env
    }

    fn tempo_of(env: &[f64]) -> Tempo {
        estimate(env, 86.0, &crate::MusicParams::new().check().unwrap())
    }

    /// Eighth notes at 140 BPM with a tresillo (3 + 3 + 2 eighths) accented over them:
    /// the score at three eighths (93 BPM) is a hair above the beat's (13.293 against
    /// 13.289), and the half beat, which the eighths play and the 93 BPM reading does
    /// not have, decides. (With the tresillo stronger, 93 BPM wins by more than the half
    /// beat weighs: the rule breaks near ties only.)
    #[test]
    fn a_tresillo_over_eighth_notes_keeps_its_beat() {
        let pattern = [1.0, 0.2, 0.2, 0.6, 0.2, 0.2, 0.6, 0.2];
        let t = tempo_of(&groove(140.0, 2, &pattern, 40.0));
        assert!((t.bpm / 140.0 - 1.0).abs() < 0.03, "{:.1} BPM", t.bpm);
        let from = t.regrouped_from.expect("the half beat chose the level");
        assert!(
            (from / 93.3 - 1.0).abs() < 0.04,
            "regrouped from {from:.1} BPM"
        );
    }

    /// A shuffle at 100 BPM (beats in three, the middle triplet silent, as a swung
    /// eighth has it) stays at its beat: its reading in twos at 150 BPM has the half beat
    /// on its lattice, but the prior keeps the near tie at 100.
    #[test]
    fn a_shuffle_keeps_its_beat() {
        let pattern = [1.0, 0.0, 0.5];
        let t = tempo_of(&groove(100.0, 3, &pattern, 40.0));
        assert!((t.bpm / 100.0 - 1.0).abs() < 0.03, "{:.1} BPM", t.bpm);
    }
}
