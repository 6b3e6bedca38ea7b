//! Scenarios: what a run starts from, as written in a TOML file (unknown keys are rejected), or
//! the embedded default scene made by [`generate`].
//!
//! Wind is given as its speed in m/s and the direction it blows **from**, in degrees clockwise
//! from north (270 = a west wind, blowing towards the east), as weather reports give it.

pub mod generate;

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::geo::{GeoError, Georef, LonLatBox};
use crate::grid::{Cell, Grid};
use crate::roads::{MapError, RoadMap};
use crate::terrain::Heightfield;

/// Errors while loading a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The TOML parser's message names the line, column and field.
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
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

fn default_cell_size() -> f64 {
    generate::DEFAULT_CELL_SIZE_M
}
fn default_size() -> u32 {
    generate::DEFAULT_SIZE
}

/// Where the road map comes from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "kebab-case")]
pub enum MapSource {
    /// The generated mountain scene (with terrain, fuels, towns and ignitions of its own).
    Generated {
        #[serde(default = "default_size")]
        size: u32,
        #[serde(default)]
        seed: u64,
    },
    /// A colour mask (green good, white bad, black background) or a Moving AI `.map`; the path is
    /// relative to the scenario file.
    File {
        path: PathBuf,
        #[serde(default = "default_cell_size")]
        cell_size_m: f64,
    },
    /// An OpenStreetMap extract (`.osm`, `.osm.gz`, `.osm.pbf`), drawn into a georeferenced
    /// grid (see `geo::osm` for the road classes); relative to the scenario file.
    Osm {
        path: PathBuf,
        #[serde(default = "default_osm_cell_size")]
        cell_size_m: f64,
        /// `[west, south, east, north]`, degrees.
        bbox: Option<[f64; 4]>,
        #[serde(default)]
        include_paths: bool,
    },
}
fn default_osm_cell_size() -> f64 {
    10.0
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
fn default_radius() -> f64 {
    2.0
}

/// The wind from a time on.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WeatherEntry {
    pub time_s: f64,
    pub wind_speed_mps: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub wind_from_deg: f64,
}

/// Which fire model runs.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FireModelKind {
    #[default]
    Paper,
    Rothermel,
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
    /// Rothermel model: fuel model used where a file map has no fuel raster.
    #[serde(default = "default_fuel")]
    pub fuel_model: u8,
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

impl Default for FireSection {
    fn default() -> Self {
        Self {
            model: FireModelKind::default(),
            sources: Vec::new(),
            max_turn_deg: default_turn(),
            spread_probability: default_p(),
            fuel_model: default_fuel(),
            detection: None,
            detection_bands: Vec::new(),
        }
    }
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
impl Default for EvacueeSection {
    fn default() -> Self {
        Self {
            start: None,
            goal: None,
            start_lonlat: None,
            goal_lonlat: None,
            speed_good_mps: default_good_speed(),
            speed_bad_mps: default_bad_speed(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlannerSection {
    #[serde(default = "default_planner")]
    pub kind: String,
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
fn default_planner() -> String {
    "optimal".into()
}
fn default_bad_cost() -> f64 {
    crate::plan::DEFAULT_BAD_ROAD_COST
}
impl Default for PlannerSection {
    fn default() -> Self {
        Self {
            kind: default_planner(),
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
    #[serde(default = "default_weather")]
    pub weather: Vec<WeatherEntry>,
    #[serde(default)]
    pub smoke: SmokeSection,
    #[serde(default)]
    pub evacuee: EvacueeSection,
    #[serde(default)]
    pub planner: PlannerSection,
    #[serde(default)]
    pub run: RunSection,
}
fn default_weather() -> Vec<WeatherEntry> {
    vec![WeatherEntry {
        time_s: 0.0,
        wind_speed_mps: 4.0,
        wind_from_deg: 250.0,
    }]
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
    pub sources: Vec<FireSource>,
    pub start: Cell,
    pub goal: Cell,
}

/// Line and column (1-based) of a field such as `weather[1].wind_from_deg` in TOML text: of the
/// deepest part of the path that is written there (the table when the key itself is missing).
fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    use toml_edit::Item;
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let span_of = |item: &Item| match item {
        Item::Value(v) => v.span(),
        Item::Table(t) => t.span(),
        Item::ArrayOfTables(a) => a.span(),
        Item::None => None,
    };
    let mut item = doc.as_item();
    let mut span = None;
    for part in field.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let Some(next) = item.get(name) else { break };
        item = next;
        span = span_of(item).or(span);
        if let Some(i) = index {
            let Some(next) = item.get(i) else { break };
            item = next;
            span = span_of(item).or(span);
        }
    }
    let offset = span?.start;
    let before = text.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

impl Scenario {
    /// The embedded default scene.
    pub fn default_scene() -> Result<Self, ScenarioError> {
        Self::from_toml(DEFAULT_TOML, Path::new("<embedded default.toml>"))
    }

    /// Reads a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates scenario text; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        Self::from_file(file, path).map_err(|e| match e {
            ScenarioError::Invalid {
                path,
                at: None,
                field,
                message,
            } => ScenarioError::Invalid {
                at: locate(text, &field),
                path,
                field,
                message,
            },
            other => other,
        })
    }

    fn from_file(file: ScenarioFile, path: &Path) -> Result<Self, ScenarioError> {
        let invalid = |field: &str, message: String| ScenarioError::Invalid {
            path: path.to_path_buf(),
            at: None,
            field: field.to_string(),
            message,
        };
        if file.weather.is_empty() {
            return Err(invalid("weather", "at least one entry is needed".into()));
        }
        for (i, w) in file.weather.iter().enumerate() {
            if !(0.0..=360.0).contains(&w.wind_from_deg) {
                return Err(invalid(
                    &format!("weather[{i}].wind_from_deg"),
                    format!("{} is outside 0–360 degrees", w.wind_from_deg),
                ));
            }
            if !(w.wind_speed_mps.is_finite() && w.wind_speed_mps >= 0.0) {
                return Err(invalid(
                    &format!("weather[{i}].wind_speed_mps"),
                    "must be 0 or more".into(),
                ));
            }
        }
        if !(file.run.step_s > 0.0 && file.run.duration_s > 0.0) {
            return Err(invalid(
                "run",
                "step_s and duration_s must be positive".into(),
            ));
        }
        let geo = |field: &str, source: GeoError| ScenarioError::Geo {
            path: path.to_path_buf(),
            field: field.to_string(),
            source,
        };
        let (map, terrain, fuel, gen_sources, gen_start, gen_goal, georef) = match &file.map {
            MapSource::Generated { size, seed } => {
                let scene = generate::generate(*size, *seed);
                let sources = scene
                    .ignitions
                    .iter()
                    .map(|c| FireSource {
                        x: c.x,
                        y: c.y,
                        start_s: 0.0,
                        radius_cells: default_radius(),
                    })
                    .collect();
                (
                    scene.map,
                    scene.terrain,
                    scene.fuel,
                    sources,
                    Some(scene.start),
                    Some(scene.goal),
                    None,
                )
            }
            MapSource::File {
                path: rel,
                cell_size_m,
            } => {
                let full = path.parent().unwrap_or_else(|| Path::new(".")).join(rel);
                let mut map = RoadMap::load(&full)
                    .map_err(|source| ScenarioError::Map {
                        path: path.to_path_buf(),
                        source,
                    })?
                    .map;
                map.set_cell_size_m(*cell_size_m);
                let (w, h) = (map.width(), map.height());
                let fuel = Grid::new(w, h, file.fire.fuel_model);
                let georef = Georef::read_sidecar(&full)
                    .map_err(|source| geo("map.path", source))?
                    .filter(|g| g.width == w && g.height == h);
                (
                    map,
                    Heightfield::flat(w, h, *cell_size_m),
                    fuel,
                    Vec::new(),
                    None,
                    None,
                    georef,
                )
            }
            MapSource::Osm {
                path: rel,
                cell_size_m,
                bbox,
                include_paths,
            } => {
                let full = path.parent().unwrap_or_else(|| Path::new(".")).join(rel);
                let bbox = bbox
                    .map(|[west, south, east, north]| {
                        let b = LonLatBox {
                            west,
                            south,
                            east,
                            north,
                        };
                        b.check().map(|()| b)
                    })
                    .transpose()
                    .map_err(|source| geo("map.bbox", source))?;
                let imported = crate::geo::osm::import(
                    &full,
                    &crate::geo::osm::ImportOptions {
                        cell_size_m: *cell_size_m,
                        bbox,
                        include_paths: *include_paths,
                    },
                )
                .map_err(|source| geo("map.path", source))?;
                let (w, h) = (imported.map.width(), imported.map.height());
                // Roads are fuel breaks.
                let mut fuel = Grid::new(w, h, file.fire.fuel_model);
                for (c, class) in imported.map.classes().iter_cells() {
                    if class.is_road() {
                        fuel[c] = 0;
                    }
                }
                (
                    imported.map,
                    Heightfield::flat(w, h, *cell_size_m),
                    fuel,
                    Vec::new(),
                    None,
                    None,
                    Some(imported.georef),
                )
            }
        };
        let terrain = match (&file.terrain.dem, &georef) {
            (None, _) => terrain,
            (Some(_), None) => {
                return Err(invalid(
                    "terrain.dem",
                    "an elevation model needs a georeferenced map (kind = \"osm\", or a mask with a .geo.json beside it)".into(),
                ));
            }
            (Some(rel), Some(g)) => {
                let full = path.parent().unwrap_or_else(|| Path::new(".")).join(rel);
                let dem = crate::geo::dem::Dem::load(&full)
                    .map_err(|source| geo("terrain.dem", source))?;
                dem.to_terrain(g)
                    .map_err(|source| geo("terrain.dem", source))?
                    .0
            }
        };
        let mut gen_sources = gen_sources;
        if let Some(rel) = &file.fire.detection {
            let Some(g) = &georef else {
                return Err(invalid(
                    "fire.detection",
                    "ignitions from a detection need a georeferenced map".into(),
                ));
            };
            let full = path.parent().unwrap_or_else(|| Path::new(".")).join(rel);
            let detection = crate::geo::sentinel::detect(
                &full,
                &file.fire.detection_bands,
                crate::geo::sentinel::Baseline::Offset,
            )
            .map_err(|source| geo("fire.detection", source))?;
            let cells = detection.ignitions_on(g);
            if cells.is_empty() {
                return Err(invalid(
                    "fire.detection",
                    format!(
                        "none of the {} fire clusters in {} falls on the map",
                        detection.clusters.len(),
                        full.display()
                    ),
                ));
            }
            gen_sources = cells
                .into_iter()
                .map(|c| FireSource {
                    x: c.x,
                    y: c.y,
                    start_s: 0.0,
                    radius_cells: default_radius(),
                })
                .collect();
        }
        let mut snapped = Vec::new();
        let mut lonlat_endpoint =
            |field: &str, given: Option<[f64; 2]>| -> Result<Option<Cell>, ScenarioError> {
                let Some([lon, lat]) = given else {
                    return Ok(None);
                };
                let g = georef.as_ref().ok_or_else(|| {
                    invalid(field, "longitude/latitude needs a georeferenced map".into())
                })?;
                let cell = g
                    .cell_at_lonlat(lon, lat)
                    .ok_or_else(|| invalid(field, format!("({lon}, {lat}) is outside the map")))?;
                let (road, _) = map
                    .nearest_traversable(cell, None)
                    .ok_or_else(|| invalid(field, "the map has no road".into()))?;
                snapped.push((cell, road));
                Ok(Some(road))
            };
        let gen_start =
            lonlat_endpoint("evacuee.start_lonlat", file.evacuee.start_lonlat)?.or(gen_start);
        let gen_goal =
            lonlat_endpoint("evacuee.goal_lonlat", file.evacuee.goal_lonlat)?.or(gen_goal);
        let sources = if file.fire.sources.is_empty() {
            gen_sources
        } else {
            file.fire.sources.clone()
        };
        for (i, s) in sources.iter().enumerate() {
            if !map.contains(Cell::new(s.x, s.y)) {
                return Err(invalid(
                    &format!("fire.sources[{i}]"),
                    format!(
                        "ignition ({}, {}) is outside the {}×{} map",
                        s.x,
                        s.y,
                        map.width(),
                        map.height()
                    ),
                ));
            }
        }
        use crate::plan::Endpoint;
        let endpoint =
            |field: &str, which: Endpoint, given: Option<[u32; 2]>, generated: Option<Cell>| {
                let cell = given
                    .map(|[x, y]| Cell::new(x, y))
                    .or(generated)
                    .ok_or_else(|| invalid(field, "required for a map from a file".into()))?;
                crate::plan::check_endpoint(&map, None, which, cell)
                    .map_err(|e| invalid(field, e.to_string()))?;
                if let Some(s) = sources.iter().find(|s| {
                    s.start_s <= 0.0
                        && Cell::new(s.x, s.y).distance(cell) <= s.radius_cells.max(1.0)
                }) {
                    return Err(invalid(
                        field,
                        format!(
                            "{which} {cell} is on a burning cell (the fire source at ({}, {}))",
                            s.x, s.y
                        ),
                    ));
                }
                Ok::<Cell, ScenarioError>(cell)
            };
        let start = endpoint(
            "evacuee.start",
            Endpoint::Start,
            file.evacuee.start,
            gen_start,
        )?;
        let goal = endpoint("evacuee.goal", Endpoint::Goal, file.evacuee.goal, gen_goal)?;
        if file
            .planner
            .kind
            .parse::<crate::plan::PlannerKind>()
            .is_err()
            && file.planner.kind != "time-aware"
        {
            return Err(invalid(
                "planner.kind",
                format!(
                    "unknown planner {:?}; choose optimal, paper, paper-compat or time-aware",
                    file.planner.kind
                ),
            ));
        }
        Ok(Self {
            name: if file.name.is_empty() {
                path.display().to_string()
            } else {
                file.name.clone()
            },
            map,
            terrain,
            georef,
            snapped,
            fuel,
            sources,
            start,
            goal,
            file,
        })
    }

    /// The wind at `time_s`: the last entry at or before it (the first before the schedule).
    pub fn wind_at(&self, time_s: f64) -> WeatherEntry {
        self.file
            .weather
            .iter()
            .rev()
            .find(|w| w.time_s <= time_s)
            .or(self.file.weather.first())
            .copied()
            .unwrap_or(WeatherEntry {
                time_s: 0.0,
                wind_speed_mps: 0.0,
                wind_from_deg: 0.0,
            })
    }
}
