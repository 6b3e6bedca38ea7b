//! The Rothermel model's unit tests.

use super::*;

#[test]
fn merging_keeps_each_index_once_in_order() {
    assert_eq!(
        merge_ascending(&[1, 4, 9], &[2, 4, 10, 11]),
        vec![1, 2, 4, 9, 10, 11]
    );
    assert_eq!(merge_ascending(&[], &[3]), vec![3]);
    assert_eq!(merge_ascending(&[5, 6], &[]), vec![5, 6]);
}

/// A model keeps its grid, class tables and search records from one update to the next
/// and clears only what it wrote: each update gives, bit for bit, what a copy with new
/// buffers gives (rough timber under canopies, dry, spotting, on a map large enough for
/// the thread that computes classes ahead).
#[test]
fn updates_on_kept_buffers_give_what_new_buffers_give() {
    let (landscape, terrain) = crate::fire::field::tests::rough(256);
    let wind = |speed_mps, from_deg| Wind {
        speed_mps,
        from_deg,
    };
    let mut model = RothermelModel::on(
        landscape,
        terrain,
        &[(Cell::new(100, 150), 0.0), (Cell::new(200, 60), 0.0)],
        wind(5.0, 250.0),
        4200.0,
        Some((SpotParams::default(), 7)),
    );
    let mut spots = 0;
    for (now_s, w) in [
        (600.0, wind(8.0, 200.0)),
        (900.0, wind(3.0, 330.0)),
        (0.0, wind(6.0, 90.0)),
    ] {
        let mut fresh = model.clone();
        fresh.respread(now_s, w);
        model.respread(now_s, w);
        let bits = |m: &RothermelModel| -> Vec<u64> {
            m.arrival_s()
                .as_slice()
                .iter()
                .map(|t| t.to_bits())
                .collect()
        };
        assert!(bits(&model) == bits(&fresh), "times differ after {now_s} s");
        assert_eq!(model.spot_fires(), fresh.spot_fires());
        assert_eq!(model.fire_types().as_slice(), fresh.fire_types().as_slice());
        assert_eq!(
            model.intensity_kw_per_m().as_slice(),
            fresh.intensity_kw_per_m().as_slice()
        );
        assert_eq!(model.last_update(), fresh.last_update());
        assert!(
            model.last_update().reached > 5_000,
            "{:?}",
            model.last_update()
        );
        spots += model.spot_fires().len();
    }
    assert!(spots > 0, "no spot fire lit");
}

use crate::fire::fuel_models;
use crate::fire::rothermel::{Moisture, surface_fire};
use crate::fire::wind::wind_adjustment_factor;
use crate::units::FT_PER_MIN_PER_MPS;

/// The scenario's wind is a 20-ft wind: downwind of an ignition on flat chaparral (bed
/// 6 ft deep, WAF 0.547) the fire arrives at the head ROS of that WAF's midflame wind, not
/// of a fixed 0.4.
#[test]
fn each_cell_takes_the_wind_adjustment_of_its_fuel_bed() {
    let (w, h) = (120u32, 21u32);
    let wind = Wind {
        speed_mps: 2.0,
        from_deg: 270.0,
    };
    let terrain = Heightfield::flat(w, h, 10.0);
    let cell_m = terrain.cell_size_m();
    let model = RothermelModel::new(
        Grid::new(w, h, 4u8),
        terrain,
        &[(Cell::new(10, 10), 0.0)],
        wind,
        36_000.0,
    );
    let fm4 = fuel_models::standard(4).expect("fm4");
    let head = |waf: f64| {
        let midflame = 2.0 * FT_PER_MIN_PER_MPS * waf;
        surface_fire(fm4, &Moisture::REFERENCE, midflame, 0.0, 0.0).head_ros_m_per_min() / 60.0
    };
    let waf = wind_adjustment_factor(fm4.depth_ft, None);
    assert!((waf - 0.547).abs() < 1e-3, "{waf}");
    let t = model.arrival_s()[Cell::new(110, 10)];
    let ros = 100.0 * cell_m / t;
    assert!(
        (ros / head(waf) - 1.0).abs() < 0.02,
        "{ros} vs {}",
        head(waf)
    );
    assert!((ros / head(0.4) - 1.0).abs() > 0.1, "not the old fixed 0.4");
}

/// Slope alone on a uniform slope (rising to the east, 30 %): with no wind the head runs
/// upslope at `R_0 (1 + φ_s)`, the back downslope at the slope's ellipse's backing rate, and
/// across the slope between the two.
#[test]
fn slope_alone_drives_the_head_upslope() {
    let (w, h) = (140u32, 41u32);
    let cell_m = 10.0;
    let rise = 0.3 * cell_m;
    let mut z = Grid::new(w, h, 0.0f32);
    for y in 0..h {
        for x in 0..w {
            z[Cell::new(x, y)] = (f64::from(x) * rise) as f32;
        }
    }
    let terrain = Heightfield::new(z, cell_m);
    assert!((terrain.slope_fraction(Cell::new(70, 20)) - 0.3).abs() < 1e-6);
    let calm = Wind {
        speed_mps: 0.0,
        from_deg: 0.0,
    };
    let start = Cell::new(40, 20);
    let model = RothermelModel::new(
        Grid::new(w, h, 1u8),
        terrain,
        &[(start, 0.0)],
        calm,
        360_000.0,
    );
    let fm1 = fuel_models::standard(1).expect("fm1");
    let fire = surface_fire(fm1, &Moisture::REFERENCE, 0.0, 0.0, 0.3);
    let head_mps = fire.head_ros_m_per_min() / 60.0;
    let up = model.arrival_s()[Cell::new(120, 20)];
    let ros_up = 80.0 * cell_m / up;
    assert!(
        (ros_up / head_mps - 1.0).abs() < 0.02,
        "upslope {ros_up} vs {head_mps}"
    );
    let down = model.arrival_s()[Cell::new(10, 20)];
    let back_mps = fire.ros_at_ft_per_min(std::f64::consts::PI) * crate::units::M_PER_FT / 60.0;
    let ros_down = 30.0 * cell_m / down;
    assert!(
        (ros_down / back_mps - 1.0).abs() < 0.05,
        "downslope {ros_down} vs {back_mps}"
    );
    let across = model.arrival_s()[Cell::new(40, 0)];
    let ros_across = 20.0 * cell_m / across;
    assert!(
        ros_down < ros_across && ros_across < ros_up,
        "{ros_down} {ros_across} {ros_up}"
    );
}

#[test]
fn rothermel_smoke_grows_with_fireline_intensity() {
    // Left half short grass (FM 1), right half chaparral (FM 4), flat; one ignition on each.
    let (w, h) = (60u32, 30u32);
    let mut fuel = Grid::new(w, h, 1u8);
    for y in 0..h {
        for x in w / 2..w {
            fuel[Cell::new(x, y)] = 4;
        }
    }
    let wind = Wind {
        speed_mps: 2.0,
        from_deg: 0.0,
    };
    let ignitions = [(Cell::new(15, 15), 0.0), (Cell::new(45, 15), 0.0)];
    let mut model = RothermelModel::new(
        fuel,
        Heightfield::flat(w, h, 10.0),
        &ignitions,
        wind,
        3600.0,
    );
    let burn = Grid::new(w, h, f64::INFINITY);
    let lit = model.advance(600.0, 600.0, wind, &burn);
    let mean = |left: bool| {
        let side: Vec<f64> = lit
            .iter()
            .filter(|i| (i.cell.x < w / 2) == left)
            .map(|i| i.smoke_weight)
            .collect();
        assert!(!side.is_empty());
        side.iter().sum::<f64>() / side.len() as f64
    };
    let (grass, brush) = (mean(true), mean(false));
    let ratio = f64::from(model.intensity_kw_per_m()[Cell::new(45, 15)])
        / f64::from(model.intensity_kw_per_m()[Cell::new(15, 15)]);
    assert!(ratio > 2.0, "chaparral burns hotter: {ratio}");
    assert!(brush > 2.0 * grass, "grass {grass}, brush {brush}");
}
