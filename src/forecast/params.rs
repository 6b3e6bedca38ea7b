//! The scenario's `[forecast]` section: how many members, how far ahead, how often, and how
//! uncertain each input is.

use serde::Deserialize;

use super::start::{NEVER, TICK_S};

/// Largest ensemble a scenario may ask for.
pub const MAX_MEMBERS: u32 = 1024;
/// Longest horizon the ticks can hold, seconds (65 534 ticks of 10 s, 7.6 days).
pub const MAX_HORIZON_S: f64 = (NEVER - 1) as f64 * TICK_S;

/// The scenario's `[forecast]` section.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ForecastParams {
    /// Members of the ensemble.
    #[serde(default = "default_members")]
    pub members: u32,
    /// How far ahead each forecast runs, seconds.
    #[serde(default = "default_horizon")]
    pub horizon_s: f64,
    /// A new forecast every this much simulated time, seconds.
    #[serde(default = "default_every")]
    pub every_s: f64,
    /// σ of the wind direction error, degrees.
    #[serde(default = "default_dir_sigma")]
    pub wind_dir_sigma_deg: f64,
    /// σ of the log of the wind speed factor.
    #[serde(default = "default_speed_sigma")]
    pub wind_speed_sigma: f64,
    /// σ of the shift of each scheduled wind change, seconds.
    #[serde(default = "default_shift_sigma")]
    pub shift_time_sigma_s: f64,
    /// σ of the log of the Rothermel spread rate factor.
    #[serde(default = "default_ros_sigma")]
    pub ros_sigma: f64,
    /// Whether members draw the paper model's random turns and mask (false: its circles as the
    /// time-aware planner projects them, straight along the wind and whole).
    #[serde(default = "yes")]
    pub random_fire: bool,
    /// The robust planner re-plans when its route's P(safe) falls below this.
    #[serde(default = "default_replan_below")]
    pub replan_below_p_safe: f64,
}
fn default_members() -> u32 {
    32
}
fn default_horizon() -> f64 {
    3600.0
}
fn default_every() -> f64 {
    300.0
}
fn default_dir_sigma() -> f64 {
    20.0
}
fn default_speed_sigma() -> f64 {
    0.25
}
fn default_shift_sigma() -> f64 {
    600.0
}
fn default_ros_sigma() -> f64 {
    0.2
}
fn yes() -> bool {
    true
}
fn default_replan_below() -> f64 {
    0.5
}

impl Default for ForecastParams {
    fn default() -> Self {
        Self {
            members: default_members(),
            horizon_s: default_horizon(),
            every_s: default_every(),
            wind_dir_sigma_deg: default_dir_sigma(),
            wind_speed_sigma: default_speed_sigma(),
            shift_time_sigma_s: default_shift_sigma(),
            ros_sigma: default_ros_sigma(),
            random_fire: true,
            replan_below_p_safe: default_replan_below(),
        }
    }
}

impl ForecastParams {
    /// The first field that makes no sense, as (field, why).
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if !(1..=MAX_MEMBERS).contains(&self.members) {
            return Err((
                "members",
                format!("{} is outside 1–{MAX_MEMBERS}", self.members),
            ));
        }
        if !(self.horizon_s > 0.0 && self.horizon_s <= MAX_HORIZON_S) {
            return Err((
                "horizon_s",
                format!(
                    "{} must be above 0 and at most {MAX_HORIZON_S} s",
                    self.horizon_s
                ),
            ));
        }
        if !(self.every_s > 0.0 && self.every_s.is_finite()) {
            return Err(("every_s", format!("{} must be above 0", self.every_s)));
        }
        for (field, v) in [
            ("wind_dir_sigma_deg", self.wind_dir_sigma_deg),
            ("wind_speed_sigma", self.wind_speed_sigma),
            ("shift_time_sigma_s", self.shift_time_sigma_s),
            ("ros_sigma", self.ros_sigma),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((
                    field,
                    format!("{v}: a standard deviation must be 0 or more"),
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.replan_below_p_safe) {
            return Err((
                "replan_below_p_safe",
                format!("{} is outside 0–1", self.replan_below_p_safe),
            ));
        }
        Ok(())
    }

    /// Bytes the ensemble's times take on a map of `cells` cells.
    pub fn bytes_for(&self, cells: usize) -> u64 {
        u64::from(self.members) * cells as u64 * size_of::<u16>() as u64
    }
}
