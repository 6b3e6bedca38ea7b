//! The memory budget's charge for the Rothermel model (`ROTHERMEL_MEMORY`, bytes per cell, which
//! the World's budget and the forecast's waves read) checked against what the model really
//! holds: the process's peak resident memory while the worst case the charge was measured on
//! spreads. A binary of its own, so that no other test's memory is counted.

use emberpath::fire::firebrands::SpotParams;
use emberpath::fire::landscape::{CanopyCell, CanopyLayers, Landscape};
use emberpath::fire::rothermel::Moisture;
use emberpath::fire::surface::{ROTHERMEL_MEMORY, RothermelModel};
use emberpath::grid::{Cell, Grid};
use emberpath::terrain::Heightfield;
use emberpath::weather::Wind;

/// The process's peak resident memory so far, bytes (Linux's `VmHWM`); `None` elsewhere.
fn peak_resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// The worst case `ROTHERMEL_MEMORY` was measured on: timber under a canopy of its own in every
/// cell on rough terrain (a fire class for nearly every cell), dry fuels, a 9 m/s wind, three
/// days ahead, so that the fire and its firebrands reach the whole map. The first spread holds
/// the model, its classes and its update at once; at its peak it stays within the charge of a
/// World (which adds the rest of a World beside the model) and over half of it, so the charge
/// is neither exceeded nor many times too large.
#[test]
fn the_worst_case_stays_within_the_rothermel_charge() {
    let n = 1024u32;
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut random = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let fuel = Grid::new(n, n, 165u8); // TU5
    let mut canopy = CanopyLayers::open(n, n);
    let mut elevation = Grid::new(n, n, 0f32);
    for y in 0..n {
        for x in 0..n {
            let c = Cell::new(x, y);
            let r = random();
            canopy.set(
                c,
                CanopyCell {
                    cover_pct: 40 + (r % 50) as u8,
                    height_dm: 150 + ((r >> 8) % 100) as u16,
                    base_height_dm: 20 + ((r >> 16) % 40) as u16,
                    bulk_density_cg_per_m3: 5 + ((r >> 24) % 20) as u16,
                },
            );
            elevation[c] = ((r >> 32) % 1000) as f32 / 100.0 + x as f32 * 0.3;
        }
    }
    let mut landscape = Landscape::surface(fuel).with_canopy(Some(canopy));
    landscape.moisture = Moisture {
        one_hour: 0.03,
        ten_hour: 0.03,
        hundred_hour: 0.03,
        live_herb: 0.30,
        live_woody: 0.60,
    };
    let terrain = Heightfield::new(elevation, 30.0);
    let Some(inputs) = peak_resident_bytes() else {
        println!("skipped: no /proc/self/status here to read the peak resident memory from");
        return;
    };
    let model = RothermelModel::on(
        landscape,
        terrain,
        &[(Cell::new(n / 4, n / 2), 0.0)],
        Wind {
            speed_mps: 9.0,
            from_deg: 250.0,
        },
        3.0 * 86_400.0,
        Some((SpotParams::default(), 1)),
    );
    let cells = f64::from(n) * f64::from(n);
    let peak = peak_resident_bytes().unwrap_or(inputs);
    let peak_per_cell = peak.saturating_sub(inputs) as f64 / cells;
    let stats = model.last_update();
    println!(
        "{n}²: {} cells reached, {} classes, {} firebrands lit; peak {peak_per_cell:.0} bytes a cell above the inputs (charge: {} for a World, {} for a member)",
        stats.reached,
        stats.classes,
        stats.firebrands_landed,
        ROTHERMEL_MEMORY.world,
        ROTHERMEL_MEMORY.member
    );
    assert!(
        stats.reached as f64 > 0.9 * cells && stats.classes as f64 > 0.5 * cells,
        "not the worst case: {stats:?}"
    );
    let charge = ROTHERMEL_MEMORY.world as f64;
    assert!(
        peak_per_cell <= charge && peak_per_cell > 0.5 * charge,
        "{peak_per_cell:.0} bytes a cell against a charge of {charge}"
    );
}
