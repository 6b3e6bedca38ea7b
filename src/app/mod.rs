//! The interactive app (the only module that imports `eframe`): the 3D scene through an
//! egui_wgpu paint callback ([`crate::render::blit`]), a side panel of controls and metrics
//! (`panel`), picking and the camera on the view (`viewport`), recordings on a thread (`jobs`)
//! and exports (`export`). Each of those keeps its own state and reports what the user asked
//! for; [`EmberApp`] carries it out.
//!
//! The World steps on a worker thread ([`crate::sim::worker`]): the app sends it commands (play,
//! step, a what-if wind, a new goal, start over) and draws the newest snapshot it published, so
//! a slow step (a large map) never holds up a frame. The panel shows the last step's time.

mod export;
mod jobs;
mod overlay;
mod panel;
pub mod settings;
mod timeline_ui;
mod viewport;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use eframe::egui;

use crate::grid::Cell;
use crate::record::Sink;
use crate::render::blit::SceneResources;
use crate::render::camera::OrbitCamera;
use crate::render::{Layers, Palette};
use crate::scenario::Scenario;
use crate::sim::World;
use crate::sim::worker::{Command, StepSample, Worker, WorkerOptions};
use crate::style;
use export::Shots;
use jobs::Jobs;
use panel::{Action, Panel, Shown};
use settings::RunSettings;
use viewport::{Scene, Viewport};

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
    /// Added to every step on the worker (tests: a stand-in for a huge map's slow step).
    pub extra_step_delay: Duration,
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
    #[error("could not start the simulation thread: {0}")]
    Worker(std::io::Error),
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

/// The app's state: what it runs, the newest snapshot of the run, and its parts.
pub struct EmberApp {
    /// The scenario as loaded; each run starts from a copy with the panel's settings.
    scenario: Arc<Scenario>,
    /// Start and goal set by clicks, kept across resets.
    start: Option<Cell>,
    goal: Option<Cell>,
    /// Exits set by ctrl-clicks (the goal first), kept across resets; a new goal replaces them.
    exits: Option<Vec<Cell>>,
    panel: Panel,
    view: Viewport,
    jobs: Jobs,
    shots: Shots,
    worker: Worker,
    /// The newest snapshot of the run the worker steps.
    world: Arc<World>,
    /// Restarts asked for; snapshots of older runs are dropped.
    runs_asked: u64,
    /// The run of the snapshot shown.
    shown_run: u64,
    /// Identifies the terrain the renderer shows; it changes with a load, once the first
    /// snapshot of the loaded scenario arrives (`pending_scene`: that run and the new id).
    scene_id: u64,
    pending_scene: Option<(u64, u64)>,
    /// Where the last clicks landed and where they snapped.
    pins: Vec<(Cell, [u8; 3])>,
    /// Route cost and travel time over steps, for the plot.
    history: Vec<StepSample>,
    last_step_ms: Option<f64>,
    /// The run's timeline as of the newest snapshot (the time slider).
    timeline: crate::sim::worker::TimelineInfo,
    status: String,
    frames: u64,
    options: AppOptions,
    has_gpu: bool,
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
        let scenario = Arc::new(scenario);
        let world =
            World::new(Arc::clone(&scenario)).map_err(|e| AppError::Scenario(e.to_string()))?;
        let worker = Worker::spawn(
            world.clone(),
            WorkerOptions {
                extra_step_delay: options.extra_step_delay,
                ..WorkerOptions::default()
            },
        )
        .map_err(AppError::Worker)?;
        let panel = Panel {
            path_field: options
                .scenario
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            out_dir_field: options
                .out_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            playing: false,
            steps_per_s: 10.0,
            settings: RunSettings::from_file(&scenario.file),
            wind: world.wind(),
            wind_what_if: false,
            palette: Palette::default(),
            layers: Layers::default(),
        };
        let mut app = Self {
            start: None,
            goal: None,
            exits: None,
            panel,
            view: Viewport::new(&scenario.terrain),
            jobs: Jobs::default(),
            shots: Shots::default(),
            scenario,
            world: Arc::new(world),
            worker,
            runs_asked: 0,
            shown_run: 0,
            scene_id: 1,
            pending_scene: None,
            pins: Vec::new(),
            history: Vec::new(),
            last_step_ms: None,
            timeline: crate::sim::worker::TimelineInfo::default(),
            status: String::new(),
            frames: 0,
            has_gpu,
            options,
        };
        if app.options.play {
            app.set_playing(true);
        }
        Ok(app)
    }

    /// The newest snapshot of the run.
    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn camera(&self) -> &OrbitCamera {
        &self.view.camera
    }

    /// The last message the app showed (what a click did, a load that failed).
    pub fn status(&self) -> &str {
        &self.status
    }

    /// Where the 3D view was last laid out, in points: left, top, width, height.
    pub fn view_rect(&self) -> Option<[f32; 4]> {
        self.view.rect
    }

    /// The layers the view draws.
    pub fn layers(&self) -> Layers {
        self.panel.layers
    }

    /// The ground palette the view draws in.
    pub fn palette(&self) -> Palette {
        self.panel.palette
    }

    /// Whether a recording replay is still running on its thread.
    pub fn is_busy(&self) -> bool {
        self.jobs.is_busy()
    }

    /// Whether the simulation worker is still carrying out a command (a step, a restart).
    pub fn is_stepping(&self) -> bool {
        self.worker.is_busy()
    }

    /// Waits until the worker has carried out every command sent so far and takes its newest
    /// snapshot (tests and scripted runs; the UI itself never waits). False on a time-out.
    pub fn sync(&mut self) -> bool {
        let done = self.worker.wait_idle(Duration::from_secs(120));
        if let Some(snap) = self.worker.take_latest_waiting() {
            self.show(snap);
        }
        done
    }

    /// A click on the view at `pixel` of a `size` view: sets the start (or the goal) on the
    /// road nearest to the picked cell.
    pub fn click(&mut self, pixel: (f32, f32), size: (f32, f32), goal: bool) {
        let (cell, road) =
            match self
                .view
                .pick_road(pixel, size, &self.scenario.terrain, &self.scenario.map)
            {
                Ok(found) => found,
                Err(why) => {
                    self.status = why.into();
                    return;
                }
            };
        self.pins = vec![(cell, style::PIN_RGB)];
        if goal {
            self.goal = Some(road);
            self.exits = None;
            self.send(Command::SetGoal(road));
            self.status = format!("goal {cell} snapped to road {road}");
        } else {
            self.start = Some(road);
            self.reset();
            self.status = format!("start {cell} snapped to road {road}; run reset to t = 0");
        }
    }

    /// A ctrl-click on the view: adds an exit on the road nearest to the picked cell, or removes
    /// the exit there (the last exit stays).
    pub fn click_exit(&mut self, pixel: (f32, f32), size: (f32, f32)) {
        let (cell, road) =
            match self
                .view
                .pick_road(pixel, size, &self.scenario.terrain, &self.scenario.map)
            {
                Ok(found) => found,
                Err(why) => {
                    self.status = why.into();
                    return;
                }
            };
        self.pins = vec![(cell, style::PIN_RGB)];
        let mut exits = self
            .exits
            .clone()
            .unwrap_or_else(|| self.world.exits().to_vec());
        // A click within a few cells of an exit removes it.
        match exits.iter().position(|e| e.distance(road) <= 3.0) {
            Some(i) if exits.len() > 1 => {
                let gone = exits.remove(i);
                self.status = format!("exit {gone} removed; {} left", exits.len());
            }
            Some(_) => {
                self.status = "the last exit stays: add another first".into();
                return;
            }
            None => {
                exits.push(road);
                self.status = format!("exit added at {road} ({} in all)", exits.len());
            }
        }
        self.goal = exits.first().copied();
        self.send(Command::SetExits(exits.clone()));
        self.exits = Some(exits);
    }

    /// Sends a command to the worker; a stopped worker is reported in the status line.
    fn send(&mut self, command: Command) {
        if !self.worker.send(command) {
            self.status = "the simulation thread has stopped".into();
        }
    }

    /// Takes the worker's newest snapshot, if it has published one, without waiting.
    fn take_snapshot(&mut self) {
        if let Some(snap) = self.worker.take_latest() {
            self.show(snap);
        }
    }

    /// Shows `snap` if it is of the run asked for.
    fn show(&mut self, snap: crate::sim::worker::Snapshot) {
        if let Some(error) = snap.error {
            // The restart failed: the worker goes on with the run it had.
            self.status = error;
            self.runs_asked = snap.run;
        }
        if snap.run < self.runs_asked {
            return;
        }
        if snap.run > self.shown_run {
            self.history.clear();
        }
        if let Some((run, id)) = self.pending_scene
            && snap.run >= run
        {
            self.scene_id = id;
            self.pending_scene = None;
        }
        if snap.world.time_s() < self.world.time_s() {
            // Gone back on the timeline: the plot's later samples come again as it replays.
            let now = snap.world.time_s();
            self.history.retain(|s| s.time_s <= now);
        }
        self.history.extend(snap.samples);
        self.last_step_ms = snap.last_step_ms;
        self.timeline = snap.timeline;
        self.world = snap.world;
        self.shown_run = snap.run;
    }

    /// The scenario the next run starts from: the loaded one with the panel's settings and the
    /// clicked start and goal.
    fn run_scenario(&self) -> Arc<Scenario> {
        let mut scenario = Scenario::clone(&self.scenario);
        self.panel.settings.apply_to(&mut scenario.file);
        scenario.start = self.start.unwrap_or(scenario.start);
        scenario.goal = self.goal.unwrap_or(scenario.goal);
        if let Some(exits) = &self.exits {
            scenario.exits.clone_from(exits);
        }
        Arc::new(scenario)
    }

    /// Starts the run over at t = 0 with the panel's settings (and its what-if wind, if set).
    fn reset(&mut self) {
        let scenario = self.run_scenario();
        let wind = self.panel.wind_what_if.then_some(self.panel.wind);
        self.send(Command::Restart { scenario, wind });
        self.runs_asked += 1;
        self.history.clear();
        self.last_step_ms = None;
        self.status = "reset".into();
    }

    fn load(&mut self, path: PathBuf) {
        match Scenario::load(&path) {
            Ok(s) => {
                self.view = Viewport::new(&s.terrain);
                self.panel.settings = RunSettings::from_file(&s.file);
                self.panel.wind_what_if = false;
                (self.start, self.goal) = (None, None);
                self.scenario = Arc::new(s);
                self.panel.path_field = path.display().to_string();
                self.pins.clear();
                self.reset();
                // The new terrain shows with the first snapshot of the new run.
                self.pending_scene = Some((self.runs_asked, self.scene_id + 1));
                self.status = format!("loaded {}", path.display());
            }
            Err(e) => self.status = format!("{e}"),
        }
    }

    /// Goes to `step` of the run (the worker replays it from its timeline; playing pauses).
    pub fn seek(&mut self, step: u64) {
        self.panel.playing = false;
        self.send(Command::Seek(step));
        self.status = format!("step {step}");
    }

    /// The run's timeline as the time slider shows it.
    pub fn timeline(&self) -> &crate::sim::worker::TimelineInfo {
        &self.timeline
    }

    fn set_playing(&mut self, playing: bool) {
        self.panel.playing = playing;
        let command = if playing {
            Command::Play {
                steps_per_s: self.panel.steps_per_s,
            }
        } else {
            Command::Pause
        };
        self.send(command);
    }

    /// Carries out what the panel asked for.
    fn act(&mut self, ctx: &egui::Context, action: Action) {
        match action {
            Action::Load(path) => self.load(path),
            Action::Play(on) => self.set_playing(on),
            Action::Step => self.send(Command::Step),
            Action::Reset | Action::Settings => self.reset(),
            Action::Wind(wind) => self.send(Command::SetWind(wind)),
            Action::Record => {
                let sink = Sink::File(self.panel.out_dir().join("emberpath.rrd"));
                self.status = self.jobs.start("recording", sink, &self.world);
            }
            Action::Spawn => {
                let viewer = self.options.rerun_viewer.clone();
                self.status = self
                    .jobs
                    .start("streaming", Sink::Spawn { viewer }, &self.world);
            }
            Action::ExportRoute => {
                let path = self.panel.out_dir().join("route.geojson");
                self.status = export::export_route(&self.world, &path);
            }
            Action::ExportAnimation => {
                let path = self.panel.out_dir().join("emberpath-run.gif");
                let look = crate::render::animation::Look {
                    size_px: (640, 360),
                    palette: self.panel.palette,
                    layers: self.panel.layers,
                    camera: self.view.camera,
                };
                self.status = self.jobs.start_animation(&self.world, path, look);
            }
            Action::SaveView => {
                let path = self.panel.out_dir().join("emberpath-view.png");
                self.shots.ask(ctx, path, self.view.rect, false);
            }
        }
    }

    /// Saves a screenshot that arrived; `--frames N [--screenshot FILE]`: after N frames,
    /// capture the window, save it, close.
    fn screenshot_and_close(&mut self, ctx: &egui::Context) {
        if let Some(saved) = self.shots.poll(ctx) {
            self.status = saved.message;
            if saved.close {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            return;
        }
        if let Some(n) = self.options.frames {
            if self.frames >= n && !self.shots.is_pending() {
                match self.options.screenshot.clone() {
                    Some(path) => self.shots.ask(ctx, path, None, true),
                    None => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                }
            }
            ctx.request_repaint();
        }
    }
}

impl eframe::App for EmberApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.frames += 1;
        self.take_snapshot();
        if let Some(message) = self.jobs.poll() {
            self.status = message;
        }
        if self.panel.playing || self.worker.is_busy() {
            // Snapshots arrive from the worker: look for the next one soon.
            ctx.request_repaint();
        }
        // Flicker keeps the fire alive on screen.
        if self.world.steps() > 0 {
            ctx.request_repaint();
        }
        let shown = Shown {
            world: &self.world,
            scenario_name: &self.scenario.name,
            history: &self.history,
            last_step_ms: self.last_step_ms,
            stepping: self.worker.is_busy(),
            job: self.jobs.progress(),
            status: &self.status,
        };
        let panel = &mut self.panel;
        let actions = egui::Panel::left("controls")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .show(ui, |ui| panel.ui(ui, &shown))
                    .inner
            })
            .inner;
        for action in actions {
            self.act(&ctx, action);
        }
        let (timeline, step, time_s) = (&self.timeline, self.world.steps(), self.world.time_s());
        let seek = egui::Panel::bottom("timeline")
            .show(ui, |ui| {
                timeline_ui::timeline_ui(ui, timeline, step, time_s)
            })
            .inner;
        if let Some(step) = seek {
            self.seek(step);
        }
        let mut click = None;
        egui::CentralPanel::no_frame().show(ui, |ui| {
            if self.has_gpu {
                let scene = Scene {
                    world: &self.world,
                    terrain: &self.scenario.terrain,
                    scene_id: self.scene_id,
                    palette: self.panel.palette,
                    layers: self.panel.layers,
                    pins: &self.pins,
                };
                click = self.view.ui(ui, frame, &scene);
            }
        });
        if let Some(c) = click {
            if c.exit {
                self.click_exit(c.pixel, c.view);
            } else {
                self.click(c.pixel, c.view, c.goal);
            }
        }
        self.screenshot_and_close(&ctx);
    }
}
