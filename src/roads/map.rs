//! A road-condition map: the raster of classes, its cell size, and its road graph.

use std::collections::VecDeque;
use std::path::PathBuf;

use super::class::RoadClass;
use super::graph::RoadGraph;
use crate::grid::{BitGrid, Cell, Grid, NEIGHBOURS_8, diagonal_allowed};

/// Errors while reading or writing road maps.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{} is empty", path.display())]
    Empty { path: PathBuf },
    #[error("{} is not a readable image: {source}", path.display())]
    Image {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("cannot encode {}: {source}", path.display())]
    Encode {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}

/// A road-condition raster with its cell size.
#[derive(Clone, Debug)]
pub struct RoadMap {
    /// Unique to each constructed map (clones share it, their content being equal): lets a
    /// planner know that what it precomputed for a map still applies.
    id: u64,
    classes: Grid<RoadClass>,
    cell_size_m: f64,
    /// The road cells as a compact graph, derived once from `classes` for the planners.
    graph: RoadGraph,
}

impl RoadMap {
    /// Default cell size when a map says nothing: one metre.
    pub const DEFAULT_CELL_SIZE_M: f64 = 1.0;

    pub fn new(classes: Grid<RoadClass>, cell_size_m: f64) -> Self {
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let graph = RoadGraph::new(&classes);
        Self {
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            classes,
            cell_size_m,
            graph,
        }
    }

    /// Identifies this map's content for caches of precomputed data.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// The road cells as a graph, for searches.
    pub fn graph(&self) -> &RoadGraph {
        &self.graph
    }

    pub fn classes(&self) -> &Grid<RoadClass> {
        &self.classes
    }

    pub fn width(&self) -> u32 {
        self.classes.width()
    }

    pub fn height(&self) -> u32 {
        self.classes.height()
    }

    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    pub fn set_cell_size_m(&mut self, cell_size_m: f64) {
        self.cell_size_m = cell_size_m;
    }

    pub fn contains(&self, cell: Cell) -> bool {
        self.classes.contains(cell)
    }

    /// The class of a cell; cells outside the map are background.
    pub fn class(&self, cell: Cell) -> RoadClass {
        self.classes.get(cell).copied().unwrap_or_default()
    }

    /// Road and not blocked.
    pub fn is_traversable(&self, cell: Cell, blocked: Option<&BitGrid>) -> bool {
        self.class(cell).is_road() && !blocked.is_some_and(|b| b.get(cell))
    }

    /// Number of cells of each class: (background, good, bad).
    pub fn class_counts(&self) -> (usize, usize, usize) {
        let mut counts = [0usize; 3];
        for &c in self.classes.as_slice() {
            counts[c as usize] += 1;
        }
        (counts[0], counts[1], counts[2])
    }

    /// The traversable cell nearest to `cell` (Euclidean), with its distance in cells.
    pub fn nearest_traversable(
        &self,
        cell: Cell,
        blocked: Option<&BitGrid>,
    ) -> Option<(Cell, f64)> {
        // A scan of the whole map: maps are at most a few million cells and this runs once per
        // request, so simplicity wins over a spatial index.
        let mut best: Option<(Cell, u64)> = None;
        for (c, class) in self.classes.iter_cells() {
            if !class.is_road() || blocked.is_some_and(|b| b.get(c)) {
                continue;
            }
            let dx = i64::from(c.x) - i64::from(cell.x);
            let dy = i64::from(c.y) - i64::from(cell.y);
            let d2 = (dx * dx + dy * dy) as u64;
            if best.is_none_or(|(_, b)| d2 < b) {
                best = Some((c, d2));
            }
        }
        best.map(|(c, d2)| (c, (d2 as f64).sqrt()))
    }

    /// Number of cells reachable from `start` under the planners' move rules (8 neighbours,
    /// no corner cutting), `start` included; 0 when `start` is not traversable.
    pub fn component_size(&self, start: Cell, blocked: Option<&BitGrid>) -> usize {
        if !self.is_traversable(start, blocked) {
            return 0;
        }
        let mut seen = BitGrid::new(self.width(), self.height());
        let mut queue = VecDeque::from([start]);
        seen.set(start, true);
        let mut count = 0;
        while let Some(cell) = queue.pop_front() {
            count += 1;
            for step in NEIGHBOURS_8 {
                let Some(next) = self.classes.neighbour(cell, step) else {
                    continue;
                };
                if seen.get(next) || !self.is_traversable(next, blocked) {
                    continue;
                }
                if !diagonal_allowed(cell, step, |c| self.is_traversable(c, blocked)) {
                    continue;
                }
                seen.set(next, true);
                queue.push_back(next);
            }
        }
        count
    }
}

impl RoadMap {
    /// The size of the largest 4-connected set of road cells, and the number of road cells.
    /// (4-connected: the measure of a network drawn with 4-connected lines.)
    pub fn largest_component_4(&self) -> (usize, usize) {
        let (w, h) = (self.width(), self.height());
        let mut seen = BitGrid::new(w, h);
        let mut stack = Vec::new();
        let (mut largest, mut total) = (0, 0);
        for (cell, class) in self.classes.iter_cells() {
            if !class.is_road() || seen.get(cell) {
                continue;
            }
            seen.set(cell, true);
            stack.push(cell);
            let mut size = 0;
            while let Some(c) = stack.pop() {
                size += 1;
                let (x, y) = (i64::from(c.x), i64::from(c.y));
                for (nx, ny) in [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)] {
                    if !self.classes.contains_xy(nx, ny) {
                        continue;
                    }
                    let n = Cell::new(nx as u32, ny as u32);
                    if !seen.get(n) && self.classes[n].is_road() {
                        seen.set(n, true);
                        stack.push(n);
                    }
                }
            }
            largest = largest.max(size);
            total += size;
        }
        (largest, total)
    }
}

impl PartialEq for RoadMap {
    fn eq(&self, other: &Self) -> bool {
        self.classes == other.classes && self.cell_size_m == other.cell_size_m
    }
}

/// A map as loaded from a file, with what the loader could not classify.
#[derive(Clone, Debug)]
pub struct LoadedMap {
    pub map: RoadMap,
    /// Pixels farther than the tolerance from every palette colour; they were made background.
    pub unmatched_pixels: usize,
    /// The first such pixel, row by row.
    pub first_unmatched: Option<Cell>,
}
