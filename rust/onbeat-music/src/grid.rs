//! An exact beat grid from a tempo and an offset: the animator's "the song is 128 BPM,
//! first beat at 0.3 s".

use crate::error::MusicError;

/// A constant-tempo beat grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BpmGrid {
    /// Beats per minute.
    pub bpm: f64,
    /// Time of the first beat, seconds (beats before it at negative times are dropped;
    /// a negative offset is allowed and places the grid's phase).
    pub offset: f64,
}

impl BpmGrid {
    /// A checked grid: `bpm` in (0, 1000], `offset` finite.
    pub fn new(bpm: f64, offset: f64) -> Result<Self, MusicError> {
        if !(bpm.is_finite() && bpm > 0.0 && bpm <= 1000.0) {
            return Err(MusicError::BadGrid(format!(
                "tempo {bpm} BPM; it must be in (0, 1000]"
            )));
        }
        if !offset.is_finite() {
            return Err(MusicError::BadGrid(format!(
                "offset {offset} s; it must be finite"
            )));
        }
        Ok(Self { bpm, offset })
    }

    /// Beat period, seconds.
    pub fn period(&self) -> f64 {
        60.0 / self.bpm
    }

    /// Beat times in `[0, duration]` seconds. Computed as `offset + k * period` (never
    /// by accumulation, so the thousandth beat is as exact as the first).
    pub fn beat_times(&self, duration: f64) -> Result<Vec<f64>, MusicError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(MusicError::BadGrid(format!(
                "length {duration} s; it must be positive and finite"
            )));
        }
        let p = self.period();
        let k0 = (-self.offset / p).ceil().max(0.0) as i64;
        let count = ((duration - self.offset) / p).floor() as i64 - k0 + 1;
        if count > 10_000_000 {
            return Err(MusicError::BadGrid(format!(
                "{count} beats in {duration} s; too many"
            )));
        }
        Ok((k0..k0 + count.max(0))
            .map(|k| self.offset + k as f64 * p)
            .filter(|t| *t >= 0.0 && *t <= duration)
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_exact_and_clipped_to_the_length() {
        let g = BpmGrid::new(120.0, 0.25).unwrap();
        let b = g.beat_times(2.0).unwrap();
        assert_eq!(b, vec![0.25, 0.75, 1.25, 1.75]);
        let g = BpmGrid::new(60.0, -0.5).unwrap();
        assert_eq!(g.beat_times(2.0).unwrap(), vec![0.5, 1.5]);
        assert!(BpmGrid::new(0.0, 0.0).is_err());
        assert!(BpmGrid::new(120.0, f64::NAN).is_err());
        assert!(g
            .beat_times(-1.0)
            .unwrap_err()
            .to_string()
            .contains("length"));
    }
}
