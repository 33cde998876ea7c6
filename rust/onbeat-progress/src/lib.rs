//! Progress and cancellation of one long run (a transfer with GPDM training can take
//! seconds to minutes), shared between the thread doing the work and whoever watches it
//! (the Blender add-on's modal timer, through the Python binding).
//!
//! WHY an ambient, per-thread scope instead of a parameter: the points that know how far
//! the work is (the facade between its stages, the GPDM between L-BFGS iterations) sit
//! several layers below the caller, and threading a handle through every options type and
//! signature on the way would touch each crate for a concern none of them has. Here the
//! caller wraps the call in [`scope`]; the work calls [`report`] and [`cancelled`], which
//! are no-ops (and `false`) outside a scope, so tests, the CLI and benches are unchanged.
//! Nested [`span`]s map a stage's own 0..1 onto its share of the whole run.

use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

#[derive(Debug, Default)]
struct Inner {
    cancelled: AtomicBool,
    /// The fraction done, as f64 bits (atomics have no f64).
    fraction: AtomicU64,
    stage: Mutex<String>,
}

/// A run's progress and cancel flag: clone it to the watcher, [`scope`] the work with it.
#[derive(Debug, Clone, Default)]
pub struct Progress {
    inner: Arc<Inner>,
}

impl Progress {
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the run to stop at its next check.
    pub fn cancel(&self) {
        self.inner.cancelled.store(true, Ordering::SeqCst);
    }

    pub fn is_cancelled(&self) -> bool {
        self.inner.cancelled.load(Ordering::SeqCst)
    }

    /// Fraction of the run done, 0..=1, never decreasing.
    pub fn fraction(&self) -> f64 {
        f64::from_bits(self.inner.fraction.load(Ordering::SeqCst))
    }

    /// The stage running now ("" before the first report).
    pub fn stage(&self) -> String {
        self.inner
            .stage
            .lock()
            .map(|s| s.clone())
            .unwrap_or_default()
    }

    fn set(&self, stage: &str, fraction: f64) {
        let f = fraction.clamp(0.0, 1.0);
        // Monotone: a late report of an earlier point never moves the bar back.
        let _ = self
            .inner
            .fraction
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |old| {
                (f > f64::from_bits(old)).then_some(f.to_bits())
            });
        if let Ok(mut s) = self.inner.stage.lock() {
            if s.as_str() != stage {
                stage.clone_into(&mut s);
            }
        }
    }
}

struct Current {
    progress: Progress,
    /// Innermost span first: the share [lo, hi] of the whole run that 0..1 means now.
    spans: Vec<(f64, f64)>,
}

thread_local! {
    static CURRENT: RefCell<Option<Current>> = const { RefCell::new(None) };
}

/// Runs `f` with `progress` as this thread's current run; the previous one (if any) is
/// restored afterwards, also when `f` panics.
pub fn scope<T>(progress: &Progress, f: impl FnOnce() -> T) -> T {
    struct Restore(Option<Current>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let prev = self.0.take();
            CURRENT.with(|c| *c.borrow_mut() = prev);
        }
    }
    let prev = CURRENT.with(|c| {
        c.borrow_mut().replace(Current {
            progress: progress.clone(),
            spans: vec![(0.0, 1.0)],
        })
    });
    let _restore = Restore(prev);
    f()
}

/// Runs `f` as the part [lo, hi] (fractions of the enclosing span) of the current run:
/// [`report`]s inside it map their 0..1 onto that part. Reports `stage` at its start.
pub fn span<T>(stage: &str, lo: f64, hi: f64, f: impl FnOnce() -> T) -> T {
    struct Pop(bool);
    impl Drop for Pop {
        fn drop(&mut self) {
            if self.0 {
                CURRENT.with(|c| {
                    if let Some(cur) = c.borrow_mut().as_mut() {
                        cur.spans.pop();
                    }
                });
            }
        }
    }
    let pushed = CURRENT.with(|c| match c.borrow_mut().as_mut() {
        Some(cur) => {
            let (a, b) = *cur.spans.last().unwrap_or(&(0.0, 1.0));
            cur.spans.push((a + (b - a) * lo, a + (b - a) * hi));
            true
        }
        None => false,
    });
    let _pop = Pop(pushed);
    report(stage, 0.0);
    f()
}

/// The current run is at `fraction` (0..1) of the innermost span, in `stage`.
pub fn report(stage: &str, fraction: f64) {
    CURRENT.with(|c| {
        if let Some(cur) = c.borrow().as_ref() {
            let (a, b) = *cur.spans.last().unwrap_or(&(0.0, 1.0));
            let f = if fraction.is_finite() { fraction } else { 0.0 };
            cur.progress.set(stage, a + (b - a) * f.clamp(0.0, 1.0));
        }
    });
}

/// Whether the current run was asked to stop (false outside a [`scope`]).
pub fn cancelled() -> bool {
    CURRENT.with(|c| {
        c.borrow()
            .as_ref()
            .is_some_and(|cur| cur.progress.is_cancelled())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outside_a_scope_nothing_happens() {
        report("x", 0.5);
        assert!(!cancelled());
        assert_eq!(span("x", 0.2, 0.4, || 7), 7);
    }

    #[test]
    fn spans_map_onto_their_share_and_progress_never_goes_back() {
        let p = Progress::new();
        scope(&p, || {
            span("rhythm", 0.0, 0.5, || report("rhythm", 0.5));
            assert!((p.fraction() - 0.25).abs() < 1e-12);
            span("retime", 0.5, 1.0, || {
                span("gpdm", 0.5, 1.0, || report("gpdm", 0.5));
            });
            assert!((p.fraction() - 0.875).abs() < 1e-12, "{}", p.fraction());
            assert_eq!(p.stage(), "gpdm");
            report("late", 0.1);
            assert!((p.fraction() - 0.875).abs() < 1e-12);
        });
        report("after", 1.0);
        assert!(
            (p.fraction() - 0.875).abs() < 1e-12,
            "no report after the scope"
        );
    }

    #[test]
    fn cancel_is_seen_by_the_working_thread_only_inside_its_scope() {
        let p = Progress::new();
        let watcher = p.clone();
        let worker = std::thread::spawn(move || {
            scope(&p, || {
                while !cancelled() {
                    std::thread::yield_now();
                }
                report("stopped", 0.3);
            });
            cancelled()
        });
        watcher.cancel();
        assert!(!worker.join().unwrap(), "the scope ended with the work");
        assert!(watcher.is_cancelled());
        assert!((watcher.fraction() - 0.3).abs() < 1e-12);
    }

    #[test]
    fn a_panic_inside_restores_the_previous_scope() {
        let outer = Progress::new();
        scope(&outer, || {
            let inner = Progress::new();
            let r = std::panic::catch_unwind(|| scope(&inner, || panic!("boom")));
            assert!(r.is_err());
            report("outer", 0.6);
        });
        assert!((outer.fraction() - 0.6).abs() < 1e-12);
    }
}
