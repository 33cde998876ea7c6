//! Prints a summary of a motion file: joints, frames, rate, detected up axis, extent.
//! `cargo run -p onbeat-motion --example inspect -- FILE...`

use std::path::Path;

use onbeat_motion::{load, LoadOptions};

fn main() {
    for arg in std::env::args().skip(1) {
        match load(Path::new(&arg), &LoadOptions::default()) {
            Err(e) => println!("{e}"),
            Ok(m) => {
                let pos = m.positions();
                let mut lo = nalgebra::Vector3::repeat(f64::INFINITY);
                let mut hi = -lo;
                for p in pos.frame(0) {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                println!(
                    "{}: {} joints, {} frames, {} fps, up {:?}, first-frame extent {:.3?}",
                    m.name,
                    m.skeleton.len(),
                    m.frames(),
                    m.fps,
                    m.up,
                    (hi - lo).as_slice()
                );
            }
        }
    }
}
