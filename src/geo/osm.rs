//! OpenStreetMap roads → a road-condition grid.
//!
//! Reads `.osm` (XML), `.osm.gz` and `.osm.pbf`, streaming: the XML is read event by event and
//! only node coordinates and the highway ways are kept, never the document. Ways are projected
//! into the UTM zone of the area's centre and drawn with 4-connected lines (8-connected lines
//! break diagonal roads under the no-corner-cutting rule), as wide as their class.
//!
//! Road classes, first rule that applies:
//!
//! | tags | class | width |
//! |---|---|---|
//! | `area=yes`, or `highway` not listed below | not a road | |
//! | `smoothness` = bad, very_bad, horrible, very_horrible, impassable | bad | by `highway` |
//! | `surface` unpaved (unpaved, gravel, fine_gravel, compacted, dirt, earth, ground, grass, sand, mud, rock, pebblestone, woodchips, wood) | bad | by `highway` |
//! | `tracktype` = grade2 … grade5 | bad | by `highway` |
//! | `highway=track` (no grade, or grade1 → good) | bad | 5 m |
//! | `highway` = motorway, trunk (20 m), primary (14 m), secondary (12 m), tertiary (10 m), their `_link`s, unclassified, residential, living_street, road (8 m), service (6 m) | good | |
//! | `highway` = path, footway, bridleway, cycleway, steps, pedestrian | bad, only with `include_paths` | 3 m |
//!
//! A cell drawn by both classes is good (a paved road over a track it crosses).
//!
//! The files are read by [`super::osm_read`].

use std::path::Path;

use crate::geo::{GeoError, Georef, LonLatBox, Zone, utm};
use crate::grid::{Cell, Grid};
use crate::roads::demo::draw_line_4;
use crate::roads::{RoadClass, RoadMap};

pub use super::osm_read::{
    OsmContents, OsmPlace, OsmRoad, ReadCounts, classify, read_osm, read_osm_from, read_roads,
    read_roads_from,
};

/// What to take from the file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    pub cell_size_m: f64,
    /// Keep only what lies in this box (and size the grid by it); default: the roads' extent.
    pub bbox: Option<LonLatBox>,
    /// Footways, paths, steps and the like as bad roads.
    pub include_paths: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            cell_size_m: 10.0,
            bbox: None,
            include_paths: false,
        }
    }
}

/// A road grid made from OSM roads, with its georeference.
#[derive(Clone, Debug)]
pub struct Imported {
    pub map: RoadMap,
    pub georef: Georef,
    pub counts: ReadCounts,
    /// Named places on the grid: `place=*` nodes and one label per named main road.
    pub places: Vec<crate::roads::Place>,
}

/// The largest stretch of distances one UTM zone may give an imported grid (2 %: about 11°
/// from the central meridian at the equator, 16° at 45°).
pub const MAX_SCALE_ERROR: f64 = 0.02;

/// Projects and draws the roads of an OSM file.
pub fn import(path: &Path, options: &ImportOptions) -> Result<Imported, GeoError> {
    if !(options.cell_size_m.is_finite() && options.cell_size_m > 0.0) {
        return Err(GeoError::Invalid {
            message: format!("cell size {} m must be positive", options.cell_size_m),
        });
    }
    let read = read_osm(path, options.include_paths, options.bbox)?;
    let mut imported = draw_roads(path, &read.roads, read.counts, options)?;
    imported.places = place_labels(&read.roads, &read.places, &imported.georef);
    Ok(imported)
}

/// The labels of a grid: each place on it at its cell, and each main road's name once, at
/// the middle point of its longest stretch on the grid.
pub fn place_labels(
    roads: &[OsmRoad],
    places: &[OsmPlace],
    georef: &Georef,
) -> Vec<crate::roads::Place> {
    use crate::roads::{Place, PlaceKind};
    let mut out: Vec<Place> = places
        .iter()
        .filter_map(|p| {
            Some(Place {
                name: p.name.clone(),
                kind: p.kind,
                cell: georef.cell_at_lonlat(p.lon, p.lat)?,
            })
        })
        .collect();
    // Per road name: the longest stretch (most points on the grid) and its middle cell.
    let mut best: std::collections::BTreeMap<&str, (usize, crate::grid::Cell)> =
        std::collections::BTreeMap::new();
    for road in roads {
        let Some(name) = road.name.as_deref() else {
            continue;
        };
        let cells: Vec<crate::grid::Cell> = road
            .points
            .iter()
            .filter_map(|&(lon, lat)| georef.cell_at_lonlat(lon, lat))
            .collect();
        if let Some(&mid) = cells.get(cells.len() / 2)
            && best.get(name).is_none_or(|(n, _)| cells.len() > *n)
        {
            best.insert(name, (cells.len(), mid));
        }
    }
    out.extend(best.into_iter().map(|(name, (_, cell))| Place {
        name: name.to_string(),
        kind: PlaceKind::Road,
        cell,
    }));
    out.truncate(crate::roads::place::MAX_PLACES);
    out
}

/// Projects and draws roads already read from `path` (which names them in errors).
pub fn draw_roads(
    path: &Path,
    roads: &[OsmRoad],
    counts: ReadCounts,
    options: &ImportOptions,
) -> Result<Imported, GeoError> {
    if !(options.cell_size_m.is_finite() && options.cell_size_m > 0.0) {
        return Err(GeoError::Invalid {
            message: format!("cell size {} m must be positive", options.cell_size_m),
        });
    }
    let area = match options.bbox {
        Some(b) => b,
        None => {
            let mut b = LonLatBox {
                west: f64::INFINITY,
                south: f64::INFINITY,
                east: f64::NEG_INFINITY,
                north: f64::NEG_INFINITY,
            };
            for &(lon, lat) in roads.iter().flat_map(|r| &r.points) {
                b.west = b.west.min(lon);
                b.east = b.east.max(lon);
                b.south = b.south.min(lat);
                b.north = b.north.max(lat);
            }
            b
        }
    };
    area.check()?;
    let inside = roads
        .iter()
        .flat_map(|r| &r.points)
        .filter(|(lon, lat)| area.contains(*lon, *lat))
        .count();
    if inside == 0 {
        return Err(GeoError::Invalid {
            message: format!(
                "no road of {} lies in the bounding box {},{},{},{} (west,south,east,north)",
                path.display(),
                area.west,
                area.south,
                area.east,
                area.north
            ),
        });
    }
    let zone = Zone::containing(
        (area.west + area.east) / 2.0,
        (area.south + area.north) / 2.0,
    );
    // One UTM zone is the grid: refuse areas it cannot hold without distorting distances.
    if area.south < -80.0 || area.north > 84.0 {
        return Err(GeoError::Invalid {
            message: format!(
                "{}: roads from latitude {} to {}: the grid's projection (UTM) covers 80°S to \
                 84°N only; give a --bbox inside it",
                path.display(),
                area.south,
                area.north
            ),
        });
    }
    let stretch = zone.worst_scale_error(area.west, area.south, area.east, area.north);
    if stretch > MAX_SCALE_ERROR {
        return Err(GeoError::Invalid {
            message: format!(
                "{}: roads from longitude {} to {} are too wide for one UTM zone (zone {}): \
                 distances at the edge would be {:.1} % too long (at most {} %); give a \
                 smaller --bbox",
                path.display(),
                area.west,
                area.east,
                zone.number,
                stretch * 100.0,
                MAX_SCALE_ERROR * 100.0
            ),
        });
    }
    // The box's outline in UTM (its edges bow a little, so sample along them).
    let (mut e0, mut e1, mut n0, mut n1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for i in 0..=16 {
        let t = f64::from(i) / 16.0;
        let lon = area.west + t * (area.east - area.west);
        let lat = area.south + t * (area.north - area.south);
        for (lo, la) in [
            (lon, area.south),
            (lon, area.north),
            (area.west, lat),
            (area.east, lat),
        ] {
            let (e, n) = utm::forward(zone, lo, la);
            (e0, e1, n0, n1) = (e0.min(e), e1.max(e), n0.min(n), n1.max(n));
        }
    }
    let cs = options.cell_size_m;
    let (west, north) = ((e0 / cs).floor() * cs, (n1 / cs).ceil() * cs);
    let width = ((e1 - west) / cs).ceil().max(1.0);
    let height = ((north - n0) / cs).ceil().max(1.0);
    // The budget every map reader applies, so `plan` can read whatever is written here.
    let fits = width <= f64::from(u32::MAX) && height <= f64::from(u32::MAX);
    let checked = crate::limits::current().grid_cells(width as u64, height as u64);
    if let (false, _) | (_, Err(_)) = (fits, &checked) {
        let why = checked
            .err()
            .map_or_else(|| "too large".to_string(), |e| e.to_string());
        return Err(GeoError::Invalid {
            message: format!(
                "the grid of {} would be {width}×{height} cells: {why}; use a larger --cell-size-m or a smaller --bbox",
                path.display()
            ),
        });
    }
    let georef = Georef::new(zone, west, north, cs, width as u32, height as u32);
    let mut grid = Grid::new(georef.width, georef.height, RoadClass::Background);
    // Bad first, so good roads win where both are drawn.
    for class in [RoadClass::Bad, RoadClass::Good] {
        for road in roads.iter().filter(|r| r.class == class) {
            draw_road(&mut grid, &georef, road, options.bbox.as_ref());
        }
    }
    Ok(Imported {
        map: RoadMap::new(grid, cs),
        georef,
        counts,
        places: Vec::new(),
    })
}

fn draw_road(
    grid: &mut Grid<RoadClass>,
    georef: &Georef,
    road: &OsmRoad,
    clip: Option<&LonLatBox>,
) {
    let width_cells = (road.width_m / georef.cell_size_m).round().max(1.0) as u32;
    // The line's offset so a wide road is centred on it.
    let back = f64::from(width_cells - 1) / 2.0;
    let (w, h) = (f64::from(georef.width), f64::from(georef.height));
    let cells: Vec<Option<(i64, i64)>> = road
        .points
        .iter()
        .map(|&(lon, lat)| {
            if clip.is_some_and(|b| !b.contains(lon, lat)) {
                return None;
            }
            let (e, n) = utm::forward(georef.zone, lon, lat);
            let (x, y) = georef.cell_xy(e, n);
            Some(((x - back).floor() as i64, (y - back).floor() as i64))
        })
        .collect();
    for pair in cells.windows(2) {
        let (Some(a), Some(b)) = (pair[0], pair[1]) else {
            continue;
        };
        let far = |v: i64, size: f64| v < -2 || v as f64 > size + 2.0;
        if (far(a.0, w) && far(b.0, w)) || (far(a.1, h) && far(b.1, h)) {
            continue;
        }
        let clamp = |v: i64, size: f64| v.clamp(0, size as i64 - 1) as u32;
        // Endpoints on the grid (a clipped box keeps only points inside it, so this only trims
        // the part of a cell the rounding pushed out).
        let (ca, cb) = (
            Cell::new(clamp(a.0, w), clamp(a.1, h)),
            Cell::new(clamp(b.0, w), clamp(b.1, h)),
        );
        draw_line_4(grid, ca, cb, road.class, width_cells);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_class_table() {
        let c =
            |tags: &[(&'static str, &'static str)], paths| classify(tags.iter().copied(), paths);
        assert_eq!(
            c(&[("highway", "primary")], false),
            Some((RoadClass::Good, 14.0))
        );
        assert_eq!(
            c(&[("highway", "primary"), ("surface", "gravel")], false),
            Some((RoadClass::Bad, 14.0))
        );
        assert_eq!(
            c(&[("highway", "track")], false),
            Some((RoadClass::Bad, 5.0))
        );
        assert_eq!(
            c(&[("highway", "track"), ("tracktype", "grade1")], false),
            Some((RoadClass::Good, 5.0))
        );
        assert_eq!(
            c(
                &[("highway", "residential"), ("tracktype", "grade3")],
                false
            ),
            Some((RoadClass::Bad, 8.0))
        );
        assert_eq!(
            c(&[("highway", "service"), ("smoothness", "very_bad")], false),
            Some((RoadClass::Bad, 6.0))
        );
        assert_eq!(c(&[("highway", "footway")], false), None);
        assert_eq!(
            c(&[("highway", "footway")], true),
            Some((RoadClass::Bad, 3.0))
        );
        assert_eq!(c(&[("highway", "pedestrian"), ("area", "yes")], true), None);
        assert_eq!(c(&[("building", "yes")], true), None);
        assert_eq!(c(&[("highway", "construction")], true), None);
    }

    #[test]
    fn xml_roads_are_drawn_4_connected() {
        let xml = r#"<?xml version="1.0"?>
<osm version="0.6">
  <node id="1" lat="42.500" lon="1.500"/>
  <node id="2" lat="42.505" lon="1.506"/>
  <node id="3" lat="42.505" lon="1.500"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/></way>
  <way id="11"><nd ref="1"/><nd ref="3"/><tag k="highway" v="track"/></way>
  <way id="12"><nd ref="2"/><nd ref="3"/><tag k="waterway" v="river"/></way>
</osm>"#;
        let dir = std::env::temp_dir().join(format!("emberpath-osm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("tiny.osm");
        std::fs::write(&path, xml).expect("write");
        let imported = import(&path, &ImportOptions::default()).expect("import");
        assert_eq!(
            imported.counts,
            ReadCounts {
                nodes: 3,
                ways: 3,
                roads: 2
            }
        );
        let map = &imported.map;
        let (_, good, bad) = map.class_counts();
        assert!(good > 60 && bad > 40, "good {good}, bad {bad}");
        // One 4-connected network: the diagonal residential road and the track meet at node 1.
        let g = &imported.georef;
        assert!(g.cell_at_lonlat(1.5001, 42.5001).is_some());
        assert_eq!(map.largest_component_4(), (good + bad, good + bad));
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        std::io::Write::write_all(&mut gz, xml.as_bytes()).expect("gz");
        let gz_path = dir.join("tiny.osm.gz");
        std::fs::write(&gz_path, gz.finish().expect("gz")).expect("write");
        let again = import(&gz_path, &ImportOptions::default()).expect("gz import");
        assert_eq!(again.map.classes(), map.classes());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A way whose middle nodes the extract lacks becomes two roads, not one drawn across the
    /// gap, and a way with under two known nodes is dropped rather than refused.
    #[test]
    fn places_and_main_road_names_become_labels() {
        let xml = r#"<?xml version="1.0"?>
<osm version="0.6">
  <node id="1" lat="42.500" lon="1.500"><tag k="place" v="town"/><tag k="name" v=" Vella "/></node>
  <node id="2" lat="42.501" lon="1.510"/>
  <node id="3" lat="42.502" lon="1.520"/>
  <node id="4" lat="42.503" lon="1.530"><tag k="place" v="locality"/><tag k="name" v="Nowhere"/></node>
  <node id="5" lat="42.504" lon="1.505"><tag k="place" v="hamlet"/></node>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="primary"/><tag k="name" v="CG-2"/></way>
  <way id="11"><nd ref="3"/><nd ref="4"/><tag k="highway" v="residential"/><tag k="name" v="Carrer"/></way>
</osm>"#;
        let read =
            read_osm_from(Path::new("places.osm"), xml.as_bytes(), false, None).expect("reads");
        assert_eq!(read.places.len(), 1, "{:?}", read.places);
        assert_eq!(read.places[0].name, "Vella");
        assert_eq!(read.places[0].kind, crate::roads::PlaceKind::Town);
        let imported = draw_roads(
            Path::new("places.osm"),
            &read.roads,
            read.counts,
            &ImportOptions::default(),
        )
        .expect("draws");
        let labels = place_labels(&read.roads, &read.places, &imported.georef);
        let names: Vec<&str> = labels.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            ["Vella", "CG-2"],
            "a residential street is not labelled"
        );
        // The road's label is at its middle node (id 2).
        assert_eq!(
            Some(labels[1].cell),
            imported.georef.cell_at_lonlat(1.510, 42.501)
        );
        assert_eq!(
            Some(labels[0].cell),
            imported.georef.cell_at_lonlat(1.500, 42.500)
        );
    }

    #[test]
    fn ways_are_cut_where_their_nodes_are_missing() {
        let xml = r#"<osm version="0.6">
  <node id="1" lat="42.500" lon="1.500"/>
  <node id="2" lat="42.500" lon="1.501"/>
  <node id="4" lat="42.510" lon="1.510"/>
  <node id="5" lat="42.510" lon="1.511"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="5"/><tag k="highway" v="residential"/></way>
  <way id="11"><nd ref="5"/><nd ref="6"/><tag k="highway" v="residential"/></way>
</osm>"#;
        let (roads, counts) =
            read_roads_from(Path::new("cut.osm"), xml.as_bytes(), false, None).expect("reads");
        assert_eq!(counts.ways, 2);
        let points: Vec<usize> = roads.iter().map(|r| r.points.len()).collect();
        assert_eq!(points, vec![2, 2]);
        assert_eq!(roads[0].points[1], (1.501, 42.5));
        assert_eq!(roads[1].points[0], (1.51, 42.51));
        // With a box, nodes outside it are not kept at all.
        let keep = LonLatBox {
            west: 1.49,
            south: 42.49,
            east: 1.505,
            north: 42.505,
        };
        let (roads, _) = read_roads_from(Path::new("cut.osm"), xml.as_bytes(), false, Some(keep))
            .expect("reads");
        assert_eq!(roads.len(), 1);
    }
}
