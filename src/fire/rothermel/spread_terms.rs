//! The terms of Rothermel's spread equation that follow from the bed's characteristic values,
//! and what follows from the rate: the propagating flux, the wind and slope factors and the
//! length of their sum, the fire ellipse, the heat per unit area, Byram's intensity and flame
//! length. Units as in [`super`].

/// Propagating flux ratio `ξ = exp((0.792 + 0.681 σ^0.5)(β + 0.1)) / (192 + 0.2595 σ)`,
/// dimensionless (R72 eq 42).
pub(super) fn propagating_flux_ratio(sav_per_ft: f64, packing_ratio: f64) -> f64 {
    ((0.792 + 0.681 * sav_per_ft.sqrt()) * (packing_ratio + 0.1)).exp()
        / (192.0 + 0.2595 * sav_per_ft)
}

/// The wind factor's coefficients (C, B, E) of `φ_w = C U^B (β/β_op)^−E`: `C = 7.47
/// exp(−0.133 σ^0.55)`, `B = 0.02526 σ^0.54`, `E = 0.715 exp(−3.59·10⁻⁴ σ)` (R72 eqs 48–50).
pub(super) fn wind_coefficients(sav_per_ft: f64) -> (f64, f64, f64) {
    (
        7.47 * (-0.133 * sav_per_ft.powf(0.55)).exp(),
        0.02526 * sav_per_ft.powf(0.54),
        0.715 * (-3.59e-4 * sav_per_ft).exp(),
    )
}

/// Wind factor `φ_w = C U^B (β/β_op)^−E`, U the midflame wind in ft/min, dimensionless (R72 eq 47).
pub(super) fn wind_factor(
    sav_per_ft: f64,
    relative_packing: f64,
    midflame_wind_ft_per_min: f64,
) -> f64 {
    if midflame_wind_ft_per_min <= 0.0 {
        return 0.0;
    }
    let (c, b, e) = wind_coefficients(sav_per_ft);
    c * midflame_wind_ft_per_min.powf(b) * relative_packing.powf(-e)
}

/// Slope factor `φ_s = 5.275 β^−0.3 tan²θ`, `slope_fraction` = tan θ, dimensionless (R72 eq 51).
pub(super) fn slope_factor(packing_ratio: f64, slope_fraction: f64) -> f64 {
    5.275 * packing_ratio.powf(-0.3) * slope_fraction * slope_fraction
}

/// Length-to-width ratio of the fire ellipse `LW = 0.936 e^{0.1147 U} + 0.461 e^{−0.0692 U} −
/// 0.397`, U the effective wind in mph, within 1–8, dimensionless (Anderson 1983).
pub(super) fn length_to_width(effective_wind_mph: f64) -> f64 {
    (0.936 * (0.1147 * effective_wind_mph).exp() + 0.461 * (-0.0692 * effective_wind_mph).exp()
        - 0.397)
        .clamp(1.0, 8.0)
}

/// Heat per unit area `H_A = I_R t_r`, residence time `t_r = 384 / σ` min, BTU/ft² (Anderson 1969).
pub(super) fn heat_per_unit_area_btu_per_ft2(reaction_intensity: f64, sav_per_ft: f64) -> f64 {
    reaction_intensity * 384.0 / sav_per_ft
}

/// Byram's fireline intensity `I_B = H_A R / 60`, R in ft/min, BTU/ft/s (Byram 1959).
pub(super) fn fireline_intensity_btu_per_ft_s(heat_per_area: f64, ros_ft_per_min: f64) -> f64 {
    heat_per_area * ros_ft_per_min / 60.0
}

/// Byram's flame length `L = 0.45 I_B^0.46`, ft (Byram 1959).
pub(super) fn flame_length_ft(fireline_intensity_btu_per_ft_s: f64) -> f64 {
    0.45 * fireline_intensity_btu_per_ft_s.powf(0.46)
}

/// The length `φ_e = √(x² + y²)` of the combined wind and slope factor (x along upslope, y
/// across), as behave's vector addition finds it. Not `f64::hypot`: its guard against
/// overflow and underflow (factors are far from either) made it a quarter of a fire class's
/// cost, the plain root a fraction of that.
#[inline]
pub(super) fn factor_length(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}
