//! The onset-strength envelope, in the manner of librosa's `onset_strength`: a log-power
//! mel spectrogram, its positive first difference in time, averaged over the bands; and
//! its broadband twin, the median over the bands (librosa's `beat_track` aggregate).
//!
//! # Choices, and why
//! - **No resampling**: the STFT's hop and window are scaled to the file's rate (about
//!   11.6 ms and 46 ms at any rate) after an integer decimation of rates above 32 kHz.
//!   Beat onsets live below a few kHz; the decimation halves the cost of 44.1/48 kHz files
//!   and keeps the analysis rate near 86 frames per second for every file.
//! - **Hop 11.6 ms** (librosa uses 23 ms): beat times are read to a quarter of the
//!   10 ms the latency test allows before the sub-frame refinement of `crate::track`.
//! - **Window 46 ms** (librosa: 93 ms): a shorter window smears an onset over fewer
//!   frames, so the envelope's peak moves less with the sound before it (the cause of
//!   librosa's 20-40 ms lag varying between pieces).
//! - **Two aggregates**: the mean over the bands carries the tempo (over two frames:
//!   below), the meter and the onset count; the median places the beats. An onset that
//!   rises in most bands (a drum hit, a full chord) is in both; one that rises in a few
//!   (a melody or bass note on the off-beat, a hi-hat in a mix) only in the mean. On 79 real recordings
//!   (`scripts/music-measure-real`) the median's beats agree better with librosa's and
//!   essentia's (agreed clips F 0.909 -> 0.921; whole songs 0.937 -> 0.948), the phase
//!   of two songs that slipped to the off-beat among them. The tempo stays on the mean:
//!   on drums over digital silence a hi-hat rises in every band, and with the median
//!   the synthesized drift clip's tempo went to its eighth notes.
//! - **The tempo from rises over 23 ms**: the envelope the tempo is read from takes each
//!   band's rise across two frames (`TEMPO_LAG`, librosa's hop), the others across one.
//!   The beats' times need the short step; the tempo's level does not. With the rises
//!   of one frame the tempogram took 4/3, 3/2 or 2/3 of the references' tempo on three
//!   of the real recordings they agree on. On the 79 recordings: agreed clips F 0.921 ->
//!   0.954, 36 -> 38 of 41 at F >= 0.8; all 79 clips 0.851 -> 0.875; whole songs 0.955 ->
//!   0.963 and 0.892 -> 0.900. Three or four frames give 0.962 and 0.872-0.876; librosa's
//!   own analysis for the tempo (a second spectrogram, 93 ms window at its 23 ms hop)
//!   0.963 and 0.880, for half the analysis time more; the 93 ms window at the 11.6 ms
//!   hop 0.953 and 0.872. Smoothing the one-frame envelope in time instead does less
//!   (0.941 over 4 frames, 0.916 over 8). Placing the beats on the 93 ms window's
//!   envelope mended one song's phase and lost another's (0.917), so they stay on the
//!   one-frame rises. The synthesized clips and the renders score as before.
//! - **A low envelope** (the mean rise of the bands below [`LOW_HZ`]) places nothing:
//!   the tracked beats are checked against it for a sixteenth's slip onto anticipations
//!   (`crate::syncopation`). Placing the beats on it as well lost real songs to their
//!   off-beat (the root README, "Dance styles").
//! - **Latency**: frame `t` is centred at `t * hop` (the signal is zero-padded by half a
//!   window), and the log-power rises as soon as an onset enters the window, i.e. before
//!   the frame centre reaches it. [`FRONT_END_LATENCY_WINDOWS`] is that measured offset,
//!   in windows, and [`OnsetEnvelope::time`] subtracts it (see the latency test).

use realfft::RealFftPlanner;

use crate::audio::Audio;
use crate::mel;

/// Analysis rate aimed at, in frames per second (hop = rate / this).
pub const TARGET_FPS: f64 = 22050.0 / 256.0;
/// STFT window length in hops.
const WINDOW_HOPS: usize = 4;
/// Frames over which the envelope the tempo is read from takes its rises: 2 hops, 23 ms,
/// librosa's hop (see the module's choices).
pub(crate) const TEMPO_LAG: usize = 2;
/// Mel bands.
const N_MELS: usize = 64;
/// The bands of the low envelope peak at or below this frequency, Hz: kick drums, bass
/// and surdo fundamentals (7 of the 64 bands at the 22.05 kHz analysis rate).
pub const LOW_HZ: f64 = 400.0;
/// Dynamic range kept by the log (librosa's `top_db`).
const TOP_DB: f32 = 80.0;
/// Envelope peak position relative to the true onset, in STFT windows: a negative value
/// means the peak comes early. Measured over the whole development set (8 synthesized
/// clips and 6 fluidsynth renders, `cargo run --release -p onbeat-music --example
/// music_eval`): without compensation the beats came 5.4 ms early on average (synthesized
/// -8 ms, renders -3 ms, their sound starting 2-3 ms after the note-on), i.e. -0.12 of
/// the 46 ms window. The latency test asserts the compensated beats land within 10 ms.
pub const FRONT_END_LATENCY_WINDOWS: f64 = -0.12;

/// The onset envelope of a piece of audio at the analysis rate.
#[derive(Debug, Clone, PartialEq)]
pub struct OnsetEnvelope {
    /// Onset strength per frame (>= 0): the mean rise over the bands.
    pub values: Vec<f64>,
    /// Broadband onset strength per frame (>= 0): the median rise over the bands, at
    /// the same frames. The beats are placed on it (see the module's choices).
    pub broadband: Vec<f64>,
    /// The mean rise over the bands across two frames (23 ms) instead of one,
    /// at the same frames: the tempo is read from it (see the module's choices).
    pub tempo: Vec<f64>,
    /// The mean rise over the bands below [`LOW_HZ`] (kick drum, bass), at the same
    /// frames: it checks that the beats are not a sixteenth off the beat
    /// (`crate::syncopation`).
    pub low: Vec<f64>,
    /// Frames per second of `values`.
    pub fps: f64,
    /// Time (s) of frame 0 after the latency compensation.
    pub offset: f64,
    /// Samples per hop, window length in samples and the rate they are counted at.
    pub hop: usize,
    pub window: usize,
    pub rate: f64,
}

impl OnsetEnvelope {
    /// Time in seconds of (fractional) frame `f`, latency compensated.
    pub fn time(&self, f: f64) -> f64 {
        self.offset + f / self.fps
    }

    /// Compute the envelope of `audio`.
    pub fn of(audio: &Audio) -> Self {
        let (x, rate) = crate::decimate::decimate(&audio.samples, audio.rate as f64);
        let (hop, window) = framing(rate);
        let bank = bank(rate, window);
        let logmel = log_mel(&x, hop, window, &bank);
        let mut values = flux(&logmel, bank.len());
        let mut broadband = flux_median(&logmel, bank.len());
        let mut tempo = flux_over(&logmel, bank.len(), TEMPO_LAG);
        let mut low = flux_low(&logmel, bank.len(), low_bands(&bank, rate, window));
        // Frames whose window runs past the end see the sound cut off by the zero
        // padding: the cut spreads energy over every band, a rise that is no onset (a
        // steady tone got "beats" from it). Their flux is set to 0.
        for (t, (((v, b), m), l)) in values
            .iter_mut()
            .zip(&mut broadband)
            .zip(&mut tempo)
            .zip(&mut low)
            .enumerate()
        {
            if t * hop + window / 2 > x.len() {
                *v = 0.0;
                *b = 0.0;
                *m = 0.0;
                *l = 0.0;
            }
        }
        Self {
            values,
            broadband,
            tempo,
            low,
            fps: rate / hop as f64,
            offset: -FRONT_END_LATENCY_WINDOWS * window as f64 / rate,
            hop,
            window,
            rate,
        }
    }
}

/// Hop and window (samples) at `rate` (after the decimation).
pub(crate) fn framing(rate: f64) -> (usize, usize) {
    let hop = ((rate / TARGET_FPS).round() as usize).max(8);
    (hop, WINDOW_HOPS * hop)
}

/// The mel filterbank of the analysis at `rate` for a `window`-point FFT.
pub(crate) fn bank(rate: f64, window: usize) -> Vec<mel::Band> {
    mel::filterbank(rate, window, N_MELS)
}

/// Positive difference in time across `lag` frames of a frames x `nb` log-mel
/// spectrogram, each frame's rises (one per band) reduced to one value by `aggregate`
/// (the first `lag` frames have no predecessor: 0). The envelopes differ only in
/// `aggregate` and `lag`.
fn flux_by(
    logmel: &[f32],
    nb: usize,
    lag: usize,
    mut aggregate: impl FnMut(&mut [f32]) -> f64,
) -> Vec<f64> {
    let frames = logmel.len() / nb.max(1);
    let mut values = vec![0.0; frames];
    let mut rise = vec![0.0f32; nb];
    let lag = lag.max(1);
    for t in lag..frames {
        let s = t - lag;
        let (prev, cur) = (&logmel[s * nb..(s + 1) * nb], &logmel[t * nb..(t + 1) * nb]);
        for ((r, c), p) in rise.iter_mut().zip(cur).zip(prev) {
            *r = (c - p).max(0.0);
        }
        values[t] = aggregate(&mut rise);
    }
    values
}

/// The rises averaged over the bands: the onset envelope.
pub(crate) fn flux(logmel: &[f32], nb: usize) -> Vec<f64> {
    flux_over(logmel, nb, 1)
}

/// The rises across `lag` frames averaged over the bands.
pub(crate) fn flux_over(logmel: &[f32], nb: usize, lag: usize) -> Vec<f64> {
    flux_by(logmel, nb, lag, |rise| {
        rise.iter().sum::<f32>() as f64 / nb as f64
    })
}

/// The rises averaged over the lowest `nb_low` bands (at least one).
pub(crate) fn flux_low(logmel: &[f32], nb: usize, nb_low: usize) -> Vec<f64> {
    let k = nb_low.clamp(1, nb.max(1));
    flux_by(logmel, nb, 1, |rise| {
        rise[..k.min(rise.len())].iter().sum::<f32>() as f64 / k as f64
    })
}

/// How many of the (ascending) bands peak at or below [`LOW_HZ`], for a `window`-point
/// FFT at `rate`.
pub(crate) fn low_bands(bank: &[mel::Band], rate: f64, window: usize) -> usize {
    let hz_per_bin = rate / window as f64;
    bank.iter()
        .take_while(|b| {
            let peak = b
                .weights
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.total_cmp(y.1))
                .map_or(0, |(i, _)| i);
            (b.start + peak) as f64 * hz_per_bin <= LOW_HZ
        })
        .count()
}

/// The rises' median over the bands (the mean of the two middle values for an even
/// `nb`): the broadband envelope.
pub(crate) fn flux_median(logmel: &[f32], nb: usize) -> Vec<f64> {
    flux_by(logmel, nb, 1, |rise| {
        if rise.is_empty() {
            return 0.0;
        }
        let (below, upper, _) = rise.select_nth_unstable_by(nb / 2, |a, b| a.total_cmp(b));
        let upper = *upper;
        if nb % 2 == 1 {
            upper as f64
        } else {
            let lower = below.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
            0.5 * (lower as f64 + upper as f64)
        }
    })
}

/// Dot product in eight independent lanes (vectorisable; a plain iterator sum of f32 is
/// one serial chain of adds).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let ca = a.chunks_exact(8);
    let cb = b.chunks_exact(8);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f32 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f32>() + tail
}

/// `10 log10(e)` for a positive normal `e`, without a call into libm: the exponent from
/// the bits, the mantissa's logarithm from the atanh series `ln m = 2 atanh((m-1)/(m+1))`
/// on `m` in [0.71, 1.41] (five terms; truncation error below 1e-9). Branch-free, so the
/// loop over a frame's bands vectorises; it agrees with `f32::log10` to float rounding
/// (see the test), while the libm call per band was a tenth of the analysis.
#[inline]
fn power_db(e: f32) -> f32 {
    use std::f32::consts::{LN_10, LN_2, SQRT_2};
    let bits = e.to_bits();
    let mut ex = (bits >> 23) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > SQRT_2 {
        m *= 0.5;
        ex += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let ln_m = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 / 9.0))));
    (ex as f32 * LN_2 + ln_m) * (10.0 / LN_10)
}

/// Log-power mel spectrogram, frames x bands (row-major), clipped `TOP_DB` below its max.
/// The frames are independent: contiguous runs of them go to the cores
/// ([`crate::split`]), each with its own FFT buffers.
pub(crate) fn log_mel(x: &[f32], hop: usize, window: usize, bank: &[mel::Band]) -> Vec<f32> {
    log_mel_on(x, hop, window, bank, 0)
}

/// [`log_mel`] on `threads` threads (0: [`crate::split::threads_for`]'s choice).
fn log_mel_on(
    x: &[f32],
    hop: usize,
    window: usize,
    bank: &[mel::Band],
    threads: usize,
) -> Vec<f32> {
    let frames = x.len() / hop + 1;
    let mut planner = RealFftPlanner::<f32>::new();
    let fft = planner.plan_fft_forward(window);
    let hann: Vec<f32> = (0..window)
        .map(|i| (0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / window as f64).cos()) as f32)
        .collect();
    let nb = bank.len();
    let mut out = vec![0.0f32; frames * nb];
    // A frame costs about as much as 100 decimated samples: the same split threshold in
    // samples (`frames * hop`).
    let threads = match threads {
        0 => crate::split::threads_for(frames * hop / 2),
        n => n,
    };
    crate::split::for_pieces(&mut out, nb.max(1), threads, |first, rows| {
        let mut input = fft.make_input_vec();
        let mut spectrum = fft.make_output_vec();
        let mut scratch = fft.make_scratch_vec();
        let mut power = vec![0.0f32; window / 2 + 1];
        let half = window / 2;
        for (k, row) in rows.chunks_exact_mut(nb.max(1)).enumerate() {
            let t = first / nb.max(1) + k;
            // Frame t is centred at sample t * hop; zeros outside the signal.
            let start = (t * hop) as isize - half as isize;
            if start >= 0 && start as usize + window <= x.len() {
                let seg = &x[start as usize..start as usize + window];
                for ((v, s), h) in input.iter_mut().zip(seg).zip(&hann) {
                    *v = s * h;
                }
            } else {
                for (i, v) in input.iter_mut().enumerate() {
                    let s = start + i as isize;
                    *v = if s >= 0 && (s as usize) < x.len() {
                        x[s as usize] * hann[i]
                    } else {
                        0.0
                    };
                }
            }
            fft.process_with_scratch(&mut input, &mut spectrum, &mut scratch)
                .expect("buffer sizes come from the plan");
            for (p, c) in power.iter_mut().zip(&spectrum) {
                *p = c.norm_sqr();
            }
            for (r, b) in row.iter_mut().zip(bank) {
                *r = dot(&power[b.start..b.start + b.weights.len()], &b.weights).max(1e-10);
            }
            for r in row.iter_mut() {
                *r = power_db(*r);
            }
        }
    });
    let top = out.iter().fold(f32::NEG_INFINITY, |m, v| m.max(*v));
    let floor = top - TOP_DB;
    for v in &mut out {
        *v = v.max(floor);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four bands, two frames: rises of 6, 2, 0 (a fall) and 1 dB. The mean counts the
    /// positive rises over all bands, the median is that of the two middle ones.
    #[test]
    fn mean_and_median_flux_of_one_frame() {
        let logmel = [0.0f32, 5.0, 3.0, -2.0, 6.0, 7.0, 1.0, -1.0];
        assert_eq!(flux(&logmel, 4), vec![0.0, 9.0 / 4.0]);
        assert_eq!(flux_median(&logmel, 4), vec![0.0, 1.5]);
        // Three bands (0, 5, 3 then -2, 6, 7: rises 0, 1, 4): the middle one.
        assert_eq!(flux_median(&logmel[..6], 3), vec![0.0, 1.0]);
    }

    #[test]
    fn one_thread_and_several_give_the_same_bits() {
        // 3 s of a chirp with clicks at 44.1 kHz: decimated, then the spectrogram.
        let rate = 44100.0;
        let x: Vec<f32> = (0..132_301)
            .map(|i| {
                let t = i as f64 / rate;
                let click = if i % 11_025 < 40 { 0.8 } else { 0.0 };
                ((2.0 * std::f64::consts::PI * (200.0 + 300.0 * t) * t).sin() * 0.3 + click) as f32
            })
            .collect();
        let (one, r) = crate::decimate::decimate_on(&x, rate, 1);
        let (hop, window) = framing(r);
        let bank = bank(r, window);
        let mel_one = log_mel_on(&one, hop, window, &bank, 1);
        for threads in [2, 3, 5] {
            let (many, r2) = crate::decimate::decimate_on(&x, rate, threads);
            assert_eq!(r, r2);
            assert!(one
                .iter()
                .zip(&many)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert_eq!(one.len(), many.len());
            let mel = log_mel_on(&one, hop, window, &bank, threads);
            assert_eq!(mel_one.len(), mel.len());
            assert!(mel_one
                .iter()
                .zip(&mel)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    #[test]
    fn power_db_is_ten_log10() {
        let mut e = 1e-10f64;
        while e < 1e12 {
            let want = 10.0 * e.log10();
            let got = power_db(e as f32) as f64;
            // f32 carries ~7 digits: 1e-6 relative of the dB value, plus the input's
            // own rounding to f32 (4e-7 dB).
            assert!(
                (got - want).abs() < 2e-6 * want.abs().max(1.0),
                "{e}: {got} vs {want}"
            );
            e *= 1.013_7;
        }
    }

    #[test]
    fn a_steady_tone_has_no_onset_at_its_end() {
        let rate = 22050u32;
        let s: Vec<f32> = (0..rate * 6)
            .map(|i| (0.3 * (i as f64 * 0.05).sin()) as f32)
            .collect();
        let env = OnsetEnvelope::of(&Audio::from_mono(s, rate).unwrap());
        let n = env.values.len();
        let tail = env.values[n / 2..].iter().cloned().fold(0.0, f64::max);
        assert!(
            tail < 0.1,
            "the envelope rises to {tail} dB in the second half"
        );
    }

    #[test]
    fn a_click_train_gives_one_peak_per_click() {
        let rate = 22050u32;
        let mut s = vec![0.0f32; 5 * rate as usize];
        for k in 0..10 {
            let at = (0.25 + 0.5 * k as f64) * rate as f64;
            for i in 0..200 {
                s[at as usize + i] =
                    (0.9 * (-(i as f32) / 40.0).exp()) * if i % 2 == 0 { 1.0 } else { -1.0 };
            }
        }
        let env = OnsetEnvelope::of(&Audio::from_mono(s, rate).unwrap());
        let max = env.values.iter().cloned().fold(0.0, f64::max);
        let peaks = (1..env.values.len() - 1)
            .filter(|&t| {
                env.values[t] > 0.3 * max
                    && env.values[t] >= env.values[t - 1]
                    && env.values[t] > env.values[t + 1]
            })
            .count();
        assert_eq!(peaks, 10);
    }

    /// The low envelope's bands are the lowest ones up to [`LOW_HZ`]: a few at every
    /// analysis rate, never none and never most of them.
    #[test]
    fn the_low_bands_are_those_below_400_hz() {
        for rate in [8000.0, 16000.0, 22050.0, 24000.0, 32000.0] {
            let (_, window) = framing(rate);
            let bank = bank(rate, window);
            let k = low_bands(&bank, rate, window);
            eprintln!("{rate} Hz: {k} of {} bands", bank.len());
            assert!((3..=16).contains(&k), "{rate} Hz: {k} low bands");
            let top = &bank[k - 1];
            let hz = (top.start + top.weights.len() / 2) as f64 * rate / window as f64;
            assert!(hz < 2.0 * LOW_HZ, "{rate} Hz: band {k} near {hz} Hz");
        }
        let (_, window) = framing(22050.0);
        assert_eq!(low_bands(&bank(22050.0, window), 22050.0, window), 7);
    }
}
