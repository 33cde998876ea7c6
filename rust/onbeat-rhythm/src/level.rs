//! Which evidence chose the beat level, and how the other metrical levels scored.
//!
//! The level (beat, half or double tempo, a bar of three...) is the extractor's least
//! certain decision (README.md, "Rhythm of a dance"): on the salsa partner 60_10 the
//! double tempo scores 0.60 of the chosen one, on the waltz W_10 the 2/3 level 0.46. A user who
//! knows the music can tell at once which level is right, if the report says what the
//! alternatives were and why one won; the front ends then offer their override (the
//! CLI's `--tempo-range`, the add-on's Tempo Range). This module holds that report and
//! builds it from the tempo search's scored grid; it knows nothing of the front ends.

use serde::Serialize;

/// The metrical relations reported, as (name, tempo of the alternative over the chosen
/// tempo): half and double (the octave errors), a bar of three and its beat (waltz),
/// 3/2 and 2/3 (a two-beat foot cycle against a three-beat bar), and 4/3 and 3/4 (a
/// period of three eighths or sixteenths: the waltz's two-bar phrase of eight beats at
/// 4/3 of its beat, the syncopated 3+3+2 of pop, the level onbeat-music takes on 3 of
/// the 14 real songs it tracks at another level than librosa and essentia).
pub const RELATIONS: [(&str, f64); 8] = [
    ("double", 2.0),
    ("half", 0.5),
    ("triple", 3.0),
    ("third", 1.0 / 3.0),
    ("3/2", 1.5),
    ("2/3", 2.0 / 3.0),
    ("4/3", 4.0 / 3.0),
    ("3/4", 0.75),
];

/// A level is "at" a relation when its tempo is within this fraction of it (the 4 % the
/// evaluation uses for a right level).
pub const RELATION_TOLERANCE: f64 = 0.04;

/// The tempo range that takes an alternative spans this fraction either side of its tempo:
/// wider than [`RELATION_TOLERANCE`], so the level's support peak is inside it, and
/// narrower than half the gap to the nearest other relation (4/3 and 3/2, 3/4 and 2/3
/// are 12.5 % apart), so that no range holds two levels.
const TAKE_RANGE: f64 = 0.05;

/// Another metrical level than the chosen one, with its score.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LevelAlternative {
    /// Its relation to the chosen tempo: "double", "half", "triple", "third", "3/2",
    /// "2/3", "4/3" or "3/4" (see [`RELATIONS`]).
    pub relation: &'static str,
    /// Its tempo, BPM: the best-scoring candidate level (a peak of the metrical support)
    /// within 4 % of the relation, or the tempo nearest to the relation when no candidate
    /// is there.
    pub bpm: f64,
    /// Its score (support x steps x prior) over the chosen level's, in [0, 1].
    pub relative_score: f64,
    /// The tempo range (min, max BPM, for [`crate::RhythmParams::tempo_range`]) that
    /// takes this level instead: 5 % either side of `bpm`. The CLI's hint and the
    /// add-on's button both use it, so they take the same level.
    pub tempo_range: (f64, f64),
}

/// Which evidence chose the metrical level: the tempo the periodicities alone would
/// choose, with the steps added, and with the prior added (the result).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LevelEvidence {
    /// "periodicity" (the motion's repetitions alone), "steps" (the step interval moved
    /// the choice to another level), "prior" (a near tie broken by the tempo prior),
    /// prefixed by "tempo range, " when the user's range bounded the search. Sources
    /// that are not a motion say what gave their beats ("music (song.wav)", "given
    /// beats").
    pub decided_by: String,
    /// The tempo of the step interval (half a foot's median cycle), BPM, if the feet
    /// stepped.
    pub step_bpm: Option<f64>,
    /// The best tempo by metrical support alone, BPM.
    pub periodicity_bpm: f64,
    /// The best tempo by support and steps, BPM.
    pub with_steps_bpm: f64,
    /// The other metrical levels inside the search range, best first (empty for sources
    /// that are not a motion).
    pub alternatives: Vec<LevelAlternative>,
}

impl LevelEvidence {
    /// The evidence of beats that were given rather than found (music, a beats file):
    /// `decided_by` says what gave them, the tempi are `bpm`.
    pub fn given(decided_by: &str, bpm: f64) -> Self {
        LevelEvidence {
            decided_by: decided_by.to_string(),
            step_bpm: None,
            periodicity_bpm: bpm,
            with_steps_bpm: bpm,
            alternatives: Vec::new(),
        }
    }

    /// One sentence on why this level: what each kind of evidence said.
    pub fn describe(&self) -> String {
        let steps = self
            .step_bpm
            .map_or("the feet do not step".to_string(), |b| {
                format!("the feet step at {b:.0} BPM")
            });
        let why = match self.decided_by.trim_start_matches("tempo range, ") {
            "periodicity" => format!(
                "the motion repeats most at {:.0} BPM; {steps}",
                self.periodicity_bpm
            ),
            "steps" => format!(
                "{steps}, which moved the choice from the periodicity's {:.0} BPM to {:.0} BPM",
                self.periodicity_bpm, self.with_steps_bpm
            ),
            "prior" => format!(
                "a near tie with {:.0} BPM (periodicity and steps) broken by the tempo prior; \
                 {steps}",
                self.with_steps_bpm
            ),
            _ => return self.decided_by.clone(),
        };
        format!("{}: {why}", self.decided_by)
    }
}

/// The alternatives to the chosen `period` (frames) on the scored grid `(period, score,
/// candidate)`, ordered by period, where `candidate` marks the levels the search chose
/// among (the peaks of the metrical support, so that an alternative is one of them and
/// its tempo is where the motion repeats, not a point the prior's slope moved): for each
/// relation, the best-scoring candidate within [`RELATION_TOLERANCE`] of it (or, without
/// one there, the grid point nearest to it: the best point of the window would be the
/// flank of a neighbouring peak), relative to the chosen score; relations outside the
/// grid are left out. Best first. The period's unit is free (`fps` converts it to BPM):
/// onbeat-music passes its tempogram's grid in seconds with `fps` 1.
pub fn alternatives(
    grid: &[(f64, f64, bool)],
    period: f64,
    chosen_score: f64,
    fps: f64,
) -> Vec<LevelAlternative> {
    if chosen_score <= 0.0 || grid.is_empty() {
        return Vec::new();
    }
    let score = |i: usize| grid[i].1;
    let is_peak = |i: usize| grid[i].2;
    let mut out: Vec<LevelAlternative> = RELATIONS
        .iter()
        .filter_map(|&(name, ratio)| {
            let target = period / ratio;
            let near = |i: &usize| (grid[*i].0 / target - 1.0).abs() <= RELATION_TOLERANCE;
            let window: Vec<usize> = (0..grid.len()).filter(near).collect();
            let peak = window
                .iter()
                .copied()
                .filter(|&i| is_peak(i))
                .max_by(|&a, &b| score(a).total_cmp(&score(b)));
            let nearest = || {
                window.iter().copied().min_by(|&a, &b| {
                    (grid[a].0 - target)
                        .abs()
                        .total_cmp(&(grid[b].0 - target).abs())
                })
            };
            peak.or_else(nearest).map(|i| {
                let bpm = 60.0 * fps / grid[i].0;
                LevelAlternative {
                    relation: name,
                    bpm,
                    relative_score: (score(i) / chosen_score).clamp(0.0, 1.0),
                    tempo_range: ((1.0 - TAKE_RANGE) * bpm, (1.0 + TAKE_RANGE) * bpm),
                }
            })
        })
        .collect();
    out.sort_by(|a, b| b.relative_score.total_cmp(&a.relative_score));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid with candidate levels at 20 frames (90 BPM at 30 fps) and at 10 (its
    /// double): the double is reported with its share of the score, relations off the
    /// grid are not.
    #[test]
    fn alternatives_report_the_metrical_neighbours_inside_the_grid() {
        let grid: Vec<(f64, f64, bool)> = (0..=300)
            .map(|i| {
                let p = 8.0 + 0.1 * i as f64; // 8 to 38 frames
                let bump = |c: f64, h: f64| h * (-(p - c).powi(2) / 0.5).exp();
                (
                    p,
                    bump(20.0, 1.0) + bump(10.0, 0.25) + 0.01,
                    i == 120 || i == 20,
                )
            })
            .collect();
        let alts = alternatives(&grid, 20.0, 1.01, 30.0);
        let double = alts
            .iter()
            .find(|a| a.relation == "double")
            .expect("double");
        assert!((double.bpm - 180.0).abs() < 1.0, "{double:?}");
        assert!(
            (double.relative_score - 0.26 / 1.01).abs() < 0.01,
            "{double:?}"
        );
        // Its tempo range holds it and no other level: not the chosen 90 BPM, not the
        // 3/2 level at 135.
        let (lo, hi) = double.tempo_range;
        assert!(lo < double.bpm && double.bpm < hi, "{double:?}");
        assert!(lo > 135.0 && hi < 270.0, "{double:?}");
        assert!(alts
            .iter()
            .all(|a| a.relation != "half" && a.relation != "third"));
        for relation in ["2/3", "4/3", "3/4"] {
            assert!(alts.iter().any(|a| a.relation == relation), "{alts:?}");
        }
        assert!(alts
            .windows(2)
            .all(|w| w[0].relative_score >= w[1].relative_score));
        // No range holds the chosen tempo or another alternative's.
        for a in &alts {
            let (lo, hi) = a.tempo_range;
            assert!(!(lo..=hi).contains(&90.0), "{a:?}");
            for b in alts.iter().filter(|b| b.relation != a.relation) {
                assert!(!(lo..=hi).contains(&b.bpm), "{a:?} holds {b:?}");
            }
        }
        assert!(alternatives(&grid, 20.0, 0.0, 30.0).is_empty());
    }

    /// The alternative is the candidate level, not the best-scoring point near the
    /// relation: a point that scores more but is no candidate (the flank the prior's slope
    /// raised) is passed over.
    #[test]
    fn an_alternative_is_a_candidate_level() {
        let grid: Vec<(f64, f64, bool)> = (0..=300)
            .map(|i| {
                let p = 8.0 + 0.1 * i as f64;
                // The score peaks at 10.3 frames (a slope moved it), the support's
                // peak, the candidate, is at 10.0 (180 BPM).
                let score = 0.3 * (-(p - 10.3).powi(2) / 0.5).exp();
                (p, if i == 120 { 1.0 } else { score }, i == 120 || i == 20)
            })
            .collect();
        let alts = alternatives(&grid, 20.0, 1.0, 30.0);
        let double = alts
            .iter()
            .find(|a| a.relation == "double")
            .expect("double");
        assert!((double.bpm - 180.0).abs() < 0.5, "{double:?}");
    }

    #[test]
    fn describe_names_the_deciding_evidence() {
        let e = LevelEvidence {
            decided_by: "steps".into(),
            step_bpm: Some(150.0),
            periodicity_bpm: 45.0,
            with_steps_bpm: 90.0,
            alternatives: Vec::new(),
        };
        let d = e.describe();
        assert!(d.starts_with("steps: the feet step at 150 BPM"), "{d}");
        assert!(d.contains("45 BPM to 90 BPM"), "{d}");
        assert_eq!(
            LevelEvidence::given("music (song.wav)", 120.0).describe(),
            "music (song.wav)"
        );
    }
}
