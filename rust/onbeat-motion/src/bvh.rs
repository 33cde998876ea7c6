//! BVH reader.
//!
//! Accepts any channel set and rotation order per joint (channels are kept in file order;
//! a joint's rotation is the product of its per-axis rotations in channel order, as BVH
//! defines it), position channels on any joint, End Sites, LF / CRLF / CR / mixed line
//! endings, tabs or spaces, any units. The local translation of a joint with position
//! channels is its channel values (a component without a channel keeps its OFFSET value);
//! without them it is its OFFSET. Values are parsed straight from the bytes, one motion
//! line at a time, with no per-line allocation.

use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::MotionError;
use crate::euler::axis_rotation;
use crate::input::{file_name, read_file, LoadOptions};
use crate::lex::{is_blank, parse_f64, text, tokens, Lines, NumberError};
use crate::{ChannelKind, Joint, Motion, Pose, Skeleton};

impl ChannelKind {
    /// Parses a BVH channel name (case-insensitive, e.g. `Xrotation`).
    pub fn from_bvh(name: &str) -> Option<ChannelKind> {
        let all = [
            ("xposition", ChannelKind::Xposition),
            ("yposition", ChannelKind::Yposition),
            ("zposition", ChannelKind::Zposition),
            ("xrotation", ChannelKind::Xrotation),
            ("yrotation", ChannelKind::Yrotation),
            ("zrotation", ChannelKind::Zrotation),
        ];
        all.iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
            .map(|(_, c)| *c)
    }

    /// The BVH name of the channel.
    pub fn bvh_name(self) -> &'static str {
        match self {
            ChannelKind::Xposition => "Xposition",
            ChannelKind::Yposition => "Yposition",
            ChannelKind::Zposition => "Zposition",
            ChannelKind::Xrotation => "Xrotation",
            ChannelKind::Yrotation => "Yrotation",
            ChannelKind::Zrotation => "Zrotation",
        }
    }

    /// The coordinate axis (0 = X, 1 = Y, 2 = Z).
    pub fn axis(self) -> usize {
        match self {
            ChannelKind::Xposition | ChannelKind::Xrotation => 0,
            ChannelKind::Yposition | ChannelKind::Yrotation => 1,
            ChannelKind::Zposition | ChannelKind::Zrotation => 2,
        }
    }

    /// True for a rotation channel.
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            ChannelKind::Xrotation | ChannelKind::Yrotation | ChannelKind::Zrotation
        )
    }
}

/// Loads a BVH file. The frame rate comes from `Frame Time` unless
/// `options.input_fps` is given; the up axis is detected unless `options.up` is given.
pub fn load_bvh(path: &Path, options: &LoadOptions) -> Result<Motion, MotionError> {
    let data = read_file(path)?;
    parse_bvh(&data, &file_name(path), options)
}

/// A token with the line it is on.
#[derive(Clone, Copy)]
struct Tok<'a> {
    text: &'a [u8],
    line: usize,
}

/// Joint being built, with the line of its `{` (for brace messages) and whether its
/// OFFSET was seen.
struct Building {
    index: usize,
    open_line: usize,
    has_offset: bool,
}

/// Parses BVH text. `name` is used in messages and as the motion's name.
pub fn parse_bvh(data: &[u8], name: &str, options: &LoadOptions) -> Result<Motion, MotionError> {
    let input_fps = options.checked_fps(name)?;
    let mut lines = Lines::new(data);

    // The hierarchy is small: tokenize it up to MOTION.
    let mut toks: Vec<Tok> = Vec::new();
    let mut motion_line = None;
    for (line, content) in lines.by_ref() {
        let mut saw_motion = false;
        for t in tokens(content) {
            if t == b"MOTION" {
                saw_motion = true;
                break;
            }
            toks.push(Tok { text: t, line });
        }
        if saw_motion {
            motion_line = Some(line);
            break;
        }
    }
    let skeleton = parse_hierarchy(&toks, name, motion_line.unwrap_or(lines.line()))?;
    let Some(motion_line) = motion_line else {
        return Err(MotionError::syntax(
            name,
            lines.line(),
            "no MOTION section after the hierarchy",
        ));
    };

    // Header of the motion section.
    let (frames, frames_line) = header_value(&mut lines, name, b"Frames", motion_line)?;
    if !(frames >= 0.0 && frames.fract() == 0.0) {
        return Err(MotionError::syntax(
            name,
            frames_line,
            format!("Frames: {frames} is not a whole number of frames"),
        ));
    }
    let frames = frames as usize;
    let (frame_time, time_line) = header_value(&mut lines, name, b"Frame Time", frames_line)?;
    if frame_time <= 0.0 {
        return Err(MotionError::syntax(
            name,
            time_line,
            format!("Frame Time {frame_time} must be positive"),
        ));
    }
    if frames == 0 {
        return Err(MotionError::NoFrames {
            file: name.to_string(),
        });
    }
    let fps = input_fps.unwrap_or_else(|| snap_rate(1.0 / frame_time));

    let values = parse_frames(&mut lines, name, &skeleton, frames, data.len())?;
    let poses = build_poses(&skeleton, &values, frames);
    let mut motion = Motion {
        name: name.to_string(),
        skeleton,
        fps,
        up: crate::Axis::Y,
        poses,
    };
    motion.up = options.up.unwrap_or_else(|| crate::up::detect_up(&motion));
    Ok(motion)
}

/// Frame rates written as a rounded `Frame Time` (0.008333, .0083333, 0.016667) mean a
/// whole rate: snap to it when within 0.01 %, so that resampling to 30 fps from "120" is
/// the exact 4:1 decimation the data was made for.
fn snap_rate(fps: f64) -> f64 {
    let r = fps.round();
    if r > 0.0 && ((fps - r) / r).abs() < 1e-4 {
        r
    } else {
        fps
    }
}

fn number(tok: &[u8], name: &str, line: usize, context: &str) -> Result<f64, MotionError> {
    parse_f64(tok).map_err(|_| MotionError::BadNumber {
        file: name.to_string(),
        line,
        context: context.to_string(),
        token: text(tok),
    })
}

/// Reads a `Key: value` header line (`Frames: 12`, `Frame Time: 0.0083`), skipping blank
/// lines before it; the key is matched case-insensitively with any spacing.
fn header_value(
    lines: &mut Lines,
    name: &str,
    key: &[u8],
    after_line: usize,
) -> Result<(f64, usize), MotionError> {
    let key_text = String::from_utf8_lossy(key).into_owned();
    for (line, content) in lines.by_ref() {
        if is_blank(content) {
            continue;
        }
        let squeeze = |s: &[u8]| -> Vec<u8> {
            s.iter()
                .filter(|b| !b.is_ascii_whitespace())
                .map(|b| b.to_ascii_lowercase())
                .collect()
        };
        let flat = squeeze(content);
        let want = squeeze(key);
        let rest = flat
            .strip_prefix(want.as_slice())
            .and_then(|r| r.strip_prefix(b":"));
        let Some(rest) = rest else {
            return Err(MotionError::syntax(
                name,
                line,
                format!("expected '{key_text}:', found '{}'", text(content).trim()),
            ));
        };
        let v = number(rest, name, line, &key_text)?;
        return Ok((v, line));
    }
    Err(MotionError::syntax(
        name,
        after_line,
        format!("file ends before '{key_text}:'"),
    ))
}

fn parse_hierarchy(toks: &[Tok], name: &str, end_line: usize) -> Result<Skeleton, MotionError> {
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack: Vec<Building> = Vec::new();
    let mut i = 0;
    let next = |i: &mut usize, what: &str, line: usize| -> Result<Tok, MotionError> {
        let t = toks.get(*i).copied().ok_or_else(|| {
            MotionError::syntax(name, end_line.max(line), format!("file ends before {what}"))
        })?;
        *i += 1;
        Ok(t)
    };
    let expect_open = |i: &mut usize, line: usize| -> Result<usize, MotionError> {
        let t = next(i, "'{'", line)?;
        if t.text != b"{" {
            return Err(MotionError::syntax(
                name,
                t.line,
                format!("expected '{{', found '{}'", text(t.text)),
            ));
        }
        Ok(t.line)
    };
    let read_vec = |i: &mut usize, line: usize, what: &str| -> Result<Vector3<f64>, MotionError> {
        let mut v = Vector3::zeros();
        for k in 0..3 {
            let t = next(i, "the OFFSET values", line)?;
            v[k] = number(t.text, name, t.line, what)?;
        }
        Ok(v)
    };

    let first = next(&mut i, "HIERARCHY", 1)?;
    if !first.text.eq_ignore_ascii_case(b"HIERARCHY") {
        return Err(MotionError::syntax(
            name,
            first.line,
            format!("expected HIERARCHY, found '{}'", text(first.text)),
        ));
    }
    let mut last_line = first.line;
    while i < toks.len() {
        let t = toks[i];
        i += 1;
        last_line = t.line;
        match t.text {
            b"ROOT" | b"JOINT" => {
                let is_root = t.text == b"ROOT";
                if is_root && !joints.is_empty() {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        "a second ROOT: only one hierarchy per file is supported",
                    ));
                }
                if !is_root && stack.is_empty() {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        "JOINT outside of any ROOT or JOINT block",
                    ));
                }
                // The name: every token on the keyword's line (names may hold spaces).
                let mut parts: Vec<&[u8]> = Vec::new();
                while i < toks.len() && toks[i].line == t.line && toks[i].text != b"{" {
                    parts.push(toks[i].text);
                    i += 1;
                }
                if parts.is_empty() {
                    return Err(MotionError::syntax(name, t.line, "joint without a name"));
                }
                let joint_name = parts.iter().map(|p| text(p)).collect::<Vec<_>>().join(" ");
                let open_line = expect_open(&mut i, t.line)?;
                joints.push(Joint {
                    name: joint_name,
                    parent: stack.last().map(|b| b.index),
                    offset: Vector3::zeros(),
                    channels: Vec::new(),
                    end_site: None,
                });
                stack.push(Building {
                    index: joints.len() - 1,
                    open_line,
                    has_offset: false,
                });
            }
            b"End" => {
                let site = next(&mut i, "'Site'", t.line)?;
                let Some(top) = stack.last() else {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        "End Site outside of a joint",
                    ));
                };
                let owner = joints[top.index].name.clone();
                if !site.text.eq_ignore_ascii_case(b"Site") {
                    return Err(MotionError::syntax(
                        name,
                        site.line,
                        format!("expected 'End Site', found 'End {}'", text(site.text)),
                    ));
                }
                let open_line = expect_open(&mut i, site.line)?;
                let kw = next(&mut i, "the End Site OFFSET", open_line)?;
                if kw.text != b"OFFSET" {
                    return Err(MotionError::syntax(
                        name,
                        kw.line,
                        format!(
                            "joint {owner}: End Site: expected OFFSET, found '{}'",
                            text(kw.text)
                        ),
                    ));
                }
                let v = read_vec(&mut i, kw.line, &format!("joint {owner} End Site OFFSET"))?;
                let close = next(&mut i, "'}'", kw.line)?;
                if close.text != b"}" {
                    return Err(MotionError::UnbalancedBraces {
                        file: name.to_string(),
                        line: close.line,
                        message: format!(
                            "End Site of joint {owner} opened at line {open_line} is not closed (found '{}')",
                            text(close.text)
                        ),
                    });
                }
                let index = top.index;
                joints[index].end_site = Some(v);
            }
            b"OFFSET" => {
                let Some(top) = stack.last_mut() else {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        "OFFSET outside of a joint",
                    ));
                };
                let owner = joints[top.index].name.clone();
                let v = read_vec(&mut i, t.line, &format!("joint {owner} OFFSET"))?;
                top.has_offset = true;
                joints[top.index].offset = v;
            }
            b"CHANNELS" => {
                let Some(top) = stack.last() else {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        "CHANNELS outside of a joint",
                    ));
                };
                let index = top.index;
                let owner = joints[index].name.clone();
                let n_tok = next(&mut i, "the channel count", t.line)?;
                let n = number(
                    n_tok.text,
                    name,
                    n_tok.line,
                    &format!("joint {owner} channel count"),
                )?;
                if !(n >= 0.0 && n.fract() == 0.0 && n <= 64.0) {
                    return Err(MotionError::syntax(
                        name,
                        n_tok.line,
                        format!("joint {owner}: bad channel count {n}"),
                    ));
                }
                let mut channels = Vec::with_capacity(n as usize);
                for _ in 0..n as usize {
                    let c = next(&mut i, "the channel names", n_tok.line)?;
                    let s = text(c.text);
                    let kind =
                        ChannelKind::from_bvh(&s).ok_or_else(|| MotionError::UnknownChannel {
                            file: name.to_string(),
                            line: c.line,
                            joint: owner.clone(),
                            name: s.clone(),
                        })?;
                    if channels.contains(&kind) {
                        return Err(MotionError::UnknownRotationOrder {
                            file: name.to_string(),
                            line: c.line,
                            joint: format!("joint {owner}"),
                            order: format!("channel {s} repeated"),
                        });
                    }
                    channels.push(kind);
                }
                joints[index].channels = channels;
            }
            b"}" => {
                let Some(done) = stack.pop() else {
                    return Err(MotionError::UnbalancedBraces {
                        file: name.to_string(),
                        line: t.line,
                        message: "'}' without a matching '{'".to_string(),
                    });
                };
                if !done.has_offset {
                    return Err(MotionError::syntax(
                        name,
                        t.line,
                        format!("joint {} has no OFFSET", joints[done.index].name),
                    ));
                }
            }
            b"{" => {
                return Err(MotionError::UnbalancedBraces {
                    file: name.to_string(),
                    line: t.line,
                    message: "'{' that opens no joint".to_string(),
                });
            }
            other => {
                return Err(MotionError::syntax(
                    name,
                    t.line,
                    format!("unexpected '{}' in the hierarchy", text(other)),
                ));
            }
        }
    }
    if let Some(open) = stack.last() {
        return Err(MotionError::UnbalancedBraces {
            file: name.to_string(),
            line: end_line.max(last_line),
            message: format!(
                "joint {} opened at line {} is not closed before MOTION",
                joints[open.index].name, open.open_line
            ),
        });
    }
    if joints.is_empty() {
        return Err(MotionError::syntax(
            name,
            last_line,
            "the hierarchy has no ROOT",
        ));
    }
    Ok(Skeleton { joints })
}

/// Reads `frames` motion lines of `channels` values each into one frame-major buffer.
fn parse_frames(
    lines: &mut Lines,
    name: &str,
    skeleton: &Skeleton,
    frames: usize,
    file_len: usize,
) -> Result<Vec<f64>, MotionError> {
    let channels: usize = skeleton.joints.iter().map(|j| j.channels.len()).sum();
    // A lying `Frames:` header must not make us allocate more than the file can hold
    // (every value takes at least two bytes).
    let mut values = Vec::with_capacity(frames.saturating_mul(channels).min(file_len / 2 + 1));
    let mut frame = 0;
    let mut last_line = lines.line();
    for (line, content) in lines.by_ref() {
        if is_blank(content) {
            continue;
        }
        last_line = line;
        if frame == frames {
            return Err(MotionError::syntax(
                name,
                line,
                format!("more motion lines than the {frames} frames the header announces"),
            ));
        }
        let start = values.len();
        for tok in tokens(content) {
            match parse_f64(tok) {
                Ok(v) => values.push(v),
                Err(e) => {
                    let k = values.len() - start;
                    return Err(bad_value(name, line, frame, k, channels, skeleton, tok, e));
                }
            }
        }
        let got = values.len() - start;
        if got != channels {
            return Err(MotionError::ValueCount {
                file: name.to_string(),
                line,
                frame,
                expected: channels,
                got,
            });
        }
        frame += 1;
    }
    if frame < frames {
        return Err(MotionError::Truncated {
            file: name.to_string(),
            line: last_line,
            expected: frames,
            got: frame,
        });
    }
    Ok(values)
}

/// The error for value `k` of a frame line: names the joint and channel it belongs to.
#[allow(clippy::too_many_arguments)]
fn bad_value(
    name: &str,
    line: usize,
    frame: usize,
    k: usize,
    channels: usize,
    skeleton: &Skeleton,
    tok: &[u8],
    _why: NumberError,
) -> MotionError {
    let mut context = format!("frame {frame}, value {}", k + 1);
    if k < channels {
        let mut n = k;
        for j in &skeleton.joints {
            if n < j.channels.len() {
                context = format!(
                    "frame {frame}, joint {} {}",
                    j.name,
                    j.channels[n].bvh_name()
                );
                break;
            }
            n -= j.channels.len();
        }
    }
    MotionError::BadNumber {
        file: name.to_string(),
        line,
        context,
        token: text(tok),
    }
}

/// Local translations and rotations of every frame from the channel values.
fn build_poses(skeleton: &Skeleton, values: &[f64], frames: usize) -> Vec<Pose> {
    let channels: usize = skeleton.joints.iter().map(|j| j.channels.len()).sum();
    let mut poses = Vec::with_capacity(frames);
    for f in 0..frames {
        let row = &values[f * channels..(f + 1) * channels];
        let mut translations = Vec::with_capacity(skeleton.len());
        let mut rotations = Vec::with_capacity(skeleton.len());
        let mut k = 0;
        for joint in &skeleton.joints {
            let mut t = joint.offset;
            let mut r = UnitQuaternion::identity();
            for &c in &joint.channels {
                let v = row[k];
                k += 1;
                if c.is_rotation() {
                    r *= axis_rotation(c.axis(), v.to_radians());
                } else {
                    t[c.axis()] = v;
                }
            }
            translations.push(t);
            rotations.push(r);
        }
        poses.push(Pose {
            translations,
            rotations,
        });
    }
    poses
}
