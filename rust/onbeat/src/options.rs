//! Options of the pipeline, validated once in a builder so every stage can trust them.

use std::str::FromStr;

use onbeat_features::Preset;
use onbeat_retime::Interpolation;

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

impl Method {
    /// Every method, in [`Method::NAMES`]'s order.
    pub const ALL: [Method; 2] = [Method::Warp, Method::Gpdm];
    /// Every name (the default first): what [`Method::name`] gives and `FromStr` and serde
    /// accept; the CLI's `--method`, the binding's and the add-on's choices.
    pub const NAMES: [&'static str; 2] = ["warp", "gpdm"];

    /// The method's name on the command line, in reports and in Python.
    pub fn name(self) -> &'static str {
        match self {
            Method::Warp => Self::NAMES[0],
            Method::Gpdm => Self::NAMES[1],
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "warp" => Ok(Method::Warp),
            "gpdm" => Ok(Method::Gpdm),
            other => Err(Error::option(
                "method",
                format!(
                    "unknown method '{other}': accepted: {}",
                    Method::NAMES.join(", ")
                ),
            )),
        }
    }
}

/// The feature weights: a preset or three numbers `a1, a2, a3` in `[0, 1]` summing to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Weights {
    Preset(Preset),
    Custom([f64; 3]),
}

impl Default for Weights {
    fn default() -> Self {
        Weights::Preset(Preset::Walk)
    }
}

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

/// Options of [`crate::transfer`] and of every stage. Build with
/// [`TransferOptions::builder`]; [`TransferOptionsBuilder::build`] validates them.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferOptions {
    method: Method,
    weights: Weights,
    window: Option<usize>,
    fps: f64,
    output_fps: Option<f64>,
    tempo_range: Option<(f64, f64)>,
    extend_beats: bool,
    seed: u64,
    interpolation: Interpolation,
}

impl Default for TransferOptions {
    /// Warp, walk preset, 30 fps analysis and output, default window and tempo prior.
    fn default() -> Self {
        TransferOptions {
            method: Method::Warp,
            weights: Weights::default(),
            window: None,
            fps: 30.0,
            output_fps: None,
            tempo_range: None,
            extend_beats: false,
            seed: 0,
            interpolation: Interpolation::default(),
        }
    }
}

impl TransferOptions {
    /// A builder starting from the defaults.
    pub fn builder() -> TransferOptionsBuilder {
        TransferOptionsBuilder {
            o: TransferOptions::default(),
        }
    }
    /// Re-timing method.
    pub fn method(&self) -> Method {
        self.method
    }
    /// Feature weights.
    pub fn weights(&self) -> Weights {
        self.weights
    }
    /// ST-PCA window in analysis frames (`None`: the rhythm crate's default, 2 s).
    pub fn window(&self) -> Option<usize> {
        self.window
    }
    /// The analysis rate R.
    pub fn fps(&self) -> f64 {
        self.fps
    }
    /// The output rate (default R).
    pub fn output_fps(&self) -> f64 {
        self.output_fps.unwrap_or(self.fps)
    }
    /// Allowed tempo range in BPM.
    pub fn tempo_range(&self) -> Option<(f64, f64)> {
        self.tempo_range
    }
    /// Extend the source's beats by its period when there are fewer than feature points.
    pub fn extend_beats(&self) -> bool {
        self.extend_beats
    }
    /// Seed of every random choice (the GPDM's sampler).
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Interpolation of the time map between matched pairs.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }
}

/// Builder of [`TransferOptions`].
#[derive(Debug, Clone)]
pub struct TransferOptionsBuilder {
    o: TransferOptions,
}

impl TransferOptionsBuilder {
    pub fn method(mut self, method: Method) -> Self {
        self.o.method = method;
        self
    }
    pub fn preset(mut self, preset: Preset) -> Self {
        self.o.weights = Weights::Preset(preset);
        self
    }
    pub fn weights(mut self, weights: [f64; 3]) -> Self {
        self.o.weights = Weights::Custom(weights);
        self
    }
    pub fn window(mut self, frames: usize) -> Self {
        self.o.window = Some(frames);
        self
    }
    /// The analysis rate R (frames per second).
    pub fn fps(mut self, fps: f64) -> Self {
        self.o.fps = fps;
        self
    }
    pub fn output_fps(mut self, fps: f64) -> Self {
        self.o.output_fps = Some(fps);
        self
    }
    /// Allowed tempo range, `min_bpm < max_bpm`.
    pub fn tempo_range(mut self, min_bpm: f64, max_bpm: f64) -> Self {
        self.o.tempo_range = Some((min_bpm, max_bpm));
        self
    }
    pub fn extend_beats(mut self, on: bool) -> Self {
        self.o.extend_beats = on;
        self
    }
    pub fn seed(mut self, seed: u64) -> Self {
        self.o.seed = seed;
        self
    }
    pub fn interpolation(mut self, interpolation: Interpolation) -> Self {
        self.o.interpolation = interpolation;
        self
    }
    /// Checks every option and returns them.
    pub fn build(self) -> Result<TransferOptions> {
        let o = self.o;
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
        rate("fps", o.fps)?;
        if let Some(v) = o.output_fps {
            rate("output-fps", v)?;
        }
        if let Some(w) = o.window {
            if w < 4 {
                return Err(Error::option(
                    "window",
                    format!("{w} frames: a window needs at least 4 frames"),
                ));
            }
        }
        if let Some((a, b)) = o.tempo_range {
            if !(a.is_finite() && b.is_finite() && a > 0.0 && a < b) {
                return Err(Error::option(
                    "tempo-range",
                    format!("{a}:{b} BPM: need 0 < MIN < MAX, both finite"),
                ));
            }
        }
        if let Weights::Custom(w) = o.weights {
            let ok = w.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x))
                && (w.iter().sum::<f64>() - 1.0).abs() < 1e-6;
            if !ok {
                return Err(Error::option(
                    "weights",
                    format!(
                        "{},{},{}: each must be in [0, 1] and they must sum to 1",
                        w[0], w[1], w[2]
                    ),
                ));
            }
        }
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_build_and_bad_values_are_named() {
        let o = TransferOptions::builder().build().unwrap();
        assert_eq!(o.fps(), 30.0);
        assert_eq!(o.output_fps(), 30.0);
        let err = |b: TransferOptionsBuilder| b.build().unwrap_err().to_string();
        assert!(err(TransferOptions::builder().fps(f64::NAN)).contains("fps"));
        assert!(err(TransferOptions::builder().tempo_range(150.0, 90.0)).contains("tempo-range"));
        assert!(err(TransferOptions::builder().weights([0.5, 0.5, 0.5])).contains("weights"));
        assert!(err(TransferOptions::builder().window(1)).contains("window"));
        assert!(err(TransferOptions::builder().output_fps(0.0)).contains("output-fps"));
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
    }
}
