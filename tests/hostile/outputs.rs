//! Outputs: only regular files are replaced (keeping their mode), a write error names the path
//! and the OS's reason and leaves nothing behind, signals and a full disk stop a run cleanly,
//! `import-osm` writes only maps that `plan` reads, and real extracts stop at the node budget.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use super::common::scratch;
use super::{listing, refused, run_in};

const PLAN: [&str; 7] = [
    "plan",
    "--map",
    "assets/demo_roads.png",
    "--start",
    "20,236",
    "--goal",
    "236,20",
];

fn plan_to(dir: &Path, out: &str) -> Vec<String> {
    let manifest = env!("CARGO_MANIFEST_DIR");
    let mut args: Vec<String> = PLAN.iter().map(|s| s.to_string()).collect();
    args[2] = format!("{manifest}/{}", args[2]);
    args.extend(["--out".into(), dir.join(out).display().to_string()]);
    args
}

#[test]
fn outputs_replace_only_regular_files() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("hostile-outputs");
    std::fs::create_dir(dir.join("folder")).expect("mkdir");
    std::os::unix::fs::symlink("/dev/null", dir.join("null.png")).expect("symlink");
    let fifo_made = Command::new("mkfifo")
        .arg(dir.join("pipe.png"))
        .status()
        .is_ok_and(|s| s.success());
    let mut targets = vec![("folder", "directory"), ("null.png", "character device")];
    if fifo_made {
        targets.push(("pipe.png", "FIFO"));
    }
    for (name, kind) in targets {
        let args = plan_to(&dir, name);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&dir, &args, &[], &[name, kind]);
    }
    assert!(
        std::fs::symlink_metadata(dir.join("null.png"))
            .expect("still there")
            .file_type()
            .is_symlink()
    );
    // A regular file is replaced and keeps its mode.
    let out = dir.join("route.png");
    std::fs::write(&out, "old").expect("write");
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o600)).expect("chmod");
    let args = plan_to(&dir, "route.png");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = run_in(&dir, &args, &[], Duration::from_secs(120));
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let meta = std::fs::metadata(&out).expect("route.png");
    assert_eq!(meta.permissions().mode() & 0o777, 0o600);
    assert!(meta.len() > 100, "the route image was written");
    assert!(!listing(&dir).iter().any(|n| n.contains(".partial")));
    let _ = std::fs::remove_dir_all(dir);
}

/// Every output flag is checked before the work: a million compare runs are refused at once
/// for an --out that could not be written (the watchdog would see them run).
#[test]
fn outputs_are_checked_before_any_work() {
    let dir = scratch("hostile-outputs-first");
    std::fs::create_dir(dir.join("folder")).expect("mkdir");
    let manifest = env!("CARGO_MANIFEST_DIR");
    let map = format!("{manifest}/assets/demo_roads.png");
    let cases: [(&[&str], &str, &str); 5] = [
        (
            &[
                "compare",
                "--runs",
                "1000000",
                "--out",
                "nowhere/shard.json",
            ],
            "--out nowhere/shard.json",
            "nowhere",
        ),
        (
            &["simulate", "--out", "run.json", "--smoke-max-tif", "folder"],
            "--smoke-max-tif folder",
            "directory",
        ),
        (
            &["departure", "--out", "d.png", "--geotiff", "/dev/null"],
            "--geotiff /dev/null",
            "character device",
        ),
        (
            &[
                "plan",
                "--map",
                &map,
                "--start",
                "20,236",
                "--goal",
                "236,20",
                "--geojson",
                "folder",
            ],
            "--geojson folder",
            "directory",
        ),
        (
            &["demo-map", "--out", "folder"],
            "--out folder",
            "directory",
        ),
    ];
    // A recording and a render need the app feature (a build without it refuses them all).
    #[cfg(feature = "app")]
    let app_cases: [(&[&str], &str, &str); 2] = [
        (
            &["simulate", "--rrd", "folder"],
            "--rrd folder",
            "directory",
        ),
        (
            &["render", "--out", "nowhere/r.png"],
            "--out nowhere/r.png",
            "nowhere",
        ),
    ];
    #[cfg(not(feature = "app"))]
    let app_cases: [(&[&str], &str, &str); 0] = [];
    for (args, flag, why) in cases.into_iter().chain(app_cases) {
        refused(&dir, args, &[], &[flag, "cannot write there", why]);
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// A run of 10⁷ s in 1 s steps, the evacuee too slow to arrive and the fire starting after it:
/// far longer than any test waits.
const LONG_RUN: &str = "[map]\nkind = \"generated\"\nsize = 128\n[smoke]\nenabled = false\n\
     [[fire.sources]]\nx = 1\ny = 1\nstart_s = 1e9\n\
     [evacuee]\nspeed_good_mps = 0.001\nspeed_bad_mps = 0.001\n\
     [run]\nstep_s = 1.0\nduration_s = 1e7\n";

/// SIGTERM or SIGHUP during a command with outputs but no recording to finish: exit 130, the
/// message, and nothing written.
#[test]
fn a_signal_during_any_command_leaves_nothing() {
    let dir = scratch("hostile-signals");
    std::fs::write(dir.join("long.toml"), LONG_RUN).expect("write");
    let cases: [(&[&str], &str); 3] = [
        (&["compare", "--runs", "1000000", "--out", "c.json"], "TERM"),
        (
            &["simulate", "--scenario", "long.toml", "--out", "s.json"],
            "HUP",
        ),
        (
            &["simulate", "--scenario", "long.toml", "--out", "s.json"],
            "TERM",
        ),
    ];
    for (args, signal) in cases {
        let before = listing(&dir);
        let child = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args(args)
            .current_dir(&dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn");
        std::thread::sleep(Duration::from_millis(1500));
        let sent = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .expect("kill");
        assert!(sent.success());
        let out = child.wait_with_output().expect("wait");
        let err = String::from_utf8_lossy(&out.stderr);
        let what = format!("SIG{signal} to emberpath {}", args.join(" "));
        assert_eq!(out.status.code(), Some(130), "{what}: {err}");
        assert!(err.contains("interrupted"), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert_eq!(listing(&dir), before, "{what}: files left behind");
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// A full disk: a 1 MiB tmpfs (mounting needs root, or the test says it was skipped).
#[test]
fn a_full_disk_names_the_path_and_leaves_nothing() {
    let dir = scratch("hostile-full");
    let mnt = dir.join("small");
    std::fs::create_dir(&mnt).expect("mkdir");
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
        .arg(&mnt)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        println!("skipped: cannot mount a small tmpfs here (not root)");
        return;
    }
    // Fill it, so that not even a small output fits.
    {
        use std::io::Write as _;
        let mut filler = std::fs::File::create(mnt.join("filler")).expect("filler");
        while filler.write_all(&[0u8; 4096]).is_ok() {}
        let _ = filler.sync_all();
    }
    let args = plan_to(&mnt, "route.png");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    refused(&mnt, &args, &[], &["route.png", "No space left on device"]);
    #[cfg(feature = "app")]
    full_disk_recordings(&dir, &mnt);
    let _ = Command::new("umount").arg(&mnt).status();
    let _ = std::fs::remove_dir_all(dir);
}

/// A recording onto the full disk `mnt`: refused at once, and stopped when its writer dies.
#[cfg(feature = "app")]
fn full_disk_recordings(dir: &Path, mnt: &Path) {
    let rrd = mnt.join("run.rrd");
    let run = refused(
        mnt,
        &["simulate", "--rrd", &rrd.display().to_string()],
        &[],
        &["run.rrd", "No space left on device"],
    );
    assert!(
        !run.stderr.contains("shut down prematurely"),
        "{}",
        run.stderr
    );
    // With room for the start of a recording only, a run of 10⁷ steps stops when its writer
    // dies, not at its end (the watchdog would see).
    std::fs::write(mnt.join("filler"), vec![0u8; 800 << 10]).expect("refill");
    let long = dir.join("long.toml");
    std::fs::write(&long, LONG_RUN).expect("write");
    refused(
        mnt,
        &[
            "simulate",
            "--scenario",
            &long.display().to_string(),
            "--rrd",
            &rrd.display().to_string(),
        ],
        &[],
        &["run.rrd", "No space left on device"],
    );
}

/// The paths of OSM extracts in ../shared/data/osm, or `None` (and a skip line) when one is
/// missing; with EMBERPATH_REQUIRE_DATA=1 a missing one fails the test.
fn osm_extracts<const N: usize>(names: [&str; N]) -> Option<[std::path::PathBuf; N]> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/osm");
    let paths = names.map(|n| data.join(n));
    if let Some(missing) = paths.iter().find(|p| !p.exists()) {
        assert!(
            std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
            "{} is missing and EMBERPATH_REQUIRE_DATA=1",
            missing.display()
        );
        println!("skipped: {} not found", missing.display());
        return None;
    }
    Some(paths)
}

/// Whatever `import-osm` writes, `plan` reads: both apply the same budget of cells.
#[test]
fn import_osm_writes_only_maps_that_plan_reads() {
    let Some([osm]) = osm_extracts(["monaco.osm.gz"]) else {
        return;
    };
    let dir = scratch("hostile-import");
    let limit = [("EMBERPATH_MAX_CELLS", "300000")];
    let (mut written, mut refused_sizes) = (0, 0);
    for cell in ["1", "2", "3", "5", "10"] {
        let out = dir.join(format!("m{cell}.png"));
        let args = [
            "import-osm",
            &osm.display().to_string(),
            "--cell-size-m",
            cell,
            "--out",
            &out.display().to_string(),
        ]
        .map(String::from);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let import = run_in(&dir, &args, &limit, Duration::from_secs(120));
        if import.code == Some(0) {
            written += 1;
            let plan = run_in(
                &dir,
                &[
                    "plan",
                    "--map",
                    &out.display().to_string(),
                    "--start",
                    "0,0",
                    "--goal",
                    "1,1",
                    "--snap",
                ],
                &limit,
                Duration::from_secs(120),
            );
            assert!(
                !plan.stderr.contains("limit") && !plan.stderr.contains("Memory"),
                "plan cannot read what import-osm wrote at {cell} m: {}",
                plan.stderr
            );
        } else {
            refused_sizes += 1;
            assert!(
                import.stderr.contains("over the limit"),
                "{}",
                import.stderr
            );
            assert!(!out.exists());
        }
    }
    assert!(
        written > 0 && refused_sizes > 0,
        "{written} written, {refused_sizes} refused"
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// The node budget stops real extracts, XML and PBF alike, with the limit named.
#[test]
fn the_node_budget_stops_real_extracts() {
    let files = ["andorra.osm.pbf", "andorra.osm.gz", "monaco.osm.gz"];
    let Some(paths) = osm_extracts(files) else {
        return;
    };
    let dir = scratch("hostile-nodes");
    for (f, path) in files.into_iter().zip(paths) {
        let path = path.display().to_string();
        refused(
            &dir,
            &["import-osm", &path, "--out", "m.png"],
            &[("EMBERPATH_MAX_OSM_NODES", "5000")],
            &[f, "more than 5000 nodes", "EMBERPATH_MAX_OSM_NODES"],
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}
