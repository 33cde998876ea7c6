//! Ogg Opus: symphonia demuxes the file (its Ogg mapping hands over the Opus header as
//! the track's extra data), and `opus-rs` decodes the packets.
//!
//! Why a second decoder crate: symphonia has no Opus decoder, and Opus is what many
//! downloaded songs and game soundtracks are (`.opus`, and `.ogg` files holding Opus).
//! `opus-rs` is a Rust port of libopus 1.6 with no C library (BSD-3-Clause), so the
//! wheel stays self-contained. The other pure-Rust decoder, `opus-decoder` 0.1, gave
//! the same beats but took 140 s for a 3-minute song (this one 1 s). Both are young, so
//! the decoding runs behind `catch_unwind`: a fault inside it becomes a decode error
//! naming the file, never a panic in the caller (the add-on's Blender).
//!
//! Opus always decodes at 48 kHz. The encoder's look-ahead at the start (the header's
//! pre-skip) is dropped, as players do, and so is any padding the demuxer marks at the
//! end (`trim_end`). The samples match libopus's (through libsndfile) to a correlation
//! of 0.9999996 on a 3-minute stereo soundtrack (warzone2100's menu.opus), with the same
//! length. Mono and stereo streams (channel mapping family 0, nearly every music file)
//! are decoded; multichannel ones are refused by name.

use std::panic::{catch_unwind, AssertUnwindSafe};

use opus_rs::OpusDecoder;
use symphonia::core::packet::Packet;

use crate::error::MusicError;

/// The rate every Opus stream decodes at.
pub const RATE: u32 = 48_000;

/// The longest Opus frame, samples per channel at [`RATE`] (120 ms).
const MAX_FRAME: usize = 5760;

/// What the Opus identification header says.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Head {
    channels: usize,
    /// Samples (per channel, at 48 kHz) of encoder look-ahead at the start.
    pre_skip: usize,
    family: u8,
}

/// Parses the "OpusHead" packet (RFC 7845, section 5.1).
fn parse_head(bytes: &[u8]) -> Result<Head, String> {
    if bytes.len() < 19 || &bytes[..8] != b"OpusHead" {
        return Err("its Opus header is missing or shorter than 19 bytes".into());
    }
    let version = bytes[8];
    if version >> 4 != 0 {
        return Err(format!(
            "Opus header version {version} is not one this build reads"
        ));
    }
    Ok(Head {
        channels: bytes[9] as usize,
        pre_skip: u16::from_le_bytes([bytes[10], bytes[11]]) as usize,
        family: bytes[18],
    })
}

/// Decodes `packets` (the Opus track's, in order) with the header `head_bytes` into mono
/// samples at [`RATE`] and the stream's channel count. A packet the decoder rejects is
/// skipped, as with the other lossy formats.
pub fn decode(
    head_bytes: Option<&[u8]>,
    packets: &[Packet],
    name: &str,
) -> Result<(Vec<f32>, usize), MusicError> {
    let fail = |reason: String| MusicError::Decode {
        path: name.to_string(),
        reason,
    };
    let head = parse_head(head_bytes.unwrap_or_default()).map_err(fail)?;
    if head.family != 0 || !(1..=2).contains(&head.channels) {
        return Err(MusicError::Unsupported {
            path: name.to_string(),
            reason: format!(
                "multichannel Opus ({} channels, mapping family {}) is not decoded: convert \
                 it to stereo",
                head.channels, head.family
            ),
        });
    }
    let ch = head.channels;
    let run = || -> Result<Vec<f32>, MusicError> {
        let mut decoder = OpusDecoder::new(RATE as i32, ch)
            .map_err(|e| fail(format!("the Opus decoder refused the stream: {e}")))?;
        let mut frame = vec![0.0f32; MAX_FRAME * ch];
        let mut mono = Vec::new();
        let scale = 1.0 / ch as f32;
        for packet in packets {
            let Ok(n) = decoder.decode(&packet.data, MAX_FRAME, &mut frame) else {
                continue;
            };
            let end = n.saturating_sub(packet.trim_end.get() as usize);
            mono.extend(
                frame[..end * ch]
                    .chunks_exact(ch)
                    .map(|f| f.iter().sum::<f32>() * scale),
            );
        }
        Ok(mono)
    };
    let mut mono = catch_unwind(AssertUnwindSafe(run))
        .map_err(|_| fail("the Opus decoder failed inside".into()))??;
    mono.drain(..head.pre_skip.min(mono.len()));
    Ok((mono, ch))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head(channels: u8, pre_skip: u16, family: u8) -> Vec<u8> {
        let mut h = b"OpusHead".to_vec();
        h.push(1);
        h.push(channels);
        h.extend_from_slice(&pre_skip.to_le_bytes());
        h.extend_from_slice(&48_000u32.to_le_bytes());
        h.extend_from_slice(&0i16.to_le_bytes());
        h.push(family);
        h
    }

    #[test]
    fn the_header_gives_channels_pre_skip_and_family() {
        let h = parse_head(&head(2, 312, 0)).unwrap();
        assert_eq!(
            h,
            Head {
                channels: 2,
                pre_skip: 312,
                family: 0
            }
        );
    }

    #[test]
    fn a_short_or_foreign_header_is_refused_by_name() {
        assert!(parse_head(b"OpusHead").unwrap_err().contains("19 bytes"));
        let mut h = head(2, 0, 0);
        h[..8].copy_from_slice(b"OpusTags");
        assert!(parse_head(&h).is_err());
        let mut h = head(2, 0, 0);
        h[8] = 0x10;
        assert!(parse_head(&h).unwrap_err().contains("version 16"));
    }

    #[test]
    fn multichannel_streams_are_refused_with_what_to_do() {
        let e = decode(Some(&head(6, 0, 1)), &[], "surround.opus").unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("surround.opus") && text.contains("6 channels"),
            "{text}"
        );
    }
}
