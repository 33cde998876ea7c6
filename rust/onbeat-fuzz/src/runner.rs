//! Runs a target on N generated inputs: catches panics, times every input (a watchdog
//! aborts the process on a hang after writing the input out), measures each input's peak
//! allocation, and keeps every finding with its input.

use crate::alloc;
use crate::rng::Rng;
use crate::targets::Target;
use std::panic::{self, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How a run is done.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Number of inputs.
    pub inputs: u64,
    /// Seed of the input sequence (input `i` depends only on the seed and `i`).
    pub seed: u64,
    /// Index of the first input (a run can be continued where another stopped).
    pub start: u64,
    /// Where findings (and the input of an abort) are written; none: kept in memory only.
    pub findings: Option<PathBuf>,
    /// An input taking longer than this is a finding (not fatal).
    pub slow: Duration,
    /// An input taking longer than this is a hang: written out, then the process aborts.
    pub hang: Duration,
    /// Allowed peak allocation of one input: `per_byte * input length + base` bytes.
    pub alloc_per_byte: usize,
    /// See `alloc_per_byte`.
    pub alloc_base: usize,
    /// Print a progress line to stderr every 100 000 inputs.
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            inputs: 10_000,
            seed: 1,
            start: 0,
            findings: None,
            slow: Duration::from_secs(1),
            hang: Duration::from_secs(30),
            alloc_per_byte: 64,
            alloc_base: 64 << 20,
            progress: false,
        }
    }
}

/// What was wrong with one input.
#[derive(Clone, Debug, PartialEq)]
pub enum FindingKind {
    /// The parser panicked (the message).
    Panic(String),
    /// It took this many seconds.
    Slow(f64),
    /// It allocated this many bytes at its peak, more than the input justifies.
    Allocation(usize),
}

/// One finding: the input's index in the run, what happened, the input itself.
#[derive(Clone, Debug)]
pub struct Finding {
    pub index: u64,
    pub kind: FindingKind,
    pub input: Vec<u8>,
}

/// Figures of one run.
#[derive(Clone, Debug)]
pub struct Report {
    pub target: &'static str,
    pub inputs: u64,
    /// Inputs the parser accepted (the rest were rejected with an error).
    pub accepted: u64,
    pub bytes: u64,
    pub seconds: f64,
    pub slowest: f64,
    /// Largest per-input peak allocation above the live bytes at its start.
    pub peak_bytes: usize,
    pub findings: Vec<Finding>,
}

impl Report {
    /// One line of figures.
    pub fn summary(&self) -> String {
        format!(
            "{}: {} inputs ({} accepted, {:.1} MB) in {:.1} s = {:.0} inputs/s; slowest {:.1} ms; peak allocation {:.1} MB; {} findings",
            self.target,
            self.inputs,
            self.accepted,
            self.bytes as f64 / 1e6,
            self.seconds,
            self.inputs as f64 / self.seconds.max(1e-9),
            self.slowest * 1e3,
            self.peak_bytes as f64 / 1e6,
            self.findings.len()
        )
    }
}

thread_local! {
    static PANIC_MESSAGE: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".into()
    }
}

/// Input `index` of a run: a fresh generated file, a mutated generated one, or a mutated
/// seed (a real file's excerpt).
pub fn input(target: &Target, seeds: &[Vec<u8>], seed: u64, index: u64) -> Vec<u8> {
    let mut rng = Rng::new(seed.wrapping_mul(0x1000_0000_01B3) ^ index);
    let roll = rng.below(10);
    if roll < 3 || seeds.is_empty() {
        let fresh = (target.generate)(&mut rng);
        if roll == 0 {
            fresh
        } else {
            (target.mutate)(&fresh, target.dictionary, &mut rng)
        }
    } else {
        let seed_input: &Vec<u8> = rng.pick(seeds);
        (target.mutate)(seed_input, target.dictionary, &mut rng)
    }
}

/// Runs `target` on `options.inputs` inputs (on the calling thread).
pub fn run(target: &Target, options: &RunOptions) -> Report {
    let seeds = (target.seeds)();
    if let Some(dir) = &options.findings {
        let _ = std::fs::create_dir_all(dir);
        let path = dir.join(format!("{}-abort.bin", target.name));
        if let Ok(file) = std::fs::File::create(&path) {
            alloc::arm(file);
        }
    }
    // Watchdog: an input still running after `hang` is written out and the process ends.
    let started = Arc::new(AtomicU64::new(0));
    let done = Arc::new(AtomicBool::new(false));
    let clock = Instant::now();
    let watchdog = {
        let (started, done, hang) = (started.clone(), done.clone(), options.hang);
        let name = target.name;
        std::thread::spawn(move || {
            while !done.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(50));
                let s = started.load(Ordering::SeqCst);
                if s != 0 && clock.elapsed().as_nanos() as u64 - s > hang.as_nanos() as u64 {
                    eprintln!("onbeat-fuzz: {name}: an input ran longer than {hang:?}; input written to the dump file");
                    alloc::dump_current();
                    std::process::abort();
                }
            }
        })
    };
    let previous_hook = panic::take_hook();
    panic::set_hook(Box::new(|info| {
        let text = panic_text(info.payload());
        let location = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        PANIC_MESSAGE.with(|m| *m.borrow_mut() = Some(format!("{text}{location}")));
    }));
    let mut report = Report {
        target: target.name,
        inputs: 0,
        accepted: 0,
        bytes: 0,
        seconds: 0.0,
        slowest: 0.0,
        peak_bytes: 0,
        findings: Vec::new(),
    };
    let t0 = Instant::now();
    for index in options.start..options.start + options.inputs {
        let data = input(target, &seeds, options.seed, index);
        alloc::set_current(&data);
        let base = alloc::reset_peak();
        started.store(clock.elapsed().as_nanos().max(1) as u64, Ordering::SeqCst);
        let t = Instant::now();
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| (target.call)(&data)));
        let elapsed = t.elapsed().as_secs_f64();
        started.store(0, Ordering::SeqCst);
        let peak = alloc::peak().saturating_sub(base);
        alloc::clear_current();
        report.inputs += 1;
        report.bytes += data.len() as u64;
        report.slowest = report.slowest.max(elapsed);
        report.peak_bytes = report.peak_bytes.max(peak);
        let mut kinds = Vec::new();
        match outcome {
            Ok(true) => report.accepted += 1,
            Ok(false) => {}
            Err(payload) => {
                let message = PANIC_MESSAGE
                    .with(|m| m.borrow_mut().take())
                    .unwrap_or_else(|| panic_text(&*payload));
                kinds.push(FindingKind::Panic(message));
            }
        }
        if elapsed > options.slow.as_secs_f64() {
            kinds.push(FindingKind::Slow(elapsed));
        }
        let budget = options
            .alloc_per_byte
            .saturating_mul(data.len())
            .saturating_add(options.alloc_base);
        if alloc::installed() && peak > budget {
            kinds.push(FindingKind::Allocation(peak));
        }
        if options.progress && (index + 1 - options.start).is_multiple_of(100_000) {
            let s = t0.elapsed().as_secs_f64();
            eprintln!(
                "onbeat-fuzz: {}: {} inputs (to index {}), {:.0} inputs/s, {} findings",
                target.name,
                index + 1 - options.start,
                index,
                (index + 1 - options.start) as f64 / s,
                report.findings.len()
            );
        }
        for kind in kinds {
            if let Some(dir) = &options.findings {
                save(dir, target.name, index, &kind, &data);
            }
            report.findings.push(Finding {
                index,
                kind,
                input: data.clone(),
            });
        }
    }
    report.seconds = t0.elapsed().as_secs_f64();
    panic::set_hook(previous_hook);
    done.store(true, Ordering::Relaxed);
    let _ = watchdog.join();
    report
}

fn save(dir: &std::path::Path, name: &str, index: u64, kind: &FindingKind, data: &[u8]) {
    let tag = match kind {
        FindingKind::Panic(_) => "panic",
        FindingKind::Slow(_) => "slow",
        FindingKind::Allocation(_) => "alloc",
    };
    let _ = std::fs::write(dir.join(format!("{name}-{tag}-{index}.bin")), data);
    use std::io::Write;
    if let Ok(mut log) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("findings.log"))
    {
        let _ = writeln!(log, "{name} input {index}: {kind:?}");
    }
}

/// Runs `f` on a thread with an 8 MiB stack, the size of a program's main thread (where
/// the CLI and Blender call the parsers), so that deep inputs are judged as there.
pub fn on_main_sized_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(f)
        .expect("spawn the fuzz thread")
        .join()
        .expect("the fuzz thread ended")
}
