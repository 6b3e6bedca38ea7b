//! What the GPU tests share: the adapter (or a skip line), a small world, an app in a kittest
//! harness, and ways to drive it as a user does.

use std::path::Path;
use std::time::{Duration, Instant};

use eframe::egui;
use egui_kittest::Harness;
use emberpath::Cell;
use emberpath::app::{AppOptions, EmberApp};
use emberpath::render::offscreen::Gpu;
use emberpath::scenario::Scenario;
use emberpath::sim::World;

pub type AppHarness<'a> = Harness<'a, EmberApp>;

pub fn require_gpu() -> bool {
    std::env::var("EMBERPATH_REQUIRE_GPU").as_deref() == Ok("1")
}

/// The adapter, or `None` after a skip line (a failure with EMBERPATH_REQUIRE_GPU=1).
pub fn gpu() -> Option<Gpu> {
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
pub fn small_world() -> World {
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
wind_speed_mps = 0.17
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

pub fn near_any(c: Cell, cells: &[Cell], d: u32) -> bool {
    cells
        .iter()
        .any(|r| r.x.abs_diff(c.x) <= d && r.y.abs_diff(c.y) <= d)
}

/// The real app (its wgpu renderer included) over `scenario` in a harness of `size` points,
/// with frames of 1/60 s as on a screen (a double-click spans several of them).
pub fn app_harness(
    scenario: Scenario,
    options: AppOptions,
    size: egui::Vec2,
) -> AppHarness<'static> {
    let mut harness = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .with_accessibility_check(false)
        .wgpu()
        .build_eframe(|cc| EmberApp::new(cc, scenario, options).expect("app"));
    harness.run_steps(3);
    harness
}

/// Frames between two clicks, so the second is not taken for a double-click (egui: 0.3 s).
pub const CLICK_GAP_FRAMES: usize = 20;

pub fn gap(harness: &mut AppHarness<'_>) {
    harness.run_steps(CLICK_GAP_FRAMES);
}

/// Lets the simulation worker carry out what the app asked and shows its newest snapshot.
pub fn settle(harness: &mut AppHarness<'_>) {
    assert!(harness.state_mut().sync(), "the simulation worker is stuck");
    harness.run_steps(1);
}

/// Runs the app's frames until `done` or a minute has passed (a job's thread is at work).
pub fn run_until(harness: &mut AppHarness<'_>, what: &str, done: impl Fn(&EmberApp) -> bool) {
    let until = Instant::now() + Duration::from_secs(60);
    while !done(harness.state()) {
        assert!(
            Instant::now() < until,
            "{what}: not done after a minute; the app says {:?}",
            harness.state().status()
        );
        harness.run_steps(1);
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Moves a slider of the panel as assistive technology does, and lets the app see it.
pub fn set_slider(harness: &mut AppHarness<'_>, label: &str, value: f64) {
    use egui_kittest::kittest::Queryable;
    harness
        .get_by_role_and_label(egui::accesskit::Role::Slider, label)
        .set_value_accesskit(value);
    harness.run_steps(2);
}

/// Clicks a button that starts a background job and checks that the job started (a job that
/// fails at once, such as a missing viewer, says so in the status instead).
pub fn start_job(harness: &mut AppHarness<'_>, label: &str) {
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

/// A click at `pos` as a user makes it (shift held over the whole click), then half a second
/// so that the next click is not a double-click.
pub fn click_at(harness: &mut AppHarness<'_>, pos: egui::Pos2, shift: bool) {
    let modifiers = if shift {
        egui::Modifiers::SHIFT
    } else {
        egui::Modifiers::NONE
    };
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
    harness.run_steps(30);
}
