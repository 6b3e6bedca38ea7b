//! Surface fire spread: Rothermel (1972) with Albini's (1976) corrections, as the BehavePlus core
//! (firelab/behave) computes it.
//!
//! Units are the model's own (feet, pounds, BTU, minutes) inside; results carry their units in
//! their names. Equations, with the symbols of Rothermel (1972):
//! - surface-area weights: `f_ij = σ_ij w_ij / ρ_p ÷ A_i` within dead (i = 0) and live (i = 1),
//!   `f_i = A_i / A_T`; net loads are weighted by Albini's size-sorted surface-area fractions;
//! - packing ratio `β = Σw / ρ_p / δ`, optimum `β_op = 3.348 σ^−0.8189`;
//! - reaction velocity `Γ' = Γ'max (β/β_op)^A exp(A(1 − β/β_op))`,
//!   `Γ'max = σ^1.5 / (495 + 0.0594 σ^1.5)`, `A = 133 σ^−0.7913`;
//! - moisture damping `η_M = 1 − 2.59 r + 5.11 r² − 3.52 r³` (r = M / M_x, capped at 1); live
//!   moisture of extinction `M_x,live = 2.9 W' (1 − M_f / M_x,dead) − 0.226`, at least `M_x,dead`;
//! - mineral damping `η_s = 0.174 S_e^−0.19` (S_e = 0.01), total mineral content 0.0555;
//! - propagating flux ratio `ξ = exp((0.792 + 0.681 σ^0.5)(β + 0.1)) / (192 + 0.2595 σ)`;
//! - heat sink `ρ_b Σ f_i Σ f_ij exp(−138/σ_ij) (250 + 1116 M_ij)`;
//! - wind factor `φ_w = C U^B (β/β_op)^−E`, `C = 7.47 exp(−0.133 σ^0.55)`, `B = 0.02526 σ^0.54`,
//!   `E = 0.715 exp(−3.59·10⁻⁴ σ)`; slope factor `φ_s = 5.275 β^−0.3 tan²θ`; the two are added as
//!   vectors (wind direction, upslope direction);
//! - effective wind from `φ_e`; length-to-width (Anderson 1983)
//!   `LW = 0.936 e^{0.1147 U} + 0.461 e^{−0.0692 U} − 0.397` (U in mph, capped at 8);
//! - Byram: fireline intensity `I_B = I_R (384/σ) R / 60`, flame length `0.45 I_B^0.46`.

use super::fuel_models::FuelModel;

/// Particle density, lb/ft³.
const PARTICLE_DENSITY: f64 = 32.0;
const TOTAL_MINERAL: f64 = 0.0555;
const EFFECTIVE_MINERAL: f64 = 0.01;
/// ft/min in one mph.
pub const FT_PER_MIN_PER_MPH: f64 = 88.0;
/// m/min in one ft/min.
pub const M_PER_FT: f64 = 0.3048;
/// ft/min in one chain per hour (66 ft / 60 min).
pub const FT_PER_MIN_PER_CH_PER_H: f64 = 66.0 / 60.0;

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

    fn by_class(&self) -> [f64; 5] {
        [
            self.one_hour,
            self.ten_hour,
            self.hundred_hour,
            self.live_herb,
            self.live_woody,
        ]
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

    /// Eccentricity of the fire ellipse.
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

/// Albini's size classes for weighting net loads by surface area: SAV ≥ 1200, 192, 96, 48, 16.
fn size_class(sav: f64) -> usize {
    [1200.0, 192.0, 96.0, 48.0, 16.0]
        .iter()
        .position(|&limit| sav >= limit)
        .unwrap_or(5)
}

/// Surface head fire in `fuel` with `moisture`, a midflame wind heading `wind_heading_from_upslope_rad`
/// (radians clockwise from upslope; 0 = blowing upslope) and a slope of `slope_fraction`
/// (rise over run: 0.3 = 30 %).
pub fn surface_fire(
    fuel: &FuelModel,
    moisture: &Moisture,
    midflame_wind_ft_per_min: f64,
    wind_heading_from_upslope_rad: f64,
    slope_fraction: f64,
) -> SurfaceFire {
    let m = moisture.by_class();
    // Classes 0..3 dead, 3..5 live.
    let cats = [0..3usize, 3..5usize];
    let load = |j: usize| fuel.load_lb_per_ft2(j);
    let sav = |j: usize| fuel.sav_per_ft[j];
    let area = |j: usize| sav(j) * load(j) / PARTICLE_DENSITY;
    let cat_area: Vec<f64> = cats.iter().map(|c| c.clone().map(area).sum()).collect();
    let total_area: f64 = cat_area.iter().sum();
    let f_cat: Vec<f64> = cat_area.iter().map(|a| a / total_area).collect();
    let f_in = |i: usize, j: usize| {
        if cat_area[i] > 0.0 {
            area(j) / cat_area[i]
        } else {
            0.0
        }
    };

    let mut net_load = [0.0; 2];
    let mut cat_moisture = [0.0; 2];
    let mut cat_sav = [0.0; 2];
    for (i, c) in cats.iter().enumerate() {
        let mut size_weights = [0.0; 6];
        for j in c.clone().filter(|&j| load(j) > 0.0) {
            size_weights[size_class(sav(j))] += f_in(i, j);
        }
        for j in c.clone().filter(|&j| load(j) > 0.0) {
            net_load[i] += size_weights[size_class(sav(j))] * load(j) * (1.0 - TOTAL_MINERAL);
            cat_moisture[i] += f_in(i, j) * m[j];
            cat_sav[i] += f_in(i, j) * sav(j);
        }
    }
    let sigma = f_cat[0] * cat_sav[0] + f_cat[1] * cat_sav[1];
    let total_load: f64 = (0..5).map(load).sum();
    let bulk_density = total_load / fuel.depth_ft;
    let beta = bulk_density / PARTICLE_DENSITY;
    let beta_op = 3.348 * sigma.powf(-0.8189);
    let ratio = beta / beta_op;

    // Live moisture of extinction from the fine dead and live loads.
    let dead_x = fuel.dead_extinction_moisture_pct / 100.0;
    let fine_dead: f64 = (0..3).map(|j| load(j) * (-138.0 / sav(j)).exp()).sum();
    let fine_live: f64 = (3..5).map(|j| load(j) * (-500.0 / sav(j)).exp()).sum();
    let live_x = if fine_live > 0.0 && fine_dead > 0.0 {
        let fine_dead_moisture: f64 = (0..3)
            .map(|j| load(j) * (-138.0 / sav(j)).exp() * m[j])
            .sum::<f64>()
            / fine_dead;
        (2.9 * (fine_dead / fine_live) * (1.0 - fine_dead_moisture / dead_x) - 0.226).max(dead_x)
    } else {
        dead_x
    };
    let damping = |moisture: f64, extinction: f64| {
        let r = (moisture / extinction).min(1.0);
        1.0 - 2.59 * r + 5.11 * r * r - 3.52 * r * r * r
    };
    let mineral_damping = (0.174 * EFFECTIVE_MINERAL.powf(-0.19)).min(1.0);

    let s15 = sigma.powf(1.5);
    let gamma_max = s15 / (495.0 + 0.0594 * s15);
    let a = 133.0 * sigma.powf(-0.7913);
    let gamma = gamma_max * ratio.powf(a) * (a * (1.0 - ratio)).exp();
    let extinction = [dead_x, live_x];
    let reaction_intensity: f64 = (0..2)
        .filter(|&i| cat_area[i] > 0.0)
        .map(|i| {
            net_load[i]
                * fuel.heat_content_btu_per_lb
                * damping(cat_moisture[i], extinction[i])
                * mineral_damping
        })
        .sum::<f64>()
        * gamma;

    let xi = ((0.792 + 0.681 * sigma.sqrt()) * (beta + 0.1)).exp() / (192.0 + 0.2595 * sigma);
    let heat_sink = bulk_density
        * cats
            .iter()
            .enumerate()
            .map(|(i, c)| {
                f_cat[i]
                    * c.clone()
                        .filter(|&j| load(j) > 0.0)
                        .map(|j| f_in(i, j) * (-138.0 / sav(j)).exp() * (250.0 + 1116.0 * m[j]))
                        .sum::<f64>()
            })
            .sum::<f64>();
    let no_wind_ros = reaction_intensity * xi / heat_sink;

    let c = 7.47 * (-0.133 * sigma.powf(0.55)).exp();
    let b = 0.02526 * sigma.powf(0.54);
    let e = 0.715 * (-3.59e-4 * sigma).exp();
    let phi_w = if midflame_wind_ft_per_min > 0.0 {
        c * midflame_wind_ft_per_min.powf(b) * ratio.powf(-e)
    } else {
        0.0
    };
    let phi_s = 5.275 * beta.powf(-0.3) * slope_fraction * slope_fraction;
    // Vector sum: slope along upslope (angle 0), wind along its heading.
    let (sx, sy) = (phi_s, 0.0);
    let (wx, wy) = (
        phi_w * wind_heading_from_upslope_rad.cos(),
        phi_w * wind_heading_from_upslope_rad.sin(),
    );
    let (px, py) = (sx + wx, sy + wy);
    let phi_e = px.hypot(py);
    let head_from_upslope_rad = if phi_e > 0.0 { py.atan2(px) } else { 0.0 };
    let head_ros = no_wind_ros * (1.0 + phi_e);
    let effective_wind_ft_per_min = if phi_e > 0.0 {
        (phi_e * ratio.powf(e) / c).powf(1.0 / b)
    } else {
        0.0
    };
    let effective_wind_mph = effective_wind_ft_per_min / FT_PER_MIN_PER_MPH;
    let length_to_width = (0.936 * (0.1147 * effective_wind_mph).exp()
        + 0.461 * (-0.0692 * effective_wind_mph).exp()
        - 0.397)
        .clamp(1.0, 8.0);
    let heat_per_area = reaction_intensity * 384.0 / sigma;
    let fireline_intensity = heat_per_area * head_ros / 60.0;
    SurfaceFire {
        no_wind_ros_ft_per_min: no_wind_ros,
        head_ros_ft_per_min: head_ros,
        head_from_upslope_rad,
        effective_wind_mph,
        length_to_width,
        reaction_intensity,
        fireline_intensity_btu_per_ft_s: fireline_intensity,
        flame_length_ft: 0.45 * fireline_intensity.powf(0.46),
    }
}
