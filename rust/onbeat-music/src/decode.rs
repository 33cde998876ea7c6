//! Decoding a sound file with symphonia into mono [`Audio`].
//!
//! WAV, AIFF, FLAC, OGG/Vorbis and Opus (in Ogg, by `opus.rs`) are always compiled in;
//! MP3 only with the crate's `mp3` feature (so that the default build of the crate
//! carries no MPEG decoder; the CLI and the Python binding turn it on). Any sample rate
//! and any channel count are accepted: channels are mixed down by their mean, the rate
//! is kept (the onset front end scales its window to it instead of resampling).
//!
//! Other common audio files (AAC/M4A, WebM, WMA, ...) are recognised by their extension
//! and refused with the list of formats this build reads, rather than being taken for a
//! motion or a beats file: the add-on converts them with Blender's own decoder first.

use std::fs::File;
use std::path::Path;

use symphonia::core::audio::{Audio as _, GenericAudioBufferRef};
use symphonia::core::codecs::audio::well_known::{CODEC_ID_MP3, CODEC_ID_OPUS, CODEC_ID_VORBIS};
use symphonia::core::codecs::audio::{AudioCodecParameters, AudioDecoder, AudioDecoderOptions};
use symphonia::core::errors::Error as SymError;
use symphonia::core::formats::probe::Hint;
use symphonia::core::formats::{FormatOptions, FormatReader, TrackType};
use symphonia::core::io::{MediaSource, MediaSourceStream};
use symphonia::core::meta::MetadataOptions;
use symphonia::core::packet::Packet;

use crate::audio::Audio;
use crate::error::MusicError;

/// Extensions this build decodes (lower case).
const DECODED: &[&str] = &["wav", "wave", "aif", "aiff", "flac", "ogg", "oga", "opus"];

/// Extensions of audio files this build does not decode (lower case). `mp3` is one of
/// them without the `mp3` feature, so that an MP3 gets "this build has no MP3 decoder"
/// rather than "not a music file".
const NOT_DECODED: &[&str] = &[
    "m4a", "aac", "mp4", "m4b", "alac", "caf", "weba", "webm", "mka", "wma", "ac3", "mp2", "amr",
    "aifc",
];

/// Extensions read as music (lower case): those this build decodes, MP3 among them with
/// the `mp3` feature.
pub fn music_extensions() -> Vec<&'static str> {
    let mut out = DECODED.to_vec();
    if cfg!(feature = "mp3") {
        out.push("mp3");
    }
    out
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

/// Whether `ext` (lower case) names a sound file, decoded by this build or not.
fn is_sound_extension(ext: &str) -> bool {
    DECODED.contains(&ext) || ext == "mp3" || NOT_DECODED.contains(&ext)
}

/// Whether `path`'s extension names a sound file: one this build decodes
/// ([`music_extensions`]) or another common audio format, which [`read_audio`] refuses
/// with a clear message.
pub fn is_music_path(path: &Path) -> bool {
    extension(path).is_some_and(|e| is_sound_extension(&e))
}

/// Decode `path` into mono audio.
pub fn read_audio(path: &Path) -> Result<Audio, MusicError> {
    let name = path.display().to_string();
    let ext = extension(path);
    if let Some(e) = ext.as_deref() {
        if is_sound_extension(e) && !music_extensions().contains(&e) {
            let what = if e == "mp3" {
                "this build has no MP3 decoder (enable onbeat-music's `mp3` feature)".to_string()
            } else {
                format!("`.{e}` files are not decoded")
            };
            return Err(MusicError::Unsupported {
                path: name,
                reason: format!(
                    "{what}: convert it to one of {}",
                    music_extensions().join(", ")
                ),
            });
        }
    }
    let file = File::open(path).map_err(|e| MusicError::Unreadable {
        path: name.clone(),
        reason: e.to_string(),
    })?;
    decode(Box::new(file), ext.as_deref(), name, 0)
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
    decode(
        Box::new(std::io::Cursor::new(bytes)),
        ext,
        name.to_string(),
        0,
    )
}

/// [`decode_audio_bytes`] with MP3 and Vorbis decoded on `threads` threads (0: one per
/// core, as everywhere), for the test that one thread and several give the same samples.
#[doc(hidden)]
pub fn decode_audio_bytes_on(
    bytes: Vec<u8>,
    ext: Option<&str>,
    name: &str,
    threads: usize,
) -> Result<Audio, MusicError> {
    decode(
        Box::new(std::io::Cursor::new(bytes)),
        ext,
        name.to_string(),
        threads,
    )
}

fn decode(
    source: Box<dyn MediaSource>,
    ext: Option<&str>,
    name: String,
    threads: usize,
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
    let parallel = matches!(params.codec, CODEC_ID_MP3 | CODEC_ID_VORBIS);
    let mixed = if params.codec == CODEC_ID_OPUS {
        let packets = read_packets(&mut *format, track_id, &name)?;
        let (mono, channels) = crate::opus::decode(params.extra_data.as_deref(), &packets, &name)?;
        Mixer {
            mono,
            rate: Some(crate::opus::RATE),
            channels,
            ..Mixer::default()
        }
    } else if parallel {
        let packets = read_packets(&mut *format, track_id, &name)?;
        decode_in_pieces(&params, &packets, &name, threads)?
    } else {
        let mut decoder = make_decoder(&params, &name)?;
        let mut mixer = Mixer::default();
        while let Some(packet) = next_packet(&mut *format, &name)? {
            if packet.track_id == track_id {
                decode_packet(&mut *decoder, &packet, &mut mixer, &name)?;
            }
        }
        mixer
    };
    let rate = mixed.rate.or(params.sample_rate).unwrap_or(0);
    if rate == 0 {
        return Err(MusicError::Decode {
            path: name,
            reason: "the stream states no sample rate".into(),
        });
    }
    let audio = Audio {
        samples: mixed.mono,
        rate,
        channels: mixed.channels,
        source_name: name,
    };
    audio.check()?;
    Ok(audio)
}

/// Packets decoded and thrown away before a piece's own ones ([`decode_in_pieces`]): the
/// decoder's state must be the one the sequential decoding has there. An MP3 frame may
/// take its main data from up to 511 bytes of the frames before it (the bit reservoir:
/// 5 frames at the lowest bit rate, 32 kbit/s at 44.1 kHz) and overlaps the previous
/// granule; a Vorbis packet overlaps the previous one. Ten packets cover both with room.
const WARM_UP_PACKETS: usize = 10;

/// Decodes the packets of a lossy stream (MP3, Vorbis) on the cores: the packet list is
/// cut into one contiguous piece per thread, and each thread's own decoder first decodes
/// the [`WARM_UP_PACKETS`] before its piece, discarding them. The samples equal the
/// sequential decoding's to the bit (a test checks it on MP3 and Vorbis); the packets in
/// memory are the compressed file's size, a tenth of the decoded audio's. MP3 decoding
/// was two thirds of `analyze_file` on a song (issue 10).
fn decode_in_pieces(
    params: &AudioCodecParameters,
    packets: &[Packet],
    name: &str,
    threads: usize,
) -> Result<Mixer, MusicError> {
    // A packet decodes to about a thousand samples: the split's threshold in samples.
    let threads = match threads {
        0 => crate::split::threads_for(packets.len() * 1000),
        n => n,
    }
    .min(packets.len().max(1));
    let per = packets.len().div_ceil(threads.max(1)).max(1);
    let piece = |k: usize| -> Result<Mixer, MusicError> {
        let (first, end) = (k * per, ((k + 1) * per).min(packets.len()));
        let mut decoder = make_decoder(params, name)?;
        let mut scratch = Mixer::default();
        for packet in &packets[first.saturating_sub(WARM_UP_PACKETS)..first] {
            decode_packet(&mut *decoder, packet, &mut scratch, name)?;
        }
        let mut mixer = Mixer::default();
        for packet in &packets[first..end] {
            decode_packet(&mut *decoder, packet, &mut mixer, name)?;
        }
        Ok(mixer)
    };
    let pieces: Vec<Result<Mixer, MusicError>> = if threads <= 1 {
        vec![piece(0)]
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = (1..threads)
                .map(|k| scope.spawn(move || piece(k)))
                .collect();
            let mut all = vec![piece(0)];
            all.extend(handles.into_iter().map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(MusicError::Decode {
                        path: name.to_string(),
                        reason: "the decoder failed inside".into(),
                    })
                })
            }));
            all
        })
    };
    let mut whole = Mixer::default();
    for p in pieces {
        whole.append(p?);
    }
    Ok(whole)
}

/// Every packet of track `track_id`, in order.
fn read_packets(
    format: &mut dyn FormatReader,
    track_id: u32,
    name: &str,
) -> Result<Vec<Packet>, MusicError> {
    let mut packets = Vec::new();
    while let Some(packet) = next_packet(format, name)? {
        if packet.track_id == track_id {
            packets.push(packet);
        }
    }
    Ok(packets)
}

/// The next packet; `None` at the end of the stream, or at a truncated last packet (the
/// stream ends there, as a player's would).
fn next_packet(format: &mut dyn FormatReader, name: &str) -> Result<Option<Packet>, MusicError> {
    match format.next_packet() {
        Ok(p) => Ok(p),
        Err(SymError::IoError(e)) if e.kind() == std::io::ErrorKind::UnexpectedEof => Ok(None),
        Err(e) => Err(MusicError::Decode {
            path: name.to_string(),
            reason: describe(&e),
        }),
    }
}

fn make_decoder(
    params: &AudioCodecParameters,
    name: &str,
) -> Result<Box<dyn AudioDecoder>, MusicError> {
    symphonia::default::get_codecs()
        .make_audio_decoder(params, &AudioDecoderOptions::default())
        .map_err(|e| MusicError::Unsupported {
            path: name.to_string(),
            reason: describe(&e),
        })
}

/// Decodes one packet into `mixer`. One corrupt packet is skipped, as players do; the
/// rest still decodes.
fn decode_packet(
    decoder: &mut dyn AudioDecoder,
    packet: &Packet,
    mixer: &mut Mixer,
    name: &str,
) -> Result<(), MusicError> {
    match decoder.decode(packet) {
        Ok(buf) => {
            mixer.push(&buf);
            Ok(())
        }
        Err(SymError::DecodeError(_)) => Ok(()),
        Err(e) => Err(MusicError::Decode {
            path: name.to_string(),
            reason: describe(&e),
        }),
    }
}

/// Decoded audio mixed down to mono as it comes: the mean of the channels per frame.
#[derive(Default)]
struct Mixer {
    mono: Vec<f32>,
    interleaved: Vec<f32>,
    /// The rate of the last buffer (a stream states it per buffer).
    rate: Option<u32>,
    /// The most channels any buffer had.
    channels: usize,
}

impl Mixer {
    fn push(&mut self, buf: &GenericAudioBufferRef<'_>) {
        let spec = buf.spec();
        self.rate = Some(spec.rate());
        let ch = spec.channels().count().max(1);
        self.channels = self.channels.max(ch);
        let scale = 1.0 / ch as f32;
        if let GenericAudioBufferRef::F32(b) = buf {
            // The lossy decoders' planar f32, mixed from the planes: no interleaved copy
            // (the same sums, channel by channel, as the interleaved path's).
            let planes: Vec<&[f32]> = (0..b.num_planes()).filter_map(|c| b.plane(c)).collect();
            if planes.len() == ch {
                let start = self.mono.len();
                self.mono.extend_from_slice(planes[0]);
                for plane in &planes[1..] {
                    for (m, v) in self.mono[start..].iter_mut().zip(*plane) {
                        *m += v;
                    }
                }
                for m in &mut self.mono[start..] {
                    *m *= scale;
                }
                return;
            }
        }
        self.interleaved.resize(buf.samples_interleaved(), 0.0);
        buf.copy_to_slice_interleaved(&mut self.interleaved);
        self.mono.extend(
            self.interleaved
                .chunks_exact(ch)
                .map(|f| f.iter().sum::<f32>() * scale),
        );
    }

    /// The samples of `next`, which follows this one.
    fn append(&mut self, next: Mixer) {
        self.mono.extend_from_slice(&next.mono);
        self.rate = next.rate.or(self.rate);
        self.channels = self.channels.max(next.channels);
    }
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
