//! Decoding a sound file with symphonia into mono [`Audio`].
//!
//! WAV, FLAC and OGG/Vorbis are always compiled in; MP3 only with the crate's `mp3`
//! feature (so that the default build carries no MPEG decoder). Any sample rate and any
//! channel count are accepted: channels are mixed down by their mean, the rate is kept
//! (the onset front end scales its window to it instead of resampling).

use std::fs::File;
use std::path::Path;

use symphonia::core::codecs::audio::AudioDecoderOptions;
use symphonia::core::errors::Error as SymError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, TrackType};
use symphonia::core::io::{MediaSource, MediaSourceStream};
use symphonia::core::meta::MetadataOptions;

use crate::audio::Audio;
use crate::error::MusicError;

/// Extensions read as music (lower case). `mp3` is listed even without the feature, so
/// that an MP3 gets "compiled without MP3 support" rather than "not a music file".
pub const MUSIC_EXTENSIONS: &[&str] = &["wav", "wave", "flac", "ogg", "oga", "mp3"];

/// Whether `path`'s extension is one of [`MUSIC_EXTENSIONS`].
pub fn is_music_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| MUSIC_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
        .unwrap_or(false)
}

/// Decode `path` into mono audio.
pub fn read_audio(path: &Path) -> Result<Audio, MusicError> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if ext.as_deref() == Some("mp3") && !cfg!(feature = "mp3") {
        return Err(MusicError::Unsupported {
            path: name,
            reason: "this build has no MP3 decoder (enable onbeat-music's `mp3` feature), \
                     or convert the file to FLAC, OGG or WAV"
                .into(),
        });
    }
    let file = File::open(path).map_err(|e| MusicError::Unreadable {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    decode(Box::new(file), ext.as_deref(), name)
}

/// Decode a sound file held in memory into mono audio; `ext` (lower case, e.g. `"wav"`)
/// is the probe's hint, `name` is used in the errors. The same decoder as
/// [`read_audio`]: the fuzz harness feeds it generated and mutated files without a file
/// system round trip per input.
pub fn decode_audio_bytes(
    bytes: Vec<u8>,
    ext: Option<&str>,
    name: &str,
) -> Result<Audio, MusicError> {
    decode(Box::new(std::io::Cursor::new(bytes)), ext, name.to_string())
}

fn decode(
    source: Box<dyn MediaSource>,
    ext: Option<&str>,
    name: String,
) -> Result<Audio, MusicError> {
    let mss = MediaSourceStream::new(source, Default::default());
    let mut hint = Hint::new();
    if let Some(e) = ext {
        hint.with_extension(e);
    }
    let mut format = symphonia::default::get_probe()
        .probe(
            &hint,
            mss,
            FormatOptions::default(),
            MetadataOptions::default(),
        )
        .map_err(|e| MusicError::Unsupported {
            path: name.clone(),
            reason: describe(&e),
        })?;
    let track = format
        .default_track(TrackType::Audio)
        .ok_or_else(|| MusicError::Unsupported {
            path: name.clone(),
            reason: "it has no audio track".into(),
        })?;
    let track_id = track.id;
    let params = track
        .codec_params
        .as_ref()
        .and_then(|p| p.audio())
        .ok_or_else(|| MusicError::Unsupported {
            path: name.clone(),
            reason: "its audio track has no codec parameters".into(),
        })?
        .clone();
    let mut decoder = symphonia::default::get_codecs()
        .make_audio_decoder(&params, &AudioDecoderOptions::default())
        .map_err(|e| MusicError::Unsupported {
            path: name.clone(),
            reason: describe(&e),
        })?;
    let mut mono: Vec<f32> = Vec::new();
    let mut interleaved: Vec<f32> = Vec::new();
    let mut rate = params.sample_rate.unwrap_or(0);
    let mut channels = 0usize;
    loop {
        let packet = match format.next_packet() {
            Ok(Some(p)) => p,
            Ok(None) => break,
            // A truncated last packet ends the stream as a decoder would.
            Err(SymError::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(e) => {
                return Err(MusicError::Decode {
                    path: name,
                    reason: describe(&e),
                })
            }
        };
        if packet.track_id != track_id {
            continue;
        }
        let buf = match decoder.decode(&packet) {
            Ok(b) => b,
            // One corrupt packet is skipped, as players do; the rest still decodes.
            Err(SymError::DecodeError(_)) => continue,
            Err(e) => {
                return Err(MusicError::Decode {
                    path: name,
                    reason: describe(&e),
                })
            }
        };
        let spec = buf.spec();
        rate = spec.rate();
        let ch = spec.channels().count().max(1);
        channels = channels.max(ch);
        interleaved.resize(buf.samples_interleaved(), 0.0);
        buf.copy_to_slice_interleaved(&mut interleaved);
        let scale = 1.0 / ch as f32;
        mono.extend(
            interleaved
                .chunks_exact(ch)
                .map(|f| f.iter().sum::<f32>() * scale),
        );
    }
    if rate == 0 {
        return Err(MusicError::Decode {
            path: name,
            reason: "the stream states no sample rate".into(),
        });
    }
    let audio = Audio {
        samples: mono,
        rate,
        channels,
        source_name: name,
    };
    audio.check()?;
    Ok(audio)
}

fn describe(e: &SymError) -> String {
    match e {
        SymError::Unsupported(what) => format!("unsupported {what}"),
        SymError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "the file ends before its headers do (empty or truncated)".into()
        }
        other => other.to_string(),
    }
}
