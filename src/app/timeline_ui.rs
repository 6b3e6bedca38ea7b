//! The time slider under the 3D view: drag it to go back and forth through the steps the run
//! has reached, click a mark (a road closed, a re-plan, the outcome) to jump there. The worker
//! replays from its nearest keyframe ([`crate::sim::timeline`]); the slider only asks.

use eframe::egui;

use crate::sim::EventKind;
use crate::sim::worker::TimelineInfo;
use crate::style;

/// Height of the slider's bar, points.
const BAR_HEIGHT: f32 = 22.0;
/// How near (points) a click must land to a mark to jump to it.
const MARK_PICK: f32 = 5.0;

fn mark_colour(kind: EventKind) -> egui::Color32 {
    let [r, g, b] = match kind {
        EventKind::RoadClosed => style::MARK_ROAD_CLOSED,
        EventKind::Replan => style::MARK_REPLAN,
        EventKind::Outcome => style::MARK_OUTCOME,
        EventKind::Other => style::MARK_REPLAN,
    };
    egui::Color32::from_rgb(r, g, b)
}

/// Simulated time as h:mm:ss.
fn clock(time_s: f64) -> String {
    let t = time_s.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
}

/// Draws the slider for `info` with the run at `step` and `time_s`; returns the step the user
/// asked to go to, if any.
pub(super) fn timeline_ui(
    ui: &mut egui::Ui,
    info: &TimelineInfo,
    step: u64,
    time_s: f64,
) -> Option<u64> {
    let mut asked = None;
    ui.horizontal(|ui| {
        let (first, last) = (info.first_step, info.last_step.max(info.first_step));
        ui.label(format!("step {step} / {last}  ({})", clock(time_s)));
        if ui
            .add_enabled(step > first, egui::Button::new("<"))
            .on_hover_text("previous mark")
            .clicked()
        {
            asked = info
                .marks
                .iter()
                .rev()
                .map(|m| m.step)
                .find(|&s| s < step)
                .or(Some(first));
        }
        if ui
            .add_enabled(step < last, egui::Button::new(">"))
            .on_hover_text("next mark")
            .clicked()
        {
            asked = info
                .marks
                .iter()
                .map(|m| m.step)
                .find(|&s| s > step)
                .or(Some(last));
        }
        // The bar takes what the memory line on its right leaves.
        let width = (ui.available_width() - 330.0).max(80.0);
        let (rect, response) =
            ui.allocate_exact_size(egui::vec2(width, BAR_HEIGHT), egui::Sense::click_and_drag());
        let span = (last - first).max(1) as f32;
        let x_of = |s: u64| rect.left() + (s.saturating_sub(first)) as f32 / span * rect.width();
        let step_of = |x: f32| {
            let f = ((x - rect.left()) / rect.width()).clamp(0.0, 1.0);
            first + (f * span).round() as u64
        };
        let painter = ui.painter_at(rect);
        let mid = rect.center().y;
        painter.rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(rect.left(), mid - 3.0),
                egui::pos2(rect.right(), mid + 3.0),
            ),
            2.0,
            ui.visuals().widgets.inactive.bg_fill,
        );
        let mut hovered_mark = None;
        for m in &info.marks {
            let x = x_of(m.step);
            painter.line_segment(
                [
                    egui::pos2(x, rect.top() + 2.0),
                    egui::pos2(x, rect.bottom() - 2.0),
                ],
                egui::Stroke::new(2.0, mark_colour(m.kind)),
            );
            if let Some(p) = response.hover_pos()
                && (p.x - x).abs() <= MARK_PICK
            {
                hovered_mark = Some(m);
            }
        }
        let x = x_of(step);
        painter.circle_filled(egui::pos2(x, mid), 6.0, ui.visuals().strong_text_color());
        if let Some(m) = hovered_mark {
            response.clone().on_hover_text(format!(
                "step {} ({}): {}",
                m.step,
                clock(m.time_s),
                m.text
            ));
        }
        if response.clicked() {
            asked = Some(match hovered_mark {
                Some(m) => m.step,
                None => response
                    .interact_pointer_pos()
                    .map_or(step, |p| step_of(p.x)),
            });
        } else if response.dragged()
            && let Some(p) = response.interact_pointer_pos()
        {
            let s = step_of(p.x);
            if s != step {
                asked = Some(s);
            }
        }
        ui.label(format!(
            "keyframes every {} steps, {:.0} MB{}",
            info.every_steps,
            info.heap_bytes as f64 / 1e6,
            info.last_seek_ms
                .map(|ms| format!(", seek {ms:.0} ms"))
                .unwrap_or_default()
        ));
    });
    asked
}
