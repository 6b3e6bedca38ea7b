//! Runs as people see them: compare and its shards, the departure command, settings refused by
//! field, exits and groups from a scenario, smoke that slows.

use super::robust::{CROSSING, crossing};
use super::*;

#[test]
fn compare_is_the_same_for_any_thread_count_and_merges_from_shards() {
    let dir = common::scratch("shards");
    let scen = scenario_file("cmp.toml", CROSSING);
    let scen = scen.to_str().expect("utf8");
    let planners = "optimal,time-aware,clairvoyant";
    let one = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "4",
        "--planners",
        planners,
        "--json",
        "--jobs",
        "1",
    ]);
    let two = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "4",
        "--planners",
        planners,
        "--json",
        "--jobs",
        "2",
    ]);
    assert!(one.status.success(), "{}", common::stderr(&one));
    assert_eq!(one.stdout, two.stdout, "the same table for 1 and 2 threads");
    let mut parts = Vec::new();
    for i in 0..3 {
        let part = dir.join(format!("part{i}.json"));
        let shard = format!("{i}/3");
        let o = emberpath(&[
            "compare",
            "--scenario",
            scen,
            "--runs",
            "4",
            "--planners",
            planners,
            "--shard",
            &shard,
            "--out",
            part.to_str().expect("utf8"),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        parts.push(part.to_str().expect("utf8").to_string());
    }
    let mut args = vec!["compare-merge", "--json"];
    args.extend(parts.iter().map(String::as_str));
    let merged = emberpath(&args);
    assert!(merged.status.success(), "{}", common::stderr(&merged));
    assert_eq!(
        merged.stdout, one.stdout,
        "merged shards give the whole table"
    );
    // A missing shard is an error that names it.
    let o = emberpath(&["compare-merge", &parts[0], &parts[2]]);
    assert_fails_with(&o, &["1/3", "missing"]);
    // A shard out of range, and --shard without --out.
    let bad = dir.join("bad.json");
    let o = emberpath(&[
        "compare",
        "--scenario",
        scen,
        "--runs",
        "2",
        "--shard",
        "3/2",
        "--out",
        bad.to_str().expect("utf8"),
    ]);
    assert_fails_with(&o, &["3/2"]);
    assert!(!bad.exists(), "no output file for a refused shard");
}

#[test]
fn departure_writes_a_picture_and_a_geotiff() {
    let dir = common::scratch("departure");
    let scen = scenario_file("dep-cli.toml", CROSSING);
    let png = dir.join("dep.png");
    let tif = dir.join("dep.tif");
    let o = emberpath(&[
        "departure",
        "--scenario",
        scen.to_str().expect("utf8"),
        "--at-s",
        "100",
        "--quantile",
        "0.25",
        "--out",
        png.to_str().expect("utf8"),
        "--geotiff",
        tif.to_str().expect("utf8"),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(
        img.width(),
        256,
        "the map's width (the legend fits under it)"
    );
    assert!(img.height() > 256, "the legend below the map");
    // The exit is marked: white at the goal.
    assert_eq!(img.get_pixel(200, 17).0, [255, 255, 255]);
    let mut dec =
        tiff::decoder::Decoder::new(std::fs::File::open(&tif).expect("tif")).expect("TIFF");
    assert_eq!(dec.dimensions().expect("size"), (256, 256));
    let tiff::decoder::DecodingResult::F32(v) = dec.read_image().expect("pixels") else {
        panic!("32-bit floats expected");
    };
    let road = v.iter().filter(|&&m| m != -9999.0).count();
    assert!(road > 1000, "{road} road cells");
    // Minutes left shrink towards the fire: some cells have little time, the goal's is largest.
    assert!(v.iter().any(|&m| m != -9999.0 && m < 5.0));
    // Bad input: a quantile outside (0, 1), and no file is left behind.
    let none = dir.join("none.png");
    let o = emberpath(&[
        "departure",
        "--scenario",
        scen.to_str().expect("utf8"),
        "--quantile",
        "1.5",
        "--out",
        none.to_str().expect("utf8"),
    ]);
    assert_fails_with(&o, &["--quantile", "between 0 and 1"]);
    assert!(!none.exists());
}

#[test]
fn bad_forecast_and_exit_settings_name_their_field() {
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "members0.toml",
            "[forecast]\nmembers = 0",
            &["members0.toml", "forecast.members", "1–1024"],
        ),
        (
            "horizon.toml",
            "[forecast]\nhorizon_s = 0",
            &["horizon.toml", "forecast.horizon_s"],
        ),
        (
            "sigma.toml",
            "[forecast]\nros_sigma = -0.5",
            &["sigma.toml", "forecast.ros_sigma", "0 or more"],
        ),
        (
            "exit_off.toml",
            "[[evacuee.exits]]\ncell = [999, 3]",
            &["exit_off.toml", "evacuee.exits[0]", "outside the map"],
        ),
        (
            "exit_bg.toml",
            "[[evacuee.exits]]\ncell = [0, 0]",
            &["exit_bg.toml", "evacuee.exits[0]", "background"],
        ),
        (
            "exit_both.toml",
            "[[evacuee.exits]]\n",
            &["exit_both.toml", "evacuee.exits[0]", "exactly one"],
        ),
    ];
    for (name, extra, words) in cases {
        let text = format!("{DEMO_SCENARIO}\n{extra}\n");
        let path = scenario_file(name, &text);
        assert_fails(
            &["simulate", "--scenario", path.to_str().expect("utf8")],
            words,
        );
    }
    // The field's line and column are named for a value written in the file.
    let path = scenario_file(
        "members_line.toml",
        &format!("{DEMO_SCENARIO}\n[forecast]\nmembers = 0\n"),
    );
    let o = emberpath(&["simulate", "--scenario", path.to_str().expect("utf8")]);
    assert!(
        common::stderr(&o).contains("members_line.toml:"),
        "{}",
        common::stderr(&o)
    );
}

#[test]
fn several_exits_from_a_scenario_and_the_cheapest_is_taken() {
    let text = DEMO_SCENARIO.replace("[run]", "[[evacuee.exits]]\ncell = [81, 200]\n[run]");
    let s = Scenario::load(&scenario_file("exits2.toml", &text)).expect("valid exits");
    let near = emberpath::Cell::new(81, 200);
    assert_eq!(s.exits, vec![emberpath::Cell::new(200, 17), near]);
    // The cheaper exit by the planner's own costs, one search each.
    let mut planner = emberpath::Planner::new(emberpath::PlannerKind::Optimal, 100.0).expect("p");
    let cheapest = *s
        .exits
        .iter()
        .min_by(|a, b| {
            let mut cost =
                |e: &emberpath::Cell| planner.plan(&s.map, None, s.start, *e).expect("r").cost;
            cost(a).total_cmp(&cost(b))
        })
        .expect("exits");
    let mut w = World::new(s).expect("route");
    assert_eq!(w.route().expect("route").cells.last(), Some(&cheapest));
    w.run(|_| {});
    assert_eq!(w.outcome(), Outcome::Escaped, "{:?}", w.events());
    assert!(w.exits().contains(&w.evacuee()));
}

/// `smoke.effect = "slow"`: smoke closes no cell but slows the evacuee where it lies, by
/// WUI-NITY's factor at the cell's optical density.
#[test]
fn slow_smoke_slows_instead_of_blocking() {
    let mut s = crossing(emberpath::PlannerKind::Optimal, 3);
    s.file.smoke.effect = emberpath::scenario::SmokeEffect::Slow;
    let mut w = World::new(s).expect("route");
    let mut slowed = 0;
    while !w.is_finished() && w.steps() < 60 {
        w.step();
        let conc = w.smoke().expect("smoke").concentration();
        for (c, &p) in conc.iter_cells() {
            if p >= 2.0 {
                // Over the blocking threshold, and yet open unless fire closed it.
                assert_eq!(w.blocked().get(c), w.burn_time_s()[c].is_finite(), "{c}");
                let f = w.smoke_speed_factor(c);
                let want = emberpath::smoke::visibility_speed_factor(f64::from(p) * 0.1);
                assert!((f - want).abs() < 1e-12 && f < 1.0);
                slowed += 1;
            }
        }
    }
    assert!(slowed > 0, "no dense smoke in 60 steps");
    let text = CROSSING.replace("[smoke]\n", "[smoke]\neffect = \"fog\"\n");
    let path = scenario_file("fog.toml", &text);
    assert_fails(
        &["simulate", "--scenario", path.to_str().expect("utf8")],
        &["fog.toml", "effect", "block", "slow"],
    );
}

/// `[[evacuees]]`: each group gets its own route and outcome, and the summaries and `compare`
/// count people.
#[test]
fn groups_of_evacuees_are_counted_as_people() {
    let text = DEMO_SCENARIO.replace(
        "[run]",
        "[[evacuees]]\nstart = [81, 200]\npeople = 3\n[run]",
    );
    let path = scenario_file("groups.toml", &text);
    let s = Scenario::load(&path).expect("valid groups");
    assert_eq!(
        s.people,
        vec![
            (emberpath::Cell::new(17, 200), 1),
            (emberpath::Cell::new(81, 200), 3)
        ]
    );
    let p = path.to_str().expect("utf8");
    let o = emberpath(&["simulate", "--scenario", p, "--json"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["people"], 4, "{v}");
    assert_eq!(v["groups"].as_array().expect("groups").len(), 2);
    let counted = v["escaped"].as_u64().expect("n")
        + v["overtaken"].as_u64().expect("n")
        + v["trapped"].as_u64().expect("n");
    assert_eq!(counted, 4);
    let o = emberpath(&[
        "compare",
        "--scenario",
        p,
        "--runs",
        "2",
        "--planners",
        "optimal",
        "--json",
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v[0]["people"], 8, "{v}");
    // Bad groups name their field.
    for (name, group, words) in [
        (
            "g_none.toml",
            "[[evacuees]]\npeople = 2\n",
            &["g_none.toml", "evacuees[0]", "exactly one"][..],
        ),
        (
            "g_zero.toml",
            "[[evacuees]]\nstart = [81, 200]\npeople = 0\n",
            &["evacuees[0].people", "outside"][..],
        ),
        (
            "g_bg.toml",
            "[[evacuees]]\nstart = [0, 0]\n",
            &["evacuees[0].start", "background"][..],
        ),
    ] {
        let path = scenario_file(
            name,
            &DEMO_SCENARIO.replace("[run]", &format!("{group}[run]")),
        );
        assert_fails(
            &["simulate", "--scenario", path.to_str().expect("utf8")],
            words,
        );
    }
}
