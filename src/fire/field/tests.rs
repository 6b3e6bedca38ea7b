//! The Rothermel field's unit tests, and the rough test landscape other tests share.

use super::*;
use crate::fire::class_fire::{FIRST_CLASS, LOFTS};
use crate::fire::firebrands::{ClassLoftings, SpotParams};
use crate::fire::landscape::{CanopyCell, CanopyLayers};
use crate::fire::spread::{Stencil, arrival_in};
use crate::grid::{Cell, Grid};

/// A map large enough for a thread beside: grass and timber under canopies of their own,
/// a road, on rough terrain (a class for most cells), in dry fuels.
pub(crate) fn rough(side: u32) -> (Landscape, Heightfield) {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut fuel = Grid::new(side, side, 1u8);
    let mut canopy = CanopyLayers::open(side, side);
    let mut elevation = Grid::new(side, side, 0f32);
    for y in 0..side {
        for x in 0..side {
            let c = Cell::new(x, y);
            let r = random();
            if x > side / 3 {
                fuel[c] = 165; // TU5
                canopy.set(
                    c,
                    CanopyCell {
                        cover_pct: 40 + (r % 50) as u8,
                        height_dm: 150 + ((r >> 8) % 100) as u16,
                        base_height_dm: 10 + ((r >> 16) % 30) as u16,
                        bulk_density_cg_per_m3: 10 + ((r >> 24) % 20) as u16,
                    },
                );
            }
            if y == side / 2 {
                fuel[c] = 0;
            }
            elevation[c] = ((r >> 32) % 500) as f32 / 100.0 + x as f32 * 0.4;
        }
    }
    let mut landscape = Landscape::surface(fuel).with_canopy(Some(canopy));
    landscape.moisture = Moisture {
        one_hour: 0.03,
        ten_hour: 0.03,
        hundred_hour: 0.03,
        live_herb: 0.3,
        live_woody: 0.6,
    };
    (landscape, Heightfield::new(elevation, 30.0))
}

fn field<'a>(
    landscape: &'a Landscape,
    terrain: &'a Heightfield,
    classes: &'a LandscapeClasses,
) -> RothermelField<'a> {
    let cell_m = terrain.cell_size_m();
    let spotting = Spotting {
        brands: Firebrands {
            params: SpotParams::default(),
            wind_heading_rad: 1.2,
            wind20_mps: 7.0,
            fine_moisture: landscape.moisture.one_hour,
            cell_area_m2: cell_m * cell_m,
            seed: 3,
        },
        emit_after_s: f64::NEG_INFINITY,
        not_before_s: 0.0,
    };
    RothermelField::new(
        landscape,
        terrain,
        classes,
        &landscape.moisture,
        7.0,
        1.2,
        1.0,
        Some(spotting),
        ClassTables::default(),
    )
}

/// The thread beside gives a tile's cells and the eight tiles around it, each cell the
/// rate the field gives it, each class once.
#[test]
fn the_thread_beside_computes_the_tiles_around_a_cell_as_the_field_does() {
    let (landscape, terrain) = rough(256);
    let classes = LandscapeClasses::of(&landscape, &terrain);
    let mut own = field(&landscape, &terrain, &classes);
    let beside = field(&landscape, &terrain, &classes);
    let (cells, class_count) = std::thread::scope(|scope| {
        let ahead = Ahead::spawn(scope, beside.fires, beside.context.clone(), 256, 256);
        let mut ahead = ahead;
        // Cell (85, 130) and the tiles around its own (for 16-cell tiles, tile (5, 8): tiles
        // 4–6 × 7–9, cells 64–111 × 112–159).
        ahead.reached(85, 130);
        ahead.reached(86, 131); // the same tile: asked once
        let mut cells = Vec::new();
        let mut class_count = 0;
        for _ in 0..9 {
            let computed = ahead.wait().expect("a tile");
            class_count += computed.classes.len();
            for (k, fire) in &computed.classes {
                assert_eq!(*fire, own.fires.fire(&mut own.context, *k as usize));
            }
            cells.extend(computed.cells);
        }
        (cells, class_count)
    });
    let mut indices: Vec<u32> = cells.iter().map(|&(i, _)| i).collect();
    indices.sort_unstable();
    let side = 1u32 << crate::fire::classes::TILE_SHIFT;
    let (x0, y0) = ((85 / side - 1) * side, (130 / side - 1) * side);
    let block: Vec<u32> = (y0..y0 + 3 * side)
        .flat_map(|y| (x0..x0 + 3 * side).map(move |x| y * 256 + x))
        .collect();
    assert_eq!(
        indices, block,
        "the 3 × 3 tiles around the cell, each cell once"
    );
    for &(i, rate) in &cells {
        assert_eq!(rate, own.rate(i as usize), "cell {i}");
    }
    let distinct = own.classes_among(&indices);
    assert_eq!(class_count, distinct, "each class computed once");
}

/// With the thread beside computing ahead, a search gives the same times, spot fires and
/// outcomes, bit for bit, as the search computing every class itself.
#[test]
fn computing_ahead_changes_nothing_the_search_finds() {
    let (landscape, terrain) = rough(320);
    let classes = LandscapeClasses::of(&landscape, &terrain);
    let sources = [(Cell::new(60, 100), 0.0), (Cell::new(200, 250), 30.0)];
    let search = |ahead: bool| {
        std::thread::scope(|scope| {
            let mut f = field(&landscape, &terrain, &classes);
            if ahead {
                f.compute_ahead(scope);
                assert!(f.ahead.is_some(), "started");
            }
            let arrival = arrival_in(&mut f, 30.0, &sources, 0.0, Stencil::THIRTY_TWO, 5400.0);
            f.stop_ahead();
            let outcomes: Vec<Option<ClassOutcome>> = arrival
                .reached
                .iter()
                .map(|&i| f.outcome(i as usize))
                .collect();
            // The one pass over the cells gives each cell's outcome and the classes among them.
            let mut given = Vec::new();
            let classes = f.outcomes_among(&arrival.reached, |i, o| given.push((i, o)));
            let each: Vec<(u32, ClassOutcome)> = (arrival.reached.iter().zip(&outcomes))
                .filter_map(|(&i, o)| o.map(|o| (i, o)))
                .collect();
            assert_eq!(given, each);
            assert!(!given.is_empty());
            assert_eq!(classes, f.classes_among(&arrival.reached));
            (arrival, outcomes)
        })
    };
    let (alone, alone_outcomes) = search(false);
    let (beside, beside_outcomes) = search(true);
    assert!(
        alone.reached.len() > 20_000,
        "{} reached",
        alone.reached.len()
    );
    assert!(!alone.spot_fires.is_empty(), "spot fires lit");
    let same_bits = |a: &Grid<f64>, b: &Grid<f64>| {
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    };
    assert!(same_bits(&alone.time_s, &beside.time_s), "times differ");
    assert_eq!(alone.spot_fires, beside.spot_fires);
    assert_eq!(alone.firebrands_landed, beside.firebrands_landed);
    assert_eq!(alone.reached, beside.reached);
    assert_eq!(alone_outcomes, beside_outcomes);
}

/// The bare cells the field tells are exactly those whose rates are bare, at any moisture
/// (soaked fuel keeps a vanishing rate: Rothermel's damping only nears zero), and a
/// member whose rates are scaled to nothing tells none.
#[test]
fn bare_cells_told_are_the_bare_rates() {
    let mut fuel = Grid::new(8, 8, 1u8);
    fuel[Cell::new(3, 3)] = 0;
    fuel[Cell::new(5, 5)] = 10;
    fuel[Cell::new(6, 1)] = 165;
    let landscape = Landscape::surface(fuel);
    let terrain = Heightfield::flat(8, 8, 10.0);
    let classes = LandscapeClasses::of(&landscape, &terrain);
    for wet in [0.03, 0.08, 0.2, 0.6] {
        let moisture = Moisture {
            one_hour: wet,
            ten_hour: wet,
            hundred_hour: wet,
            live_herb: 3.0 * wet,
            live_woody: 3.0 * wet,
        };
        let mut field = RothermelField::new(
            &landscape,
            &terrain,
            &classes,
            &moisture,
            3.0,
            0.0,
            1.0,
            None,
            ClassTables::default(),
        );
        if let Some(bare) = field.bare_cells().cloned() {
            for i in 0..64 {
                assert_eq!(
                    bare.get_index(i),
                    !field.rate(i).burns(),
                    "cell {i} at {wet}"
                );
            }
        }
    }
    let told = |ros_factor: f64| -> Option<Vec<usize>> {
        let field = RothermelField::new(
            &landscape,
            &terrain,
            &classes,
            &Moisture::REFERENCE,
            3.0,
            0.0,
            ros_factor,
            None,
            ClassTables::default(),
        );
        field.bare_cells().map(|b| b.ones().collect())
    };
    assert_eq!(told(1.0), Some(vec![3 * 8 + 3]));
    assert_eq!(told(0.0), None, "rates scaled to nothing");
}

/// A cell lofts where its class's fire lofts and it caught fire in the emission window, its
/// class flagged so (the search reads no table to tell): none for a cell that caught fire
/// before the window, for bare ground or for a class not yet computed. A batch gives what each
/// cell gives, in order; and every class of a lofting cell was given first in the loftings
/// for the thread beside, with its fire's lofting, numbered there as the field numbers it.
#[test]
fn cells_loft_where_their_class_lofts() {
    let (landscape, terrain) = rough(128);
    let classes = LandscapeClasses::of(&landscape, &terrain);
    let mut f = field(&landscape, &terrain, &classes);
    if let Some(s) = f.spotting.as_mut() {
        s.emit_after_s = 100.0;
    }
    // Classes computed for the timber in the upper rows only; the lower rows' are not kept.
    let cells: Vec<(u32, u32, f64)> = (0..128 * 128)
        .step_by(37)
        .map(|i: u32| {
            let class = if i < 128 * 70 {
                f.rate(i as usize).class
            } else {
                classes
                    .class_of(i as usize)
                    .map_or(0, |k| k as u32 + FIRST_CLASS)
            };
            (i, class, f64::from(i % 300))
        })
        .collect();
    let mut given = Vec::new();
    f.new_loftings(&mut given);
    let mut beside = ClassLoftings::default();
    beside.learn(&given);
    let one_by_one: Vec<Lofted> = (cells.iter())
        .filter_map(|&(i, class, t_s)| f.lofted(i as usize, class, t_s))
        .collect();
    let mut together = Vec::new();
    f.lofted_all(&cells, &mut together);
    assert!(one_by_one.len() > 20, "{} cells loft", one_by_one.len());
    assert!(one_by_one.len() < cells.len() / 2);
    assert_eq!(together, one_by_one);
    let mut context = f.context.clone();
    for &(i, c, t_s) in &cells {
        let k = classes.class_of(i as usize);
        let fire = k.map(|k| f.fires.fire(&mut context, k));
        let lofting = fire.and_then(|fire| fire.lofting);
        let lofts = i < 128 * 70 && t_s >= 100.0 && lofting.is_some();
        let job = f.lofted(i as usize, c, t_s);
        assert_eq!(job.is_some(), lofts, "cell {i}");
        if let (Some(job), Some(k), Some(lofting)) = (job, k, lofting) {
            assert_eq!(job.class, k as u32);
            assert_eq!(c & LOFTS, LOFTS, "flagged");
            let (number, kept) = f.lofting_of(job.class).expect("kept");
            assert_eq!(kept, lofting);
            assert_eq!(
                beside.of(job.class),
                Some((number, lofting)),
                "given beside"
            );
        }
    }
}
