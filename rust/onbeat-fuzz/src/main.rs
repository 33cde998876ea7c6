//! `onbeat-fuzz`: runs the parser fuzz targets and prints their figures.
//!
//! `onbeat-fuzz [--inputs N] [--seed S] [--start I] [--findings DIR] [TARGET...]`
//! (default: every target, 10^6 inputs each from index 0, seed 1, findings in
//! `target/fuzz-findings`);
//! `onbeat-fuzz --replay TARGET FILE` runs one saved input and prints the outcome.
//! Exit status 1 when there was a finding.

use onbeat_fuzz::alloc::CappedAlloc;
use onbeat_fuzz::{run, target, RunOptions, TARGETS};
use std::path::PathBuf;
use std::process::ExitCode;

#[global_allocator]
static ALLOC: CappedAlloc = CappedAlloc;

fn usage() -> ExitCode {
    let names: Vec<&str> = TARGETS.iter().map(|t| t.name).collect();
    eprintln!(
        "usage: onbeat-fuzz [--inputs N] [--seed S] [--start I] [--findings DIR] [TARGET...]\n       onbeat-fuzz --replay TARGET FILE\ntargets: {}",
        names.join(", ")
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut options = RunOptions {
        inputs: 1_000_000,
        findings: Some(PathBuf::from("target/fuzz-findings")),
        progress: true,
        ..RunOptions::default()
    };
    let mut names = Vec::new();
    let mut i = 0;
    while i < args.len() {
        let value = args.get(i + 1);
        match (args[i].as_str(), value) {
            ("--inputs", Some(v)) => match v.parse() {
                Ok(n) => options.inputs = n,
                Err(_) => return usage(),
            },
            ("--seed", Some(v)) => match v.parse() {
                Ok(n) => options.seed = n,
                Err(_) => return usage(),
            },
            ("--start", Some(v)) => match v.parse() {
                Ok(n) => options.start = n,
                Err(_) => return usage(),
            },
            ("--findings", Some(v)) => options.findings = Some(PathBuf::from(v)),
            ("--replay", Some(t)) => {
                let (Some(target), Some(file)) = (target(t), args.get(i + 2)) else {
                    return usage();
                };
                let data = match std::fs::read(file) {
                    Ok(d) => d,
                    Err(e) => {
                        eprintln!("onbeat-fuzz: cannot read {file}: {e}");
                        return ExitCode::from(2);
                    }
                };
                let t = std::time::Instant::now();
                let accepted = (target.call)(&data);
                println!(
                    "{}: {} ({} bytes) {} in {:.3} s",
                    target.name,
                    file,
                    data.len(),
                    if accepted {
                        "accepted"
                    } else {
                        "rejected with an error"
                    },
                    t.elapsed().as_secs_f64()
                );
                return ExitCode::SUCCESS;
            }
            ("-h" | "--help", _) => return usage(),
            (name, _) if target(name).is_some() => {
                names.push(name.to_string());
                i += 1;
                continue;
            }
            _ => return usage(),
        }
        i += 2;
    }
    if names.is_empty() {
        names = TARGETS.iter().map(|t| t.name.to_string()).collect();
    }
    let mut findings = 0;
    for name in names {
        let Some(t) = target(&name) else {
            return usage();
        };
        let opts = options.clone();
        let report = onbeat_fuzz::runner::on_main_sized_stack(move || run(t, &opts));
        println!("{}", report.summary());
        for f in &report.findings {
            println!("  finding: input {} {:?}", f.index, f.kind);
        }
        findings += report.findings.len();
    }
    if findings > 0 {
        if let Some(dir) = &options.findings {
            println!("findings written to {}", dir.display());
        }
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
