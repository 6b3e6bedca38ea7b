//! The 3D view: the scene drawn by the renderer, the camera (orbit, pan, zoom, keys, fly-to on
//! a double click) and picking. A click is handed back to the app once the double-click delay
//! has passed (so the first click of a double-click does not move the start).

use std::time::Instant;

use eframe::egui;

use crate::grid::Cell;
use crate::render::blit::{SceneResources, scene_callback};
use crate::render::camera::OrbitCamera;
use crate::render::world_space::{pick_cell, world_from_cell};
use crate::render::{Frame, Layers, Palette};
use crate::roads::RoadMap;
use crate::sim::World;
use crate::terrain::Heightfield;

/// A click on the view, in points from its top left, of a view of `view` points; with shift (or
/// the right button) it sets the goal.
#[derive(Clone, Copy, Debug)]
pub(super) struct Click {
    pub pixel: (f32, f32),
    pub view: (f32, f32),
    pub goal: bool,
    /// Ctrl-click (⌘ on macOS): add or remove an exit there.
    pub exit: bool,
}

/// What the view shows this frame.
pub(super) struct Scene<'a> {
    pub world: &'a World,
    /// The terrain clicks are picked on (the loaded scenario's).
    pub terrain: &'a Heightfield,
    pub scene_id: u64,
    pub palette: Palette,
    pub layers: Layers,
    pub pins: &'a [(Cell, [u8; 3])],
}

/// The camera and what the pointer is doing on the view.
pub(super) struct Viewport {
    pub camera: OrbitCamera,
    /// Where the view was last laid out, in points: left, top, width, height.
    pub rect: Option<[f32; 4]>,
    /// Frame the overview to the view's shape once it is laid out (at start, after a load).
    pub fit_camera: bool,
    fly_to: Option<glam::Vec3>,
    /// A click that becomes a start or goal unless a second click follows; egui's time of it.
    pending: Option<(Click, f64)>,
    started: Instant,
}

impl Viewport {
    pub fn new(terrain: &Heightfield) -> Self {
        Self {
            camera: OrbitCamera::overview(terrain),
            rect: None,
            fit_camera: true,
            fly_to: None,
            pending: None,
            started: Instant::now(),
        }
    }

    /// The cell under `pixel` of a `size` view and the road cell nearest to it.
    pub fn pick_road(
        &self,
        pixel: (f32, f32),
        size: (f32, f32),
        terrain: &Heightfield,
        map: &RoadMap,
    ) -> Result<(Cell, Cell), &'static str> {
        let (origin, dir) = self.camera.ray(pixel, size);
        let cell = pick_cell(terrain, origin, dir).ok_or("that click is off the terrain")?;
        let (road, _) = map
            .nearest_traversable(cell, None)
            .ok_or("the map has no road")?;
        Ok((cell, road))
    }

    /// Draws the view and takes the pointer and keys; returns a click to act on.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        frame: &mut eframe::Frame,
        scene: &Scene<'_>,
    ) -> Option<Click> {
        let size = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        let pixels_per_point = ui.ctx().pixels_per_point();
        let size_px = (
            (rect.width() * pixels_per_point).round().max(1.0) as u32,
            (rect.height() * pixels_per_point).round().max(1.0) as u32,
        );
        self.rect = Some([rect.min.x, rect.min.y, rect.width(), rect.height()]);
        let aspect = rect.width() / rect.height().max(1.0);
        if self.fit_camera {
            self.camera = OrbitCamera::overview_for_aspect(scene.terrain, aspect);
            self.fit_camera = false;
        }
        self.camera_input(ui, &response, rect, aspect, scene.terrain);
        let click = self.pick_input(ui, &response, rect, scene.terrain);

        if let Some(rs) = frame.wgpu_render_state() {
            let state = Frame {
                world: scene.world,
                scene_id: scene.scene_id,
                camera: self.camera,
                size_px,
                palette: scene.palette,
                layers: scene.layers,
                clock_s: self.started.elapsed().as_secs_f32(),
                pins: scene.pins,
            };
            let mut renderer = rs.renderer.write();
            if let Some(res) = renderer.callback_resources.get_mut::<SceneResources>() {
                res.render(&rs.device, &rs.queue, &state);
            }
            drop(renderer);
            ui.painter().add(scene_callback(rect));
        }
        super::overlay::draw_labels(
            &ui.painter_at(rect),
            rect,
            &self.camera,
            scene.terrain,
            &scene.world.scenario().places,
        );
        super::overlay::draw(
            &ui.painter_at(rect),
            rect,
            &self.camera,
            scene.terrain,
            scene.palette,
        );
        // The wind, in words, over the view's corner.
        let wind = scene.world.wind();
        ui.painter().text(
            rect.left_top() + egui::vec2(10.0, 10.0),
            egui::Align2::LEFT_TOP,
            format!(
                "wind {:.1} m/s from {:.0}°   drag: orbit · right-drag: pan · wheel: zoom · T top · R reset · click: start · shift/right-click: goal · ctrl-click: add/remove an exit",
                wind.speed_mps, wind.from_deg
            ),
            egui::FontId::proportional(13.0),
            egui::Color32::from_gray(220),
        );
        click
    }

    /// Orbit, pan, zoom, the T and R keys, and the glide of a fly-to.
    fn camera_input(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        rect: egui::Rect,
        aspect: f32,
        terrain: &Heightfield,
    ) {
        if response.dragged_by(egui::PointerButton::Primary) && !ui.input(|i| i.modifiers.shift) {
            let d = response.drag_delta();
            self.camera.orbit(d.x, d.y);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let d = response.drag_delta();
            self.camera.pan(d.x, d.y, rect.height());
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll / 50.0);
            }
        }
        if response.has_focus() || response.hovered() {
            if ui.input(|i| i.key_pressed(egui::Key::T)) {
                self.camera = OrbitCamera::top_down(terrain);
            }
            if ui.input(|i| i.key_pressed(egui::Key::R)) {
                self.camera = OrbitCamera::overview_for_aspect(terrain, aspect);
            }
        }
        if let Some(target) = self.fly_to {
            // Glide a fifth of the way each frame, and come closer.
            self.camera.target += (target - self.camera.target) * 0.2;
            self.camera.distance_m +=
                (self.camera.distance_m * 0.35 - self.camera.distance_m) * 0.05;
            if (target - self.camera.target).length() < 1.0 {
                self.fly_to = None;
            }
            ui.ctx().request_repaint();
        }
    }

    /// A double click flies there; a single click is handed back once the double-click delay
    /// has passed; a right click at once, as a goal.
    fn pick_input(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        rect: egui::Rect,
        terrain: &Heightfield,
    ) -> Option<Click> {
        let view = (rect.width(), rect.height());
        let local = |p: egui::Pos2| (p.x - rect.min.x, p.y - rect.min.y);
        let mut now = None;
        if response.double_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            self.pending = None;
            let (o, d) = self.camera.ray(local(p), view);
            if let Some(cell) = pick_cell(terrain, o, d) {
                self.fly_to = Some(world_from_cell(terrain, cell));
            }
        } else if response.clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            let (goal, exit, at_s) = ui.input(|i| (i.modifiers.shift, i.modifiers.command, i.time));
            let click = Click {
                pixel: local(p),
                view,
                goal,
                exit,
            };
            self.pending = Some((click, at_s));
        } else if response.secondary_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            now = Some(Click {
                pixel: local(p),
                view,
                goal: true,
                exit: false,
            });
        }
        if let Some((click, at_s)) = self.pending {
            let now_s = ui.input(|i| i.time);
            let delay_s = ui.ctx().options(|o| o.input_options.max_double_click_delay);
            if now_s - at_s > delay_s {
                self.pending = None;
                return Some(click);
            }
            ui.ctx().request_repaint();
        }
        now
    }
}
