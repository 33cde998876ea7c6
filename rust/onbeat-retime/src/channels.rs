//! A motion's channels as an N x D matrix of continuous numbers, and back.
//!
//! The GPDM (and any other learner) needs every frame as a vector in which nearby poses are
//! nearby vectors: no quaternion sign flips, no angle wrapping, no dependence on where the
//! character stands or faces. One row per frame, columns in this order:
//!
//! 1. for every joint, its rotation as a rotation vector (log map, 3 columns) *relative to a
//!    per-joint reference rotation* (the chordal mean of that joint's rotations over the
//!    clip): `v = log(ref^-1 q)` with the angle in `[0, pi]`. Continuous as long as a joint
//!    stays within 180 degrees of its mean rotation, which holds for human motion.
//!    For the root this is the root's *tilt* (its rotation with the heading removed: the
//!    swing part of `q = yaw(up) * tilt`), so that turning does not wrap;
//! 2. root height (the root translation's component along up);
//! 3. root horizontal velocity in the root's heading frame, units per second (2 columns):
//!    row `i` holds the move from frame `i` to `i + 1`; the last row repeats the previous;
//! 4. root heading rate, radians per second (same convention);
//! 5. translations of the non-root joints whose translation changes over the clip
//!    (3 columns each; joints with constant offsets take them from the fitted clip).
//!
//! Decoding integrates the heading rate and the velocity from a [`RootStart`] (where the
//! character stands and faces at frame 0), so a decoded motion can be placed anywhere; a
//! decoded root tilt has any twist removed, so the heading comes only from its channel.
//! Rates are per second, so a matrix may be decoded at another frame rate than it was
//! encoded at and the character still moves at the same speed.

use nalgebra::{DMatrix, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use onbeat_motion::{Motion, Pose, Skeleton};

use crate::heading::{wrap_angle, Heading};
use crate::valid_motion::ValidMotion;
use crate::{Result, RetimeError};

/// What one column of the channel matrix holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Column {
    /// Component `axis` (0..3) of joint `joint`'s rotation vector relative to its reference.
    Rotation { joint: usize, axis: usize },
    /// Root height along up.
    RootHeight,
    /// Component `axis` (0, 1) of the root's horizontal velocity in its heading frame.
    RootVelocity { axis: usize },
    /// Root heading rate (radians per second, positive turns e1 towards e2 about up).
    HeadingRate,
    /// Component `axis` of a non-root joint's animated translation.
    Translation { joint: usize, axis: usize },
}

/// Where the decoded character starts: horizontal position (its height component is
/// ignored; the height is a channel) and heading (yaw about up, radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RootStart {
    pub position: Vector3<f64>,
    pub yaw: f64,
}

/// The layout and references of a channel matrix, fitted on one motion; encodes motions
/// on the same skeleton and decodes matrices back to motions.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelEncoding {
    name: String,
    skeleton: Skeleton,
    up: onbeat_motion::Axis,
    heading: Heading,
    /// Per joint reference rotation (for the root: reference tilt).
    references: Vec<UnitQuaternion<f64>>,
    /// Non-root joints with animated translations.
    translated: Vec<usize>,
    /// Translations of every joint at the fitted clip's first frame: the constant ones.
    rest: Vec<Vector3<f64>>,
    columns: Vec<Column>,
}

impl ChannelEncoding {
    /// Fits the layout and the reference rotations on `motion`, with world up `up`.
    pub fn fit(motion: ValidMotion<'_>, up: Vector3<f64>) -> Result<Self> {
        let heading = Heading::new(up)?;
        let joints = motion.skeleton.joints.len();
        let references: Vec<UnitQuaternion<f64>> = (0..joints)
            .map(|j| {
                let rotations: Vec<UnitQuaternion<f64>> = motion
                    .poses
                    .iter()
                    .map(|p| {
                        if j == 0 {
                            heading.split(&p.rotations[0]).1
                        } else {
                            p.rotations[j]
                        }
                    })
                    .collect();
                chordal_mean(&rotations)
            })
            .collect();
        let first = &motion.poses[0];
        let translated: Vec<usize> = (1..joints)
            .filter(|&j| {
                motion
                    .poses
                    .iter()
                    .any(|p| (p.translations[j] - first.translations[j]).amax() > 1e-12)
            })
            .collect();
        let mut columns = Vec::new();
        for joint in 0..joints {
            for axis in 0..3 {
                columns.push(Column::Rotation { joint, axis });
            }
        }
        columns.push(Column::RootHeight);
        columns.push(Column::RootVelocity { axis: 0 });
        columns.push(Column::RootVelocity { axis: 1 });
        columns.push(Column::HeadingRate);
        for &joint in &translated {
            for axis in 0..3 {
                columns.push(Column::Translation { joint, axis });
            }
        }
        Ok(Self {
            name: motion.name.clone(),
            skeleton: motion.skeleton.clone(),
            up: motion.up,
            heading,
            references,
            translated,
            rest: first.translations.clone(),
            columns,
        })
    }

    /// The meaning of each column, in order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Number of columns D.
    pub fn dim(&self) -> usize {
        self.columns.len()
    }

    /// The skeleton this encoding decodes onto.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Where and facing which way `motion` starts (for decoding it back in place).
    pub fn start_of(&self, motion: ValidMotion<'_>) -> Result<RootStart> {
        let p = &motion.poses[0];
        Ok(RootStart {
            position: p.translations[0],
            yaw: self.heading.yaw(&p.rotations[0]),
        })
    }

    /// Encodes `motion` (same skeleton as the fitted one) as an N x D matrix.
    pub fn encode(&self, motion: ValidMotion<'_>) -> Result<DMatrix<f64>> {
        let joints = self.skeleton.joints.len();
        if motion.skeleton.joints.len() != joints {
            return Err(RetimeError::PoseSize {
                name: motion.name.clone(),
                frame: 0,
                got: motion.skeleton.joints.len(),
                expected: joints,
            });
        }
        let n = motion.poses.len();
        let h = &self.heading;
        let yaw: Vec<f64> = motion
            .poses
            .iter()
            .map(|p| h.yaw(&p.rotations[0]))
            .collect();
        let ground: Vec<Vector2<f64>> = motion
            .poses
            .iter()
            .map(|p| h.horizontal(&p.translations[0]))
            .collect();
        let mut y = DMatrix::zeros(n, self.dim());
        for (i, pose) in motion.poses.iter().enumerate() {
            let mut c = 0;
            for j in 0..joints {
                let q = if j == 0 {
                    h.split(&pose.rotations[0]).1
                } else {
                    pose.rotations[j]
                };
                let v = log_map(&(self.references[j].inverse() * q));
                for a in 0..3 {
                    y[(i, c + a)] = v[a];
                }
                c += 3;
            }
            y[(i, c)] = h.height(&pose.translations[0]);
            // Velocity and heading rate of the step i -> i + 1 (the last row repeats the
            // previous step; a single frame stands still).
            let step = if n < 2 { None } else { Some(i.min(n - 2)) };
            let (vel, rate) = match step {
                Some(s) => (
                    h.to_local(yaw[s], &(ground[s + 1] - ground[s])) * motion.fps,
                    wrap_angle(yaw[s + 1] - yaw[s]) * motion.fps,
                ),
                None => (Vector2::zeros(), 0.0),
            };
            y[(i, c + 1)] = vel.x;
            y[(i, c + 2)] = vel.y;
            y[(i, c + 3)] = rate;
            c += 4;
            for &j in &self.translated {
                for a in 0..3 {
                    y[(i, c + a)] = pose.translations[j][a];
                }
                c += 3;
            }
        }
        Ok(y)
    }

    /// Decodes an N x D matrix into a motion at `fps` starting at `start`.
    pub fn decode(&self, y: &DMatrix<f64>, fps: f64, start: &RootStart) -> Result<Motion> {
        if y.ncols() != self.dim() {
            return Err(RetimeError::ColumnCount {
                got: y.ncols(),
                expected: self.dim(),
            });
        }
        if !fps.is_finite() || fps <= 0.0 {
            return Err(RetimeError::BadOutputFps(fps));
        }
        if y.nrows() == 0 {
            return Err(RetimeError::EmptyMotion {
                name: self.name.clone(),
            });
        }
        for row in 0..y.nrows() {
            for column in 0..y.ncols() {
                if !y[(row, column)].is_finite() {
                    return Err(RetimeError::NonFiniteChannel {
                        row,
                        column,
                        what: format!("{:?}", self.columns[column]),
                    });
                }
            }
        }
        let h = &self.heading;
        let joints = self.skeleton.joints.len();
        let base = 3 * joints;
        let mut yaw = start.yaw;
        let mut ground = h.horizontal(&start.position);
        let mut poses = Vec::with_capacity(y.nrows());
        for i in 0..y.nrows() {
            let mut rotations = Vec::with_capacity(joints);
            for j in 0..joints {
                let v = Vector3::new(y[(i, 3 * j)], y[(i, 3 * j + 1)], y[(i, 3 * j + 2)]);
                let q = self.references[j] * UnitQuaternion::from_scaled_axis(v);
                if j == 0 {
                    let tilt = h.split(&q).1;
                    rotations.push(h.rotation(yaw) * tilt);
                } else {
                    rotations.push(q);
                }
            }
            let mut translations = self.rest.clone();
            translations[0] = h.compose(&ground, y[(i, base)]);
            let mut c = base + 4;
            for &j in &self.translated {
                translations[j] = Vector3::new(y[(i, c)], y[(i, c + 1)], y[(i, c + 2)]);
                c += 3;
            }
            poses.push(Pose {
                translations,
                rotations,
            });
            let vel = Vector2::new(y[(i, base + 1)], y[(i, base + 2)]);
            ground += h.to_world(yaw, &vel) / fps;
            yaw += y[(i, base + 3)] / fps;
        }
        Ok(Motion {
            name: self.name.clone(),
            skeleton: self.skeleton.clone(),
            fps,
            up: self.up,
            poses,
        })
    }
}

/// Rotation vector of `q` with the angle in `[0, pi]` (the shorter of the two quaternion
/// signs).
fn log_map(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let q = if q.w < 0.0 {
        UnitQuaternion::new_unchecked(-q.into_inner())
    } else {
        *q
    };
    q.scaled_axis()
}

/// Normalised sum of the rotations, each on the hemisphere of the first: the chordal L2
/// mean, good enough as a reference that keeps rotation vectors small. Falls back to the
/// first rotation when the sum vanishes.
fn chordal_mean(rotations: &[UnitQuaternion<f64>]) -> UnitQuaternion<f64> {
    let first = rotations[0];
    let mut sum = nalgebra::Quaternion::new(0.0, 0.0, 0.0, 0.0);
    for q in rotations {
        let q = *q.quaternion();
        sum += if q.dot(first.quaternion()) < 0.0 {
            -q
        } else {
            q
        };
    }
    if sum.norm() < 1e-9 {
        first
    } else {
        UnitQuaternion::new_normalize(sum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;
    use onbeat_motion::{Axis, ChannelKind, Joint};

    /// A three-joint figure that walks in a circle (its heading wraps past +-pi twice),
    /// bobs up and down, swings a limb and slides a translated joint.
    fn turning_motion(frames: usize) -> Motion {
        let joint = |name: &str, parent: Option<usize>, channels: Vec<ChannelKind>| Joint {
            name: name.into(),
            parent,
            offset: Vector3::new(0.0, 1.0, 0.0),
            channels,
            end_site: None,
        };
        use ChannelKind::*;
        let skeleton = Skeleton {
            joints: vec![
                joint(
                    "root",
                    None,
                    vec![
                        Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
                    ],
                ),
                joint("limb", Some(0), vec![Zrotation, Xrotation, Yrotation]),
                joint(
                    "slider",
                    Some(1),
                    vec![
                        Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
                    ],
                ),
            ],
        };
        let poses = (0..frames)
            .map(|i| {
                let t = i as f64 / 30.0;
                let yaw = 1.3 * t;
                let root_rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), yaw)
                    * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2 * (3.0 * t).sin());
                let limb = UnitQuaternion::from_axis_angle(
                    &Unit::new_normalize(Vector3::new(1.0, 0.3, 0.0)),
                    1.2 * (5.0 * t).sin(),
                );
                Pose {
                    translations: vec![
                        Vector3::new(
                            3.0 * yaw.cos(),
                            1.0 + 0.05 * (6.0 * t).sin(),
                            3.0 * yaw.sin(),
                        ),
                        Vector3::new(0.0, 1.0, 0.0),
                        Vector3::new(0.1 * t, 1.0, 0.0),
                    ],
                    rotations: vec![root_rot, limb, UnitQuaternion::identity()],
                }
            })
            .collect();
        Motion {
            name: "turning".into(),
            skeleton,
            fps: 30.0,
            up: Axis::Y,
            poses,
        }
    }

    #[test]
    fn encode_then_decode_gives_the_motion_back() {
        let m = turning_motion(300);
        let enc = ChannelEncoding::fit(ValidMotion::check(&m).unwrap(), m.up.unit()).unwrap();
        assert_eq!(enc.dim(), 3 * 3 + 4 + 3);
        let y = enc.encode(ValidMotion::check(&m).unwrap()).unwrap();
        assert_eq!(y.nrows(), 300);
        let back = enc
            .decode(
                &y,
                m.fps,
                &enc.start_of(ValidMotion::check(&m).unwrap()).unwrap(),
            )
            .unwrap();
        for (a, b) in m.poses.iter().zip(&back.poses) {
            for (p, q) in a.rotations.iter().zip(&b.rotations) {
                assert!(p.angle_to(q) < 1e-9);
            }
            for (p, q) in a.translations.iter().zip(&b.translations) {
                assert!((p - q).norm() < 1e-9, "{p} vs {q}");
            }
        }
    }

    #[test]
    fn channels_are_continuous_while_the_heading_wraps() {
        let m = turning_motion(300);
        let enc = ChannelEncoding::fit(ValidMotion::check(&m).unwrap(), m.up.unit()).unwrap();
        let y = enc.encode(ValidMotion::check(&m).unwrap()).unwrap();
        for i in 1..y.nrows() {
            let jump = (y.row(i) - y.row(i - 1)).amax();
            assert!(jump < 0.5, "jump {jump} at row {i}");
        }
    }

    #[test]
    fn decoding_at_another_rate_keeps_the_speed() {
        let m = turning_motion(61);
        let enc = ChannelEncoding::fit(ValidMotion::check(&m).unwrap(), m.up.unit()).unwrap();
        let y = enc.encode(ValidMotion::check(&m).unwrap()).unwrap();
        // Same rows at twice the rate: half the duration, so half the distance.
        let start = enc.start_of(ValidMotion::check(&m).unwrap()).unwrap();
        let slow = enc.decode(&y, 30.0, &start).unwrap();
        let fast = enc.decode(&y, 60.0, &start).unwrap();
        let d = |m: &Motion| (m.poses[60].translations[0] - m.poses[0].translations[0]).norm();
        assert!(d(&fast) < 0.6 * d(&slow));
    }

    #[test]
    fn bad_matrices_are_rejected() {
        let m = turning_motion(10);
        let enc = ChannelEncoding::fit(ValidMotion::check(&m).unwrap(), m.up.unit()).unwrap();
        let start = enc.start_of(ValidMotion::check(&m).unwrap()).unwrap();
        assert!(matches!(
            enc.decode(&DMatrix::zeros(5, 3), 30.0, &start),
            Err(RetimeError::ColumnCount { .. })
        ));
        let mut y = enc.encode(ValidMotion::check(&m).unwrap()).unwrap();
        y[(4, 2)] = f64::NAN;
        assert!(matches!(
            enc.decode(&y, 30.0, &start),
            Err(RetimeError::NonFiniteChannel {
                row: 4,
                column: 2,
                ..
            })
        ));
    }
}
