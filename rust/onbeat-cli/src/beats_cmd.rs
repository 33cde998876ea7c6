//! `onbeat beats SOURCE`: the beats of a motion, a dance with its music, a song, a beats
//! file or a BPM grid, and which evidence chose their level.

use std::path::PathBuf;

use clap::Args;
use onbeat::report::{rhythm_json, timings_json};
use onbeat::{
    analyse_source, Error, LevelEvidence, SourceBeats, SourceKind, SourceRhythm, Timings,
    TransferOptions,
};

use crate::common::{
    analysis, beat_edit, load_source, print_json, rhythm_opts, Analysis, FileArgs, Loaded,
    RhythmArgs,
};

#[derive(Args)]
pub(crate) struct BeatsArgs {
    /// Source: a motion (.bvh, .amc), music (.wav .flac .ogg) or a beats file (.txt
    /// .beats .csv); omit it with --bpm.
    #[arg(required_unless_present = "bpm", conflicts_with = "bpm")]
    source: Option<PathBuf>,
    /// Length of a --bpm grid, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, requires = "bpm")]
    seconds: f64,
    #[command(flatten)]
    file: FileArgs,
    #[command(flatten)]
    analysis: Analysis,
    #[command(flatten)]
    rhythm: RhythmArgs,
    /// Print one JSON object to stdout.
    #[arg(long)]
    json: bool,
}

pub(crate) fn beats(a: BeatsArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    b = rhythm_opts(b, &a.rhythm)?;
    let options = b.check()?;
    let edit = beat_edit(&a.rhythm)?;
    let mut timings = Timings::default();
    let loading = a.file.loading(&a.analysis);
    let (loaded, name) = load_source(
        &mut timings,
        "load",
        a.source.as_deref(),
        &a.rhythm,
        &loading,
        &options,
    )?;
    // A grid printed on its own spans --seconds.
    let loaded = match loaded {
        Loaded::Grid(g) => Loaded::Beats(SourceBeats::from_grid(&g, a.seconds)?),
        other => other,
    };
    let SourceRhythm {
        rhythm,
        kind,
        beat_times,
        downbeat_times,
        music_check,
        ..
    } = timings.time("rhythm", || {
        analyse_source(loaded.source(), &edit, &options, &name, 0.0)
    })?;
    if a.json {
        let mut v = rhythm_json(&rhythm);
        v["file"] = name.into();
        v["kind"] = kind.name().into();
        v["beat_times"] = beat_times.into();
        v["downbeat_times"] = downbeat_times.into();
        v["music_check"] = serde_json::to_value(&music_check).unwrap_or_default();
        v["seconds"] = timings_json(&timings);
        print_json(&v)
    } else {
        println!(
            "{name} ({}): {} frames at {} fps",
            kind.name(),
            rhythm.frames,
            rhythm.fps
        );
        println!("candidates: {}", rhythm.candidates.len());
        println!("beats ({}): {:?}", rhythm.beats.len(), rhythm.beats);
        println!(
            "period {:.2} frames ({:.1} BPM), AFPR {:.2} frames",
            rhythm.period, rhythm.tempo_bpm, rhythm.afpr
        );
        if music_check.is_none() && matches!(kind, SourceKind::Motion | SourceKind::Music) {
            for line in level_lines(&rhythm.level_evidence) {
                println!("{line}");
            }
        }
        if let Some(check) = &music_check {
            println!("beats decided by {}", rhythm.level_evidence.decided_by);
            // The music's other levels, and the range that takes the best of them.
            for line in level_lines(&rhythm.level_evidence).into_iter().skip(1) {
                println!("{line}");
            }
            println!("{}", check.summary());
            let ms: Vec<String> = check
                .offsets
                .iter()
                .map(|o| format!("{:+.0}", 1000.0 * o))
                .collect();
            println!(
                "the motion's beats from the nearest music beat, ms: [{}]",
                ms.join(", ")
            );
        }
        Ok(())
    }
}

/// The beat level's evidence for a terminal: why this level, the other metrical levels
/// with their share of the score, and the flag that takes the best of them.
fn level_lines(e: &LevelEvidence) -> Vec<String> {
    let mut lines = vec![format!("level: {}", e.describe())];
    if let Some(best) = e.alternatives.first() {
        let others: Vec<String> = e
            .alternatives
            .iter()
            .map(|a| format!("{} {:.0} BPM ({:.2})", a.relation, a.bpm, a.relative_score))
            .collect();
        lines.push(format!(
            "other levels (score over the chosen one's): {}",
            others.join(", ")
        ));
        lines.push(format!(
            "to take the {} instead: --tempo-range {:.0}:{:.0}",
            best.relation, best.tempo_range.0, best.tempo_range.1
        ));
    }
    lines
}
