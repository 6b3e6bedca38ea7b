//! emberpath: wildfire escape routes on road-condition maps.
//!
//! The core knows nothing of GPUs, windows or recorders (ARCHITECTURE.md has the layers):
//! - [`grid`]: the raster convention (`x` column, `y` row, (0,0) top left, row-major), `Grid<T>`,
//!   `BitGrid` masks, the eight neighbours and the no-corner-cutting rule.
//! - [`units`], [`style`] (every colour), [`rng`] (seeded randomness), [`weather`] (the wind).
//! - [`roads`]: road-condition maps (good, bad, background) and their loaders: the paper's colour
//!   masks and Moving AI `.map` / `.scen` files; [`roads::demo`] draws the demo map.
//! - [`plan`]: the `optimal`, `paper`, `paper-compat` and `time-aware` planners over a map and a
//!   blocked mask.
//! - [`fire`]: surface fire behaviour (Rothermel 1972 with Albini 1976), the 13 fuel models, and
//!   the fire models behind one trait (the paper's circles, Rothermel spread on a map).
//! - [`smoke`]: smoke particles carried by the wind and their concentration grid.
//! - [`forecast`]: ensemble forecasts of fire and smoke (when each cell becomes unusable, per
//!   member), their quantiles and a route's P(safe).
//! - [`terrain`], [`scenario`] (TOML files and the generated default scene) and [`sim`] (the
//!   `World`: fire, smoke, the evacuee and live re-planning; compare; the stepping worker).
//! - [`geo`]: real-world inputs (OpenStreetMap, elevation models, Sentinel-2 fire detection),
//!   their UTM georeference, and GeoJSON export.
//! - [`record`]: a run into a Rerun recording (the only `rerun` import).
//! - [`render`]: the wgpu renderer (terrain, roads, fire, smoke, route) over a `World`, on screen
//!   or offscreen; [`render::camera`] the orbit camera, [`render::world_space`] picking.
//! - [`app`]: the eframe app over the renderer and a stepping worker.
//! - [`io`]: reading only regular files, and writing so that no half-written file is ever left
//!   under its final name; [`limits`]: the resource budget every reader checks before it
//!   allocates; [`fuzzing`]: each reader as a function of raw bytes, for the fuzz targets.

#[cfg(feature = "app")]
pub mod app;
#[cfg(test)]
mod architecture;
pub mod fire;
pub mod forecast;
#[doc(hidden)]
pub mod fuzzing;
pub mod geo;
pub mod grid;
pub mod io;
pub mod limits;
pub mod plan;
mod prefetch;
mod queue;
#[cfg(feature = "app")]
pub mod record;
#[cfg(feature = "app")]
pub mod render;
pub mod rng;
pub mod roads;
pub mod scenario;
pub mod sim;
pub mod smoke;
pub mod style;
pub mod terrain;
pub mod units;
pub mod weather;

pub use grid::{BitGrid, Cell, Grid};
pub use plan::{CostModel, PlanError, Planner, PlannerKind, Route};
pub use roads::{RoadClass, RoadMap};
