//! The synthesized development set: every style the issue names, with its truth.

use super::synth::{beats_from_tempo, render, Style};

pub struct Clip {
    pub name: &'static str,
    pub samples: Vec<f32>,
    pub rate: u32,
    pub beats: Vec<f64>,
    pub meter: usize,
}

fn style(meter: usize) -> Style {
    Style {
        meter,
        drums: true,
        swing: 0.5,
        noise: 0.0,
        intro: 0.0,
    }
}

fn clip(
    name: &'static str,
    st: Style,
    start: f64,
    len: f64,
    bpm: impl Fn(f64) -> f64,
    seed: u64,
) -> Clip {
    let rate = 22050;
    let beats = beats_from_tempo(start, len - 0.5, bpm);
    let samples = render(&beats, &st, rate, len, seed);
    Clip {
        name,
        samples,
        rate,
        meter: st.meter,
        beats,
    }
}

/// All synthesized clips (30 s each unless stated).
pub fn all() -> Vec<Clip> {
    vec![
        clip("drums-120", style(4), 0.3, 30.0, |_| 120.0, 1),
        clip("pop-100", style(4), 0.5, 30.0, |_| 100.0, 2),
        clip(
            "drift-100-125",
            style(4),
            0.4,
            40.0,
            |t| 100.0 + 25.0 * t / 40.0,
            3,
        ),
        clip(
            "swing-96",
            Style {
                swing: 2.0 / 3.0,
                ..style(4)
            },
            0.2,
            30.0,
            |_| 96.0,
            4,
        ),
        clip("three-four-90", style(3), 0.3, 30.0, |_| 90.0, 5),
        clip(
            "noise-110",
            Style {
                noise: 0.2,
                ..style(4)
            },
            0.6,
            30.0,
            |_| 110.0,
            6,
        ),
        clip(
            "intro-115",
            Style {
                intro: 5.0,
                ..style(4)
            },
            5.0,
            32.0,
            |_| 115.0,
            7,
        ),
        clip(
            "waltz-synth-84",
            Style {
                drums: false,
                ..style(3)
            },
            0.5,
            30.0,
            |_| 84.0,
            8,
        ),
    ]
}
