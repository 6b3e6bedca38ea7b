//! What burns where: a fuel model per cell and, where there are trees, the canopy over it.
//!
//! The canopy layers keep LANDFIRE's integer conventions, so a raster's values are stored as
//! they come: canopy cover in percent, canopy height and canopy base height in m × 10, canopy
//! bulk density in kg/m³ × 100. A cell without crowns (no cover, no height or no bulk density)
//! has surface fire only.

use std::sync::Arc;

use crate::fire::rothermel::Moisture;
use crate::fire::wind::Canopy;
use crate::grid::{Cell, Grid};
use crate::units::FT_PER_M;

/// Foliar moisture content used for crown fire initiation where nothing else is said, fraction
/// (100 %, behave's and FlamMap's usual summer value).
pub const DEFAULT_FOLIAR_MOISTURE: f64 = 1.0;

/// The canopy over one cell, in LANDFIRE's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct CanopyCell {
    /// Canopy cover, percent (LANDFIRE CC).
    pub cover_pct: u8,
    /// Canopy height, m × 10 (LANDFIRE CH).
    pub height_dm: u16,
    /// Canopy base height, m × 10 (LANDFIRE CBH).
    pub base_height_dm: u16,
    /// Canopy bulk density, kg/m³ × 100 (LANDFIRE CBD).
    pub bulk_density_cg_per_m3: u16,
}

impl CanopyCell {
    pub const NONE: CanopyCell = CanopyCell {
        cover_pct: 0,
        height_dm: 0,
        base_height_dm: 0,
        bulk_density_cg_per_m3: 0,
    };

    pub fn height_ft(&self) -> f64 {
        f64::from(self.height_dm) / 10.0 * FT_PER_M
    }

    pub fn base_height_ft(&self) -> f64 {
        f64::from(self.base_height_dm) / 10.0 * FT_PER_M
    }

    pub fn bulk_density_kg_per_m3(&self) -> f64 {
        f64::from(self.bulk_density_cg_per_m3) / 100.0
    }

    /// Whether a crown fire can happen here: cover, crowns above their base, and fuel in them.
    pub fn has_crowns(&self) -> bool {
        self.cover_pct > 0
            && self.height_dm > 0
            && self.bulk_density_cg_per_m3 > 0
            && self.base_height_dm < self.height_dm
    }

    /// The canopy as the wind adjustment factor sees it (crown ratio from the base height), or
    /// `None` in the open.
    pub fn wind_canopy(&self) -> Option<Canopy> {
        if self.cover_pct == 0 || self.height_dm == 0 {
            return None;
        }
        let h = self.height_ft();
        Some(Canopy {
            cover_fraction: f64::from(self.cover_pct) / 100.0,
            height_ft: h,
            crown_ratio: Canopy::crown_ratio_from_base(h, self.base_height_ft().min(h)),
        })
    }
}

/// The four canopy rasters of a landscape, one value per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CanopyLayers {
    pub cover_pct: Grid<u8>,
    pub height_dm: Grid<u16>,
    pub base_height_dm: Grid<u16>,
    pub bulk_density_cg_per_m3: Grid<u16>,
}

impl CanopyLayers {
    /// Layers of `width` × `height` cells with no canopy anywhere.
    pub fn open(width: u32, height: u32) -> Self {
        Self {
            cover_pct: Grid::new(width, height, 0),
            height_dm: Grid::new(width, height, 0),
            base_height_dm: Grid::new(width, height, 0),
            bulk_density_cg_per_m3: Grid::new(width, height, 0),
        }
    }

    pub fn at(&self, cell: Cell) -> CanopyCell {
        CanopyCell {
            cover_pct: self.cover_pct[cell],
            height_dm: self.height_dm[cell],
            base_height_dm: self.base_height_dm[cell],
            bulk_density_cg_per_m3: self.bulk_density_cg_per_m3[cell],
        }
    }

    pub fn set(&mut self, cell: Cell, canopy: CanopyCell) {
        self.cover_pct[cell] = canopy.cover_pct;
        self.height_dm[cell] = canopy.height_dm;
        self.base_height_dm[cell] = canopy.base_height_dm;
        self.bulk_density_cg_per_m3[cell] = canopy.bulk_density_cg_per_m3;
    }

    /// Cells with a canopy that can carry a crown fire.
    pub fn crown_cells(&self) -> usize {
        self.cover_pct
            .iter_cells()
            .filter(|(c, _)| self.at(*c).has_crowns())
            .count()
    }

    pub fn heap_bytes(&self) -> usize {
        self.cover_pct.heap_bytes()
            + self.height_dm.heap_bytes()
            + self.base_height_dm.heap_bytes()
            + self.bulk_density_cg_per_m3.heap_bytes()
    }
}

/// Fuel and canopy over a map, shared (`Arc`) by every copy of a fire model.
#[derive(Clone, Debug)]
pub struct Landscape {
    /// Fuel model number per cell (1–13, 101–204); 0 where nothing burns.
    pub fuel: Arc<Grid<u8>>,
    pub canopy: Option<Arc<CanopyLayers>>,
    /// Foliar moisture content of the crowns, fraction.
    pub foliar_moisture: f64,
    /// Dead and live fuel moisture everywhere (one moisture scenario, as FlamMap takes).
    pub moisture: Moisture,
}

impl Landscape {
    /// Surface fuels alone, no canopy.
    pub fn surface(fuel: impl Into<Arc<Grid<u8>>>) -> Self {
        Self {
            fuel: fuel.into(),
            canopy: None,
            foliar_moisture: DEFAULT_FOLIAR_MOISTURE,
            moisture: Moisture::REFERENCE,
        }
    }

    pub fn with_canopy(mut self, canopy: Option<impl Into<Arc<CanopyLayers>>>) -> Self {
        self.canopy = canopy.map(Into::into);
        self
    }

    pub fn canopy_at(&self, cell: Cell) -> CanopyCell {
        self.canopy
            .as_ref()
            .map_or(CanopyCell::NONE, |layers| layers.at(cell))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landfire_units_convert_and_crowns_need_all_four_layers() {
        let c = CanopyCell {
            cover_pct: 60,
            height_dm: 200,
            base_height_dm: 30,
            bulk_density_cg_per_m3: 15,
        };
        assert!((c.height_ft() - 20.0 * FT_PER_M).abs() < 1e-9);
        assert!((c.base_height_ft() - 3.0 * FT_PER_M).abs() < 1e-9);
        assert!((c.bulk_density_kg_per_m3() - 0.15).abs() < 1e-12);
        assert!(c.has_crowns());
        let w = c.wind_canopy().expect("a canopy");
        assert!((w.crown_ratio - 0.85).abs() < 1e-9, "{}", w.crown_ratio);
        for open in [
            CanopyCell { cover_pct: 0, ..c },
            CanopyCell {
                bulk_density_cg_per_m3: 0,
                ..c
            },
            CanopyCell {
                base_height_dm: 200,
                ..c
            },
        ] {
            assert!(!open.has_crowns(), "{open:?}");
        }
        assert_eq!(CanopyCell::NONE.wind_canopy(), None);
    }
}
