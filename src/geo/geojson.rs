//! GeoJSON (RFC 7946, WGS84 longitude/latitude) for GIS: the route as a LineString and fire
//! perimeters over time as MultiPolygons traced along cell edges, exterior rings
//! counter-clockwise and holes clockwise, as the RFC asks. Geometries are `geo-types`, written by
//! the `geojson` crate.

use std::collections::HashMap;

use geo_types::{Coord, LineString, MultiPolygon, Polygon};
use serde_json::Value;

use crate::geo::{Georef, utm};
use crate::grid::{BitGrid, Cell, Grid};

fn lonlat_of_point(georef: &Georef, x: f64, y: f64) -> Coord<f64> {
    let (e, n) = georef.point_m(x, y);
    let (lon, lat) = utm::inverse(georef.zone, e, n);
    // Seven decimals: about a centimetre, plenty for 10 m cells and a smaller file.
    let round = |v: f64| (v * 1e7).round() / 1e7;
    Coord {
        x: round(lon),
        y: round(lat),
    }
}

/// A Feature of `geometry` with `properties` (an object; anything else gives none).
fn feature(geometry: geojson::Value, properties: Value) -> geojson::Feature {
    geojson::Feature {
        bbox: None,
        geometry: Some(geojson::Geometry::new(geometry)),
        id: None,
        properties: match properties {
            Value::Object(map) => Some(map),
            _ => None,
        },
        foreign_members: None,
    }
}

/// The route through cell centres as a Feature with a LineString and `properties`.
pub fn route_feature(georef: &Georef, cells: &[Cell], properties: Value) -> geojson::Feature {
    let line: LineString<f64> = cells
        .iter()
        .map(|c| lonlat_of_point(georef, f64::from(c.x) + 0.5, f64::from(c.y) + 0.5))
        .collect();
    feature(geojson::Value::from(&line), properties)
}

pub fn feature_collection(features: Vec<geojson::Feature>) -> geojson::FeatureCollection {
    geojson::FeatureCollection {
        bbox: None,
        features,
        foreign_members: None,
    }
}

/// Rings around the set cells of `mask`, as corner points (x east, y south). Each ring keeps the
/// set cells on its left as seen with north up: counter-clockwise around an outline, clockwise
/// around a hole.
pub fn trace_rings(mask: &BitGrid) -> Vec<Vec<(i64, i64)>> {
    let (w, h) = (i64::from(mask.width()), i64::from(mask.height()));
    let set = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < w && y < h && mask.get(Cell::new(x as u32, y as u32))
    };
    // Directed boundary edges, from corner to corner.
    let mut edges: Vec<((i64, i64), (i64, i64))> = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if !set(x, y) {
                continue;
            }
            if !set(x, y - 1) {
                edges.push(((x + 1, y), (x, y)));
            }
            if !set(x + 1, y) {
                edges.push(((x + 1, y + 1), (x + 1, y)));
            }
            if !set(x, y + 1) {
                edges.push(((x, y + 1), (x + 1, y + 1)));
            }
            if !set(x - 1, y) {
                edges.push(((x, y), (x, y + 1)));
            }
        }
    }
    let mut from: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        from.entry(e.0).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut rings = Vec::new();
    for first in 0..edges.len() {
        if used[first] {
            continue;
        }
        let mut ring = vec![edges[first].0];
        let mut current = first;
        loop {
            used[current] = true;
            let end = edges[current].1;
            if end == edges[first].0 {
                break;
            }
            ring.push(end);
            let Some(next) = from
                .get(&end)
                .and_then(|list| list.iter().copied().find(|&i| !used[i]))
            else {
                break;
            };
            current = next;
        }
        // Drop the corners where the direction does not change.
        let n = ring.len();
        let simplified: Vec<(i64, i64)> = (0..n)
            .filter(|&i| {
                let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
                (b.0 - a.0) * (c.1 - b.1) != (b.1 - a.1) * (c.0 - b.0)
            })
            .map(|i| ring[i])
            .collect();
        if simplified.len() >= 3 {
            rings.push(simplified);
        }
    }
    rings
}

/// The set cells of `mask` outlined by the `contour` crate instead (marching squares on the
/// cells as 0/1 values at their centres, unsmoothed), in [`trace_rings`]' frame (x east, y
/// south, cell corners at integers). Not used for output: kept for the benchmark that chose
/// [`trace_rings`] (`cargo bench --bench import`, its last part; the README says why).
pub fn contour_outline(mask: &BitGrid) -> Result<MultiPolygon<f64>, contour::Error> {
    let (w, h) = (mask.width() as usize, mask.height() as usize);
    let mut values = vec![0.0; w * h];
    for (i, v) in values.iter_mut().enumerate() {
        if mask.get_index(i) {
            *v = 1.0;
        }
    }
    let builder = contour::ContourBuilder::new(w, h, false)
        .x_origin(0.5)
        .y_origin(0.5);
    let mut found = builder.contours(&values, &[0.5])?;
    Ok(found
        .pop()
        .map(|c| c.into_inner().0)
        .unwrap_or(MultiPolygon(Vec::new())))
}

/// The area inside `rings` as [`trace_rings`] gives them (outlines minus holes), in cells.
pub fn rings_area_cells(rings: &[Vec<(i64, i64)>]) -> f64 {
    rings.iter().map(|r| -signed_area2(r) as f64 / 2.0).sum()
}

/// Twice the signed area of a ring in the y-down frame (negative: an outline, per
/// [`trace_rings`], positive: a hole).
fn signed_area2(ring: &[(i64, i64)]) -> i64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum()
}

fn inside(ring: &[(i64, i64)], p: (f64, f64)) -> bool {
    let n = ring.len();
    let mut odd = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (ax, ay, bx, by) = (a.0 as f64, a.1 as f64, b.0 as f64, b.1 as f64);
        if (ay > p.1) != (by > p.1) && p.0 < ax + (p.1 - ay) / (by - ay) * (bx - ax) {
            odd = !odd;
        }
    }
    odd
}

/// The area burned by each of `times_s` (cells whose burn time is at or before it) as
/// Features with MultiPolygon geometry and `time_s` and `burned_cells` properties.
pub fn fire_perimeters(
    georef: &Georef,
    burn_time_s: &Grid<f64>,
    times_s: &[f64],
) -> Vec<geojson::Feature> {
    let (w, h) = (burn_time_s.width(), burn_time_s.height());
    times_s
        .iter()
        .map(|&t| {
            let mut mask = BitGrid::new(w, h);
            for (c, &b) in burn_time_s.iter_cells() {
                if b <= t {
                    mask.set(c, true);
                }
            }
            let rings = trace_rings(&mask);
            let (outlines, holes): (Vec<_>, Vec<_>) =
                rings.into_iter().partition(|r| signed_area2(r) < 0);
            let mut polygons: Vec<Vec<Vec<(i64, i64)>>> =
                outlines.into_iter().map(|o| vec![o]).collect();
            for hole in holes {
                // A hole's corners may touch its outline: test the centre of an unburned cell
                // beside the hole's first edge instead.
                let (a, b) = (hole[0], hole[1]);
                let beside = if a.1 == b.1 {
                    [(a.0.min(b.0), a.1 - 1), (a.0.min(b.0), a.1)]
                } else {
                    [(a.0 - 1, a.1.min(b.1)), (a.0, a.1.min(b.1))]
                };
                let Some(&(px, py)) = beside.iter().find(|&&(x, y)| {
                    x >= 0
                        && y >= 0
                        && x < i64::from(w)
                        && y < i64::from(h)
                        && !mask.get(Cell::new(x as u32, y as u32))
                }) else {
                    continue;
                };
                let probe = (px as f64 + 0.5, py as f64 + 0.5);
                if let Some(p) = polygons.iter_mut().find(|p| inside(&p[0], probe)) {
                    p.push(hole);
                }
            }
            let to_ring = |ring: &Vec<(i64, i64)>| -> LineString<f64> {
                // `LineString` closes itself: the first point is repeated at the end.
                let mut line: LineString<f64> = ring
                    .iter()
                    .map(|&(x, y)| lonlat_of_point(georef, x as f64, y as f64))
                    .collect();
                line.close();
                line
            };
            let shape = MultiPolygon(
                polygons
                    .iter()
                    .map(|rings| {
                        Polygon::new(to_ring(&rings[0]), rings[1..].iter().map(to_ring).collect())
                    })
                    .collect(),
            );
            feature(
                geojson::Value::from(&shape),
                serde_json::json!({ "time_s": t, "burned_cells": mask.count_ones() }),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Zone;

    #[test]
    fn a_ring_with_a_hole() {
        // A 5×5 square with its centre unburned, and a separate cell.
        let mut mask = BitGrid::new(8, 6);
        for y in 0..5 {
            for x in 0..5 {
                if (x, y) != (2, 2) {
                    mask.set(Cell::new(x, y), true);
                }
            }
        }
        mask.set(Cell::new(7, 5), true);
        let rings = trace_rings(&mask);
        assert_eq!(rings.len(), 3);
        let mut areas: Vec<i64> = rings.iter().map(|r| signed_area2(r)).collect();
        areas.sort_unstable();
        assert_eq!(
            areas,
            vec![-50, -2, 2],
            "outline 25, single cell 1, hole 1 (×2)"
        );
        assert!(
            rings.iter().all(|r| r.len() == 4),
            "squares simplify to 4 corners"
        );

        let georef = Georef::new(
            Zone {
                number: 31,
                north: true,
            },
            380_000.0,
            4_710_000.0,
            10.0,
            8,
            6,
        );
        let mut burn = Grid::new(8, 6, f64::INFINITY);
        for y in 0..6 {
            for x in 0..8 {
                if mask.get(Cell::new(x, y)) {
                    burn[Cell::new(x, y)] = 60.0;
                }
            }
        }
        let features: Vec<Value> = fire_perimeters(&georef, &burn, &[0.0, 60.0])
            .into_iter()
            .map(|f| serde_json::to_value(f).expect("json"))
            .collect();
        let polys = features[1]["geometry"]["coordinates"]
            .as_array()
            .expect("list");
        assert_eq!(polys.len(), 2);
        let with_hole = polys.iter().find(|p| p.as_array().map(Vec::len) == Some(2));
        assert!(with_hole.is_some(), "the hole is attached to its outline");
        assert_eq!(features[0]["properties"]["burned_cells"], 0);
        assert_eq!(features[1]["properties"]["burned_cells"], 25);
        // Exterior rings are counter-clockwise in lon/lat (positive shoelace area).
        let ring = polys[0][0].as_array().expect("ring");
        let pts: Vec<(f64, f64)> = ring
            .iter()
            .map(|p| (p[0].as_f64().unwrap_or(0.0), p[1].as_f64().unwrap_or(0.0)))
            .collect();
        let area: f64 = pts
            .windows(2)
            .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
            .sum();
        assert!(area > 0.0);
    }
}
