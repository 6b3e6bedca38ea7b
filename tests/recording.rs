//! Rerun recordings, read back with the official Python package (rerun-sdk 0.36.3).
//!
//! The interpreter comes from `EMBERPATH_PYTHON` or the project's `.venv` (which `.ci/run`
//! makes); without one the read-back is skipped with a printed line, and
//! `EMBERPATH_REQUIRE_RERUN=1` turns that into a failure.

mod common;
mod rerun_check;

use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{emberpath, scratch, stderr};
use rerun_check::{
    assert_verifies, interrupt, numbers, python, read_back, rerun_binary, stand_in_viewer,
    stop_pid, wait_for, wait_until_settled,
};

/// A Rerun server that saves what it receives to `save`, on `port` (or the default).
fn saving_server(py: &Path, save: &Path, port: u16) -> std::process::Child {
    let child = Command::new(rerun_binary(py))
        .args(["--port", &port.to_string(), "--save"])
        .arg(save)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start rerun");
    let up = wait_for(30, || TcpStream::connect(("127.0.0.1", port)).is_ok());
    assert!(up, "the Rerun server did not start on port {port}");
    child
}

fn stop(mut child: std::process::Child) {
    interrupt(child.id());
    if !wait_for(10, || child.try_wait().is_ok_and(|s| s.is_some())) {
        let _ = child.kill();
    }
    let _ = child.wait();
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
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let steps = summary["steps"].as_u64().expect("steps");
    let size = std::fs::metadata(&rrd).expect("the .rrd exists").len();
    println!("recording: {steps} steps, {:.1} MB", size as f64 / 1e6);
    assert!(size <= 50_000_000, "recording is {size} bytes");
    // Only the finished file is left in the folder: no partial files.
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);

    let Some(py) = python() else { return };
    let v = read_back(&py, &rrd);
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
    let logged = numbers(&v["steps"]);
    assert_eq!(
        logged,
        (0..=steps).collect::<Vec<_>>(),
        "every step is on the `step` timeline"
    );
    let route = numbers(&v["route_steps"]);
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

    assert_verifies(&py, &rrd);
}

/// The Rothermel fire's types and spot fires are on the map: the cells alight carry how they
/// burn (surface, torching and crowning here), and the spot fires alight are points.
#[test]
fn a_recording_shows_how_the_cells_burn_and_the_spot_fires() {
    let dir = scratch("fire-types");
    let rrd = dir.join("run.rrd");
    // The default scene in dry fuels under a strong wind, the evacuee on foot.
    let out = emberpath(&[
        "simulate",
        "--scenario",
        "assets/scenarios/crown_fire_spotting.toml",
        "--rrd",
        rrd.to_str().expect("a UTF-8 temporary path"),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let Some(py) = python() else { return };
    let v = read_back(&py, &rrd);
    let types = numbers(&v["fire_types"]);
    println!(
        "fire types on the map: {types:?}; at most {} spot fires alight",
        v["spot_fires_max"]
    );
    for t in [1, 2, 4] {
        assert!(types.contains(&t), "surface, torching, crowning: {types:?}");
    }
    assert!(types.iter().all(|&t| t <= 4), "{types:?}");
    assert!(v["spot_fires_max"].as_u64().unwrap_or(0) > 0, "{v}");
    assert_verifies(&py, &rrd);
}

#[test]
fn an_unwritable_recording_path_fails_before_the_run() {
    let out = emberpath(&["simulate", "--rrd", "/nonexistent-dir/run.rrd"]);
    let err = stderr(&out);
    assert!(!out.status.success());
    assert!(
        err.contains("--rrd /nonexistent-dir/run.rrd: cannot write there")
            && err.contains("/nonexistent-dir cannot be used"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    assert!(
        String::from_utf8_lossy(&out.stdout).is_empty(),
        "no run happened"
    );
}

/// A run that goes on far longer than the test waits: the fire starts in a billion seconds and
/// the evacuee crawls.
const LONG_RUN: &str = r#"
name = "long"
[map]
kind = "generated"
size = 256
seed = 2
[fire]
model = "paper"
[[fire.sources]]
x = 1
y = 1
start_s = 1e9
[[weather]]
time_s = 0
wind_speed_mps = 1.0
wind_from_deg = 90.0
[smoke]
enabled = false
[evacuee]
speed_good_mps = 0.001
speed_bad_mps = 0.001
[planner]
replan = "every-step"
[run]
step_s = 1.0
duration_s = 1e7
"#;

#[test]
fn ctrl_c_term_and_hup_leave_a_complete_recording() {
    for signal in ["INT", "TERM", "HUP"] {
        a_signal_leaves_a_complete_recording(signal);
    }
}

/// A second signal aborts the run: the recording is removed rather than left half-written.
#[test]
fn a_second_signal_removes_the_unfinished_recording() {
    let dir = scratch("twice");
    let scenario = dir.join("long.toml");
    std::fs::write(&scenario, LONG_RUN).expect("write");
    let rrd = dir.join("run.rrd");
    let child = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--scenario"])
        .arg(&scenario)
        .arg("--rrd")
        .arg(&rrd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run");
    assert!(
        wait_for(60, || has_partial(&dir)),
        "the recording never started"
    );
    std::thread::sleep(Duration::from_millis(300));
    // Two signals in a row: the run has no time to finish the file between them.
    send(child.id(), "TERM");
    send(child.id(), "TERM");
    let out = child.wait_with_output().expect("wait");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!has_partial(&dir), "no partial file is left: {err}");
    if rrd.exists() {
        // The first signal's finish may have won the race: then the file is whole.
        let Some(py) = python() else { return };
        assert_verifies(&py, &rrd);
    }
}

/// `--connect` to a port where nothing listens fails within the wait, naming the URL.
#[test]
fn connect_to_no_viewer_fails_within_the_wait() {
    let port = TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let started = std::time::Instant::now();
    let out = emberpath(&["simulate", "--connect", &url]);
    let err = stderr(&out);
    assert!(
        !out.status.success() && out.status.code() != Some(101),
        "{err}"
    );
    assert!(err.contains(&format!("no Rerun viewer at {url}")), "{err}");
    // The default wait is 10 s; far less than the run's length, and bounded.
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "took {:?}",
        started.elapsed()
    );
    let out = emberpath(&["simulate", "--connect", &url, "--connect-wait", "0"]);
    assert!(stderr(&out).contains("waited 0 s"), "{}", stderr(&out));
}

fn has_partial(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(Result::ok)
        .any(|e| e.file_name().to_string_lossy().contains(".partial"))
}

fn send(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
}

fn a_signal_leaves_a_complete_recording(signal: &str) {
    let dir = scratch(&format!("signal-{signal}"));
    let scenario = dir.join("long.toml");
    std::fs::write(&scenario, LONG_RUN).expect("write");
    let rrd = dir.join("run.rrd");
    let child = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--scenario"])
        .arg(&scenario)
        .arg("--rrd")
        .arg(&rrd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run");
    let partial = has_partial;
    assert!(
        wait_for(60, || partial(&dir)),
        "the recording never started"
    );
    // Let a few steps go by, then send the signal (SIGINT is Ctrl-C).
    std::thread::sleep(Duration::from_millis(700));
    send(child.id(), signal);
    let out = child.wait_with_output().expect("wait");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "SIG{signal}: {err}");
    assert!(err.contains("interrupted at step"), "SIG{signal}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(rrd.exists(), "the recording is under its final name");
    assert!(!partial(&dir), "no partial file is left");
    let stopped_at: u64 = err
        .split("interrupted at step ")
        .nth(1)
        .and_then(|t| t.split(':').next())
        .and_then(|n| n.trim().parse().ok())
        .expect("the step it stopped at");
    assert!(stopped_at >= 1, "{err}");

    let Some(py) = python() else { return };
    let v = read_back(&py, &rrd);
    assert_eq!(
        numbers(&v["steps"]),
        (0..=stopped_at).collect::<Vec<_>>(),
        "every step up to the interrupt is in the file"
    );
    assert_verifies(&py, &rrd);
}

#[test]
fn connect_streams_the_run_to_a_rerun_server() {
    let Some(py) = python() else { return };
    let dir = scratch("connect");
    let saved = dir.join("received.rrd");
    let port = TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let server = saving_server(&py, &saved, port);
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--json", "--connect"])
        .arg(format!("rerun+http://127.0.0.1:{port}/proxy"))
        .output()
        .expect("run");
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let steps = summary["steps"].as_u64().expect("steps");
    wait_until_settled(&saved);
    stop(server);
    let v = read_back(&py, &saved);
    assert_eq!(numbers(&v["steps"]), (0..=steps).collect::<Vec<_>>());
    assert_eq!(numbers(&v["route_steps"]).first(), Some(&0));
    assert_eq!(v["blueprints"], 1, "the blueprint travels with the stream");
}

#[test]
fn spawn_starts_a_viewer_and_streams_to_it() {
    let Some(py) = python() else { return };
    if TcpStream::connect(("127.0.0.1", 9876)).is_ok() {
        // `--spawn` reuses a viewer already listening on the default port; this test needs its own.
        panic!("something already listens on port 9876; stop it to run this test");
    }
    let dir = scratch("spawn");
    let saved = dir.join("spawned.rrd");
    let pid_file = dir.join("viewer.pid");
    // A stand-in viewer named `rerun` first on PATH: the real binary, saving what it is sent.
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).expect("dir");
    stand_in_viewer(&py, &bin.join("rerun"), &saved, &pid_file);
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--json", "--spawn"])
        .env("PATH", path)
        .output()
        .expect("run");
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let steps = summary["steps"].as_u64().expect("steps");
    wait_until_settled(&saved);
    // The stand-in keeps listening after the run (a viewer would stay open): stop it.
    let pid = std::fs::read_to_string(&pid_file).expect("the viewer was spawned");
    stop_pid(pid.trim().parse().expect("pid"));
    let v = read_back(&py, &saved);
    assert_eq!(numbers(&v["steps"]), (0..=steps).collect::<Vec<_>>());
}

/// A robust run records what it decides on: P(safe) and the forecast's age per step, the
/// exits, and the risk image of each forecast.
#[test]
fn a_robust_recording_holds_the_forecast_and_p_safe() {
    let dir = scratch("robust");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo_roads.png");
    let scen = dir.join("robust.toml");
    std::fs::write(
        &scen,
        format!(
            r#"
[map]
kind = "file"
path = "{}"
cell_size_m = 5.0
[[fire.sources]]
x = 60
y = 150
radius_cells = 3
[[weather]]
time_s = 0
wind_speed_mps = 0.6
wind_from_deg = 250.0
[smoke]
threshold = 2.0
[evacuee]
start = [17, 200]
goal = [200, 17]
speed_good_mps = 3.0
speed_bad_mps = 1.0
[[evacuee.exits]]
cell = [120, 17]
[planner]
kind = "robust"
[forecast]
members = 6
horizon_s = 600
every_s = 100
[run]
step_s = 10.0
duration_s = 400.0
"#,
            demo.display()
        ),
    )
    .expect("write");
    let rrd = dir.join("robust.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["simulate", "--json", "--scenario"])
        .arg(&scen)
        .arg("--rrd")
        .arg(&rrd)
        .output()
        .expect("run");
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!(
        summary["p_safe_at_departure"].as_f64().is_some(),
        "{summary}"
    );
    let Some(py) = python() else { return };
    let v = read_back(&py, &rrd);
    let entities: Vec<&str> = v["entities"]
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|e| e.as_str())
        .collect();
    for e in [
        "/stats/p_safe",
        "/stats/forecast_age_s",
        "/map/exits",
        "/map/forecast/p_unusable_on_arrival",
    ] {
        assert!(entities.contains(&e), "missing {e}: {entities:?}");
    }
    assert_verifies(&py, &rrd);
}
