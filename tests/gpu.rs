//! On the GPU (lavapipe in CI): the offscreen renderer draws the route, the fire and the
//! ground where the camera says they are, and the real app opens a window and shows the scene.
//! Without an adapter (or Xvfb) these print a skip line; EMBERPATH_REQUIRE_GPU=1 fails instead.

mod common;
mod rerun_check;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::scratch;

use emberpath::render::camera::{OrbitCamera, cell_point};
use emberpath::render::offscreen::{COLOR_FORMAT, Gpu, render_image};
use emberpath::render::{self, Frame, Layers, Palette, Renderer};
use emberpath::scenario::Scenario;
use emberpath::sim::World;
use emberpath::{Cell, RoadClass};

fn require_gpu() -> bool {
    std::env::var("EMBERPATH_REQUIRE_GPU").as_deref() == Ok("1")
}

fn gpu() -> Option<Gpu> {
    match Gpu::new() {
        Ok(g) => Some(g),
        Err(e) => {
            assert!(!require_gpu(), "EMBERPATH_REQUIRE_GPU=1 but: {e}");
            println!("skipped: {e}");
            None
        }
    }
}

/// The demo map with one paper fire source beside the route, no smoke, after 12 steps.
fn small_world() -> World {
    let text = r#"
name = "gpu test"
[map]
kind = "file"
path = "assets/demo_roads.png"
cell_size_m = 5
[fire]
model = "paper"
max_turn_deg = 0
[[fire.sources]]
x = 60
y = 120
radius_cells = 4
[[weather]]
time_s = 0
wind_speed_mps = 1
wind_from_deg = 270
[smoke]
enabled = false
[evacuee]
start = [17, 200]
goal = [200, 17]
speed_good_mps = 0.5
speed_bad_mps = 0.2
[run]
step_s = 30
duration_s = 3600
"#;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = Scenario::from_toml(text, &root.join("gpu_test.toml")).expect("scenario");
    let mut world = World::new(scenario).expect("route");
    for _ in 0..12 {
        world.step();
    }
    assert!(
        !world.is_finished(),
        "the evacuee should still be on its way"
    );
    world
}

fn near_any(c: Cell, cells: &[Cell], d: u32) -> bool {
    cells
        .iter()
        .any(|r| r.x.abs_diff(c.x) <= d && r.y.abs_diff(c.y) <= d)
}

#[test]
fn offscreen_render_puts_route_fire_and_ground_where_the_camera_projects_them() {
    let Some(gpu) = gpu() else { return };
    let world = small_world();
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let terrain = &world.scenario().terrain;
    let camera = OrbitCamera::top_down(terrain);
    let size = (1024u32, 1024u32);
    let frame = Frame {
        world: &world,
        scene_id: 1,
        camera,
        size_px: size,
        palette: Palette::Paper,
        layers: Layers::default(),
        clock_s: 0.0,
        pins: &[],
    };
    let image = render_image(&gpu, &mut renderer, &frame).expect("render");
    let at = |cell: Cell| {
        let (x, y) = camera
            .project(cell_point(terrain, cell), (size.0 as f32, size.1 as f32))
            .expect("in view");
        image.get_pixel(x.round() as u32, y.round() as u32).0
    };
    let scenario = world.scenario();
    let route = world.route_ahead().to_vec();
    let travelled = world.travelled();
    let markers = [scenario.start, scenario.goal, world.evacuee()];
    let clear_of_lines = |c: Cell| {
        !near_any(c, &route, 4) && !near_any(c, &travelled, 4) && !near_any(c, &markers, 12)
    };

    // The route ribbon: red, in the middle of the route ahead, away from the markers.
    let mid = route
        .iter()
        .copied()
        .filter(|c| !near_any(*c, &markers, 12))
        .nth(route.len() / 3)
        .expect("a route cell clear of the markers");
    let [r, g, b, _] = at(mid);
    assert!(
        r > 180 && g < 90 && b < 90,
        "route at {mid} drawn as ({r}, {g}, {b})"
    );

    // Fire: a cell that caught fire in the last steps glows orange; one long burned is dark.
    let now = world.time_s();
    let burn = world.burn_time_s();
    let mut burning = None;
    let mut burned = None;
    for (c, &t) in burn.iter_cells() {
        if !clear_of_lines(c) || !t.is_finite() {
            continue;
        }
        // Inside the fire, not on its edge (so a neighbour's colour cannot bleed in).
        let interior = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
            .iter()
            .all(|(dx, dy)| {
                let (x, y) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                x >= 0
                    && y >= 0
                    && burn.get(Cell::new(x as u32, y as u32)).is_some_and(|&u| {
                        let recent = |v: f64| now - v <= 120.0;
                        u.is_finite() && recent(u) == recent(t)
                    })
            });
        if !interior {
            continue;
        }
        if now - t <= 120.0 {
            burning.get_or_insert(c);
        } else if now - t >= 240.0 {
            burned.get_or_insert(c);
        }
    }
    let burning = burning.expect("a burning cell");
    let [r, g, b, _] = at(burning);
    assert!(
        r > 150 && r > g && b < 60,
        "burning {burning} drawn as ({r}, {g}, {b})"
    );
    let burned = burned.expect("a burned cell");
    let [r, g, b, _] = at(burned);
    let dark = render::BURNED_RGB;
    assert!(
        r.abs_diff(dark[0]) < 16 && g.abs_diff(dark[1]) < 16 && b.abs_diff(dark[2]) < 16,
        "burned {burned} drawn as ({r}, {g}, {b})"
    );

    // Background ground and a good road, far from everything else.
    let classes = scenario.map.classes();
    let unburnt = |c: Cell| !burn[c].is_finite() && clear_of_lines(c);
    let ground = classes
        .iter_cells()
        .map(|(c, k)| (c, *k))
        .find(|&(c, k)| {
            k == RoadClass::Background
                && unburnt(c)
                && [(-2i64, 0i64), (2, 0), (0, -2), (0, 2)]
                    .iter()
                    .all(|(dx, dy)| {
                        let (x, y) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                        x >= 0
                            && y >= 0
                            && classes.get(Cell::new(x as u32, y as u32))
                                == Some(&RoadClass::Background)
                    })
        })
        .map(|(c, _)| c)
        .expect("a background cell");
    let [r, g, b, _] = at(ground);
    let paper = render::PAPER_GROUND_RGB;
    assert!(
        r.abs_diff(paper[0]) < 10 && g.abs_diff(paper[1]) < 10 && b.abs_diff(paper[2]) < 10,
        "ground {ground} drawn as ({r}, {g}, {b})"
    );
    // Outside the map: the sky.
    let [r, g, b, _] = image.get_pixel(2, 2).0;
    assert_eq!([r, g, b], render::SKY_RGB, "corner should be sky");
}

fn xvfb() -> Option<(std::process::Child, String)> {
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
    let dir = std::env::temp_dir().join(format!("emberpath-gpu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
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
    // Non-blank: the scene's greens (roads) and the panel's greys are both there.
    let mut colours = std::collections::HashSet::new();
    let mut green = 0;
    for p in img.pixels() {
        colours.insert(p.0);
        if p.0[1] > 150 && p.0[0] < 80 && p.0[2] < 80 {
            green += 1;
        }
    }
    assert!(
        colours.len() > 50,
        "only {} colours: blank window?",
        colours.len()
    );
    assert!(green > 200, "only {green} green road pixels in the window");
}

#[test]
fn clicks_on_the_view_set_start_and_goal_and_the_route_follows() {
    use emberpath::app::{AppOptions, EmberApp};
    let world = small_world();
    let scenario = world.scenario().clone();
    let mut app = EmberApp::with_scenario(scenario, AppOptions::default(), false).expect("app");
    let size = (1000.0f32, 700.0f32);
    let camera = *app.camera();
    let terrain = app.world().scenario().terrain.clone();
    // Click just off a road: the start must snap onto the road, next to the click.
    let asked_start = Cell::new(30, 30);
    let asked_goal = Cell::new(220, 220);
    let px = |c: Cell| {
        camera
            .project(cell_point(&terrain, c), size)
            .expect("in view")
    };
    app.click(px(asked_start), size, false);
    app.click(px(asked_goal), size, true);
    let w = app.world();
    let (start, goal) = (w.scenario().start, w.scenario().goal);
    let map = &w.scenario().map;
    assert!(map.is_traversable(start, None) && map.is_traversable(goal, None));
    assert!(
        start.x.abs_diff(asked_start.x) <= 20 && start.y.abs_diff(asked_start.y) <= 20,
        "start {start}"
    );
    assert!(
        goal.x.abs_diff(asked_goal.x) <= 20 && goal.y.abs_diff(asked_goal.y) <= 20,
        "goal {goal}"
    );
    let route = w.route().expect("a route after the clicks");
    assert_eq!(route.cells.first(), Some(&start));
    assert_eq!(route.cells.last(), Some(&goal));

    // And on screen: the renderer draws that route where the camera puts it.
    let Some(gpu) = gpu() else { return };
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let size_px = (1000u32, 700u32);
    let frame = Frame {
        world: w,
        scene_id: 1,
        camera,
        size_px,
        palette: Palette::Paper,
        layers: Layers::default(),
        clock_s: 0.0,
        pins: &[],
    };
    let image = render_image(&gpu, &mut renderer, &frame).expect("render");
    let markers = [start, goal];
    // Route cells inside the view (a few pixels from its edges), away from the markers.
    let visible: Vec<(u32, u32)> = route
        .cells
        .iter()
        .filter(|c| !near_any(**c, &markers, 12))
        .filter_map(|&c| camera.project(cell_point(&terrain, c), size))
        .filter(|&(x, y)| x >= 3.0 && y >= 3.0 && x < size.0 - 3.0 && y < size.1 - 3.0)
        .map(|(x, y)| (x.round() as u32, y.round() as u32))
        .collect();
    let checked = visible.len();
    assert!(checked > 50, "only {checked} route cells in view");
    // Far away the ribbon is a pixel or two wide: red at or beside the projected point.
    let red = visible
        .iter()
        .filter(|&&(x, y)| {
            (x - 1..=x + 1).any(|px| {
                (y - 1..=y + 1).any(|py| {
                    let [r, g, b, _] = image.get_pixel(px, py).0;
                    r > 180 && g < 90 && b < 90
                })
            })
        })
        .count();
    assert!(
        red * 10 >= checked * 9,
        "only {red} of {checked} route cells drawn red"
    );
}

#[test]
fn the_real_app_in_a_kittest_harness_sets_start_and_goal_by_clicks_and_shows_the_route() {
    use eframe::egui;
    use emberpath::app::{AppOptions, EmberApp};
    if gpu().is_none() {
        return;
    }
    let scenario = small_world().scenario().clone();
    let mut harness = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1200.0, 800.0))
        .with_accessibility_check(false)
        .wgpu()
        .build_eframe(|cc| EmberApp::new(cc, scenario, AppOptions::default()).expect("app"));
    harness.run_steps(3);
    let [left, top, width, height] = harness
        .state()
        .view_rect()
        .expect("the 3D view is laid out");
    let camera = *harness.state().camera();
    let terrain = harness.state().world().scenario().terrain.clone();
    let size = (width, height);
    let screen = |c: Cell| {
        let (x, y) = camera
            .project(cell_point(&terrain, c), size)
            .expect("in view");
        egui::pos2(left + x, top + y)
    };
    let click =
        |harness: &mut egui_kittest::Harness<'_, EmberApp>, pos: egui::Pos2, shift: bool| {
            let modifiers = if shift {
                egui::Modifiers::SHIFT
            } else {
                egui::Modifiers::NONE
            };
            // As a user does it: shift held down over the whole click.
            harness.event(egui::Event::ModifiersChanged(modifiers));
            harness.hover_at(pos);
            harness.run_steps(1);
            for pressed in [true, false] {
                harness.event(egui::Event::PointerButton {
                    pos,
                    button: egui::PointerButton::Primary,
                    pressed,
                    modifiers,
                });
                harness.run_steps(1);
            }
            harness.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
            // Half a second (30 frames of 1/60 s), so the next click is not a double-click.
            harness.run_steps(30);
        };
    // The overview is framed to the view's shape: the whole map is on screen.
    let (w, h) = (
        terrain.elevations().width() - 1,
        terrain.elevations().height() - 1,
    );
    for corner in [
        Cell::new(0, 0),
        Cell::new(w, 0),
        Cell::new(0, h),
        Cell::new(w, h),
    ] {
        let p = screen(corner);
        assert!(
            p.x > left && p.y > top && p.x < left + width && p.y < top + height,
            "map corner {corner} at {p:?} is off the {width}×{height} view"
        );
    }
    let (asked_start, asked_goal) = (Cell::new(20, 190), Cell::new(190, 20));
    let before = harness.state().world().scenario().start;
    for c in [asked_start, asked_goal] {
        let p = screen(c);
        assert!(
            p.x > left && p.y > top && p.x < left + width && p.y < top + height,
            "{c} projects to {p:?}, outside the view"
        );
    }
    click(&mut harness, screen(asked_start), false);
    click(&mut harness, screen(asked_goal), true);
    let world = harness.state().world();
    let (start, goal) = (world.scenario().start, world.scenario().goal);
    assert_ne!(start, before, "the click did not move the start");
    assert!(
        start.x.abs_diff(asked_start.x) <= 20 && start.y.abs_diff(asked_start.y) <= 20,
        "start {start}"
    );
    assert!(
        goal.x.abs_diff(asked_goal.x) <= 20 && goal.y.abs_diff(asked_goal.y) <= 20,
        "goal {goal}; the app says {:?}",
        harness.state().status()
    );
    let route = world
        .route()
        .expect("a route in the app's state")
        .cells
        .clone();
    assert_eq!((route.first(), route.last()), (Some(&start), Some(&goal)));

    // On screen: the window the harness renders shows the route in red along its cells.
    let image = harness.render().expect("render the app");
    let ppp = image.width() as f32 / 1200.0;
    let markers = [start, goal];
    let visible: Vec<(u32, u32)> = route
        .iter()
        .filter(|c| !near_any(**c, &markers, 12))
        .map(|&c| screen(c))
        .filter(|p| {
            p.x > left + 3.0
                && p.y > top + 3.0
                && p.x < left + width - 3.0
                && p.y < top + height - 3.0
        })
        .map(|p| ((p.x * ppp).round() as u32, (p.y * ppp).round() as u32))
        .collect();
    assert!(
        visible.len() > 50,
        "only {} route cells in view",
        visible.len()
    );
    let red = visible
        .iter()
        .filter(|&&(x, y)| {
            (x.saturating_sub(1)..=x + 1).any(|px| {
                (y.saturating_sub(1)..=y + 1).any(|py| {
                    image
                        .get_pixel_checked(px, py)
                        .is_some_and(|p| p.0[0] > 180 && p.0[1] < 90 && p.0[2] < 90)
                })
            })
        })
        .count();
    assert!(
        red * 10 >= visible.len() * 9,
        "only {red} of {} route cells red on screen",
        visible.len()
    );
}

#[test]
fn the_render_command_writes_the_view_as_a_png() {
    if gpu().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("emberpath-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let out = dir.join("view.png");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("run emberpath")
    };
    let o = run(&[
        "render",
        "--step",
        "3",
        "--view",
        "top",
        "--size",
        "320x200",
        "--out",
        out.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = image::open(&out).expect("png").to_rgb8();
    assert_eq!(img.dimensions(), (320, 200));
    let sky = img.pixels().filter(|p| p.0 == render::SKY_RGB).count();
    assert!(sky < 320 * 200 / 2, "mostly sky: the terrain is missing");
    // Bad sizes and non-PNG outputs are refused before any work, and leave no file.
    let bad = dir.join("view.jpg");
    let o = run(&["render", "--out", bad.to_str().expect("path")]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("PNG"));
    assert!(!bad.exists());
    let o = run(&[
        "render",
        "--size",
        "0x10",
        "--out",
        out.to_str().expect("path"),
    ]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("WIDTHxHEIGHT"));
}

/// Frames between two clicks, so the second is not taken for a double-click (egui: 0.3 s).
const CLICK_GAP_FRAMES: usize = 20;

/// Runs the app's frames until `done` or a minute has passed (a job's thread is at work).
fn run_until(
    harness: &mut egui_kittest::Harness<'_, emberpath::app::EmberApp>,
    what: &str,
    done: impl Fn(&emberpath::app::EmberApp) -> bool,
) {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while !done(harness.state()) {
        assert!(
            std::time::Instant::now() < until,
            "{what}: not done after a minute; the app says {:?}",
            harness.state().status()
        );
        harness.run_steps(1);
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Moves a slider of the panel as assistive technology does, and lets the app see it.
fn set_slider(
    harness: &mut egui_kittest::Harness<'_, emberpath::app::EmberApp>,
    label: &str,
    value: f64,
) {
    use egui_kittest::kittest::Queryable;
    harness
        .get_by_role_and_label(eframe::egui::accesskit::Role::Slider, label)
        .set_value_accesskit(value);
    harness.run_steps(2);
}

/// Clicks a button that starts a background job and checks that the job started (a job that
/// fails at once, such as a missing viewer, says so in the status instead).
fn start_job(harness: &mut egui_kittest::Harness<'_, emberpath::app::EmberApp>, label: &str) {
    use egui_kittest::kittest::Queryable;
    let before = harness.state().status().to_string();
    let rect = harness.get_by_label(label).rect();
    harness.get_by_label(label).click();
    harness.run_steps(2);
    let app = harness.state();
    assert!(
        app.is_busy() || app.status() != before,
        "the click on {label:?} at {rect:?} did nothing; the app still says {before:?}"
    );
}

#[test]
fn the_side_panel_drives_the_simulation_and_writes_recordings_and_exports() {
    use eframe::egui;
    use egui::accesskit::Role;
    use egui_kittest::kittest::Queryable;
    use emberpath::app::{AppOptions, EmberApp};
    use emberpath::geo::Georef;
    use emberpath::geo::utm::Zone;
    use emberpath::scenario::{FireModelKind, WeatherEntry};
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
        out_dir: Some(dir.clone()),
        rerun_viewer: Some(viewer.clone()),
        ..AppOptions::default()
    };
    let start_scenario = scenario.clone();
    let mut harness = egui_kittest::Harness::builder()
        .with_size(egui::vec2(760.0, 1500.0))
        // Frames of 1/60 s, as on a screen: a double-click spans several of them.
        .with_step_dt(1.0 / 60.0)
        .with_accessibility_check(false)
        .wgpu()
        .build_eframe(|cc| EmberApp::new(cc, scenario, options).expect("app"));
    harness.run_steps(3);
    let gap =
        |harness: &mut egui_kittest::Harness<'_, EmberApp>| harness.run_steps(CLICK_GAP_FRAMES);

    // What-if wind, before the run starts: the fire then spreads as under that wind.
    set_slider(&mut harness, "speed m/s", 15.0);
    set_slider(&mut harness, "from °", 90.0);
    let wind = harness.state().world().scenario().wind_at(0.0);
    assert_eq!((wind.wind_speed_mps, wind.wind_from_deg), (15.0, 90.0));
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
    {
        let world = harness.state().world();
        let file = &world.scenario().file;
        assert_eq!(file.planner.kind, "time-aware");
        assert_eq!(file.planner.safety_margin_s, 600.0);
        assert_eq!(file.smoke.threshold, 3.0);
        assert_eq!(file.fire.model, FireModelKind::Rothermel);
        assert_eq!(world.steps(), 0, "a new planner or model starts over");
        let wind = world.scenario().wind_at(0.0);
        assert_eq!(
            (wind.wind_speed_mps, wind.wind_from_deg),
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
        .filter(|p| [p.0[0], p.0[1], p.0[2]] == render::SKY_RGB)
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
            [p[0], p[1], p[2]] == render::SKY_RGB
        }),
        "the top row of the saved view should be sky from edge to edge"
    );

    // The camera over the view: T top-down, R back to the overview, a drag orbits, the wheel
    // zooms.
    let [left, top, vw, vh] = harness.state().view_rect().expect("view laid out");
    let centre = egui::pos2(left + vw / 2.0, top + vh / 2.0);
    let terrain = harness.state().world().scenario().terrain.clone();
    harness.hover_at(centre);
    harness.run_steps(1);
    harness.key_press(egui::Key::T);
    harness.run_steps(2);
    assert_eq!(
        *harness.state().camera(),
        OrbitCamera::top_down(&terrain),
        "T: top-down"
    );
    harness.key_press(egui::Key::R);
    harness.run_steps(2);
    assert_eq!(
        *harness.state().camera(),
        OrbitCamera::overview_for_aspect(&terrain, vw / vh),
        "R: the overview"
    );
    let before = *harness.state().camera();
    harness.drag_at(centre);
    harness.run_steps(1);
    for dx in [20.0, 40.0, 60.0] {
        harness.hover_at(centre + egui::vec2(dx, 0.0));
        harness.run_steps(1);
    }
    harness.drop_at(centre + egui::vec2(60.0, 0.0));
    harness.run_steps(1);
    let orbited = *harness.state().camera();
    assert!(
        orbited.yaw_rad != before.yaw_rad && orbited.target == before.target,
        "a drag orbits about the same target: {before:?} → {orbited:?}"
    );
    harness.hover_at(centre);
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 4.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: egui::Modifiers::NONE,
    });
    harness.run_steps(CLICK_GAP_FRAMES);
    let zoomed = *harness.state().camera();
    assert!(
        zoomed.distance_m < orbited.distance_m,
        "the wheel up zooms in: {} → {} m",
        orbited.distance_m,
        zoomed.distance_m
    );
    gap(&mut harness);
    // A double-click flies to the point under it and leaves the start where it was.
    let start_before = harness.state().world().scenario().start;
    let aim = Cell::new(w / 3, h / 3);
    let (ax, ay) = zoomed
        .project(cell_point(&terrain, aim), (vw, vh))
        .expect("the aimed cell is in view");
    let at = egui::pos2(left + ax, top + ay);
    harness.hover_at(at);
    harness.run_steps(1);
    for pressed in [true, false, true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        harness.run_steps(1);
    }
    harness.run_steps(60);
    let flown = *harness.state().camera();
    let goal_point = cell_point(&terrain, aim);
    assert!(
        (flown.target - goal_point).length() < (zoomed.target - goal_point).length() / 5.0,
        "the camera should have flown to {aim}: target {:?} → {:?}, point {goal_point:?}",
        zoomed.target,
        flown.target
    );
    assert!(flown.distance_m < zoomed.distance_m, "and come closer");
    assert_eq!(
        harness.state().world().scenario().start,
        start_before,
        "a double-click does not set the start"
    );
    gap(&mut harness);

    // The scenario picker and the path field.
    harness.get_by_label("Scenario").click();
    gap(&mut harness);
    harness.get_by_label("paper_2_sources.toml").click();
    gap(&mut harness);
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
    let status = harness.state().status().to_string();
    assert!(status.contains("no/such/scenario.toml"), "{status}");
    assert_eq!(
        harness.state().world().scenario().name,
        expected,
        "a bad path keeps the loaded scenario"
    );
}
