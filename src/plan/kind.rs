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
}

impl PlannerKind {
    pub const ALL: [PlannerKind; 4] = [
        PlannerKind::Optimal,
        PlannerKind::Paper,
        PlannerKind::PaperCompat,
        PlannerKind::TimeAware,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Optimal => "optimal",
            PlannerKind::Paper => "paper",
            PlannerKind::PaperCompat => "paper-compat",
            PlannerKind::TimeAware => "time-aware",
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
                format!("unknown planner {s:?}; choose optimal, paper, paper-compat or time-aware")
            })
    }
}
