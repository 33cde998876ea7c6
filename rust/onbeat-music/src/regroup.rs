//! Which grouping of a song's pulses is its beat: the tempogram's best level, or a level
//! 3/2 or 4/3 away from it whose beat divides in two.
//!
//! Why: the autocorrelation sees the lattice of a song's pulses, and one lattice can be
//! grouped in twos or in threes. Eighth notes in beats of two at 140 BPM are also eighth
//! notes in "beats" of three at 93 BPM, and a tresillo (3 + 3 + 2 eighths) makes the
//! second reading score as high. Sixteenths in beats of four at 92 BPM are also beats of
//! three sixteenths at 123. On such near ties the log-normal prior decided, and the
//! regrouped level won on 6 of 27 agreed songs of a second set of soundtracks
//! (`scripts/music-measure-heldout b`), though on none of the 41 the rules had been
//! chosen on. Most music divides its beat in two, so between the best level and its
//! regroupings the one whose half beat is also in the autocorrelation wins a near tie:
//! each is scored `ln(1 + 1e6 (acf(T) + w acf(T / 2))) + ln prior` with `w` =
//! [`HALF_BEAT_WEIGHT`]. With the rule, set b's first minutes score F 0.807 -> 0.873 on
//! its agreed clips (whole songs 0.949 -> 0.967); the first set and a third, held-out
//! set are unchanged on theirs (0.954; 0.908), and so are the clips with exact beats.
//!
//! A beat in three (a shuffle, a 6/8) has no half beat in its lattice, so its reading
//! in twos gets the bonus instead; the weight is small enough that the prior still keeps
//! such songs (Jungle and Sheep of the first set) at their level. Double and half tempo
//! are not regroupings (every pulse of one level is a pulse of the other), and they are
//! left to the autocorrelation and the prior as before: a half-beat bonus there would
//! pull a song without eighth notes to half tempo (the Viennese waltz render, at 180
//! BPM, went to 90).

use onbeat_rhythm::level::RELATION_TOLERANCE;

/// Tempo ratios (over the best level's) of the levels that regroup its pulses: in
/// threes instead of twos (2/3, 3/2) and in threes instead of fours (3/4, 4/3).
pub const REGROUPINGS: [f64; 4] = [2.0 / 3.0, 1.5, 0.75, 4.0 / 3.0];

/// Weight of the half beat's autocorrelation in the choice between regroupings: a
/// tie-breaker (the bonus is about `w acf(T / 2) / acf(T)` in the log score, at most a
/// few per cent). Every weight from 0.02 to 0.07 makes the same choices on the three
/// sets of real recordings and the 26 clips with exact beats (levels right on the agreed
/// clips of set b 21 -> 24 of 27, nothing else moved); at 0.1 the shuffle Sheep goes to
/// its reading in twos, at 0.25 the shuffle Jungle too.
pub const HALF_BEAT_WEIGHT: f64 = 0.05;

/// The grid index of the beat level among `best` and its regroupings.
///
/// `bpm` is the tempo grid, `peak` marks its local maxima (a regrouping is the best
/// peak within [`RELATION_TOLERANCE`] of its ratio, as the report's alternatives are) and
/// `score` ranks them by the base score. `with_half_beat(i)` is grid point `i`'s score
/// with the half beat added.
pub fn choose(
    best: usize,
    bpm: &[f64],
    score: &[f64],
    peak: &[bool],
    with_half_beat: impl Fn(usize) -> f64,
) -> usize {
    let regrouped = REGROUPINGS.iter().filter_map(|&ratio| {
        let target = bpm[best] * ratio;
        (0..bpm.len())
            .filter(|&i| peak[i] && (bpm[i] / target - 1.0).abs() <= RELATION_TOLERANCE)
            .max_by(|&a, &b| score[a].total_cmp(&score[b]))
    });
    let mut chosen = best;
    let mut chosen_score = with_half_beat(best);
    for i in regrouped {
        let s = with_half_beat(i);
        if s > chosen_score {
            chosen = i;
            chosen_score = s;
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tempo chosen on a grid of four peaks, 90 (best), 120 (4/3), 135 (3/2) and
    /// 180 (double), when the half beat adds `bonus` to each grid point's score.
    fn chosen_with(bonus: [f64; 5]) -> f64 {
        let bpm = [90.0, 100.0, 120.0, 135.0, 180.0];
        let score = [1.0, 0.0, 0.8, 0.95, 0.99];
        let peak = [true, false, true, true, true];
        bpm[choose(0, &bpm, &score, &peak, |i| score[i] + bonus[i])]
    }

    #[test]
    fn a_regrouping_whose_half_beat_lifts_it_over_the_best_is_chosen() {
        assert_eq!(chosen_with([0.0, 0.0, 0.0, 0.1, 0.0]), 135.0);
    }

    #[test]
    fn the_best_level_stays_when_no_regrouping_overtakes_it() {
        assert_eq!(chosen_with([0.0, 0.0, 0.1, 0.04, 0.0]), 90.0);
    }

    /// Double tempo is not a regrouping: however high its half beat, it is not taken.
    #[test]
    fn double_and_half_tempo_are_not_regroupings() {
        assert_eq!(chosen_with([0.0, 0.0, 0.0, 0.0, 5.0]), 90.0);
    }

    /// Only peaks count: a grid point at exactly 3/2 on a peak's flank is not a level.
    #[test]
    fn a_regrouping_must_be_a_peak_of_the_score() {
        let bpm = vec![90.0, 134.0, 135.0, 136.0];
        let score = vec![1.0, 0.5, 0.6, 0.7];
        let peak = vec![true, false, false, true];
        let chosen = choose(0, &bpm, &score, &peak, |i| {
            score[i] + [0.0, 0.0, 9.0, 0.4][i]
        });
        assert_eq!(bpm[chosen], 136.0);
    }
}
