//! Music with exactly known beats, synthesized from sines and seeded noise: kick (a
//! falling sine), snare (noise + tone), hi-hat (differentiated noise), a bass line and
//! sustained chords. The beat times are the truth; every sound starts on its sample.

/// A seeded xorshift64* generator (same seed, same music).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [-1, 1).
    pub fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 40) as f32 / (1u64 << 23) as f32) - 1.0
    }
}

/// What to play.
#[derive(Clone, Debug)]
pub struct Style {
    pub meter: usize,
    /// Drums on (kick/snare/hat); off leaves bass and chords (a drumless waltz).
    pub drums: bool,
    /// Swing ratio of the hi-hat's off-beat eighths (0.5 straight, 0.667 triplet swing).
    pub swing: f64,
    /// White noise level relative to full scale (0 = none).
    pub noise: f32,
    /// Seconds of a quiet pad before the band comes in (no beats there).
    pub intro: f64,
}

/// Beat times of a tempo curve `bpm(t)` from `start` up to `end` seconds.
pub fn beats_from_tempo(start: f64, end: f64, bpm: impl Fn(f64) -> f64) -> Vec<f64> {
    let mut t = start;
    let mut out = Vec::new();
    while t < end {
        out.push(t);
        // Integrate the tempo over the beat (midpoint rule, two steps).
        let p1 = 60.0 / bpm(t);
        let p2 = 60.0 / bpm(t + 0.5 * p1);
        t += p2;
    }
    out
}

fn add(buf: &mut [f32], at: f64, rate: f64, sound: &[f32]) {
    let s = (at * rate).round() as usize;
    for (i, v) in sound.iter().enumerate() {
        if let Some(b) = buf.get_mut(s + i) {
            *b += v;
        }
    }
}

fn kick(rate: f64) -> Vec<f32> {
    let n = (0.3 * rate) as usize;
    let mut phase = 0.0f64;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let f = 45.0 + 90.0 * (-t / 0.03).exp();
            phase += 2.0 * std::f64::consts::PI * f / rate;
            (0.8 * phase.sin() * (-t / 0.15).exp()) as f32
        })
        .collect()
}

fn snare(rate: f64, rng: &mut Rng) -> Vec<f32> {
    let n = (0.25 * rate) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            (0.4 * rng.next() as f64 * (-t / 0.07).exp()
                + 0.3 * (2.0 * std::f64::consts::PI * 190.0 * t).sin() * (-t / 0.05).exp())
                as f32
        })
        .collect()
}

fn hat(rate: f64, rng: &mut Rng) -> Vec<f32> {
    let n = (0.08 * rate) as usize;
    let mut prev = 0.0f32;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let x = rng.next();
            let d = x - prev;
            prev = x;
            0.12 * d * (-t / 0.025).exp() as f32
        })
        .collect()
}

fn tone(rate: f64, freq: f64, len: f64, amp: f64, attack: f64, decay: f64) -> Vec<f32> {
    let n = (len * rate) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let env = (t / attack).min(1.0) * (-t / decay).exp() * ((len - t) / 0.01).min(1.0);
            let w = 2.0 * std::f64::consts::PI * freq * t;
            (amp * env * (w.sin() + 0.3 * (2.0 * w).sin())) as f32
        })
        .collect()
}

/// Render `beats` (the truth) in `style` at `rate` Hz; `len` seconds in all.
pub fn render(beats: &[f64], style: &Style, rate: u32, len: f64, seed: u64) -> Vec<f32> {
    let r = rate as f64;
    let mut buf = vec![0.0f32; (len * r) as usize];
    let mut rng = Rng::new(seed);
    let k = kick(r);
    let roots = [55.0, 43.65, 49.0, 41.2]; // A1 F1 G1 E1: a four-bar progression
    if style.intro > 0.0 {
        let pad = tone(r, 220.0, style.intro, 0.02, 1.0, 100.0);
        add(&mut buf, 0.0, r, &pad);
    }
    for (i, &b) in beats.iter().enumerate() {
        let pos = i % style.meter;
        let bar = i / style.meter;
        let next = beats
            .get(i + 1)
            .copied()
            .unwrap_or(b + (b - beats[i.max(1) - 1]).max(0.3));
        let period = next - b;
        let root = roots[bar % 4];
        if style.drums {
            if pos == 0 || (style.meter == 4 && pos == 2) {
                add(&mut buf, b, r, &k);
            }
            if (style.meter == 4 && pos % 2 == 1) || (style.meter == 3 && pos > 0) {
                let s = snare(r, &mut rng);
                add(&mut buf, b, r, &s);
            }
            let h = hat(r, &mut rng);
            add(&mut buf, b, r, &h);
            let h = hat(r, &mut rng);
            add(&mut buf, b + style.swing * period, r, &h);
        }
        // Bass: the root on every beat (an octave up on the off-beats of the bar).
        let f = if pos == 0 { root } else { root * 2.0 };
        let bass = tone(r, f * 2.0, 0.9 * period, 0.25, 0.004, 0.3);
        add(&mut buf, b, r, &bass);
        // Chords: a triad on the bar start, held for the bar; in a drumless piece the
        // chord is repeated (softer) on the other beats, as a waltz accompaniment is.
        if pos == 0 || !style.drums {
            let amp = if pos == 0 { 0.06 } else { 0.035 };
            for ratio in [4.0, 5.0, 6.0] {
                let c = tone(
                    r,
                    root * 2.0 * ratio,
                    0.95 * period * if style.drums { style.meter as f64 } else { 1.0 },
                    amp,
                    0.01,
                    0.8,
                );
                add(&mut buf, b, r, &c);
            }
        }
    }
    if style.noise > 0.0 {
        for v in &mut buf {
            *v += style.noise * rng.next();
        }
    }
    let peak = buf.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-9);
    for v in &mut buf {
        *v *= 0.8 / peak;
    }
    buf
}
