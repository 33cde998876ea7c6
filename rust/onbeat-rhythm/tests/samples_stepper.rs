//! The level on the stepping dancer of onbeat-samples: figures with holds (salsa's
//! quick-quick-slow, rumba's slow on 1) and a bar of three, at slow, middle and fast
//! tempi, land at the beat the feet land on, not at a division of the figure.

use onbeat_rhythm::RhythmParams;
use onbeat_samples::{stepper, StepperParams};

#[test]
fn stepped_figures_keep_their_beat_level() {
    for (i, figure) in ["xxx", "xxx.xxx.", ".xxx"].into_iter().enumerate() {
        for (k, bpm) in [80.0, 120.0, 170.0].into_iter().enumerate() {
            let params = StepperParams::new()
                .bpm(bpm)
                .figure(figure)
                .noise(0.003)
                .seed((3 * i + k) as u64 + 1)
                .check()
                .expect("stepper params");
            let r = RhythmParams::new()
                .extract(&stepper(&params).positions())
                .expect("extract");
            let found = 60.0 * r.fps / r.afpr;
            assert!(
                (found / bpm - 1.0).abs() <= 0.04,
                "{figure} at {bpm} BPM: {found:.1} BPM ({})",
                r.level_evidence.describe()
            );
        }
    }
}
