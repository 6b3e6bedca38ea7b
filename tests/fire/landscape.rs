//! The spread model on landscapes: ELMFIRE's elliptical verification case, crown fire where
//! there is a canopy, and spot fires that cross a road.

use emberpath::fire::behavior::cell_fire;
use emberpath::fire::firebrands::SpotParams;
use emberpath::fire::fuel_models;
use emberpath::fire::landscape::{CanopyCell, CanopyLayers, Landscape};
use emberpath::fire::model::{FireModel, MemberSpec};
use emberpath::fire::rothermel::Moisture;
use emberpath::fire::spread::{CellRate, CellSpread, SpreadField, Stencil, arrival_times_in};
use emberpath::fire::surface::RothermelModel;
use emberpath::grid::{Cell, Grid};
use emberpath::terrain::Heightfield;
use emberpath::units::FT_PER_MIN_PER_MPH;
use emberpath::weather::Wind;

const MPS_PER_MPH: f64 = 0.447_04;

/// ELMFIRE's verification case 01 (elliptical shape, lautenberger/elmfire
/// `verification/01-elliptical-shape`): GR2 with 1-, 10- and 100-h moisture 3 %, live
/// herbaceous 30 % and woody 60 %, a 20-ft wind of 10 mph on flat ground. behave gives a
/// midflame wind of 3.62 mph and a head fire of 843.99 m/h; the case's L/W of 2.236 is
/// Anderson's relation with its m/s coefficients applied to mph (behave's own, with the
/// effective wind in m/s, gives 1.38).
fn case_01_moisture() -> Moisture {
    Moisture {
        one_hour: 0.03,
        ten_hour: 0.03,
        hundred_hour: 0.03,
        live_herb: 0.30,
        live_woody: 0.60,
    }
}

/// Largest distance (cells) of the arrival contours at 1–6 h from the exact ellipse of head
/// rate `ros_mps` and eccentricity `e` heading north from `ignition` (at its rear focus): the
/// most any burned cell lies outside it or any unburned cell inside it.
fn contour_errors(
    arrival: &Grid<f64>,
    ignition: Cell,
    cell_m: f64,
    ros_mps: f64,
    e: f64,
) -> Vec<f64> {
    (1..=6)
        .map(|hour| {
            let t = f64::from(hour) * 3600.0;
            let mut worst = 0.0f64;
            for (c, &arrived) in arrival.iter_cells() {
                let (dx, dy) = (
                    (f64::from(c.x) - f64::from(ignition.x)) * cell_m,
                    (f64::from(c.y) - f64::from(ignition.y)) * cell_m,
                );
                let r = dx.hypot(dy);
                let cos_psi = if r > 0.0 { -dy / r } else { 1.0 };
                let r_exact = ros_mps * t * (1.0 - e) / (1.0 - e * cos_psi);
                let off = (r - r_exact) / cell_m;
                worst = worst.max(if arrived <= t { off } else { -off });
            }
            worst
        })
        .collect()
}

/// The case through the spread model itself (its 32-direction stencil and straight runs
/// across uniform fuel), on 30 m cells: behave's midflame wind and head rate, and arrival
/// contours at 1–6 h within 2 cells of the exact ellipse, both with the model's own L/W and
/// with the case's 2.236 imposed.
#[test]
fn elmfire_case_01_contours_are_the_exact_ellipse() {
    let moisture = case_01_moisture();
    let gr2 = fuel_models::by_number(102).expect("GR2");
    let wind20 = 10.0 * FT_PER_MIN_PER_MPH;
    let fire = cell_fire(gr2, CanopyCell::NONE, &moisture, 1.0, wind20, 0.0, 0.0);
    let midflame_mph = 10.0 * fire.waf;
    assert!(
        (midflame_mph - 3.62).abs() < 0.005,
        "midflame {midflame_mph}"
    );
    let head_m_per_h = fire.head_ros_mps * 3600.0;
    assert!(
        (head_m_per_h / 843.99 - 1.0).abs() < 0.01,
        "head {head_m_per_h} m/h"
    );
    let anderson_in_mph =
        0.936 * (0.2566 * midflame_mph).exp() + 0.461 * (-0.1548 * midflame_mph).exp() - 0.397;
    assert!((anderson_in_mph - 2.236).abs() < 0.005, "{anderson_in_mph}");

    let (w, h, cell_m) = (110u32, 200u32, 30.0);
    let ignition = Cell::new(55, 185);
    let landscape = Landscape {
        moisture,
        ..Landscape::surface(Grid::new(w, h, 102u8))
    };
    // From the south: the head runs north (up the grid).
    let wind = Wind {
        speed_mps: 10.0 * MPS_PER_MPH,
        from_deg: 180.0,
    };
    let model = RothermelModel::on(
        landscape,
        Heightfield::flat(w, h, cell_m),
        &[(ignition, 0.0)],
        wind,
        7.0 * 3600.0,
        None,
    );
    let own = contour_errors(
        model.arrival_s(),
        ignition,
        cell_m,
        fire.head_ros_mps,
        fire.eccentricity(),
    );

    let lw: f64 = 2.236;
    let case = Uniform {
        w: 110,
        h: 240,
        spread: CellSpread {
            head_ros_mps: 843.99 / 3600.0,
            head_heading_rad: 0.0,
            eccentricity: (lw * lw - 1.0).sqrt() / lw,
        },
    };
    let start = Cell::new(55, 225);
    let mut field = case;
    let arrival = arrival_times_in(
        &mut field,
        cell_m,
        &[(start, 0.0)],
        Stencil::THIRTY_TWO,
        7.0 * 3600.0,
    );
    let imposed = contour_errors(
        &arrival,
        start,
        cell_m,
        field.spread.head_ros_mps,
        field.spread.eccentricity,
    );
    println!(
        "ELMFIRE case 01, 1–6 h contour errors (cells of 30 m): the model's L/W {:.3}: {own:.2?}; L/W 2.236: {imposed:.2?}",
        fire.length_to_width
    );
    assert!(own.iter().all(|&e| e <= 2.0), "{own:?}");
    assert!(imposed.iter().all(|&e| e <= 2.0), "{imposed:?}");
}

/// One uniform fuel everywhere, as a spread field of one class.
struct Uniform {
    w: u32,
    h: u32,
    spread: CellSpread,
}

impl SpreadField for Uniform {
    fn size(&self) -> (u32, u32) {
        (self.w, self.h)
    }
    fn rate(&mut self, _: usize) -> CellRate {
        CellRate::of(&self.spread, 1)
    }
    fn straight_time_s(&mut self, _: &CellRate, east_m: f64, south_m: f64) -> f64 {
        east_m.hypot(south_m) / self.spread.ros_towards(east_m.atan2(-south_m))
    }
}

fn timber(cbd: u16) -> CanopyCell {
    CanopyCell {
        cover_pct: 40,
        height_dm: 200,
        base_height_dm: 10,
        bulk_density_cg_per_m3: cbd,
    }
}

/// Fuel model 10 under a canopy with a road (3 bare cells) across at x = 60..63, in a strong
/// west wind.
fn forest_with_road(spotting: Option<(SpotParams, u64)>, canopy: bool) -> RothermelModel {
    let (w, h) = (160u32, 60u32);
    let mut fuel = Grid::new(w, h, 10u8);
    for y in 0..h {
        for x in 60..63 {
            fuel[Cell::new(x, y)] = 0;
        }
    }
    let mut layers = CanopyLayers::open(w, h);
    if canopy {
        for (c, &f) in fuel.clone().iter_cells() {
            if f != 0 {
                layers.set(c, timber(20));
            }
        }
    }
    let landscape = Landscape::surface(fuel).with_canopy(canopy.then_some(layers));
    RothermelModel::on(
        landscape,
        Heightfield::flat(w, h, 10.0),
        &[(Cell::new(10, 30), 0.0)],
        Wind {
            speed_mps: 30.0 * MPS_PER_MPH,
            from_deg: 270.0,
        },
        2.0 * 3600.0,
        spotting,
    )
}

/// Under a canopy that crowns the fire runs at the active crown fire's rate, far faster than
/// the same fuel in the open; the model says which cells crowned.
#[test]
fn crown_fire_runs_where_the_canopy_carries_it() {
    let open = forest_with_road(None, false);
    let forest = forest_with_road(None, true);
    let at = Cell::new(55, 30);
    let (t_open, t_forest) = (open.arrival_s()[at], forest.arrival_s()[at]);
    assert!(t_forest.is_finite() && t_open.is_finite());
    assert!(
        t_forest < 0.5 * t_open,
        "crowning {t_forest:.0} s vs surface {t_open:.0} s"
    );
    let crowning = forest
        .fire_types()
        .iter_cells()
        .filter(|(_, t)| **t == 4)
        .count();
    assert!(crowning > 100, "{crowning} crowning cells");
    assert!(open.fire_types().iter_cells().all(|(_, t)| *t <= 1));
    // Without firebrands the road stops both.
    for m in [&open, &forest] {
        assert!(m.arrival_s()[Cell::new(100, 30)].is_infinite());
    }
}

/// Firebrands from the crown fire carry it over the road; the same seed gives the same fire,
/// and a forecast member draws its own firebrands.
#[test]
fn spot_fires_cross_the_road_and_are_seeded() {
    let params = SpotParams::default();
    let beyond = |m: &RothermelModel| {
        m.arrival_s()
            .iter_cells()
            .filter(|(c, t)| c.x >= 63 && t.is_finite())
            .count()
    };
    let a = forest_with_road(Some((params, 1)), true);
    let again = forest_with_road(Some((params, 1)), true);
    assert!(a.last_update().firebrands_landed > 0);
    assert!(beyond(&a) > 0, "spot fires beyond the road");
    // The model says which cells spot fires lit: some beyond the road, each reached, and every
    // cell beyond the road burns from one of them.
    let w = a.arrival_s().width();
    let spots: Vec<Cell> = (a.spot_fires().iter())
        .map(|&i| Cell::new(i % w, i / w))
        .collect();
    assert!(spots.iter().any(|c| c.x >= 63), "{spots:?}");
    assert!(spots.iter().all(|&c| a.arrival_s()[c].is_finite()));
    let first_beyond = spots
        .iter()
        .filter(|c| c.x >= 63)
        .map(|&c| a.arrival_s()[c])
        .fold(f64::INFINITY, f64::min);
    assert!(
        a.arrival_s()
            .iter_cells()
            .filter(|(c, _)| c.x >= 63)
            .all(|(_, &t)| t >= first_beyond),
        "nothing beyond the road burns before the first spot fire there"
    );
    assert!(
        a.arrival_s() == again.arrival_s(),
        "the same seed, the same fire"
    );
    let off = forest_with_road(
        Some((
            SpotParams {
                enabled: false,
                ..params
            },
            1,
        )),
        true,
    );
    assert_eq!(beyond(&off), 0);
    let member = a.forecast_member(&MemberSpec {
        seed: 99,
        ros_factor: 1.0,
        random_fire: true,
        horizon_end_s: 2.0 * 3600.0,
    });
    let mut member = member;
    let burn = Grid::new(160, 60, f64::INFINITY);
    let wind = Wind {
        speed_mps: 30.0 * MPS_PER_MPH,
        from_deg: 270.0,
    };
    member.advance(0.0, 30.0, wind, &burn);
    let predicted = member.predicted_arrival_s(&burn, 0.0, 0.0, wind);
    assert!(
        predicted != *a.arrival_s(),
        "the member's own firebrands land elsewhere"
    );
    let member_beyond = predicted
        .iter_cells()
        .filter(|(c, t)| c.x >= 63 && t.is_finite())
        .count();
    assert!(member_beyond > 0, "the member spots over the road too");
}

/// Straight runs across one class never cut through a fuel break: round a wall with one gap,
/// a cell behind it is reached no sooner than by way of the gap's corner.
#[test]
fn straight_runs_go_round_a_break() {
    let (w, h) = (80u32, 60u32);
    let mut fuel = Grid::new(w, h, 1u8);
    for y in 0..50 {
        fuel[Cell::new(40, y)] = 0;
    }
    let calm = Wind {
        speed_mps: 0.0,
        from_deg: 0.0,
    };
    let ignition = Cell::new(20, 10);
    let model = RothermelModel::on(
        Landscape::surface(fuel),
        Heightfield::flat(w, h, 10.0),
        &[(ignition, 0.0)],
        calm,
        1e7,
        None,
    );
    let fm1 = fuel_models::standard(1).expect("fm1");
    let r0 = cell_fire(
        fm1,
        CanopyCell::NONE,
        &Moisture::REFERENCE,
        1.0,
        0.0,
        0.0,
        0.0,
    )
    .head_ros_mps;
    let corner = (40.0, 50.0);
    let dist = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1) * 10.0;
    let from = (f64::from(ignition.x), f64::from(ignition.y));
    for target in [Cell::new(60, 10), Cell::new(45, 0), Cell::new(70, 40)] {
        let to = (f64::from(target.x), f64::from(target.y));
        let around = (dist(from, corner) + dist(corner, to)) / r0;
        let t = model.arrival_s()[target];
        assert!(t.is_finite(), "{target} is reached round the wall");
        assert!(
            t >= around * 0.98,
            "{target} at {t:.0} s, sooner than round the wall ({around:.0} s)"
        );
        assert!(
            t > 1.3 * dist(from, to) / r0,
            "not straight through the wall"
        );
    }
}

/// A wind change spreads the fire on from what burns then: the cells burning keep the times
/// they caught fire, and none of the rest catches fire before the change. A fire backing
/// slowly north under a north wind, turned into a head by a south wind after an hour, does not
/// leap north as far as the south wind could have carried it since the ignition: its new head
/// leaves the old backing front at the new wind's rate.
#[test]
fn a_wind_change_spreads_on_from_the_perimeter_and_keeps_the_past() {
    let (w, h, cell_m) = (81u32, 121u32, 30.0);
    let ignition = Cell::new(40, 60);
    let landscape = Landscape {
        moisture: case_01_moisture(),
        ..Landscape::surface(Grid::new(w, h, 102u8))
    };
    let north = Wind {
        speed_mps: 4.5,
        from_deg: 0.0,
    };
    let south = Wind {
        from_deg: 180.0,
        ..north
    };
    let mut model = RothermelModel::on(
        landscape,
        Heightfield::flat(w, h, cell_m),
        &[(ignition, 0.0)],
        north,
        3.0 * 3600.0,
        None,
    );
    let now_s = 3600.0;
    let before = model.arrival_s().clone();
    // The backing front's northmost burning row at the change.
    let backing_row = (0..ignition.y)
        .find(|&y| before[Cell::new(ignition.x, y)] <= now_s)
        .expect("the fire backs north");
    assert!(backing_row < ignition.y - 1, "it backed some cells");
    model.respread(now_s, south);
    let after = model.arrival_s();
    for (cell, &t) in before.iter_cells() {
        if t <= now_s {
            assert_eq!(after[cell], t, "{cell:?} burned at {t} s and must keep it");
        } else {
            assert!(
                after[cell] > now_s,
                "{cell:?} caught fire at {} s, before the change",
                after[cell]
            );
        }
    }
    // The new head leaves the backing front at the south wind's head rate (GR2 on flat ground).
    let head_mps = emberpath::fire::behavior::cell_fire(
        fuel_models::by_number(102).expect("GR2"),
        CanopyCell::NONE,
        &case_01_moisture(),
        1.0,
        south.speed_mps * emberpath::units::FT_PER_MIN_PER_MPS,
        std::f64::consts::PI,
        0.0,
    )
    .head_ros_mps;
    for cells_on in [1u32, 5, 10] {
        let y = backing_row - cells_on;
        let t = after[Cell::new(ignition.x, y)];
        let expected = now_s + f64::from(cells_on) * cell_m / head_mps;
        assert!(
            (t - expected).abs() <= cell_m / head_mps + 1.0,
            "{cells_on} cells on from the backing front: {t} s, the head's rate gives {expected} s"
        );
    }
}

/// A field of varied rates with broken fuel breaks (diagonal and straight, one cell wide, so
/// that long moves meet them), which may tell the search its bare cells, and counts the rates
/// asked of bare cells away from the edge.
struct Breaks {
    w: u32,
    h: u32,
    spread: Grid<CellSpread>,
    bare: emberpath::grid::BitGrid,
    tell_bare: bool,
    bare_asked: usize,
}

impl Breaks {
    fn new(tell_bare: bool) -> Self {
        let (w, h) = (90u32, 70u32);
        let mut spread = Grid::new(w, h, CellSpread::default());
        let mut bare = emberpath::grid::BitGrid::new(w, h);
        for c in (0..h).flat_map(|y| (0..w).map(move |x| Cell::new(x, y))) {
            let wall = (c.x == 30 && c.y % 9 != 4)
                || (c.x + c.y == 100 && c.x % 7 != 0)
                || (c.y == 50 && c.x > 40 && c.x % 11 != 3);
            if wall {
                bare.set(c, true);
                continue;
            }
            // Rates and headings that vary from cell to cell (no two neighbours alike).
            let k = f64::from((c.x * 7 + c.y * 13) % 17);
            spread[c] = CellSpread {
                head_ros_mps: 0.2 + 0.05 * k,
                head_heading_rad: 0.4 + 0.1 * k,
                eccentricity: 0.03 * k,
            };
        }
        Breaks {
            w,
            h,
            spread,
            bare,
            tell_bare,
            bare_asked: 0,
        }
    }
}

impl SpreadField for Breaks {
    fn size(&self) -> (u32, u32) {
        (self.w, self.h)
    }
    fn rate(&mut self, i: usize) -> CellRate {
        let s = self.spread.as_slice()[i];
        // Cells a pop near the edge asks of (up to twice the reach in) are not counted.
        let (x, y) = ((i % self.w as usize) as u32, (i / self.w as usize) as u32);
        let inner = x >= 7 && y >= 7 && x + 7 < self.w && y + 7 < self.h;
        self.bare_asked += usize::from(!s.burns() && inner);
        CellRate::of(&s, 0)
    }
    fn bare_cells(&self) -> Option<&emberpath::grid::BitGrid> {
        self.tell_bare.then_some(&self.bare)
    }
}

/// Told which cells are bare, the search tests a long move's path on them instead of asking
/// the rates of the cells it passes over, and finds the very same times: through the gaps of
/// the breaks, never across them.
#[test]
fn bare_cells_told_give_the_same_times() {
    let sources = [(Cell::new(10, 10), 0.0), (Cell::new(70, 60), 30.0)];
    let mut times = Vec::new();
    let mut asked = Vec::new();
    for tell in [false, true] {
        let mut field = Breaks::new(tell);
        let t = arrival_times_in(&mut field, 10.0, &sources, Stencil::THIRTY_TWO, 1e6);
        asked.push(field.bare_asked);
        times.push(t);
    }
    let reached = times[0].as_slice().iter().filter(|t| t.is_finite()).count();
    assert!(reached > 5000, "the fire passes the gaps ({reached} cells)");
    assert!(
        times[0]
            .as_slice()
            .iter()
            .zip(times[1].as_slice())
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "the same times either way"
    );
    assert!(asked[0] > 100, "read rates ask bare cells ({})", asked[0]);
    assert_eq!(asked[1], 0, "told, the search asks no bare cell's rate");
}
