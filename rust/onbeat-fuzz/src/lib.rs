//! Fuzzing of onbeat's parsers on the stable toolchain (cargo-fuzz needs nightly).
//!
//! Why not coverage-guided: the parsers are line/token based, so mutating real files and
//! generated ones at the token level (numbers swapped for NaN, huge or negative values,
//! keywords inserted, lines repeated or cut, headers lying about frame counts, deep
//! hierarchies) reaches their error paths without instrumentation, and needs no nightly
//! compiler or external tool.
//!
//! - [`rng`]: a seeded generator (same seed, same inputs);
//! - [`mutate`]: token-level and byte-level mutations of text, field-level ones of binary files;
//! - [`gen`]: generated BVH, ASF, AMC and CSV files (valid and almost valid);
//! - [`music`]: onbeat-music's beats-file dialects and WAV files (generated, seeded, checked);
//! - [`targets`]: one entry per parser: its seeds and how to call it;
//! - [`alloc`]: a counting global allocator with a hard cap (an input that asks for more
//!   is written out before the process aborts) and per-input peaks;
//! - [`runner`]: runs a target on N inputs, catching panics, timing each input and
//!   writing every finding to a directory.

pub mod alloc;
pub mod gen;
pub mod music;
pub mod mutate;
pub mod rng;
pub mod runner;
pub mod targets;

pub use runner::{run, Finding, FindingKind, Report, RunOptions};
pub use targets::{target, Target, TARGETS};
