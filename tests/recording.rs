//! Rerun recordings, read back with the official Python package (rerun-sdk 0.36.3).
//!
//! The interpreter comes from `EMBERPATH_PYTHON` or the project's `.venv` (which `.ci/run`
//! makes); without one the read-back is skipped with a printed line, and
//! `EMBERPATH_REQUIRE_RERUN=1` turns that into a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn python() -> Option<PathBuf> {
    let candidate = std::env::var_os("EMBERPATH_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"));
    let works = Command::new(&candidate)
        .args(["-c", "import rerun"])
        .output()
        .is_ok_and(|o| o.status.success());
    if works {
        return Some(candidate);
    }
    assert!(
        std::env::var("EMBERPATH_REQUIRE_RERUN").as_deref() != Ok("1"),
        "no Python with rerun-sdk at {} and EMBERPATH_REQUIRE_RERUN=1",
        candidate.display()
    );
    println!(
        "skipped: no Python with rerun-sdk at {} (set EMBERPATH_PYTHON)",
        candidate.display()
    );
    None
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("emberpath-rrd-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

#[test]
fn a_recording_reads_back_with_every_step_and_route() {
    let dir = scratch("default");
    let rrd = dir.join("run.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--json", "--rrd"])
        .arg(&rrd)
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let steps = summary["steps"].as_u64().expect("steps");
    let size = std::fs::metadata(&rrd).expect("the .rrd exists").len();
    println!("recording: {steps} steps, {:.1} MB", size as f64 / 1e6);
    assert!(size <= 50_000_000, "recording is {size} bytes");
    // Only the finished file is left in the folder: no partial files.
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);

    let Some(py) = python() else { return };
    let read = Command::new(&py)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_rrd.py"))
        .arg(&rrd)
        .output()
        .expect("python");
    assert!(
        read.status.success(),
        "{}",
        String::from_utf8_lossy(&read.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&read.stdout).expect("JSON from Python");
    let entities: Vec<&str> = v["entities"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|e| e.as_str())
        .collect();
    for e in [
        "/map/roads",
        "/map/fire",
        "/map/smoke",
        "/map/route",
        "/map/evacuee",
        "/map/start",
        "/map/goal",
        "/world/terrain",
        "/world/smoke",
        "/world/route",
        "/world/evacuee",
        "/stats/route_cost",
        "/stats/burned_area_cells",
        "/stats/replan_ms",
        "/log",
    ] {
        assert!(entities.contains(&e), "missing {e}: {entities:?}");
    }
    let static_entities: Vec<&str> = v["static"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|e| e.as_str())
        .collect();
    assert!(static_entities.contains(&"/map/roads") && static_entities.contains(&"/world/terrain"));
    let logged: Vec<u64> = v["steps"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|s| s.as_u64())
        .collect();
    assert_eq!(
        logged,
        (0..=steps).collect::<Vec<_>>(),
        "every step is on the `step` timeline"
    );
    let route: Vec<u64> = v["route_steps"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|s| s.as_u64())
        .collect();
    assert_eq!(route.first(), Some(&0), "a route from the start");
    for s in 0..=steps {
        assert!(
            route.iter().any(|&r| r <= s),
            "no route strip in effect at step {s}"
        );
    }
    assert!(
        route.len() as u64 >= steps / 2,
        "the route is logged as it changes ({} of {steps})",
        route.len()
    );
    assert_eq!(v["recordings"], 1);
    assert_eq!(v["blueprints"], 1);

    // The official verifier accepts the file.
    let rerun = py.with_file_name("rerun");
    let verify = Command::new(&rerun)
        .args(["rrd", "verify"])
        .arg(&rrd)
        .output()
        .expect("rerun rrd verify");
    assert!(
        verify.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&verify.stdout),
        String::from_utf8_lossy(&verify.stderr)
    );
}

#[test]
fn an_unwritable_recording_path_fails_before_the_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--rrd", "/nonexistent-dir/run.rrd"])
        .output()
        .expect("run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("cannot write the recording /nonexistent-dir/run.rrd"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    assert!(
        String::from_utf8_lossy(&out.stdout).is_empty(),
        "no run happened"
    );
}
