//! Beats a sixteenth off the beat: the check of the tracked beats against the low band.
//!
//! Music that anticipates its beats can rise more in most bands a quarter beat before
//! each beat than on it: a samba's shaker accent, tamborim, chords and bass pickup meet
//! on the "a" before the beat, while the surdo strikes the beat itself, low and in a few
//! bands. The DP places the beats on the broadband envelope (the median rise over the
//! bands, `crate::onset`), so it follows the "a". The low band (the rise below
//! [`crate::onset::LOW_HZ`]: kick drum, bass, surdo) marks the beat in such music. When
//! its onsets a quarter beat early (or late) of the tracked beats, summed over the
//! beats, are more than [`MARGIN`] times those at the beats, every beat moves by that
//! quarter beat.
//!
//! Only a quarter beat: half a beat away is the off-beat, where a bass line often plays.
//! Placing the beats on the broadband envelope plus the low band's rises mended the
//! samba and lost two real songs to their off-beat; this check moves no real song.
//!
//! Measured (`onbeat beats` on the 79 real recordings of `scripts/music-measure-real`,
//! their first 60 s and whole, and the 26 clips of `examples/music_eval`): the ratio of
//! the better quarter-beat shift to the beats is 3.48 on the samba (2.85-4.14 with the
//! bands below 250-650 Hz instead of 400), at most 0.92 on every other clip of 60 s or
//! less, and 1.58 on one whole song (bossattack, whose beats the move took from F 0.66
//! to 0.00 against the references with a margin of 1.5), at most 1.00 on the other 78.
//! With the margin at 2 the samba's F goes from 0.000 to 0.980 and no other clip's
//! beats move.

/// How much stronger the low band's onsets must be a quarter beat away than at the
/// beats for the beats to move there.
pub const MARGIN: f64 = 2.0;

/// `frames` (beat frames of the envelopes, ascending) moved by a quarter of the local
/// period (`periods`, frames, per envelope frame) when the low envelope `low` says the
/// beats sit a sixteenth off (module doc); otherwise unchanged.
pub(crate) fn on_the_low_band(frames: Vec<usize>, low: &[f64], periods: &[f64]) -> Vec<usize> {
    let n = low.len().min(periods.len());
    if frames.len() < 2 || n == 0 || frames.iter().any(|&f| f >= n) {
        return frames;
    }
    // The frame of the low band's largest rise within a frame of `g` (the beat frame is
    // the broadband peak's, the low band may peak a frame apart), `g` itself on a tie;
    // `None` when no such frame is inside the envelope.
    let peak_near = |g: i64| -> Option<usize> {
        [g, g - 1, g + 1]
            .into_iter()
            .filter(|&h| h >= 0 && (h as usize) < n)
            .map(|h| h as usize)
            .reduce(|best, h| if low[h] > low[best] { h } else { best })
    };
    let near = |g: i64| peak_near(g).map_or(0.0, |h| low[h]);
    let quarter = |f: usize| (periods[f] / 4.0).round() as i64;
    let sum = |sign: i64| -> f64 {
        frames
            .iter()
            .map(|&f| near(f as i64 + sign * quarter(f)))
            .sum()
    };
    let at_beats = sum(0);
    let (early, late) = (sum(-1), sum(1));
    let (sign, shifted) = if late >= early {
        (1, late)
    } else {
        (-1, early)
    };
    if shifted <= MARGIN * at_beats {
        return frames;
    }
    // Each beat onto the low band's largest rise within a frame of the quarter beat.
    let onto = |f: usize| -> usize {
        let g = f as i64 + sign * quarter(f);
        peak_near(g).unwrap_or(g.clamp(0, n as i64 - 1) as usize)
    };
    let mut moved: Vec<usize> = frames.iter().map(|&f| onto(f)).collect();
    moved.dedup();
    moved
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Beats every 40 frames from frame 20, the low band's pulses at `offset` frames from
    /// each beat (height 1), and a faint pulse (0.2) on each beat.
    fn case(offset: i64) -> (Vec<usize>, Vec<f64>, Vec<f64>) {
        let n = 1000;
        let frames: Vec<usize> = (0..24).map(|k| 20 + 40 * k).collect();
        let mut low = vec![0.0; n];
        for &f in &frames {
            low[f] = 0.2;
            let g = f as i64 + offset;
            if g >= 0 && (g as usize) < n {
                low[g as usize] = 1.0;
            }
        }
        (frames, low, vec![40.0; n])
    }

    #[test]
    fn beats_a_sixteenth_before_the_low_band_move_onto_it() {
        let (frames, low, periods) = case(10);
        let moved = on_the_low_band(frames.clone(), &low, &periods);
        assert_eq!(moved, frames.iter().map(|f| f + 10).collect::<Vec<_>>());
        let (frames, low, periods) = case(-10);
        let moved = on_the_low_band(frames.clone(), &low, &periods);
        assert_eq!(moved, frames.iter().map(|f| f - 10).collect::<Vec<_>>());
    }

    #[test]
    fn beats_on_the_low_band_or_half_a_beat_off_it_stay() {
        for offset in [0, 1, 20, -20] {
            let (frames, low, periods) = case(offset);
            assert_eq!(on_the_low_band(frames.clone(), &low, &periods), frames);
        }
    }

    #[test]
    fn a_quarter_beat_pulse_under_the_margin_leaves_the_beats() {
        let (frames, mut low, periods) = case(10);
        for &f in &frames {
            low[f] = 0.55; // the quarter beat's pulses 1.8 times these: under the margin
        }
        assert_eq!(on_the_low_band(frames.clone(), &low, &periods), frames);
    }

    #[test]
    fn silence_in_the_low_band_changes_nothing() {
        let (frames, _, periods) = case(10);
        let low = vec![0.0; periods.len()];
        assert_eq!(on_the_low_band(frames.clone(), &low, &periods), frames);
    }
}
