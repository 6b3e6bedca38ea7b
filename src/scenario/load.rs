//! The ways to a [`Scenario`]: from a file, from TOML text, the embedded default, or a parsed
//! file. Resolving checks the values, loads the map, terrain and ignitions it names and places
//! the endpoints; each error names the field it comes from, and `from_toml` adds the line and
//! column.

use std::path::{Path, PathBuf};

use super::file::{FireSource, MapSource, ScenarioFile, default_radius};
use super::{DEFAULT_TOML, Scenario, ScenarioError, generate};
use crate::geo::{GeoError, Georef, LonLatBox};
use crate::grid::{Cell, Grid};
use crate::plan::Endpoint;
use crate::roads::RoadMap;
use crate::terrain::Heightfield;

/// What the map source gives: the map and what comes with it.
struct MapInputs {
    map: RoadMap,
    terrain: Heightfield,
    fuel: Grid<u8>,
    canopy: Option<crate::fire::landscape::CanopyLayers>,
    georef: Option<Georef>,
    /// Ignitions, start and goal of a generated scene (a file supplies its own).
    sources: Vec<FireSource>,
    start: Option<Cell>,
    goal: Option<Cell>,
    /// Names for the view's labels.
    places: Vec<crate::roads::Place>,
}

/// Errors of one scenario file.
struct Errors<'a> {
    path: &'a Path,
}

impl Errors<'_> {
    fn invalid(&self, field: &str, message: String) -> ScenarioError {
        ScenarioError::Invalid {
            path: self.path.to_path_buf(),
            at: None,
            field: field.to_string(),
            message,
        }
    }

    fn geo(&self, field: &str, source: GeoError) -> ScenarioError {
        ScenarioError::Geo {
            path: self.path.to_path_buf(),
            field: field.to_string(),
            source,
        }
    }

    /// A path the file names, relative to the file.
    fn beside(&self, rel: &Path) -> PathBuf {
        self.path
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(rel)
    }
}

impl Scenario {
    /// The embedded default scene.
    pub fn default_scene() -> Result<Self, ScenarioError> {
        Self::from_toml(DEFAULT_TOML, Path::new("<embedded default.toml>"))
    }

    /// Reads a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        /// A scenario is a page of settings; a bigger file is not one (and TOML's parsed form
        /// is many times its text).
        const MAX_SCENARIO_BYTES: u64 = 16 << 20;
        let text =
            crate::io::read_input_text_up_to(path, MAX_SCENARIO_BYTES).map_err(|source| {
                ScenarioError::Read {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates scenario text; `path` names it in errors and anchors relative paths.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| {
            let message = e.message().trim_end().to_string();
            // The parser's span is the table for an unknown key inside `[map]` (its tag makes
            // it buffer the table): put the error at the key itself.
            let unknown = message
                .strip_prefix("unknown field `")
                .and_then(|rest| rest.split_once('`'))
                .and_then(|(key, _)| super::locate::locate_key(text, key));
            let span = e.span().and_then(|r| {
                let before = text.get(..r.start)?;
                Some((
                    before.matches('\n').count() + 1,
                    before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
                ))
            });
            let at = unknown.or(span);
            // The line itself, as the parser's own report shows it, so the key is in view.
            let shown = at
                .and_then(|(line, _)| text.lines().nth(line - 1))
                .map(|l| format!("\n    {}", l.trim().chars().take(120).collect::<String>()))
                .unwrap_or_default();
            ScenarioError::Parse {
                path: path.to_path_buf(),
                at,
                message: format!("{message}{shown}"),
            }
        })?;
        Self::from_file(file, path).map_err(|e| match e {
            ScenarioError::Invalid {
                path,
                at: None,
                field,
                message,
            } => ScenarioError::Invalid {
                at: super::locate::locate(text, &field),
                path,
                field,
                message,
            },
            other => other,
        })
    }

    /// A scenario from its parsed file; `path` anchors the relative paths it names.
    pub fn from_file(file: ScenarioFile, path: &Path) -> Result<Self, ScenarioError> {
        resolve(file, path)
    }
}

fn resolve(file: ScenarioFile, path: &Path) -> Result<Scenario, ScenarioError> {
    let errors = Errors { path };
    super::validate::check(&file).map_err(|(field, message)| errors.invalid(&field, message))?;
    let MapInputs {
        map,
        terrain: map_terrain,
        fuel,
        canopy,
        georef,
        sources: scene_sources,
        start: scene_start,
        goal: scene_goal,
        places,
    } = map_inputs(&file, &errors)?;
    let terrain = terrain(&file, map_terrain, georef.as_ref(), &errors)?;
    let (fuel, canopy) = match &file.fuels {
        None => (fuel, canopy),
        Some(f) => super::fuels::load(f, &map, georef.as_ref(), |p| errors.beside(p), path)?,
    };
    let scene_sources = match &file.fire.detection {
        Some(rel) => detected_sources(&file, rel, georef.as_ref(), &errors)?,
        None => scene_sources,
    };
    let mut snapped = Vec::new();
    let mut lonlat = |field: &str, given: Option<[f64; 2]>| {
        lonlat_endpoint(&map, georef.as_ref(), field, given, &errors).map(|found| {
            found.map(|(asked, road)| {
                snapped.push((asked, road));
                road
            })
        })
    };
    let lonlat_start = lonlat("evacuee.start_lonlat", file.evacuee.start_lonlat)?;
    let lonlat_goal = lonlat("evacuee.goal_lonlat", file.evacuee.goal_lonlat)?;
    let sources = if file.fire.sources.is_empty() {
        scene_sources
    } else {
        file.fire.sources.clone()
    };
    check_sources(&map, &sources, &errors)?;
    let endpoint = |field: &str, which: Endpoint, given: Option<[u32; 2]>, other: Option<Cell>| {
        let cell = given
            .map(|[x, y]| Cell::new(x, y))
            .or(other)
            .ok_or_else(|| errors.invalid(field, "required for a map from a file".into()))?;
        check_endpoint(&map, &sources, field, which, cell, &errors)
    };
    /// Most people a scenario may place (each group is a run of its own).
    const MAX_GROUPS: usize = 10_000;
    let mut people = Vec::new();
    let start_given = file.evacuee.start.is_some() || file.evacuee.start_lonlat.is_some();
    if file.evacuees.is_empty() || start_given {
        people.push((
            endpoint(
                "evacuee.start",
                Endpoint::Start,
                file.evacuee.start,
                lonlat_start.or(scene_start),
            )?,
            1,
        ));
    }
    if file.evacuees.len() > MAX_GROUPS {
        return Err(errors.invalid(
            "evacuees",
            format!("{} groups; at most {MAX_GROUPS}", file.evacuees.len()),
        ));
    }
    for (i, g) in file.evacuees.iter().enumerate() {
        let field = format!("evacuees[{i}]");
        let cell = match (g.start, g.start_lonlat) {
            (Some([x, y]), None) => Cell::new(x, y),
            (None, Some(ll)) => {
                let at = format!("{field}.start_lonlat");
                let (asked, road) = lonlat_endpoint(&map, georef.as_ref(), &at, Some(ll), &errors)?
                    .ok_or_else(|| errors.invalid(&at, "no position given".into()))?;
                snapped.push((asked, road));
                road
            }
            _ => {
                return Err(errors.invalid(
                    &field,
                    "give exactly one of start = [x, y] or start_lonlat = [longitude, latitude]"
                        .into(),
                ));
            }
        };
        let cell = check_endpoint(
            &map,
            &sources,
            &format!("{field}.start"),
            Endpoint::Start,
            cell,
            &errors,
        )?;
        if !(1..=1_000_000).contains(&g.people) {
            return Err(errors.invalid(
                &format!("{field}.people"),
                format!("{} is outside 1–1 000 000", g.people),
            ));
        }
        people.push((cell, g.people));
    }
    let start = people[0].0;
    let mut exits = Vec::new();
    let goal_given = file
        .evacuee
        .goal
        .or(file.evacuee.goal_lonlat.map(|_| [0, 0]));
    if file.evacuee.exits.is_empty() || goal_given.is_some() {
        exits.push(endpoint(
            "evacuee.goal",
            Endpoint::Goal,
            file.evacuee.goal,
            lonlat_goal.or(scene_goal),
        )?);
    }
    for (i, spec) in file.evacuee.exits.iter().enumerate() {
        let field = format!("evacuee.exits[{i}]");
        let cell = match (spec.cell, spec.lonlat) {
            (Some([x, y]), None) => Cell::new(x, y),
            (None, Some(ll)) => {
                let at = format!("{field}.lonlat");
                let (asked, road) = lonlat_endpoint(&map, georef.as_ref(), &at, Some(ll), &errors)?
                    .ok_or_else(|| errors.invalid(&at, "no position given".into()))?;
                snapped.push((asked, road));
                road
            }
            _ => {
                return Err(errors.invalid(
                    &field,
                    "give exactly one of cell = [x, y] or lonlat = [longitude, latitude]".into(),
                ));
            }
        };
        let cell = check_endpoint(&map, &sources, &field, Endpoint::Goal, cell, &errors)?;
        if !exits.contains(&cell) {
            exits.push(cell);
        }
    }
    let goal = exits[0];
    check_forecast(&file, &map, &errors)?;
    check_world_size(&file, &map, &errors)?;
    Ok(Scenario {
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
        canopy: canopy.map(std::sync::Arc::new),
        sources,
        start,
        people,
        goal,
        exits,
        places,
        file,
    })
}

/// A map the budget's cells allow can still need more memory to simulate than the budget's
/// World bytes: refused here, before the World is built, with what it would take.
fn check_world_size(
    file: &ScenarioFile,
    map: &RoadMap,
    errors: &Errors<'_>,
) -> Result<(), ScenarioError> {
    let bytes = super::validate::world_bytes(file, map);
    crate::limits::current().world_bytes(bytes).map_err(|e| {
        errors.invalid(
            "map",
            format!(
                "a {} run on the {}×{} map: {e}; use a larger cell size or a smaller area",
                file.fire.model.name(),
                map.width(),
                map.height()
            ),
        )
    })
}

/// The `[forecast]` section: sensible values, and an ensemble that fits in memory.
fn check_forecast(
    file: &ScenarioFile,
    map: &RoadMap,
    errors: &Errors<'_>,
) -> Result<(), ScenarioError> {
    /// The most memory an ensemble's times may take (members × cells × 2 bytes).
    const MAX_ENSEMBLE_BYTES: u64 = 2 << 30;
    let f = &file.forecast;
    f.check()
        .map_err(|(field, message)| errors.invalid(&format!("forecast.{field}"), message))?;
    let cells = map.width() as usize * map.height() as usize;
    let bytes = f.bytes_for(cells);
    if bytes > MAX_ENSEMBLE_BYTES {
        return Err(errors.invalid(
            "forecast.members",
            format!(
                "{} members on a {}×{} map would take {:.1} GiB (at most {} GiB): use fewer members",
                f.members,
                map.width(),
                map.height(),
                bytes as f64 / f64::from(1u32 << 30),
                MAX_ENSEMBLE_BYTES >> 30
            ),
        ));
    }
    Ok(())
}

/// The map the file names, with the terrain, fuel and endpoints that come with it.
fn map_inputs(file: &ScenarioFile, errors: &Errors<'_>) -> Result<MapInputs, ScenarioError> {
    match &file.map {
        MapSource::Generated { size, seed } => Ok(generated(*size, *seed)),
        MapSource::File { path, cell_size_m } => {
            let full = errors.beside(path);
            let mut map = RoadMap::load(&full)
                .map_err(|source| ScenarioError::Map {
                    path: errors.path.to_path_buf(),
                    source,
                })?
                .map;
            map.set_cell_size_m(*cell_size_m);
            let (w, h) = (map.width(), map.height());
            let georef = Georef::read_sidecar(&full, w, h)
                .map_err(|source| errors.geo("map.path", source))?;
            Ok(MapInputs {
                fuel: Grid::new(w, h, file.fire.fuel_model),
                canopy: None,
                terrain: Heightfield::flat(w, h, *cell_size_m),
                map,
                georef,
                sources: Vec::new(),
                start: None,
                goal: None,
                places: Vec::new(),
            })
        }
        MapSource::Osm {
            path,
            cell_size_m,
            bbox,
            include_paths,
        } => {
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
                .map_err(|source| errors.geo("map.bbox", source))?;
            let imported = crate::geo::osm::import(
                &errors.beside(path),
                &crate::geo::osm::ImportOptions {
                    cell_size_m: *cell_size_m,
                    bbox,
                    include_paths: *include_paths,
                },
            )
            .map_err(|source| errors.geo("map.path", source))?;
            let (w, h) = (imported.map.width(), imported.map.height());
            // Roads are fuel breaks.
            let mut fuel = Grid::new(w, h, file.fire.fuel_model);
            for (c, class) in imported.map.classes().iter_cells() {
                if class.is_road() {
                    fuel[c] = 0;
                }
            }
            Ok(MapInputs {
                terrain: Heightfield::flat(w, h, *cell_size_m),
                map: imported.map,
                fuel,
                canopy: None,
                georef: Some(imported.georef),
                sources: Vec::new(),
                start: None,
                goal: None,
                places: imported.places,
            })
        }
    }
}

/// The generated mountain scene, its ignitions, start and goal.
fn generated(size: u32, seed: u64) -> MapInputs {
    let scene = generate::generate(size, seed);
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
    MapInputs {
        map: scene.map,
        terrain: scene.terrain,
        fuel: scene.fuel,
        canopy: Some(scene.canopy),
        georef: None,
        sources,
        start: Some(scene.start),
        goal: Some(scene.goal),
        places: scene
            .towns
            .iter()
            .enumerate()
            .map(|(k, &cell)| crate::roads::Place {
                name: generate::town_name(seed, k),
                kind: crate::roads::PlaceKind::Town,
                cell,
            })
            .collect(),
    }
}

/// The map's own terrain, or the elevation model the file names, sampled onto the map.
fn terrain(
    file: &ScenarioFile,
    map_terrain: Heightfield,
    georef: Option<&Georef>,
    errors: &Errors<'_>,
) -> Result<Heightfield, ScenarioError> {
    match (&file.terrain.dem, georef) {
        (None, _) => Ok(map_terrain),
        (Some(_), None) => Err(errors.invalid(
            "terrain.dem",
            "an elevation model needs a georeferenced map (kind = \"osm\", or a mask with a .geo.json beside it)".into(),
        )),
        (Some(rel), Some(g)) => {
            let dem = crate::geo::dem::Dem::load(&errors.beside(rel))
                .map_err(|source| errors.geo("terrain.dem", source))?;
            Ok(dem
                .to_terrain(g)
                .map_err(|source| errors.geo("terrain.dem", source))?
                .0)
        }
    }
}

/// One ignition at each fire cluster of a Sentinel-2 detection that falls on the map.
fn detected_sources(
    file: &ScenarioFile,
    rel: &Path,
    georef: Option<&Georef>,
    errors: &Errors<'_>,
) -> Result<Vec<FireSource>, ScenarioError> {
    let Some(g) = georef else {
        return Err(errors.invalid(
            "fire.detection",
            "ignitions from a detection need a georeferenced map".into(),
        ));
    };
    let full = errors.beside(rel);
    let detection = crate::geo::sentinel::detect(
        &full,
        &file.fire.detection_bands,
        crate::geo::sentinel::Baseline::Offset,
    )
    .map_err(|source| errors.geo("fire.detection", source))?;
    let cells = detection.ignitions_on(g);
    if cells.is_empty() {
        return Err(errors.invalid(
            "fire.detection",
            format!(
                "none of the {} fire clusters in {} falls on the map",
                detection.clusters.len(),
                full.display()
            ),
        ));
    }
    Ok(cells
        .into_iter()
        .map(|c| FireSource {
            x: c.x,
            y: c.y,
            start_s: 0.0,
            radius_cells: default_radius(),
        })
        .collect())
}

/// An endpoint given as `[lon, lat]`: the cell there and the nearest road cell to it.
fn lonlat_endpoint(
    map: &RoadMap,
    georef: Option<&Georef>,
    field: &str,
    given: Option<[f64; 2]>,
    errors: &Errors<'_>,
) -> Result<Option<(Cell, Cell)>, ScenarioError> {
    let Some([lon, lat]) = given else {
        return Ok(None);
    };
    let g = georef.ok_or_else(|| {
        errors.invalid(field, "longitude/latitude needs a georeferenced map".into())
    })?;
    let cell = g
        .cell_at_lonlat(lon, lat)
        .ok_or_else(|| errors.invalid(field, format!("({lon}, {lat}) is outside the map")))?;
    let (road, _) = map
        .nearest_traversable(cell, None)
        .ok_or_else(|| errors.invalid(field, "the map has no road".into()))?;
    Ok(Some((cell, road)))
}

fn check_sources(
    map: &RoadMap,
    sources: &[FireSource],
    errors: &Errors<'_>,
) -> Result<(), ScenarioError> {
    for (i, s) in sources.iter().enumerate() {
        if !map.contains(Cell::new(s.x, s.y)) {
            return Err(errors.invalid(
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
    Ok(())
}

/// `cell` as the start or goal: a road cell on the map, not on a fire burning from the start.
fn check_endpoint(
    map: &RoadMap,
    sources: &[FireSource],
    field: &str,
    which: Endpoint,
    cell: Cell,
    errors: &Errors<'_>,
) -> Result<Cell, ScenarioError> {
    crate::plan::check_endpoint(map, None, which, cell)
        .map_err(|e| errors.invalid(field, e.to_string()))?;
    if let Some(s) = sources
        .iter()
        .find(|s| s.start_s <= 0.0 && Cell::new(s.x, s.y).distance(cell) <= s.radius_cells.max(1.0))
    {
        return Err(errors.invalid(
            field,
            format!(
                "{which} {cell} is on a burning cell (the fire source at ({}, {}))",
                s.x, s.y
            ),
        ));
    }
    Ok(cell)
}
