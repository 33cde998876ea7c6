//! Dance-music styles with exact beats: the grooves a user retimes a dance to (the
//! ballroom dances, disco, reggae, hip-hop, drum and bass), written as one- or two-bar
//! MIDI patterns at the style's usual tempo and rendered like [`super::renders`].
//!
//! They test what the four pieces there do not: the level at fast and slow dance tempi
//! (a quickstep at 200 BPM, a Viennese waltz at 180, a reggae one-drop at 76) and the
//! phase where the accents are not on the beat (a rumba's bass on 2-and and 4, a samba's
//! surdo on 2, disco's off-beat open hi-hat, reggae's skank on 2 and 4 and nothing on 1).
//! The truth is the score's quarter notes (the dotted quarter of nothing: the Viennese
//! waltz's beat is its quarter, as the ballroom annotations have it).

use super::midi::{Song, TPB};
use super::renders::Piece;

const DRUMS: u8 = 9;

/// One note of a bar's pattern: channel, onset in beats from the bar's start, length in
/// beats, key (on the drum channel the GM drum key; on the others semitones above the
/// bar's root), velocity.
type Hit = (u8, f64, f64, i16, u8);

/// Seconds of each style (whole bars, rounded).
const SECONDS: f64 = 30.0;

/// A style as MIDI with its truth: about [`SECONDS`] of `meter`-beat bars at `bpm`,
/// bar `b` playing `patterns[b % patterns.len()]` over `roots[b % roots.len()]`, with
/// the `programs` (channel, GM program) set first.
fn render_style(
    name: &'static str,
    (bpm, meter): (f64, u32),
    programs: &[(u8, u8)],
    roots: &[u8],
    patterns: &[&[Hit]],
) -> Piece {
    let bars = (SECONDS * bpm / 60.0 / meter as f64).round() as u32;
    let n = bars * meter;
    let mut s = Song::new();
    s.tempo(0, bpm);
    for &(ch, program) in programs {
        s.program(ch, program);
    }
    for b in 0..bars {
        let root = roots[(b as usize) % roots.len()] as i16;
        let start = (b * meter) as f64;
        for &(ch, at, len, key, vel) in patterns[(b as usize) % patterns.len()] {
            let key = if ch == DRUMS { key } else { root + key };
            s.note(ch, ticks(start + at), ticks(len).max(1), key as u8, vel);
        }
    }
    let beats = s.beat_times(n);
    Piece {
        name,
        song: s,
        beats,
        meter: meter as usize,
        bpm,
    }
}

fn ticks(beats: f64) -> u32 {
    (beats * TPB as f64).round() as u32
}

// GM drum keys.
const KICK: i16 = 36;
const RIM: i16 = 37;
const SNARE: i16 = 38;
const CLAP: i16 = 39;
const LOW_TOM: i16 = 41;
const HAT: i16 = 42;
const HIGH_TOM: i16 = 43;
const PEDAL_HAT: i16 = 44;
const OPEN_HAT: i16 = 46;
const RIDE: i16 = 51;
const COWBELL: i16 = 56;
const HIGH_BONGO: i16 = 60;
const LOW_BONGO: i16 = 61;
const HIGH_CONGA: i16 = 63;
const LOW_CONGA: i16 = 64;
const AGOGO: i16 = 67;
const MARACAS: i16 = 70;
const SHORT_GUIRO: i16 = 73;
const LONG_GUIRO: i16 = 74;
const CLAVES: i16 = 75;
const WOOD_BLOCK: i16 = 76;

/// A major triad a chord's notes above the root (an octave up), for the comping.
const TRIAD: [i16; 3] = [12, 16, 19];

fn chord(ch: u8, at: f64, len: f64, vel: u8) -> [Hit; 3] {
    TRIAD.map(|d| (ch, at, len, d, vel))
}

/// Cha-cha at 124 BPM: cowbell on every beat, the congas' "cha-cha" on 4 and 4-and, the
/// bass's tumbao on 2-and and 4 (nothing on 1), a piano montuno off the beat.
fn cha_cha() -> Piece {
    let bpm = 124.0;
    let mut bar: Vec<Hit> = vec![
        (DRUMS, 0.0, 0.25, COWBELL, 95),
        (DRUMS, 1.0, 0.25, COWBELL, 70),
        (DRUMS, 2.0, 0.25, COWBELL, 85),
        (DRUMS, 3.0, 0.25, COWBELL, 70),
        (DRUMS, 0.0, 0.5, LONG_GUIRO, 60),
        (DRUMS, 1.0, 0.25, SHORT_GUIRO, 50),
        (DRUMS, 1.5, 0.25, SHORT_GUIRO, 50),
        (DRUMS, 2.0, 0.5, LONG_GUIRO, 60),
        (DRUMS, 1.0, 0.25, HIGH_CONGA, 70),
        (DRUMS, 3.0, 0.25, LOW_CONGA, 90),
        (DRUMS, 3.5, 0.25, LOW_CONGA, 90),
        (DRUMS, 0.0, 0.25, KICK, 70),
        (1, 1.5, 1.4, -24, 100),
        (1, 3.0, 0.9, -17, 100),
    ];
    for at in [0.5, 1.5, 2.0, 3.0, 3.5] {
        bar.extend(chord(0, at, 0.4, 70));
    }
    render_style(
        "cha-cha",
        (bpm, 4),
        &[(0, 0), (1, 33)],
        &[55, 60, 62, 55],
        &[&bar],
    )
}

/// Rumba at 104 BPM: son clave (3-2) over two bars, maracas in eighths, bongos' martillo,
/// the tumbao bass on 2-and and 4, a soft string pad; no kick.
fn rumba() -> Piece {
    let bpm = 104.0;
    let mut common: Vec<Hit> = vec![(1, 1.5, 1.4, -24, 100), (1, 3.0, 0.9, -17, 95)];
    for k in 0..8 {
        let at = k as f64 * 0.5;
        common.push((DRUMS, at, 0.2, MARACAS, if k % 2 == 1 { 60 } else { 40 }));
        common.push((
            DRUMS,
            at,
            0.2,
            if k % 4 == 3 { LOW_BONGO } else { HIGH_BONGO },
            if k % 2 == 0 { 55 } else { 45 },
        ));
    }
    common.extend(chord(2, 0.0, 3.9, 45));
    let mut three = common.clone();
    three.extend([0.0, 1.5, 3.0].map(|at| (DRUMS, at, 0.2, CLAVES, 100)));
    let mut two = common;
    two.extend([1.0, 2.0].map(|at| (DRUMS, at, 0.2, CLAVES, 100)));
    render_style(
        "rumba",
        (bpm, 4),
        &[(1, 32), (2, 48)],
        &[57, 57, 52, 52],
        &[&three, &two],
    )
}

/// Samba at 100 BPM (two beats a bar): the surdo's strong stroke on 2 and a muted one on
/// 1, a shaker in sixteenths accented on the last of each beat, tamborim syncopations,
/// the bass's "1 . . a 2", cavaquinho chords off the beat.
fn samba() -> Piece {
    let bpm = 100.0;
    let mut bar: Vec<Hit> = vec![
        (DRUMS, 0.0, 0.25, HIGH_TOM, 60),
        (DRUMS, 1.0, 0.5, LOW_TOM, 115),
        (DRUMS, 1.0, 0.25, KICK, 80),
        (1, 0.0, 0.7, -24, 95),
        (1, 0.75, 0.2, -17, 85),
        (1, 1.0, 0.9, -17, 100),
    ];
    for k in 0..8 {
        let vel = if k % 4 == 3 { 75 } else { 40 };
        bar.push((DRUMS, k as f64 * 0.25, 0.1, MARACAS, vel));
    }
    for at in [0.0, 0.75, 1.25, 1.5] {
        bar.push((DRUMS, at, 0.1, WOOD_BLOCK, 70));
    }
    for at in [0.25, 0.75, 1.25, 1.75] {
        bar.extend(chord(0, at, 0.2, 65));
    }
    render_style(
        "samba",
        (bpm, 2),
        &[(0, 25), (1, 33)],
        &[55, 55, 62, 62],
        &[&bar],
    )
}

/// Tango at 128 BPM: the bandoneon's staccato chords on every beat (1 and 3 accented),
/// a pickup on 4-and every second bar, the bass on 1 and 3, a violin's long notes.
fn tango() -> Piece {
    let bpm = 128.0;
    let mut bar: Vec<Hit> = vec![
        (1, 0.0, 0.4, -24, 105),
        (1, 2.0, 0.4, -17, 95),
        (2, 0.0, 3.8, 24, 60),
    ];
    for (at, vel) in [(0.0, 105), (1.0, 70), (2.0, 95), (3.0, 70)] {
        bar.extend(chord(0, at, 0.3, vel));
    }
    let mut pickup = bar.clone();
    pickup.extend(chord(0, 3.5, 0.25, 85));
    pickup.push((DRUMS, 3.5, 0.2, RIM, 70));
    render_style(
        "tango",
        (bpm, 4),
        &[(0, 23), (1, 32), (2, 40)],
        &[57, 57, 52, 57],
        &[&bar, &pickup],
    )
}

/// Jive at 172 BPM, swung: the ride on the beat and the swung eighth, a strong back beat,
/// kick on 1 and 3, a walking bass, piano stabs on 2 and 4.
fn jive() -> Piece {
    let bpm = 172.0;
    let mut bar: Vec<Hit> = Vec::new();
    for k in 0..4 {
        let at = k as f64;
        bar.push((DRUMS, at, 0.3, RIDE, 85));
        bar.push((DRUMS, at + 2.0 / 3.0, 0.2, RIDE, 60));
        bar.push((1, at, 0.9, [-24, -20, -17, -15][k], 100));
        if k % 2 == 1 {
            bar.push((DRUMS, at, 0.3, SNARE, 110));
            bar.push((DRUMS, at, 0.3, PEDAL_HAT, 70));
            bar.extend(chord(0, at, 0.3, 75));
        } else {
            bar.push((DRUMS, at, 0.3, KICK, 90));
        }
    }
    render_style(
        "jive",
        (bpm, 4),
        &[(0, 0), (1, 32)],
        &[55, 60, 55, 62],
        &[&bar],
    )
}

/// Quickstep at 200 BPM: a two-beat bass on 1 and 3, the snare on 2 and 4, swung
/// hi-hat eighths, brass stabs anticipating the next bar on 4-and.
fn quickstep() -> Piece {
    let bpm = 200.0;
    let mut bar: Vec<Hit> = vec![
        (1, 0.0, 0.9, -24, 105),
        (1, 2.0, 0.9, -17, 100),
        (DRUMS, 1.0, 0.3, SNARE, 95),
        (DRUMS, 3.0, 0.3, SNARE, 95),
        (DRUMS, 0.0, 0.3, KICK, 80),
    ];
    for k in 0..4 {
        bar.push((DRUMS, k as f64, 0.2, HAT, 70));
        bar.push((DRUMS, k as f64 + 2.0 / 3.0, 0.2, HAT, 50));
    }
    bar.extend(chord(2, 3.5, 0.4, 85));
    bar.extend(chord(0, 1.0, 0.4, 65));
    bar.extend(chord(0, 3.0, 0.4, 65));
    render_style(
        "quickstep",
        (bpm, 4),
        &[(0, 0), (1, 32), (2, 61)],
        &[60, 57, 62, 55],
        &[&bar],
    )
}

/// Viennese waltz at 180 BPM (60 bars a minute): a pizzicato bass on 1, the piano's
/// chords on 2 and 3, a violin's melody in dotted halves.
fn viennese_waltz() -> Piece {
    let bpm = 180.0;
    let mut bar: Vec<Hit> = vec![(1, 0.0, 0.9, -24, 105), (2, 0.0, 2.9, 24, 60)];
    bar.extend(chord(0, 1.0, 0.7, 70));
    bar.extend(chord(0, 2.0, 0.7, 65));
    render_style(
        "viennese",
        (bpm, 3),
        &[(0, 0), (1, 45), (2, 40)],
        &[50, 50, 57, 57, 55, 55, 57, 50],
        &[&bar],
    )
}

/// Slow foxtrot at 116 BPM: brushes (a soft snare on 2 and 4, a feathered kick), a light
/// swung ride, a walking bass, piano chords every two beats over a string pad.
fn foxtrot() -> Piece {
    let bpm = 116.0;
    let mut bar: Vec<Hit> = Vec::new();
    for k in 0..4 {
        let at = k as f64;
        bar.push((DRUMS, at, 0.3, KICK, 35));
        bar.push((DRUMS, at, 0.3, RIDE, 55));
        bar.push((DRUMS, at + 2.0 / 3.0, 0.2, RIDE, 40));
        bar.push((1, at, 0.9, [-24, -22, -20, -17][k], 90));
        if k % 2 == 1 {
            bar.push((DRUMS, at, 0.3, SNARE, 45));
        }
    }
    bar.extend(chord(0, 0.0, 1.9, 60));
    bar.extend(chord(0, 2.0, 1.9, 55));
    bar.extend(chord(2, 0.0, 3.9, 40));
    render_style(
        "foxtrot",
        (bpm, 4),
        &[(0, 0), (1, 32), (2, 48)],
        &[60, 57, 62, 55],
        &[&bar],
    )
}

/// Disco at 124 BPM: four on the floor, the open hi-hat on every off-beat, claps on 2
/// and 4, an octave bass in eighths, string stabs.
fn disco() -> Piece {
    let bpm = 124.0;
    let mut bar: Vec<Hit> = Vec::new();
    for k in 0..4 {
        let at = k as f64;
        bar.push((DRUMS, at, 0.3, KICK, 105));
        bar.push((DRUMS, at + 0.5, 0.3, OPEN_HAT, 95));
        bar.push((DRUMS, at + 0.25, 0.1, HAT, 40));
        bar.push((DRUMS, at + 0.75, 0.1, HAT, 40));
        bar.push((1, at, 0.4, -24, 95));
        bar.push((1, at + 0.5, 0.4, -12, 95));
        if k % 2 == 1 {
            bar.push((DRUMS, at, 0.3, CLAP, 100));
        }
    }
    bar.extend(chord(2, 1.5, 0.4, 75));
    bar.extend(chord(2, 3.5, 0.4, 75));
    render_style(
        "disco",
        (bpm, 4),
        &[(1, 38), (2, 49)],
        &[57, 57, 55, 55],
        &[&bar],
    )
}

/// Reggae one-drop at 76 BPM: kick and rim on beat 3 only (nothing on 1), the guitar's
/// skank on 2 and 4, the organ's bubble in eighths, swung hi-hats, a bass that rests on 1.
fn reggae() -> Piece {
    let bpm = 76.0;
    let mut bar: Vec<Hit> = vec![
        (DRUMS, 2.0, 0.3, KICK, 105),
        (DRUMS, 2.0, 0.3, RIM, 95),
        (1, 0.5, 0.4, -24, 100),
        (1, 1.0, 0.9, -24, 95),
        (1, 2.5, 0.4, -17, 95),
        (1, 3.0, 0.7, -20, 90),
    ];
    for k in 0..4 {
        let at = k as f64;
        bar.push((DRUMS, at, 0.2, HAT, 50));
        bar.push((DRUMS, at + 2.0 / 3.0, 0.2, HAT, 40));
        bar.extend(chord(2, at + 0.5, 0.2, if k % 2 == 0 { 45 } else { 50 }));
        if k % 2 == 1 {
            bar.extend(chord(0, at, 0.25, 85));
        }
    }
    render_style(
        "reggae",
        (bpm, 4),
        &[(0, 27), (1, 33), (2, 16)],
        &[57, 55],
        &[&bar],
    )
}

/// Hip-hop (boom-bap) at 90 BPM: kick on 1, 2-and-a-half and 3-and, snare on 2 and 4,
/// hi-hat eighths, a bass on the kicks, an electric piano chord per bar.
fn hip_hop() -> Piece {
    let bpm = 90.0;
    let mut bar: Vec<Hit> = vec![
        (DRUMS, 0.0, 0.3, KICK, 110),
        (DRUMS, 1.75, 0.2, KICK, 85),
        (DRUMS, 2.5, 0.3, KICK, 100),
        (DRUMS, 1.0, 0.3, SNARE, 115),
        (DRUMS, 3.0, 0.3, SNARE, 115),
        (1, 0.0, 1.5, -24, 100),
        (1, 1.75, 0.5, -24, 85),
        (1, 2.5, 1.2, -19, 95),
    ];
    for k in 0..8 {
        bar.push((
            DRUMS,
            k as f64 * 0.5,
            0.2,
            HAT,
            if k % 2 == 0 { 70 } else { 50 },
        ));
    }
    bar.extend(chord(0, 0.0, 3.5, 55));
    render_style("hip-hop", (bpm, 4), &[(0, 4), (1, 38)], &[50, 53], &[&bar])
}

/// Drum and bass at 172 BPM: the two-step break (kick on 1 and 3-and, snare on 2 and 4),
/// hi-hats in eighths, a sub bass held over the bar.
fn drum_and_bass() -> Piece {
    let bpm = 172.0;
    let mut bar: Vec<Hit> = vec![
        (DRUMS, 0.0, 0.3, KICK, 110),
        (DRUMS, 2.5, 0.3, KICK, 100),
        (DRUMS, 1.0, 0.3, SNARE, 115),
        (DRUMS, 3.0, 0.3, SNARE, 115),
        (1, 0.0, 2.4, -24, 100),
        (1, 2.5, 1.4, -22, 95),
        (DRUMS, 0.0, 0.2, AGOGO, 35),
    ];
    for k in 0..8 {
        bar.push((
            DRUMS,
            k as f64 * 0.5,
            0.2,
            HAT,
            if k % 2 == 1 { 70 } else { 45 },
        ));
    }
    bar.extend(chord(2, 0.0, 3.9, 40));
    render_style(
        "drum-and-bass",
        (bpm, 4),
        &[(1, 38), (2, 89)],
        &[50, 50, 48, 53],
        &[&bar],
    )
}

/// Styles the tracker is known to get wrong: measured (`music_eval`'s "x-" rows), not
/// asserted. Reggaeton's dembow puts the autocorrelation's highest peak at three
/// sixteenths (0.52 against 0.33 at the beat), so the tempo comes out at 4/3 (129 BPM,
/// F 0.28); librosa 0.11 does the same (129 BPM), essentia's multi-feature tracker
/// finds 96. The low band (its kick on every beat) mixed into the tempo's envelope did
/// not mend it and lost real songs (session 22).
#[allow(dead_code)] // used by the music_eval example, not by the tests
pub fn known_limits() -> Vec<Piece> {
    vec![reggaeton()]
}

/// Reggaeton at 96 BPM: the dembow (kick on every beat, snare on the "a" of 1 and the
/// "and" of 2, a 3 + 3 + 2 of sixteenths per two beats), a bass and a synth stab on the
/// tresillo of the bar (3 + 3 + 2 eighths), hi-hat eighths.
fn reggaeton() -> Piece {
    let bpm = 96.0;
    let mut bar: Vec<Hit> = Vec::new();
    for k in 0..4 {
        bar.push((DRUMS, k as f64, 0.25, KICK, 110));
        bar.push((DRUMS, k as f64, 0.2, HAT, 55));
        bar.push((DRUMS, k as f64 + 0.5, 0.2, HAT, 45));
    }
    for half in [0.0, 2.0] {
        bar.push((DRUMS, half + 0.75, 0.2, SNARE, 105));
        bar.push((DRUMS, half + 1.5, 0.2, SNARE, 110));
    }
    for at in [0.0, 1.5, 3.0] {
        bar.push((1, at, 1.2, -24, 100));
        bar.extend(chord(0, at, 0.3, 75));
    }
    render_style(
        "reggaeton",
        (bpm, 4),
        &[(0, 81), (1, 38)],
        &[57, 53, 48, 55],
        &[&bar],
    )
}

/// Every style, at its usual tempo.
pub fn all() -> Vec<Piece> {
    vec![
        cha_cha(),
        rumba(),
        samba(),
        tango(),
        jive(),
        quickstep(),
        viennese_waltz(),
        foxtrot(),
        disco(),
        reggae(),
        hip_hop(),
        drum_and_bass(),
    ]
}
