//! Speed of each analysis stage and of decoding, on a synthesized 3.5-minute song:
//! `cargo run --release -p onbeat-music [--features mp3] --example music_bench [RATE]
//! [--mp3 PATH] [--librosa-ms MS]`.
//!
//! `--mp3 PATH` keeps the song's MP3 (lame, 192 kbit/s) at PATH, for timing librosa on
//! the same file (scripts/music-measure does); `--librosa-ms MS` is librosa's `load` +
//! `beat_track` time on it, and the bench prints its ratio to onbeat's decode + analysis
//! (the issue asks for at most 1/3).
//!
//! Measured (load average 2.5-3 on the 2 shared cores: a fuzz run at nice 19 beside;
//! `scripts/music-measure /work/venvs-librosa /tmp/onbeat-music-eval`, librosa 0.11.0):
//! whole analysis 114 ms wall = 1848x real time, 164 ms CPU (1282x); on one thread
//! (`ONBEAT_THREADS=1`) 155 ms. The stages: decimation 28 ms wall (45 CPU), STFT + mel +
//! log 41 (73), local tempo 14, global tempo 7, DP and local score 9. MP3 decode 285 ms
//! wall (502 CPU); decode + analysis 406 ms wall against librosa's 1324 ms: 0.306 (the
//! issue asks at most 1/3). Before (session 6, same song): analysis 263 ms on one thread
//! (decimation 100 ms with two integer divisions per tap, the spectrogram 76 ms), MP3
//! decode 487 ms, decode + analysis 765 ms wall. Session 18 (a quieter machine, the
//! broadband flux added: 5 ms): whole analysis 58 ms wall (83 CPU), decode + analysis
//! 200 ms wall against librosa's 719 ms: 0.28. The figures move by up to half between
//! runs here.
//!
//! Each stage is timed alone, `REPS` times; the figures are the fastest run's CPU time
//! of the process, all threads (`getrusage`: on a shared machine wall time mostly
//! measures the other processes) and, beside it, the fastest wall time, each also as a
//! multiple of real time (audio seconds / analysis seconds). The decimation, the
//! spectrogram and MP3/Vorbis decoding use every core (`ONBEAT_THREADS=1` runs them on
//! one, for the comparison).
//! Decoding: the same song as 16-bit stereo WAV, and as FLAC / MP3 when `flac` / `lame`
//! are installed (scripts/install-music-tools) and the build can read them.

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use onbeat_music::{read_audio, stages, MusicParams};

const REPS: usize = 7;
const SECONDS: f64 = 210.0;

/// Fastest of `REPS` runs of `f`: ((CPU s, wall s), its last result).
fn best<T>(mut f: impl FnMut() -> T) -> ((f64, f64), T) {
    let (mut cpu, mut wall) = (f64::INFINITY, f64::INFINITY);
    let mut out = None;
    for _ in 0..REPS {
        let (c0, t0) = (common::cpu_seconds(), Instant::now());
        let r = std::hint::black_box(f());
        wall = wall.min(t0.elapsed().as_secs_f64());
        cpu = cpu.min(common::cpu_seconds() - c0);
        out = Some(r);
    }
    ((cpu, wall), out.expect("REPS > 0"))
}

fn row(name: &str, (cpu, wall): (f64, f64), audio_s: f64) {
    println!(
        "{name:<32} CPU {:>8.2} ms {:>8.0}x | wall {:>8.2} ms {:>8.0}x",
        1000.0 * cpu,
        audio_s / cpu,
        1000.0 * wall,
        audio_s / wall
    );
}

fn add(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 + b.0, a.1 + b.1)
}

fn main() {
    let mut rate: u32 = 44100;
    let mut keep_mp3: Option<std::path::PathBuf> = None;
    let mut librosa_ms: Option<f64> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--mp3" => keep_mp3 = Some(args.next().expect("--mp3 PATH").into()),
            "--librosa-ms" => {
                librosa_ms = Some(
                    args.next()
                        .and_then(|v| v.parse().ok())
                        .expect("--librosa-ms MS: milliseconds"),
                )
            }
            _ => rate = a.parse().expect("RATE: a sample rate in Hz"),
        }
    }
    let audio = common::song(rate, SECONDS, 0.02);
    let p = MusicParams::new().check().unwrap();
    println!("{SECONDS} s of synthesized music at {rate} Hz, fastest of {REPS} runs");

    let (t_dec, (x, r)) = best(|| stages::decimate(&audio.samples, rate as f64));
    row("decimation", t_dec, SECONDS);
    let (t_mel, (logmel, nb)) = best(|| stages::log_mel(&x, r));
    row("STFT + mel + log", t_mel, SECONDS);
    let (t_flux, _mean) = best(|| stages::flux(&logmel, nb));
    row("flux (mean: onset count, meter)", t_flux, SECONDS);
    let (t_broad, broadband) = best(|| stages::broadband_flux(&logmel, nb));
    row("broadband flux (median)", t_broad, SECONDS);
    let (t_tempo_env, tempo_env) = best(|| stages::tempo_flux(&logmel, nb));
    row("flux over 23 ms (the tempo's)", t_tempo_env, SECONDS);
    let (t_low_env, low) = best(|| stages::low_flux(&logmel, r));
    row("low-band flux (below 400 Hz)", t_low_env, SECONDS);
    let fps = onbeat_music::OnsetEnvelope::of(&audio).fps;
    let (t_glob, (bpm, _)) = best(|| stages::global_tempo(&tempo_env, fps, &p));
    row("global tempo (8 s tempogram)", t_glob, SECONDS);
    let (t_loc, periods) = best(|| stages::local_periods(&tempo_env, fps, bpm, &p));
    row("local tempo (4 s + Viterbi)", t_loc, SECONDS);
    let (t_score, local) = best(|| stages::local_score(&broadband, &periods));
    row("DP local score", t_score, SECONDS);
    let (t_dp, frames) = best(|| stages::beats(&local, &periods, &p));
    row("beat DP + trim", t_dp, SECONDS);
    let (t_sync, frames) = best(|| stages::on_the_low_band(frames.clone(), &low, &periods));
    row("check on the low band", t_sync, SECONDS);
    let sum = [
        t_mel,
        t_flux,
        t_broad,
        t_tempo_env,
        t_low_env,
        t_glob,
        t_loc,
        t_score,
        t_dp,
        t_sync,
    ]
    .into_iter()
    .fold(t_dec, add);
    row("sum of the stages", sum, SECONDS);
    let (t_all, res) = best(|| p.analyze(&audio).unwrap());
    row("whole analysis", t_all, SECONDS);
    println!(
        "{} beats ({} from the stages), {:.1} BPM",
        res.beat_times.len(),
        frames.len(),
        res.tempo_bpm
    );

    // Decoding: stereo, as songs are.
    let dir = common::scratch("bench");
    let stereo: Vec<f32> = audio.samples.iter().flat_map(|v| [*v, *v]).collect();
    let wav = dir.join("song.wav");
    common::wav::write_pcm16(&wav, &stereo, rate, 2);
    decode_row("decode WAV (16-bit stereo)", &wav);
    let flac = dir.join("song.flac");
    if encode("flac", &["-s", "-f", "-o", s(&flac), s(&wav)], &flac) {
        decode_row("decode FLAC", &flac);
    }
    let mp3 = dir.join("song.mp3");
    if encode("lame", &["--quiet", "-b", "192", s(&wav), s(&mp3)], &mp3) {
        if cfg!(feature = "mp3") {
            decode_row("decode MP3 (192 kbit/s)", &mp3);
            let (t, _) = best(|| p.analyze_file(&mp3).unwrap());
            row("MP3 decode + analysis", t, SECONDS);
            if let Some(ms) = librosa_ms {
                println!(
                    "librosa load + beat_track (wall, warm) {ms:.1} ms: onbeat's wall time is {:.3} of it (the issue asks <= 0.333)",
                    1000.0 * t.1 / ms
                );
            }
            if let Some(keep) = &keep_mp3 {
                std::fs::copy(&mp3, keep).expect("--mp3 PATH: writable");
                println!("MP3 kept at {}", keep.display());
            }
        } else {
            println!("decode MP3: skipped (build with --features mp3)");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn s(p: &Path) -> &str {
    p.to_str().expect("scratch paths are UTF-8")
}

fn encode(tool: &str, args: &[&str], out: &Path) -> bool {
    match Command::new(tool).args(args).status() {
        Ok(st) if st.success() && out.exists() => true,
        _ => {
            println!("{tool}: not installed or failed; its format is skipped (scripts/install-music-tools)");
            false
        }
    }
}

fn decode_row(name: &str, path: &Path) {
    let (t, a) = best(|| read_audio(path).unwrap());
    row(name, t, a.seconds());
}
