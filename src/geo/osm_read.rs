//! Reading OpenStreetMap files: `.osm` (XML), `.osm.gz` and `.osm.pbf`, streaming (the XML
//! event by event, the PBF blob by blob), keeping only node coordinates and the highway ways,
//! each classified by its tags ([`classify`], the table in [`super::osm`]). Every stream is
//! bounded by the budget: decompressed bytes, one XML tag or text run, nodes kept.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::Path;

use crate::geo::{GeoError, LonLatBox};
use crate::roads::RoadClass;
use crate::roads::place::{MAX_PLACES, PlaceKind, clean_name};

/// A road from the file: its class, its drawn width and its points (longitude, latitude).
#[derive(Clone, Debug, PartialEq)]
pub struct OsmRoad {
    pub class: RoadClass,
    pub width_m: f64,
    pub points: Vec<(f64, f64)>,
    /// The `name` of a main road (motorway, trunk, primary, secondary), for its label.
    pub name: Option<String>,
}

/// A named place from the file (a `place=city|town|village|hamlet` node), at its longitude
/// and latitude.
#[derive(Clone, Debug, PartialEq)]
pub struct OsmPlace {
    pub name: String,
    pub kind: PlaceKind,
    pub lon: f64,
    pub lat: f64,
}

/// The label of a node's tags: its cleaned `name` and kind, if it is a place worth one.
fn place_of<'a>(tags: impl IntoIterator<Item = (&'a str, &'a str)>) -> Option<(String, PlaceKind)> {
    let (mut name, mut kind) = (None, None);
    for (k, v) in tags {
        match k {
            "name" => name = clean_name(v),
            "place" => kind = PlaceKind::from_osm_place(v),
            _ => {}
        }
    }
    Some((name?, kind?))
}

/// The name of a way's tags worth a road label: a main road's `name`.
fn main_road_name<'a>(tags: impl IntoIterator<Item = (&'a str, &'a str)>) -> Option<String> {
    let (mut name, mut main) = (None, false);
    for (k, v) in tags {
        match k {
            "name" => name = clean_name(v),
            "highway" => {
                main = matches!(v, "motorway" | "trunk" | "primary" | "secondary");
            }
            _ => {}
        }
    }
    name.filter(|_| main)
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
    ways: Vec<(RoadClass, f64, Vec<i64>, Option<String>)>,
    /// Named places, at most [`MAX_PLACES`] (the rest are dropped: they are labels only).
    places: Vec<OsmPlace>,
    counts: ReadCounts,
    /// Only nodes in this box are kept (the rest would be clipped when drawing anyway).
    keep: Option<LonLatBox>,
    max_nodes: u64,
    /// Set when the budget of nodes was reached (PBF's reader cannot be stopped mid-way).
    too_many_nodes: bool,
    /// The first node whose coordinates no place on Earth has (id, lon, lat), and how many.
    first_impossible: Option<(i64, f64, f64)>,
    impossible: usize,
}

impl Collector {
    fn new(keep: Option<LonLatBox>) -> Self {
        Self {
            keep,
            max_nodes: crate::limits::current().max_osm_nodes,
            ..Default::default()
        }
    }

    fn node(&mut self, id: i64, lon: f64, lat: f64) {
        self.counts.nodes += 1;
        // NaN fails both ranges.
        if !((-180.0..=180.0).contains(&lon) && (-90.0..=90.0).contains(&lat)) {
            self.impossible += 1;
            self.first_impossible.get_or_insert((id, lon, lat));
            return;
        }
        if self.keep.is_some_and(|b| !b.contains(lon, lat)) {
            return;
        }
        if self.nodes.len() as u64 >= self.max_nodes {
            self.too_many_nodes = true;
            return;
        }
        self.nodes.insert(id, (lon, lat));
    }

    /// A node's tags: a place worth a label is kept when the node itself was (in the box).
    fn node_tags(&mut self, id: i64, tags: Option<(String, PlaceKind)>) {
        if let (Some((name, kind)), Some(&(lon, lat))) = (tags, self.nodes.get(&id))
            && self.places.len() < MAX_PLACES
        {
            self.places.push(OsmPlace {
                name,
                kind,
                lon,
                lat,
            });
        }
    }

    fn check_nodes(&self, path: &Path) -> Result<(), GeoError> {
        if self.too_many_nodes {
            return Err(GeoError::format(
                path,
                format!(
                    "more than {} nodes to keep, over the limit (raise it with EMBERPATH_MAX_OSM_NODES, or give a smaller --bbox)",
                    self.max_nodes
                ),
            ));
        }
        if let Some((id, lon, lat)) = self.first_impossible {
            return Err(GeoError::format(
                path,
                format!(
                    "{} node(s) lie off the Earth, the first node {id} at lon {lon}, lat {lat} \
                     (longitude must be within ±180°, latitude within ±90°): the file is damaged",
                    self.impossible
                ),
            ));
        }
        Ok(())
    }

    /// The roads, each way cut where it references a node the extract lacks (extracts cut by
    /// a bounding box keep ways whole but not their nodes outside): every run of two or more
    /// known nodes is a road of its own, so no line is drawn across the gap.
    fn finish(self) -> (Vec<OsmRoad>, Vec<OsmPlace>, ReadCounts) {
        let mut counts = self.counts;
        let mut roads = Vec::new();
        for (class, width_m, refs, name) in self.ways {
            let mut run: Vec<(f64, f64)> = Vec::new();
            for r in refs
                .iter()
                .map(|r| self.nodes.get(r).copied())
                .chain([None])
            {
                match r {
                    Some(point) => run.push(point),
                    None => {
                        if run.len() >= 2 {
                            roads.push(OsmRoad {
                                class,
                                width_m,
                                points: std::mem::take(&mut run),
                                name: name.clone(),
                            });
                        }
                        run.clear();
                    }
                }
            }
        }
        counts.roads = roads.len();
        (roads, self.places, counts)
    }
}

/// Reads the roads of an OSM file (`.osm`, `.osm.gz`, `.osm.pbf`); with `keep`, only the
/// nodes inside that box.
pub fn read_roads(
    path: &Path,
    include_paths: bool,
    keep: Option<LonLatBox>,
) -> Result<(Vec<OsmRoad>, ReadCounts), GeoError> {
    read_osm(path, include_paths, keep).map(|r| (r.roads, r.counts))
}

/// What an OSM file gives: its roads, its named places and what was read.
#[derive(Clone, Debug, PartialEq)]
pub struct OsmContents {
    pub roads: Vec<OsmRoad>,
    pub places: Vec<OsmPlace>,
    pub counts: ReadCounts,
}

/// Reads the roads and named places of an OSM file (as [`read_roads`]).
pub fn read_osm(
    path: &Path,
    include_paths: bool,
    keep: Option<LonLatBox>,
) -> Result<OsmContents, GeoError> {
    let file = crate::io::open_input(path).map_err(|source| GeoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    read_osm_from(path, file, include_paths, keep)
}

/// Reads the roads of an OSM document from `input` (as [`read_osm_from`], without places).
pub fn read_roads_from(
    path: &Path,
    input: impl std::io::Read + Send,
    include_paths: bool,
    keep: Option<LonLatBox>,
) -> Result<(Vec<OsmRoad>, ReadCounts), GeoError> {
    read_osm_from(path, input, include_paths, keep).map(|r| (r.roads, r.counts))
}

/// Reads the roads and places of an OSM document from `input`: PBF when `path` ends in `.pbf`,
/// else XML, gzipped or not (told by its first bytes); `path` names it in errors.
pub fn read_osm_from(
    path: &Path,
    input: impl std::io::Read + Send,
    include_paths: bool,
    keep: Option<LonLatBox>,
) -> Result<OsmContents, GeoError> {
    let name = path.to_string_lossy().to_lowercase();
    let mut collector = Collector::new(keep);
    let budget = crate::limits::current();
    if name.ends_with(".pbf") {
        read_pbf(path, input, include_paths, &mut collector)?;
    } else {
        let mut reader = BufReader::with_capacity(1 << 16, input);
        let gz = reader
            .fill_buf()
            .map_err(|source| GeoError::Read {
                path: path.to_path_buf(),
                source,
            })?
            .starts_with(&[0x1f, 0x8b]);
        if !gz && name.ends_with(".gz") {
            return Err(GeoError::format(path, "not a gzip file (no gzip header)"));
        }
        let stream: Box<dyn std::io::Read + Send + '_> = if gz {
            Box::new(crate::limits::LimitedReader::new(
                flate2::read::MultiGzDecoder::new(reader),
                budget.max_decompressed_bytes,
                "the decompressed stream",
            ))
        } else {
            Box::new(reader)
        };
        let tokens = TokenLimit::new(stream, budget.max_xml_token_bytes);
        read_xml(
            path,
            BufReader::with_capacity(1 << 16, tokens),
            include_paths,
            &mut collector,
            gz,
        )?;
    }
    collector.check_nodes(path)?;
    if collector.counts.ways == 0 {
        return Err(GeoError::format(
            path,
            format!(
                "no ways in the file ({} nodes): an OSM extract with roads is needed",
                collector.counts.nodes
            ),
        ));
    }
    let (roads, places, counts) = collector.finish();
    if roads.is_empty() {
        return Err(GeoError::format(
            path,
            format!(
                "none of the {} ways is a road with two nodes in the extract (no usable highway=* tags, or their nodes are missing)",
                counts.ways
            ),
        ));
    }
    Ok(OsmContents {
        roads,
        places,
        counts,
    })
}

/// Fails a read once more than `limit` bytes pass without a `<`: that bounds every tag (and
/// so every attribute) and every text run, which the XML reader would otherwise gather into
/// memory whole, whatever their length.
struct TokenLimit<R> {
    inner: R,
    run: u64,
    limit: u64,
}

impl<R> TokenLimit<R> {
    fn new(inner: R, limit: u64) -> Self {
        Self {
            inner,
            run: 0,
            limit,
        }
    }
}

impl<R: std::io::Read> std::io::Read for TokenLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            self.run = if b == b'<' { 0 } else { self.run + 1 };
            if self.run > self.limit {
                return Err(crate::limits::LimitExceeded {
                    what: "one XML tag or text run".into(),
                    size: None,
                    limit: self.limit,
                    unit: "bytes",
                    raise: "EMBERPATH_MAX_XML_TOKEN_BYTES",
                }
                .into_io());
            }
        }
        Ok(n)
    }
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
    // The node being read (one with child tags): its id and tags.
    let mut node: Option<(i64, Vec<(String, String)>)> = None;
    let mut saw_osm = false;
    loop {
        let event = reader.read_event_into(&mut buf).map_err(|e| {
            if let quick_xml::Error::Io(io) = &e
                && let Some(limit) = crate::limits::LimitExceeded::in_io(io)
            {
                return GeoError::format(
                    path,
                    format!("{limit} (at byte {})", reader.buffer_position()),
                );
            }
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
        let is_start = matches!(event, Event::Start(_));
        match event {
            Event::Start(e) | Event::Empty(e) => {
                match e.name().as_ref() {
                    b"osm" => saw_osm = true,
                    b"node" => {
                        let parse = |k: &[u8]| attr(&e, k).and_then(|v| v.parse::<f64>().ok());
                        if let (Some(id), Some(lat), Some(lon)) = (
                            attr(&e, b"id").and_then(|v| v.parse::<i64>().ok()),
                            parse(b"lat"),
                            parse(b"lon"),
                        ) {
                            out.node(id, lon, lat);
                            if out.too_many_nodes {
                                // Over the budget: the rest of the file is not read.
                                break;
                            }
                            if is_start {
                                node = Some((id, Vec::new()));
                            }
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
                        let in_way = way.is_some();
                        let tags = match (way.as_mut(), node.as_mut()) {
                            (Some((_, tags)), _) | (None, Some((_, tags))) => Some(tags),
                            (None, None) => None,
                        };
                        // A node's tags matter only for a label: a few are kept.
                        if let (Some(tags), Some(k), Some(v)) =
                            (tags, attr(&e, b"k"), attr(&e, b"v"))
                            && (in_way || tags.len() < 64)
                        {
                            tags.push((k, v));
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) if e.name().as_ref() == b"node" => {
                if let Some((id, tags)) = node.take() {
                    out.node_tags(
                        id,
                        place_of(tags.iter().map(|(k, v)| (k.as_str(), v.as_str()))),
                    );
                }
            }
            Event::End(e) if e.name().as_ref() == b"way" => {
                if let Some((refs, tags)) = way.take() {
                    out.counts.ways += 1;
                    let tags = || tags.iter().map(|(k, v)| (k.as_str(), v.as_str()));
                    if let Some((class, width)) = classify(tags(), include_paths) {
                        out.ways.push((class, width, refs, main_road_name(tags())));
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

fn read_pbf(
    path: &Path,
    input: impl std::io::Read + Send,
    include_paths: bool,
    out: &mut Collector,
) -> Result<(), GeoError> {
    use osmpbf::{BlobDecode, BlobReader, Element};
    // Blob by blob rather than `ElementReader::for_each`, so reading stops at the first blob
    // after the budget of nodes is spent instead of decoding the rest of the file.
    for blob in BlobReader::new(input) {
        let blob = blob.map_err(|e| pbf_error(path, e))?;
        let BlobDecode::OsmData(block) = blob.decode().map_err(|e| pbf_error(path, e))? else {
            continue;
        };
        block.for_each_element(|element| match element {
            Element::Node(n) => {
                out.node(n.id(), n.lon(), n.lat());
                out.node_tags(n.id(), place_of(n.tags()));
            }
            Element::DenseNode(n) => {
                out.node(n.id(), n.lon(), n.lat());
                out.node_tags(n.id(), place_of(n.tags()));
            }
            Element::Way(w) => {
                out.counts.ways += 1;
                if let Some((class, width)) = classify(w.tags(), include_paths) {
                    out.ways
                        .push((class, width, w.refs().collect(), main_road_name(w.tags())));
                }
            }
            Element::Relation(_) => {}
        });
        if out.too_many_nodes {
            break;
        }
    }
    Ok(())
}

fn pbf_error(path: &Path, e: osmpbf::Error) -> GeoError {
    if let osmpbf::ErrorKind::Io(source) = e.kind() {
        return GeoError::Read {
            path: path.to_path_buf(),
            source: std::io::Error::new(source.kind(), source.to_string()),
        };
    }
    GeoError::format(path, format!("not a valid OSM PBF file: {e}"))
}
