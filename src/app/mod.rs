//! The interactive app (the only module that imports `eframe`): the 3D scene through an
//! egui_wgpu paint callback, a side panel of controls and metrics, picking on the terrain.
//!
//! The scene is drawn by [`crate::render::Renderer`] into its own colour and depth target
//! during `ui` (so it has a depth buffer of its own), and the paint callback copies that image
//! into egui's pass. The simulation steps on the UI thread, at most one step a frame: the
//! worst step of any shipped scenario takes under 8 ms (`cargo bench --bench step`), inside a
//! 60 Hz frame; the panel shows the last step's time. Recording a whole run (to an .rrd file or a
//! spawned viewer) replays it from the start, which takes seconds, so it runs on its own thread
//! with a progress bar.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use eframe::egui;
use eframe::egui_wgpu;

use crate::grid::Cell;
use crate::render::camera::{OrbitCamera, cell_point, pick_cell};
use crate::render::offscreen::{COLOR_FORMAT, Target};
use crate::render::{self, Frame, Layers, Palette, Renderer};
use crate::scenario::{FireModelKind, Scenario};
use crate::sim::{Outcome, World};

/// How the app starts.
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Scenario file; `None`: the embedded default scene.
    pub scenario: Option<PathBuf>,
    /// Close after this many frames (for smoke tests and screenshots).
    pub frames: Option<u64>,
    /// Save the window's content here just before closing (with `frames`).
    pub screenshot: Option<PathBuf>,
    /// Start playing at once.
    pub play: bool,
    /// Folder that "Record .rrd", "Export route" and "Save view" write into; default: the
    /// current folder.
    pub out_dir: Option<PathBuf>,
    /// The Rerun viewer that "Spawn Rerun" starts; default: `rerun` on the PATH.
    pub rerun_viewer: Option<PathBuf>,
}

/// Errors that keep the app from opening.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    #[error(
        "could not open the app's window: {0}. Without a display or a GPU, run `emberpath simulate` (headless) or `emberpath render --out view.png` instead"
    )]
    Window(String),
    #[error("{0}")]
    Scenario(String),
    #[error("--out-dir {}: not a folder (the app saves recordings and exports there)", .0.display())]
    OutDir(PathBuf),
}

/// Opens the app window and runs until it is closed.
pub fn run(options: AppOptions) -> Result<(), AppError> {
    // Load first: a bad scenario is reported as such, not as a window failure.
    let scenario = load_scenario(options.scenario.as_deref()).map_err(AppError::Scenario)?;
    if let Some(dir) = &options.out_dir
        && !dir.is_dir()
    {
        return Err(AppError::OutDir(dir.clone()));
    }
    let native = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("emberpath: wildfire escape routes")
            .with_inner_size([1400.0, 860.0]),
        ..Default::default()
    };
    let result = eframe::run_native(
        "emberpath",
        native,
        Box::new(move |cc| match EmberApp::new(cc, scenario, options) {
            Ok(app) => Ok(Box::new(app)),
            Err(e) => Err(e.into()),
        }),
    );
    result.map_err(|e| AppError::Window(e.to_string()))
}

fn load_scenario(path: Option<&Path>) -> Result<Scenario, String> {
    match path {
        Some(p) => Scenario::load(p).map_err(|e| e.to_string()),
        None => Scenario::default_scene().map_err(|e| e.to_string()),
    }
}

/// The renderer and its target, kept in egui_wgpu's callback resources.
struct SceneResources {
    renderer: Renderer,
    target: Option<Target>,
    blit_pipeline: wgpu::RenderPipeline,
    blit_layout: wgpu::BindGroupLayout,
    blit_sampler: wgpu::Sampler,
    blit_group: Option<wgpu::BindGroup>,
}

impl SceneResources {
    fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let blit_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &render::sampled_texture_entries(0),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&blit_layout)],
            immediate_size: 0,
        });
        let blit_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("blit_vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("blit_fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let blit_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            renderer: Renderer::new(device, COLOR_FORMAT),
            target: None,
            blit_pipeline,
            blit_layout,
            blit_sampler,
            blit_group: None,
        }
    }

    /// Draws the frame into the offscreen target (resized to the view) and submits it.
    fn render(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &Frame<'_>) {
        let (w, h) = frame.size_px;
        let resized = self
            .target
            .as_ref()
            .is_none_or(|t| t.width != w || t.height != h);
        if resized {
            let Ok(target) = Target::new(device, w, h, COLOR_FORMAT) else {
                return;
            };
            self.blit_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("blit"),
                layout: &self.blit_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&target.color_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&self.blit_sampler),
                    },
                ],
            }));
            self.target = Some(target);
        }
        let Some(target) = &self.target else {
            return;
        };
        self.renderer.prepare(device, queue, frame);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("scene"),
        });
        target.record(&mut encoder, &self.renderer);
        queue.submit([encoder.finish()]);
    }
}

/// The paint callback: copies the rendered scene into egui's pass.
struct Blit;

impl egui_wgpu::CallbackTrait for Blit {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = callback_resources.get::<SceneResources>() else {
            return;
        };
        let Some(group) = &res.blit_group else {
            return;
        };
        render_pass.set_pipeline(&res.blit_pipeline);
        render_pass.set_bind_group(0, group, &[]);
        render_pass.draw(0..3, 0..1);
    }
}

const PLANNERS: [&str; 3] = ["optimal", "paper", "time-aware"];

/// A replay of the whole run into Rerun, on its own thread so the UI keeps drawing.
struct Job {
    what: &'static str,
    /// Simulated seconds replayed so far (f64 bits), for the progress bar.
    done_s: Arc<AtomicU64>,
    duration_s: f64,
    result: mpsc::Receiver<String>,
}

/// A click on the 3D view, in points from the view's top left, of a view of `view` points.
#[derive(Clone, Copy, Debug)]
struct PendingClick {
    pixel: (f32, f32),
    view: (f32, f32),
    goal: bool,
    at_s: f64,
}

/// One point of the metrics plot.
#[derive(Clone, Copy, Debug)]
struct Sample {
    time_s: f64,
    route_cost: f64,
    travel_time_s: f64,
}

/// A screenshot on its way: where it goes, the part of the window to keep (points: left, top,
/// width, height; `None`: all of it), and whether the app closes after it (`--frames`).
struct Shot {
    image: mpsc::Receiver<Arc<egui::ColorImage>>,
    path: PathBuf,
    crop: Option<[f32; 4]>,
    close: bool,
}

/// The app's state: the world, the camera and the controls.
pub struct EmberApp {
    scenario: Scenario,
    scenario_path: Option<PathBuf>,
    path_field: String,
    world: World,
    scene_id: u64,
    camera: OrbitCamera,
    playing: bool,
    steps_per_s: f32,
    last_step: Instant,
    started: Instant,
    palette: Palette,
    layers: Layers,
    wind_speed_mps: f64,
    wind_from_deg: f64,
    planner: String,
    fire_model: FireModelKind,
    safety_margin_s: f64,
    smoke_threshold: f32,
    /// Where the last clicks landed and where they snapped.
    pins: Vec<(Cell, [u8; 3])>,
    /// Route cost and travel time over steps, for the plot.
    history: Vec<Sample>,
    /// The panel's wind differs from the scenario's: keep it across resets.
    wind_what_if: bool,
    last_step_ms: Option<f64>,
    out_dir_field: String,
    job: Option<Job>,
    status: String,
    frames: u64,
    options: AppOptions,
    shot: Option<Shot>,
    has_gpu: bool,
    fly_to: Option<glam::Vec3>,
    /// A click on the view that becomes a start or goal unless a second click follows.
    pending_click: Option<PendingClick>,
    /// Where the 3D view was last laid out, in points: left, top, width, height.
    view_rect: Option<[f32; 4]>,
    /// Frame the overview to the view's shape once it is laid out (at start, after a load).
    fit_camera: bool,
}

impl EmberApp {
    /// The app over `scenario`; needs eframe's wgpu render state.
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        scenario: Scenario,
        options: AppOptions,
    ) -> Result<Self, AppError> {
        let render_state = cc.wgpu_render_state.as_ref().ok_or_else(|| {
            AppError::Window("eframe started without its wgpu renderer (no GPU adapter?)".into())
        })?;
        let resources = SceneResources::new(&render_state.device, render_state.target_format);
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(resources);
        Self::with_scenario(scenario, options, true)
    }

    /// The app's state without a GPU (for tests of the controls and picking).
    pub fn with_scenario(
        scenario: Scenario,
        options: AppOptions,
        has_gpu: bool,
    ) -> Result<Self, AppError> {
        let world = World::new(scenario.clone()).map_err(|e| AppError::Scenario(e.to_string()))?;
        let wind = scenario.wind_at(0.0);
        let camera = OrbitCamera::overview(&scenario.terrain);
        Ok(Self {
            path_field: options
                .scenario
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            scenario_path: options.scenario.clone(),
            planner: scenario.file.planner.kind.clone(),
            fire_model: scenario.file.fire.model,
            safety_margin_s: scenario.file.planner.safety_margin_s,
            smoke_threshold: scenario.file.smoke.threshold,
            scenario,
            world,
            scene_id: 1,
            camera,
            playing: options.play,
            steps_per_s: 10.0,
            last_step: Instant::now(),
            started: Instant::now(),
            palette: Palette::Paper,
            layers: Layers::default(),
            wind_speed_mps: wind.wind_speed_mps,
            wind_from_deg: wind.wind_from_deg,
            pins: Vec::new(),
            history: Vec::new(),
            wind_what_if: false,
            last_step_ms: None,
            out_dir_field: options
                .out_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            job: None,
            status: String::new(),
            frames: 0,
            options,
            shot: None,
            has_gpu,
            fly_to: None,
            pending_click: None,
            view_rect: None,
            fit_camera: true,
        })
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    /// The last message the app showed (what a click did, a load that failed).
    pub fn status(&self) -> &str {
        &self.status
    }

    /// Where the 3D view was last laid out, in points: left, top, width, height.
    pub fn view_rect(&self) -> Option<[f32; 4]> {
        self.view_rect
    }

    /// The layers the view draws.
    pub fn layers(&self) -> Layers {
        self.layers
    }

    /// Whether a recording replay is still running on its thread.
    pub fn is_busy(&self) -> bool {
        self.job.is_some()
    }

    /// The folder the panel's exports write into.
    fn out_dir(&self) -> PathBuf {
        let field = self.out_dir_field.trim();
        if field.is_empty() {
            PathBuf::from(".")
        } else {
            PathBuf::from(field)
        }
    }

    /// Rebuilds the world from the scenario with the panel's settings (start over at t = 0).
    fn reset(&mut self) {
        let mut scenario = self.scenario.clone();
        scenario.file.planner.kind = self.planner.clone();
        scenario.file.fire.model = self.fire_model;
        scenario.file.planner.safety_margin_s = self.safety_margin_s;
        scenario.file.smoke.threshold = self.smoke_threshold;
        match World::new(scenario) {
            Ok(world) => {
                self.world = world;
                if self.wind_what_if {
                    self.world.set_wind(self.wind_speed_mps, self.wind_from_deg);
                }
                self.history.clear();
                self.last_step_ms = None;
                self.status = "reset".into();
            }
            Err(e) => self.status = format!("cannot start: {e}"),
        }
    }

    fn load(&mut self, path: PathBuf) {
        match Scenario::load(&path) {
            Ok(s) => {
                self.camera = OrbitCamera::overview(&s.terrain);
                self.fit_camera = true;
                let wind = s.wind_at(0.0);
                (self.wind_speed_mps, self.wind_from_deg) =
                    (wind.wind_speed_mps, wind.wind_from_deg);
                self.planner = s.file.planner.kind.clone();
                self.fire_model = s.file.fire.model;
                self.safety_margin_s = s.file.planner.safety_margin_s;
                self.smoke_threshold = s.file.smoke.threshold;
                self.wind_what_if = false;
                self.scenario = s;
                self.scenario_path = Some(path.clone());
                self.path_field = path.display().to_string();
                self.scene_id += 1;
                self.pins.clear();
                self.reset();
                self.status = format!("loaded {}", path.display());
            }
            Err(e) => self.status = format!("{e}"),
        }
    }

    /// A click on the view at `pixel` of a `size` view: sets the start (or the goal).
    pub fn click(&mut self, pixel: (f32, f32), size: (f32, f32), goal: bool) {
        let (origin, dir) = self.camera.ray(pixel, size);
        let Some(cell) = pick_cell(&self.scenario.terrain, origin, dir) else {
            self.status = "that click is off the terrain".into();
            return;
        };
        let Some((road, _)) = self.scenario.map.nearest_traversable(cell, None) else {
            self.status = "the map has no road".into();
            return;
        };
        self.pins = vec![(cell, [200, 200, 200])];
        if goal {
            self.scenario.goal = road;
            self.world.set_goal(road);
            self.status = format!("goal {cell} snapped to road {road}");
        } else {
            self.scenario.start = road;
            self.reset();
            self.status = format!("start {cell} snapped to road {road}; run reset to t = 0");
        }
    }

    fn step_world(&mut self) {
        let t = Instant::now();
        self.world.step();
        self.last_step_ms = Some(t.elapsed().as_secs_f64() * 1e3);
        if let Some(r) = self.world.route() {
            self.history.push(Sample {
                time_s: self.world.time_s(),
                route_cost: r.cost,
                travel_time_s: self.travel_time_ahead_s(),
            });
        }
    }

    /// Time the evacuee needs for the rest of its route, at the scenario's speeds.
    fn travel_time_ahead_s(&self) -> f64 {
        let evacuee = &self.world.scenario().file.evacuee;
        crate::plan::time_aware::travel_time_along(
            &self.world.scenario().map,
            self.world.route_ahead(),
            crate::plan::time_aware::Speeds {
                good_mps: evacuee.speed_good_mps,
                bad_mps: evacuee.speed_bad_mps,
            },
        )
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("emberpath");
        ui.label(self.scenario.name.clone());
        ui.separator();

        ui.collapsing("Scenario", |ui| {
            let files = scenario_files();
            for f in files {
                let name = f
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if ui.button(name).clicked() {
                    self.load(f);
                }
            }
            ui.horizontal(|ui| {
                ui.add(egui::TextEdit::singleline(&mut self.path_field).hint_text("scenario.toml"));
                if ui.button("Load").clicked() && !self.path_field.trim().is_empty() {
                    self.load(PathBuf::from(self.path_field.trim()));
                }
            });
        });

        ui.horizontal(|ui| {
            if ui
                .button(if self.playing { "Pause" } else { "Play" })
                .clicked()
            {
                self.playing = !self.playing;
            }
            if ui.button("Step").clicked() {
                self.step_world();
            }
            if ui.button("Reset").clicked() {
                self.reset();
            }
        });
        ui.add(egui::Slider::new(&mut self.steps_per_s, 1.0..=60.0).text("steps / s"));
        ui.separator();

        ui.label("What-if wind (m/s; FROM, degrees clockwise from north)");
        if !self.wind_what_if {
            // Until the user moves them, the sliders follow the scenario's schedule.
            let now = self.world.scenario().wind_at(self.world.time_s());
            (self.wind_speed_mps, self.wind_from_deg) = (now.wind_speed_mps, now.wind_from_deg);
        }
        let mut wind_changed = false;
        wind_changed |= ui
            .add(egui::Slider::new(&mut self.wind_speed_mps, 0.0..=20.0).text("speed m/s"))
            .changed();
        wind_changed |= ui
            .add(egui::Slider::new(&mut self.wind_from_deg, 0.0..=360.0).text("from °"))
            .changed();
        if wind_changed {
            self.wind_what_if = true;
            self.world.set_wind(self.wind_speed_mps, self.wind_from_deg);
        }
        ui.separator();

        let mut rebuild = false;
        egui::ComboBox::from_label("fire model")
            .selected_text(match self.fire_model {
                FireModelKind::Paper => "paper",
                FireModelKind::Rothermel => "rothermel",
            })
            .show_ui(ui, |ui| {
                rebuild |= ui
                    .selectable_value(&mut self.fire_model, FireModelKind::Paper, "paper")
                    .changed();
                rebuild |= ui
                    .selectable_value(&mut self.fire_model, FireModelKind::Rothermel, "rothermel")
                    .changed();
            });
        egui::ComboBox::from_label("planner")
            .selected_text(self.planner.clone())
            .show_ui(ui, |ui| {
                for p in PLANNERS {
                    rebuild |= ui
                        .selectable_value(&mut self.planner, p.to_string(), p)
                        .changed();
                }
            });
        rebuild |= ui
            .add(egui::Slider::new(&mut self.safety_margin_s, 0.0..=1800.0).text("safety margin s"))
            .changed();
        rebuild |= ui
            .add(egui::Slider::new(&mut self.smoke_threshold, 0.1..=20.0).text("smoke threshold"))
            .changed();
        if rebuild {
            self.reset();
        }
        ui.separator();

        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.palette, Palette::Paper, "paper colours");
            ui.selectable_value(&mut self.palette, Palette::Natural, "natural");
        });
        ui.checkbox(&mut self.layers.fire, "fire");
        ui.checkbox(&mut self.layers.smoke, "smoke");
        ui.checkbox(&mut self.layers.route, "route");
        ui.checkbox(&mut self.layers.markers, "markers");
        ui.checkbox(&mut self.layers.wind, "wind arrow");
        ui.checkbox(&mut self.layers.shading, "hill shading");
        ui.separator();

        self.metrics_ui(ui);
        ui.separator();
        self.export_ui(ui);
        ui.separator();
        legend_ui(ui);
        if !self.status.is_empty() {
            ui.separator();
            ui.label(self.status.clone());
        }
    }

    fn metrics_ui(&self, ui: &mut egui::Ui) {
        let w = &self.world;
        let outcome = match w.outcome() {
            Outcome::Running => "running",
            Outcome::Escaped => "escaped",
            Outcome::Trapped => "trapped",
            Outcome::Overtaken => "overtaken",
        };
        let summary = w.summary();
        egui::Grid::new("metrics").num_columns(2).show(ui, |ui| {
            ui.label("time");
            ui.label(format!("{:.0} s (step {})", w.time_s(), w.steps()));
            ui.end_row();
            ui.label("outcome");
            ui.label(outcome);
            ui.end_row();
            if let Some(r) = w.route() {
                ui.label("route cost");
                ui.label(format!("{:.1}", r.cost));
                ui.end_row();
                ui.label("route length");
                ui.label(format!("{:.0} m", r.length_m));
                ui.end_row();
                ui.label("travel time");
                ui.label(format!(
                    "{:.0} s ahead",
                    self.travel_time_ahead_s().max(0.0)
                ));
                ui.end_row();
            }
            ui.label("travelled");
            ui.label(format!(
                "{:.0} m in {:.0} s",
                summary.route_length_m.abs(),
                summary.travel_time_s.abs()
            ));
            ui.end_row();
            ui.label("safety margin");
            ui.label(
                summary
                    .min_margin_s
                    .map_or("fire reached no cell passed".into(), |m| {
                        format!("{m:.0} s")
                    }),
            );
            ui.end_row();
            ui.label("burned");
            ui.label(format!("{} cells", summary.burned_cells));
            ui.end_row();
            ui.label("re-plans");
            ui.label(format!("{}", summary.replans));
            ui.end_row();
            if let Some(ms) = self.last_step_ms {
                ui.label("last step");
                ui.label(format!("{ms:.1} ms"));
                ui.end_row();
            }
        });
        plot_ui(ui, &self.history);
    }

    fn export_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("save to");
            ui.add(
                egui::TextEdit::singleline(&mut self.out_dir_field)
                    .hint_text("current folder")
                    .desired_width(160.0),
            );
        });
        self.poll_job();
        let idle = self.job.is_none();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(idle, egui::Button::new("Record .rrd"))
                .clicked()
            {
                let path = self.out_dir().join("emberpath.rrd");
                self.start_job("recording", crate::record::Sink::File(path));
            }
            if ui
                .add_enabled(idle, egui::Button::new("Spawn Rerun"))
                .clicked()
            {
                let viewer = self.options.rerun_viewer.clone();
                self.start_job("streaming", crate::record::Sink::Spawn { viewer });
            }
        });
        if let Some(job) = &self.job {
            let done_s = f64::from_bits(job.done_s.load(Ordering::Relaxed));
            let fraction = (done_s / job.duration_s.max(1e-9)).clamp(0.0, 1.0) as f32;
            ui.add(egui::ProgressBar::new(fraction).text(format!(
                "{} {done_s:.0} / {:.0} s",
                job.what, job.duration_s
            )));
            ui.ctx().request_repaint();
        }
        ui.horizontal(|ui| {
            let georef = self.scenario.georef.is_some();
            if ui
                .add_enabled(georef, egui::Button::new("Export route (GeoJSON)"))
                .on_disabled_hover_text("needs a georeferenced map (OSM scenarios)")
                .clicked()
            {
                self.status = export_route(&self.world, &self.out_dir().join("route.geojson"));
            }
            if ui.button("Save view (PNG)").clicked() {
                let path = self.out_dir().join("emberpath-view.png");
                self.ask_screenshot(ui.ctx(), path, self.view_rect, false);
            }
        });
    }

    /// Replays the run from the start into `sink` on a thread of its own.
    fn start_job(&mut self, what: &'static str, sink: crate::record::Sink) {
        let scenario = self.world.scenario().clone();
        let duration_s = scenario.file.run.duration_s;
        let done_s = Arc::new(AtomicU64::new(0f64.to_bits()));
        let (tx, rx) = mpsc::channel();
        let progress = Arc::clone(&done_s);
        // No waking needed: the progress bar asks for a frame after frame while the job runs.
        let spawned = std::thread::Builder::new()
            .name(format!("emberpath {what}"))
            .spawn(move || {
                let _ = tx.send(replay_into(scenario, &sink, &progress));
            });
        match spawned {
            Ok(_) => {
                self.status = format!("{what} the run…");
                self.job = Some(Job {
                    what,
                    done_s,
                    duration_s,
                    result: rx,
                });
            }
            Err(e) => self.status = format!("could not start {what}: {e}"),
        }
    }

    /// Takes a finished job's message.
    fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        match job.result.try_recv() {
            Ok(message) => {
                self.status = message;
                self.job = None;
            }
            Err(mpsc::TryRecvError::Empty) => {}
            Err(mpsc::TryRecvError::Disconnected) => {
                self.status = format!("{} stopped without a result", job.what);
                self.job = None;
            }
        }
    }

    fn scene_ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let size = ui.available_size();
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        let size_px = (
            (rect.width() * ui.ctx().pixels_per_point())
                .round()
                .max(1.0) as u32,
            (rect.height() * ui.ctx().pixels_per_point())
                .round()
                .max(1.0) as u32,
        );
        let view = (rect.width(), rect.height());
        self.view_rect = Some([rect.min.x, rect.min.y, rect.width(), rect.height()]);
        let aspect = rect.width() / rect.height().max(1.0);
        if self.fit_camera {
            self.camera = OrbitCamera::overview_for_aspect(&self.scenario.terrain, aspect);
            self.fit_camera = false;
        }

        // Camera.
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
                self.camera = OrbitCamera::top_down(&self.scenario.terrain);
            }
            if ui.input(|i| i.key_pressed(egui::Key::R)) {
                self.camera = OrbitCamera::overview_for_aspect(&self.scenario.terrain, aspect);
            }
        }
        let local = |p: egui::Pos2| (p.x - rect.min.x, p.y - rect.min.y);
        if response.double_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            self.pending_click = None;
            let (o, d) = self.camera.ray(local(p), view);
            if let Some(cell) = pick_cell(&self.scenario.terrain, o, d) {
                self.fly_to = Some(cell_point(&self.scenario.terrain, cell));
            }
        } else if response.clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            // Wait out the double-click delay: the first click of a double-click (fly there)
            // must not move the start.
            let (goal, at_s) = ui.input(|i| (i.modifiers.shift, i.time));
            self.pending_click = Some(PendingClick {
                pixel: local(p),
                view,
                goal,
                at_s,
            });
        } else if response.secondary_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            self.click(local(p), view, true);
        }
        if let Some(c) = self.pending_click {
            let now_s = ui.input(|i| i.time);
            let delay_s = ui.ctx().options(|o| o.input_options.max_double_click_delay);
            if now_s - c.at_s > delay_s {
                self.pending_click = None;
                self.click(c.pixel, c.view, c.goal);
            } else {
                ui.ctx().request_repaint();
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

        if let Some(rs) = frame.wgpu_render_state() {
            let clock_s = self.started.elapsed().as_secs_f32();
            let state = Frame {
                world: &self.world,
                scene_id: self.scene_id,
                camera: self.camera,
                size_px,
                palette: self.palette,
                layers: self.layers,
                clock_s,
                pins: &self.pins,
            };
            let mut renderer = rs.renderer.write();
            if let Some(res) = renderer.callback_resources.get_mut::<SceneResources>() {
                res.render(&rs.device, &rs.queue, &state);
            }
            drop(renderer);
            ui.painter()
                .add(egui_wgpu::Callback::new_paint_callback(rect, Blit));
        }
        // The wind, in words, over the view's corner.
        let wind = self.world.scenario().wind_at(self.world.time_s());
        ui.painter().text(
            rect.left_top() + egui::vec2(10.0, 10.0),
            egui::Align2::LEFT_TOP,
            format!(
                "wind {:.1} m/s from {:.0}°   drag: orbit · right-drag: pan · wheel: zoom · T top · R reset · click: start · shift/right-click: goal",
                wind.wind_speed_mps, wind.wind_from_deg
            ),
            egui::FontId::proportional(13.0),
            egui::Color32::from_gray(220),
        );
    }
}

impl eframe::App for EmberApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frames += 1;
        if self.playing && !self.world.is_finished() {
            let due = 1.0 / self.steps_per_s.max(0.1);
            if self.last_step.elapsed().as_secs_f32() >= due {
                self.last_step = Instant::now();
                self.step_world();
            }
            ui.ctx().request_repaint();
        }
        // Flicker keeps the fire alive on screen.
        if self.world.steps() > 0 {
            ui.ctx().request_repaint();
        }
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            if self.has_gpu {
                self.scene_ui(ui, frame);
            }
        });
        self.screenshot_and_close(ui);
    }
}

impl EmberApp {
    /// Asks the integration for the window's pixels; they are saved to `path` (cropped to
    /// `crop`, in points) when they arrive.
    fn ask_screenshot(
        &mut self,
        ctx: &egui::Context,
        path: PathBuf,
        crop: Option<[f32; 4]>,
        close: bool,
    ) {
        let (tx, rx) = mpsc::channel();
        let waker = ctx.clone();
        ctx.request_screenshot(move |image| {
            let _ = tx.send(image);
            waker.request_repaint();
        });
        self.shot = Some(Shot {
            image: rx,
            path,
            crop,
            close,
        });
    }

    /// Saves a screenshot that arrived; `--frames N [--screenshot FILE]`: after N frames,
    /// capture the window, save it, close.
    fn screenshot_and_close(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let arrived = self
            .shot
            .as_ref()
            .and_then(|shot| shot.image.try_recv().ok());
        if let Some(image) = arrived
            && let Some(shot) = self.shot.take()
        {
            let result = save_png(&image, shot.crop, ctx.pixels_per_point(), &shot.path);
            self.status = match result {
                Ok(()) => format!("saved {}", shot.path.display()),
                Err(e) => format!("could not save {}: {e}", shot.path.display()),
            };
            if shot.close {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            return;
        }
        if let Some(n) = self.options.frames {
            if self.frames >= n && self.shot.is_none() {
                match self.options.screenshot.clone() {
                    Some(path) => self.ask_screenshot(&ctx, path, None, true),
                    None => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                }
            }
            ctx.request_repaint();
        }
    }
}

/// Writes a screenshot (or its `crop`, in points) as a PNG, whole or not at all.
fn save_png(
    image: &egui::ColorImage,
    crop: Option<[f32; 4]>,
    pixels_per_point: f32,
    path: &Path,
) -> Result<(), String> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let mut img = image::RgbaImage::from_raw(w as u32, h as u32, rgba)
        .ok_or_else(|| "bad screenshot size".to_string())?;
    if let Some([left, top, width, height]) = crop {
        let px = |v: f32| (v * pixels_per_point).round().max(0.0) as u32;
        let (x, y) = (px(left).min(w as u32), px(top).min(h as u32));
        let (cw, ch) = (
            px(width).min(w as u32 - x).max(1),
            px(height).min(h as u32 - y).max(1),
        );
        img = image::imageops::crop_imm(&img, x, y, cw, ch).to_image();
    }
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    crate::io::write_atomically(path, &png).map_err(|e| e.to_string())
}

/// The scenarios to pick from: `assets/scenarios/` under the current folder, else the one
/// this binary was built from (for `cargo run` from elsewhere).
fn scenario_files() -> Vec<PathBuf> {
    let local = Path::new("assets/scenarios");
    let dir = if local.is_dir() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios")
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

fn legend_ui(ui: &mut egui::Ui) {
    let swatch = |ui: &mut egui::Ui, rgb: [u8; 3], text: &str| {
        ui.horizontal(|ui| {
            let (r, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(r, 2.0, egui::Color32::from_rgb(rgb[0], rgb[1], rgb[2]));
            ui.label(text);
        });
    };
    ui.label("Legend");
    swatch(ui, render::PAPER_GOOD_RGB, "good road");
    swatch(ui, render::PAPER_BAD_RGB, "bad road");
    swatch(ui, render::BURNING_RGB, "burning");
    swatch(ui, render::BURNED_RGB, "burned");
    swatch(ui, render::SMOKE_RGB, "smoke");
    swatch(ui, render::ROUTE_RGB, "route");
    swatch(ui, render::TRAVELLED_RGB, "travelled");
    swatch(ui, render::START_RGB, "start");
    swatch(ui, render::GOAL_RGB, "goal");
    swatch(ui, render::EVACUEE_RGB, "evacuee");
    swatch(ui, render::WIND_RGB, "wind (blows towards)");
}

/// Route cost and travel time ahead over simulated time, one small plot each (their scales
/// differ by orders of magnitude), sharing the time axis.
fn plot_ui(ui: &mut egui::Ui, history: &[Sample]) {
    use egui_plot::{Line, Plot, PlotPoints};
    let series = |f: fn(&Sample) -> f64| -> PlotPoints<'static> {
        history
            .iter()
            .map(|s| [s.time_s, f(s)])
            .collect::<Vec<_>>()
            .into()
    };
    let link = ui.scope_id().with("metrics time axis");
    let cost = series(|s| s.route_cost);
    let minutes = series(|s| s.travel_time_s / 60.0);
    for (name, points, color) in [
        ("route cost", cost, egui::Color32::from_rgb(230, 40, 40)),
        (
            "travel time ahead, min",
            minutes,
            egui::Color32::from_rgb(80, 160, 255),
        ),
    ] {
        ui.label(name);
        Plot::new(name)
            .height(80.0)
            .include_y(0.0)
            .allow_scroll(false)
            .link_axis(link, [true, false])
            .show(ui, |plot| plot.line(Line::new(name, points).color(color)));
    }
    ui.small("simulated time, s");
}

/// Replays `scenario` from the start into `sink`; the message for the status line.
fn replay_into(scenario: Scenario, sink: &crate::record::Sink, done_s: &AtomicU64) -> String {
    let mut replay = match World::new(scenario) {
        Ok(w) => w,
        Err(e) => return format!("cannot replay the run: {e}"),
    };
    let mut recorder = match crate::record::Recorder::open(sink, &replay) {
        Ok(r) => r,
        Err(e) => return e.to_string(),
    };
    while !replay.is_finished() {
        replay.step();
        done_s.store(replay.time_s().to_bits(), Ordering::Relaxed);
        if let Err(e) = recorder.log_step(&replay) {
            return e.to_string();
        }
    }
    let steps = replay.steps();
    match (recorder.finish(), sink) {
        (Ok(()), crate::record::Sink::File(path)) => {
            format!("recorded {steps} steps to {}", path.display())
        }
        (Ok(()), _) => format!("streamed {steps} steps to the Rerun viewer"),
        (Err(e), _) => e.to_string(),
    }
}

fn export_route(world: &World, path: &Path) -> String {
    let Some(georef) = &world.scenario().georef else {
        return "the map is not georeferenced".into();
    };
    let cells: Vec<Cell> = world.route_ahead().to_vec();
    let feature = crate::geo::geojson::route_feature(
        georef,
        &cells,
        serde_json::json!({
            "planner": world.scenario().file.planner.kind,
            "cost": world.route().map(|r| r.cost),
            "length_m": world.route().map(|r| r.length_m),
        }),
    );
    let text = crate::geo::geojson::feature_collection(vec![feature]).to_string();
    match crate::io::write_atomically(path, text.as_bytes()) {
        Ok(()) => format!("wrote {}", path.display()),
        Err(e) => format!("could not write {}: {e}", path.display()),
    }
}
