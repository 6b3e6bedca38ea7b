//! Helpers shared by the integration tests that run the `emberpath` binary.
// Each test binary uses its own subset of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn emberpath(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run emberpath")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh scratch folder for one test: removed when the test passes, kept when it fails (to
/// look at). Each run first sweeps the folders that runs killed before their end left behind.
pub fn scratch(name: &str) -> Scratch {
    sweep_stale_scratch();
    let dir = std::env::temp_dir().join(format!("emberpath-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    Scratch(dir)
}

/// A test's scratch folder, read as its path.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // A failing test's outputs stay for whoever looks into the failure.
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Removes the tests' folders (`emberpath-…-<pid>` in the temporary folder) whose process is
/// gone: a failed test's, or one in a static, kept until now. Once per test binary, and only
/// where `/proc` tells which processes live.
fn sweep_stale_scratch() {
    static SWEPT: std::sync::Once = std::sync::Once::new();
    SWEPT.call_once(|| {
        if !Path::new("/proc/self").exists() {
            return;
        }
        let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            let Some(name) = name.to_str() else { continue };
            let pid = name.rsplit('-').next().and_then(|p| p.parse::<u32>().ok());
            if let (true, Some(pid)) = (name.starts_with("emberpath-"), pid)
                && pid != std::process::id()
                && !Path::new("/proc").join(pid.to_string()).exists()
            {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
    });
}

/// A failure: non-zero exit, the expected words on stderr, and no panic.
pub fn assert_fails_with(o: &Output, words: &[&str]) {
    let err = stderr(o);
    assert!(!o.status.success(), "expected failure, got success: {err}");
    assert!(!err.contains("panicked"), "panicked: {err}");
    for w in words {
        assert!(err.contains(w), "stderr lacks {w:?}: {err}");
    }
}
