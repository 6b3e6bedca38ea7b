//! What the arrival-time search ([`super::spread`]) reads of a map: a cell's elliptical spread,
//! the compact rate the search keeps of it, and the field that answers for each cell.

use crate::fire::firebrands::{EmberSampler, Lofted, Lofting};
use crate::grid::BitGrid;

/// The elliptical spread of one cell.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CellSpread {
    /// Head fire rate of spread, m/s; 0 where nothing burns.
    pub head_ros_mps: f64,
    /// Direction the head fire travels, radians clockwise from north (grid "up", −y).
    pub head_heading_rad: f64,
    pub eccentricity: f64,
}

impl CellSpread {
    pub fn burns(&self) -> bool {
        self.head_ros_mps > 0.0
    }

    /// Rate of spread along `heading_rad` (clockwise from north), m/s.
    #[inline]
    pub fn ros_towards(&self, heading_rad: f64) -> f64 {
        let e = self.eccentricity;
        self.head_ros_mps * (1.0 - e) / (1.0 - e * (heading_rad - self.head_heading_rad).cos())
    }
}

/// A cell's spread as the search keeps it, compact because it reads its neighbours' at every
/// move: the slowness along a unit vector `u` (east, south) is `inv (1 − e·head · u)`, which
/// is `(1 − e cos ψ) / (R (1 − e))` with ψ the angle from the head.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellRate {
    /// `1 / (R (1 − e))`, s/m; below zero where nothing burns (never zero).
    pub inv_s_per_m: f32,
    /// The eccentricity times the head's unit vector (east, south).
    pub e_east: f32,
    pub e_south: f32,
    /// The cell's fire class, 0 for none: a class spreads alike everywhere, so fire crosses
    /// a patch of one class in straight lines from where it entered.
    pub class: u32,
}

impl CellRate {
    pub const BARE: CellRate = CellRate {
        inv_s_per_m: -1.0,
        e_east: 0.0,
        e_south: 0.0,
        class: 0,
    };

    /// The rate of an elliptical spread, in `class`.
    pub fn of(spread: &CellSpread, class: u32) -> Self {
        let (sin, cos) = spread.head_heading_rad.sin_cos();
        Self::of_head(spread.head_ros_mps, spread.eccentricity, (sin, cos), class)
    }

    /// The rate of an elliptical spread with head rate `head_ros_mps` (m/s), eccentricity `e`
    /// and the head's heading (clockwise from north) as its sine and cosine, in `class`.
    pub fn of_head(head_ros_mps: f64, e: f64, (sin, cos): (f64, f64), class: u32) -> Self {
        // Written so that a NaN rate is bare too.
        if head_ros_mps > 0.0 {
            let inv = (1.0 / (head_ros_mps * (1.0 - e))) as f32;
            CellRate {
                inv_s_per_m: inv.max(f32::MIN_POSITIVE),
                e_east: (e * sin) as f32,
                e_south: (-e * cos) as f32,
                class,
            }
        } else {
            Self::BARE
        }
    }

    pub fn burns(&self) -> bool {
        self.inv_s_per_m > 0.0
    }

    /// The rate as four words, the first never zero (the inverse rate is never zero), so that
    /// a zeroed table of them reads "not computed".
    #[inline]
    pub fn bits(&self) -> [u32; 4] {
        [
            self.inv_s_per_m.to_bits(),
            self.e_east.to_bits(),
            self.e_south.to_bits(),
            self.class,
        ]
    }

    #[inline]
    pub fn from_bits([inv, east, south, class]: [u32; 4]) -> Self {
        CellRate {
            inv_s_per_m: f32::from_bits(inv),
            e_east: f32::from_bits(east),
            e_south: f32::from_bits(south),
            class,
        }
    }

    /// Slowness (s/m) along the unit vector (east, south).
    #[inline]
    pub fn slowness(&self, east: f32, south: f32) -> f32 {
        self.inv_s_per_m * (1.0 - (self.e_east * east + self.e_south * south))
    }
}

/// What the arrival-time search asks of a map's spread: each cell's rate, and the spot fires a
/// burning cell lights. The search asks for a cell's rate once, when it first reaches the cell
/// or a neighbour, so a field may compute it only then (see [`super::field`]) and a short
/// horizon touches only the cells the fire can reach.
pub trait SpreadField {
    /// Width and height in cells.
    fn size(&self) -> (u32, u32);
    /// The spread in cell `i` (a row-major index).
    fn rate(&mut self, i: usize) -> CellRate;
    /// The cells that cannot burn in this search, exactly (set: its rate is bare; clear: it
    /// burns), where the field knows them without computing rates; then a long move's path is
    /// tested with a few bit reads instead of the rates of the cells it passes over.
    fn bare_cells(&self) -> Option<&BitGrid> {
        None
    }
    /// Where this search's firebrands land, for a field that spots (none by default).
    fn ember_sampler(&self) -> Option<EmberSampler> {
        None
    }
    /// The bits of a cell's class one of which is set where the class may loft firebrands:
    /// the search hands over only those cells to [`Self::lofted_all`].
    fn lofting_class_bits(&self) -> u32 {
        u32::MAX
    }
    /// The firebrands cell `i` (of fire class `class`, burning since `t_s`) lofts, if any.
    fn lofted(&mut self, _i: usize, _class: u32, _t_s: f64) -> Option<Lofted> {
        None
    }
    /// The loftings (landscape class, lofting) of the classes this field has computed since
    /// last asked, onto `out`: every class of a cell [`Self::lofted`] gives was given first,
    /// and a thread drawing firebrands beside the search learns them so.
    fn new_loftings(&mut self, _out: &mut Vec<(u32, Lofting)>) {}
    /// Landscape class `k`'s number (dense, in the order its fire was computed) and lofting,
    /// if it lofts: for the firebrands drawn on the search's thread.
    fn lofting_of(&self, _k: u32) -> Option<(u32, Lofting)> {
        None
    }
    /// [`Self::lofted`] of each of `cells` (cell, class, burning since, s) that lofts, in
    /// order, onto `out`; a field may look them up together, so that their fetches overlap.
    fn lofted_all(&mut self, cells: &[(u32, u32, f64)], out: &mut Vec<Lofted>) {
        for &(i, class, t_s) in cells {
            out.extend(self.lofted(i as usize, class, t_s));
        }
    }
    /// The search gave cell `i`, at (x, y), its first time: a field that computes rates ahead
    /// of the front may start on the cells around it.
    fn reached(&mut self, _i: usize, _x: u32, _y: u32) {}
    /// Rates computed ahead of the front since last asked, each (cell, rate) given to `keep`,
    /// for the search to keep before it asks for them.
    fn computed_ahead(&mut self, _keep: impl FnMut(u32, CellRate)) {}
    /// Time (s) for fire in the class of `rate` (a cell's of it) to cover (east_m, south_m) in
    /// a straight line.
    fn straight_time_s(&mut self, _rate: &CellRate, _east_m: f64, _south_m: f64) -> f64 {
        f64::INFINITY
    }
}
