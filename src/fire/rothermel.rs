//! Surface fire spread: Rothermel (1972) with Albini's (1976) corrections, as the BehavePlus core
//! (firelab/behave) computes it.
//!
//! One small function per quantity, each with its source and units on its doc line. Units are
//! the model's own inside (ft, lb, BTU, min; [`crate::units`] converts); results carry their units
//! in their names. Symbols are Rothermel's: σ surface-area-to-volume ratio, β packing ratio,
//! w load, M moisture, δ depth. "R72 eq N" is Rothermel (1972), Res. Pap. INT-115; "A76" is
//! Albini (1976), Gen. Tech. Rep. INT-30; Andrews (2018), RMRS-GTR-371, restates both.
//!
//! Fuel particles come in five classes, the dead 1-h, 10-h and 100-h (category 0) and the live
//! herbaceous and woody (category 1).

use super::fuel_models::FuelModel;
use crate::units::{FT_PER_MIN_PER_CH_PER_H, FT_PER_MIN_PER_MPH, M_PER_FT};
use spread_terms::{
    factor_length, fireline_intensity_btu_per_ft_s, flame_length_ft,
    heat_per_unit_area_btu_per_ft2, length_to_width, propagating_flux_ratio, slope_factor,
    wind_coefficients, wind_factor,
};

/// Oven-dry particle density ρ_p, lb/ft³ (R72, all standard models).
const PARTICLE_DENSITY_LB_PER_FT3: f64 = 32.0;
/// Total mineral content S_T, fraction (R72, all standard models).
const TOTAL_MINERAL: f64 = 0.0555;
/// Effective (silica-free) mineral content S_e, fraction (R72, all standard models).
const EFFECTIVE_MINERAL: f64 = 0.01;
/// One fuel particle class of the bed: its load, σ, moisture and category (0 dead, 1 live).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Particle {
    load_lb_per_ft2: f64,
    sav_per_ft: f64,
    moisture: f64,
    category: usize,
}

/// The share of the live herbaceous load that has cured, moving to the dead category: all of it
/// below 30 % moisture, none above 120 %, `1.333 − 1.11 M_h` between (Scott & Burgan 2005 eq. 1,
/// with the constants BehavePlus uses), fraction.
fn cured_fraction(herb_moisture: f64) -> f64 {
    if herb_moisture < 0.30 {
        1.0
    } else if herb_moisture <= 1.20 {
        1.333 - 1.11 * herb_moisture
    } else {
        0.0
    }
}

/// The bed's six particle classes: dead 1-h, 10-h, 100-h and cured herbaceous (the 1-h moisture,
/// the herb's σ), live herbaceous and woody. Static models keep all their herbaceous load live.
fn particles(fuel: &FuelModel, moisture: &Moisture) -> [Particle; 6] {
    let load = |j: usize| fuel.load_lb_per_ft2(j);
    let sav = |j: usize| fuel.sav_per_ft[j];
    let cured = if fuel.dynamic {
        cured_fraction(moisture.live_herb)
    } else {
        0.0
    };
    let p = |load_lb_per_ft2, sav_per_ft, moisture, category| Particle {
        load_lb_per_ft2,
        sav_per_ft,
        moisture,
        category,
    };
    [
        p(load(0), sav(0), moisture.one_hour, 0),
        p(load(1), sav(1), moisture.ten_hour, 0),
        p(load(2), sav(2), moisture.hundred_hour, 0),
        p(load(3) * cured, sav(3), moisture.one_hour, 0),
        p(load(3) * (1.0 - cured), sav(3), moisture.live_herb, 1),
        p(load(4), sav(4), moisture.live_woody, 1),
    ]
}

/// Fuel moisture as fractions (0.06 = 6 %).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moisture {
    pub one_hour: f64,
    pub ten_hour: f64,
    pub hundred_hour: f64,
    pub live_herb: f64,
    pub live_woody: f64,
}

impl Moisture {
    /// The reference set: 6, 7, 8, 60, 90 %.
    pub const REFERENCE: Moisture = Moisture {
        one_hour: 0.06,
        ten_hour: 0.07,
        hundred_hour: 0.08,
        live_herb: 0.60,
        live_woody: 0.90,
    };

    /// From percentages in the order scenarios and the command line give them: 1-h, 10-h,
    /// 100-h dead, live herbaceous, live woody.
    pub fn from_pct([one_hour, ten_hour, hundred_hour, live_herb, live_woody]: [f64; 5]) -> Self {
        Moisture {
            one_hour: one_hour / 100.0,
            ten_hour: ten_hour / 100.0,
            hundred_hour: hundred_hour / 100.0,
            live_herb: live_herb / 100.0,
            live_woody: live_woody / 100.0,
        }
    }
}

/// The spread of a surface head fire.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceFire {
    /// Rate of spread with neither wind nor slope, ft/min.
    pub no_wind_ros_ft_per_min: f64,
    /// Head fire rate of spread, ft/min.
    pub head_ros_ft_per_min: f64,
    /// Direction of the head fire, radians clockwise from the upslope direction.
    pub head_from_upslope_rad: f64,
    pub effective_wind_mph: f64,
    pub length_to_width: f64,
    /// Reaction intensity, BTU/ft²/min.
    pub reaction_intensity: f64,
    /// Heat per unit area, BTU/ft².
    pub heat_per_unit_area_btu_per_ft2: f64,
    /// Byram's fireline intensity, BTU/ft/s.
    pub fireline_intensity_btu_per_ft_s: f64,
    pub flame_length_ft: f64,
}

impl SurfaceFire {
    pub fn head_ros_m_per_min(&self) -> f64 {
        self.head_ros_ft_per_min * M_PER_FT
    }

    pub fn head_ros_ch_per_h(&self) -> f64 {
        self.head_ros_ft_per_min / FT_PER_MIN_PER_CH_PER_H
    }

    /// Eccentricity of the fire ellipse, `e = √(LW² − 1) / LW`.
    pub fn eccentricity(&self) -> f64 {
        let lw = self.length_to_width;
        (lw * lw - 1.0).max(0.0).sqrt() / lw
    }

    /// Rate of spread at `angle_rad` from the head direction, ft/min:
    /// `R(ψ) = R (1 − e) / (1 − e cos ψ)`.
    pub fn ros_at_ft_per_min(&self, angle_rad: f64) -> f64 {
        let e = self.eccentricity();
        self.head_ros_ft_per_min * (1.0 - e) / (1.0 - e * angle_rad.cos())
    }
}

// ---- The fuel bed ----------------------------------------------------------------------------

/// Mean surface area of a class per unit of bed area, `A_ij = σ_ij w_ij / ρ_p`, ft²/ft² (R72).
fn surface_area(sav_per_ft: f64, load_lb_per_ft2: f64) -> f64 {
    sav_per_ft * load_lb_per_ft2 / PARTICLE_DENSITY_LB_PER_FT3
}

/// Oven-dry bulk density `ρ_b = w_0 / δ`, lb/ft³ (R72 eq 40).
fn bulk_density_lb_per_ft3(total_load_lb_per_ft2: f64, depth_ft: f64) -> f64 {
    total_load_lb_per_ft2 / depth_ft
}

/// Packing ratio `β = ρ_b / ρ_p`, dimensionless (R72 eq 31).
fn packing_ratio(bulk_density_lb_per_ft3: f64) -> f64 {
    bulk_density_lb_per_ft3 / PARTICLE_DENSITY_LB_PER_FT3
}

/// Optimum packing ratio `β_op = 3.348 σ^−0.8189`, dimensionless (R72 eq 37).
fn optimum_packing_ratio(sav_per_ft: f64) -> f64 {
    3.348 * sav_per_ft.powf(-0.8189)
}

/// Albini's size class for weighting net loads by surface area: σ ≥ 1200, 192, 96, 48, 16
/// ft⁻¹, or smaller (A76).
fn size_class(sav_per_ft: f64) -> usize {
    [1200.0, 192.0, 96.0, 48.0, 16.0]
        .iter()
        .position(|&limit| sav_per_ft >= limit)
        .unwrap_or(5)
}

/// Net (mineral-free) load `w_n = w_0 (1 − S_T)`, lb/ft² (R72; A76 weights it by size class).
fn net_load_lb_per_ft2(load_lb_per_ft2: f64) -> f64 {
    load_lb_per_ft2 * (1.0 - TOTAL_MINERAL)
}

/// Effective heating number `ε = exp(−138 / σ)`, dimensionless (R72 eq 14).
fn effective_heating_number(sav_per_ft: f64) -> f64 {
    (-138.0 / sav_per_ft).exp()
}

/// Heat of pre-ignition `Q_ig = 250 + 1116 M_f`, BTU/lb (R72 eq 12).
fn heat_of_preignition_btu_per_lb(moisture: f64) -> f64 {
    250.0 + 1116.0 * moisture
}

// ---- Reaction intensity ----------------------------------------------------------------------

/// Maximum reaction velocity `Γ'_max = σ^1.5 / (495 + 0.0594 σ^1.5)`, min⁻¹ (R72 eq 36).
fn max_reaction_velocity_per_min(sav_per_ft: f64) -> f64 {
    let s15 = sav_per_ft.powf(1.5);
    s15 / (495.0 + 0.0594 * s15)
}

/// Exponent `A = 133 σ^−0.7913` of the optimum reaction velocity, dimensionless (A76, replacing
/// R72 eq 39).
fn reaction_velocity_exponent(sav_per_ft: f64) -> f64 {
    133.0 * sav_per_ft.powf(-0.7913)
}

/// Optimum reaction velocity `Γ' = Γ'_max (β/β_op)^A exp(A (1 − β/β_op))`, min⁻¹ (R72 eq 38).
fn optimum_reaction_velocity_per_min(sav_per_ft: f64, relative_packing: f64) -> f64 {
    let a = reaction_velocity_exponent(sav_per_ft);
    max_reaction_velocity_per_min(sav_per_ft)
        * relative_packing.powf(a)
        * (a * (1.0 - relative_packing)).exp()
}

/// Moisture damping `η_M = 1 − 2.59 r + 5.11 r² − 3.52 r³`, r = M_f / M_x, exactly 0 from r = 1
/// on (the cubic leaves a residue there), dimensionless (R72 eq 29, as behave).
fn moisture_damping(moisture: f64, extinction_moisture: f64) -> f64 {
    if moisture >= extinction_moisture {
        return 0.0;
    }
    let r = moisture / extinction_moisture;
    1.0 - 2.59 * r + 5.11 * r * r - 3.52 * r * r * r
}

/// Mineral damping `η_s = 0.174 S_e^−0.19`, at most 1, dimensionless (R72 eq 30).
fn mineral_damping() -> f64 {
    (0.174 * EFFECTIVE_MINERAL.powf(-0.19)).min(1.0)
}

/// Live fuel moisture of extinction `M_x,live = 2.9 W (1 − M_f,dead / M_x,dead) − 0.226`, at least
/// `M_x,dead`, fraction, where W is the ratio of fine dead to fine live load, each weighted by
/// `exp(−138/σ)` (dead) or `exp(−500/σ)` (live), and `M_f,dead` the fine dead moisture weighted
/// the same way (A76, as behave computes it; cured herbage counts as dead).
fn live_extinction_moisture(dead_extinction: f64, particles: &[Particle]) -> f64 {
    let in_cat = |c: usize| particles.iter().filter(move |p| p.category == c);
    let fine_dead_weight =
        |p: &Particle| p.load_lb_per_ft2 * effective_heating_number(p.sav_per_ft);
    let fine_dead: f64 = in_cat(0).map(fine_dead_weight).sum();
    let fine_live: f64 = in_cat(1)
        .map(|p| p.load_lb_per_ft2 * (-500.0 / p.sav_per_ft).exp())
        .sum();
    if !(fine_live > 0.0 && fine_dead > 0.0) {
        return dead_extinction;
    }
    let fine_dead_moisture: f64 = in_cat(0)
        .map(|p| fine_dead_weight(p) * p.moisture)
        .sum::<f64>()
        / fine_dead;
    (2.9 * (fine_dead / fine_live) * (1.0 - fine_dead_moisture / dead_extinction) - 0.226)
        .max(dead_extinction)
}

/// The characteristic values of a fuel bed with its moisture: what the spread equations need.
/// Made once per fuel and moisture ([`prepare_bed`]) where many fires share them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bed {
    /// Characteristic σ, surface-area weighted over categories, ft⁻¹ (R72).
    sav_per_ft: f64,
    packing_ratio: f64,
    bulk_density_lb_per_ft3: f64,
    /// Reaction intensity `I_R = Γ' Σ_i w_n,i h η_M,i η_s`, BTU/ft²/min (R72 eq 27, per
    /// category as A76).
    reaction_intensity: f64,
    /// The heat sink `ρ_b Σ_i f_i Σ_j f_ij ε_ij Q_ig,ij`, BTU/ft³ (R72's denominator of eq 52).
    heat_sink_btu_per_ft3: f64,
    // What every fire on this bed shares, so that a fire costs a few powers (a map asks for
    // one per cell):
    /// `R_0 = I_R ξ / (ρ_b ε Q_ig)`, ft/min (R72 eq 52 with φ_w = φ_s = 0).
    no_wind_ros_ft_per_min: f64,
    /// `C (β/β_op)^−E` of `φ_w = C (β/β_op)^−E U^B` (R72 eq 47): φ_w at 1 ft/min.
    wind_k: f64,
    /// `B` of the same.
    wind_b: f64,
    /// `5.275 β^−0.3` of `φ_s = 5.275 β^−0.3 tan²θ` (R72 eq 51): φ_s at tan θ = 1.
    slope_k: f64,
    heat_per_unit_area_btu_per_ft2: f64,
}

/// The wind's heading clockwise from upslope as its sine and cosine: found once for the fires
/// of one cell (its surface fire, and the one at the crown fire's O'active wind).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindFromUpslope {
    sin: f64,
    cos: f64,
}

impl WindFromUpslope {
    pub fn of_rad(heading_from_upslope_rad: f64) -> Self {
        let (sin, cos) = heading_from_upslope_rad.sin_cos();
        Self { sin, cos }
    }
}

/// A surface head fire as [`Bed::head_fire_with`] finds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadFire {
    /// The combined wind and slope factor (along upslope, across it); `φ_e` its length.
    pub factor: (f64, f64),
    pub phi_e: f64,
    pub ros_ft_per_min: f64,
    pub effective_wind_mph: f64,
    pub length_to_width: f64,
    /// Byram's fireline intensity, BTU/ft/s.
    pub fireline_btu_per_ft_s: f64,
}

impl HeadFire {
    /// The head's direction, radians clockwise from upslope (0 where wind and slope cancel).
    pub fn from_upslope_rad(&self) -> f64 {
        let (along, across) = self.factor;
        if self.phi_e > 0.0 {
            across.atan2(along)
        } else {
            0.0
        }
    }

    /// Byram's flame length, ft.
    pub fn flame_length_ft(&self) -> f64 {
        flame_length_ft(self.fireline_btu_per_ft_s)
    }
}

impl Bed {
    /// Whether a fire on this bed spreads at all: wind and slope only multiply `R_0`.
    pub fn spreads(&self) -> bool {
        self.no_wind_ros_ft_per_min > 0.0
    }

    /// Heat per unit area `H_A`, BTU/ft²: the same for every fire on this bed.
    pub fn heat_per_area_btu_per_ft2(&self) -> f64 {
        self.heat_per_unit_area_btu_per_ft2
    }

    /// The wind factor `φ_w = C (β/β_op)^−E U^B` at a midflame wind, ft/min (R72 eq 47).
    #[inline]
    pub fn wind_factor(&self, midflame_wind_ft_per_min: f64) -> f64 {
        if midflame_wind_ft_per_min > 0.0 {
            self.wind_k * midflame_wind_ft_per_min.powf(self.wind_b)
        } else {
            0.0
        }
    }

    /// The sum of the wind factor `phi_w` and the slope factor as a vector (along upslope,
    /// across it).
    #[inline]
    fn factor_vector(&self, phi_w: f64, wind: WindFromUpslope, slope_fraction: f64) -> (f64, f64) {
        // φ_s at most 0.9 I_R (BTU/ft²/min), as behave limits it with or without the wind limit.
        let phi_s =
            (self.slope_k * slope_fraction * slope_fraction).min(0.9 * self.reaction_intensity);
        (phi_s + phi_w * wind.cos, phi_w * wind.sin)
    }

    /// The effective wind for a combined factor: `U_e = (φ_e / (C (β/β_op)^−E))^(1/B)`,
    /// ft/min (R72 eq 47 solved for U, as A76 and behave do).
    #[inline]
    fn effective_wind_ft_per_min(&self, phi_e: f64) -> f64 {
        if phi_e <= 0.0 {
            return 0.0;
        }
        (phi_e / self.wind_k).powf(1.0 / self.wind_b)
    }

    /// The head fire's rate alone, ft/min, with the wind factor `phi_w` known: what
    /// [`surface_fire_with`] gives as `head_ros_ft_per_min`, for when nothing else is wanted.
    #[inline]
    pub fn head_ros_with_ft_per_min(
        &self,
        phi_w: f64,
        wind: WindFromUpslope,
        slope_fraction: f64,
    ) -> f64 {
        let (px, py) = self.factor_vector(phi_w, wind, slope_fraction);
        self.no_wind_ros_ft_per_min * (1.0 + factor_length(px, py))
    }

    /// The head fire for the wind factor `phi_w`: wind and slope add as vectors (Rothermel 1983;
    /// behave's direction of maximum spread). [`surface_fire_with`] but for the direction as an
    /// angle and the flame length, which the search needs of no class (an `atan2`, a power).
    #[inline]
    pub fn head_fire_with(
        &self,
        phi_w: f64,
        wind: WindFromUpslope,
        slope_fraction: f64,
    ) -> HeadFire {
        // A bed that does not burn has no wind or slope effect: no direction, a round fire (behave).
        let factor = if self.spreads() {
            self.factor_vector(phi_w, wind, slope_fraction)
        } else {
            (0.0, 0.0)
        };
        let phi_e = factor_length(factor.0, factor.1);
        let ros = self.no_wind_ros_ft_per_min * (1.0 + phi_e); // R = R_0 (1 + φ_e) (R72 eq 52)
        let effective_wind_mph = self.effective_wind_ft_per_min(phi_e) / FT_PER_MIN_PER_MPH;
        let heat_per_area = self.heat_per_unit_area_btu_per_ft2;
        HeadFire {
            factor,
            phi_e,
            ros_ft_per_min: ros,
            effective_wind_mph,
            length_to_width: length_to_width(effective_wind_mph),
            fireline_btu_per_ft_s: fireline_intensity_btu_per_ft_s(heat_per_area, ros),
        }
    }
}

fn bed(fuel: &FuelModel, moisture: &Moisture) -> Bed {
    let all = particles(fuel, moisture);
    // Only classes with fuel take part (their weights would be zero anyway).
    let present: Vec<Particle> = all
        .into_iter()
        .filter(|p| p.load_lb_per_ft2 > 0.0)
        .collect();
    let area = |p: &Particle| surface_area(p.sav_per_ft, p.load_lb_per_ft2);
    let mut cat_area = [0.0; 2];
    for p in &present {
        cat_area[p.category] += area(p);
    }
    let total_area: f64 = cat_area.iter().sum();
    // Weighting factors: f_i = A_i / A_T, f_ij = A_ij / A_i (R72).
    let f_cat = cat_area.map(|a| a / total_area);
    let f_in = |p: &Particle| area(p) / cat_area[p.category];
    let mut net_load = [0.0; 2];
    let mut cat_moisture = [0.0; 2];
    let mut cat_sav = [0.0; 2];
    let mut size_weights = [[0.0; 6]; 2];
    for p in &present {
        size_weights[p.category][size_class(p.sav_per_ft)] += f_in(p);
    }
    for p in &present {
        let i = p.category;
        net_load[i] +=
            size_weights[i][size_class(p.sav_per_ft)] * net_load_lb_per_ft2(p.load_lb_per_ft2);
        cat_moisture[i] += f_in(p) * p.moisture;
        cat_sav[i] += f_in(p) * p.sav_per_ft;
    }
    let sigma = f_cat[0] * cat_sav[0] + f_cat[1] * cat_sav[1];
    let total_load: f64 = present.iter().map(|p| p.load_lb_per_ft2).sum();
    let bulk_density = bulk_density_lb_per_ft3(total_load, fuel.depth_ft);
    let beta = packing_ratio(bulk_density);
    let relative_packing = beta / optimum_packing_ratio(sigma);
    let dead_extinction = fuel.dead_extinction_moisture_pct / 100.0;
    let extinction = [
        dead_extinction,
        live_extinction_moisture(dead_extinction, &present),
    ];
    let reaction_intensity = (0..2)
        .filter(|&i| cat_area[i] > 0.0)
        .map(|i| {
            net_load[i]
                * fuel.heat_content_btu_per_lb
                * moisture_damping(cat_moisture[i], extinction[i])
                * mineral_damping()
        })
        .sum::<f64>()
        * optimum_reaction_velocity_per_min(sigma, relative_packing);
    let heat_sink = bulk_density
        * present
            .iter()
            .map(|p| {
                f_cat[p.category]
                    * f_in(p)
                    * effective_heating_number(p.sav_per_ft)
                    * heat_of_preignition_btu_per_lb(p.moisture)
            })
            .sum::<f64>();
    Bed {
        sav_per_ft: sigma,
        packing_ratio: beta,
        bulk_density_lb_per_ft3: bulk_density,
        reaction_intensity,
        heat_sink_btu_per_ft3: heat_sink,
        no_wind_ros_ft_per_min: reaction_intensity * propagating_flux_ratio(sigma, beta)
            / heat_sink,
        wind_k: wind_factor(sigma, relative_packing, 1.0),
        wind_b: wind_coefficients(sigma).1,
        slope_k: slope_factor(beta, 1.0),
        heat_per_unit_area_btu_per_ft2: heat_per_unit_area_btu_per_ft2(reaction_intensity, sigma),
    }
}

/// The midflame wind, ft/min, at which a head fire in `fuel` with `moisture` on flat ground
/// spreads at `ros_ft_per_min` (`φ_w = R / R_0 − 1`, then R72 eq 47 solved for U); 0 when that
/// is no faster than with no wind.
pub fn midflame_wind_for_ros_ft_per_min(
    fuel: &FuelModel,
    moisture: &Moisture,
    ros_ft_per_min: f64,
) -> f64 {
    let bed = bed(fuel, moisture);
    bed.effective_wind_ft_per_min(ros_ft_per_min / bed.no_wind_ros_ft_per_min - 1.0)
}

/// The fuel bed of `fuel` with `moisture`, for [`surface_fire_on`].
pub fn prepare_bed(fuel: &FuelModel, moisture: &Moisture) -> Bed {
    bed(fuel, moisture)
}

/// Surface head fire in `fuel` with `moisture`, a midflame wind heading
/// `wind_heading_from_upslope_rad` (radians clockwise from upslope; 0 = blowing upslope) and a
/// slope of `slope_fraction` (rise over run: 0.3 = 30 %).
pub fn surface_fire(
    fuel: &FuelModel,
    moisture: &Moisture,
    midflame_wind_ft_per_min: f64,
    wind_heading_from_upslope_rad: f64,
    slope_fraction: f64,
) -> SurfaceFire {
    surface_fire_on(
        &bed(fuel, moisture),
        midflame_wind_ft_per_min,
        wind_heading_from_upslope_rad,
        slope_fraction,
    )
}

/// [`surface_fire`] on a bed already prepared.
pub fn surface_fire_on(
    bed: &Bed,
    midflame_wind_ft_per_min: f64,
    wind_heading_from_upslope_rad: f64,
    slope_fraction: f64,
) -> SurfaceFire {
    surface_fire_with(
        bed,
        bed.wind_factor(midflame_wind_ft_per_min),
        WindFromUpslope::of_rad(wind_heading_from_upslope_rad),
        slope_fraction,
    )
}

/// [`surface_fire_on`] with the bed's wind factor at the midflame wind, `phi_w`, known.
pub fn surface_fire_with(
    bed: &Bed,
    phi_w: f64,
    wind: WindFromUpslope,
    slope_fraction: f64,
) -> SurfaceFire {
    debug_assert!(bed.bulk_density_lb_per_ft3 > 0.0);
    let head = bed.head_fire_with(phi_w, wind, slope_fraction);
    SurfaceFire {
        no_wind_ros_ft_per_min: bed.no_wind_ros_ft_per_min,
        head_ros_ft_per_min: head.ros_ft_per_min,
        head_from_upslope_rad: head.from_upslope_rad(),
        effective_wind_mph: head.effective_wind_mph,
        length_to_width: head.length_to_width,
        reaction_intensity: bed.reaction_intensity,
        heat_per_unit_area_btu_per_ft2: bed.heat_per_unit_area_btu_per_ft2,
        fireline_intensity_btu_per_ft_s: head.fireline_btu_per_ft_s,
        flame_length_ft: head.flame_length_ft(),
    }
}

mod spread_terms;
#[cfg(test)]
mod tests;
