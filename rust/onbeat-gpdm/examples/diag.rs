//! Development aid: training record on the synthetic periodic motion.
use nalgebra::DMatrix;
use onbeat_gpdm::GpdmParams;
fn main() {
    let all = DMatrix::from_fn(90, 12, |t, j| {
        let phi = std::f64::consts::TAU * t as f64 / 30.0;
        let j = j as f64;
        (1.0 + 0.1 * j) * (phi + 0.5 * j).sin() + 0.3 * (2.0 * phi + 0.9 * j).cos()
    });
    let train = DMatrix::from_fn(45, 12, |i, j| all[(2 * i, j)]);
    for it in [0, 10, 25, 50, 100, 300, 1000] {
        let p = if it == 1000 {
            GpdmParams::new()
        } else {
            GpdmParams::new().max_iterations(it).tolerance(0.0)
        };
        let m = p.fit(&train).unwrap();
        let x = m.latent();
        let mut e = 0.0;
        for i in 0..44 {
            let mid: Vec<f64> = (0..3).map(|c| 0.5 * (x[(i, c)] + x[(i + 1, c)])).collect();
            let (pose, _) = m.predict(&mid).unwrap();
            e += (pose - all.row(2 * i + 1).transpose()).norm() / 44.0 / 12f64.sqrt();
        }
        println!(
            "err {e:.4} iterations {} corr {:.4}",
            m.model().iterations,
            m.neighbour_correlation()
        );
        let md = m.model();
        println!(
            "{it}: obj {:.2} {:?} {:?} {:?} w0 {:.3}",
            md.objective, md.kernel_pose, md.kernel_dynamics, md.stop_reason, md.scales[0]
        );
    }
}
