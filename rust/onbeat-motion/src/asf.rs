//! ASF reader (Acclaim skeleton, as CMU distributes it).
//!
//! Reads `:units` (`mass`, `length`, `angle deg|rad`), `:root` (`order`, `axis`,
//! `position`, `orientation`), `:bonedata` (`id`, `name`, `direction`, `length`,
//! `axis x y z ORDER`, `dof` in any subset and order of rx ry rz, `limits`, and the
//! `bodymass` / `cofmass` extras) and `:hierarchy`. Angles are stored in radians here;
//! lengths stay in the file's units (the AMC root translations are in the same units, so
//! the skeleton and its motion stay consistent; CMU's `length 0.45` means 1 unit =
//! 1/0.45 inch, see [`Asf::metres_per_unit`]).

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::MotionError;
use crate::euler::compose;
use crate::lex::{parse_f64, text, tokens, Lines};

/// One degree of freedom of an AMC record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    Tx,
    Ty,
    Tz,
    Rx,
    Ry,
    Rz,
}

impl Dof {
    fn parse(s: &[u8]) -> Option<Dof> {
        let all: [(&[u8], Dof); 6] = [
            (b"tx", Dof::Tx),
            (b"ty", Dof::Ty),
            (b"tz", Dof::Tz),
            (b"rx", Dof::Rx),
            (b"ry", Dof::Ry),
            (b"rz", Dof::Rz),
        ];
        all.iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(s))
            .map(|(_, d)| *d)
    }

    /// Coordinate axis (0 = X, 1 = Y, 2 = Z).
    pub fn axis(self) -> usize {
        match self {
            Dof::Tx | Dof::Rx => 0,
            Dof::Ty | Dof::Ry => 1,
            Dof::Tz | Dof::Rz => 2,
        }
    }

    /// True for a rotation dof.
    pub fn is_rotation(self) -> bool {
        matches!(self, Dof::Rx | Dof::Ry | Dof::Rz)
    }
}

/// An ASF bone.
#[derive(Debug, Clone, PartialEq)]
pub struct AsfBone {
    pub id: Option<i64>,
    pub name: String,
    /// Unit direction of the bone in the world frame at rest.
    pub direction: Vector3<f64>,
    /// Length in file units.
    pub length: f64,
    /// The bone's axis frame C (from `axis x y z ORDER`).
    pub axis: UnitQuaternion<f64>,
    /// Rotation dofs in the order AMC lists their values.
    pub dofs: Vec<Dof>,
    /// One (min, max) per dof, radians; infinite bounds allowed.
    pub limits: Vec<(f64, f64)>,
    /// Parent bone index, `None` for a child of the root.
    pub parent: Option<usize>,
    /// Line of the bone's `begin`, for messages.
    pub line: usize,
}

impl AsfBone {
    /// The bone vector `direction * length` (start to end, world frame at rest).
    pub fn vector(&self) -> Vector3<f64> {
        self.direction * self.length
    }
}

/// A parsed ASF skeleton. Bones are ordered parent first (depth-first from the root in
/// hierarchy order).
#[derive(Debug, Clone, PartialEq)]
pub struct Asf {
    pub file: String,
    pub name: String,
    pub mass: f64,
    /// The `:units length` value.
    pub length_unit: f64,
    /// True when the ASF's angles are degrees.
    pub degrees: bool,
    /// The root's AMC value order (e.g. TX TY TZ RX RY RZ).
    pub root_order: Vec<Dof>,
    /// The root's axis frame (from `orientation` in `axis` order).
    pub root_axis: UnitQuaternion<f64>,
    pub root_position: Vector3<f64>,
    pub bones: Vec<AsfBone>,
}

impl Asf {
    /// Index of a bone by name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// Metres per file length unit, by CMU's reading of `:units length`: a value v in the
    /// file is v / length_unit inches (`length 0.45`: 1 unit = 5.64 cm).
    pub fn metres_per_unit(&self) -> f64 {
        0.0254 / self.length_unit
    }
}

/// The rotation of an ASF `axis x y z ORDER` or root `orientation` (angles in radians
/// in x, y, z order): the rotations applied in ORDER's order, i.e. `XYZ` is
/// `Rz * Ry * Rx` acting on column vectors, as CMU's tools and the usual ASF readers
/// define it.
pub(crate) fn ordered_rotation(angles: &Vector3<f64>, order: &[usize]) -> UnitQuaternion<f64> {
    let axes: Vec<usize> = order.iter().rev().copied().collect();
    let values: Vec<f64> = axes.iter().map(|&a| angles[a]).collect();
    compose(&axes, &values)
}

/// Parses an axis order word such as `XYZ` or `ZXY` (a permutation of X, Y, Z).
fn parse_order(word: &[u8]) -> Option<Vec<usize>> {
    if word.len() != 3 {
        return None;
    }
    let mut out = Vec::with_capacity(3);
    for &b in word {
        let a = match b.to_ascii_uppercase() {
            b'X' => 0,
            b'Y' => 1,
            b'Z' => 2,
            _ => return None,
        };
        if out.contains(&a) {
            return None;
        }
        out.push(a);
    }
    Some(out)
}

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn num(&self, tok: &[u8], line: usize, what: &str) -> Result<f64, MotionError> {
        parse_f64(tok).map_err(|_| MotionError::BadNumber {
            file: self.file.to_string(),
            line,
            context: what.to_string(),
            token: text(tok),
        })
    }

    fn vec3(&self, toks: &[&[u8]], line: usize, what: &str) -> Result<Vector3<f64>, MotionError> {
        if toks.len() < 3 {
            return Err(MotionError::syntax(
                self.file,
                line,
                format!("{what}: expected 3 values, got {}", toks.len()),
            ));
        }
        Ok(Vector3::new(
            self.num(toks[0], line, what)?,
            self.num(toks[1], line, what)?,
            self.num(toks[2], line, what)?,
        ))
    }

    fn err(&self, line: usize, message: impl Into<String>) -> MotionError {
        MotionError::syntax(self.file, line, message)
    }
}

/// A bone while its block is read; angles still in file units.
struct RawBone {
    line: usize,
    id: Option<i64>,
    name: Option<String>,
    direction: Option<Vector3<f64>>,
    length: Option<f64>,
    axis: Option<(Vector3<f64>, Vec<usize>)>,
    dofs: Vec<Dof>,
    limits: Vec<f64>,
}

/// Parses ASF text; `file` names it in messages.
pub fn parse_asf(data: &[u8], file: &str) -> Result<Asf, MotionError> {
    let cx = Ctx { file };
    let mut asf_name = String::new();
    let mut mass = 1.0;
    let mut length_unit = 1.0;
    let mut degrees = true;
    let mut root_order: Vec<Dof> = vec![Dof::Tx, Dof::Ty, Dof::Tz, Dof::Rx, Dof::Ry, Dof::Rz];
    let mut root_axis_order: Vec<usize> = vec![0, 1, 2];
    let mut root_orientation = Vector3::zeros();
    let mut root_position = Vector3::zeros();
    let mut raw: Vec<RawBone> = Vec::new();
    let mut hierarchy: Vec<(usize, Vec<String>)> = Vec::new();

    #[derive(PartialEq)]
    enum Section {
        None,
        Skip,
        Units,
        Root,
        Bones,
        Hierarchy,
    }
    let mut section = Section::None;
    let mut in_bone = false;
    let mut in_hierarchy = false;
    let mut limits_pending = 0usize; // numbers still expected for `limits`
    let mut last_line = 0;

    for (line, content) in Lines::new(data) {
        last_line = line;
        let toks: Vec<&[u8]> = tokens(content).collect();
        let Some(&first) = toks.first() else { continue };
        if first.starts_with(b"#") {
            continue;
        }
        if limits_pending > 0 {
            // Continuation of a `limits` list: "(lo hi)" pairs on following lines.
            let bone = raw
                .last_mut()
                .ok_or_else(|| cx.err(line, "limits outside a bone"))?;
            limits_pending = take_limits(&cx, &toks, line, bone, limits_pending)?;
            continue;
        }
        if first.starts_with(b":") {
            if in_bone {
                return Err(cx.err(line, "section starts inside a bone block (missing 'end')"));
            }
            section = match first {
                b":version" | b":name" => {
                    if first == b":name" {
                        asf_name = toks[1..]
                            .iter()
                            .map(|t| text(t))
                            .collect::<Vec<_>>()
                            .join(" ");
                    }
                    Section::None
                }
                b":units" => Section::Units,
                b":documentation" => Section::Skip,
                b":root" => Section::Root,
                b":bonedata" => Section::Bones,
                b":hierarchy" => Section::Hierarchy,
                other => {
                    return Err(cx.err(line, format!("unknown section '{}'", text(other))));
                }
            };
            continue;
        }
        match section {
            Section::Skip => {}
            Section::None => {
                return Err(cx.err(
                    line,
                    format!("unexpected '{}' outside a section", text(first)),
                ));
            }
            Section::Units => {
                let value = toks.get(1).copied().unwrap_or(b"");
                match first {
                    b"mass" => mass = cx.num(value, line, "units mass")?,
                    b"length" => {
                        length_unit = cx.num(value, line, "units length")?;
                        if length_unit <= 0.0 {
                            return Err(cx.err(line, "units length must be positive"));
                        }
                    }
                    b"angle" => {
                        degrees = match value {
                            b"deg" | b"degree" | b"degrees" => true,
                            b"rad" | b"radian" | b"radians" => false,
                            other => {
                                return Err(cx.err(
                                    line,
                                    format!("units angle '{}': expected deg or rad", text(other)),
                                ))
                            }
                        }
                    }
                    other => return Err(cx.err(line, format!("unknown unit '{}'", text(other)))),
                }
            }
            Section::Root => match first {
                b"order" => {
                    let mut order = Vec::new();
                    for t in &toks[1..] {
                        let d = Dof::parse(t).ok_or_else(|| MotionError::UnknownRotationOrder {
                            file: file.to_string(),
                            line,
                            joint: "root".to_string(),
                            order: text(t),
                        })?;
                        if order.contains(&d) {
                            return Err(cx.err(line, format!("root order repeats '{}'", text(t))));
                        }
                        order.push(d);
                    }
                    root_order = order;
                }
                b"axis" => {
                    let w = toks.get(1).copied().unwrap_or(b"");
                    root_axis_order =
                        parse_order(w).ok_or_else(|| MotionError::UnknownRotationOrder {
                            file: file.to_string(),
                            line,
                            joint: "root".to_string(),
                            order: text(w),
                        })?;
                }
                b"position" => root_position = cx.vec3(&toks[1..], line, "root position")?,
                b"orientation" => {
                    root_orientation = cx.vec3(&toks[1..], line, "root orientation")?
                }
                other => return Err(cx.err(line, format!("unknown root field '{}'", text(other)))),
            },
            Section::Bones => {
                if !in_bone {
                    if first != b"begin" {
                        return Err(
                            cx.err(line, format!("expected 'begin', found '{}'", text(first)))
                        );
                    }
                    in_bone = true;
                    raw.push(RawBone {
                        line,
                        id: None,
                        name: None,
                        direction: None,
                        length: None,
                        axis: None,
                        dofs: Vec::new(),
                        limits: Vec::new(),
                    });
                    continue;
                }
                let bone = raw
                    .last_mut()
                    .ok_or_else(|| cx.err(line, "bone data outside a bone"))?;
                let label = bone
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("bone at line {}", bone.line));
                match first {
                    b"end" => {
                        in_bone = false;
                    }
                    b"id" => {
                        let v = cx.num(
                            toks.get(1).copied().unwrap_or(b""),
                            line,
                            &format!("{label} id"),
                        )?;
                        bone.id = Some(v as i64);
                    }
                    b"name" => {
                        let n = toks
                            .get(1)
                            .ok_or_else(|| cx.err(line, "bone name missing"))?;
                        bone.name = Some(text(n));
                    }
                    b"direction" => {
                        bone.direction =
                            Some(cx.vec3(&toks[1..], line, &format!("{label} direction"))?)
                    }
                    b"length" => {
                        let v = cx.num(
                            toks.get(1).copied().unwrap_or(b""),
                            line,
                            &format!("{label} length"),
                        )?;
                        if v < 0.0 {
                            return Err(cx.err(line, format!("{label}: negative length {v}")));
                        }
                        bone.length = Some(v);
                    }
                    b"axis" => {
                        let angles = cx.vec3(&toks[1..], line, &format!("{label} axis"))?;
                        let w = toks.get(4).copied().unwrap_or(b"XYZ");
                        let order =
                            parse_order(w).ok_or_else(|| MotionError::UnknownRotationOrder {
                                file: file.to_string(),
                                line,
                                joint: format!("bone {label}"),
                                order: text(w),
                            })?;
                        bone.axis = Some((angles, order));
                    }
                    b"dof" => {
                        for t in &toks[1..] {
                            let d = Dof::parse(t).filter(|d| d.is_rotation()).ok_or_else(|| {
                                MotionError::UnknownRotationOrder {
                                    file: file.to_string(),
                                    line,
                                    joint: format!("bone {label}"),
                                    order: format!("dof {} (bones support rx ry rz)", text(t)),
                                }
                            })?;
                            if bone.dofs.contains(&d) {
                                return Err(
                                    cx.err(line, format!("{label}: dof '{}' repeated", text(t)))
                                );
                            }
                            bone.dofs.push(d);
                        }
                    }
                    b"limits" => {
                        let want = 2 * bone.dofs.len();
                        limits_pending = take_limits(&cx, &toks[1..], line, bone, want)?;
                    }
                    b"bodymass" | b"cofmass" => {}
                    other => {
                        return Err(cx.err(
                            line,
                            format!("{label}: unknown bone field '{}'", text(other)),
                        ));
                    }
                }
            }
            Section::Hierarchy => {
                if !in_hierarchy {
                    if first != b"begin" {
                        return Err(
                            cx.err(line, format!("expected 'begin', found '{}'", text(first)))
                        );
                    }
                    in_hierarchy = true;
                } else if first == b"end" {
                    in_hierarchy = false;
                } else {
                    hierarchy.push((line, toks.iter().map(|t| text(t)).collect()));
                }
            }
        }
    }
    if in_bone {
        return Err(cx.err(last_line, "file ends inside a bone block (missing 'end')"));
    }
    if limits_pending > 0 {
        return Err(cx.err(last_line, "file ends inside a limits list"));
    }

    let to_rad = |v: f64| if degrees { v.to_radians() } else { v };
    // Bones as read, then placed in parent-first order.
    let mut bones: Vec<AsfBone> = Vec::with_capacity(raw.len());
    for b in raw {
        let name = b
            .name
            .ok_or_else(|| cx.err(b.line, "bone without a name"))?;
        let direction = b
            .direction
            .ok_or_else(|| cx.err(b.line, format!("bone {name} has no direction")))?;
        let length = b
            .length
            .ok_or_else(|| cx.err(b.line, format!("bone {name} has no length")))?;
        let norm = direction.norm();
        let direction = if norm > 0.0 {
            direction / norm
        } else {
            direction
        };
        let axis = match b.axis {
            Some((angles, order)) => ordered_rotation(&angles.map(to_rad), &order),
            None => UnitQuaternion::identity(),
        };
        if !b.limits.is_empty() && b.limits.len() != 2 * b.dofs.len() {
            return Err(cx.err(b.line, format!("bone {name}: limits do not match its dofs")));
        }
        let limits = b
            .limits
            .chunks(2)
            .map(|p| (to_rad(p[0]), to_rad(p[1])))
            .collect();
        if bones.iter().any(|o| o.name == name) {
            return Err(cx.err(b.line, format!("bone {name} defined twice")));
        }
        bones.push(AsfBone {
            id: b.id,
            name,
            direction,
            length,
            axis,
            dofs: b.dofs,
            limits,
            parent: None,
            line: b.line,
        });
    }
    let bones = order_bones(&cx, bones, &hierarchy, last_line)?;
    Ok(Asf {
        file: file.to_string(),
        name: asf_name,
        mass,
        length_unit,
        degrees,
        root_order,
        root_axis: ordered_rotation(&root_orientation.map(to_rad), &root_axis_order),
        root_position,
        bones,
    })
}

/// Reads limit numbers from tokens like `(-160.0`, `20.0)`; returns how many are still
/// expected.
fn take_limits(
    cx: &Ctx,
    toks: &[&[u8]],
    line: usize,
    bone: &mut RawBone,
    mut pending: usize,
) -> Result<usize, MotionError> {
    for t in toks {
        let clean: &[u8] = {
            let mut s = *t;
            while let Some(r) = s.strip_prefix(b"(") {
                s = r;
            }
            while let Some(r) = s.strip_suffix(b")") {
                s = r;
            }
            s
        };
        if clean.is_empty() {
            continue;
        }
        if pending == 0 {
            return Err(cx.err(line, "more limits than dofs"));
        }
        let v = match clean {
            b"inf" | b"+inf" => f64::INFINITY,
            b"-inf" => f64::NEG_INFINITY,
            _ => cx.num(clean, line, "limits")?,
        };
        bone.limits.push(v);
        pending -= 1;
    }
    Ok(pending)
}

/// Applies the hierarchy (parents) and orders bones depth-first from the root.
fn order_bones(
    cx: &Ctx,
    bones: Vec<AsfBone>,
    hierarchy: &[(usize, Vec<String>)],
    last_line: usize,
) -> Result<Vec<AsfBone>, MotionError> {
    let n = bones.len();
    // children[0] = children of the root; children[b + 1] = children of bone b.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n + 1];
    let mut has_parent = vec![false; n];
    let index = |name: &str, line: usize| -> Result<usize, MotionError> {
        if name == "root" {
            return Ok(0);
        }
        bones
            .iter()
            .position(|b| b.name == name)
            .map(|i| i + 1)
            .ok_or_else(|| cx.err(line, format!("hierarchy names unknown bone '{name}'")))
    };
    for (line, names) in hierarchy {
        let parent = index(&names[0], *line)?;
        for c in &names[1..] {
            let child = index(c, *line)?;
            if child == 0 {
                return Err(cx.err(*line, "the root cannot be a child"));
            }
            if has_parent[child - 1] {
                return Err(cx.err(*line, format!("bone {c} has two parents")));
            }
            has_parent[child - 1] = true;
            children[parent].push(child);
        }
    }
    // Depth-first from the root, children in hierarchy order.
    let mut order: Vec<(usize, Option<usize>)> = Vec::with_capacity(n); // (bone, parent bone)
    let mut stack: Vec<(usize, Option<usize>)> =
        children[0].iter().rev().map(|&c| (c - 1, None)).collect();
    let mut new_index = vec![usize::MAX; n];
    while let Some((b, parent)) = stack.pop() {
        if new_index[b] != usize::MAX {
            return Err(cx.err(
                last_line,
                format!("hierarchy has a cycle through bone {}", bones[b].name),
            ));
        }
        new_index[b] = order.len();
        order.push((b, parent));
        for &c in children[b + 1].iter().rev() {
            stack.push((c - 1, Some(b)));
        }
    }
    if let Some(b) = (0..n).find(|&b| new_index[b] == usize::MAX) {
        return Err(cx.err(
            bones[b].line,
            format!(
                "bone {} is not connected to the root in the hierarchy",
                bones[b].name
            ),
        ));
    }
    let mut slots: Vec<Option<AsfBone>> = bones.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(n);
    for (b, parent) in order {
        let mut bone = slots[b]
            .take()
            .ok_or_else(|| cx.err(last_line, "hierarchy repeats a bone"))?;
        bone.parent = parent.map(|p| new_index[p]);
        out.push(bone);
    }
    Ok(out)
}
