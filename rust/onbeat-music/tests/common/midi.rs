//! A minimal Standard MIDI File writer (format 0, 480 ticks per beat) with a tempo map,
//! and the exact beat times that the tempo map defines: the truth of the fluidsynth
//! renders.

use std::path::Path;

pub const TPB: u32 = 480;

/// A one-track MIDI song: (tick, event bytes) and the tempo map (tick, BPM).
#[derive(Default)]
pub struct Song {
    events: Vec<(u32, Vec<u8>)>,
    tempo: Vec<(u32, f64)>,
}

impl Song {
    pub fn new() -> Self {
        Self::default()
    }
    /// Set the tempo from `tick` on (microseconds per beat rounded as MIDI stores them).
    pub fn tempo(&mut self, tick: u32, bpm: f64) {
        self.tempo.push((tick, bpm));
    }
    pub fn program(&mut self, ch: u8, program: u8) {
        self.events.push((0, vec![0xC0 | ch, program]));
    }
    /// A note from `tick` lasting `len` ticks.
    pub fn note(&mut self, ch: u8, tick: u32, len: u32, key: u8, vel: u8) {
        self.events.push((tick, vec![0x90 | ch, key, vel]));
        self.events.push((tick + len, vec![0x80 | ch, key, 0]));
    }
    fn us_per_beat(bpm: f64) -> u32 {
        (60_000_000.0 / bpm).round() as u32
    }
    /// Seconds at `tick` under the tempo map (as a MIDI player computes them).
    pub fn time_at(&self, tick: u32) -> f64 {
        let mut map = self.tempo.clone();
        map.sort_by_key(|t| t.0);
        let mut t = 0.0;
        let mut last_tick = 0;
        let mut us = 500_000u32;
        for &(tk, bpm) in &map {
            if tk >= tick {
                break;
            }
            t += (tk - last_tick) as f64 * us as f64 / 1e6 / TPB as f64;
            last_tick = tk;
            us = Self::us_per_beat(bpm);
        }
        t + (tick - last_tick) as f64 * us as f64 / 1e6 / TPB as f64
    }
    /// Times of beats 0..n.
    pub fn beat_times(&self, n: u32) -> Vec<f64> {
        (0..n).map(|k| self.time_at(k * TPB)).collect()
    }
    pub fn write(&self, path: &Path) {
        let mut ev: Vec<(u32, u8, Vec<u8>)> = Vec::new();
        for &(tk, bpm) in &self.tempo {
            let us = Self::us_per_beat(bpm);
            ev.push((
                tk,
                0,
                vec![0xFF, 0x51, 3, (us >> 16) as u8, (us >> 8) as u8, us as u8],
            ));
        }
        for (tk, e) in &self.events {
            // Note-offs before note-ons at the same tick.
            let order = if e[0] & 0xF0 == 0x80 { 1 } else { 2 };
            ev.push((*tk, order, e.clone()));
        }
        ev.sort_by_key(|e| (e.0, e.1));
        let mut track = Vec::new();
        let mut last = 0;
        for (tk, _, e) in ev {
            vlq(&mut track, tk - last);
            last = tk;
            track.extend_from_slice(&e);
        }
        vlq(&mut track, TPB);
        track.extend_from_slice(&[0xFF, 0x2F, 0]);
        let mut out = Vec::new();
        out.extend_from_slice(b"MThd");
        out.extend_from_slice(&6u32.to_be_bytes());
        out.extend_from_slice(&0u16.to_be_bytes());
        out.extend_from_slice(&1u16.to_be_bytes());
        out.extend_from_slice(&(TPB as u16).to_be_bytes());
        out.extend_from_slice(b"MTrk");
        out.extend_from_slice(&(track.len() as u32).to_be_bytes());
        out.extend_from_slice(&track);
        std::fs::write(path, out).expect("write midi");
    }
}

fn vlq(out: &mut Vec<u8>, mut v: u32) {
    let mut bytes = vec![(v & 0x7F) as u8];
    v >>= 7;
    while v > 0 {
        bytes.push(0x80 | (v & 0x7F) as u8);
        v >>= 7;
    }
    bytes.reverse();
    out.extend_from_slice(&bytes);
}
