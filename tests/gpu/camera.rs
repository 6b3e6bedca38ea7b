//! Clicks and the camera on the 3D view of the real app in a kittest harness: a click sets the
//! start, shift-click the goal, and the route follows on screen; T, R, a drag, the wheel and a
//! double-click move the camera.

use eframe::egui;
use emberpath::Cell;
use emberpath::app::AppOptions;
use emberpath::render::camera::OrbitCamera;
use emberpath::render::world_space::world_from_cell;

use crate::harness::{
    CLICK_GAP_FRAMES, app_harness, click_at, gap, gpu, near_any, settle, small_world,
};

#[test]
fn the_real_app_in_a_kittest_harness_sets_start_and_goal_by_clicks_and_shows_the_route() {
    if gpu().is_none() {
        return;
    }
    let scenario = small_world().scenario().clone();
    let mut harness = app_harness(scenario, AppOptions::default(), egui::vec2(1200.0, 800.0));
    let [left, top, width, height] = harness
        .state()
        .view_rect()
        .expect("the 3D view is laid out");
    let camera = *harness.state().camera();
    let terrain = harness.state().world().scenario().terrain.clone();
    let size = (width, height);
    let screen = |c: Cell| {
        let (x, y) = camera
            .project(world_from_cell(&terrain, c), size)
            .expect("in view");
        egui::pos2(left + x, top + y)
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
    let before = harness.state().world().start();
    for c in [asked_start, asked_goal] {
        let p = screen(c);
        assert!(
            p.x > left && p.y > top && p.x < left + width && p.y < top + height,
            "{c} projects to {p:?}, outside the view"
        );
    }
    click_at(&mut harness, screen(asked_start), false);
    click_at(&mut harness, screen(asked_goal), true);
    settle(&mut harness);
    let world = harness.state().world();
    let (start, goal) = (world.start(), world.goal());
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
fn the_camera_keys_a_drag_the_wheel_and_a_double_click_move_the_view() {
    if gpu().is_none() {
        return;
    }
    let scenario = small_world().scenario().clone();
    let mut harness = app_harness(scenario, AppOptions::default(), egui::vec2(1200.0, 800.0));
    // The camera over the view: T top-down, R back to the overview, a drag orbits, the wheel
    // zooms.
    let [left, top, vw, vh] = harness.state().view_rect().expect("view laid out");
    let (w, h) = (
        harness.state().world().scenario().map.width(),
        harness.state().world().scenario().map.height(),
    );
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
    let start_before = harness.state().world().start();
    let aim = Cell::new(w / 3, h / 3);
    let (ax, ay) = zoomed
        .project(world_from_cell(&terrain, aim), (vw, vh))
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
    let goal_point = world_from_cell(&terrain, aim);
    assert!(
        (flown.target - goal_point).length() < (zoomed.target - goal_point).length() / 5.0,
        "the camera should have flown to {aim}: target {:?} → {:?}, point {goal_point:?}",
        zoomed.target,
        flown.target
    );
    assert!(flown.distance_m < zoomed.distance_m, "and come closer");
    settle(&mut harness);
    assert_eq!(
        harness.state().world().start(),
        start_before,
        "a double-click does not set the start"
    );
}
