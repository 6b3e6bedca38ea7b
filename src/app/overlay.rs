//! What the 3D view draws over the scene to keep a viewer oriented: place names at their
//! projected positions (hidden behind terrain), a scale bar that follows the zoom, a north arrow
//! that turns with the camera, and a legend of elevation and road classes.
//! The geometry is the camera's own projection ([`OrbitCamera::project`]), so it stays true as
//! the view orbits, pans and zooms.

use eframe::egui;
use glam::Vec3;

use crate::render::Palette;
use crate::render::camera::OrbitCamera;
use crate::render::world_space::{pick_cell, world_from_cell};
use crate::roads::{Place, PlaceKind};
use crate::style;
use crate::terrain::Heightfield;

/// The scale bar is at most this long, points.
const SCALE_BAR_MAX_PT: f32 = 160.0;
/// Length of the north arrow, points.
const ARROW_PT: f32 = 28.0;

/// The longest 1, 2 or 5 × 10ᵏ metres not over `max_m` (0 when `max_m` is not positive).
pub(super) fn nice_length_m(max_m: f32) -> f32 {
    if !(max_m.is_finite() && max_m > 0.0) {
        return 0.0;
    }
    let decade = 10f32.powf(max_m.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|f| f * decade)
        .find(|&l| l <= max_m * (1.0 + 1e-6))
        .unwrap_or(decade)
}

/// The scale bar's label: metres under a kilometre, else kilometres.
pub(super) fn length_label(m: f32) -> String {
    if m >= 1000.0 {
        format!("{} km", m / 1000.0)
    } else {
        format!("{m} m")
    }
}

/// Points on screen per metre of ground across the view at the camera's target (the middle of
/// the view), in a view `size` points large; `None` when the target is off screen.
pub(super) fn points_per_metre(camera: &OrbitCamera, size: (f32, f32)) -> Option<f32> {
    // A metre-long step along the screen's horizontal, on the ground at the target.
    let (sy, cy) = camera.yaw_rad.sin_cos();
    let across = Vec3::new(cy, 0.0, -sy);
    let probe_m = camera.distance_m * 0.05;
    let a = camera.project(camera.target, size)?;
    let b = camera.project(camera.target + across * probe_m, size)?;
    let d = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
    (d > 0.0).then_some(d / probe_m)
}

/// The screen direction (unit, y down) of north (−z, up the map's rows) at the camera's
/// target; `None` when looking straight along it.
pub(super) fn north_on_screen(camera: &OrbitCamera, size: (f32, f32)) -> Option<egui::Vec2> {
    let probe_m = camera.distance_m * 0.05;
    let a = camera.project(camera.target, size)?;
    let b = camera.project(camera.target + Vec3::new(0.0, 0.0, -probe_m), size)?;
    let v = egui::vec2(b.0 - a.0, b.1 - a.1);
    (v.length() > 1e-3).then(|| v.normalized())
}

/// Most labels drawn in one frame (each costs a ray against the terrain).
const MAX_LABELS: usize = 150;

/// Whether the terrain hides `point` from the camera: the ray from the eye meets the ground
/// more than `tolerance_m` before it.
pub(super) fn hidden_by_terrain(
    camera: &OrbitCamera,
    terrain: &Heightfield,
    point: Vec3,
    tolerance_m: f32,
) -> bool {
    let eye = camera.eye();
    let to = point - eye;
    let Some(hit) = pick_cell(terrain, eye, to.normalize_or_zero()) else {
        return false;
    };
    // Compared across the ground (x, z): the hit cell's centre stands at its top, which on a
    // steep face is far above where the ray met it.
    let ground = world_from_cell(terrain, hit);
    let across = |p: Vec3| (p.x - eye.x).hypot(p.z - eye.z);
    across(ground) < across(point) - tolerance_m
}

/// Draws the names of `places` at their projected positions, larger places first, skipping a
/// label that would overlap one already drawn and those behind terrain.
pub(super) fn draw_labels(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    terrain: &Heightfield,
    places: &[Place],
) {
    let size = (rect.width(), rect.height());
    let cell_m = terrain.cell_size_m() as f32;
    let mut order: Vec<&Place> = places.iter().collect();
    order.sort_by_key(|p| p.kind);
    let mut taken: Vec<egui::Rect> = Vec::new();
    for place in order {
        if taken.len() >= MAX_LABELS {
            break;
        }
        let ground = world_from_cell(terrain, place.cell);
        let Some((x, y)) = camera.project(ground, size) else {
            continue;
        };
        let at = rect.min + egui::vec2(x, y);
        if !rect.shrink(4.0).contains(at) {
            continue;
        }
        let (font, ink) = match place.kind {
            PlaceKind::Town => (egui::FontId::proportional(16.0), egui::Color32::WHITE),
            PlaceKind::Village => (
                egui::FontId::proportional(14.0),
                egui::Color32::from_gray(235),
            ),
            PlaceKind::Hamlet => (
                egui::FontId::proportional(12.0),
                egui::Color32::from_gray(220),
            ),
            PlaceKind::Road => (
                egui::FontId::proportional(12.0),
                egui::Color32::from_rgb(255, 236, 170),
            ),
        };
        let galley = painter.layout_no_wrap(place.name.clone(), font, ink);
        let label = egui::Rect::from_center_size(
            at + egui::vec2(0.0, -12.0),
            galley.size() + egui::vec2(8.0, 4.0),
        );
        if taken.iter().any(|r| r.intersects(label)) {
            continue;
        }
        if hidden_by_terrain(camera, terrain, ground, 3.0 * cell_m) {
            continue;
        }
        taken.push(label);
        painter.rect_filled(label, 3.0, egui::Color32::from_black_alpha(140));
        if place.kind != PlaceKind::Road {
            painter.circle_filled(at, 3.0, ink);
        }
        painter.galley(label.min + egui::vec2(4.0, 2.0), galley, ink);
    }
}

/// Draws the scale bar, the north arrow and the legend over the view `rect`.
pub(super) fn draw(
    painter: &egui::Painter,
    rect: egui::Rect,
    camera: &OrbitCamera,
    terrain: &Heightfield,
    palette: Palette,
) {
    let size = (rect.width(), rect.height());
    let ink = egui::Color32::from_gray(235);
    let shadow = egui::Color32::from_black_alpha(160);
    let font = egui::FontId::proportional(13.0);
    if let Some(ppm) = points_per_metre(camera, size) {
        let length_m = nice_length_m(SCALE_BAR_MAX_PT / ppm);
        let length_pt = length_m * ppm;
        let left = rect.left_bottom() + egui::vec2(16.0, -22.0);
        let right = left + egui::vec2(length_pt, 0.0);
        let back =
            egui::Rect::from_min_max(left + egui::vec2(-6.0, -20.0), right + egui::vec2(6.0, 8.0));
        painter.rect_filled(back, 3.0, shadow);
        let stroke = egui::Stroke::new(2.0, ink);
        painter.line_segment([left, right], stroke);
        for end in [left, right] {
            painter.line_segment([end, end + egui::vec2(0.0, -6.0)], stroke);
        }
        painter.text(
            left + egui::vec2(length_pt / 2.0, -8.0),
            egui::Align2::CENTER_BOTTOM,
            format!("{} (view centre)", length_label(length_m)),
            font.clone(),
            ink,
        );
    }
    if let Some(north) = north_on_screen(camera, size) {
        let centre = rect.right_top() + egui::vec2(-40.0, 62.0);
        painter.circle_filled(centre, ARROW_PT * 0.8, shadow);
        let tip = centre + north * ARROW_PT * 0.6;
        let tail = centre - north * ARROW_PT * 0.6;
        let side = egui::vec2(-north.y, north.x) * ARROW_PT * 0.22;
        painter.add(egui::Shape::convex_polygon(
            vec![tip, centre + side, tail, centre - side],
            egui::Color32::from_rgb(220, 60, 50),
            egui::Stroke::new(1.0, ink),
        ));
        painter.text(
            tip + north * 10.0,
            egui::Align2::CENTER_CENTER,
            "N",
            egui::FontId::proportional(14.0),
            ink,
        );
    }
    legend(painter, rect, terrain, palette, &font, ink, shadow);
}

/// Elevation (the natural palette's ramp, lowest to highest) and the road classes, at the
/// view's bottom right.
fn legend(
    painter: &egui::Painter,
    rect: egui::Rect,
    terrain: &Heightfield,
    palette: Palette,
    font: &egui::FontId,
    ink: egui::Color32,
    shadow: egui::Color32,
) {
    let c = |[r, g, b]: [u8; 3]| egui::Color32::from_rgb(r, g, b);
    let (good, bad, ground) = match palette {
        Palette::Natural => (style::NATURAL_GOOD_RGB, style::NATURAL_BAD_RGB, None),
        Palette::Paper => (
            style::PAPER_GOOD_RGB,
            style::PAPER_BAD_RGB,
            Some(style::PAPER_GROUND_RGB),
        ),
    };
    let width = 170.0;
    let top_left = rect.right_bottom() + egui::vec2(-width - 12.0, -112.0);
    painter.rect_filled(
        egui::Rect::from_min_size(top_left, egui::vec2(width, 100.0)),
        3.0,
        shadow,
    );
    let mut y = top_left.y + 8.0;
    let x = top_left.x + 8.0;
    match ground {
        None => {
            let (lo, hi) = terrain
                .elevations()
                .as_slice()
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &e| {
                    (a.min(e), b.max(e))
                });
            let ramp_w = width - 16.0;
            let n = 24;
            for k in 0..n {
                let t = k as f32 / (n - 1) as f32;
                let x0 = x + ramp_w * k as f32 / n as f32;
                painter.rect_filled(
                    egui::Rect::from_min_size(
                        egui::pos2(x0, y),
                        egui::vec2(ramp_w / n as f32 + 0.5, 10.0),
                    ),
                    0.0,
                    c(style::natural_ground(t)),
                );
            }
            y += 12.0;
            painter.text(
                egui::pos2(x, y),
                egui::Align2::LEFT_TOP,
                format!("{lo:.0} m"),
                font.clone(),
                ink,
            );
            painter.text(
                egui::pos2(x + ramp_w, y),
                egui::Align2::RIGHT_TOP,
                format!("{hi:.0} m elevation"),
                font.clone(),
                ink,
            );
            y += 20.0;
        }
        Some(g) => {
            swatch(painter, egui::pos2(x, y), c(g), "background", font, ink);
            y += 32.0;
        }
    }
    for (rgb, text) in [
        (good, "good-condition road"),
        (bad, "bad-condition road"),
        (style::ROUTE_RGB, "route"),
    ] {
        swatch(painter, egui::pos2(x, y), c(rgb), text, font, ink);
        y += 18.0;
    }
}

fn swatch(
    painter: &egui::Painter,
    at: egui::Pos2,
    fill: egui::Color32,
    text: &str,
    font: &egui::FontId,
    ink: egui::Color32,
) {
    painter.rect_filled(
        egui::Rect::from_min_size(at, egui::vec2(12.0, 12.0)),
        2.0,
        fill,
    );
    painter.text(
        at + egui::vec2(18.0, -1.0),
        egui::Align2::LEFT_TOP,
        text,
        font.clone(),
        ink,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point behind a ridge is hidden, the same point seen from above is not.
    #[test]
    fn labels_behind_a_ridge_are_hidden() {
        let n = 128;
        // A wall across the middle row band, 2000 m high; flat ground elsewhere.
        let heights: Vec<f32> = (0..n * n)
            .map(|i| {
                if (60..68).contains(&(i / n)) {
                    2000.0
                } else {
                    0.0
                }
            })
            .collect();
        let grid = crate::grid::Grid::from_vec(n as u32, n as u32, heights).expect("grid");
        let terrain = Heightfield::new(grid, 10.0);
        let behind = world_from_cell(&terrain, crate::grid::Cell::new(64, 20));
        let mut cam = OrbitCamera::top_down(&terrain);
        // Far above the wall (3 km with the view's exaggeration).
        cam.distance_m = 50_000.0;
        assert!(
            !hidden_by_terrain(&cam, &terrain, behind, 30.0),
            "seen from above"
        );
        // Low, from the south (yaw 0 looks north), with the wall between.
        cam.pitch_rad = 0.1;
        cam.target = world_from_cell(&terrain, crate::grid::Cell::new(64, 100));
        cam.distance_m = 300.0;
        assert!(
            hidden_by_terrain(&cam, &terrain, behind, 30.0),
            "behind the wall"
        );
        let near = world_from_cell(&terrain, crate::grid::Cell::new(64, 110));
        assert!(
            !hidden_by_terrain(&cam, &terrain, near, 30.0),
            "in front of the wall"
        );
    }

    #[test]
    fn scale_lengths_are_round_and_fit() {
        for (max, want) in [
            (160.0, 100.0),
            (260.0, 200.0),
            (999.0, 500.0),
            (1000.0, 1000.0),
            (7.0, 5.0),
            (0.3, 0.2),
        ] {
            assert!(
                (nice_length_m(max) - want).abs() < want * 1e-5,
                "{max}: {}",
                nice_length_m(max)
            );
        }
        assert_eq!(nice_length_m(0.0), 0.0);
        assert_eq!(length_label(2000.0), "2 km");
        assert_eq!(length_label(500.0), "500 m");
    }

    /// The scale bar halves when the camera comes twice as close (at the target, the scale is
    /// inversely proportional to the distance), and a top-down view has north straight up;
    /// turned half round, straight down.
    #[test]
    fn scale_follows_the_zoom_and_north_the_camera() {
        let terrain = Heightfield::flat(256, 256, 10.0);
        let size = (800.0, 600.0);
        let mut cam = OrbitCamera::top_down(&terrain);
        let far = points_per_metre(&cam, size).expect("on screen");
        cam.distance_m /= 2.0;
        let near = points_per_metre(&cam, size).expect("on screen");
        assert!((near / far - 2.0).abs() < 0.02, "{near} / {far}");
        let n = north_on_screen(&cam, size).expect("north");
        assert!(n.y < -0.99, "north is up in a top view: {n:?}");
        cam.yaw_rad += std::f32::consts::PI;
        let n = north_on_screen(&cam, size).expect("north");
        assert!(n.y > 0.99, "turned round, north is down: {n:?}");
        // The screen's metres agree with the camera's field of view at the target.
        let cam = OrbitCamera::top_down(&terrain);
        let want = size.1 / (2.0 * cam.distance_m * (cam.fov_y_rad / 2.0).tan());
        let got = points_per_metre(&cam, size).expect("on screen");
        assert!((got / want - 1.0).abs() < 0.02, "{got} vs {want}");
    }
}
