//! Fire arrival time by minimum travel time (a Dijkstra over a wide stencil).
//!
//! Each cell has an elliptical spread rate: head rate `R`, head direction and eccentricity `e`,
//! so the rate at angle ψ from the head is `R (1 − e) / (1 − e cos ψ)`. Fire goes from a cell
//! to a stencil neighbour in the time `distance × ½ (1/R_a(θ) + 1/R_b(θ))`. An 8-neighbour
//! stencil only knows 8 directions and turns ellipses into octagons and diamonds; wider
//! stencils (see [`Stencil`]) add more directions. A long move is refused when any cell it
//! passes over cannot burn, so a road or river breaks the fire as it should.

use crate::fire::ember_queue::EmberQueue;
use crate::fire::nodes::{Nodes, queued};
pub use crate::fire::rate::{CellRate, CellSpread, SpreadField};
use crate::fire::stencil::{Move, MoveTable, OpenMoves, Window, WindowBits};
pub use crate::fire::stencil::{Stencil, heading_of, move_headings};
use crate::grid::{BitGrid, Cell, Grid};
use crate::queue::BucketQueue;
pub use scratch::SearchScratch;

/// A field whose every cell's spread is known beforehand.
struct Known<'a> {
    spread: &'a Grid<CellSpread>,
}

impl SpreadField for Known<'_> {
    fn size(&self) -> (u32, u32) {
        (self.spread.width(), self.spread.height())
    }

    fn rate(&mut self, i: usize) -> CellRate {
        CellRate::of(&self.spread.as_slice()[i], 0)
    }
}

/// Arrival time of fire in seconds at every cell (infinity where it never arrives before
/// `until_s`). `sources` are cells already burning, with the time they caught fire: ignitions,
/// or the current perimeter when the wind changes and the spread is recomputed from it.
pub fn arrival_times(
    spread: &Grid<CellSpread>,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    stencil: Stencil,
    until_s: f64,
) -> Grid<f64> {
    arrival_times_in(
        &mut Known { spread },
        cell_size_m,
        sources,
        stencil,
        until_s,
    )
}

/// What sorts an interior cell's moves on bit windows, where the field knows its bare cells.
#[derive(Clone, Copy)]
struct Windows<'a> {
    window: Window,
    open_moves: &'a OpenMoves,
    bare: &'a WindowBits,
    /// Set within [`OpenMoves::crossed_reach`] of a bare cell (and perhaps a few more).
    near_bare: &'a BitGrid,
}

/// Cells taken out between two takings of the rates computed ahead ([`SpreadField::computed_ahead`]).
const TAKE_AHEAD_EVERY: u32 = 16;

/// Cells taken out before their firebrands are looked up together.
const LOFT_BATCH: usize = 64;

/// [`arrival_times`] over any [`SpreadField`], with its spot fires: a spot fire lights its
/// cell at its time whatever lies between (so it crosses roads and rivers), then spreads.
///
/// Where the field knows classes, each cell also keeps an anchor: the cell where the fire
/// entered its patch of one class. Reaching a neighbour of the same class, the fire may come
/// straight from the anchor (an any-angle path, as Theta* does for robots), so within a uniform
/// patch the arrival time is the exact straight-line one and the contours are the true
/// ellipses, not the stencil's polygons. Only the 8 neighbours take the anchor's line: the line
/// from the anchor to them lies within a cell of the fire's own path, which crossed that class
/// alone.
///
/// The queue is a bucket queue over the horizon: cells come out in order of time, each once, final. A straight run
/// may give a cell a time below the last one taken out; it is then queued at that last time,
/// so it comes out next.
pub fn arrival_times_in<F: SpreadField>(
    field: &mut F,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    stencil: Stencil,
    until_s: f64,
) -> Grid<f64> {
    arrival_in(
        field,
        cell_size_m,
        sources,
        f64::NEG_INFINITY,
        stencil,
        until_s,
    )
    .time_s
}

/// What a search over a [`SpreadField`] finds.
#[derive(Clone, Debug, PartialEq)]
pub struct Arrival {
    /// Arrival time per cell, s (infinity where the fire does not arrive before the horizon).
    pub time_s: Grid<f64>,
    /// The cells whose time is a spot fire's: a firebrand lit them before the front came
    /// (row-major indices, ascending).
    pub spot_fires: Vec<u32>,
    /// Firebrands that landed on the map and lit, whether or not the fire got there first.
    pub firebrands_landed: usize,
    /// The cells given a time (row-major indices, in the order they were first reached).
    pub reached: Vec<u32>,
}

/// [`arrival_times_in`] with the spot fires among the cells reached, the fire spreading from
/// `restart_s` on: the sources are what burns at that time (since their own times), and a
/// source lit before it spreads from it, not from its own time. The wind this search spreads
/// under blows from `restart_s`; before then the fire spread under another, and a cell that had
/// not caught fire by then did not catch it earlier. (Spreading from the sources' own times
/// would replay the fire's past under the new wind: a flank burning since long before turned
/// into a head would leap at once as far as the new wind could have carried it meanwhile, and
/// the sources' own times would be rewritten.) `f64::NEG_INFINITY`: from the sources' times.
pub fn arrival_in<F: SpreadField>(
    field: &mut F,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    restart_s: f64,
    stencil: Stencil,
    until_s: f64,
) -> Arrival {
    let mut scratch = SearchScratch::default();
    let no_after: Option<fn(&mut F, &[u32])> = None;
    let (arrival, _) = arrival_into(
        field,
        cell_size_m,
        sources,
        restart_s,
        stencil,
        until_s,
        None,
        &mut scratch,
        no_after,
    );
    arrival
}

/// [`arrival_in`], its times written into an earlier search's grid where given, with the
/// cells that search gave a time (the grid is infinite everywhere else: only those are
/// cleared), and its records kept in `scratch` for the next. Where `after` is given, it is
/// given the field and the cells reached (as in [`Arrival::reached`]) once the search is over,
/// while a thread beside fills the time grid and clears the records: a caller's own outputs
/// per cell reached (a model's intensity and fire type) are written at the same time as the
/// times instead of after them, on the core the search's threads beside have left idle (both
/// are scattered writes over the map, a few milliseconds each in a dry update).
#[allow(clippy::too_many_arguments)]
pub fn arrival_into<F: SpreadField, A: FnOnce(&mut F, &[u32]) -> R, R>(
    field: &mut F,
    cell_size_m: f64,
    sources: &[(Cell, f64)],
    restart_s: f64,
    stencil: Stencil,
    until_s: f64,
    earlier: Option<(Grid<f64>, &[u32])>,
    scratch: &mut SearchScratch,
    after: Option<A>,
) -> (Arrival, Option<R>) {
    let (w, h) = field.size();
    let (width, height) = (w as usize, h as usize);
    let n = width * height;
    let mut nodes = match scratch.nodes.take() {
        Some(nodes) => nodes.cleared(n),
        None => Nodes::new(n),
    };
    let mut done = BitGrid::new(w, h);
    // Cells given a time, for the output.
    let mut reached: Vec<u32> = Vec::new();
    // Keys are offsets from the earliest source, so never negative.
    let t0 = sources
        .iter()
        .map(|&(_, t)| t)
        .filter(|t| t.is_finite())
        .fold(f64::INFINITY, f64::min);
    let mut heap = match scratch.queue.take() {
        Some(mut queue) => {
            queue.reset(until_s - t0);
            queue
        }
        None => BucketQueue::new(until_s - t0),
    };
    let mut anchoring = false;
    for &(cell, t) in sources {
        if cell.x >= w || cell.y >= h || !t.is_finite() {
            continue;
        }
        let i = cell.y as usize * width + cell.x as usize;
        // Fields that know classes anchor (asked of every source: one on bare ground has none).
        anchoring |= nodes.rate(field, i).class != 0;
        if t < nodes.t(i) {
            if nodes.t(i).is_infinite() {
                reached.push(i as u32);
                field.reached(i, cell.x, cell.y);
            }
            nodes.set_t(i, t);
            let stamp = heap.push(t - t0, i as u32, nodes.stamp(i));
            nodes.set_stamp(i, stamp);
        }
    }
    let reach = i64::from(stencil.reach.max(1));
    let window = Window::of(stencil);
    let moves = Move::all(stencil, width, cell_size_m, window);
    let tables: Vec<MoveTable> = moves.chunks(64).map(MoveTable::of).collect();
    // With the field's bare cells, an interior cell's moves are sorted on bit windows (cells
    // closed: bare or taken out; bare cells, read only near one) instead of the rates of every
    // cell each move passes over.
    let bare = field.bare_cells().cloned();
    let open_moves = window.map(|_| OpenMoves::of(&moves));
    let near_bare = (bare.as_ref()).zip(open_moves.as_ref()).map(|(b, o)| {
        let reach = o.crossed_reach();
        match scratch.near_bare.take() {
            Some((was, r, near, bits)) if r == reach && was == *b => (near, bits),
            _ => (b.spread_at_least(reach), WindowBits::of(b)),
        }
    });
    let windows = match (window, &open_moves, &near_bare) {
        (Some(window), Some(open_moves), Some((near_bare, bare_bits))) => Some(Windows {
            window,
            open_moves,
            bare: bare_bits,
            near_bare,
        }),
        _ => None,
    };
    let mut closed = windows.map(|ws| ws.bare.clone());
    // A source lit by `restart_s` is final from the start: every move spreads from then or
    // later, so none betters it. Closed now, the moves from one burning cell into another
    // (none of them useful; a late update's sources are the whole burned area) are not tried.
    if let Some(closed) = closed.as_mut() {
        for &(cell, t) in sources {
            if cell.x < w && cell.y < h && t.is_finite() && t <= restart_s {
                closed.set(cell.x as usize, cell.y as usize);
            }
        }
    }
    let mut spots = Vec::new();
    let mut floor = 0.0f64;
    let sampler = field.ember_sampler();
    // Cells taken out whose firebrands are not yet handed over, and the earliest one's time.
    let mut burnt: Vec<(u32, u32, f64)> = Vec::with_capacity(LOFT_BATCH);
    let mut burnt_oldest_s = f64::INFINITY;
    let mut lofted = Vec::with_capacity(LOFT_BATCH);
    // Only cells whose class has one of these bits loft (the rest are not handed over).
    let lofting_bits = field.lofting_class_bits();
    // The classes' loftings kept since the last hand-over, for the firebrands' thread.
    let mut new_loftings = Vec::new();
    let mut pops = 0u32;
    // Per move of a chunk, what the first of the two passes over a cell's moves finds: the far
    // cell's record, and the time the move gives it.
    let mut far = [[0u64; 4]; 64];
    // A time at or below the horizon is below this.
    let past_horizon_s = until_s.next_up();
    let mut t_news = [0.0f64; 64];
    let landed = std::thread::scope(|scope| {
        // Made in here, so that its end closes the channel the thread beside waits on.
        let mut embers = sampler.map(EmberQueue::new);
        loop {
            // Spot fires drawn beside are queued before any cell that may come after them.
            if let Some(q) = embers.as_mut() {
                let next_s = heap.min_key(&queued(&nodes, &done, t0)).map(|k| k + t0);
                if !burnt.is_empty()
                    && (burnt.len() >= LOFT_BATCH || q.due_from(burnt_oldest_s, next_s))
                {
                    // A few dozen at a time: where the field flags the classes that loft, none
                    // of its tables is read here (the thread beside looks the loftings up);
                    // else the look-ups overlap.
                    field.lofted_all(&burnt, &mut lofted);
                    // Before any of their cells: the thread beside learns a class's lofting
                    // with the batch, or one before it.
                    field.new_loftings(&mut new_loftings);
                    q.add_loftings(&mut new_loftings);
                    for job in lofted.drain(..) {
                        q.push(scope, job);
                    }
                    burnt.clear();
                    burnt_oldest_s = f64::INFINITY;
                }
                q.hand_over_early(scope, next_s);
                if q.due(next_s) {
                    q.drain(next_s, &mut spots, &|k| field.lofting_of(k));
                    // The landings are scattered over the map: first the cells they could light
                    // (a loop of reads alone, so that their fetches overlap), then those lit.
                    spots.retain(|&(j, t_spot)| {
                        let j = j as usize;
                        j < n && t_spot <= until_s && !done.get_index(j) && t_spot < nodes.t(j)
                    });
                    for &(j, t_spot) in &spots {
                        let j = j as usize;
                        // With the bare cells known, the rate waits until the cell is taken
                        // out, by when the thread beside has most likely computed it.
                        let burns = match &bare {
                            Some(bare) => !bare.get_index(j),
                            None => nodes.rate(field, j).burns(),
                        };
                        if t_spot < nodes.t(j) && burns {
                            if nodes.t(j).is_infinite() {
                                reached.push(j as u32);
                                field.reached(j, (j % width) as u32, (j / width) as u32);
                            }
                            nodes.set_t(j, t_spot);
                            nodes.set_spot_lit(j);
                            let stamp =
                                heap.push((t_spot - t0).max(floor), j as u32, nodes.stamp(j));
                            nodes.set_stamp(j, stamp);
                        }
                    }
                }
            }
            let Some((key, i)) = heap.pop(&queued(&nodes, &done, t0)) else {
                break;
            };
            floor = floor.max(key);
            pops += 1;
            if pops.is_multiple_of(TAKE_AHEAD_EVERY) {
                field.computed_ahead(|j, r| nodes.keep_rate(j as usize, r));
            }
            let i = i as usize;
            if done.get_index(i) {
                continue;
            }
            // The next cell's window of records asked for now, so that it arrives while this
            // cell's moves are worked out (the cells taken out one after the other lie far apart).
            if let Some(next) = heap.peek_node() {
                nodes.prefetch_window(next as usize, width, reach as usize);
            }
            done.set_index(i, true);
            if let Some(closed) = closed.as_mut() {
                closed.set(i % width, i / width);
            }
            let t = nodes.t(i);
            // When this cell's fire starts to spread under this search's wind.
            let t_from = t.max(restart_s);
            let ri = nodes.rate(field, i);
            if !ri.burns() {
                continue; // an ignition on bare ground does not spread
            }
            let (cx, cy) = ((i % width) as i64, (i / width) as i64);
            let interior =
                cx >= reach && cy >= reach && cx + reach < w as i64 && cy + reach < h as i64;
            // The line from the anchor: its cell, class, time and the offset to this cell.
            let a = nodes.anchor(i);
            let rate_a = if anchoring {
                nodes.rate(field, a)
            } else {
                CellRate::BARE
            };
            let class_a = rate_a.class;
            let anchored = if class_a != 0 { u64::MAX } else { 0 };
            let (ax, ay) = ((a % width) as i64, (a / width) as i64);
            let (ux, uy) = (cx - ax, cy - ay);
            let t_a = nodes.t(a).max(restart_s);
            // The windows are read only where they lie wholly on the map.
            let margin = Window::REACH as i64;
            let in_window =
                cx >= margin && cy >= margin && cx + margin < w as i64 && cy + margin < h as i64;
            let fast = windows.filter(|_| in_window).zip(closed.as_ref());
            // The moves to try, 64 at a time (bit k: move base + k): in the windows, those whose
            // far cell is neither taken out (final: each comes out once, in order of time) nor
            // bare and whose path crosses no bare cell (the windows hold at most 64 moves, so
            // one chunk); otherwise each move tested here.
            for base in (0..moves.len()).step_by(64) {
                let chunk = &moves[base..moves.len().min(base + 64)];
                let live = match fast {
                    Some((ws, closed)) => {
                        let (x, y) = (cx as usize, cy as usize);
                        let closed_w = ws.window.read(closed, x, y);
                        // A path is blocked only by a bare cell it crosses, near the cell.
                        let bare_w = if ws.near_bare.get_index(i) {
                            ws.window.read(ws.bare, x, y)
                        } else {
                            0
                        };
                        ws.open_moves.open(closed_w, bare_w)
                    }
                    None => {
                        let mut live = 0u64;
                        for (k, m) in chunk.iter().enumerate() {
                            let (nx, ny) = (cx + i64::from(m.dx), cy + i64::from(m.dy));
                            if !interior && (nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64) {
                                continue;
                            }
                            let j = (i as isize + m.step) as usize;
                            if done.get_index(j) || !nodes.rate(field, j).burns() {
                                continue;
                            }
                            let crosses_bare = m.over.iter().any(|&o| {
                                let o = (i as isize + o) as usize;
                                !nodes.rate(field, o).burns()
                            });
                            live |= u64::from(!crosses_bare) << k;
                        }
                        live
                    }
                };
                // Two passes: each move's time, with no branch on what it gives, then, in the
                // moves' order, the cells bettered. The far cells' records are read first in a
                // loop of loads alone, so that they are all in flight at once (the first pass
                // is too long for the processor to look that far ahead).
                let table = &tables[base / 64];
                let mut unknown = passes::read_far(nodes.records(), i, table, live, &mut far);
                // The far cells whose rates are not yet known, asked of the field (seldom: the
                // thread beside has computed most), so that the pass below reads them all.
                while unknown != 0 {
                    let k = unknown.trailing_zeros() as usize & 63;
                    unknown &= unknown - 1;
                    let j = (i as isize + table.step[k]) as usize;
                    nodes.rate(field, j);
                    far[k] = nodes.record(j);
                }
                // A live move's far cell burns (it is not bare).
                let passes::Times {
                    mut better,
                    mut lines,
                } = passes::move_times(
                    &ri,
                    table,
                    live,
                    &far,
                    t_from,
                    class_a,
                    past_horizon_s,
                    &mut t_news,
                );
                // No line without an anchor's class; a move that may take the line is decided
                // below.
                lines &= anchored;
                better &= !lines;
                let mut todo = better | lines;
                while todo != 0 {
                    let k = todo.trailing_zeros() as usize;
                    todo &= todo - 1;
                    let m = &chunk[k];
                    let j = (i as isize + m.step) as usize;
                    let mut t_new = t_news[k & 63];
                    let mut via = None;
                    if lines >> k & 1 == 1 {
                        let t_j = nodes.t(j);
                        // From the far cell back to the anchor.
                        let (vx, vy) = (-ux - i64::from(m.dx), -uy - i64::from(m.dy));
                        // Two ways the straight line from the anchor may be taken: from a neighbour on
                        // the line back towards the anchor (the fire's own chain of cells then follows
                        // that line, all of one class), or by any move that continues the line from
                        // the anchor through this cell (so a long move keeps the anchor). The first:
                        // the line's direction, rounded to one of the 8, is this move's (a component
                        // rounds to ±1 where it is at least half the length: 3v² ≥ the other's²).
                        let round = |v: i64, other: i64| {
                            if 3 * v * v >= other * other {
                                v.signum()
                            } else {
                                0
                            }
                        };
                        let on_line = m.neighbour
                            && (round(vx, vy), round(vy, vx))
                                == (-i64::from(m.dx), -i64::from(m.dy));
                        let collinear = ux * i64::from(m.dy) - uy * i64::from(m.dx) == 0
                            && ux * i64::from(m.dx) + uy * i64::from(m.dy) >= 0;
                        if (on_line || collinear) && (vx, vy) != (0, 0) {
                            let straight = t_a
                                + field.straight_time_s(
                                    &rate_a,
                                    -vx as f64 * cell_size_m,
                                    -vy as f64 * cell_size_m,
                                );
                            // Along the line itself the move and the line are equal within the f32
                            // slownesses' precision: take the line, keeping the anchor.
                            if straight < t_new || collinear {
                                (t_new, via) = (straight.min(t_new), Some(a));
                            }
                        }
                        if !(t_new < t_j && t_new <= until_s) {
                            continue;
                        }
                    }
                    // Its time was infinite: reached now.
                    if nodes.t(j).is_infinite() {
                        reached.push(j as u32);
                        let (x, y) = (cx + i64::from(m.dx), cy + i64::from(m.dy));
                        field.reached(j, x as u32, y as u32);
                    }
                    // A cell entered from another class, or by a long move, starts a new line.
                    let anchor = match via {
                        Some(a) => Some(a),
                        None if anchoring
                            && m.neighbour
                            && ri.class != 0
                            && nodes.class_of(j) == ri.class =>
                        {
                            Some(i)
                        }
                        None => None,
                    };
                    nodes.better(j, t_new, anchor);
                    let stamp = heap.push((t_new - t0).max(floor), j as u32, nodes.stamp(j));
                    nodes.set_stamp(j, stamp);
                }
            }
            if embers.is_some() && ri.class & lofting_bits != 0 {
                burnt.push((i as u32, ri.class, t));
                burnt_oldest_s = burnt_oldest_s.min(t);
            }
        }
        embers.as_ref().map_or(0, EmberQueue::landed)
    });
    let ((time_s, spot_fires), nodes, after_out) = match after {
        None => (times_of(&nodes, w, h, earlier, &reached), nodes, None),
        Some(after) => std::thread::scope(|scope| {
            let reached = reached.as_slice();
            // The records, read for the times, are cleared there too for the next search
            // (else its first step, on its critical path).
            let times = scope.spawn(move || {
                let times = times_of(&nodes, w, h, earlier, reached);
                (times, nodes.cleared(n))
            });
            let out = after(field, reached);
            // A panic beside is this thread's, as the scope would report it.
            let (times, nodes) = times
                .join()
                .unwrap_or_else(|p| std::panic::resume_unwind(p));
            (times, nodes, Some(out))
        }),
    };
    scratch.nodes = Some(nodes);
    scratch.queue = Some(heap);
    let reach = open_moves.as_ref().map(OpenMoves::crossed_reach);
    scratch.near_bare =
        (bare.zip(reach).zip(near_bare)).map(|((b, r), (near, bits))| (b, r, near, bits));
    let arrival = Arrival {
        time_s,
        spot_fires,
        firebrands_landed: landed,
        reached,
    };
    (arrival, after_out)
}

/// The time grid of a search's `reached` cells (in `earlier`'s grid where given, its own
/// cells cleared first), and the cells whose time is a spot fire's, ascending.
fn times_of(
    nodes: &Nodes,
    w: u32,
    h: u32,
    earlier: Option<(Grid<f64>, &[u32])>,
    reached: &[u32],
) -> (Grid<f64>, Vec<u32>) {
    let mut time_s = match earlier {
        Some((mut grid, given)) if (grid.width(), grid.height()) == (w, h) => {
            let cells = grid.as_mut_slice();
            for &j in given {
                if let Some(t) = cells.get_mut(j as usize) {
                    *t = f64::INFINITY;
                }
            }
            grid
        }
        _ => Grid::new(w, h, f64::INFINITY),
    };
    let cells = time_s.as_mut_slice();
    // The spot fires in ascending order without a sort: marked, then read off in order.
    let mut lit = BitGrid::new(w, h);
    for &j in reached {
        let j = j as usize;
        cells[j] = nodes.t(j);
        if nodes.spot_lit(j) {
            lit.set_index(j, true);
        }
    }
    (time_s, lit.ones().map(|j| j as u32).collect())
}

mod passes;
mod scratch;
#[cfg(test)]
mod tests;
