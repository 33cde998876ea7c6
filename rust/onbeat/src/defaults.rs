//! The defaults every front end shows (the CLI's help, the binding's `defaults()`, the
//! add-on's settings), read from the stages' own constants and [`TransferOptions`]'s
//! default, so that a default is written once, in the crate that owns it.

use std::collections::BTreeMap;

use onbeat_features::{FeatureParams, Preset};
use onbeat_rhythm::params::{DEFAULT_MAX_BPM, DEFAULT_MIN_BPM, DEFAULT_WINDOW_SECONDS};
use serde::Serialize;

use crate::options::{TransferOptions, DEFAULT_PRESET};

/// Default options, by the names the CLI and the binding use.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Defaults {
    pub method: String,
    pub interpolation: String,
    pub preset: String,
    /// Weights `[effort, span, density]` of each preset, by preset name.
    pub preset_weights: BTreeMap<String, [f64; 3]>,
    /// The analysis rate R.
    pub fps: f64,
    /// The ST-PCA window when none is given, in seconds.
    pub window_seconds: f64,
    /// That window in frames at the default analysis rate.
    pub window: usize,
    /// The tempo searched when no range is given, BPM.
    pub tempo_range: (f64, f64),
    pub length: String,
    pub match_cost: String,
    /// How a short target goes on (`loop` or `dynamics`).
    pub continue_with: String,
    pub min_speed: f64,
    pub max_speed: f64,
    pub extend_beats: bool,
    pub seed: u64,
}

/// The defaults of [`TransferOptions::default`] and of the stages.
pub fn defaults() -> Defaults {
    let o = TransferOptions::default();
    let preset = DEFAULT_PRESET;
    Defaults {
        method: o.method().name().to_string(),
        interpolation: o.interpolation().name().to_string(),
        preset: preset.name().to_string(),
        preset_weights: Preset::ALL
            .iter()
            .map(|p| (p.name().to_string(), FeatureParams::preset(*p).weights_of()))
            .collect(),
        fps: o.fps(),
        window_seconds: DEFAULT_WINDOW_SECONDS,
        window: (DEFAULT_WINDOW_SECONDS * o.fps()).round() as usize,
        tempo_range: (DEFAULT_MIN_BPM, DEFAULT_MAX_BPM),
        length: o.length().to_string(),
        match_cost: o.match_cost().name().to_string(),
        continue_with: o.continue_with().name().to_string(),
        min_speed: o.min_speed(),
        max_speed: o.max_speed(),
        extend_beats: o.extend_beats(),
        seed: o.seed(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_options_defaults() {
        let d = defaults();
        let o = TransferOptions::default();
        assert_eq!(d.fps, o.fps());
        assert_eq!(d.window, 60);
        assert_eq!(d.preset_weights["dance"], [0.6, 0.2, 0.2]);
        assert_eq!(d.preset_weights[&d.preset], o.features().weights());
        assert_eq!((d.min_speed, d.max_speed), (o.min_speed(), o.max_speed()));
        assert_eq!(d.length, "source");
        assert_eq!(d.match_cost, "pace");
        assert_eq!(d.continue_with, "loop");
        // Every name is one the parsers accept.
        assert!(d.method.parse::<crate::Method>().is_ok());
        assert!(d.preset.parse::<Preset>().is_ok());
        assert!(d.length.parse::<crate::Length>().is_ok());
    }
}
