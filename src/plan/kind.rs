//! The names of the planners.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// Which planner to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    #[default]
    Optimal,
    Paper,
    PaperCompat,
    /// The fastest route that keeps a safety margin from the predicted fire
    /// ([`time_aware`]); it needs a fire prediction, which the simulation supplies. Through
    /// [`Planner::plan`], which has none, it plans as `optimal`.
    TimeAware,
    /// The fastest route against a conservative quantile of an ensemble forecast of fire and
    /// smoke, chosen by its P(safe) over the members (`sim` runs the forecast).
    Robust,
    /// A bound no real planner can reach: the time-aware search on the true future of this
    /// very run (a pre-run of the same seeded world).
    Clairvoyant,
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 6] = [
        PlannerKind::Optimal,
        PlannerKind::Paper,
        PlannerKind::PaperCompat,
        PlannerKind::TimeAware,
        PlannerKind::Robust,
        PlannerKind::Clairvoyant,
    ];

    /// Whether the planner needs what only a simulation has (a fire prediction, a forecast, the
    /// run's future); through [`Planner::plan`] alone these plan as `optimal`.
    pub fn needs_simulation(self) -> bool {
        matches!(
            self,
            PlannerKind::TimeAware | PlannerKind::Robust | PlannerKind::Clairvoyant
        )
    }

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Optimal => "optimal",
            PlannerKind::Paper => "paper",
            PlannerKind::PaperCompat => "paper-compat",
            PlannerKind::TimeAware => "time-aware",
            PlannerKind::Robust => "robust",
            PlannerKind::Clairvoyant => "clairvoyant",
        }
    }
}

impl fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlannerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
                format!("unknown planner {s:?}; choose one of {}", names.join(", "))
            })
    }
}
