//! The offscreen renderer draws the route, the fire and the ground where the camera projects
//! them; the render command writes that view as a PNG.

use std::process::Command;

use emberpath::app::{AppOptions, EmberApp};
use emberpath::render::camera::OrbitCamera;
use emberpath::render::offscreen::{COLOR_FORMAT, render_image};
use emberpath::render::world_space::world_from_cell;
use emberpath::render::{Frame, Layers, Palette, Renderer};
use emberpath::style;
use emberpath::{Cell, RoadClass};

use crate::harness::{gpu, near_any, small_world};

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
            .project(
                world_from_cell(terrain, cell),
                (size.0 as f32, size.1 as f32),
            )
            .expect("in view");
        image.get_pixel(x.round() as u32, y.round() as u32).0
    };
    let scenario = world.scenario();
    let route = world.route_ahead().to_vec();
    let travelled = world.travelled();
    let markers = [world.start(), world.goal(), world.evacuee()];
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
    let dark = style::BURNED_RGB;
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
    let paper = style::PAPER_GROUND_RGB;
    assert!(
        r.abs_diff(paper[0]) < 10 && g.abs_diff(paper[1]) < 10 && b.abs_diff(paper[2]) < 10,
        "ground {ground} drawn as ({r}, {g}, {b})"
    );
    // Outside the map: the sky.
    let [r, g, b, _] = image.get_pixel(2, 2).0;
    assert_eq!([r, g, b], style::SKY_RGB, "corner should be sky");
}

#[test]
fn clicks_on_the_view_set_start_and_goal_and_the_route_follows() {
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
            .project(world_from_cell(&terrain, c), size)
            .expect("in view")
    };
    app.click(px(asked_start), size, false);
    app.click(px(asked_goal), size, true);
    assert!(app.sync(), "the simulation worker is stuck");
    let w = app.world();
    let (start, goal) = (w.start(), w.goal());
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
        .filter_map(|&c| camera.project(world_from_cell(&terrain, c), size))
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
fn the_render_command_writes_the_view_as_a_png() {
    if gpu().is_none() {
        return;
    }
    let dir = crate::common::scratch("render");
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
    let sky = img.pixels().filter(|p| p.0 == style::SKY_RGB).count();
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
    // Maps one cell wide or high render too (their terrain is one flat quad; it panicked), and
    // so does one wider than lavapipe's largest texture (16384: the cell colours are reduced).
    for (name, w, h) in [("dot", 1, 1), ("line", 9, 1), ("wide", 20_000, 3)] {
        let mask = dir.join(format!("{name}.png"));
        image::RgbImage::from_pixel(w, h, image::Rgb([0, 255, 0]))
            .save(&mask)
            .expect("mask");
        let scenario = dir.join(format!("{name}.toml"));
        std::fs::write(
            &scenario,
            format!(
                "[map]\nkind = \"file\"\npath = \"{name}.png\"\n\
                 [evacuee]\nstart = [0, 0]\ngoal = [{}, 0]\n",
                w - 1
            ),
        )
        .expect("scenario");
        let o = run(&[
            "render",
            "--scenario",
            scenario.to_str().expect("path"),
            "--size",
            "64x48",
            "--out",
            out.to_str().expect("path"),
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            image::open(&out).expect("png").to_rgb8().dimensions(),
            (64, 48)
        );
    }
}

/// A robust run's forecast colours the roads by risk (grey safe to red, equal green and blue),
/// and the layer toggle puts the road colours back.
#[test]
fn the_risk_layer_colours_roads_by_the_forecast() {
    let Some(gpu) = gpu() else { return };
    let mut scenario = crate::harness::small_world().scenario().clone();
    scenario.file.planner.kind = emberpath::PlannerKind::Robust;
    scenario.file.forecast.members = 4;
    scenario.file.forecast.horizon_s = 1200.0;
    let world = emberpath::sim::World::new(scenario).expect("route");
    let risk = world
        .risk_on_arrival()
        .expect("a robust run has a risk map");
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let terrain = &world.scenario().terrain;
    let camera = OrbitCamera::top_down(terrain);
    let size = (1024u32, 1024u32);
    let render = |renderer: &mut Renderer, risk_layer: bool| {
        let frame = Frame {
            world: &world,
            scene_id: 1,
            camera,
            size_px: size,
            palette: Palette::Paper,
            layers: Layers {
                risk: risk_layer,
                route: false,
                markers: false,
                ..Layers::default()
            },
            clock_s: 0.0,
            pins: &[],
        };
        render_image(&gpu, renderer, &frame).expect("render")
    };
    let on = render(&mut renderer, true);
    let off = render(&mut renderer, false);
    let scenario = world.scenario();
    let mut checked = 0;
    let good: Vec<Cell> = scenario
        .map
        .classes()
        .iter_cells()
        .filter(|(_, class)| **class == RoadClass::Good)
        .map(|(c, _)| c)
        .collect();
    for (k, &cell) in good.iter().enumerate() {
        if k % 7 != 0 {
            continue;
        }
        if !risk.get(cell).is_some_and(|p| p.is_finite())
            || world.fire_state(cell) != emberpath::sim::FireState::Unburned
        {
            continue;
        }
        let Some((x, y)) = camera.project(
            world_from_cell(terrain, cell),
            (size.0 as f32, size.1 as f32),
        ) else {
            continue;
        };
        let (x, y) = (x.round() as u32, y.round() as u32);
        let [r, g, b, _] = on.get_pixel(x, y).0;
        let [_, g_off, b_off, _] = off.get_pixel(x, y).0;
        if u16::from(g_off) > u16::from(b_off) + 60 {
            // A green paper road without the layer; with it, the risk colour (g = b).
            assert!(
                g.abs_diff(b) <= 12 && u16::from(r) + 12 >= u16::from(g),
                "{cell}: ({r}, {g}, {b}) with the layer"
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 5,
        "only {checked} of {} good road cells checked",
        good.len()
    );
}

/// With a forecast, the departure layer colours road cells by the minutes left to leave them
/// (the class of the World's departure map), and the route ribbon by its risk cell by cell:
/// near white where no member closes a cell before the evacuee passes it, red without the
/// layer.
#[test]
fn the_departure_layer_and_the_route_ribbon_show_the_forecast() {
    let Some(gpu) = gpu() else { return };
    let mut scenario = crate::harness::small_world().scenario().clone();
    scenario.file.planner.kind = emberpath::PlannerKind::Robust;
    scenario.file.forecast.members = 4;
    scenario.file.forecast.horizon_s = 1200.0;
    let world = emberpath::sim::World::new(scenario).expect("route");
    let latest = world
        .latest_departure()
        .expect("a robust run has a departure map");
    let risk = world
        .route_ahead_risk()
        .expect("a robust run rates its route");
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let terrain = &world.scenario().terrain;
    let camera = OrbitCamera::top_down(terrain);
    let size = (1024u32, 1024u32);
    let render = |renderer: &mut Renderer, layers: Layers| {
        let frame = Frame {
            world: &world,
            scene_id: 1,
            camera,
            size_px: size,
            palette: Palette::Paper,
            layers,
            clock_s: 0.0,
            pins: &[],
        };
        render_image(&gpu, renderer, &frame).expect("render")
    };
    let px = |cell: Cell| {
        camera
            .project(
                world_from_cell(terrain, cell),
                (size.0 as f32, size.1 as f32),
            )
            .map(|(x, y)| (x.round() as u32, y.round() as u32))
    };
    let nearest_class = |rgb: [u8; 3]| {
        let d = |c: [u8; 3]| -> i32 {
            (0..3)
                .map(|k| (i32::from(c[k]) - i32::from(rgb[k])).pow(2))
                .sum()
        };
        style::DEPARTURE_CLASSES
            .iter()
            .enumerate()
            .min_by_key(|(_, (_, c))| d(*c))
            .map(|(k, _)| k)
    };
    let class_of = |minutes: f32| {
        let rgb = style::departure_rgb(minutes);
        style::DEPARTURE_CLASSES.iter().position(|(_, c)| *c == rgb)
    };
    let departure = render(
        &mut renderer,
        Layers {
            departure: true,
            route: false,
            markers: false,
            shading: false,
            ..Layers::default()
        },
    );
    let now = world.time_s();
    let mut checked = 0;
    let mut classes_seen = std::collections::BTreeSet::new();
    for (k, (cell, class)) in world.scenario().map.classes().iter_cells().enumerate() {
        if k % 5 != 0 || !class.is_road() {
            continue;
        }
        if world.fire_state(cell) != emberpath::sim::FireState::Unburned {
            continue;
        }
        // Cells beside a road of another class or colour blur at this scale: keep the
        // cells whose four neighbours are road too.
        let inner = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .all(|(dx, dy)| {
                let (x, y) = (i64::from(cell.x) + dx, i64::from(cell.y) + dy);
                x >= 0
                    && y >= 0
                    && world
                        .scenario()
                        .map
                        .classes()
                        .get(Cell::new(x as u32, y as u32))
                        .is_some_and(|c| c.is_road())
            });
        let Some((x, y)) = px(cell).filter(|_| inner) else {
            continue;
        };
        let l = *latest.get(cell).expect("cell");
        let want = class_of(((f64::from(l) - now) / 60.0) as f32);
        let [r, g, b, _] = departure.get_pixel(x, y).0;
        assert_eq!(
            nearest_class([r, g, b]),
            want,
            "{cell}: ({r}, {g}, {b}), latest {l} s"
        );
        classes_seen.insert(want);
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} road cells checked");
    assert!(
        classes_seen.len() >= 2,
        "one colour class only ({classes_seen:?}): the check would pass on a flat colour"
    );

    // The route ribbon: near white on the cells no member closes first, red without the layer.
    let with = render(
        &mut renderer,
        Layers {
            markers: false,
            ..Layers::default()
        },
    );
    let without = render(
        &mut renderer,
        Layers {
            risk: false,
            markers: false,
            ..Layers::default()
        },
    );
    let ahead = world.route_ahead();
    let mut on_route = 0;
    for (k, &cell) in ahead.iter().enumerate().skip(2).step_by(9) {
        // Both segments touching the cell share its colour class.
        if risk[k] > 0.0 || risk[k - 1] > 0.0 || risk.get(k + 1).is_some_and(|&p| p > 0.0) {
            continue;
        }
        let Some((x, y)) = px(cell) else { continue };
        let [r, g, b, _] = with.get_pixel(x, y).0;
        assert!(
            r > 200 && g > 200 && b > 200,
            "{cell}: ({r}, {g}, {b}) with the layer"
        );
        let [r, g, b, _] = without.get_pixel(x, y).0;
        assert!(
            r > 150 && g < 90 && b < 90,
            "{cell}: ({r}, {g}, {b}) without it"
        );
        on_route += 1;
    }
    assert!(
        on_route >= 5,
        "only {on_route} route cells checked of {}",
        ahead.len()
    );
}

/// Ctrl-clicks add an exit where they land and remove the exit they land on; the route goes to
/// the best of them, and a reset keeps them.
#[test]
fn ctrl_clicks_add_and_remove_exits() {
    let world = small_world();
    let scenario = world.scenario().clone();
    let mut app = EmberApp::with_scenario(scenario, AppOptions::default(), false).expect("app");
    let size = (1000.0f32, 700.0f32);
    let camera = *app.camera();
    let terrain = app.world().scenario().terrain.clone();
    let px = |c: Cell| {
        camera
            .project(world_from_cell(&terrain, c), size)
            .expect("in view")
    };
    let goal = app.world().goal();
    // An exit next to the start: the route now ends there.
    let start = app.world().evacuee();
    app.click_exit(px(Cell::new(start.x + 40, start.y)), size);
    assert!(app.sync(), "the simulation worker is stuck");
    let exits = app.world().exits().to_vec();
    assert_eq!(exits.len(), 2, "{exits:?}");
    assert_eq!(exits[0], goal);
    let added = exits[1];
    let map = &app.world().scenario().map;
    assert!(
        map.is_traversable(added, None),
        "the exit snapped to a road"
    );
    let end = *app
        .world()
        .route()
        .expect("a route")
        .cells
        .last()
        .expect("a cell");
    assert!(exits.contains(&end));
    // A ctrl-click on it removes it again; the last exit cannot be removed.
    app.click_exit(px(added), size);
    assert!(app.sync());
    assert_eq!(app.world().exits(), &[goal]);
    app.click_exit(px(goal), size);
    assert!(app.sync());
    assert_eq!(app.world().exits(), &[goal], "the last exit stays");
}
