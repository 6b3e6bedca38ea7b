//! The colour of every terrain cell (road class, palette, fire and how it burns, the forecast's
//! layers), built on the CPU for the GPU to draw on the mesh of [`super::surface`].

use super::frame::{Layers, Palette};
use crate::grid::Cell;
use crate::roads::RoadClass;
use crate::sim::{FireState, World};
use crate::style;

/// Alpha of a burning cell's colour: the shader makes such cells glow and flicker.
pub const BURNING_ALPHA: u8 = 128;

/// The colour of every cell into `out` (RGBA, row-major); alpha [`BURNING_ALPHA`] marks a
/// burning cell. Where the World has a forecast, unburned road cells take the colour of the
/// minutes left to leave them with `layers.departure`, else of the forecast's risk with
/// `layers.risk`.
pub fn fill_cell_colours(out: &mut Vec<u8>, world: &World, palette: Palette, layers: &Layers) {
    let fire = layers.fire;
    let departure = world.latest_departure().filter(|_| layers.departure);
    let risk_map = world
        .risk_on_arrival()
        .filter(|_| layers.risk && departure.is_none());
    let model = world.fire_model();
    let burning_rgb = |i: usize| {
        if !layers.fire_types {
            return style::BURNING_RGB;
        }
        let (spot_fire, fire_type) = model.how_it_burns(i);
        style::burning_rgb(spot_fire, fire_type)
    };
    let now_s = world.time_s();
    let scenario = world.scenario();
    let classes = scenario.map.classes();
    let terrain = scenario.terrain.elevations();
    let (lo, hi) = terrain
        .as_slice()
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    let span = (hi - lo).max(1.0);
    out.clear();
    out.reserve(classes.as_slice().len() * 4);
    for (i, (cell, class)) in classes.iter_cells().enumerate() {
        let state = if fire {
            world.fire_state(cell)
        } else {
            FireState::Unburned
        };
        let (rgb, alpha) = match state {
            FireState::Burning => (burning_rgb(i), BURNING_ALPHA),
            FireState::Burned => (style::BURNED_RGB, 255),
            FireState::Unburned if class.is_road() && departure.is_some() => {
                let latest = departure
                    .and_then(|d| d.get(cell))
                    .copied()
                    .unwrap_or(f32::NEG_INFINITY);
                // −∞ (no safe way out) stays negative, +∞ (never threatened) stays infinite.
                let minutes = ((f64::from(latest) - now_s) / 60.0) as f32;
                (style::departure_rgb(minutes), 255)
            }
            FireState::Unburned if class.is_road() && risk_map.is_some() => {
                let p = risk_map
                    .and_then(|r| r.get(cell))
                    .copied()
                    .unwrap_or(f32::NAN);
                let rgb = if p.is_nan() {
                    style::PAPER_GROUND_RGB
                } else {
                    style::risk_rgb(p)
                };
                (rgb, 255)
            }
            FireState::Unburned => {
                let rgb = match (palette, class) {
                    (Palette::Paper, RoadClass::Good) => style::PAPER_GOOD_RGB,
                    (Palette::Paper, RoadClass::Bad) => style::PAPER_BAD_RGB,
                    (Palette::Paper, _) => style::PAPER_GROUND_RGB,
                    (Palette::Natural, RoadClass::Good) => style::NATURAL_GOOD_RGB,
                    (Palette::Natural, RoadClass::Bad) => style::NATURAL_BAD_RGB,
                    (Palette::Natural, _) => {
                        let z = terrain.get(cell).copied().unwrap_or(lo);
                        style::natural_ground((z - lo) / span)
                    }
                };
                (rgb, 255)
            }
        };
        out.extend([rgb[0], rgb[1], rgb[2], alpha]);
    }
}

/// Cells a side of one texel when a map is larger than the GPU's largest texture (`max_side`
/// texels a side): 1 when it fits.
pub fn cells_per_texel(width: u32, height: u32, max_side: u32) -> u32 {
    width.max(height).div_ceil(max_side.max(1)).max(1)
}

/// The cell colours `full` (from [`fill_cell_colours`]) reduced to one texel per `k`×`k`
/// block, each taking the colour of its most telling cell (burning, burned, good road, bad
/// road, ground): a plain subsample would lose the roads, which are one cell wide.
pub fn reduce_cell_colours(full: &[u8], world: &World, k: u32, out: &mut Vec<u8>) {
    let classes = world.scenario().map.classes();
    let (w, h) = (classes.width(), classes.height());
    let rank = |cell: Cell, i: usize| -> u8 {
        match world.fire_state(cell) {
            FireState::Burning => 4,
            FireState::Burned => 3,
            FireState::Unburned => match classes.as_slice()[i] {
                RoadClass::Good => 2,
                RoadClass::Bad => 1,
                _ => 0,
            },
        }
    };
    out.clear();
    out.reserve(w.div_ceil(k) as usize * h.div_ceil(k) as usize * 4);
    for ty in 0..h.div_ceil(k) {
        for tx in 0..w.div_ceil(k) {
            let mut best: Option<(u8, usize)> = None;
            for y in ty * k..((ty + 1) * k).min(h) {
                for x in tx * k..((tx + 1) * k).min(w) {
                    let i = y as usize * w as usize + x as usize;
                    let r = rank(Cell::new(x, y), i);
                    if best.is_none_or(|(b, _)| r > b) {
                        best = Some((r, i));
                    }
                }
            }
            let i = best.map_or(0, |(_, i)| i);
            out.extend_from_slice(&full[i * 4..i * 4 + 4]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In a dry, windy Rothermel run the burning timber shows whether it torches or crowns and
    /// where spot fires lit it; without the layer every burning cell is plain fire.
    #[test]
    fn burning_cells_show_how_they_burn() {
        let text = crate::scenario::DEFAULT_TOML.replace(
            "model = \"paper\"",
            "model = \"rothermel\"\nmoisture_pct = [3, 3, 3, 30, 60]",
        );
        let scenario = crate::scenario::Scenario::from_toml(&text, std::path::Path::new("dry"))
            .expect("scene");
        let mut world = World::new(scenario).expect("world");
        world.set_wind(crate::weather::Wind {
            speed_mps: 9.0,
            from_deg: 250.0,
        });
        for _ in 0..40 {
            world.step();
        }
        let count = |layers: &Layers, rgb: [u8; 3]| {
            let mut out = Vec::new();
            fill_cell_colours(&mut out, &world, Palette::Paper, layers);
            out.chunks(4)
                .filter(|p| p[..3] == rgb && p[3] == BURNING_ALPHA)
                .count()
        };
        let on = Layers::default();
        let off = Layers {
            fire_types: false,
            ..on
        };
        let (crowning, spots) = (
            count(&on, style::CROWNING_RGB),
            count(&on, style::SPOT_FIRE_RGB),
        );
        assert!(
            crowning > 0 && spots > 0,
            "{crowning} crowning, {spots} spot"
        );
        assert_eq!(
            count(&off, style::CROWNING_RGB) + count(&off, style::SPOT_FIRE_RGB),
            0
        );
        assert!(count(&off, style::BURNING_RGB) > count(&on, style::BURNING_RGB));
    }

    #[test]
    fn a_map_past_the_largest_texture_keeps_its_roads_in_the_reduced_texels() {
        assert_eq!(cells_per_texel(8192, 100, 8192), 1);
        assert_eq!(cells_per_texel(8193, 100, 8192), 2);
        assert_eq!(cells_per_texel(100, 20000, 8192), 3);
        let scenario = crate::scenario::Scenario::default_scene().expect("default scene");
        let world = World::new(scenario).expect("world");
        let mut full = Vec::new();
        fill_cell_colours(&mut full, &world, Palette::Paper, &Layers::default());
        let classes = world.scenario().map.classes();
        let (w, h) = (classes.width(), classes.height());
        let k = 5;
        let mut reduced = Vec::new();
        reduce_cell_colours(&full, &world, k, &mut reduced);
        let tw = w.div_ceil(k);
        assert_eq!(reduced.len(), (tw * h.div_ceil(k) * 4) as usize);
        let mut road_blocks = 0;
        for ty in 0..h.div_ceil(k) {
            for tx in 0..tw {
                let block = (ty * k..((ty + 1) * k).min(h))
                    .flat_map(|y| (tx * k..((tx + 1) * k).min(w)).map(move |x| Cell::new(x, y)));
                let (mut good, mut unburned) = (false, true);
                for c in block {
                    good |= classes.get(c) == Some(&RoadClass::Good);
                    unburned &= world.fire_state(c) == FireState::Unburned;
                }
                let i = ((ty * tw + tx) * 4) as usize;
                if good && unburned {
                    road_blocks += 1;
                    assert_eq!(reduced[i..i + 3], style::PAPER_GOOD_RGB, "block {tx},{ty}");
                }
            }
        }
        assert!(road_blocks > 100, "{road_blocks} blocks with a good road");
    }
}
