//! Surface fire against behave's tables in ../shared/reference: the 13, the 40, winds across
//! the slope and 20-ft winds through the wind adjustment factor, in the library and the command.

use std::path::Path;
use std::process::Command;

use emberpath::fire::fuel_models;
use emberpath::fire::rothermel::{Moisture, surface_fire};
use emberpath::units::FT_PER_MIN_PER_MPH;

pub(crate) fn reference_rows() -> Option<Vec<Vec<f64>>> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/reference/behave_surface_ros.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        assert!(
            std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
            "{} is missing and EMBERPATH_REQUIRE_DATA=1",
            path.display()
        );
        println!("skipped: {} not found", path.display());
        return None;
    };
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("fm,midflame_mph,slope_pct,ros_ch_per_h,ros_m_per_min,LW,flame_ft")
    );
    Some(
        lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
            .collect(),
    )
}

pub(crate) fn close(ours: f64, theirs: f64) -> bool {
    (ours / theirs - 1.0).abs() <= 0.01
}

/// Every row of the behave reference within 1 %: head ROS (ch/h and m/min), LW and flame length.
#[test]
fn surface_fire_matches_behave_within_one_percent() {
    let Some(rows) = reference_rows() else { return };
    assert_eq!(rows.len(), 52, "13 fuel models × 2 winds × 2 slopes");
    let mut worst = 0.0f64;
    for r in &rows {
        let fuel = fuel_models::standard(r[0] as u8).expect("fuel model 1-13");
        let fire = surface_fire(
            fuel,
            &Moisture::REFERENCE,
            r[1] * FT_PER_MIN_PER_MPH,
            0.0,
            r[2] / 100.0,
        );
        let pairs = [
            (fire.head_ros_ch_per_h(), r[3]),
            (fire.head_ros_m_per_min(), r[4]),
            (fire.length_to_width, r[5]),
            (fire.flame_length_ft, r[6]),
        ];
        for (ours, theirs) in pairs {
            assert!(
                close(ours, theirs),
                "fm {} wind {} slope {}: {ours} vs {theirs}",
                r[0],
                r[1],
                r[2]
            );
            worst = worst.max((ours / theirs - 1.0).abs());
        }
    }
    println!("worst relative difference {:.3} %", worst * 100.0);
}

/// Fuel model 7 ran 0.57 % slow with no wind and no slope, because its live woody
/// surface-area-to-volume ratio was Anderson's 1550 ft⁻¹ and the loads the exact conversion of
/// tons per acre, where behave has 1500 and lb/ft² to three decimals. With behave's table every
/// model agrees to the reference's printed precision, and so at winds outside that table: the
/// midflame winds behave derived from a 20-ft wind (`waf` rows, 0.17–2.6 mph, printed to six
/// decimals) spread at behave's head ROS within 0.01 %.
#[test]
fn every_standard_model_agrees_with_behave_to_its_printed_precision() {
    let Some(rows) = reference_rows() else { return };
    let mut worst = (0.0f64, 0.0);
    for r in &rows {
        let fuel = fuel_models::standard(r[0] as u8).expect("fuel model 1-13");
        let fire = surface_fire(
            fuel,
            &Moisture::REFERENCE,
            r[1] * FT_PER_MIN_PER_MPH,
            0.0,
            r[2] / 100.0,
        );
        // Four decimals printed: half a unit of the last is the most rounding can explain.
        let ours = fire.head_ros_ch_per_h();
        assert!(
            (ours - r[3]).abs() <= 0.5e-4 + 1e-4 * r[3].abs(),
            "fm {} wind {} slope {}: {ours} vs {}",
            r[0],
            r[1],
            r[2],
            r[3]
        );
        let d = (ours / r[3] - 1.0).abs();
        if d > worst.0 {
            worst = (d, r[0]);
        }
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/reference/behave_anderson_direction_waf.csv");
    let text = std::fs::read_to_string(&path).expect("the reference next to the other");
    let col = |name: &str| {
        text.lines()
            .next()
            .and_then(|h| h.split(',').position(|c| c == name))
            .expect("column")
    };
    let (c_case, c_mid, c_slope, c_ros) = (
        col("case"),
        col("midflame_mph"),
        col("slope_pct"),
        col("ros_ch_per_h"),
    );
    let mut checked = 0;
    for line in text.lines().skip(1).filter(|l| l.contains(",waf,")) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[c_case], "waf");
        let num = |i: usize| f[i].parse::<f64>().expect("number");
        let fuel = fuel_models::standard(num(0) as u8).expect("fuel model 1-13");
        let fire = surface_fire(
            fuel,
            &Moisture::REFERENCE,
            num(c_mid) * FT_PER_MIN_PER_MPH,
            0.0,
            num(c_slope) / 100.0,
        );
        let (ours, theirs) = (fire.head_ros_ch_per_h(), num(c_ros));
        assert!(
            (ours / theirs - 1.0).abs() <= 1e-4,
            "fm {} midflame {} mph slope {}: {ours} vs {theirs}",
            f[0],
            f[c_mid],
            f[c_slope]
        );
        checked += 1;
    }
    assert_eq!(checked, 52, "13 models × 2 slopes × 2 canopies");
    println!(
        "worst relative difference over the reference {:.4} % (fm {})",
        worst.0 * 100.0,
        worst.1
    );
}

/// Scott & Burgan's 40 models, with their dynamic herbaceous curing and behave's live moisture
/// of extinction: every row of behave's table (0 and 5 mph midflame, 0 and 30 % slope) within
/// 1 % in head ROS, L/W, flame length, fireline and reaction intensity and heat per unit area.
#[test]
fn scott_and_burgan_40_match_behave_within_one_percent() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/reference/behave_sb40_surface.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        common_skip_or_fail(&path);
        return;
    };
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "fm,code,moisture_set,midflame_mph,slope_pct,ros_ch_per_h,ros_m_per_min,LW,flame_ft,fireline_btu_ft_s,reaction_btu_ft2_min,hpua_btu_ft2"
        )
    );
    let mut worst = (0.0f64, String::new());
    let mut rows = 0;
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f64>().expect("number");
        let fuel = fuel_models::parse(f[0]).expect("a Scott & Burgan number");
        assert_eq!(fuel.code, f[1], "number and code agree");
        assert_eq!(fuel_models::parse(&f[1].to_lowercase()), Ok(fuel));
        assert_eq!(f[2], "1", "moisture set 1 is the reference moisture");
        let fire = surface_fire(
            fuel,
            &Moisture::REFERENCE,
            num(3) * FT_PER_MIN_PER_MPH,
            0.0,
            num(4) / 100.0,
        );
        let pairs = [
            ("ros", fire.head_ros_ch_per_h(), num(5)),
            ("ros m/min", fire.head_ros_m_per_min(), num(6)),
            ("L/W", fire.length_to_width, num(7)),
            ("flame", fire.flame_length_ft, num(8)),
            ("fireline", fire.fireline_intensity_btu_per_ft_s, num(9)),
            ("reaction", fire.reaction_intensity, num(10)),
            ("hpua", fire.heat_per_unit_area_btu_per_ft2, num(11)),
        ];
        for (what, ours, theirs) in pairs {
            let d = (ours / theirs - 1.0).abs();
            assert!(
                d <= 0.01,
                "{} wind {} slope {} {what}: {ours} vs {theirs}",
                f[1],
                f[3],
                f[4]
            );
            if d > worst.0 {
                worst = (d, format!("{} {what}", f[1]));
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 160, "40 models × 2 winds × 2 slopes");
    println!(
        "SB40: worst relative difference {:.4} % ({})",
        worst.0 * 100.0,
        worst.1
    );
}

pub(crate) fn common_skip_or_fail(path: &Path) {
    assert!(
        std::env::var("EMBERPATH_REQUIRE_DATA").as_deref() != Ok("1"),
        "{} is missing and EMBERPATH_REQUIRE_DATA=1",
        path.display()
    );
    println!("skipped: {} not found", path.display());
}

/// The same numbers come out of the command line.
#[test]
fn fire_behavior_cli_prints_the_reference_numbers() {
    let Some(rows) = reference_rows() else { return };
    for r in rows.iter().step_by(7) {
        let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args([
                "fire-behavior",
                "--fuel-model",
                &format!("{}", r[0]),
                "--midflame-wind-mph",
                &format!("{}", r[1]),
                "--slope-percent",
                &format!("{}", r[2]),
                "--moisture",
                "6,7,8,60,90",
                "--json",
            ])
            .output()
            .expect("run");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        for (key, want) in [
            ("ros_ch_per_h", r[3]),
            ("ros_m_per_min", r[4]),
            ("length_to_width", r[5]),
            ("flame_length_ft", r[6]),
        ] {
            let got = v[key].as_f64().expect(key);
            assert!(close(got, want), "{key}: {got} vs {want}");
        }
    }
}

/// The command against behave's rows with the wind across or down the slope (direction of
/// maximum spread by vector addition, head ROS, L/W) and with a 20-ft wind under no canopy and
/// under 50 % cover (the computed WAF, then the head ROS), all to 0.01 %.
#[test]
fn fire_behavior_matches_behave_across_the_slope_and_under_canopies() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/reference/behave_anderson_direction_waf.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        common_skip_or_fail(&path);
        return;
    };
    let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).expect(name);
    let mut checked = (0, 0);
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let v = |name: &str| f[col(name)];
        let mut args = vec![
            "fire-behavior",
            "--json",
            "--fuel-model",
            v("code"),
            "--slope-percent",
            v("slope_pct"),
            "--wind-toward-deg-from-upslope",
            v("wind_dir_deg_from_upslope"),
        ];
        let direction = v("case") == "direction";
        if direction {
            args.extend(["--midflame-wind-mph", v("wind_mph")]);
        } else {
            args.extend([
                "--wind20-mph",
                v("wind_mph"),
                "--canopy-cover-pct",
                v("canopy_cover_pct"),
                "--canopy-height-ft",
                v("canopy_height_ft"),
                "--crown-ratio",
                v("crown_ratio"),
            ]);
        }
        let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args(&args)
            .output()
            .expect("run");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let got = |key: &str| {
            json[key]
                .as_f64()
                .unwrap_or_else(|| panic!("{key} in {json}"))
        };
        let want = |name: &str| v(name).parse::<f64>().expect(name);
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-4 * b.abs().max(1.0);
        let mut pairs = vec![
            ("ros_ch_per_h", "ros_ch_per_h"),
            ("midflame_wind_mph", "midflame_mph"),
        ];
        if direction {
            pairs.extend([
                (
                    "direction_of_max_spread_deg_from_upslope",
                    "dir_max_spread_deg_from_upslope",
                ),
                ("length_to_width", "LW"),
            ]);
            checked.0 += 1;
        } else {
            pairs.push(("waf", "waf"));
            checked.1 += 1;
        }
        for (ours, theirs) in pairs {
            assert!(
                near(got(ours), want(theirs)),
                "{line}: {ours} {} vs {}",
                got(ours),
                want(theirs)
            );
        }
    }
    assert_eq!(
        checked,
        (26, 52),
        "13 models × 2 directions, × 2 slopes × 2 canopies"
    );
}

/// Runs `fire-behavior --json` with `args`, the JSON back.
pub(crate) fn fire_behavior_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
        .arg("fire-behavior")
        .arg("--json")
        .args(args)
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The crown fire against behave's Crown module on FM10, TU5 and TL8 under canopies (two base
/// heights, two bulk densities, two winds, two slopes): the fire type exactly, and within 1 %
/// the critical surface intensity (converted from kW/m with behave's own factor), transition
/// and active ratios, Rothermel's crown ROS, the critical crown ROS, the
/// final ROS, the crown fireline intensity and flame length, the crown L/W, Scott & Reinhardt's
/// final ROS, flame and intensity, and the critical open wind. Every row of that table is a
/// surface fire (crown fraction burned 0), so behave's own torching check from `testBehave.cpp`
/// follows: GS4 under a 30 ft canopy.
#[test]
fn crown_fire_matches_behave() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/reference/behave_crown.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        common_skip_or_fail(&path);
        return;
    };
    let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).expect(name);
    let mut rows = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let v = |name: &str| f[col(name)];
        let json = fire_behavior_json(&[
            "--fuel-model",
            v("code"),
            "--wind20-mph",
            v("wind20_mph"),
            "--slope-percent",
            v("slope_pct"),
            "--canopy-cover-pct",
            v("canopy_cover_pct"),
            "--canopy-height-ft",
            v("canopy_height_ft"),
            "--canopy-base-height-ft",
            v("canopy_base_height_ft"),
            "--canopy-bulk-density-kg-m3",
            v("canopy_bulk_density_kg_m3"),
            "--foliar-moisture-pct",
            v("foliar_moisture_pct"),
        ]);
        assert_eq!(json["fire_type"], v("fire_type"), "{line}");
        for (ours, theirs) in [
            ("ros_ch_per_h", "surface_ros_ch_per_h"),
            (
                "fireline_intensity_btu_per_ft_s",
                "surface_fireline_btu_ft_s",
            ),
            (
                "critical_surface_fireline_btu_ft_s",
                "critical_surface_fireline_btu_ft_s",
            ),
            ("transition_ratio", "transition_ratio"),
            ("crown_ros_ch_per_h", "crown_ros_ch_per_h"),
            ("critical_crown_ros_ch_per_h", "critical_crown_ros_ch_per_h"),
            ("active_ratio", "active_ratio"),
            ("final_ros_ch_per_h", "sr_final_ros_ch_per_h"),
            ("crown_fireline_btu_ft_s", "crown_fireline_btu_ft_s"),
            ("crown_flame_length_ft", "crown_flame_ft"),
            ("crown_length_to_width", "LW_crown"),
            ("final_flame_length_ft", "sr_final_flame_ft"),
            ("final_fireline_btu_ft_s", "sr_final_fireline_btu_ft_s"),
            ("critical_open_wind_mph", "sr_critical_open_wind_mph"),
        ] {
            let got = json[ours]
                .as_f64()
                .unwrap_or_else(|| panic!("{ours} in {json}"));
            let want: f64 = v(theirs).parse().expect(theirs);
            assert!(close(got, want), "{line}: {ours} {got} vs {want}");
        }
        let cfb = json["crown_fraction_burned"].as_f64().expect("cfb");
        let want: f64 = v("sr_crown_fraction_burned").parse().expect("cfb");
        assert!(
            (cfb - want).abs() < 1e-6,
            "{line}: crown fraction burned {cfb} vs {want}"
        );
        rows += 1;
    }
    assert_eq!(rows, 48, "3 models × 2 × 2 × 2 × 2");
    // testBehave.cpp: GS4, canopy 30 ft over a 6 ft base, CBD 0.03 lb/ft³, cover 50 %, crown
    // ratio 0.5, foliar moisture 120 %, 5 mph 20-ft wind, 30 % slope: torching.
    let json = fire_behavior_json(&[
        "--fuel-model",
        "GS4",
        "--wind20-mph",
        "5",
        "--slope-percent",
        "30",
        "--canopy-cover-pct",
        "50",
        "--canopy-height-ft",
        "30",
        "--crown-ratio",
        "0.5",
        "--canopy-base-height-ft",
        "6",
        "--canopy-bulk-density-kg-m3",
        "0.4805539",
        "--foliar-moisture-pct",
        "120",
    ]);
    assert_eq!(json["fire_type"], "torching");
    for (key, want) in [
        ("crown_ros_ch_per_h", 10.259921),
        ("crown_length_to_width", 1.625),
        ("crown_flame_length_ft", 29.320557),
        ("crown_fireline_btu_ft_s", 1775.061222),
        ("ros_ch_per_h", 8.876216),
    ] {
        let got = json[key].as_f64().expect(key);
        assert!((got / want - 1.0).abs() < 1e-5, "{key}: {got} vs {want}");
    }
    // Torching: a passive crown fire between the surface and the active crown ROS.
    let cfb = json["crown_fraction_burned"].as_f64().expect("cfb");
    let fin = json["final_ros_ch_per_h"].as_f64().expect("final");
    assert!(cfb > 0.0 && cfb < 1.0, "{cfb}");
    assert!(
        (fin - (8.876216 + cfb * (10.259921 - 8.876216))).abs() < 1e-3,
        "{fin}"
    );
}

/// `spot-distance` against behave's Spot module: torching trees, burning piles (closed and
/// open canopy) and surface fires of three flame lengths, flat and ridge-to-valley distances,
/// firebrand and cover heights, and the torching flame's height, ratio and duration, to 1e-5.
#[test]
fn spot_distance_matches_behave() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/reference/behave_spot.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        common_skip_or_fail(&path);
        return;
    };
    let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).expect(name);
    let mut rows = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let v = |name: &str| f[col(name)];
        let source = v("source").replace('_', "-");
        let location = v("ridge_location").replace('_', "-");
        let species = v("species").replace('_', "-");
        let mut args = vec![
            "spot-distance",
            "--json",
            "--source",
            &source,
            "--wind20-mph",
            v("wind20_mph"),
            "--cover-height-ft",
            v("downwind_cover_height_ft"),
            "--location",
            &location,
            "--ridge-to-valley-mi",
            v("ridge_to_valley_distance_mi"),
            "--ridge-to-valley-ft",
            v("ridge_to_valley_elevation_ft"),
        ];
        if v("downwind_canopy") == "open" {
            args.push("--open-canopy");
        }
        let torching = source == "torching-trees";
        match source.as_str() {
            "torching-trees" => args.extend([
                "--species",
                &species,
                "--dbh-in",
                v("dbh_in"),
                "--tree-height-ft",
                v("tree_height_ft"),
                "--trees",
                v("torching_trees"),
            ]),
            "burning-pile" => args.extend(["--flame-height-ft", v("pile_flame_height_ft")]),
            _ => args.extend(["--flame-length-ft", v("surface_flame_length_ft")]),
        }
        let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args(&args)
            .output()
            .expect("run");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let mut pairs = vec![
            ("flat_distance_mi", "flat_distance_mi"),
            ("mountain_distance_mi", "mountain_distance_mi"),
            ("firebrand_height_ft", "firebrand_height_ft"),
            ("cover_height_used_ft", "cover_height_used_ft"),
        ];
        if torching {
            pairs.extend([
                ("torch_flame_height_ft", "torch_flame_height_ft"),
                ("torch_flame_ratio", "torch_flame_ratio"),
                ("torch_flame_duration", "torch_flame_duration"),
            ]);
        }
        for (ours, theirs) in pairs {
            let got = json[ours]
                .as_f64()
                .unwrap_or_else(|| panic!("{ours} in {json}"));
            let want: f64 = v(theirs).parse().expect(theirs);
            // Six decimals printed.
            assert!(
                (got - want).abs() <= 1e-6 + 1e-5 * want.abs(),
                "{line}: {ours} {got} vs {want}"
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 10);
}
