//! Fire classes computed ahead of the front, on a thread beside the search.
//!
//! The search runs on one core; asking the rate of a cell it has not reached before costs it a
//! look-up of the cell's class and, for a class not yet computed, the class's Rothermel and
//! crown fire: together a third of a dry update's search. The fire moves a few cells at a time,
//! so the cells it will ask next lie around those it has just reached. The search names the
//! 16 × 16 tile of each cell it reaches; this thread computes the rates of every cell in that tile
//! and the eight around it (each tile once) and sends them back, with the fire of each class it
//! computed, to be kept in the search's records before it asks. A class's fire depends only on
//! its key and the wind, so the search's times are the same bits whichever thread computed it;
//! where this thread is behind, the search computes the class itself.
//!
//! The thread stops when the search drops its side: its next send fails.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::Scope;

use crate::fire::behavior::FireContext;
use crate::fire::class_fire::{ClassFire, ClassFires};
use crate::fire::rate::CellRate;
use crate::grid::BitGrid;

/// A tile's side, cells (a power of two: a cell's tile is two shifts); the classes are numbered
/// by the same tiles, so that a tile's classes lie together in the tables.
use crate::fire::classes::TILE_SHIFT;

/// Cells in a tile.
const TILE_CELLS: usize = 1 << (2 * TILE_SHIFT);

/// What the thread beside computed for one tile: each new class's fire (landscape class, fire),
/// then the rate of each of the tile's cells (row-major index, rate).
pub(crate) struct Computed {
    pub classes: Vec<(u32, ClassFire)>,
    pub cells: Vec<(u32, CellRate)>,
}

/// The search's side of the thread beside it.
pub(crate) struct Ahead {
    tiles: Sender<u32>,
    computed: Receiver<Computed>,
    /// The tiles named to the thread.
    asked: BitGrid,
    tiles_wide: u32,
}

impl Ahead {
    /// Starts the thread on a `width` × `height` map, with its own copy of the update's
    /// context (a cache of fuel beds and stands).
    pub(crate) fn spawn<'scope, 'env>(
        scope: &'scope Scope<'scope, 'env>,
        fires: ClassFires<'env>,
        context: FireContext,
        width: u32,
        height: u32,
    ) -> Self {
        let (tiles_wide, tiles_high) = (tiles(width), tiles(height));
        let (tiles, tile_rx) = channel::<u32>();
        let (computed_tx, computed) = channel::<Computed>();
        scope.spawn(move || run(fires, context, width, height, &tile_rx, &computed_tx));
        Ahead {
            tiles,
            computed,
            asked: BitGrid::new(tiles_wide, tiles_high),
            tiles_wide,
        }
    }

    /// The search reached cell (x, y): the thread starts on its tile and those around it, if
    /// it has not already.
    #[inline]
    pub(crate) fn reached(&mut self, x: u32, y: u32) {
        let tile = (y >> TILE_SHIFT) * self.tiles_wide + (x >> TILE_SHIFT);
        if !self.asked.get_index(tile as usize) {
            self.asked.set_index(tile as usize, true);
            // A send fails only if the thread is gone (it panicked, which the scope reports):
            // the search then computes every class itself.
            let _ = self.tiles.send(tile);
        }
    }

    /// What the thread has computed since last asked.
    pub(crate) fn computed(&self) -> impl Iterator<Item = Computed> + '_ {
        self.computed.try_iter()
    }

    /// The next tile computed, waiting for it (`None` after a minute, or if the thread is gone).
    #[cfg(test)]
    pub(crate) fn wait(&self) -> Option<Computed> {
        self.computed
            .recv_timeout(std::time::Duration::from_secs(60))
            .ok()
    }
}

/// Tiles along a side of `cells`.
fn tiles(cells: u32) -> u32 {
    cells.div_ceil(1 << TILE_SHIFT)
}

/// The thread beside: for each tile named, that tile and the eight around it, each once.
fn run(
    fires: ClassFires<'_>,
    mut context: FireContext,
    width: u32,
    height: u32,
    tile_rx: &Receiver<u32>,
    computed: &Sender<Computed>,
) {
    let (tiles_wide, tiles_high) = (tiles(width), tiles(height));
    let mut covered = BitGrid::new(tiles_wide, tiles_high);
    // The rates of the classes computed here (zero: not yet), by landscape class.
    let mut known: Vec<[u32; 4]> = vec![[0; 4]; fires.landscape_classes.len()];
    let side = 1u32 << TILE_SHIFT;
    // Tiles named and not yet computed. The newest first: the search is nearest to it, and an
    // old one it may already have passed (computing those classes itself meanwhile).
    let mut pending: Vec<u32> = Vec::new();
    loop {
        if pending.is_empty() {
            match tile_rx.recv() {
                Ok(tile) => pending.push(tile),
                Err(_) => return, // the search is over
            }
        }
        pending.extend(tile_rx.try_iter());
        let Some(tile) = pending.pop() else {
            continue;
        };
        let (tx, ty) = (tile % tiles_wide, tile / tiles_wide);
        // The tile itself first: its cells are asked soonest.
        for (dx, dy) in [
            (0, 0),
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (-1, 1),
            (1, -1),
            (-1, -1),
        ] {
            let (Some(ux), Some(uy)) = (tx.checked_add_signed(dx), ty.checked_add_signed(dy))
            else {
                continue;
            };
            if ux >= tiles_wide || uy >= tiles_high {
                continue;
            }
            let u = (uy * tiles_wide + ux) as usize;
            if covered.get_index(u) {
                continue;
            }
            covered.set_index(u, true);
            let mut out = Computed {
                classes: Vec::new(),
                cells: Vec::with_capacity((side * side) as usize),
            };
            // The tile's cells, their classes and those classes' rates as known now, first, in
            // a loop of loads alone: a class met in an earlier tile lies anywhere in the table,
            // and read one at a time between the fires computed, each such read was a cache
            // miss the thread waited on (three quarters of its time outside the fires).
            let mut tile_cells = [(0u32, usize::MAX, [0u32; 4]); TILE_CELLS];
            // The keys of the classes not yet known, read in the same loop (as far apart).
            let mut keys = [None; TILE_CELLS];
            let mut n = 0;
            for y in (uy * side)..((uy + 1) * side).min(height) {
                for x in (ux * side)..((ux + 1) * side).min(width) {
                    let i = y * width + x;
                    let k = fires.landscape_classes.class_of(i as usize);
                    let bits = k.map_or([0; 4], |k| known[k]);
                    if let Some(k) = k.filter(|_| bits[0] == 0) {
                        keys[n] = Some(fires.landscape_classes.key(k));
                    }
                    tile_cells[n] = (i, k.unwrap_or(usize::MAX), bits);
                    n += 1;
                }
            }
            for (&(i, k, bits), key) in tile_cells[..n].iter().zip(keys) {
                let rate = if k == usize::MAX {
                    CellRate::BARE
                } else if bits[0] != 0 {
                    CellRate::from_bits(bits)
                } else if known[k][0] != 0 {
                    // Computed for an earlier cell of this tile.
                    CellRate::from_bits(known[k])
                } else {
                    // The key read above (every class unknown then has one).
                    let key = key.unwrap_or_else(|| fires.landscape_classes.key(k));
                    let fire = fires.fire_of(&mut context, k, key);
                    known[k] = fire.rate.bits();
                    out.classes.push((k as u32, fire));
                    fire.rate
                };
                out.cells.push((i, rate));
            }
            if computed.send(out).is_err() {
                return; // the search is over
            }
        }
    }
}
