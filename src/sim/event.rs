//! What a run logs: an event at a step, and the kinds a timeline marks.

use serde::Serialize;

/// Something worth a line in a log.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    pub step: u64,
    pub time_s: f64,
    pub kind: EventKind,
    pub text: String,
}

/// What an event is about: the ones a timeline marks, and the rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// Fire or smoke closed the route ahead.
    RoadClosed,
    /// A new route was planned.
    Replan,
    /// The run ended.
    Outcome,
    Other,
}
