//! BVH writer.
//!
//! Writes the motion's own skeleton with every joint's channels in their original order;
//! Euler angles are recovered from the rotations for that order and kept continuous from
//! frame to frame (no 360 degree jumps, no branch flips), so the curves can be edited.
//! The layout is the plain one every importer reads, Blender's included: one keyword per
//! line, `{` on its own line, `CHANNELS` right after `OFFSET`, one frame per line.
//!
//! What the channels cannot carry is not written: a rotation on a joint without rotation
//! channels, or a translation other than the OFFSET on a joint without position channels.
//! Motions read from BVH or ASF/AMC always fit their channels.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use crate::euler::decompose;
use crate::{Motion, MotionError};

/// Writes `motion` as BVH to `path`.
pub fn save_bvh(motion: &Motion, path: &Path) -> Result<(), MotionError> {
    let file = std::fs::File::create(path).map_err(|e| MotionError::io(path, e))?;
    let mut out = std::io::BufWriter::new(file);
    write_bvh(motion, &mut out).map_err(|e| match e {
        MotionError::Io { source, .. } => MotionError::io(path, source),
        other => other,
    })?;
    out.flush().map_err(|e| MotionError::io(path, e))
}

/// Appends a number with up to 7 decimals, trailing zeros removed: 1e-7 degrees and
/// 1e-7 length units keep FK positions within 1e-6 of the original for any real rig.
fn push_num(buf: &mut String, v: f64) {
    let start = buf.len();
    let _ = write!(buf, "{v:.7}");
    if buf[start..].contains('.') {
        while buf.ends_with('0') {
            buf.pop();
        }
        if buf.ends_with('.') {
            buf.pop();
        }
    }
    if &buf[start..] == "-0" {
        buf.truncate(start);
        buf.push('0');
    }
}

/// Writes `motion` as BVH. Fails on a motion that does not validate, on a joint whose
/// channels repeat an axis, and on I/O errors.
pub fn write_bvh(motion: &Motion, out: &mut impl Write) -> Result<(), MotionError> {
    motion.validate()?;
    let io = |e: std::io::Error| MotionError::io(motion.name.clone(), e);
    let sk = &motion.skeleton;
    for j in &sk.joints {
        for (k, c) in j.channels.iter().enumerate() {
            if j.channels[..k].contains(c) {
                return Err(MotionError::invalid(
                    &motion.name,
                    format!("joint {}: channel {} repeated", j.name, c.bvh_name()),
                ));
            }
        }
    }

    // Hierarchy, depth first (parents come before children, so children lists in index
    // order give the file order back).
    let n = sk.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (j, joint) in sk.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    let mut text = String::with_capacity(64 * n);
    text.push_str("HIERARCHY\n");
    // (joint, depth, is_close)
    let mut stack: Vec<(usize, usize, bool)> = vec![(0, 0, false)];
    while let Some((j, depth, close)) = stack.pop() {
        let pad = "\t".repeat(depth);
        let joint = &sk.joints[j];
        if close {
            if let Some(site) = joint.end_site {
                let _ = writeln!(text, "{pad}\tEnd Site\n{pad}\t{{");
                let _ = write!(text, "{pad}\t\tOFFSET");
                for k in 0..3 {
                    text.push(' ');
                    push_num(&mut text, site[k]);
                }
                let _ = writeln!(text, "\n{pad}\t}}");
            }
            let _ = writeln!(text, "{pad}}}");
            continue;
        }
        let kw = if j == 0 { "ROOT" } else { "JOINT" };
        let _ = writeln!(text, "{pad}{kw} {}\n{pad}{{", joint.name);
        let _ = write!(text, "{pad}\tOFFSET");
        for k in 0..3 {
            text.push(' ');
            push_num(&mut text, joint.offset[k]);
        }
        let _ = write!(text, "\n{pad}\tCHANNELS {}", joint.channels.len());
        for c in &joint.channels {
            text.push(' ');
            text.push_str(c.bvh_name());
        }
        text.push('\n');
        stack.push((j, depth, true));
        for &c in children[j].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
    let _ = writeln!(
        text,
        "MOTION\nFrames: {}\nFrame Time: {}",
        motion.frames(),
        1.0 / motion.fps
    );
    out.write_all(text.as_bytes()).map_err(io)?;

    // Motion: per joint, its rotation axes and the last frame's angles (radians).
    let rot_axes: Vec<Vec<usize>> = sk
        .joints
        .iter()
        .map(|j| {
            j.channels
                .iter()
                .filter(|c| c.is_rotation())
                .map(|c| c.axis())
                .collect()
        })
        .collect();
    let mut previous: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut line = String::with_capacity(16 * 6 * n);
    for pose in &motion.poses {
        line.clear();
        for (j, joint) in sk.joints.iter().enumerate() {
            let angles = decompose(&pose.rotations[j], &rot_axes[j], previous[j].as_deref());
            let mut r = 0;
            for c in &joint.channels {
                if !line.is_empty() {
                    line.push(' ');
                }
                let v = if c.is_rotation() {
                    r += 1;
                    angles[r - 1].to_degrees()
                } else {
                    pose.translations[j][c.axis()]
                };
                push_num(&mut line, v);
            }
            previous[j] = Some(angles);
        }
        line.push('\n');
        out.write_all(line.as_bytes()).map_err(io)?;
    }
    Ok(())
}
