//! Hostile inputs, one class per test (issue 12): each gives a non-zero exit that is not a
//! panic, a message naming the file and the problem, a peak memory under 1 GB (the child's
//! own, from `wait4`), no hang, and no file left behind in its folder.

#[path = "../common/mod.rs"]
mod common;
mod files;
mod fuzz;
mod outputs;

use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::scratch;

/// What a run of the binary did.
pub struct Run {
    pub code: Option<i32>,
    pub signal: Option<i32>,
    pub stderr: String,
    pub max_rss_bytes: u64,
    pub elapsed: Duration,
    pub killed_by_watchdog: bool,
}

/// Runs `emberpath args` in `dir` with `env`, measuring its peak memory; killed after
/// `timeout`.
// The child is reaped by `wait4` below (which also reports its peak memory), not `Child::wait`.
#[allow(clippy::zombie_processes)]
pub fn run_in(dir: &Path, args: &[&str], env: &[(&str, &str)], timeout: Duration) -> Run {
    let mut child = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn emberpath");
    let pid = child.id() as libc::pid_t;
    let mut pipe = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = pipe.read_to_string(&mut text);
        text
    });
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let killed = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let watchdog = {
        let (done, killed) = (done.clone(), killed.clone());
        std::thread::spawn(move || {
            let start = Instant::now();
            while start.elapsed() < timeout {
                if done.load(std::sync::atomic::Ordering::SeqCst) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            killed.store(true, std::sync::atomic::Ordering::SeqCst);
            // SAFETY: `pid` is our child, not yet reaped (wait4 below reaps it).
            unsafe { libc::kill(pid, libc::SIGKILL) };
        })
    };
    let start = Instant::now();
    let mut status = 0;
    // SAFETY: rusage is plain data; wait4 fills it for the child we spawned.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(reaped, pid, "wait4");
    let elapsed = start.elapsed();
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    let _ = watchdog.join();
    let stderr = reader.join().expect("stderr reader");
    Run {
        code: libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status)),
        signal: libc::WIFSIGNALED(status).then(|| libc::WTERMSIG(status)),
        stderr,
        // Linux reports ru_maxrss in kilobytes.
        max_rss_bytes: usage.ru_maxrss as u64 * 1024,
        elapsed,
        killed_by_watchdog: killed.load(std::sync::atomic::Ordering::SeqCst),
    }
}

/// The names in a folder.
pub fn listing(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

const ONE_GB: u64 = 1 << 30;

/// Runs a hostile case and checks everything the issue asks of it; returns the run.
pub fn refused(dir: &Path, args: &[&str], env: &[(&str, &str)], words: &[&str]) -> Run {
    let before = listing(dir);
    let run = run_in(dir, args, env, Duration::from_secs(120));
    let what = format!("emberpath {}", args.join(" "));
    assert!(!run.killed_by_watchdog, "{what}: hung (killed after 120 s)");
    assert_eq!(run.signal, None, "{what}: died of a signal: {}", run.stderr);
    let code = run.code.expect("exit code");
    assert!(code != 0, "{what}: accepted (exit 0): {}", run.stderr);
    assert!(code != 101, "{what}: panicked (exit 101): {}", run.stderr);
    assert!(
        !run.stderr.contains("panicked"),
        "{what}: panicked: {}",
        run.stderr
    );
    for w in words {
        assert!(
            run.stderr.contains(w),
            "{what}: the message lacks {w:?}: {}",
            run.stderr
        );
    }
    assert!(
        run.max_rss_bytes < ONE_GB,
        "{what}: peak memory {} MB",
        run.max_rss_bytes >> 20
    );
    let after = listing(dir);
    assert_eq!(after, before, "{what}: files left behind or removed");
    run
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write input");
    p
}

#[test]
fn declared_sizes_over_the_budget_are_refused_before_allocation() {
    let dir = scratch("hostile-sizes");
    write(
        &dir,
        "huge.map",
        "type octile\nheight 4294967295\nwidth 4294967295\nmap\n",
    );
    write(
        &dir,
        "big.map",
        "type octile\nheight 200000\nwidth 200000\nmap\n....\n",
    );
    let plan =
        |map: &str| ["plan", "--map", map, "--start", "0,0", "--goal", "1,1"].map(String::from);
    for map in ["huge.map", "big.map"] {
        let args = plan(map);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(
            &dir,
            &args,
            &[],
            &[map, "over the limit of 100000000 cells"],
        );
    }
    files::png_declaring(&dir.join("wide.png"), 13_000, 13_000);
    refused(
        &dir,
        &[
            "plan", "--map", "wide.png", "--start", "0,0", "--goal", "1,1",
        ],
        &[],
        &["wide.png", "13000×13000", "over the limit"],
    );
    // The limit is the budget's: raised, the same image passes the size check (and is then
    // refused as the truncated image it is, still without a panic).
    let raised = refused(
        &dir,
        &[
            "plan",
            "--map",
            "wide.png",
            "--start",
            "0,0",
            "--goal",
            "1,1",
            "--max-cells",
            "200000000",
        ],
        &[("EMBERPATH_MAX_IMAGE_BYTES", "600000000")],
        &["wide.png"],
    );
    assert!(!raised.stderr.contains("13000×13000"), "{}", raised.stderr);

    // Elevation models and rasters, through a scenario on a georeferenced mask.
    files::georeferenced_mask(&dir, "roads", |_| {});
    write(
        &dir,
        "wide.asc",
        "ncols 10000000000\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n",
    );
    write(
        &dir,
        "square.asc",
        "ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n",
    );
    files::tiff_declaring(&dir.join("huge.tif"), u32::MAX, u32::MAX);
    files::tiff_declaring(&dir.join("square.tif"), 100_000, 100_000);
    assert!(
        std::fs::metadata(dir.join("square.tif"))
            .expect("tif")
            .len()
            < 600
    );
    for dem in ["wide.asc", "square.asc", "huge.tif", "square.tif"] {
        let scenario = format!("dem-{dem}.toml");
        files::scenario_on_mask(
            &dir,
            &scenario,
            "roads",
            &format!("[terrain]\ndem = \"{dem}\""),
        );
        refused(
            &dir,
            &["simulate", "--scenario", &scenario],
            &[],
            &[dem, "over the limit"],
        );
        std::fs::remove_file(dir.join(&scenario)).expect("rm");
    }
    // A map within the cells' budget can still be too big to simulate: the World's memory is
    // estimated per fire model (and its forecast ensemble) before it is built (a tiny budget here
    // stands in for 100 M cells): 64 cells × (328 + one member's 280 + 32 members × 2) bytes.
    files::scenario_on_mask(&dir, "world.toml", "roads", "[fire]\nmodel = \"rothermel\"");
    refused(
        &dir,
        &["simulate", "--scenario", "world.toml"],
        &[("EMBERPATH_MAX_WORLD_BYTES", "1000")],
        &["world.toml", "rothermel run on the 8×8 map", "43008 bytes"],
    );
    std::fs::remove_file(dir.join("world.toml")).expect("rm");
    for tif in ["huge.tif", "square.tif"] {
        refused(&dir, &["detect-fire", tif], &[], &[tif, "over the limit"]);
    }
    // A generated scene is bounded too.
    for size in ["60000", "4000000000"] {
        write(
            &dir,
            "gen.toml",
            &format!("[map]\nkind = \"generated\"\nsize = {size}\n"),
        );
        refused(
            &dir,
            &["simulate", "--scenario", "gen.toml"],
            &[],
            &["gen.toml:3:8", "map.size", size],
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn compressed_inputs_stop_at_the_limit() {
    let dir = scratch("hostile-compressed");
    // One attribute of 2 MiB: the token limit (1 MiB) stops it, not the memory.
    files::osm_gz_with_attribute(&dir.join("attr.osm.gz"), 2 << 20);
    refused(
        &dir,
        &["import-osm", "attr.osm.gz", "--out", "out.png"],
        &[],
        &["attr.osm.gz", "one XML tag or text run", "over the limit"],
    );
    // A stream that expands past the decompressed limit (lowered here to keep the test small).
    files::osm_gz_with_attribute(&dir.join("bomb.osm.gz"), 3 << 20);
    refused(
        &dir,
        &["import-osm", "bomb.osm.gz", "--out", "out.png"],
        &[
            ("EMBERPATH_MAX_DECOMPRESSED_BYTES", "1000000"),
            ("EMBERPATH_MAX_XML_TOKEN_BYTES", "100000000"),
        ],
        &[
            "bomb.osm.gz",
            "decompressed stream",
            "over the limit of 1000000 bytes",
        ],
    );
    // A zip entry larger than any SRTM tile.
    files::georeferenced_mask(&dir, "roads", |_| {});
    files::zip_with_hgt(&dir.join("N42E001.hgt.zip"), 40 << 20);
    files::scenario_on_mask(
        &dir,
        "zip.toml",
        "roads",
        "[terrain]\ndem = \"N42E001.hgt.zip\"",
    );
    refused(
        &dir,
        &["simulate", "--scenario", "zip.toml"],
        &[],
        &["N42E001.hgt.zip", "larger than any SRTM tile"],
    );
    // One that declares a tile's size but unpacks to more stops at that size.
    files::zip_with_lying_hgt(&dir.join("N42E001.hgt.zip"), 40 << 20, 3601 * 3601 * 2);
    refused(
        &dir,
        &["simulate", "--scenario", "zip.toml"],
        &[],
        &[
            "N42E001.hgt.zip",
            "more than the 25934402 bytes it declares",
        ],
    );
    // A garbage PBF is named as such, without Rust's debug text.
    write(
        &dir,
        "junk.osm.pbf",
        "\0\0\0\x7fthis is not a protobuf blob at all",
    );
    let run = refused(
        &dir,
        &["import-osm", "junk.osm.pbf", "--out", "out.png"],
        &[],
        &["junk.osm.pbf", "not a valid OSM PBF file"],
    );
    assert!(!run.stderr.contains("Blob("), "{}", run.stderr);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn only_regular_files_are_read() {
    let dir = scratch("hostile-special");
    let fifo = dir.join("pipe.map");
    let made = Command::new("mkfifo").arg(&fifo).status();
    for (input, kind) in [("/dev/zero", "character device"), (".", "directory")] {
        refused(
            &dir,
            &["plan", "--map", input, "--start", "0,0", "--goal", "1,1"],
            &[],
            &[input, kind],
        );
        refused(
            &dir,
            &["simulate", "--scenario", input],
            &[],
            &[input, kind],
        );
    }
    if made.is_ok_and(|s| s.success()) {
        refused(
            &dir,
            &[
                "plan", "--map", "pipe.map", "--start", "0,0", "--goal", "1,1",
            ],
            &[],
            &["pipe.map", "FIFO"],
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn nonsense_values_are_refused_at_their_field() {
    let dir = scratch("hostile-values");
    files::georeferenced_mask(&dir, "roads", |_| {});
    let base = "[map]\nkind = \"file\"\npath = \"roads.png\"\n";
    let ends = "[evacuee]\nstart = [0, 4]\ngoal = [7, 4]\n";
    for (name, text, words) in [
        (
            "cell.toml",
            format!("{base}cell_size_m = -5.0\n{ends}"),
            vec!["cell.toml:4:15", "map.cell_size_m"],
        ),
        (
            "zero.toml",
            format!("{base}cell_size_m = 0.0\n{ends}"),
            vec!["zero.toml:4:15", "map.cell_size_m"],
        ),
        (
            "nan.toml",
            format!("{base}cell_size_m = nan\n{ends}"),
            vec!["nan.toml:4:15", "map.cell_size_m"],
        ),
        (
            "speed.toml",
            format!("{base}{ends}speed_good_mps = 0.0\n"),
            vec!["speed.toml:7:18", "evacuee.speed_good_mps"],
        ),
        (
            "fuel.toml",
            format!("{base}[fire]\nfuel_model = 99\n{ends}"),
            vec!["fuel.toml:5:14", "fire.fuel_model", "99"],
        ),
        (
            "prob.toml",
            format!("{base}[fire]\nspread_probability = 7.5\n{ends}"),
            vec!["prob.toml:5:22", "fire.spread_probability"],
        ),
        (
            "smoke.toml",
            format!("{base}{ends}[smoke]\nthreshold = -1.0\n"),
            vec!["smoke.toml:8:13", "smoke.threshold"],
        ),
        (
            "particles.toml",
            format!("{base}{ends}[smoke]\nparticles_per_burning_cell = 1e12\n"),
            vec!["particles.toml:8:30", "smoke.particles_per_burning_cell"],
        ),
        (
            "time.toml",
            format!(
                "{base}{ends}[[weather]]\ntime_s = nan\nwind_speed_mps = 2.0\nwind_from_deg = 0.0\n"
            ),
            vec!["time.toml:8:10", "weather[0].time_s"],
        ),
        (
            "wind.toml",
            format!(
                "{base}{ends}[[weather]]\ntime_s = 0.0\nwind_speed_mps = 1e308\nwind_from_deg = 0.0\n"
            ),
            vec!["wind.toml:9:18", "weather[0].wind_speed_mps"],
        ),
        (
            "unknown.toml",
            format!("{base}pth = \"x.png\"\n{ends}"),
            vec!["unknown.toml:4:1", "unknown field `pth`"],
        ),
        (
            "type.toml",
            format!("{base}cell_size_m = \"ten\"\n{ends}"),
            vec!["type.toml:4:15", "expected f64"],
        ),
        (
            "size.toml",
            "[map]\nkind = \"generated\"\nseed = 3\nsize = 1024.5\n".to_string(),
            vec!["size.toml:4:8", "expected u32"],
        ),
        (
            "other.toml",
            format!("{base}seed = 3\n{ends}"),
            vec!["other.toml:4:1", "unknown field `seed`", "kind \"file\""],
        ),
    ] {
        write(&dir, name, &text);
        refused(&dir, &["simulate", "--scenario", name], &[], &words);
        std::fs::remove_file(dir.join(name)).expect("rm");
    }
    // OSM coordinates: a node off the Earth, and an extract no single UTM zone can hold.
    let way = "<way id='9'><nd ref='3'/><nd ref='4'/><tag k='highway' v='primary'/></way></osm>";
    write(
        &dir,
        "off.osm",
        &format!(
            "<osm version='0.6'><node id='3' lat='1e308' lon='1'/><node id='4' lat='42.5' lon='1.5'/>{way}"
        ),
    );
    refused(
        &dir,
        &["import-osm", "off.osm", "--out", "o.png"],
        &[],
        &["off.osm", "off the Earth", "node 3"],
    );
    write(
        &dir,
        "wide.osm",
        &format!(
            "<osm version='0.6'><node id='3' lat='-60' lon='-170'/><node id='4' lat='60' lon='170'/>{way}"
        ),
    );
    refused(
        &dir,
        &[
            "import-osm",
            "wide.osm",
            "--cell-size-m",
            "100000",
            "--out",
            "o.png",
        ],
        &[],
        &["wide.osm", "too wide for one UTM zone"],
    );
    // Command-line numbers.
    refused(
        &dir,
        &[
            "fire-behavior",
            "--fuel-model",
            "1",
            "--midflame-wind-mph",
            "1e308",
        ],
        &[],
        &["--midflame-wind-mph"],
    );
    refused(
        &dir,
        &["compare", "--runs", "4000000000"],
        &[],
        &["--runs 4000000000", "at most 1000000"],
    );
    // Each compare thread holds a World: 256 of the default scene's are over the budget.
    refused(
        &dir,
        &["compare", "--runs", "1", "--jobs", "256"],
        &[],
        &[
            "--jobs 256",
            "one World per thread",
            "EMBERPATH_MAX_WORLD_BYTES",
        ],
    );
    refused(
        &dir,
        &["simulate", "--wind-speed-mps", "1e308"],
        &[],
        &["--wind-speed-mps", "60"],
    );
    refused(
        &dir,
        &[
            "simulate",
            "--fire-geojson",
            "f.geojson",
            "--perimeter-every-s",
            "1e-300",
        ],
        &[],
        &["--perimeter-every-s", "snapshots"],
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn sidecars_and_scenario_files_are_checked() {
    let dir = scratch("hostile-sidecars");
    for (name, edit, words) in [
        (
            "neg",
            serde_json::json!({"cell_size_m": -10.0}),
            vec!["neg.geo.json", "cell_size_m -10"],
        ),
        (
            "zone",
            serde_json::json!({"zone": {"number": 99, "north": true}, "crs": "EPSG:32699"}),
            vec!["zone.geo.json", "zone.number 99"],
        ),
        (
            "wide",
            serde_json::json!({"width": 9}),
            vec!["wide.geo.json", "9×8 grid", "8×8"],
        ),
        (
            "far",
            serde_json::json!({"west_easting_m": 1e300}),
            vec!["far.geo.json", "west_easting_m"],
        ),
    ] {
        files::georeferenced_mask(&dir, name, |g| {
            for (k, v) in edit.as_object().expect("object") {
                g[k] = v.clone();
            }
        });
        let png = format!("{name}.png");
        refused(
            &dir,
            &[
                "plan",
                "--map",
                &png,
                "--start-lonlat",
                "1.4,42.6",
                "--goal",
                "7,4",
            ],
            &[],
            &words,
        );
    }
    // Moving AI scenarios: version 1 only.
    write(
        &dir,
        "tiny.map",
        "type octile\nheight 2\nwidth 3\nmap\n...\n...\n",
    );
    write(
        &dir,
        "v7.scen",
        "version 7\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t2\n",
    );
    refused(
        &dir,
        &["scen", "v7.scen"],
        &[],
        &["v7.scen:1", "version \"7\""],
    );
    let _ = std::fs::remove_dir_all(dir);
}
