//! The moves of the fire's arrival-time search ([`super::spread`]): which offsets a cell
//! spreads to, and the cells a long move passes over.

/// Which moves fire may make from a cell: every primitive (dx, dy) with |dx|, |dy| ≤ `reach`.
/// Reach 1 is the 8 neighbours, 2 gives 16, 3 gives 32, 5 gives 80. The contour error against
/// the analytic ellipse grows with the largest angle between two moves (it is a polygon inscribed
/// in the ellipse) and with the fire's elongation: on flat FM 1 fuel under a 3 mph wind, with the
/// head 100 cells out, it is 15 cells with reach 1, 3.2 with reach 3 and 1.3 with reach 5.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stencil {
    pub reach: u8,
}

impl Default for Stencil {
    fn default() -> Self {
        Self::REACH_5
    }
}

impl Stencil {
    pub const EIGHT: Stencil = Stencil { reach: 1 };
    pub const SIXTEEN: Stencil = Stencil { reach: 2 };
    pub const THIRTY_TWO: Stencil = Stencil { reach: 3 };
    pub const REACH_5: Stencil = Stencil { reach: 5 };

    /// The moves, as (dx, dy).
    pub fn offsets(self) -> Vec<(i32, i32)> {
        let reach = i32::from(self.reach.max(1));
        let gcd = |mut a: i32, mut b: i32| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a.abs()
        };
        let mut out = Vec::new();
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                if (dx, dy) != (0, 0) && gcd(dx, dy) == 1 {
                    out.push((dx, dy));
                }
            }
        }
        out
    }
}

/// The cells strictly between (0,0) and (dx,dy) that a straight move passes over (the cells its
/// centre line enters, sampled finely).
pub(crate) fn passed_cells(dx: i32, dy: i32) -> Vec<(i32, i32)> {
    let steps = 8 * dx.abs().max(dy.abs());
    let mut out: Vec<(i32, i32)> = Vec::new();
    for s in 1..steps {
        let f = f64::from(s) / f64::from(steps);
        let c = (
            (f * f64::from(dx)).round() as i32,
            (f * f64::from(dy)).round() as i32,
        );
        if c != (0, 0) && c != (dx, dy) && !out.contains(&c) {
            out.push(c);
        }
    }
    out
}
