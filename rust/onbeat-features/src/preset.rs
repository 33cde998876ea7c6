//! Named weight presets for common kinds of target motion.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::FeatureError;

/// A kind of target motion, with feature weights that suit it (see
/// [`crate::FeatureParams::preset`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    #[serde(alias = "Walk")]
    Walk,
    #[serde(alias = "Run", alias = "jog")]
    Run,
    #[serde(alias = "Dance")]
    Dance,
}

impl Preset {
    /// Every preset, for help texts and tests.
    pub const ALL: [Preset; 3] = [Preset::Walk, Preset::Run, Preset::Dance];

    /// Every name [`Preset::name`] gives (and `FromStr`, serde accept), in [`Preset::ALL`]'s
    /// order: the CLI's choices, the binding's `names()["preset"]`, the add-on's items.
    pub const NAMES: [&'static str; 3] = ["walk", "run", "dance"];

    /// The lower-case name the CLI and the add-on use.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Walk => Self::NAMES[0],
            Preset::Run => Self::NAMES[1],
            Preset::Dance => Self::NAMES[2],
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = FeatureError;

    /// Accepts `walk`, `run` (or `jog`) and `dance`, in any case, around spaces.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "walk" => Ok(Preset::Walk),
            "run" | "jog" => Ok(Preset::Run),
            "dance" => Ok(Preset::Dance),
            _ => Err(FeatureError::UnknownPreset(s.to_string())),
        }
    }
}
