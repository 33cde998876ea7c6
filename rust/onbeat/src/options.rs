//! Options of the pipeline, checked once ([`TransferParams::check`]) so every stage can
//! trust them.

use std::str::FromStr;

use onbeat_features::{FeatureParams, Preset, ValidFeatureParams};
use onbeat_retime::Interpolation;
use onbeat_rhythm::{RhythmError, RhythmParams, ValidRhythmParams};

use crate::error::{Error, Result};

/// How the target is re-timed. A new method is a variant here and its arm in
/// [`crate::retime`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Monotone time map through the matched pairs, then slerp/lerp resampling.
    #[default]
    Warp,
    /// A GPDM of the target, segments re-sampled in its latent space
    /// ([`onbeat_retime::gpdm`]).
    Gpdm,
}

/// Gives a unit-only enum of user choices its names, once: `ALL` and `NAMES` (the same
/// order, the default first), `name`, `Display`, and a `FromStr` (trimmed, any case) whose
/// error names the CLI option and lists what is accepted.
macro_rules! named_choices {
    ($ty:ident, $option:literal, $what:literal, [$($variant:ident => $name:literal),+ $(,)?]) => {
        impl $ty {
            /// Every choice, in the order of `NAMES`.
            pub const ALL: [$ty; [$($name),+].len()] = [$($ty::$variant),+];
            /// Every name (the default first): what `name` gives and `FromStr` accepts;
            /// the CLI's choices, the binding's and the add-on's.
            pub const NAMES: [&'static str; [$($name),+].len()] = [$($name),+];

            /// The name on the command line, in reports and in Python.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = Error;
            fn from_str(s: &str) -> Result<Self> {
                let wanted = s.trim().to_ascii_lowercase();
                $ty::ALL
                    .into_iter()
                    .find(|c| c.name() == wanted)
                    .ok_or_else(|| {
                        Error::option(
                            $option,
                            format!(
                                "unknown {} '{}': accepted: {}",
                                $what,
                                s.trim(),
                                $ty::NAMES.join(", ")
                            ),
                        )
                    })
            }
        }
    };
}

named_choices!(Method, "method", "method", [Warp => "warp", Gpdm => "gpdm"]);

/// How long the output is (issue 12).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Length {
    /// As long as the source (the music, the dance): a short target is continued,
    /// looped when it is cyclic, its last pose held when not (the default).
    #[default]
    Source,
    /// Until the target ends (the paper's output: it may stop before the music does).
    Target,
    /// This many seconds (the target continued as for `Source` when needed).
    Seconds(f64),
}

impl Length {
    /// The named lengths (the default first); a number of seconds is the third form.
    pub const NAMES: [&'static str; 2] = ["source", "target"];
}

impl std::fmt::Display for Length {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Length::Source => f.write_str(Self::NAMES[0]),
            Length::Target => f.write_str(Self::NAMES[1]),
            Length::Seconds(s) => write!(f, "{s}"),
        }
    }
}

impl FromStr for Length {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "source" => Ok(Length::Source),
            "target" => Ok(Length::Target),
            other => other.parse::<f64>().map(Length::Seconds).map_err(|_| {
                Error::option(
                    "length",
                    format!("'{s}': expected source, target or a number of seconds"),
                )
            }),
        }
    }
}

/// Which cost the matching minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MatchCost {
    /// The playback speed each choice implies and its change between segments, bounded
    /// by the speed range (onbeat-matching's `match_points_paced`; the default).
    #[default]
    Pace,
    /// The paper's `(u - v)^2` (onbeat-matching's `match_points`).
    Distance,
}

named_choices!(MatchCost, "match-cost", "matching cost", [Pace => "pace", Distance => "distance"]);

/// How a target shorter than the output is continued past its end (issue 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContinueWith {
    /// A cyclic target looped at a pose- and velocity-matched loop point, a non-cyclic
    /// one's last pose held (onbeat-retime's `continue_motion`; the default: on the
    /// development pairs of `examples/pace_sweep.rs` the dynamics' nearest-pose error p95
    /// is 4-5 x the loop's, see onbeat-retime's `gpdm_continue`).
    #[default]
    Loop,
    /// The target's GPDM's mean dynamics run on from its last latent point and decoded
    /// by mean prediction (onbeat-retime's `continue_dynamics`): no repeated clip; it
    /// keeps moving, but drifts off the target's poses and slides its feet more.
    Dynamics,
}

named_choices!(ContinueWith, "continue-with", "continuation", [Loop => "loop", Dynamics => "dynamics"]);

/// The feature preset when neither a preset nor weights are given.
pub const DEFAULT_PRESET: Preset = Preset::Walk;

/// Default slowest playback speed of the paced matching (issue 12: 0.67).
pub const DEFAULT_MIN_SPEED: f64 = 0.67;
/// Default fastest playback speed of the paced matching (issue 12: 1.5).
pub const DEFAULT_MAX_SPEED: f64 = 1.5;

/// Parses one of the names a type owns (`Method`, `Interpolation`, `Preset`, `Axis`: each
/// has `FromStr` and `NAMES`), its error naming the option.
pub fn parse_named<T>(option: &'static str, s: &str) -> Result<T>
where
    T: FromStr,
    T::Err: std::fmt::Display,
{
    s.parse::<T>()
        .map_err(|e| Error::option(option, e.to_string()))
}

/// Parses `a1,a2,a3`.
pub fn parse_weights(s: &str) -> Result<[f64; 3]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(Error::option(
            "weights",
            format!("'{s}': expected three numbers a1,a2,a3"),
        ));
    }
    let mut w = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        w[k] = p
            .parse::<f64>()
            .map_err(|_| Error::option("weights", format!("'{s}': '{p}' is not a number")))?;
    }
    Ok(w)
}

/// Parses a tempo range `MIN:MAX` in BPM.
pub fn parse_tempo_range(s: &str) -> Result<(f64, f64)> {
    let (a, b) = s.split_once(':').ok_or_else(|| {
        Error::option(
            "tempo-range",
            format!("'{s}': expected MIN:MAX in BPM, e.g. 90:150"),
        )
    })?;
    let num = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|_| Error::option("tempo-range", format!("'{s}': '{x}' is not a number")))
    };
    Ok((num(a)?, num(b)?))
}

/// Options of [`crate::transfer()`] and of every stage, checked: the facade holds the
/// stages' validated parameters ([`ValidRhythmParams`], [`ValidFeatureParams`]) and the
/// checked rates, so no stage checks them again. Made by [`TransferParams::check`] (start
/// from [`TransferOptions::builder`]); the CLI and the binding fill in a
/// [`TransferParams`] and check it once, at the edge.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferOptions {
    rhythm: ValidRhythmParams,
    features: ValidFeatureParams,
    settings: Settings,
}

/// The options that are neither stage's parameters, the same fields before and after
/// [`TransferParams::check`] (which checks the rates, the length and the speed range in
/// place): one list, so the unchecked and checked options cannot drift apart.
#[derive(Debug, Clone, PartialEq)]
struct Settings {
    method: Method,
    fps: f64,
    output_fps: Option<f64>,
    extend_beats: bool,
    seed: u64,
    interpolation: Interpolation,
    length: Length,
    match_cost: MatchCost,
    continue_with: ContinueWith,
    min_speed: f64,
    max_speed: f64,
}

impl Default for TransferOptions {
    /// Warp, walk preset, 30 fps analysis and output, default window and tempo prior.
    fn default() -> Self {
        TransferOptions::builder()
            .check()
            .expect("the default options are valid")
    }
}

impl TransferOptions {
    /// Unchecked options starting from the defaults.
    pub fn builder() -> TransferParams {
        TransferParams {
            rhythm: RhythmParams::new(),
            features: FeatureParams::preset(DEFAULT_PRESET),
            settings: Settings {
                method: Method::Warp,
                fps: 30.0,
                output_fps: None,
                extend_beats: false,
                seed: 0,
                interpolation: Interpolation::default(),
                length: Length::default(),
                match_cost: MatchCost::default(),
                continue_with: ContinueWith::default(),
                min_speed: DEFAULT_MIN_SPEED,
                max_speed: DEFAULT_MAX_SPEED,
            },
        }
    }
    /// Re-timing method.
    pub fn method(&self) -> Method {
        self.settings.method
    }
    /// The checked rhythm parameters (window, tempo range).
    pub fn rhythm(&self) -> &ValidRhythmParams {
        &self.rhythm
    }
    /// The checked feature parameters (weights).
    pub fn features(&self) -> &ValidFeatureParams {
        &self.features
    }
    /// The analysis rate R.
    pub fn fps(&self) -> f64 {
        self.settings.fps
    }
    /// The output rate (default R).
    pub fn output_fps(&self) -> f64 {
        self.settings.output_fps.unwrap_or(self.settings.fps)
    }
    /// Extend the source's beats by its period when there are fewer than feature points.
    pub fn extend_beats(&self) -> bool {
        self.settings.extend_beats
    }
    /// Seed of every random choice (the GPDM's sampler).
    pub fn seed(&self) -> u64 {
        self.settings.seed
    }
    /// Interpolation of the time map between matched pairs.
    pub fn interpolation(&self) -> Interpolation {
        self.settings.interpolation
    }
    /// How long the output is.
    pub fn length(&self) -> Length {
        self.settings.length
    }
    /// The matching's cost.
    pub fn match_cost(&self) -> MatchCost {
        self.settings.match_cost
    }
    /// How a target shorter than the output is continued.
    pub fn continue_with(&self) -> ContinueWith {
        self.settings.continue_with
    }
    /// Slowest playback speed the paced matching allows (`0 < min <= 1`).
    pub fn min_speed(&self) -> f64 {
        self.settings.min_speed
    }
    /// Fastest playback speed the paced matching allows (`max >= 1`).
    pub fn max_speed(&self) -> f64 {
        self.settings.max_speed
    }
}

/// Unchecked options of [`TransferOptions`]: setters that cannot fail (the stages'
/// `XParams` inside), [`TransferParams::check`] the one check. Not a
/// [`onbeat_params::ParamGuard`]: its checked form holds the stages' checked types,
/// not a copy of these fields, so there is no `check_ref` view of it.
#[derive(Debug, Clone)]
pub struct TransferParams {
    rhythm: RhythmParams,
    features: FeatureParams,
    settings: Settings,
}

impl TransferParams {
    onbeat_params::plain_setters!(
        in settings;
        method: Method,
        /// The analysis rate R (frames per second).
        fps: f64,
        extend_beats: bool,
        seed: u64,
        interpolation: Interpolation,
        length: Length,
        match_cost: MatchCost,
        /// How a target shorter than the output is continued (default loop).
        continue_with: ContinueWith,
    );
    pub fn preset(mut self, preset: Preset) -> Self {
        self.features = FeatureParams::preset(preset);
        self
    }
    /// Custom weights `[a1, a2, a3]` (checked by onbeat-features' rule).
    pub fn weights(mut self, weights: [f64; 3]) -> Self {
        self.features = FeatureParams::weights(weights);
        self
    }
    pub fn window(mut self, frames: usize) -> Self {
        self.rhythm = self.rhythm.window(frames);
        self
    }
    pub fn output_fps(mut self, fps: f64) -> Self {
        self.settings.output_fps = Some(fps);
        self
    }
    /// Allowed tempo range (checked by onbeat-rhythm's [`onbeat_rhythm::TempoRange`]).
    pub fn tempo_range(mut self, min_bpm: f64, max_bpm: f64) -> Self {
        self.rhythm = self.rhythm.tempo_range(min_bpm, max_bpm);
        self
    }
    /// Playback speed range of the paced matching, `0 < min <= 1 <= max`.
    pub fn speed_range(mut self, min: f64, max: f64) -> Self {
        self.settings.min_speed = min;
        self.settings.max_speed = max;
        self
    }
    /// Checks every option once: the rates here, the stage parameters by their own
    /// `check` (errors named by the CLI's option names).
    pub fn check(self) -> Result<TransferOptions> {
        let settings = self.settings;
        let rate = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::option(
                    name,
                    format!("{v} frames per second: must be finite and > 0"),
                ))
            }
        };
        rate("fps", settings.fps)?;
        if let Some(v) = settings.output_fps {
            rate("output-fps", v)?;
        }
        let rhythm = self.rhythm.check().map_err(|e| match e {
            RhythmError::BadParam { name, reason } => Error::option(
                if name == "tempo_range" {
                    "tempo-range"
                } else {
                    name
                },
                reason,
            ),
            other => Error::option("rhythm", other.to_string()),
        })?;
        let features = self
            .features
            .check()
            .map_err(|e| Error::option("weights", e.to_string()))?;
        if let Length::Seconds(s) = settings.length {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::option(
                    "length",
                    format!("{s} seconds: must be finite and > 0"),
                ));
            }
            // Bounded like every resampling (onbeat-motion's MAX_FRAMES), so that a
            // mistyped length is an error, not an allocation that aborts the process.
            let rate = settings
                .fps
                .max(settings.output_fps.unwrap_or(settings.fps));
            if s * rate > onbeat_motion::MAX_FRAMES as f64 {
                return Err(Error::option(
                    "length",
                    format!(
                        "{s} seconds at {rate} fps is more than the {} frames allowed",
                        onbeat_motion::MAX_FRAMES
                    ),
                ));
            }
        }
        if !(settings.min_speed.is_finite()
            && settings.min_speed > 0.0
            && settings.min_speed <= 1.0)
        {
            return Err(Error::option(
                "min-speed",
                format!("{}: must be finite, > 0 and <= 1", settings.min_speed),
            ));
        }
        if !(settings.max_speed.is_finite() && settings.max_speed >= 1.0) {
            return Err(Error::option(
                "max-speed",
                format!("{}: must be finite and >= 1", settings.max_speed),
            ));
        }
        Ok(TransferOptions {
            rhythm,
            features,
            settings,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_build_and_bad_values_are_named() {
        let o = TransferOptions::builder().check().unwrap();
        assert_eq!(o.fps(), 30.0);
        assert_eq!(o.output_fps(), 30.0);
        let err = |b: TransferParams| b.check().unwrap_err().to_string();
        assert!(err(TransferOptions::builder().fps(f64::NAN)).contains("fps"));
        assert!(err(TransferOptions::builder().tempo_range(150.0, 90.0)).contains("tempo-range"));
        // One tempo rule for the facade, the rhythm and the music crates.
        assert!(err(TransferOptions::builder().tempo_range(5.0, 9.0)).contains("10-1000 BPM"));
        assert!(err(TransferOptions::builder().weights([0.5, 0.5, 0.5])).contains("weights"));
        assert!(err(TransferOptions::builder().window(1)).contains("window"));
        assert!(err(TransferOptions::builder().output_fps(0.0)).contains("output-fps"));
        assert!(err(TransferOptions::builder().speed_range(1.2, 1.5)).contains("min-speed"));
        assert!(err(TransferOptions::builder().speed_range(0.5, f64::NAN)).contains("max-speed"));
        assert!(err(TransferOptions::builder().speed_range(0.5, 0.9)).contains("max-speed"));
        assert!(err(TransferOptions::builder().length(Length::Seconds(-1.0))).contains("length"));
        assert!(err(TransferOptions::builder().length(Length::Seconds(1e9))).contains("length"));
        assert_eq!(o.length(), Length::Source);
        assert_eq!(o.match_cost(), MatchCost::Pace);
        assert_eq!((o.min_speed(), o.max_speed()), (0.67, 1.5));
        // The stages' checked parameters are what the options hold.
        let o = TransferOptions::builder()
            .window(40)
            .tempo_range(90.0, 150.0)
            .weights([0.2, 0.3, 0.5])
            .check()
            .unwrap();
        assert_eq!(o.rhythm().window(), Some(40));
        assert_eq!(
            o.rhythm().tempo_range(),
            Some(onbeat_rhythm::TempoRange::new(90.0, 150.0))
        );
        assert_eq!(o.features().weights(), [0.2, 0.3, 0.5]);
    }

    #[test]
    fn parsers_accept_the_documented_forms_only() {
        assert_eq!(parse_weights("0.6, 0.2,0.2").unwrap(), [0.6, 0.2, 0.2]);
        assert!(parse_weights("0.6,0.4").is_err());
        assert!(parse_weights("a,b,c").is_err());
        assert_eq!(parse_tempo_range("90:150").unwrap(), (90.0, 150.0));
        assert!(parse_tempo_range("90-150").is_err());
        assert_eq!("WARP".parse::<Method>().unwrap(), Method::Warp);
        assert_eq!("gpdm".parse::<Method>().unwrap(), Method::Gpdm);
        assert!("spline".parse::<Method>().is_err());
        assert!("dance".parse::<Preset>().is_ok() && "tango".parse::<Preset>().is_err());
        assert_eq!("source".parse::<Length>().unwrap(), Length::Source);
        assert_eq!("Target".parse::<Length>().unwrap(), Length::Target);
        assert_eq!("12.5".parse::<Length>().unwrap(), Length::Seconds(12.5));
        assert!("long".parse::<Length>().is_err());
        assert_eq!(
            "distance".parse::<MatchCost>().unwrap(),
            MatchCost::Distance
        );
        assert!("area".parse::<MatchCost>().is_err());
    }
}
