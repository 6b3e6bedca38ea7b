//! The side panel: scenario picker, play controls, what-if wind, planner and fire model, layers,
//! metrics with their plots, recording and export buttons, the legend.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::jobs::JobProgress;
use super::settings::{PANEL_PLANNERS, RunSettings};
use crate::plan::PlannerKind;
use crate::render::{Layers, Palette};
use crate::scenario::FireModelKind;
use crate::sim::World;
use crate::sim::worker::StepSample;
use crate::style;
use crate::weather::Wind;

fn colour([r, g, b]: [u8; 3]) -> egui::Color32 {
    egui::Color32::from_rgb(r, g, b)
}

/// What the user asked for in the panel this frame; the app carries it out.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Action {
    Load(PathBuf),
    /// Play (true) or pause; also sent when the rate changes while playing.
    Play(bool),
    Step,
    Reset,
    /// A what-if wind from now on.
    Wind(Wind),
    /// The run settings changed: start over with them.
    Settings,
    Record,
    Spawn,
    ExportRoute,
    SaveView,
    /// The whole run as an animated GIF, on the job thread.
    ExportAnimation,
}

/// The panel's own state: its fields, sliders and switches.
pub(super) struct Panel {
    pub path_field: String,
    pub out_dir_field: String,
    pub playing: bool,
    pub steps_per_s: f32,
    pub settings: RunSettings,
    /// The wind sliders; they follow the run's wind until moved (`wind_what_if`).
    pub wind: Wind,
    pub wind_what_if: bool,
    pub palette: Palette,
    pub layers: Layers,
}

/// What the panel shows of the app.
pub(super) struct Shown<'a> {
    pub world: &'a World,
    pub scenario_name: &'a str,
    pub history: &'a [StepSample],
    pub last_step_ms: Option<f64>,
    pub stepping: bool,
    pub job: Option<JobProgress>,
    pub status: &'a str,
}

impl Panel {
    /// The folder the exports write into.
    pub fn out_dir(&self) -> PathBuf {
        let field = self.out_dir_field.trim();
        if field.is_empty() {
            PathBuf::from(".")
        } else {
            PathBuf::from(field)
        }
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, shown: &Shown<'_>) -> Vec<Action> {
        let mut actions = Vec::new();
        ui.heading("emberpath");
        ui.label(shown.scenario_name);
        ui.separator();
        self.scenario_ui(ui, &mut actions);
        self.play_ui(ui, &mut actions);
        ui.separator();
        self.wind_ui(ui, shown.world, &mut actions);
        ui.separator();
        self.run_settings_ui(ui, &mut actions);
        ui.separator();
        self.layers_ui(ui);
        ui.separator();
        metrics_ui(ui, shown);
        ui.separator();
        self.export_ui(ui, shown, &mut actions);
        ui.separator();
        legend_ui(ui);
        if !shown.status.is_empty() {
            ui.separator();
            ui.label(shown.status);
        }
        actions
    }

    fn scenario_ui(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.collapsing("Scenario", |ui| {
            for f in scenario_files() {
                let name = f
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if ui.button(name).clicked() {
                    actions.push(Action::Load(f));
                }
            }
            ui.horizontal(|ui| {
                ui.add(egui::TextEdit::singleline(&mut self.path_field).hint_text("scenario.toml"));
                if ui.button("Load").clicked() && !self.path_field.trim().is_empty() {
                    actions.push(Action::Load(PathBuf::from(self.path_field.trim())));
                }
            });
        });
    }

    fn play_ui(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.horizontal(|ui| {
            if ui
                .button(if self.playing { "Pause" } else { "Play" })
                .clicked()
            {
                actions.push(Action::Play(!self.playing));
            }
            if ui.button("Step").clicked() {
                actions.push(Action::Step);
            }
            if ui.button("Reset").clicked() {
                actions.push(Action::Reset);
            }
        });
        let rate = ui.add(egui::Slider::new(&mut self.steps_per_s, 1.0..=60.0).text("steps / s"));
        if rate.changed() && self.playing {
            actions.push(Action::Play(true));
        }
    }

    fn wind_ui(&mut self, ui: &mut egui::Ui, world: &World, actions: &mut Vec<Action>) {
        ui.label("What-if wind (m/s; FROM, degrees clockwise from north)");
        if !self.wind_what_if {
            // Until the user moves them, the sliders follow the run's wind.
            self.wind = world.wind();
        }
        let Wind {
            mut speed_mps,
            mut from_deg,
        } = self.wind;
        let mut changed = false;
        changed |= ui
            .add(egui::Slider::new(&mut speed_mps, 0.0..=20.0).text("speed m/s"))
            .changed();
        changed |= ui
            .add(egui::Slider::new(&mut from_deg, 0.0..=360.0).text("from °"))
            .changed();
        if changed {
            self.wind = Wind {
                speed_mps,
                from_deg,
            };
            self.wind_what_if = true;
            actions.push(Action::Wind(self.wind));
        }
    }

    fn run_settings_ui(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let before = self.settings;
        let s = &mut self.settings;
        egui::ComboBox::from_label("fire model")
            .selected_text(s.fire_model.name())
            .show_ui(ui, |ui| {
                for kind in FireModelKind::ALL {
                    ui.selectable_value(&mut s.fire_model, kind, kind.name());
                }
            });
        egui::ComboBox::from_label("planner")
            .selected_text(s.planner.name())
            .show_ui(ui, |ui| {
                for kind in PANEL_PLANNERS {
                    let label = if kind == PlannerKind::Clairvoyant {
                        "clairvoyant (a bound: knows the future)"
                    } else {
                        kind.name()
                    };
                    ui.selectable_value(&mut s.planner, kind, label);
                }
            });
        ui.add(egui::Slider::new(&mut s.safety_margin_s, 0.0..=1800.0).text("safety margin s"));
        ui.add(egui::Slider::new(&mut s.smoke_threshold, 0.1..=20.0).text("smoke threshold"));
        if self.settings != before {
            actions.push(Action::Settings);
        }
    }

    fn layers_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.palette, Palette::Natural, "natural");
            ui.selectable_value(&mut self.palette, Palette::Paper, "paper colours");
        });
        ui.checkbox(&mut self.layers.fire, "fire");
        ui.checkbox(&mut self.layers.fire_types, "how it burns (Rothermel)")
            .on_hover_text("burning cells that torch or crown, and those spot fires lit");
        ui.checkbox(&mut self.layers.smoke, "smoke");
        ui.checkbox(&mut self.layers.risk, "forecast risk (robust)")
            .on_hover_text("road cells by the share of forecast members in which they close before you could get there");
        ui.checkbox(&mut self.layers.departure, "minutes left to leave (robust)")
            .on_hover_text("road cells by the latest time one can leave them and still reach an exit with the margin, safe in 90 % of the forecast members; over the risk layer");
        ui.checkbox(&mut self.layers.route, "route");
        ui.checkbox(&mut self.layers.markers, "markers");
        ui.checkbox(&mut self.layers.wind, "wind arrow");
        ui.checkbox(&mut self.layers.shading, "hill shading");
    }

    fn export_ui(&mut self, ui: &mut egui::Ui, shown: &Shown<'_>, actions: &mut Vec<Action>) {
        ui.horizontal(|ui| {
            ui.label("save to");
            ui.add(
                egui::TextEdit::singleline(&mut self.out_dir_field)
                    .hint_text("current folder")
                    .desired_width(160.0),
            );
        });
        let idle = shown.job.is_none();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(idle, egui::Button::new("Record .rrd"))
                .clicked()
            {
                actions.push(Action::Record);
            }
            if ui
                .add_enabled(idle, egui::Button::new("Spawn Rerun"))
                .clicked()
            {
                actions.push(Action::Spawn);
            }
            if ui
                .add_enabled(idle, egui::Button::new("Export GIF"))
                .on_hover_text(
                    "the run from the start as an animated GIF, 640×360, as the view looks now",
                )
                .clicked()
            {
                actions.push(Action::ExportAnimation);
            }
        });
        if let Some(job) = shown.job {
            let fraction = (job.done_s / job.duration_s.max(1e-9)).clamp(0.0, 1.0) as f32;
            ui.add(egui::ProgressBar::new(fraction).text(format!(
                "{} {:.0} / {:.0} s",
                job.what, job.done_s, job.duration_s
            )));
            ui.ctx().request_repaint();
        }
        ui.horizontal(|ui| {
            let georef = shown.world.scenario().georef.is_some();
            if ui
                .add_enabled(georef, egui::Button::new("Export route (GeoJSON)"))
                .on_disabled_hover_text("needs a georeferenced map (OSM scenarios)")
                .clicked()
            {
                actions.push(Action::ExportRoute);
            }
            if ui.button("Save view (PNG)").clicked() {
                actions.push(Action::SaveView);
            }
        });
    }
}

fn metrics_ui(ui: &mut egui::Ui, shown: &Shown<'_>) {
    let w = shown.world;
    let summary = w.summary();
    egui::Grid::new("metrics").num_columns(2).show(ui, |ui| {
        let mut row = |name: &str, value: String| {
            ui.label(name);
            ui.label(value);
            ui.end_row();
        };
        row("time", format!("{:.0} s (step {})", w.time_s(), w.steps()));
        row("outcome", w.outcome().name().into());
        if let Some(r) = w.route() {
            row("route cost", format!("{:.1}", r.cost));
            row("route length", format!("{:.0} m", r.length_m));
            row(
                "travel time",
                format!("{:.0} s ahead", w.travel_time_ahead_s().max(0.0)),
            );
        }
        row(
            "travelled",
            format!(
                "{:.0} m in {:.0} s",
                summary.route_length_m.abs(),
                summary.travel_time_s.abs()
            ),
        );
        row(
            "safety margin",
            summary
                .min_margin_s
                .map_or("fire reached no cell passed".into(), |m| {
                    format!("{m:.0} s")
                }),
        );
        if let Some(p) = w.p_safe() {
            row(
                "P(safe)",
                format!("{:.0} % of the forecast's members", p * 100.0),
            );
        }
        if let Some(age) = w.forecast_age_s() {
            row("forecast age", format!("{age:.0} s"));
        }
        row("burned", format!("{} cells", summary.burned_cells));
        row("re-plans", format!("{}", summary.replans));
        if let Some(ms) = shown.last_step_ms {
            row("last step", format!("{ms:.1} ms"));
        }
        if shown.stepping {
            row("simulation", "working…".into());
        }
    });
    plot_ui(ui, shown.history);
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
            ui.painter().rect_filled(r, 2.0, colour(rgb));
            ui.label(text);
        });
    };
    ui.label("Legend");
    for (rgb, text) in [
        (style::NATURAL_GOOD_RGB, "good road (natural)"),
        (style::NATURAL_BAD_RGB, "bad road (natural)"),
        (style::PAPER_GOOD_RGB, "good road (paper)"),
        (style::PAPER_BAD_RGB, "bad road (paper)"),
        (style::BURNING_RGB, "burning"),
        (style::BURNED_RGB, "burned"),
        (style::TORCHING_RGB, "torching (Rothermel)"),
        (style::CROWNING_RGB, "crowning (Rothermel)"),
        (style::SPOT_FIRE_RGB, "lit by a spot fire (Rothermel)"),
        (style::SMOKE_RGB, "smoke"),
        (style::ROUTE_RGB, "route"),
        (style::TRAVELLED_RGB, "travelled"),
        (style::START_RGB, "start"),
        (style::GOAL_RGB, "goal and exits"),
        (style::EVACUEE_RGB, "evacuee"),
        (style::risk_rgb(0.0), "road, forecast risk 0 (robust)"),
        (style::risk_rgb(1.0), "road, forecast risk 1 (robust)"),
        (style::route_risk_rgb(0.0), "route, risk 0 (robust)"),
        (style::route_risk_rgb(0.5), "route, risk 0.5 (robust)"),
        (style::departure_rgb(-1.0), "no safe departure left"),
        (style::departure_rgb(1.0), "under 5 min left to leave"),
        (style::departure_rgb(10.0), "5–15 min left"),
        (style::departure_rgb(20.0), "15–30 min left"),
        (style::departure_rgb(45.0), "30–60 min left"),
        (style::departure_rgb(90.0), "over 60 min left"),
        (style::WIND_RGB, "wind (blows towards)"),
    ] {
        swatch(ui, rgb, text);
    }
}

/// Route cost and travel time ahead over simulated time, one small plot each (their scales
/// differ by orders of magnitude), sharing the time axis.
fn plot_ui(ui: &mut egui::Ui, history: &[StepSample]) {
    use egui_plot::{Line, Plot, PlotPoints};
    let series = |f: fn(&StepSample) -> f64| -> PlotPoints<'static> {
        history
            .iter()
            .map(|s| [s.time_s, f(s)])
            .collect::<Vec<_>>()
            .into()
    };
    let link = ui.scope_id().with("metrics time axis");
    let cost = series(|s| s.route_cost);
    let minutes = series(|s| s.travel_time_ahead_s / 60.0);
    for (name, points, rgb) in [
        ("route cost", cost, style::PLOT_COST_RGB),
        ("travel time ahead, min", minutes, style::PLOT_TIME_RGB),
    ] {
        ui.label(name);
        Plot::new(name)
            .height(80.0)
            .include_y(0.0)
            .allow_scroll(false)
            .link_axis(link, [true, false])
            .show(ui, |plot| {
                plot.line(Line::new(name, points).color(colour(rgb)))
            });
    }
    ui.small("simulated time, s");
}
