//! Edge cases of behave that `../shared/reference` does not reach: fuel at or near its moisture
//! of extinction, and Scott & Reinhardt's crown fraction burned away from the threshold. Found by
//! comparing `fire-behavior` with behave on 3 000 random conditions (all 53 fuel models,
//! moisture, 20-ft wind and its direction, slope, canopy); these five rows were the ones that
//! then differed. The expected values were computed with firelab/behave d963287 through its
//! public API (`surface.updateSurfaceInputs` with `UseCrownRatio`, then
//! `doSurfaceRunInDirectionOfMaxSpread`; for the crown, `crown.updateCrownInputs`, then
//! `doCrownRunRothermel` and `doCrownRunScottAndReinhardt`), printed to 6 decimals.

use crate::behave::fire_behavior_json;

/// Relative error of `got` against behave's `want` (absolute below 1e-6).
fn off(got: f64, want: f64) -> f64 {
    if want.abs() < 1e-6 {
        (got - want).abs()
    } else {
        ((got - want) / want).abs()
    }
}

/// The flags every row gives, in the order of its first seven inputs.
const COMMON: [&str; 7] = [
    "--fuel-model",
    "--moisture",
    "--wind20-mph",
    "--wind-toward-deg-from-upslope",
    "--slope-percent",
    "--canopy-cover-pct",
    "--canopy-height-ft",
];

/// `fire-behavior --json` with each flag of `flags` given the row's value in the same place.
fn fire_behavior_with(flags: &[&str], values: &[&str]) -> serde_json::Value {
    assert_eq!(flags.len(), values.len());
    let args: Vec<&str> = flags
        .iter()
        .zip(values)
        .flat_map(|(f, v)| [*f, *v])
        .collect();
    fire_behavior_json(&args)
}

fn number(j: &serde_json::Value, key: &str) -> f64 {
    j[key].as_f64().unwrap_or_else(|| panic!("{key} in {j}"))
}

/// Surface rows: fuel, moisture (5 values, %), 20-ft wind (mph), wind toward (° from upslope),
/// slope (%), canopy cover (%), canopy height (ft), crown ratio; behave's head ROS (ch/h),
/// L/W and direction of maximum spread (° from upslope).
#[test]
fn fuel_at_or_near_extinction_spreads_as_in_behave() {
    type Row<'a> = ([&'a str; 8], f64, f64, f64);
    let rows: [Row; 2] = [
        // FM2 past its dead extinction (15 %): no fire, so no direction and a round one, however
        // strong the wind and steep the slope.
        (
            [
                "2",
                "24,25.6,27,121,173",
                "29.6",
                "254",
                "31.8",
                "89",
                "71",
                "0.43661971830985913",
            ],
            0.0,
            1.0,
            0.0,
        ),
        // TL6 just under its extinction (25 %) on a 71.5 % slope: behave caps the slope factor
        // at 0.9 I_R, which turns the head towards the wind and shortens the ellipse.
        (
            [
                "186",
                "24.8,29.4,32.7,44,193",
                "29.7",
                "281",
                "71.5",
                "21",
                "65",
                "0.9261538461538462",
            ],
            0.020524,
            1.849829,
            318.861154,
        ),
    ];
    for (inputs, ros, lw, dir) in rows {
        let fm = inputs[0];
        let j = fire_behavior_with(&[&COMMON[..], &["--crown-ratio"]].concat(), &inputs);
        let got = (
            number(&j, "ros_ch_per_h"),
            number(&j, "length_to_width"),
            number(&j, "direction_of_max_spread_deg_from_upslope"),
        );
        println!("FM {fm}: {got:?}, behave ({ros}, {lw}, {dir})");
        assert!(
            off(got.0, ros) < 0.01 && off(got.1, lw) < 0.01,
            "FM {fm}: {got:?}"
        );
        assert!((got.2 - dir).abs() < 0.01, "FM {fm}: direction {}", got.2);
    }
}

/// Crown rows: fuel, moisture, 20-ft wind, wind toward, slope, cover, canopy height, base height
/// (ft), bulk density (kg/m³), foliar moisture (%); behave's fire type, Rothermel crown ROS,
/// Scott & Reinhardt final ROS (ch/h), crown fraction burned and O'active (mph; none: no wind
/// makes the crown fire active).
#[test]
fn crown_fraction_burned_and_open_wind_as_in_behave() {
    type Row<'a> = ([&'a str; 10], &'a str, f64, f64, f64, Option<f64>);
    let rows: [Row; 3] = [
        // Torching just past the transition: the small fraction moves with I'_0's conversion.
        (
            [
                "108",
                "22.4,26.2,27.6,73,199",
                "24.8",
                "234",
                "0",
                "49",
                "106",
                "23.1",
                "0.363",
                "79",
            ],
            "torching",
            8.925628,
            21.200972,
            0.033751,
            Some(51.302743),
        ),
        // Crowning where the surface ROS at O'active is below R'_init: behave's fraction is 0.
        (
            [
                "13",
                "2,6.9,9.9,88,176",
                "29.9",
                "52",
                "7.3",
                "9",
                "110",
                "48.1",
                "0.284",
                "146",
            ],
            "crowning",
            75.419837,
            75.419837,
            0.0,
            Some(15.776507),
        ),
        // Neither the surface fuel nor fuel model 10 burns at this moisture: a surface fire of
        // rate 0, and no open wind (behave's is infinite), not an error.
        (
            [
                "104",
                "24.8,28.6,30.6,75,184",
                "6.7",
                "272",
                "57.4",
                "27",
                "81",
                "50.4",
                "0.151",
                "76",
            ],
            "surface",
            0.0,
            0.0,
            0.0,
            None,
        ),
    ];
    for (inputs, fire_type, crown_ros, final_ros, cfb, open_wind) in rows {
        let fm = inputs[0];
        let crown = [
            "--canopy-base-height-ft",
            "--canopy-bulk-density-kg-m3",
            "--foliar-moisture-pct",
        ];
        let j = fire_behavior_with(&[&COMMON[..], &crown].concat(), &inputs);
        println!("FM {fm}: {j}");
        assert_eq!(j["fire_type"], fire_type, "FM {fm}");
        assert!(
            off(number(&j, "crown_ros_ch_per_h"), crown_ros) < 0.01,
            "FM {fm}"
        );
        assert!(
            off(number(&j, "final_ros_ch_per_h"), final_ros) < 0.01,
            "FM {fm}"
        );
        assert!(
            off(number(&j, "crown_fraction_burned"), cfb) < 0.01,
            "FM {fm}"
        );
        match open_wind {
            Some(mph) => assert!(off(number(&j, "critical_open_wind_mph"), mph) < 0.01),
            None => assert!(j["critical_open_wind_mph"].is_null(), "FM {fm}: {j}"),
        }
    }
}
