//! `onbeat`: beats of a source, feature points of a target, and the transfer of one onto
//! the other, from motion files (BVH, CMU ASF/AMC); the source may also be music
//! (WAV/FLAC/OGG), a beats file (.txt/.beats/.csv) or `--bpm B [--offset S]`. Errors go to
//! stderr with exit status 1; `--json` results go to stdout.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use onbeat::Error;

mod beats_cmd;
mod common;
mod features_cmd;
mod gpdm_cmd;
mod sample_cmd;
mod transfer_cmd;

#[derive(Parser)]
#[command(
    name = "onbeat",
    version,
    about = "Rhythmical motion transfer: put a target motion's key moments on a source's beats"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Beats of a source: a rhythmic motion (ST-PCA rhythm curve, candidates, reference
    /// period), music, a beats file or a BPM grid.
    Beats(beats_cmd::BeatsArgs),
    /// Feature points of a motion (weighted weight effort, motion span, motion density).
    Features(features_cmd::FeaturesArgs),
    /// Re-time TARGET so that its feature points land on SOURCE's beats; writes BVH.
    Transfer(transfer_cmd::TransferArgs),
    /// Write a procedural sample: a motion as BVH (a walker or a bouncing dancer) or a
    /// song with exactly known beats as WAV.
    Sample(sample_cmd::SampleArgs),
    /// Learn a GPDM of TARGET (a motion or a .csv matrix) and write it as JSON.
    Gpdm(gpdm_cmd::GpdmArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("onbeat: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Beats(a) => beats_cmd::beats(a),
        Command::Features(a) => features_cmd::features(a),
        Command::Transfer(a) => transfer_cmd::transfer(a),
        Command::Sample(a) => sample_cmd::sample(a),
        Command::Gpdm(a) => gpdm_cmd::run(a),
    }
}
