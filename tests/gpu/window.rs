//! The real app in a real window (under Xvfb), started as a user starts it.

use std::path::PathBuf;
use std::process::Command;

use crate::harness::{gpu, require_gpu};

pub fn xvfb() -> Option<(std::process::Child, String)> {
    let display = format!(":{}", 90 + std::process::id() % 500);
    match Command::new("Xvfb")
        .args([&display, "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        Ok(child) => {
            std::thread::sleep(std::time::Duration::from_millis(1500));
            Some((child, display))
        }
        Err(e) => {
            assert!(
                !require_gpu(),
                "EMBERPATH_REQUIRE_GPU=1 but Xvfb could not start: {e}"
            );
            println!("skipped: no Xvfb ({e})");
            None
        }
    }
}

#[test]
fn the_app_opens_a_real_window_and_shows_the_scene() {
    if gpu().is_none() {
        return;
    }
    let Some((mut server, display)) = xvfb() else {
        return;
    };
    let dir = crate::common::scratch("gpu-window");
    let shot: PathBuf = dir.join("window.png");
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).expect("runtime dir");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).expect("chmod");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(["--frames", "30", "--screenshot"])
        .arg(&shot)
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &runtime)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run the app");
    let _ = server.kill();
    let _ = server.wait();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the app failed: {err}");
    let img = image::open(&shot).expect("screenshot").to_rgb8();
    assert!(
        img.width() >= 800 && img.height() >= 500,
        "{}×{}",
        img.width(),
        img.height()
    );
    // Non-blank: the scene's green valleys (the natural palette it opens in) and the panel's
    // greys are both there.
    let mut colours = std::collections::HashSet::new();
    let mut green = 0;
    for p in img.pixels() {
        colours.insert(p.0);
        let [r, g, b] = p.0;
        if g > r.saturating_add(15) && g > b.saturating_add(15) {
            green += 1;
        }
    }
    assert!(
        colours.len() > 50,
        "only {} colours: blank window?",
        colours.len()
    );
    assert!(
        green > 2000,
        "only {green} green ground pixels in the window"
    );
}
