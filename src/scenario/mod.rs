//! Scenarios: what a run starts from, as written in a TOML file ([`file`]: the schema; unknown
//! keys are rejected), or the embedded default scene made by [`generate`]. [`load`] resolves
//! what a file names (map, terrain, ignitions, endpoints) and validates it, with the ways in
//! (`Scenario::load`, `from_toml`, `default_scene`); errors name the
//! file, the line and column ([`locate`]) and the field.
//!
//! Wind is given as its speed in m/s and the direction it blows **from**, in degrees clockwise
//! from north (270 = a west wind, blowing towards the east), as weather reports give it.

pub mod file;
mod fuels;
pub mod generate;
mod load;
mod locate;
mod validate;
pub use validate::MAX_WIND_MPS;

use std::path::PathBuf;

use crate::geo::{GeoError, Georef};
use crate::grid::{Cell, Grid};
use crate::roads::{MapError, RoadMap};
use crate::terrain::Heightfield;

pub use file::{
    EvacueeGroup, EvacueeSection, ExitSpec, FireModelKind, FireSection, FireSource, ForecastParams,
    MapSource, PlannerSection, ReplanPolicy, RunSection, ScenarioFile, SmokeEffect, SmokeSection,
    TerrainSection, WeatherEntry,
};

/// Errors while loading a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The TOML parser's message; `at` is the line and column (1-based) it points at.
    #[error("{}{}: {message}", path.display(), at.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
    Parse {
        path: PathBuf,
        at: Option<(usize, usize)>,
        message: String,
    },
    /// A value that parsed but makes no sense; `at` is its line and column (1-based) when the
    /// field is written in the file (a generated default has no place).
    #[error("{}{}: {field}: {message}", path.display(), at.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
    Invalid {
        path: PathBuf,
        at: Option<(usize, usize)>,
        field: String,
        message: String,
    },
    #[error("{}: map: {source}", path.display())]
    Map { path: PathBuf, source: MapError },
    #[error("{}: {field}: {source}", path.display())]
    Geo {
        path: PathBuf,
        field: String,
        source: GeoError,
    },
}

impl Scenario {
    /// About how much memory one World of this scenario takes, bytes (checked against the
    /// budget's World bytes when the scenario is loaded; `compare` runs several at once).
    pub fn world_bytes(&self) -> u64 {
        validate::world_bytes(&self.file, &self.map)
    }

    /// People in the scenario, in all.
    pub fn people_count(&self) -> u32 {
        self.people.iter().map(|(_, n)| *n).sum()
    }

    /// The scenario as the run of group `k` sees it: its start.
    pub fn for_group(&self, k: usize) -> Scenario {
        let mut s = self.clone();
        if let Some(&(cell, _)) = self.people.get(k) {
            s.start = cell;
        }
        s
    }
}

/// The embedded default scenario (the generated scene, paper fire model).
pub const DEFAULT_TOML: &str = include_str!("../../assets/scenarios/default.toml");

/// A scenario made ready to run: the file's settings and the inputs they name, loaded.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub file: ScenarioFile,
    pub map: RoadMap,
    pub terrain: Heightfield,
    /// Where the map lies on the Earth, for maps from OSM or with a `.geo.json` sidecar.
    pub georef: Option<Georef>,
    /// Road cells to which the lon/lat endpoints were snapped: (asked, snapped).
    pub snapped: Vec<(Cell, Cell)>,
    /// Standard fuel model number per cell; 0 where nothing burns.
    pub fuel: Grid<u8>,
    /// Canopy layers over the fuel (the generated scene's timber, or `[fuels]` rasters):
    /// crown fire where they carry one.
    pub canopy: Option<std::sync::Arc<crate::fire::landscape::CanopyLayers>>,
    pub sources: Vec<FireSource>,
    pub start: Cell,
    /// Every start with its people: the start first (one person, unless `[[evacuees]]` says
    /// otherwise); never empty. A run follows one of them ([`Scenario::for_group`]).
    pub people: Vec<(Cell, u32)>,
    /// The first exit (the goal of a one-exit scenario).
    pub goal: Cell,
    /// Every exit, the goal first; never empty.
    pub exits: Vec<Cell>,
    /// Named places for the view's labels (an OSM extract's, a generated scene's towns).
    pub places: Vec<crate::roads::Place>,
}
