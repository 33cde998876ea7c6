//! The short fuzz run of CI: every parser target on a few thousand generated inputs (the
//! long run is `scripts/fuzz`, 10^6 inputs a target). Any panic, slow input or
//! disproportionate allocation fails the test with the finding's input shown.

use onbeat_fuzz::alloc::CappedAlloc;
use onbeat_fuzz::runner::on_main_sized_stack;
use onbeat_fuzz::{run, RunOptions, TARGETS};

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc;

#[test]
fn every_parser_survives_a_short_fuzz_run() {
    // One test, so the runner's panic hook never overlaps another test's panics.
    for t in TARGETS {
        let report = on_main_sized_stack(move || {
            run(
                t,
                &RunOptions {
                    inputs: 4000,
                    seed: 20261215,
                    ..RunOptions::default()
                },
            )
        });
        println!("{}", report.summary());
        assert_eq!(report.inputs, 4000);
        if let Some(f) = report.findings.first() {
            panic!(
                "{}: input {} {:?}; input:\n{}",
                t.name,
                f.index,
                f.kind,
                String::from_utf8_lossy(&f.input[..f.input.len().min(2000)])
            );
        }
        // The inputs must exercise the accepting paths too, not only the first error.
        assert!(
            report.accepted > 0,
            "{}: no input was accepted: the generators are broken",
            t.name
        );
    }
}
