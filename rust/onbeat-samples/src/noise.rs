//! Seeded per-joint rotation jitter, standing in for mocap noise.

use nalgebra::{UnitQuaternion, Vector3};
use onbeat_motion::Pose;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Jitter source: every call to [`Jitter::apply`] perturbs each joint rotation by a
/// random rotation whose angle components are `N(0, std^2)` radians.
pub(crate) struct Jitter {
    rng: ChaCha8Rng,
    std: f64,
}

impl Jitter {
    pub(crate) fn new(seed: u64, std: f64) -> Self {
        Jitter {
            rng: ChaCha8Rng::seed_from_u64(seed),
            std,
        }
    }

    /// A uniform draw in [0, 1), for seeded phases.
    pub(crate) fn unit(&mut self) -> f64 {
        use rand::RngExt;
        self.rng.random::<f64>()
    }

    pub(crate) fn apply(&mut self, pose: &mut Pose) {
        if self.std == 0.0 {
            return;
        }
        for r in pose.rotations.iter_mut() {
            let mut g = || -> f64 { StandardNormal.sample(&mut self.rng) };
            let axis = Vector3::new(g(), g(), g()) * self.std;
            *r *= UnitQuaternion::from_scaled_axis(axis);
        }
    }
}
