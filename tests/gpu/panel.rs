//! The side panel of the real app in a kittest harness, used as a user (or assistive
//! technology) uses it: every control, the recordings and exports, and a slow step that the
//! panel does not wait for.

use std::path::Path;
use std::time::Duration;

use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use emberpath::PlannerKind;
use emberpath::app::AppOptions;
use emberpath::geo::Georef;
use emberpath::geo::utm::Zone;
use emberpath::render::Palette;
use emberpath::scenario::{FireModelKind, Scenario, WeatherEntry};
use emberpath::sim::World;
use emberpath::style;

use crate::common::scratch;
use crate::harness::{
    app_harness, gap, gpu, run_until, set_slider, settle, small_world, start_job,
};
use crate::rerun_check;

#[test]
fn the_side_panel_drives_the_simulation_and_writes_recordings_and_exports() {
    if gpu().is_none() {
        return;
    }
    let dir = scratch("app-panel");
    let mut scenario = small_world().scenario().clone();
    let (w, h) = (scenario.map.width(), scenario.map.height());
    // Georeferenced (in UTM 31N, near Andorra), so that the route can be exported.
    scenario.georef = Some(Georef::new(
        Zone {
            number: 31,
            north: true,
        },
        380_000.0,
        4_720_000.0,
        scenario.map.cell_size_m(),
        w,
        h,
    ));
    let viewer = dir.join("rerun-viewer");
    let options = AppOptions {
        out_dir: Some(dir.to_path_buf()),
        rerun_viewer: Some(viewer.clone()),
        ..AppOptions::default()
    };
    let start_scenario = scenario.clone();
    let mut harness = app_harness(scenario, options, egui::vec2(760.0, 1500.0));
    assert_eq!(
        harness.state().palette(),
        Palette::Natural,
        "the app opens natural"
    );

    // What-if wind, before the run starts: the fire then spreads as under that wind.
    set_slider(&mut harness, "speed m/s", 15.0);
    set_slider(&mut harness, "from °", 90.0);
    settle(&mut harness);
    let wind = harness.state().world().wind();
    assert_eq!((wind.speed_mps, wind.from_deg), (15.0, 90.0));
    assert_eq!(
        harness.state().world().scenario().file.weather,
        start_scenario.file.weather,
        "the scenario's own schedule is left as it was"
    );
    assert!(
        harness
            .state()
            .world()
            .events()
            .iter()
            .any(|e| e.text.contains("wind set to 15.0 m/s from 90°")),
        "no wind event: {:?}",
        harness.state().world().events()
    );
    harness.get_by_label("Play").click();
    run_until(&mut harness, "playing 8 steps", |app| {
        app.world().steps() >= 8
    });
    harness.get_by_label("Pause").click();
    gap(&mut harness);
    settle(&mut harness);
    let steps = harness.state().world().steps();
    gap(&mut harness);
    assert_eq!(
        harness.state().world().steps(),
        steps,
        "Pause stops the steps"
    );
    let stepped_with = |weather: Vec<WeatherEntry>| {
        let mut s = start_scenario.clone();
        s.file.weather = weather;
        let mut world = World::new(s).expect("route");
        for _ in 0..steps {
            world.step();
        }
        world.burn_time_s().clone()
    };
    let what_if = stepped_with(vec![WeatherEntry {
        time_s: 0.0,
        wind_speed_mps: 15.0,
        wind_from_deg: 90.0,
    }]);
    let as_scheduled = stepped_with(start_scenario.file.weather.clone());
    let app_burn = harness.state().world().burn_time_s().clone();
    assert!(
        app_burn == what_if,
        "the app's fire after {steps} steps is not the fire under the what-if wind"
    );
    assert!(
        what_if != as_scheduled,
        "the what-if wind should change the fire"
    );
    harness.get_by_label("Step").click();
    gap(&mut harness);
    settle(&mut harness);
    assert_eq!(harness.state().world().steps(), steps + 1, "Step: one step");

    // Planner, safety margin, smoke threshold, fire model: the world restarts with them and
    // keeps the what-if wind.
    harness
        .get_by_role_and_label(Role::ComboBox, "planner")
        .click();
    gap(&mut harness);
    harness.get_by_label("time-aware").click();
    gap(&mut harness);
    set_slider(&mut harness, "safety margin s", 600.0);
    set_slider(&mut harness, "smoke threshold", 3.0);
    harness
        .get_by_role_and_label(Role::ComboBox, "fire model")
        .click();
    gap(&mut harness);
    harness.get_by_label("rothermel").click();
    gap(&mut harness);
    settle(&mut harness);
    {
        let world = harness.state().world();
        let file = &world.scenario().file;
        assert_eq!(file.planner.kind, PlannerKind::TimeAware);
        assert_eq!(file.planner.safety_margin_s, 600.0);
        assert_eq!(file.smoke.threshold, 3.0);
        assert_eq!(file.fire.model, FireModelKind::Rothermel);
        assert_eq!(world.steps(), 0, "a new planner or model starts over");
        let wind = world.wind();
        assert_eq!(
            (wind.speed_mps, wind.from_deg),
            (15.0, 90.0),
            "the what-if wind survives the restart"
        );
        assert!(
            world.route().is_some(),
            "the time-aware planner found a route"
        );
    }
    assert!(harness.state().layers().smoke);
    harness
        .get_by_role_and_label(Role::CheckBox, "smoke")
        .click();
    gap(&mut harness);
    assert!(!harness.state().layers().smoke, "the smoke layer is off");

    // Record .rrd: the whole run, replayed on a thread, into the output folder.
    let route_cells = harness.state().world().route_ahead().to_vec();
    start_job(&mut harness, "Record .rrd");
    run_until(&mut harness, "recording", |app| !app.is_busy());
    let status = harness.state().status().to_string();
    assert!(status.starts_with("recorded "), "{status}");
    let rrd = dir.join("emberpath.rrd");
    assert!(rrd.is_file(), "{status}");
    let py = rerun_check::python();
    if let Some(py) = &py {
        let v = rerun_check::read_back(py, &rrd);
        let recorded = rerun_check::numbers(&v["steps"]);
        assert!(recorded.len() > 2, "steps in the file: {recorded:?}");
        assert!(
            status.contains(&format!("recorded {} steps", recorded.len() - 1)),
            "{status} vs {recorded:?}"
        );
    }

    // Spawn Rerun: a missing viewer is a message, not a panic; a viewer gets the run.
    gap(&mut harness);
    start_job(&mut harness, "Spawn Rerun");
    run_until(&mut harness, "spawn without a viewer", |app| !app.is_busy());
    let status = harness.state().status().to_string();
    assert!(
        status.contains("could not start the Rerun viewer") && status.contains("rerun-viewer"),
        "{status}"
    );
    if let Some(py) = &py {
        let saved = dir.join("spawned.rrd");
        let pid_file = dir.join("viewer.pid");
        rerun_check::stand_in_viewer(py, &viewer, &saved, &pid_file);
        gap(&mut harness);
        start_job(&mut harness, "Spawn Rerun");
        run_until(&mut harness, "streaming", |app| !app.is_busy());
        let status = harness.state().status().to_string();
        assert!(status.starts_with("streamed "), "{status}");
        rerun_check::wait_until_settled(&saved);
        let pid = std::fs::read_to_string(&pid_file).expect("the viewer was spawned");
        rerun_check::stop_pid(pid.trim().parse().expect("pid"));
        let v = rerun_check::read_back(py, &saved);
        assert!(rerun_check::numbers(&v["steps"]).len() > 2);
    }

    // Export route (GeoJSON): the route ahead as a LineString, one position a cell.
    gap(&mut harness);
    harness.get_by_label("Export route (GeoJSON)").click();
    gap(&mut harness);
    let text = std::fs::read_to_string(dir.join("route.geojson")).unwrap_or_else(|e| {
        panic!(
            "no route.geojson ({e}); the app says {:?}",
            harness.state().status()
        )
    });
    let geojson: serde_json::Value = serde_json::from_str(&text).expect("GeoJSON");
    let feature = &geojson["features"][0];
    assert_eq!(feature["geometry"]["type"], "LineString");
    let positions = feature["geometry"]["coordinates"]
        .as_array()
        .expect("coordinates");
    assert_eq!(positions.len(), route_cells.len());
    let lon = positions[0][0].as_f64().expect("lon");
    assert!((0.0..3.0).contains(&lon), "UTM 31N lies near 0–3° E: {lon}");
    assert_eq!(feature["properties"]["planner"], "time-aware");

    // Save view (PNG): the 3D view alone, at the window's pixel scale.
    harness.get_by_label("Save view (PNG)").click();
    let png = dir.join("emberpath-view.png");
    run_until(&mut harness, "saving the view", |_| png.is_file());
    let view = image::open(&png).expect("a PNG").to_rgba8();
    let [_, _, vw, vh] = harness.state().view_rect().expect("view laid out");
    let ppp = harness.ctx.pixels_per_point();
    assert_eq!(
        (view.width(), view.height()),
        ((vw * ppp).round() as u32, (vh * ppp).round() as u32),
        "the view, not the window"
    );
    let sky = view
        .pixels()
        .filter(|p| [p.0[0], p.0[1], p.0[2]] == style::SKY_RGB)
        .count();
    let red = view
        .pixels()
        .filter(|p| p.0[0] > 180 && p.0[1] < 90 && p.0[2] < 90)
        .count();
    let pixels = (view.width() * view.height()) as usize;
    assert!(
        sky > pixels / 50 && sky < pixels * 97 / 100,
        "{sky} of {pixels} pixels sky: the view has sky and terrain"
    );
    assert!(red > 100, "only {red} red pixels: the route should show");
    // The panel is not in it: its grey never appears in the scene's sky row at the top.
    assert!(
        (0..view.width()).all(|x| {
            let p = view.get_pixel(x, 1).0;
            [p[0], p[1], p[2]] == style::SKY_RGB
        }),
        "the top row of the saved view should be sky from edge to edge"
    );

    // Export GIF: the run from the start, a frame a step, on the job thread.
    gap(&mut harness);
    start_job(&mut harness, "Export GIF");
    run_until(&mut harness, "exporting", |app| !app.is_busy());
    let status = harness.state().status().to_string();
    assert!(status.starts_with("exported "), "{status}");
    let gif = std::fs::File::open(dir.join("emberpath-run.gif")).expect("the GIF");
    let frames = image::AnimationDecoder::into_frames(
        image::codecs::gif::GifDecoder::new(std::io::BufReader::new(gif)).expect("a GIF"),
    )
    .collect_frames()
    .expect("frames");
    assert!(
        status.contains(&format!("exported {} frames", frames.len())) && frames.len() > 2,
        "{status}: {} frames",
        frames.len()
    );
    assert_eq!(frames[0].buffer().dimensions(), (640, 360));

    // The time slider: back to step 2 of the run, the steps after it still there to go to.
    for _ in 0..5 {
        harness.get_by_label("Step").click();
        harness.run_steps(1);
        settle(&mut harness);
    }
    let last = harness.state().world().steps();
    assert!(last > 3, "{last} steps");
    harness.state_mut().seek(2);
    run_until(&mut harness, "going back", |app| {
        !app.is_stepping() && app.world().steps() == 2
    });
    assert_eq!(harness.state().timeline().last_step, last);
    assert!(
        !harness.state().timeline().marks.is_empty(),
        "the first re-plan at least"
    );
    // ">" goes to the next mark after step 2 (or the furthest step).
    let next = harness
        .state()
        .timeline()
        .marks
        .iter()
        .map(|m| m.step)
        .find(|&s| s > 2)
        .unwrap_or(last);
    harness.get_by_label(">").click();
    run_until(&mut harness, "the next mark", |app| {
        !app.is_stepping() && app.world().steps() == next
    });

    // The scenario picker and the path field.
    harness.get_by_label("Scenario").click();
    gap(&mut harness);
    harness.get_by_label("paper_2_sources.toml").click();
    gap(&mut harness);
    settle(&mut harness);
    let name = harness.state().world().scenario().name.clone();
    let expected = Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_2_sources.toml"),
    )
    .expect("shipped scenario")
    .name;
    assert_eq!(name, expected, "{}", harness.state().status());
    // The path field shows the loaded file; type another over it.
    harness
        .query_all_by_role(Role::TextInput)
        .find(|n| {
            n.value()
                .is_some_and(|v| v.ends_with("paper_2_sources.toml"))
        })
        .expect("the path field shows the loaded scenario")
        .set_text_value_accesskit("no/such/scenario.toml");
    gap(&mut harness);
    harness.get_by_label("Load").click();
    gap(&mut harness);
    settle(&mut harness);
    let status = harness.state().status().to_string();
    assert!(status.contains("no/such/scenario.toml"), "{status}");
    assert_eq!(
        harness.state().world().scenario().name,
        expected,
        "a bad path keeps the loaded scenario"
    );
}

/// While a step takes seconds (a stand-in for a huge map), the app keeps drawing frames and
/// answering its controls; the step lands when it is done.
#[test]
fn the_panel_answers_while_a_slow_step_is_in_progress() {
    if gpu().is_none() {
        return;
    }
    let scenario = small_world().scenario().clone();
    // Long enough that the frames below (software rendering, maybe on a loaded machine: 3 s
    // was once too short) all come before the step lands.
    let options = AppOptions {
        extra_step_delay: Duration::from_secs(15),
        ..AppOptions::default()
    };
    let mut harness = app_harness(scenario, options, egui::vec2(760.0, 1500.0));
    let steps = harness.state().world().steps();
    harness.get_by_label("Step").click();
    harness.run_steps(2);
    assert!(harness.state().is_stepping(), "the step runs on the worker");
    // Frames go on and the panel answers while the step is in progress.
    assert!(harness.state().layers().smoke);
    harness
        .get_by_role_and_label(Role::CheckBox, "smoke")
        .click();
    harness.run_steps(5);
    assert!(
        !harness.state().layers().smoke,
        "a click during the step is taken at once"
    );
    assert_eq!(
        harness.state().world().steps(),
        steps,
        "the frames so far showed the world before the step"
    );
    assert!(
        harness.state().is_stepping(),
        "and the step is still running"
    );
    settle(&mut harness);
    assert_eq!(
        harness.state().world().steps(),
        steps + 1,
        "the step landed"
    );
    assert!(!harness.state().is_stepping());
}
