//! The run settings the side panel can change, apart from the scenario they start from: one
//! place that reads them from a scenario and writes them into the copy a run starts on.

use crate::plan::PlannerKind;
use crate::scenario::{FireModelKind, ScenarioFile};

/// Planners the panel offers (paper-compat is a reproduction of published code, not a choice
/// for a live run; clairvoyant is offered as the bound it is).
pub const PANEL_PLANNERS: [PlannerKind; 5] = [
    PlannerKind::Optimal,
    PlannerKind::Paper,
    PlannerKind::TimeAware,
    PlannerKind::Robust,
    PlannerKind::Clairvoyant,
];

/// What the panel sets for a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    pub planner: PlannerKind,
    pub fire_model: FireModelKind,
    pub safety_margin_s: f64,
    pub smoke_threshold: f32,
}

impl RunSettings {
    /// The settings a scenario file gives.
    pub fn from_file(file: &ScenarioFile) -> Self {
        Self {
            planner: file.planner.kind,
            fire_model: file.fire.model,
            safety_margin_s: file.planner.safety_margin_s,
            smoke_threshold: file.smoke.threshold,
        }
    }

    /// Writes the settings into `file` (a copy for the next run).
    pub fn apply_to(&self, file: &mut ScenarioFile) {
        file.planner.kind = self.planner;
        file.fire.model = self.fire_model;
        file.planner.safety_margin_s = self.safety_margin_s;
        file.smoke.threshold = self.smoke_threshold;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn settings_round_trip_through_a_scenario_file() {
        let mut file = Scenario::default_scene().expect("default").file;
        let read = RunSettings::from_file(&file);
        let changed = RunSettings {
            planner: PlannerKind::TimeAware,
            fire_model: FireModelKind::Rothermel,
            safety_margin_s: 42.0,
            smoke_threshold: 3.5,
        };
        assert_ne!(read, changed);
        changed.apply_to(&mut file);
        assert_eq!(RunSettings::from_file(&file), changed);
    }
}
