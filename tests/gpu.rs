//! On the GPU (lavapipe in CI): the offscreen renderer draws the route, the fire and the
//! ground where the camera says they are, and the real app opens a window and shows the scene.
//! Without an adapter (or Xvfb) these print a skip line; EMBERPATH_REQUIRE_GPU=1 fails instead.

use std::path::{Path, PathBuf};
use std::process::Command;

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
