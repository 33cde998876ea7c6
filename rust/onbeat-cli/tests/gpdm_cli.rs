//! `onbeat gpdm` from outside: the raw CMU AMC reproduces the paper's training matrix
//! (and the reference code's objective at the start), the JSON model has the issue's
//! fields, a `.csv` matrix is taken as it is, and bad arguments fail with a message.

use std::path::PathBuf;
use std::process::Command;

use onbeat::onbeat_gpdm::GpdmModel;

const BIN: &str = env!("CARGO_BIN_EXE_onbeat");

/// The GPDM oracle's walk matrix ($ONBEAT_DATA or ../shared/data), as the argument
/// string the spawned binary is given.
fn walk_csv() -> String {
    onbeat_testdata::gpdm_walk_csv()
        .to_str()
        .expect("the data path is UTF-8")
        .to_owned()
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("onbeat-gpdm-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn gpdm(args: &[&str]) -> (bool, String) {
    let out = Command::new(BIN).arg("gpdm").args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn model(path: &PathBuf) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn amc_positions_reproduce_the_paper_training_set() {
    let dir = scratch("amc");
    let out = dir.join("model.json");
    let amc = onbeat_testdata::cmu::path("02_01.amc");
    let amc = amc.to_str().expect("the data path is UTF-8");
    let (ok, err) = gpdm(&[
        amc,
        "--frames",
        "14:149",
        "--channels",
        "positions",
        "--max-iterations",
        "30",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let m = model(&out);
    for key in GpdmModel::REQUIRED_KEYS {
        assert!(m.get(key).is_some(), "missing {key}");
    }
    let data = m["data"].as_array().unwrap();
    assert_eq!((data.len(), data[0].as_array().unwrap().len()), (136, 90));
    let initial = m["objective_initial"].as_f64().unwrap();
    assert!((initial - 8608.470).abs() < 5e-3, "{initial}");
    let objective = m["objective"].as_f64().unwrap();
    assert!(objective < initial);
    let trace = m["trace"].as_array().unwrap();
    assert_eq!(trace.len() as u64, m["iterations"].as_u64().unwrap() + 1);
    assert_eq!(
        m["latent"].as_array().unwrap()[0].as_array().unwrap().len(),
        3
    );
    assert!(m["kernel_dynamics"]["linear"]
        .as_f64()
        .is_some_and(|v| v > 0.0));
}

#[test]
fn csv_matrices_are_taken_as_they_are_and_bad_arguments_fail() {
    let dir = scratch("csv");
    let out = dir.join("model.json");
    let o = out.to_str().unwrap();
    let walk_csv = walk_csv();
    let walk_csv = walk_csv.as_str();
    let (ok, err) = gpdm(&[walk_csv, "--balanced", "--max-iterations", "0", "-o", o]);
    assert!(ok, "{err}");
    let m = model(&out);
    assert!((m["objective_initial"].as_f64().unwrap() - 14859.342).abs() < 5e-3);
    assert_eq!(m["balance"].as_f64().unwrap(), 30.0);
    let (ok, err) = gpdm(&[
        walk_csv,
        "--frames",
        "0:19",
        "--max-iterations",
        "3",
        "-o",
        o,
    ]);
    assert!(ok, "{err}");
    assert_eq!(model(&out)["data"].as_array().unwrap().len(), 20);

    let (ok, err) = gpdm(&[walk_csv, "--frames", "5:2", "-o", o]);
    assert!(!ok && err.contains("frames"), "{err}");
    let (ok, err) = gpdm(&[walk_csv, "--frames", "0:500", "-o", o]);
    assert!(!ok && err.contains("0:500") && err.contains("136"), "{err}");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "1,2,3\n4,x,6\n").unwrap();
    let (ok, err) = gpdm(&[bad.to_str().unwrap(), "-o", o]);
    assert!(!ok && err.contains(":2: column 2"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
