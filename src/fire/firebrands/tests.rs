//! The firebrand model's unit tests.

use super::*;

#[test]
fn the_pieces_at_known_points() {
    let (mu, sigma) = lognormal_from_moments(300.0, 250.0 * 300.0);
    let mean = (mu + sigma * sigma / 2.0).exp();
    assert!((mean - 300.0).abs() < 1e-9, "{mean}");
    let var = ((sigma * sigma).exp() - 1.0) * (2.0 * mu + sigma * sigma).exp();
    assert!((var - 75_000.0).abs() < 1e-6, "{var}");
    // Dry fuel on a hot day lights easily; wet fuel hardly ever.
    let dry = ignition_probability(30.0, 0.03);
    let wet = ignition_probability(10.0, 0.25);
    assert!(dry > 0.5 && dry <= 1.0, "{dry}");
    assert!(wet < 0.05, "{wet}");
    assert!((heat_of_preignition_cal_per_g(0.0, 0.0) - 144.512).abs() < 1e-12);
    let p = SpotParams::default();
    assert!((mean_jump_m(&p, 1000.0, 5.0) - 100.0).abs() < 1e-12);
    assert!((mean_jump_m(&p, 4000.0, 10.0) - 400.0).abs() < 1e-9);
    assert!((expected_firebrands(1.0, 50_000.0, 100.0) - 5.0).abs() < 1e-12);
    // Longer flames and stronger winds carry firebrands farther.
    let near = albini_max_distance_m(2.0, 5.0, 10.0);
    assert!(near > 0.0);
    assert!(albini_max_distance_m(6.0, 5.0, 10.0) > near);
    assert!(albini_max_distance_m(2.0, 10.0, 10.0) > near);
}

/// A search's terms, found once, give each class the very jumps its quantities give one by
/// one under that wind and weather (the mean jump, Albini's maximum, the ignition
/// probability), to the bit.
#[test]
fn terms_found_once_give_each_class_its_own_jumps() {
    let p = SpotParams::default();
    for (wind20_mps, fine_moisture) in [(0.7, 0.03), (4.0, 0.06), (8.0, 0.03), (17.0, 0.12)] {
        let brands = Firebrands {
            params: p,
            wind_heading_rad: 0.4,
            wind20_mps,
            fine_moisture,
            cell_area_m2: 900.0,
            seed: 1,
        };
        let terms = brands.terms();
        assert_eq!(terms.downwind, 0.4f64.sin_cos());
        for class in 0..12u32 {
            let lofting = Lofting {
                fireline_kw_per_m: 300.0 + 2_500.0 * f64::from(class),
                heat_per_area_kj_per_m2: 8_000.0 + 4_000.0 * f64::from(class % 4),
                flame_length_m: 0.5 + 1.5 * f64::from(class),
                cover_height_m: [0.6, 8.0, 25.0][class as usize % 3],
            };
            let Some(j) = brands.jumps_with(&terms, &lofting) else {
                panic!("class {class} under {wind20_mps} m/s lofts");
            };
            assert_eq!(
                j.max_m,
                albini_max_distance_m(lofting.flame_length_m, wind20_mps, lofting.cover_height_m)
            );
            assert_eq!(
                j.p_ignite,
                ignition_probability(p.temperature_c, fine_moisture)
            );
            let mean = mean_jump_m(&p, lofting.fireline_kw_per_m, wind20_mps);
            let by_hand = p.mean_jump_m
                * (lofting.fireline_kw_per_m / 1000.0).powf(p.intensity_exponent)
                * (wind20_mps / 5.0).powf(p.wind_exponent);
            assert_eq!(mean, by_hand);
            let (mu, sigma) = lognormal_from_moments(mean, p.jump_variance_to_mean_m * mean);
            assert_eq!(
                j.along,
                LogNormal::new(mu, sigma.max(1e-9)).expect("finite")
            );
        }
    }
}

/// The last few classes' jumps are every class's, whichever classes share a slot and in
/// whatever order they come; a class kept is not made again, and [`JumpsByClass::kept`] reads
/// what is kept (a class not yet made, or whose slot another took, is not).
#[test]
fn recent_jumps_are_every_class_jumps() {
    let brands = Firebrands {
        params: SpotParams::default(),
        wind_heading_rad: 1.0,
        wind20_mps: 8.0,
        fine_moisture: 0.04,
        cell_area_m2: 900.0,
        seed: 3,
    };
    let lofting = |class: u32| Lofting {
        fireline_kw_per_m: 2_000.0 + 1_500.0 * f64::from(class % 7),
        heat_per_area_kj_per_m2: 30_000.0,
        flame_length_m: 3.0 + f64::from(class % 5),
        cover_height_m: 12.0,
    };
    let (mut every, mut recent) = (JumpsByClass::default(), JumpsByClass::recent());
    let slots = RECENT_SLOTS as u32;
    assert_eq!(
        (every.kept(3), recent.kept(3)),
        (None, None),
        "none made yet"
    );
    for class in [3, 3 + slots, 3, 9, 700, 3 + 2 * slots, 9, 3 + slots] {
        let made = brands.jumps(&lofting(class));
        assert!(made.is_some());
        let make = || brands.jumps(&lofting(class));
        assert_eq!(recent.of(class, make), made, "class {class}");
        assert_eq!(every.of(class, make), made, "class {class}");
        assert_eq!(recent.kept(class), Some(made), "class {class}");
        assert_eq!(every.kept(class), Some(made), "class {class}");
    }
    // Class 3's slot holds 3 + slots now; every class's table keeps both.
    assert_eq!(recent.kept(3), None);
    assert_eq!(every.kept(3), Some(brands.jumps(&lofting(3))));
    assert_eq!(every.kept(701), None, "past the highest seen");
    // A class that lights none is kept as such.
    assert_eq!(every.of(40, || None), None);
    assert_eq!(every.kept(40), Some(None));
    let kept = brands.jumps(&lofting(9));
    assert_eq!(recent.of(9, || None), kept, "kept, not made again");
    assert_eq!(every.of(9, || None), kept);
}

/// The same seed and cell give the same landings; they lie downwind, and none beyond
/// Albini's maximum.
#[test]
fn landings_are_seeded_downwind_and_capped() {
    let brands = Firebrands {
        params: SpotParams::default(),
        wind_heading_rad: std::f64::consts::FRAC_PI_2, // towards the east
        wind20_mps: 8.0,
        fine_moisture: 0.04,
        cell_area_m2: 900.0,
        seed: 7,
    };
    let lofting = Lofting {
        fireline_kw_per_m: 20_000.0,
        heat_per_area_kj_per_m2: 60_000.0,
        flame_length_m: 15.0,
        cover_height_m: 15.0,
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    brands.landings(123, &lofting, &mut a);
    brands.landings(123, &lofting, &mut b);
    assert!(!a.is_empty());
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| x == y));
    let max_m = albini_max_distance_m(15.0, 8.0, 15.0);
    let mean_east = a.iter().map(|l| l.0).sum::<f64>() / a.len() as f64;
    assert!(mean_east > 0.0, "downwind is east");
    for &(e, s, delay) in &a {
        assert!(e > 0.0 && e <= max_m + 1e-9, "{e} beyond {max_m}");
        assert!(s.is_finite());
        assert!(delay >= 120.0);
    }
    let mut other = Vec::new();
    brands.landings(124, &lofting, &mut other);
    assert!(
        other.len() != a.len() || other.iter().zip(&a).any(|(x, y)| x != y),
        "another cell draws other firebrands"
    );
}
