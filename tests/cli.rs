//! The command line as a user meets it: results, JSON, pictures and clear errors on bad input.

use std::path::Path;

mod common;
use common::{assert_fails_with, emberpath, scratch, stderr};

const DEMO: &str = "assets/demo_roads.png";

#[test]
fn plan_json_has_the_documented_fields() {
    let o = emberpath(&[
        "plan",
        "--map",
        DEMO,
        "--start",
        "17,200",
        "--goal",
        "200,17",
        "--cell-size-m",
        "5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    for key in [
        "planner",
        "cost",
        "length_cells",
        "length_m",
        "expanded",
        "millis",
        "path",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["planner"], "optimal");
    let path = v["path"].as_array().expect("path array");
    assert_eq!(path.first().expect("start"), &serde_json::json!([17, 200]));
    assert_eq!(path.last().expect("goal"), &serde_json::json!([200, 17]));
    let length_cells = v["length_cells"].as_f64().expect("number");
    assert!((v["length_m"].as_f64().expect("number") - 5.0 * length_cells).abs() < 1e-9);
}

#[test]
fn paper_compat_reports_the_optimum_beside_it() {
    let o = emberpath(&[
        "plan",
        "--map",
        DEMO,
        "--start",
        "17,200",
        "--goal",
        "200,17",
        "--planner",
        "paper-compat",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let cost = v["cost"].as_f64().expect("cost");
    let best = v["optimal_same_moves"]["cost"].as_f64().expect("optimum");
    assert!(cost >= best, "{cost} < {best}");
    assert!(
        v["optimal_same_moves"]["excess_percent"]
            .as_f64()
            .expect("excess")
            >= 0.0
    );
}

#[test]
fn out_draws_the_route_in_the_paper_colours() {
    let dir = scratch("out");
    let out = dir.join("route.png");
    let o = emberpath(&[
        "plan",
        "--map",
        DEMO,
        "--start",
        "17,200",
        "--goal",
        "200,17",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).expect("PNG").into_rgb8();
    assert_eq!(img.get_pixel(17, 200).0, [0, 0, 255], "start is blue");
    assert_eq!(img.get_pixel(200, 17).0, [255, 255, 0], "goal is yellow");
    let red = img.pixels().filter(|p| p.0 == [255, 0, 0]).count();
    assert!(red > 300, "route drawn red ({red} px)");
}

/// `simulate --out` colours burning cells by how they burn where the model tells: in a dry,
/// windy Rothermel run some crown and some were lit by spot fires, each in its own colour.
#[test]
fn simulate_out_shows_how_the_cells_burn() {
    use emberpath::style;
    let dir = scratch("out-how-it-burns");
    let out = dir.join("end.png");
    let o = emberpath(&[
        "simulate",
        "--scenario",
        "assets/scenarios/crown_fire_spotting.toml",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).expect("PNG").into_rgb8();
    let count = |rgb: [u8; 3]| img.pixels().filter(|p| p.0 == rgb).count();
    let (spots, crowning, plain) = (
        count(style::SPOT_FIRE_RGB),
        count(style::CROWNING_RGB),
        count(style::BURNING_RGB),
    );
    assert!(spots > 100, "spot fires drawn ({spots} px)");
    assert!(crowning > 100, "crowning cells drawn ({crowning} px)");
    assert!(plain > 100, "surface fire drawn ({plain} px)");
}

#[test]
fn snap_moves_off_road_endpoints() {
    // (20,200) is background three cells east of the west ring road (x = 16, 17).
    let o = emberpath(&[
        "plan", "--map", DEMO, "--start", "20,200", "--goal", "200,17",
    ]);
    assert_fails_with(
        &o,
        &[
            "start (20, 200)",
            "nearest road cell is (17, 200)",
            "3.0 cells",
        ],
    );
    let o = emberpath(&[
        "plan", "--map", DEMO, "--start", "20,200", "--goal", "200,17", "--snap", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("snapped to (17, 200)"));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["path"][0], serde_json::json!([17, 200]));
}

#[test]
fn unreachable_goal_names_the_component() {
    // The isolated loop (x 196..227, y 160..201) touches no other road.
    let o = emberpath(&[
        "plan", "--map", DEMO, "--start", "17,200", "--goal", "196,180",
    ]);
    assert_fails_with(&o, &["goal not reachable from start", "component has"]);
}

#[test]
fn truncated_and_empty_images_are_clear_errors() {
    let dir = scratch("images");
    let bytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(DEMO)).expect("asset");
    let truncated = dir.join("truncated.png");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).expect("write");
    let o = emberpath(&[
        "plan",
        "--map",
        truncated.to_str().expect("utf8"),
        "--start",
        "0,0",
        "--goal",
        "1,1",
    ]);
    assert_fails_with(&o, &["truncated.png", "not a readable image"]);
    let empty = dir.join("empty.png");
    std::fs::write(&empty, b"").expect("write");
    let o = emberpath(&[
        "plan",
        "--map",
        empty.to_str().expect("utf8"),
        "--start",
        "0,0",
        "--goal",
        "1,1",
    ]);
    assert_fails_with(&o, &["empty.png is empty"]);
    let missing = dir.join("missing.png");
    let o = emberpath(&[
        "plan",
        "--map",
        missing.to_str().expect("utf8"),
        "--start",
        "0,0",
        "--goal",
        "1,1",
    ]);
    assert_fails_with(&o, &["cannot read", "missing.png"]);
}

#[test]
fn movingai_rows_that_disagree_with_the_header() {
    let dir = scratch("movingai");
    let bad = dir.join("bad.map");
    std::fs::write(
        &bad,
        "type octile\nheight 3\nwidth 4\nmap\n....\n...\n....\n",
    )
    .expect("write");
    let o = emberpath(&[
        "plan",
        "--map",
        bad.to_str().expect("utf8"),
        "--start",
        "0,0",
        "--goal",
        "3,2",
    ]);
    assert_fails_with(&o, &["bad.map:6", "row 1 has 3 cells", "width 4"]);
    let few = dir.join("few.map");
    std::fs::write(
        &few,
        "type octile\r\nheight 3\r\nwidth 4\r\nmap\r\n....\r\n....",
    )
    .expect("write");
    let o = emberpath(&[
        "plan",
        "--map",
        few.to_str().expect("utf8"),
        "--start",
        "0,0",
        "--goal",
        "3,1",
    ]);
    assert_fails_with(&o, &["few.map", "2 rows", "height 3"]);
    // CRLF and no final newline are fine when the rows agree.
    let ok = dir.join("ok.map");
    std::fs::write(
        &ok,
        "type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n....\r\n.@@.",
    )
    .expect("write");
    let o = emberpath(&[
        "plan",
        "--map",
        ok.to_str().expect("utf8"),
        "--start",
        "0,1",
        "--goal",
        "3,1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn coordinates_outside_the_map_or_not_numbers() {
    let o = emberpath(&[
        "plan", "--map", DEMO, "--start", "17,200", "--goal", "300,17",
    ]);
    assert_fails_with(&o, &["goal (300, 17) is outside the map (256×256"]);
    let o = emberpath(&["plan", "--map", DEMO, "--start", "a,b", "--goal", "200,17"]);
    assert_fails_with(&o, &["--start", "expected X,Y", "\"a,b\""]);
    let o = emberpath(&["plan", "--map", DEMO, "--start", "17", "--goal", "200,17"]);
    assert_fails_with(&o, &["expected X,Y"]);
    let o = emberpath(&["plan", "--map", DEMO, "--start", "-1,5", "--goal", "200,17"]);
    assert_fails_with(&o, &["expected X,Y"]);
    let o = emberpath(&[
        "plan",
        "--map",
        DEMO,
        "--start",
        "17,200",
        "--goal",
        "200,17",
        "--bad-road-cost",
        "-3",
    ]);
    assert_fails_with(&o, &["--bad-road-cost", "a cost above 0", "\"-3\""]);
}

#[test]
fn a_failed_plan_leaves_no_output_file() {
    let dir = scratch("nooutput");
    let out = dir.join("route.png");
    let o = emberpath(&[
        "plan",
        "--map",
        DEMO,
        "--start",
        "17,200",
        "--goal",
        "196,180",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert!(!o.status.success());
    assert!(!out.exists(), "no picture for a failed plan");
    assert_eq!(
        std::fs::read_dir(&dir).expect("dir").count(),
        0,
        "no partial files either"
    );
}

#[test]
fn scen_errors_and_mismatches() {
    let dir = scratch("scen");
    let map = dir.join("tiny.map");
    std::fs::write(&map, "type octile\nheight 2\nwidth 3\nmap\n...\n...\n").expect("write");
    let good = dir.join("tiny.map.scen");
    std::fs::write(
        &good,
        "version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t2.41421356\n",
    )
    .expect("write");
    let o = emberpath(&["scen", good.to_str().expect("utf8")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let wrong = dir.join("wrong.map.scen");
    std::fs::write(&wrong, "version 1\n0\ttiny.map\t3\t2\t0\t0\t2\t1\t3\n").expect("write");
    let o = emberpath(&["scen", wrong.to_str().expect("utf8")]);
    assert!(!o.status.success(), "a mismatch fails");
    assert!(String::from_utf8_lossy(&o.stdout).contains("mismatches   1"));
    let garbled = dir.join("garbled.map.scen");
    std::fs::write(&garbled, "version 1\n0\ttiny.map\t3\t2\tzero\t0\t2\t1\t3\n").expect("write");
    let o = emberpath(&["scen", garbled.to_str().expect("utf8")]);
    assert_fails_with(&o, &["garbled.map.scen:2", "start x"]);
    let other = dir.join("other.map.scen");
    std::fs::write(&other, "version 1\n0\tnowhere.map\t3\t2\t0\t0\t2\t1\t3\n").expect("write");
    let o = emberpath(&["scen", other.to_str().expect("utf8")]);
    assert_fails_with(&o, &["nowhere.map", "--map"]);
}

#[test]
fn help_explains_the_coordinates() {
    let o = emberpath(&["plan", "--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("X = column") && text.contains("paper-compat"),
        "{text}"
    );
}

#[cfg(feature = "app")]
#[test]
fn the_app_without_a_display_says_how_to_run_headless() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run emberpath");
    assert_fails_with(&o, &["window", "emberpath simulate"]);
}

#[cfg(feature = "app")]
#[test]
fn the_app_refuses_an_output_folder_that_is_not_there_before_opening() {
    let o = emberpath(&["--out-dir", "no/such/folder", "--frames", "1"]);
    assert_fails_with(&o, &["--out-dir no/such/folder", "not a folder"]);
}

/// Built without the app feature, the app, `render` and a recording are refused with the reason
/// and nothing is written; the headless commands work as before.
#[cfg(not(feature = "app"))]
#[test]
fn a_build_without_the_app_says_what_it_lacks() {
    let dir = scratch("cli-without-app");
    let png = dir.join("r.png");
    let rrd = dir.join("run.rrd");
    let (png_s, rrd_s) = (png.display().to_string(), rrd.display().to_string());
    for (args, what) in [
        (&[][..], "the interactive app"),
        (&["--frames", "1"], "the interactive app"),
        (&["render", "--out", &png_s], "emberpath render"),
        (&["simulate", "--rrd", &rrd_s], "a Rerun recording"),
        (&["simulate", "--spawn"], "a Rerun recording"),
    ] {
        let o = emberpath(args);
        assert_fails_with(
            &o,
            &[what, "needs the app feature", "--no-default-features"],
        );
    }
    assert!(!png.exists() && !rrd.exists());
    let help = emberpath(&["--help"]);
    assert!(String::from_utf8_lossy(&help.stdout).contains("This build has no app feature"));
    let o = emberpath(&["fire-behavior", "--fuel-model", "GR2", "--wind20-mph", "10"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
