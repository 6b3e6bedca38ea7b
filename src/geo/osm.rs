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

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::Path;

use crate::geo::{GeoError, Georef, LonLatBox, Zone, utm};
use crate::grid::{Cell, Grid};
use crate::roads::demo::draw_line_4;
use crate::roads::{RoadClass, RoadMap};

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

/// A road from the file: its class, its drawn width and its points (longitude, latitude).
#[derive(Clone, Debug, PartialEq)]
pub struct OsmRoad {
    pub class: RoadClass,
    pub width_m: f64,
    pub points: Vec<(f64, f64)>,
}

/// What was read, for the user's information.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadCounts {
    pub nodes: usize,
    pub ways: usize,
    pub roads: usize,
}

/// The class and width of a way from its tags, or `None` when it is not a road we draw.
pub fn classify<'a>(
    tags: impl IntoIterator<Item = (&'a str, &'a str)>,
    include_paths: bool,
) -> Option<(RoadClass, f64)> {
    let (mut highway, mut surface, mut tracktype, mut smoothness, mut area) =
        (None, None, None, None, false);
    for (k, v) in tags {
        match k {
            "highway" => highway = Some(v),
            "surface" => surface = Some(v),
            "tracktype" => tracktype = Some(v),
            "smoothness" => smoothness = Some(v),
            "area" => area = v == "yes",
            _ => {}
        }
    }
    if area {
        return None;
    }
    let (base, width_m) = match highway? {
        "motorway" | "trunk" | "motorway_link" | "trunk_link" => (RoadClass::Good, 20.0),
        "primary" | "primary_link" => (RoadClass::Good, 14.0),
        "secondary" | "secondary_link" => (RoadClass::Good, 12.0),
        "tertiary" | "tertiary_link" => (RoadClass::Good, 10.0),
        "unclassified" | "residential" | "living_street" | "road" => (RoadClass::Good, 8.0),
        "service" => (RoadClass::Good, 6.0),
        "track" => (
            if tracktype == Some("grade1") {
                RoadClass::Good
            } else {
                RoadClass::Bad
            },
            5.0,
        ),
        "path" | "footway" | "bridleway" | "cycleway" | "steps" | "pedestrian" if include_paths => {
            (RoadClass::Bad, 3.0)
        }
        _ => return None,
    };
    let rough = matches!(
        smoothness,
        Some("bad" | "very_bad" | "horrible" | "very_horrible" | "impassable")
    ) || matches!(
        surface,
        Some(
            "unpaved"
                | "gravel"
                | "fine_gravel"
                | "compacted"
                | "dirt"
                | "earth"
                | "ground"
                | "grass"
                | "sand"
                | "mud"
                | "rock"
                | "pebblestone"
                | "woodchips"
                | "wood"
        )
    ) || matches!(tracktype, Some("grade2" | "grade3" | "grade4" | "grade5"));
    Some((if rough { RoadClass::Bad } else { base }, width_m))
}

/// Collects nodes and classified ways, then resolves the ways' points.
#[derive(Default)]
struct Collector {
    nodes: HashMap<i64, (f64, f64)>,
    ways: Vec<(RoadClass, f64, Vec<i64>)>,
    counts: ReadCounts,
}

impl Collector {
    fn node(&mut self, id: i64, lon: f64, lat: f64) {
        self.counts.nodes += 1;
        self.nodes.insert(id, (lon, lat));
    }

    fn finish(self) -> (Vec<OsmRoad>, ReadCounts) {
        let mut counts = self.counts;
        let roads: Vec<OsmRoad> = self
            .ways
            .into_iter()
            .filter_map(|(class, width_m, refs)| {
                let points: Vec<(f64, f64)> = refs
                    .iter()
                    .filter_map(|r| self.nodes.get(r).copied())
                    .collect();
                (points.len() >= 2).then_some(OsmRoad {
                    class,
                    width_m,
                    points,
                })
            })
            .collect();
        counts.roads = roads.len();
        (roads, counts)
    }
}

/// Reads the roads of an OSM file (`.osm`, `.osm.gz`, `.osm.pbf`).
pub fn read_roads(
    path: &Path,
    include_paths: bool,
) -> Result<(Vec<OsmRoad>, ReadCounts), GeoError> {
    let name = path.to_string_lossy().to_lowercase();
    let mut collector = Collector::default();
    if name.ends_with(".pbf") {
        read_pbf(path, include_paths, &mut collector)?;
    } else {
        let file = std::fs::File::open(path).map_err(|source| GeoError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let mut reader = BufReader::with_capacity(1 << 16, file);
        let gz = reader
            .fill_buf()
            .map_err(|source| GeoError::Read {
                path: path.to_path_buf(),
                source,
            })?
            .starts_with(&[0x1f, 0x8b]);
        if gz {
            let decoder =
                BufReader::with_capacity(1 << 16, flate2::read::MultiGzDecoder::new(reader));
            read_xml(path, decoder, include_paths, &mut collector, true)?;
        } else if name.ends_with(".gz") {
            return Err(GeoError::format(path, "not a gzip file (no gzip header)"));
        } else {
            read_xml(path, reader, include_paths, &mut collector, false)?;
        }
    }
    if collector.counts.ways == 0 {
        return Err(GeoError::format(
            path,
            format!(
                "no ways in the file ({} nodes): an OSM extract with roads is needed",
                collector.counts.nodes
            ),
        ));
    }
    let (roads, counts) = collector.finish();
    if roads.is_empty() {
        return Err(GeoError::format(
            path,
            format!(
                "none of the {} ways is a road (no usable highway=* tags)",
                counts.ways
            ),
        ));
    }
    Ok((roads, counts))
}

fn attr(e: &quick_xml::events::BytesStart, key: &[u8]) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key)
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
}

/// A way being read from XML: its node references and its tags.
type OpenWay = (Vec<i64>, Vec<(String, String)>);

fn read_xml(
    path: &Path,
    input: impl BufRead,
    include_paths: bool,
    out: &mut Collector,
    gz: bool,
) -> Result<(), GeoError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_reader(input);
    let mut buf = Vec::new();
    // The way being read: its node references and tags.
    let mut way: Option<OpenWay> = None;
    let mut saw_osm = false;
    loop {
        let event = reader.read_event_into(&mut buf).map_err(|e| {
            let what = if gz && matches!(e, quick_xml::Error::Io(_)) {
                "corrupt gzip stream"
            } else {
                "not valid OSM XML"
            };
            GeoError::format(
                path,
                format!("{what} at byte {}: {e}", reader.buffer_position()),
            )
        })?;
        match event {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"osm" => saw_osm = true,
                b"node" => {
                    let parse = |k: &[u8]| attr(&e, k).and_then(|v| v.parse::<f64>().ok());
                    if let (Some(id), Some(lat), Some(lon)) = (
                        attr(&e, b"id").and_then(|v| v.parse::<i64>().ok()),
                        parse(b"lat"),
                        parse(b"lon"),
                    ) {
                        out.node(id, lon, lat);
                    }
                }
                b"way" => way = Some((Vec::new(), Vec::new())),
                b"nd" => {
                    if let (Some((refs, _)), Some(r)) =
                        (way.as_mut(), attr(&e, b"ref").and_then(|v| v.parse().ok()))
                    {
                        refs.push(r);
                    }
                }
                b"tag" => {
                    if let (Some((_, tags)), Some(k), Some(v)) =
                        (way.as_mut(), attr(&e, b"k"), attr(&e, b"v"))
                    {
                        tags.push((k, v));
                    }
                }
                _ => {}
            },
            Event::End(e) if e.name().as_ref() == b"way" => {
                if let Some((refs, tags)) = way.take() {
                    out.counts.ways += 1;
                    let tags = tags.iter().map(|(k, v)| (k.as_str(), v.as_str()));
                    if let Some((class, width)) = classify(tags, include_paths) {
                        out.ways.push((class, width, refs));
                    }
                }
            }
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if !saw_osm {
        return Err(GeoError::format(
            path,
            "not an OSM XML file (no <osm> element)",
        ));
    }
    Ok(())
}

fn read_pbf(path: &Path, include_paths: bool, out: &mut Collector) -> Result<(), GeoError> {
    use osmpbf::{Element, ElementReader};
    let reader = ElementReader::from_path(path).map_err(|e| pbf_error(path, e))?;
    reader
        .for_each(|element| match element {
            Element::Node(n) => out.node(n.id(), n.lon(), n.lat()),
            Element::DenseNode(n) => out.node(n.id(), n.lon(), n.lat()),
            Element::Way(w) => {
                out.counts.ways += 1;
                if let Some((class, width)) = classify(w.tags(), include_paths) {
                    out.ways.push((class, width, w.refs().collect()));
                }
            }
            Element::Relation(_) => {}
        })
        .map_err(|e| pbf_error(path, e))
}

fn pbf_error(path: &Path, e: osmpbf::Error) -> GeoError {
    match e.into_kind() {
        osmpbf::ErrorKind::Io(source) => GeoError::Read {
            path: path.to_path_buf(),
            source,
        },
        other => GeoError::format(path, format!("not a valid OSM PBF file: {other:?}")),
    }
}

/// A road grid made from OSM roads, with its georeference.
#[derive(Clone, Debug)]
pub struct Imported {
    pub map: RoadMap,
    pub georef: Georef,
    pub counts: ReadCounts,
}

/// Projects and draws the roads of an OSM file.
pub fn import(path: &Path, options: &ImportOptions) -> Result<Imported, GeoError> {
    if !(options.cell_size_m.is_finite() && options.cell_size_m > 0.0) {
        return Err(GeoError::Invalid {
            message: format!("cell size {} m must be positive", options.cell_size_m),
        });
    }
    let (roads, counts) = read_roads(path, options.include_paths)?;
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
                "no road of {} lies in the bounding box {:?}",
                path.display(),
                area
            ),
        });
    }
    let zone = Zone::containing(
        (area.west + area.east) / 2.0,
        (area.south + area.north) / 2.0,
    );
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
    if width * height > 2.0e8 {
        return Err(GeoError::Invalid {
            message: format!(
                "the grid would be {width}×{height} cells; use a larger --cell-size-m or a smaller --bbox"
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
    }
}
