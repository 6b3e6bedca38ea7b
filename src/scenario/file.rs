//! The scenario file's schema: every section and field, with its default. Unknown keys are
//! rejected; the values are checked in [`super::load`].

use std::path::PathBuf;

use serde::Deserialize;

use super::generate;
pub use crate::forecast::ForecastParams;
use crate::plan::PlannerKind;
use crate::plan::time_aware::Speeds;
pub use crate::weather::WeatherEntry;

fn default_cell_size() -> f64 {
    generate::DEFAULT_CELL_SIZE_M
}
fn default_size() -> u32 {
    generate::DEFAULT_SIZE
}

/// Where the road map comes from.
///
/// Read through [`MapTable`] rather than as a tagged enum: a tagged enum buffers its table, so
/// the parser would put a wrong type (`size = 1024.5`) at `[map]` instead of at the field.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(try_from = "MapTable")]
pub enum MapSource {
    /// The generated mountain scene (with terrain, fuels, towns and ignitions of its own).
    Generated { size: u32, seed: u64 },
    /// A colour mask (green good, white bad, black background) or a Moving AI `.map`; the path is
    /// relative to the scenario file.
    File { path: PathBuf, cell_size_m: f64 },
    /// An OpenStreetMap extract (`.osm`, `.osm.gz`, `.osm.pbf`), drawn into a georeferenced
    /// grid (see `geo::osm` for the road classes); relative to the scenario file.
    Osm {
        path: PathBuf,
        cell_size_m: f64,
        /// `[west, south, east, north]`, degrees.
        bbox: Option<[f64; 4]>,
        include_paths: bool,
    },
}
fn default_osm_cell_size() -> f64 {
    10.0
}

/// Which kind of `[map]` a table describes.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum MapKind {
    Generated,
    File,
    Osm,
}

/// `[map]` as written: every key any kind takes, each at its own span; [`MapSource`] is made
/// from it, refusing the keys its kind does not take.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapTable {
    kind: MapKind,
    size: Option<u32>,
    seed: Option<u64>,
    path: Option<PathBuf>,
    cell_size_m: Option<f64>,
    bbox: Option<[f64; 4]>,
    include_paths: Option<bool>,
}

impl TryFrom<MapTable> for MapSource {
    type Error = String;

    fn try_from(t: MapTable) -> Result<Self, String> {
        // Worded as the parser's own "unknown field" errors so that the loader puts them at
        // the key.
        let refuse = |key: &str, present: bool, kind: &str, takes: &str| {
            if present {
                Err(format!(
                    "unknown field `{key}`: a map of kind \"{kind}\" takes {takes}"
                ))
            } else {
                Ok(())
            }
        };
        let path = |p: Option<PathBuf>| p.ok_or_else(|| "missing field `path`".to_string());
        match t.kind {
            MapKind::Generated => {
                const TAKES: &str = "`size` and `seed`";
                refuse("path", t.path.is_some(), "generated", TAKES)?;
                refuse("cell_size_m", t.cell_size_m.is_some(), "generated", TAKES)?;
                refuse("bbox", t.bbox.is_some(), "generated", TAKES)?;
                refuse(
                    "include_paths",
                    t.include_paths.is_some(),
                    "generated",
                    TAKES,
                )?;
                Ok(MapSource::Generated {
                    size: t.size.unwrap_or_else(default_size),
                    seed: t.seed.unwrap_or_default(),
                })
            }
            MapKind::File => {
                const TAKES: &str = "`path` and `cell_size_m`";
                refuse("size", t.size.is_some(), "file", TAKES)?;
                refuse("seed", t.seed.is_some(), "file", TAKES)?;
                refuse("bbox", t.bbox.is_some(), "file", TAKES)?;
                refuse("include_paths", t.include_paths.is_some(), "file", TAKES)?;
                Ok(MapSource::File {
                    path: path(t.path)?,
                    cell_size_m: t.cell_size_m.unwrap_or_else(default_cell_size),
                })
            }
            MapKind::Osm => {
                const TAKES: &str = "`path`, `cell_size_m`, `bbox` and `include_paths`";
                refuse("size", t.size.is_some(), "osm", TAKES)?;
                refuse("seed", t.seed.is_some(), "osm", TAKES)?;
                Ok(MapSource::Osm {
                    path: path(t.path)?,
                    cell_size_m: t.cell_size_m.unwrap_or_else(default_osm_cell_size),
                    bbox: t.bbox,
                    include_paths: t.include_paths.unwrap_or_default(),
                })
            }
        }
    }
}

/// Real terrain for a georeferenced map (an OSM import, or a mask with a `.geo.json` beside it).
#[derive(Clone, Debug, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TerrainSection {
    /// An elevation model (`.hgt`, `.hgt.zip`, `.asc`, `.tif`), relative to the scenario file.
    pub dem: Option<PathBuf>,
}

/// A fire source.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FireSource {
    pub x: u32,
    pub y: u32,
    #[serde(default)]
    pub start_s: f64,
    /// Initial radius in cells (paper model).
    #[serde(default = "default_radius")]
    pub radius_cells: f64,
}
pub(super) fn default_radius() -> f64 {
    2.0
}

/// Which fire model runs.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FireModelKind {
    #[default]
    Paper,
    Rothermel,
}

impl FireModelKind {
    pub const ALL: [FireModelKind; 2] = [FireModelKind::Paper, FireModelKind::Rothermel];

    /// The name scenarios use.
    pub fn name(self) -> &'static str {
        match self {
            FireModelKind::Paper => "paper",
            FireModelKind::Rothermel => "rothermel",
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FireSection {
    #[serde(default)]
    pub model: FireModelKind,
    /// Sources; the generated scene supplies its own when this is empty.
    #[serde(default)]
    pub sources: Vec<FireSource>,
    /// Paper model: largest random turn of a source's heading per step, degrees.
    #[serde(default = "default_turn")]
    pub max_turn_deg: f64,
    /// Paper model: probability of a cell in the random mask.
    #[serde(default = "default_p")]
    pub spread_probability: f64,
    /// Rothermel model: fuel model used where a file map has no fuel raster (1–13 or a Scott &
    /// Burgan number, 101–204).
    #[serde(default = "default_fuel")]
    pub fuel_model: u8,
    /// Foliar moisture content of the crowns, percent (crown fire initiation).
    #[serde(default = "default_foliar")]
    pub foliar_moisture_pct: f64,
    /// Rothermel model: fuel moisture in percent, `[1-h, 10-h, 100-h, live herbaceous, live
    /// woody]` (default the reference set 6, 7, 8, 60, 90).
    pub moisture_pct: Option<[f64; 5]>,
    /// Ignitions from a Sentinel-2 fire detection (a GeoTIFF, relative to the scenario file):
    /// one source at each cluster's centroid that falls on a georeferenced map.
    pub detection: Option<PathBuf>,
    /// The detection file's bands in order (default: the names in its metadata).
    #[serde(default)]
    pub detection_bands: Vec<String>,
}
fn default_turn() -> f64 {
    45.0
}
fn default_p() -> f64 {
    0.2
}
fn default_fuel() -> u8 {
    1
}
fn default_foliar() -> f64 {
    100.0
}

impl Default for FireSection {
    fn default() -> Self {
        Self {
            model: FireModelKind::default(),
            sources: Vec::new(),
            max_turn_deg: default_turn(),
            spread_probability: default_p(),
            fuel_model: default_fuel(),
            foliar_moisture_pct: default_foliar(),
            moisture_pct: None,
            detection: None,
            detection_bands: Vec::new(),
        }
    }
}

/// What smoke does to the evacuee.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SmokeEffect {
    /// A cell at or over the threshold is closed.
    #[default]
    Block,
    /// Smoke never closes a cell but slows the evacuee by WUI-NITY's visibility factor
    /// ([`crate::smoke::visibility_speed_factor`]) at the cell's optical density.
    Slow,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SmokeSection {
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Particles per cell at which a cell blocks the planner (1: any smoke blocks).
    #[serde(default = "default_threshold")]
    pub threshold: f32,
    #[serde(default = "default_lifetime")]
    pub lifetime_s: f64,
    /// Particles per second from each newly burning cell of the reference fire, scaled by its
    /// fireline intensity (rothermel: 1.0 at 2000 kW/m) or its source radius (paper: 1.0 at 40
    /// cells), within 0.1–10×.
    #[serde(default = "default_emission")]
    pub particles_per_burning_cell: f64,
    /// `block` (default) or `slow`.
    #[serde(default)]
    pub effect: SmokeEffect,
    /// Optical density per metre that one particle per cell makes (an extinction coefficient
    /// for `effect = "slow"`): D = concentration × this. The default, 0.1 m⁻¹, puts the default
    /// blocking threshold of 2 particles at D = 0.2 m⁻¹, where WUI-NITY's factor stops falling.
    #[serde(default = "default_density")]
    pub optical_density_per_particle_per_m: f64,
}
fn default_density() -> f64 {
    0.1
}
fn yes() -> bool {
    true
}
fn default_threshold() -> f32 {
    1.0
}
fn default_lifetime() -> f64 {
    300.0
}
fn default_emission() -> f64 {
    0.05
}
impl Default for SmokeSection {
    fn default() -> Self {
        Self {
            enabled: true,
            threshold: default_threshold(),
            lifetime_s: default_lifetime(),
            particles_per_burning_cell: default_emission(),
            effect: SmokeEffect::default(),
            optical_density_per_particle_per_m: default_density(),
        }
    }
}

/// When the evacuee re-plans.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ReplanPolicy {
    /// When fire or smoke blocks the route ahead.
    #[default]
    WhenBlocked,
    EveryStep,
}

/// An exit: a road cell `[x, y]`, or `[longitude, latitude]` on a georeferenced map (snapped to
/// the nearest road cell). Exactly one of the two.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExitSpec {
    pub cell: Option<[u32; 2]>,
    pub lonlat: Option<[f64; 2]>,
}

/// People who start from one place (`[[evacuees]]`): a road cell `[x, y]` or `[longitude,
/// latitude]` (snapped to the nearest road cell), exactly one of the two.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EvacueeGroup {
    pub start: Option<[u32; 2]>,
    pub start_lonlat: Option<[f64; 2]>,
    /// How many people leave from there (each counts in the summary and `compare`).
    #[serde(default = "one")]
    pub people: u32,
}
fn one() -> u32 {
    1
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EvacueeSection {
    /// Start cell `[x, y]`; the generated scene supplies one when absent.
    pub start: Option<[u32; 2]>,
    pub goal: Option<[u32; 2]>,
    /// Start and goal as `[longitude, latitude]` on a georeferenced map, snapped to the
    /// nearest road cell.
    pub start_lonlat: Option<[f64; 2]>,
    pub goal_lonlat: Option<[f64; 2]>,
    /// Exits (`[[evacuee.exits]]`): the planner routes to whichever is best. With none, the
    /// goal is the one exit; with some, a goal given as well is one more.
    #[serde(default)]
    pub exits: Vec<ExitSpec>,
    #[serde(default = "default_good_speed")]
    pub speed_good_mps: f64,
    #[serde(default = "default_bad_speed")]
    pub speed_bad_mps: f64,
}
fn default_good_speed() -> f64 {
    8.0
}
fn default_bad_speed() -> f64 {
    2.0
}
impl EvacueeSection {
    /// The evacuee's speeds on each road class.
    pub fn speeds(&self) -> Speeds {
        Speeds {
            good_mps: self.speed_good_mps,
            bad_mps: self.speed_bad_mps,
        }
    }
}

impl Default for EvacueeSection {
    fn default() -> Self {
        Self {
            start: None,
            goal: None,
            start_lonlat: None,
            goal_lonlat: None,
            exits: Vec::new(),
            speed_good_mps: default_good_speed(),
            speed_bad_mps: default_bad_speed(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    #[serde(default)]
    pub kind: PlannerKind,
    #[serde(default = "default_bad_cost")]
    pub bad_road_cost: f64,
    #[serde(default)]
    pub replan: ReplanPolicy,
    /// Time-aware planner: how long before the predicted fire the evacuee must pass each cell.
    #[serde(default = "default_margin")]
    pub safety_margin_s: f64,
}
fn default_margin() -> f64 {
    120.0
}
fn default_bad_cost() -> f64 {
    crate::plan::DEFAULT_BAD_ROAD_COST
}
impl Default for PlannerSection {
    fn default() -> Self {
        Self {
            kind: PlannerKind::default(),
            bad_road_cost: default_bad_cost(),
            replan: ReplanPolicy::default(),
            safety_margin_s: default_margin(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "default_step")]
    pub step_s: f64,
    #[serde(default = "default_duration")]
    pub duration_s: f64,
}
fn default_step() -> f64 {
    10.0
}
fn default_duration() -> f64 {
    3600.0
}
impl Default for RunSection {
    fn default() -> Self {
        Self {
            seed: 0,
            step_s: default_step(),
            duration_s: default_duration(),
        }
    }
}

/// How a fuel raster codes its fuel models.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum FuelCodes {
    /// LANDFIRE FBFM13: Anderson's 1–13; 91–99 not burnable.
    Fbfm13,
    /// LANDFIRE FBFM40: Scott & Burgan's 101–204; 91–99 not burnable.
    Fbfm40,
    /// ESA WorldCover 10 m land cover classes (10–100), mapped to fuel models for places
    /// outside LANDFIRE's reach (see `scenario::fuels::worldcover_fuel`).
    Worldcover,
}

/// `[fuels]`: fuel and canopy rasters in LANDFIRE's conventions (GeoTIFFs, paths relative to
/// the scenario file), resampled by nearest neighbour onto the georeferenced map.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuelsSection {
    /// Fuel model codes (FBFM13 or FBFM40).
    pub fuel_model: PathBuf,
    /// Which codes `fuel_model` holds.
    pub codes: FuelCodes,
    /// Canopy cover, percent (LANDFIRE CC). The four canopy rasters come together or not at all.
    pub canopy_cover: Option<PathBuf>,
    /// Canopy height, m × 10 (LANDFIRE CH).
    pub canopy_height: Option<PathBuf>,
    /// Canopy base height, m × 10 (LANDFIRE CBH).
    pub canopy_base_height: Option<PathBuf>,
    /// Canopy bulk density, kg/m³ × 100 (LANDFIRE CBD).
    pub canopy_bulk_density: Option<PathBuf>,
}

/// What a scenario file says.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    #[serde(default)]
    pub name: String,
    pub map: MapSource,
    #[serde(default)]
    pub terrain: TerrainSection,
    #[serde(default)]
    pub fire: FireSection,
    /// Fuel and canopy rasters (a georeferenced map only).
    pub fuels: Option<FuelsSection>,
    /// Firebrands and spot fires (Rothermel model).
    #[serde(default)]
    pub spotting: crate::fire::firebrands::SpotParams,
    #[serde(default = "default_weather")]
    pub weather: Vec<WeatherEntry>,
    #[serde(default)]
    pub smoke: SmokeSection,
    #[serde(default)]
    pub evacuee: EvacueeSection,
    /// More people at other starts, each with their own route and outcome (speeds and exits
    /// from `[evacuee]`). There is no congestion model: they do not slow each other down.
    #[serde(default)]
    pub evacuees: Vec<EvacueeGroup>,
    #[serde(default)]
    pub planner: PlannerSection,
    #[serde(default)]
    pub run: RunSection,
    /// The ensemble forecast the `robust` planner routes on.
    #[serde(default)]
    pub forecast: ForecastParams,
}
fn default_weather() -> Vec<WeatherEntry> {
    vec![WeatherEntry {
        time_s: 0.0,
        wind_speed_mps: 4.0,
        wind_from_deg: 250.0,
    }]
}
