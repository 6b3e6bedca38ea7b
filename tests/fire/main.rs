//! Fire behaviour: against published reference values (`behave`), the spread model's shapes
//! and the paper model.

mod behave;
mod behave_edges;
mod landscape;

use std::process::Command;

use emberpath::fire::fuel_models;
use emberpath::fire::rothermel::{Moisture, surface_fire};
use emberpath::units::FT_PER_MIN_PER_MPH;

#[test]
fn ellipse_spread_falls_from_head_to_back() {
    let fuel = fuel_models::standard(1).expect("fm1");
    let fire = surface_fire(
        fuel,
        &Moisture::REFERENCE,
        5.0 * FT_PER_MIN_PER_MPH,
        0.0,
        0.0,
    );
    let e = fire.eccentricity();
    let back = fire.ros_at_ft_per_min(std::f64::consts::PI);
    assert!((back - fire.head_ros_ft_per_min * (1.0 - e) / (1.0 + e)).abs() < 1e-9);
    assert!(fire.ros_at_ft_per_min(1.0) < fire.head_ros_ft_per_min);
    assert!(back < fire.ros_at_ft_per_min(2.0));
    // Wind across the slope turns the head between the two.
    let cross = surface_fire(
        fuel,
        &Moisture::REFERENCE,
        5.0 * FT_PER_MIN_PER_MPH,
        std::f64::consts::FRAC_PI_2,
        0.3,
    );
    assert!(
        cross.head_from_upslope_rad > 0.0
            && cross.head_from_upslope_rad < std::f64::consts::FRAC_PI_2
    );
}

#[test]
fn fire_behavior_rejects_bad_input() {
    for (args, words) in [
        (vec!["--fuel-model", "14"], "unknown fuel model"),
        (vec!["--fuel-model", "GR0"], "unknown fuel model"),
        (
            vec![
                "--fuel-model",
                "1",
                "--wind20-mph",
                "5",
                "--canopy-cover-pct",
                "50",
                "--canopy-height-ft",
                "30",
                "--crown-ratio",
                "1.5",
            ],
            "from 0 to 1",
        ),
        (
            vec![
                "--fuel-model",
                "1",
                "--wind20-mph",
                "5",
                "--canopy-cover-pct",
                "50",
                "--canopy-height-ft",
                "30",
                "--canopy-base-height-ft",
                "40",
            ],
            "canopy height",
        ),
        (
            vec![
                "--fuel-model",
                "1",
                "--wind20-mph",
                "5",
                "--canopy-cover-pct",
                "50",
                "--canopy-height-ft",
                "30",
            ],
            "--crown-ratio or --canopy-base-height-ft",
        ),
        (
            vec!["--fuel-model", "1", "--wind20-mph", "NaN"],
            "from 0 to",
        ),
        (
            vec!["--fuel-model", "1", "--wind20-mph", "1e308"],
            "from 0 to",
        ),
        (
            vec!["--fuel-model", "1", "--midflame-wind-mph", "inf"],
            "0 or more",
        ),
        (
            vec!["--fuel-model", "1", "--canopy-cover-pct", "50"],
            "--wind20-mph",
        ),
        (
            vec!["--fuel-model", "1", "--midflame-wind-mph", "-2"],
            "0 or more",
        ),
        (
            vec!["--fuel-model", "1", "--moisture", "6,7,8"],
            "five numbers",
        ),
        // Out of range even where, in the open, they would not enter the wind adjustment.
        (
            vec![
                "--fuel-model",
                "10",
                "--wind20-mph",
                "5",
                "--crown-ratio",
                "1.5",
            ],
            "--crown-ratio 1.5",
        ),
        (
            vec![
                "--fuel-model",
                "10",
                "--wind20-mph",
                "5",
                "--canopy-height-ft",
                "-40",
            ],
            "--canopy-height-ft -40",
        ),
        (
            vec!["--fuel-model", "1", "--moisture", "6,x,8,60,90"],
            "five numbers",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .arg("fire-behavior")
            .args(&args)
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(words) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn spot_distance_rejects_bad_input() {
    for (args, words) in [
        (
            vec![
                "--source",
                "torching-trees",
                "--species",
                "oak",
                "--dbh-in",
                "20",
                "--tree-height-ft",
                "30",
                "--trees",
                "1",
            ],
            "engelmann-spruce",
        ),
        (
            vec![
                "--source",
                "torching-trees",
                "--species",
                "douglas-fir",
                "--tree-height-ft",
                "30",
                "--trees",
                "1",
            ],
            "--dbh-in",
        ),
        (
            vec!["--source", "burning-pile", "--flame-height-ft", "-5"],
            "--flame-height-ft",
        ),
        (
            vec!["--source", "surface-fire", "--flame-length-ft", "NaN"],
            "--flame-length-ft",
        ),
        (
            vec![
                "--source",
                "surface-fire",
                "--flame-length-ft",
                "5",
                "--location",
                "hilltop",
            ],
            "ridge-top",
        ),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_emberpath"))
            .args([
                "spot-distance",
                "--wind20-mph",
                "5",
                "--cover-height-ft",
                "30",
            ])
            .args(&args)
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(words) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

/// Largest radial error, in cells, between the arrival-time contour at `t_s` and the analytic
/// ellipse (the elliptical wavelet from the ignition, which sits at its rear focus).
fn contour_error_cells(
    stencil: emberpath::fire::spread::Stencil,
    wind_mph: f64,
    head_cells: f64,
) -> f64 {
    use emberpath::fire::spread::{CellSpread, arrival_times};
    use emberpath::{Cell, Grid};
    let fuel = fuel_models::standard(1).expect("fm1");
    // 5 mph wind blowing east (heading 90° clockwise from north), flat ground.
    let fire = surface_fire(
        fuel,
        &Moisture::REFERENCE,
        wind_mph * FT_PER_MIN_PER_MPH,
        0.0,
        0.0,
    );
    let cell = CellSpread {
        head_ros_mps: fire.head_ros_m_per_min() / 60.0,
        head_heading_rad: std::f64::consts::FRAC_PI_2,
        eccentricity: fire.eccentricity(),
    };
    let grid = Grid::new(241, 161, cell);
    let ignition = Cell::new(50, 80);
    let t_s = head_cells / cell.head_ros_mps; // the head travels head_cells cells of 1 m
    let arrival = arrival_times(&grid, 1.0, &[(ignition, 0.0)], stencil, 2.0 * t_s);
    let mut worst = 0.0f64;
    for (c, &t) in arrival.iter_cells() {
        let dx = f64::from(c.x) - f64::from(ignition.x);
        let dy = f64::from(c.y) - f64::from(ignition.y);
        let d = dx.hypot(dy);
        if d == 0.0 {
            continue;
        }
        let heading = dx.atan2(-dy);
        let radius = t_s * cell.ros_towards(heading);
        // Burned by t_s but outside the ellipse, or not burned but inside it.
        if t <= t_s {
            worst = worst.max(d - radius);
        } else {
            worst = worst.max(radius - d);
        }
    }
    worst
}

/// On flat uniform fuel under a constant wind the arrival contour is the analytic ellipse
/// within 2 cells; an 8-neighbour stencil cannot do that (diamond-shaped fires).
#[test]
fn arrival_contour_matches_the_analytic_ellipse() {
    use emberpath::fire::spread::Stencil;
    // A 3 mph wind (length-to-width 1.37), the head 100 cells from the ignition.
    let wide = contour_error_cells(Stencil::default(), 3.0, 100.0);
    let sixteen = contour_error_cells(Stencil::SIXTEEN, 3.0, 100.0);
    let eight = contour_error_cells(Stencil::EIGHT, 3.0, 100.0);
    println!("contour error: default → {wide:.2}, 16 → {sixteen:.2}, 8 → {eight:.2} cells");
    assert!(
        wide <= 2.0,
        "default stencil's contour off by {wide:.2} cells"
    );
    assert!(
        sixteen > wide && eight > sixteen,
        "wider stencils must do better"
    );
    assert!(
        eight > 2.0 * 3.0,
        "the 8-neighbour stencil should visibly miss the ellipse ({eight:.2})"
    );
}

mod paper_model {
    use emberpath::fire::paper::{PaperFire, PaperFireParams, Source};

    fn source(x: f64, y: f64, r: f64) -> Source {
        Source {
            x,
            y,
            radius_cells: r,
            turn_rad: 0.0,
            starts_in_steps: 0,
        }
    }

    fn run(seed: u64, params: PaperFireParams, steps: usize) -> PaperFire {
        let mut fire = PaperFire::new(
            200,
            200,
            vec![source(50.0, 100.0, 2.0), source(120.0, 60.0, 4.0)],
            params,
            seed,
        );
        for _ in 0..steps {
            // Wind blowing east, 3 cells a step.
            fire.step(std::f64::consts::FRAC_PI_2, 3.0);
        }
        fire
    }

    #[test]
    fn same_seed_same_fire() {
        let a = run(7, PaperFireParams::default(), 20);
        let b = run(7, PaperFireParams::default(), 20);
        let c = run(8, PaperFireParams::default(), 20);
        assert_eq!(a.burned(), b.burned());
        assert_eq!(a.sources(), b.sources());
        assert_ne!(a.burned(), c.burned());
    }

    #[test]
    fn steady_wind_moves_sources_in_a_line_and_grows_them() {
        let params = PaperFireParams {
            max_turn_deg: 0.0,
            ..PaperFireParams::default()
        };
        let fire = run(1, params, 10);
        let s = fire.sources()[0];
        assert_eq!((s.x, s.y), (80.0, 100.0), "10 steps of 3 cells east");
        assert_eq!(s.radius_cells, 12.0);
        // The random walk turns the heading when allowed.
        let turned = run(1, PaperFireParams::default(), 10);
        assert_ne!(turned.sources()[0].y, 100.0);
    }

    #[test]
    fn about_87_percent_of_the_circle_burns_and_stays_burned() {
        let params = PaperFireParams {
            max_turn_deg: 0.0,
            growth_cells_per_step: 0.0,
            ..PaperFireParams::default()
        };
        let mut fire = PaperFire::new(200, 200, vec![source(100.0, 100.0, 40.0)], params, 3);
        let caught = fire.step(0.0, 0.0);
        let circle = (0..200u32)
            .flat_map(|y| (0..200u32).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                (f64::from(x) - 100.0).powi(2) + (f64::from(y) - 100.0).powi(2) <= 1600.0
            })
            .count();
        let share = caught.len() as f64 / circle as f64;
        // 1 − 0.8⁹ = 0.866: a cell burns unless all nine cells of its 3×3 block missed the mask.
        assert!((share - 0.866).abs() < 0.03, "{share}");
        let before = fire.burned().count_ones();
        let again = fire.step(0.0, 0.0);
        assert_eq!(fire.burned().count_ones(), before + again.len());
        assert!(
            caught.iter().all(|c| fire.burned().get(c.cell)),
            "burned cells stay burned"
        );
    }
}

/// Largest distance, in cells, between the arrival contour at 1, 2, … 6 h and the exact
/// ellipse, for ELMFIRE's verification case 01 (elliptical spread): head ROS 843.99 m/h and
/// L/W 2.236 (GR2 under a 10 mph 20-ft wind in ELMFIRE, whose L/W relation differs from
/// behave's, so the case's own numbers are imposed), 30 m cells, flat uniform fuel.
fn elmfire_case_01_errors(reach: u8) -> Vec<f64> {
    use emberpath::fire::spread::{CellSpread, Stencil, arrival_times};
    use emberpath::{Cell, Grid};
    let lw: f64 = 2.236;
    let cell = CellSpread {
        head_ros_mps: 843.99 / 3600.0,
        head_heading_rad: std::f64::consts::FRAC_PI_2,
        eccentricity: (lw * lw - 1.0).sqrt() / lw,
    };
    let cell_m = 30.0;
    let grid = Grid::new(240, 110, cell);
    let ignition = Cell::new(30, 55);
    let arrival = arrival_times(
        &grid,
        cell_m,
        &[(ignition, 0.0)],
        Stencil { reach },
        7.0 * 3600.0,
    );
    (1..=6)
        .map(|hour| {
            let t_s = f64::from(hour) * 3600.0;
            let mut worst = 0.0f64;
            for (c, &t) in arrival.iter_cells() {
                let dx = f64::from(c.x) - f64::from(ignition.x);
                let dy = f64::from(c.y) - f64::from(ignition.y);
                let d = dx.hypot(dy);
                if d == 0.0 {
                    continue;
                }
                let radius_cells = t_s * cell.ros_towards(dx.atan2(-dy)) / cell_m;
                worst = worst.max(if t <= t_s {
                    d - radius_cells
                } else {
                    radius_cells - d
                });
            }
            worst
        })
        .collect()
}

/// ELMFIRE's case 01: with a stencil of reach 10 (256 directions) the 1–6 h contours lie within
/// 2 cells of the exact ellipse. The spread model's default reach 5 (80 directions) is printed
/// for the record: it misses at 3–6 h on this elongated fire (see the README).
#[test]
fn elmfire_case_01_contours_are_the_exact_ellipse_with_a_wide_stencil() {
    let wide = elmfire_case_01_errors(10);
    println!(
        "ELMFIRE case 01, reach 10: {wide:.2?} cells; reach 5: {:.2?}",
        elmfire_case_01_errors(5)
    );
    assert!(wide.iter().all(|&e| e <= 2.0), "{wide:?}");
}
