//! How close the output's feature points land on their beats: the measure the
//! refinement, the GPDM's fallback to the warp and the tests share.

use onbeat_motion::ValidPositions;

use crate::error::Result;
use crate::options::TransferOptions;
use crate::stages::analyse_features;

/// How close the re-timed feature points land on their beats.
#[derive(Debug, Clone, PartialEq)]
pub struct BeatHits {
    /// The feature points found again on the output (analysis frames).
    pub points: Vec<usize>,
    /// Per match: output feature point nearest to the matched beat minus that beat.
    pub offsets: Vec<i64>,
    /// Mean |offset| in frames.
    pub mean: f64,
    /// Max |offset| in frames.
    pub max: i64,
}

/// Finds the feature points again on `output` (same weights, same analysis rate) and
/// measures, for every matched beat, the offset of the nearest one.
pub fn beat_hits(
    output: &ValidPositions,
    matches: &[(usize, usize)],
    options: &TransferOptions,
) -> Result<BeatHits> {
    let features = analyse_features(output, options, "output")?;
    let points = features.points;
    let offsets: Vec<i64> = matches
        .iter()
        .map(|&(_, u)| {
            points
                .iter()
                .map(|&p| p as i64 - u as i64)
                .min_by_key(|d| d.abs())
                .unwrap_or(i64::MAX)
        })
        .collect();
    let mean = if offsets.is_empty() {
        0.0
    } else {
        offsets.iter().map(|d| d.abs() as f64).sum::<f64>() / offsets.len() as f64
    };
    let max = offsets.iter().map(|d| d.abs()).max().unwrap_or(0);
    Ok(BeatHits {
        points,
        offsets,
        mean,
        max,
    })
}
