//! Crown fire: initiation (Van Wagner 1977), the active crown fire's spread (Rothermel 1991),
//! the fire type, and the crown fraction burned with the passive crown fire's spread (Scott &
//! Reinhardt 2001), as behave's Crown module computes them. US units inside (ft, lb, BTU, min)
//! as in [`super::rothermel`]; canopy inputs keep their SI units in their names.

use super::fuel_models;
use super::rothermel::{Moisture, midflame_wind_for_ros_ft_per_min, surface_fire};
use crate::units::{FT_PER_M, FT_PER_MIN_PER_MPH, M_PER_FT};

/// 1 kg/m³ in lb/ft³.
const LB_PER_FT3_PER_KG_PER_M3: f64 = 0.062_427_96;
/// Heat content of canopy fuel, BTU/lb (behave's value).
const CANOPY_HEAT_BTU_PER_LB: f64 = 8000.0;
/// The wind adjustment factor of Rothermel's (1991) crown fire correlation.
const CROWN_WAF: f64 = 0.4;

/// The canopy as the crown fire sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CanopyFuel {
    pub base_height_ft: f64,
    pub height_ft: f64,
    pub bulk_density_kg_per_m3: f64,
    /// Foliar moisture content, fraction (1.2 = 120 %).
    pub foliar_moisture: f64,
}

/// How a fire burns with a canopy over it (behave's `FireType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FireType {
    /// The surface fire does not reach the crowns, and a crown fire could not run.
    Surface,
    /// Passive crown fire: single trees or groups torch, no active crown fire.
    Torching,
    /// An active crown fire could run if one started, but this surface fire starts none.
    ConditionalCrown,
    /// Active crown fire.
    Crowning,
}

impl FireType {
    /// Whether the crowns take part (passive or active crown fire).
    pub fn crowns_burn(self) -> bool {
        matches!(self, FireType::Torching | FireType::Crowning)
    }

    pub fn name(self) -> &'static str {
        match self {
            FireType::Surface => "surface",
            FireType::Torching => "torching",
            FireType::ConditionalCrown => "conditional_crown",
            FireType::Crowning => "crowning",
        }
    }

    /// The type from the transition ratio (surface intensity over the critical one) and the
    /// active ratio (crown ROS over the critical one).
    pub fn from_ratios(transition: f64, active: f64) -> Self {
        match (transition >= 1.0, active >= 1.0) {
            (false, false) => FireType::Surface,
            (true, false) => FireType::Torching,
            (false, true) => FireType::ConditionalCrown,
            (true, true) => FireType::Crowning,
        }
    }
}

/// BTU/ft/s in one kW/m as behave converts its critical intensity (the exact factor is
/// 0.288 894; behave's is 0.08 % low). Kept for `I'_0` alone, so that the transition ratio and
/// Scott & Reinhardt's R'_init are behave's: near the threshold a small crown fraction burned
/// moves by a percent or more with it.
const BEHAVE_BTU_PER_FT_S_PER_KW_PER_M: f64 = 0.288_671_9;

/// Critical surface fireline intensity for crown ignition `I'_0 = (0.010 CBH (460 + 25.9 FMC))^1.5`,
/// CBH in m (at least 0.1), FMC in percent (at least 30), kW/m; returned in BTU/ft/s (Van Wagner
/// 1977 eq. 4; the lower bounds and the conversion as behave's).
pub fn critical_surface_intensity_btu_per_ft_s(base_height_ft: f64, foliar_moisture: f64) -> f64 {
    let cbh_m = (base_height_ft * M_PER_FT).max(0.1);
    let fmc_pct = (foliar_moisture * 100.0).max(30.0);
    let kw_per_m = (0.010 * cbh_m * (460.0 + 25.9 * fmc_pct)).powf(1.5);
    kw_per_m * BEHAVE_BTU_PER_FT_S_PER_KW_PER_M
}

/// Critical active crown fire spread rate `R'_active = 3.0 / CBD`, CBD in kg/m³, m/min; returned
/// in ft/min (Van Wagner 1977 eq. 6).
pub fn critical_crown_ros_ft_per_min(bulk_density_kg_per_m3: f64) -> f64 {
    3.0 / bulk_density_kg_per_m3 * FT_PER_M
}

/// Active crown fire spread `R_active = 3.34 R_10`, R_10 the head ROS of fuel model 10 with the
/// midflame wind 0.4 × the 20-ft wind, on flat ground, at the same moisture, ft/min
/// (Rothermel 1991).
pub fn crown_ros_ft_per_min(moisture: &Moisture, wind20_ft_per_min: f64) -> f64 {
    let Some(fm10) = fuel_models::standard(10) else {
        return 0.0;
    };
    3.34 * surface_fire(fm10, moisture, CROWN_WAF * wind20_ft_per_min, 0.0, 0.0).head_ros_ft_per_min
}

/// The 20-ft wind at which the active crown fire reaches `R'_active` (Scott & Reinhardt 2001's
/// O'_active), ft/min.
pub fn critical_open_wind_ft_per_min(moisture: &Moisture, bulk_density_kg_per_m3: f64) -> f64 {
    let Some(fm10) = fuel_models::standard(10) else {
        return f64::INFINITY;
    };
    let r10 = critical_crown_ros_ft_per_min(bulk_density_kg_per_m3) / 3.34;
    midflame_wind_for_ros_ft_per_min(fm10, moisture, r10) / CROWN_WAF
}

/// Crown fire length-to-width ratio `1 + 0.125 U_20`, U_20 in mph (Rothermel 1991).
pub fn crown_length_to_width(wind20_mph: f64) -> f64 {
    1.0 + 0.125 * wind20_mph
}

/// Canopy fuel load available to a crown fire, `CBD (H − CBH)`, lb/ft².
pub fn canopy_load_lb_per_ft2(canopy: &CanopyFuel) -> f64 {
    canopy.bulk_density_kg_per_m3
        * LB_PER_FT3_PER_KG_PER_M3
        * (canopy.height_ft - canopy.base_height_ft).max(0.0)
}

/// Crown fireline intensity `R (H_A + w_canopy h) / 60`, R in ft/min, BTU/ft/s (behave, after
/// Rothermel 1991).
pub fn crown_fireline_btu_per_ft_s(
    ros_ft_per_min: f64,
    surface_hpua: f64,
    canopy: &CanopyFuel,
) -> f64 {
    ros_ft_per_min * (surface_hpua + canopy_load_lb_per_ft2(canopy) * CANOPY_HEAT_BTU_PER_LB) / 60.0
}

/// Crown flame length `0.2 I^(2/3)`, I in BTU/ft/s, ft (Thomas 1963, as Rothermel 1991).
pub fn crown_flame_length_ft(fireline_btu_per_ft_s: f64) -> f64 {
    0.2 * fireline_btu_per_ft_s.powf(2.0 / 3.0)
}

/// Crown fraction burned `CFB = (R_s − R'_init) / (R'_SA − R'_init)`, within 0–1: R'_init the
/// surface ROS at which the surface fire reaches the critical intensity, R'_SA the surface ROS
/// at the critical open wind (Scott & Reinhardt 2001 eq. 28), all ft/min. Where R'_SA is not
/// above R'_init (by more than 1e-7 ft/min) the fraction is 0, as behave has it: a torching
/// fire then spreads at its surface rate, and a crowning one at the crown rate whatever it is.
pub fn crown_fraction_burned(
    surface_ros: f64,
    initiation_ros: f64,
    active_surface_ros: f64,
) -> f64 {
    let span = active_surface_ros - initiation_ros;
    if span > 1e-7 {
        ((surface_ros - initiation_ros) / span).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Everything the crown fire module reports for one surface fire under a canopy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrownFire {
    pub critical_surface_intensity_btu_per_ft_s: f64,
    pub transition_ratio: f64,
    pub crown_ros_ft_per_min: f64,
    pub critical_crown_ros_ft_per_min: f64,
    pub active_ratio: f64,
    pub fire_type: FireType,
    /// behave's final ROS after its Rothermel run: the crown ROS when crowning, else the surface's.
    pub final_ros_ft_per_min: f64,
    pub crown_fireline_btu_per_ft_s: f64,
    pub crown_flame_length_ft: f64,
    pub crown_length_to_width: f64,
    /// Scott & Reinhardt: crown fraction burned, 0–1.
    pub crown_fraction_burned: f64,
    /// Scott & Reinhardt's final ROS: the passive crown fire's `R_s + CFB (R_active − R_s)` when
    /// torching, the crown ROS when crowning, else the surface ROS, ft/min.
    pub sr_final_ros_ft_per_min: f64,
    pub sr_final_fireline_btu_per_ft_s: f64,
    pub sr_final_flame_length_ft: f64,
    /// O'_active, ft/min of 20-ft wind.
    pub critical_open_wind_ft_per_min: f64,
}

/// What the surface fire brings to the crown fire module.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceInput {
    pub ros_ft_per_min: f64,
    pub fireline_btu_per_ft_s: f64,
    pub flame_length_ft: f64,
    pub heat_per_unit_area_btu_per_ft2: f64,
    /// The surface head ROS the same fuel, WAF and slope would have at a 20-ft wind of
    /// O'_active (R'_SA), ft/min.
    pub ros_at_critical_open_wind_ft_per_min: f64,
}

/// The crown fire over `surface` under `canopy`, with the surface `moisture` and a 20-ft wind.
pub fn crown_fire(
    surface: &SurfaceInput,
    canopy: &CanopyFuel,
    moisture: &Moisture,
    wind20_ft_per_min: f64,
) -> CrownFire {
    crown_fire_given(
        surface,
        canopy,
        wind20_ft_per_min,
        crown_ros_ft_per_min(moisture, wind20_ft_per_min),
        critical_open_wind_ft_per_min(moisture, canopy.bulk_density_kg_per_m3),
    )
}

/// [`crown_fire`] with the two quantities that depend only on the moisture, the wind and the
/// bulk density already known: the active crown ROS (ft/min) and O'_active (ft/min), as a map
/// of many cells shares them.
pub fn crown_fire_given(
    surface: &SurfaceInput,
    canopy: &CanopyFuel,
    wind20_ft_per_min: f64,
    crown_ros: f64,
    critical_open_wind: f64,
) -> CrownFire {
    CrownStand::new(
        canopy,
        surface.heat_per_unit_area_btu_per_ft2,
        wind20_ft_per_min,
        crown_ros,
        critical_open_wind,
    )
    .fire(surface)
}

/// What every crown fire of one canopy over one surface fuel shares under one wind: all of
/// [`CrownFire`] but what the surface fire's rate decides (the fire type, the crown fraction
/// burned and the final fire). A map computes it once per fuel and canopy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrownStand {
    canopy: CanopyFuel,
    heat_per_unit_area_btu_per_ft2: f64,
    critical_surface_intensity_btu_per_ft_s: f64,
    critical_crown_ros_ft_per_min: f64,
    crown_ros_ft_per_min: f64,
    active_ratio: f64,
    crown_fireline_btu_per_ft_s: f64,
    crown_flame_length_ft: f64,
    crown_length_to_width: f64,
    /// R'_init: the surface ROS at which I_s = I'_0 (I = H_A R / 60), ft/min.
    initiation_ros_ft_per_min: f64,
    critical_open_wind_ft_per_min: f64,
}

impl CrownStand {
    /// The canopy over a surface fuel releasing `surface_hpua` (BTU/ft²), under a 20-ft wind,
    /// with the active crown ROS and O'_active known (ft/min).
    pub fn new(
        canopy: &CanopyFuel,
        surface_hpua: f64,
        wind20_ft_per_min: f64,
        crown_ros: f64,
        critical_open_wind: f64,
    ) -> Self {
        let critical_i =
            critical_surface_intensity_btu_per_ft_s(canopy.base_height_ft, canopy.foliar_moisture);
        let critical_ros = critical_crown_ros_ft_per_min(canopy.bulk_density_kg_per_m3);
        let crown_i = crown_fireline_btu_per_ft_s(crown_ros, surface_hpua, canopy);
        CrownStand {
            canopy: *canopy,
            heat_per_unit_area_btu_per_ft2: surface_hpua,
            critical_surface_intensity_btu_per_ft_s: critical_i,
            critical_crown_ros_ft_per_min: critical_ros,
            crown_ros_ft_per_min: crown_ros,
            active_ratio: crown_ros / critical_ros,
            crown_fireline_btu_per_ft_s: crown_i,
            crown_flame_length_ft: crown_flame_length_ft(crown_i),
            crown_length_to_width: crown_length_to_width(wind20_ft_per_min / FT_PER_MIN_PER_MPH),
            initiation_ros_ft_per_min: 60.0 * critical_i / surface_hpua,
            critical_open_wind_ft_per_min: critical_open_wind,
        }
    }

    /// The crown fire over `surface` (whose heat per unit area is this stand's).
    pub fn fire(&self, surface: &SurfaceInput) -> CrownFire {
        let crown_ros = self.crown_ros_ft_per_min;
        let transition =
            surface.fireline_btu_per_ft_s / self.critical_surface_intensity_btu_per_ft_s;
        let fire_type = FireType::from_ratios(transition, self.active_ratio);
        let crowning = fire_type == FireType::Crowning;
        let final_ros = if crowning {
            crown_ros
        } else {
            surface.ros_ft_per_min
        };
        let cfb = crown_fraction_burned(
            surface.ros_ft_per_min,
            self.initiation_ros_ft_per_min,
            surface.ros_at_critical_open_wind_ft_per_min,
        );
        let (sr_ros, sr_i, sr_flame) = match fire_type {
            FireType::Surface | FireType::ConditionalCrown => (
                surface.ros_ft_per_min,
                surface.fireline_btu_per_ft_s,
                surface.flame_length_ft,
            ),
            FireType::Torching | FireType::Crowning => {
                let ros = if crowning {
                    crown_ros
                } else {
                    surface.ros_ft_per_min + cfb * (crown_ros - surface.ros_ft_per_min)
                };
                let load = canopy_load_lb_per_ft2(&self.canopy) * cfb;
                let i = ros * (self.heat_per_unit_area_btu_per_ft2 + load * CANOPY_HEAT_BTU_PER_LB)
                    / 60.0;
                (ros, i, crown_flame_length_ft(i))
            }
        };
        CrownFire {
            critical_surface_intensity_btu_per_ft_s: self.critical_surface_intensity_btu_per_ft_s,
            transition_ratio: transition,
            crown_ros_ft_per_min: crown_ros,
            critical_crown_ros_ft_per_min: self.critical_crown_ros_ft_per_min,
            active_ratio: self.active_ratio,
            fire_type,
            final_ros_ft_per_min: final_ros,
            crown_fireline_btu_per_ft_s: self.crown_fireline_btu_per_ft_s,
            crown_flame_length_ft: self.crown_flame_length_ft,
            crown_length_to_width: self.crown_length_to_width,
            crown_fraction_burned: cfb,
            sr_final_ros_ft_per_min: sr_ros,
            sr_final_fireline_btu_per_ft_s: sr_i,
            sr_final_flame_length_ft: sr_flame,
            critical_open_wind_ft_per_min: self.critical_open_wind_ft_per_min,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fire_type_follows_both_ratios() {
        assert_eq!(FireType::from_ratios(0.5, 0.5), FireType::Surface);
        assert_eq!(FireType::from_ratios(1.0, 0.5), FireType::Torching);
        assert_eq!(FireType::from_ratios(0.5, 1.0), FireType::ConditionalCrown);
        assert_eq!(FireType::from_ratios(2.0, 3.0), FireType::Crowning);
        assert_eq!(crown_fraction_burned(1.0, 2.0, 5.0), 0.0);
        assert_eq!(crown_fraction_burned(3.5, 2.0, 5.0), 0.5);
        assert_eq!(crown_fraction_burned(9.0, 2.0, 5.0), 1.0);
        // R'_SA at or below R'_init: none, as behave (not all).
        assert_eq!(crown_fraction_burned(9.0, 5.0, 4.0), 0.0);
        assert_eq!(crown_fraction_burned(9.0, 5.0, 5.0), 0.0);
        assert_eq!(crown_length_to_width(8.0), 2.0);
    }

    /// At the critical open wind the active crown fire runs exactly at R'_active.
    #[test]
    fn the_critical_open_wind_makes_the_crown_fire_active() {
        let m = Moisture::REFERENCE;
        for cbd in [0.05, 0.1, 0.2] {
            let o = critical_open_wind_ft_per_min(&m, cbd);
            let r = crown_ros_ft_per_min(&m, o);
            let want = critical_crown_ros_ft_per_min(cbd);
            assert!((r / want - 1.0).abs() < 1e-9, "cbd {cbd}: {r} vs {want}");
        }
    }
}
