//! The road cells of a map as a compact graph. Road networks are sparse (a few per cent of a
//! raster), so searching over road cells alone keeps the search state small enough to stay in
//! cache, where a dense per-cell array of a 1024² map would not.
//!
//! Nodes are the road cells in row-major order, so the west and east neighbours of node `u` are
//! `u − 1` and `u + 1` when they are road. For the rows above and below each node keeps one
//! index: the first road node of that row at or right of `x − 1`; the three cells above (or
//! below) that are road follow it in order, and the node's move mask says which of them exist.
//! That is 24 bytes a node instead of eight neighbour indices.

use super::class::RoadClass;
use crate::grid::{Cell, Grid, NEIGHBOURS_8, diagonal_allowed};

/// No road cell in that direction.
pub const NO_NODE: u32 = u32::MAX;

/// One road cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadNode {
    pub x: u32,
    pub y: u32,
    /// Row-major index of the cell in the map.
    pub cell: u32,
    pub class: RoadClass,
    /// Bit k: move `NEIGHBOURS_8[k]` leads to road under the no-corner-cutting rule.
    pub moves: u8,
    /// Bit k: move k leads to road when corners may be cut.
    pub moves_cutting: u8,
    /// First road node of row y − 1 at or right of x − 1 (meaningful when a northern move exists).
    pub up: u32,
    /// First road node of row y + 1 at or right of x − 1 (meaningful when a southern move exists).
    pub down: u32,
    /// Bits 2k..2k+1: the class of the cell move k leads to (`RoadClass as u16`), so a search
    /// learns a neighbour's cost without touching the neighbour's record.
    pub neighbour_classes: u16,
}

impl RoadNode {
    /// The node that move `k` leads to; only meaningful when move k exists with corner cutting
    /// allowed (bit k of `moves_cutting`), which every searchable move does.
    #[inline]
    pub fn neighbour(&self, this: u32, k: usize) -> u32 {
        let has = |k: usize| u32::from(self.moves_cutting >> k & 1);
        // Bit order of NEIGHBOURS_8: 0 W, 1 E, 2 S, 3 N, 4 SW, 5 NW, 6 SE, 7 NE.
        match k {
            0 => this - 1,
            1 => this + 1,
            5 => self.up,
            3 => self.up + has(5),
            7 => self.up + has(5) + has(3),
            4 => self.down,
            2 => self.down + has(4),
            _ => self.down + has(4) + has(2),
        }
    }

    /// The nodes the eight moves lead to, computed without branches; entries for moves that do
    /// not exist (bit clear in `moves_cutting`) are meaningless.
    #[inline]
    pub fn neighbours(&self, this: u32) -> [u32; 8] {
        let has = |k: usize| u32::from(self.moves_cutting >> k & 1);
        let (n, ne) = (
            self.up.wrapping_add(has(5)),
            self.up.wrapping_add(has(5) + has(3)),
        );
        let (s, se) = (
            self.down.wrapping_add(has(4)),
            self.down.wrapping_add(has(4) + has(2)),
        );
        // NEIGHBOURS_8 order: W, E, S, N, SW, NW, SE, NE.
        [
            this.wrapping_sub(1),
            this.wrapping_add(1),
            s,
            n,
            self.down,
            self.up,
            se,
            ne,
        ]
    }

    /// The class of the cell move `k` leads to (background when there is none).
    #[inline]
    pub fn neighbour_class(&self, k: usize) -> usize {
        usize::from(self.neighbour_classes >> (2 * k) & 3)
    }
}

/// Road cells in row-major order with their neighbours.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RoadGraph {
    nodes: Vec<RoadNode>,
}

impl RoadGraph {
    pub fn new(classes: &Grid<RoadClass>) -> Self {
        let road = |c: Cell| classes.get(c).is_some_and(|k| k.is_road());
        let mut node_of = vec![NO_NODE; classes.len()];
        let mut nodes = Vec::new();
        for (cell, class) in classes.iter_cells() {
            if !class.is_road() {
                continue;
            }
            node_of[classes.index(cell)] = nodes.len() as u32;
            let (mut moves, mut moves_cutting, mut neighbour_classes) = (0u8, 0u8, 0u16);
            for (k, step) in NEIGHBOURS_8.into_iter().enumerate() {
                if let Some(next) = classes.neighbour(cell, step).filter(|&c| road(c)) {
                    moves_cutting |= 1 << k;
                    neighbour_classes |= (classes[next] as u16) << (2 * k);
                    if diagonal_allowed(cell, step, road) {
                        moves |= 1 << k;
                    }
                }
            }
            nodes.push(RoadNode {
                x: cell.x,
                y: cell.y,
                cell: classes.index(cell) as u32,
                class: *class,
                moves,
                moves_cutting,
                up: NO_NODE,
                down: NO_NODE,
                neighbour_classes,
            });
        }
        // Turn node_of into "first road node at or right of this cell in its row" with one
        // backward pass per row, so each node finds its `up` and `down` in constant time.
        let width = classes.width() as usize;
        for row in node_of.chunks_mut(width.max(1)) {
            let mut next = NO_NODE;
            for slot in row.iter_mut().rev() {
                if *slot != NO_NODE {
                    next = *slot;
                }
                *slot = next;
            }
        }
        let first_at_or_after = |x: u32, y: u32| node_of[y as usize * width + x as usize];
        for n in &mut nodes {
            let x0 = n.x.saturating_sub(1);
            if n.y > 0 {
                n.up = first_at_or_after(x0, n.y - 1);
            }
            if n.y + 1 < classes.height() {
                n.down = first_at_or_after(x0, n.y + 1);
            }
        }
        Self { nodes }
    }

    /// Number of road cells.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn nodes(&self) -> &[RoadNode] {
        &self.nodes
    }

    /// The node of a cell given by its row-major index, if it is road.
    pub fn node_of_cell(&self, cell_index: u32) -> Option<u32> {
        self.nodes
            .binary_search_by_key(&cell_index, |n| n.cell)
            .ok()
            .map(|i| i as u32)
    }
}
