//! Reading Rerun recordings back with the official Python package (rerun-sdk 0.36.3), shared by
//! the recording tests and the app's. The interpreter comes from `EMBERPATH_PYTHON` or the
//! project's `.venv` (which `.ci/run` makes); without one the read-back is skipped with a
//! printed line, and `EMBERPATH_REQUIRE_RERUN=1` turns that into a failure.
// Each test binary uses its own subset of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

pub fn python() -> Option<PathBuf> {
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

/// What `tests/read_rrd.py` finds in a recording.
pub fn read_back(py: &Path, rrd: &Path) -> serde_json::Value {
    let read = Command::new(py)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_rrd.py"))
        .arg(rrd)
        .output()
        .expect("python");
    assert!(
        read.status.success(),
        "{}",
        String::from_utf8_lossy(&read.stderr)
    );
    serde_json::from_slice(&read.stdout).expect("JSON from Python")
}

pub fn numbers(v: &serde_json::Value) -> Vec<u64> {
    v.as_array()
        .expect("list")
        .iter()
        .filter_map(|s| s.as_u64())
        .collect()
}

/// The official verifier accepts the file.
pub fn assert_verifies(py: &Path, rrd: &Path) {
    let verify = Command::new(rerun_binary(py))
        .args(["rrd", "verify"])
        .arg(rrd)
        .output()
        .expect("rerun rrd verify");
    assert!(
        verify.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&verify.stdout),
        String::from_utf8_lossy(&verify.stderr)
    );
}

/// The `rerun` executable itself (the venv's `bin/rerun` is a Python wrapper that does not pass
/// signals on, and the tests below stop the server with one).
pub fn rerun_binary(py: &Path) -> PathBuf {
    let out = Command::new(py)
        .args([
            "-c",
            "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))",
        ])
        .output()
        .expect("python");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
}

/// Sends SIGINT, as Ctrl-C in a terminal does.
pub fn interrupt(pid: u32) {
    let status = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
}

/// Stops a process that is not a `Child` of ours (a spawned viewer): SIGINT as Ctrl-C does, then
/// SIGKILL if it is still there after 10 s (a process started in the background by a
/// non-interactive shell ignores SIGINT), and waits until it is gone.
pub fn stop_pid(pid: u32) {
    // Gone, or a zombie (a viewer the test process spawned itself is never reaped by it).
    let alive = || {
        std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
            let state = stat.rsplit_once(") ").map(|(_, rest)| rest.chars().next());
            state != Some(Some('Z'))
        })
    };
    interrupt(pid);
    if !wait_for(10, || !alive()) {
        let _ = Command::new("kill")
            .args(["-KILL", &pid.to_string()])
            .status();
        assert!(wait_for(10, || !alive()), "process {pid} did not stop");
    }
}

/// Polls `done` every 50 ms for up to `secs` seconds.
pub fn wait_for(secs: u64, mut done: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + Duration::from_secs(secs);
    while Instant::now() < until {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// Waits until a file the Rerun server writes has stopped growing (the stream has drained).
pub fn wait_until_settled(path: &Path) {
    let mut last = (0, Instant::now());
    let settled = wait_for(60, || {
        let size = std::fs::metadata(path).map_or(0, |m| m.len());
        if size != last.0 {
            last = (size, Instant::now());
        }
        size > 0 && last.1.elapsed() > Duration::from_millis(1500)
    });
    assert!(settled, "{} never settled", path.display());
}

/// Writes at `script` a stand-in Rerun viewer: the real binary, saving whatever it is sent to
/// `saved` and its process id to `pid_file` (a viewer stays open after the run: stop it by that
/// id).
pub fn stand_in_viewer(py: &Path, script: &Path, saved: &Path, pid_file: &Path) {
    std::fs::write(
        script,
        format!(
            "#!/bin/sh\necho $$ > '{}'\nexec '{}' --save '{}' \"$@\" >/dev/null 2>&1\n",
            pid_file.display(),
            rerun_binary(py).display(),
            saved.display()
        ),
    )
    .expect("write the stand-in viewer");
    let chmod = Command::new("chmod")
        .arg("+x")
        .arg(script)
        .status()
        .expect("chmod");
    assert!(chmod.success());
}
