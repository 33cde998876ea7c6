//! AMC reader (Acclaim motion, as CMU distributes it) and its conversion to the shared
//! model.
//!
//! One model joint per ASF bone plus the root, each placed at its bone's START: the
//! offset of a joint is its parent's bone vector (`direction * length`, zero for children
//! of the root), and its local rotation is `C_b * M_b * C_b^-1` (C the bone's axis frame,
//! M the AMC rotation). FK through the model then reproduces the usual ASF FK
//! `W_b = W_p C_b M_b C_b^-1`, `end_b = start_b + W_b dir_b len_b`. Leaf bones get their
//! bone vector as end site. The channels given to ASF joints (root: positions and
//! `Zrotation Yrotation Xrotation`; bones: `Zrotation Yrotation Xrotation`) are the ones a
//! BVH writer uses; they cover every dof set.
//!
//! M from the values of dofs `d1 d2 d3` (e.g. `rx ry rz`) is the rotation about d1 first,
//! then d2, then d3 in the parent-fixed frame: `R_d3 * R_d2 * R_d1` on column vectors,
//! which is what CMU's own converters and the GPDM oracle data use.

use std::path::{Path, PathBuf};

use nalgebra::{UnitQuaternion, Vector3};

use crate::asf::{parse_asf, Asf};
use crate::error::MotionError;
use crate::input::{file_name, read_file, LoadOptions};
use crate::lex::{parse_f64, text, tokens, Lines};
use crate::{Axis, ChannelKind, Joint, Motion, Pose, Skeleton};

/// CMU's native capture rate, the default for AMC files (which carry no rate).
pub const DEFAULT_AMC_FPS: f64 = 120.0;

/// Candidate ASF paths for an AMC file, in the order they are tried: the stem
/// (`lambada.amc` -> `lambada.asf`), the stem up to the first `_` (`02_01.amc` ->
/// `02.asf`), and the stem without trailing digits (`charleston1.amc` ->
/// `charleston.asf`), each beside the AMC file.
pub fn asf_candidates(amc: &Path) -> Vec<PathBuf> {
    let dir = amc.parent().unwrap_or_else(|| Path::new(""));
    let stem = amc
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut stems = vec![stem.clone()];
    if let Some((head, _)) = stem.split_once('_') {
        stems.push(head.to_string());
    }
    let stripped = stem.trim_end_matches(|c: char| c.is_ascii_digit());
    stems.push(stripped.trim_end_matches(['_', '-', ' ']).to_string());
    let mut out: Vec<PathBuf> = Vec::new();
    for s in stems {
        if s.is_empty() {
            continue;
        }
        for ext in ["asf", "ASF"] {
            let p = dir.join(format!("{s}.{ext}"));
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    out
}

/// The ASF to use for an AMC: the explicit one, else the first candidate that exists.
pub fn find_asf(amc: &Path, explicit: Option<&Path>) -> Result<PathBuf, MotionError> {
    if let Some(p) = explicit {
        return if p.is_file() {
            Ok(p.to_path_buf())
        } else {
            Err(MotionError::SkeletonNotFound {
                file: file_name(amc),
                tried: vec![p.to_path_buf()],
            })
        };
    }
    let tried = asf_candidates(amc);
    tried
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| MotionError::SkeletonNotFound {
            file: file_name(amc),
            tried,
        })
}

/// Loads an AMC file with its ASF skeleton (`options.asf`, else found beside it).
/// The rate is `options.input_fps` or 120 fps; up is `options.up` or Y.
pub fn load_amc(path: &Path, options: &LoadOptions) -> Result<Motion, MotionError> {
    let asf_path = find_asf(path, options.asf.as_deref())?;
    let asf = parse_asf(&read_file(&asf_path)?, &file_name(&asf_path))?;
    parse_amc(&read_file(path)?, &file_name(path), &asf, options)
}

/// Per model joint: which ASF bone it is (None for the root).
fn skeleton_of(asf: &Asf) -> Skeleton {
    let rot = vec![
        ChannelKind::Zrotation,
        ChannelKind::Yrotation,
        ChannelKind::Xrotation,
    ];
    let mut root_channels = vec![
        ChannelKind::Xposition,
        ChannelKind::Yposition,
        ChannelKind::Zposition,
    ];
    root_channels.extend_from_slice(&rot);
    let mut joints = vec![Joint {
        name: "root".to_string(),
        parent: None,
        offset: asf.root_position,
        channels: root_channels,
        end_site: None,
    }];
    let mut has_child = vec![false; asf.bones.len()];
    for b in &asf.bones {
        if let Some(p) = b.parent {
            has_child[p] = true;
        }
    }
    for (i, b) in asf.bones.iter().enumerate() {
        joints.push(Joint {
            name: b.name.clone(),
            parent: Some(b.parent.map_or(0, |p| p + 1)),
            offset: b
                .parent
                .map_or_else(Vector3::zeros, |p| asf.bones[p].vector()),
            channels: rot.clone(),
            end_site: (!has_child[i]).then(|| b.vector()),
        });
    }
    Skeleton { joints }
}

/// `C * M * C^-1` with M the rotation of the (axis, radians) pairs, first pair applied
/// first.
fn local_rotation(
    axis: &UnitQuaternion<f64>,
    dofs: impl Iterator<Item = (usize, f64)>,
) -> UnitQuaternion<f64> {
    let mut m = UnitQuaternion::identity();
    for (a, v) in dofs {
        m = crate::euler::axis_rotation(a, v) * m;
    }
    axis * m * axis.inverse()
}

/// Parses AMC text for a given skeleton. `file` names it in messages.
pub fn parse_amc(
    data: &[u8],
    file: &str,
    asf: &Asf,
    options: &LoadOptions,
) -> Result<Motion, MotionError> {
    let fps = options.checked_fps(file)?.unwrap_or(DEFAULT_AMC_FPS);
    let skeleton = skeleton_of(asf);
    let bones = asf.bones.len();
    let err = |line: usize, m: String| MotionError::syntax(file, line, m);

    let mut degrees = asf.degrees;
    // Per frame: root values (in root order) then each bone's dof values.
    let root_n = asf.root_order.len();
    let bone_dofs: Vec<Vec<usize>> = asf
        .bones
        .iter()
        .map(|b| b.dofs.iter().map(|d| d.axis()).collect())
        .collect();
    let root_rot: Vec<(usize, usize)> = asf
        .root_order
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_rotation())
        .map(|(k, d)| (k, d.axis()))
        .collect();

    let mut poses: Vec<Pose> = Vec::new();
    let mut root_vals = vec![0.0; root_n];
    let mut bone_vals: Vec<Vec<f64>> = bone_dofs.iter().map(|d| vec![0.0; d.len()]).collect();
    let mut seen_root = false;
    let mut seen = vec![false; bones];
    let mut frame_no: Option<(i64, usize)> = None; // (file frame number, its line)
    let mut expect_bone = 0usize;

    let finish = |frame_no: Option<(i64, usize)>,
                  seen_root: bool,
                  seen: &[bool],
                  root_vals: &[f64],
                  bone_vals: &[Vec<f64>],
                  degrees: bool,
                  poses: &mut Vec<Pose>|
     -> Result<(), MotionError> {
        let Some((n, line)) = frame_no else {
            return Ok(());
        };
        if !seen_root {
            return Err(err(line, format!("AMC frame {n}: no root record")));
        }
        for (b, bone) in asf.bones.iter().enumerate() {
            if !seen[b] && !bone.dofs.is_empty() {
                return Err(err(
                    line,
                    format!("AMC frame {n}: bone {} has no record", bone.name),
                ));
            }
        }
        let conv = |v: f64| if degrees { v.to_radians() } else { v };
        let mut translations = Vec::with_capacity(bones + 1);
        let mut rotations = Vec::with_capacity(bones + 1);
        let mut t = asf.root_position;
        for (k, d) in asf.root_order.iter().enumerate() {
            if !d.is_rotation() {
                t[d.axis()] += root_vals[k];
            }
        }
        translations.push(t);
        rotations.push(local_rotation(
            &asf.root_axis,
            root_rot.iter().map(|&(k, a)| (a, conv(root_vals[k]))),
        ));
        for (b, bone) in asf.bones.iter().enumerate() {
            translations.push(skeleton.joints[b + 1].offset);
            if bone.dofs.is_empty() {
                rotations.push(UnitQuaternion::identity());
            } else {
                let pairs = bone_dofs[b].iter().zip(&bone_vals[b]);
                rotations.push(local_rotation(
                    &bone.axis,
                    pairs.map(|(&a, &v)| (a, conv(v))),
                ));
            }
        }
        poses.push(Pose {
            translations,
            rotations,
        });
        Ok(())
    };

    for (line, content) in Lines::new(data) {
        let mut toks = tokens(content);
        let Some(first) = toks.next() else { continue };
        if first.starts_with(b"#") {
            continue;
        }
        if first.starts_with(b":") {
            if frame_no.is_some() {
                return Err(err(
                    line,
                    format!("header '{}' after the first frame", text(first)),
                ));
            }
            match first {
                b":FULLY-SPECIFIED" => {}
                b":DEGREES" => degrees = true,
                b":RADIANS" => degrees = false,
                other => return Err(err(line, format!("unknown AMC header '{}'", text(other)))),
            }
            continue;
        }
        if first[0].is_ascii_digit() {
            // A frame number: closes the previous frame.
            let n = std::str::from_utf8(first)
                .ok()
                .and_then(|s| s.parse::<i64>().ok())
                .ok_or_else(|| err(line, format!("bad frame number '{}'", text(first))))?;
            if toks.next().is_some() {
                return Err(err(
                    line,
                    format!("frame number {n} followed by more values"),
                ));
            }
            if let Some((prev, _)) = frame_no {
                if n != prev + 1 {
                    return Err(err(
                        line,
                        format!(
                            "frame {n} follows frame {prev}: frames must be numbered consecutively"
                        ),
                    ));
                }
            } else if n != 1 {
                return Err(err(
                    line,
                    format!("the first frame is numbered {n}, expected 1"),
                ));
            }
            finish(
                frame_no, seen_root, &seen, &root_vals, &bone_vals, degrees, &mut poses,
            )?;
            frame_no = Some((n, line));
            seen_root = false;
            seen.iter_mut().for_each(|s| *s = false);
            expect_bone = 0;
            continue;
        }
        let Some((n, _)) = frame_no else {
            return Err(err(
                line,
                format!("'{}' before the first frame number", text(first)),
            ));
        };
        let (slot, label): (&mut [f64], &str) = if first == b"root" {
            if seen_root {
                return Err(err(line, format!("AMC frame {n}: root given twice")));
            }
            seen_root = true;
            (&mut root_vals, "root")
        } else {
            // Bones usually come in the same order every frame: try the expected one first.
            let b = if asf
                .bones
                .get(expect_bone)
                .is_some_and(|b| b.name.as_bytes() == first)
            {
                expect_bone
            } else {
                asf.bones
                    .iter()
                    .position(|b| b.name.as_bytes() == first)
                    .ok_or_else(|| {
                        err(
                            line,
                            format!("AMC frame {n}: unknown bone '{}'", text(first)),
                        )
                    })?
            };
            if seen[b] {
                return Err(err(
                    line,
                    format!("AMC frame {n}: bone {} given twice", asf.bones[b].name),
                ));
            }
            seen[b] = true;
            expect_bone = b + 1;
            (&mut bone_vals[b], asf.bones[b].name.as_str())
        };
        let mut got = 0;
        for tok in toks {
            if got < slot.len() {
                slot[got] = parse_f64(tok).map_err(|_| MotionError::BadNumber {
                    file: file.to_string(),
                    line,
                    context: format!("AMC frame {n}, bone {label} value {}", got + 1),
                    token: text(tok),
                })?;
            }
            got += 1;
        }
        if got != slot.len() {
            return Err(err(
                line,
                format!(
                    "AMC frame {n}: bone {label}: expected {} values, got {got}",
                    slot.len()
                ),
            ));
        }
    }
    finish(
        frame_no, seen_root, &seen, &root_vals, &bone_vals, degrees, &mut poses,
    )?;
    if poses.is_empty() {
        return Err(MotionError::NoFrames {
            file: file.to_string(),
        });
    }
    Ok(Motion {
        name: file.to_string(),
        skeleton,
        fps,
        up: options.up.unwrap_or(Axis::Y),
        poses,
    })
}
