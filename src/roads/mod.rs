//! Road-condition maps: a raster of good road, bad road and background, with a cell size
//! ([`RoadMap`], [`RoadClass`]), read from the paper's colour masks ([`mask`]) or Moving AI grids
//! ([`movingai`]), with the road cells as a compact graph for the planners.

mod class;
pub mod demo;
mod graph;
mod map;
pub mod mask;
pub mod movingai;
pub mod place;

use std::path::Path;

pub use class::RoadClass;
pub use graph::{NO_NODE, RoadGraph, RoadNode};
pub use map::{LoadedMap, MapError, RoadMap};
pub use place::{Place, PlaceKind};

impl RoadMap {
    /// Loads a map by its extension: `.map` is a Moving AI grid, anything else an image mask.
    pub fn load(path: &Path) -> Result<LoadedMap, MapError> {
        let is_movingai = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("map"));
        if is_movingai {
            Ok(LoadedMap {
                map: movingai::read_map(path)?,
                unmatched_pixels: 0,
                first_unmatched: None,
            })
        } else {
            mask::read_mask(path, mask::DEFAULT_TOLERANCE)
        }
    }
}
