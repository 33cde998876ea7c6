//! Beats on the dance-music styles (`common::genres`: ballroom dances, disco, reggae,
//! hip-hop, drum and bass, rendered by fluidsynth; skipped with a message where it is
//! missing). A style at 84-135 BPM, where its half and its double are both far from the
//! tempo prior's centre, must be tracked at its beat; a faster or slower one at its beat
//! or at its half or double (the tempogram's level is the tracker's least certain
//! decision there, and librosa takes the same levels: `scripts/music-measure`). At the
//! level taken the beats must be the music's: F >= 0.9 against the truth at that level,
//! the samba's anticipations included.

mod common;

use onbeat_music::MusicParams;
use onbeat_rhythm::evaluate;

/// The truth's beats at `level` times the tempo: the beats with their midpoints (2),
/// as they are (1), or every other one from `phase` (0.5).
fn at_level(truth: &[f64], level: f64, phase: usize) -> Vec<f64> {
    if level > 1.5 {
        let mut out: Vec<f64> = truth
            .windows(2)
            .flat_map(|w| [w[0], 0.5 * (w[0] + w[1])])
            .collect();
        out.extend(truth.last());
        out
    } else if level < 0.75 {
        truth.iter().skip(phase).step_by(2).copied().collect()
    } else {
        truth.to_vec()
    }
}

#[test]
fn dance_styles_are_tracked_at_their_beat_or_one_level_off() {
    let Some(dir) = common::renders::scratch_or_skip("dance styles", "styles") else {
        return;
    };
    let params = MusicParams::new().check().unwrap();
    for p in common::genres::all() {
        let wav = common::renders::render(&p, &dir, 44100).expect("fluidsynth render");
        let r = params.analyze_file(&wav).unwrap();
        let ratio = r.tempo_bpm / p.bpm;
        let allowed: &[f64] = if (84.0..=135.0).contains(&p.bpm) {
            &[1.0]
        } else {
            &[0.5, 1.0, 2.0]
        };
        let level = allowed
            .iter()
            .copied()
            .find(|l| (ratio / l - 1.0).abs() < 0.04)
            .unwrap_or_else(|| {
                panic!(
                    "{}: {:.1} BPM is not {allowed:?} x its {} BPM",
                    p.name, r.tempo_bpm, p.bpm
                )
            });
        let f = (0..2)
            .map(|phase| evaluate::score(&r.beat_times, &at_level(&p.beats, level, phase)).f)
            .fold(0.0, f64::max);
        eprintln!(
            "{}: {:.1} BPM ({level} x {}), F {f:.3} at that level",
            p.name, r.tempo_bpm, p.bpm
        );
        // The samba's broadband rises are a sixteenth early, on the "a" where its
        // shaker's accent, tamborim, chords and bass pickup meet (librosa's beats are
        // there); the check against the low band moves them onto the surdo's beat
        // (`src/syncopation.rs`).
        assert!(f >= 0.9, "{}: F {f:.3} at {level} x the tempo", p.name);
    }
}
