//! The quantities of [`super`] at points where their values are known.

use std::f64::consts::FRAC_PI_2;

use super::*;

#[test]
fn quantities_at_known_points() {
    // β = β_op gives Γ' = Γ'_max.
    let s = 2000.0;
    assert!(
        (optimum_reaction_velocity_per_min(s, 1.0) - max_reaction_velocity_per_min(s)).abs()
            < 1e-12
    );
    // Dry fuel is undamped; at extinction it is fully damped.
    assert_eq!(moisture_damping(0.0, 0.25), 1.0);
    assert_eq!(moisture_damping(0.25, 0.25), 0.0);
    assert_eq!(moisture_damping(0.5, 0.25), 0.0, "none past extinction");
    // No wind means no wind factor and no effective wind; a still fire is a circle.
    assert_eq!(wind_factor(s, 0.5, 0.0), 0.0);
    let bed = bed(
        crate::fire::fuel_models::standard(1).expect("fm1"),
        &Moisture::REFERENCE,
    );
    assert_eq!(bed.effective_wind_ft_per_min(0.0), 0.0);
    assert_eq!(length_to_width(0.0), 1.0);
    // The effective wind inverts the wind factor, and the bed's factors are R72's.
    let rp = bed.packing_ratio / optimum_packing_ratio(bed.sav_per_ft);
    let phi = wind_factor(bed.sav_per_ft, rp, 300.0);
    assert!((bed.effective_wind_ft_per_min(phi) - 300.0).abs() < 1e-9);
    let head = bed.head_fire_with(bed.wind_factor(300.0), WindFromUpslope::of_rad(0.0), 0.2);
    let phi_s = slope_factor(bed.packing_ratio, 0.2);
    let phi_e = head.phi_e;
    assert!((phi_e - (phi + phi_s)).abs() < 1e-12 * phi_e && head.from_upslope_rad() == 0.0);
    // Across the slope the head turns between the two; the unit vector is the angle's.
    let across = bed.head_fire_with(phi, WindFromUpslope::of_rad(FRAC_PI_2), 0.2);
    let angle = across.from_upslope_rad();
    assert!(angle > 0.0 && angle < FRAC_PI_2, "{angle}");
    let (ux, uy) = (
        across.factor.0 / across.phi_e,
        across.factor.1 / across.phi_e,
    );
    assert!((ux - angle.cos()).abs() < 1e-12 && (uy - angle.sin()).abs() < 1e-12);
    assert_eq!(slope_factor(0.01, 0.0), 0.0);
    assert!((heat_of_preignition_btu_per_lb(0.1) - 361.6).abs() < 1e-12);
}
