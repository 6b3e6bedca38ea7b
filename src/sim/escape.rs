//! The members' own ways out for the `robust` planner: with each forecast, a latest-departure
//! tree per sampled member (one reverse search each, on the forecast's threads), and at a
//! re-plan below the floor the route each tree gives from where the evacuee stands, judged by
//! all the members. Following a tree is a walk, so this tier costs a re-plan next to nothing.

use super::World;
use super::robust::MEMBER_ROUTES;
use crate::forecast::{Ensemble, EscapeTree};
use crate::plan::departure::latest_departure_tree;
use crate::plan::time_aware::TimedRoute;

impl World {
    /// The members whose own ways out a re-plan below the floor tries: up to [`MEMBER_ROUTES`],
    /// evenly spaced (members are independent draws, so these are a sample of them).
    fn picked_members(e: &Ensemble) -> Vec<usize> {
        let n = e.members();
        let count = n.min(MEMBER_ROUTES);
        (0..count).map(|j| j * n / count).collect()
    }

    /// Each picked member's way out from every road cell, keeping the margin to that member's
    /// unusable times: one reverse search per member, made with the forecast (on its threads)
    /// so that a re-plan only follows them.
    pub(super) fn escape_trees(&self, e: &Ensemble) -> Vec<EscapeTree> {
        use rayon::prelude::*;
        let margin = self.scenario.file.planner.safety_margin_s;
        let map = &self.scenario.map;
        let exits: Vec<usize> = self.exits.iter().map(|&c| map.classes().index(c)).collect();
        Self::picked_members(e)
            .into_par_iter()
            .filter_map(|k| {
                let ticks = e.member_ticks(k);
                let (_, moves) = latest_departure_tree(
                    map,
                    Some(&self.blocked),
                    self.scenario.file.evacuee.speeds(),
                    &self.exits,
                    |i| e.tick_time_s(ticks[i]) - margin,
                )
                .ok()?;
                Some(EscapeTree::from_moves(k, &moves, &exits))
            })
            .collect()
    }

    /// Each picked member's own way out from where the evacuee is now (the route of its
    /// escape tree, which keeps the most slack to that member's unusable times), where it still
    /// keeps the margin to them and crosses no cell closed since the forecast, with its P(safe)
    /// over all the members (routes found by several members once).
    pub fn member_routes(&self, e: &Ensemble, margin: f64) -> Vec<(TimedRoute, f64)> {
        let Some(o) = self.outlook.as_ref() else {
            return Vec::new();
        };
        let mut routes: Vec<TimedRoute> = o
            .escape_trees
            .iter()
            .filter_map(|tree| self.follow_escape_tree(e, tree, margin))
            .collect();
        routes.sort_by(|a, b| a.cells.cmp(&b.cells));
        routes.dedup_by(|a, b| a.cells == b.cells);
        routes
            .into_iter()
            .map(|r| {
                let p = e.p_safe(&r.cells, &r.times_s, margin);
                (r, p)
            })
            .collect()
    }

    /// The route of `tree` from the evacuee, leaving now, if it keeps the margin to its
    /// member's unusable times all the way and crosses no cell closed now.
    fn follow_escape_tree(
        &self,
        e: &Ensemble,
        tree: &EscapeTree,
        margin: f64,
    ) -> Option<TimedRoute> {
        let map = &self.scenario.map;
        let grid = map.classes();
        let ticks = e.member_ticks(tree.member);
        let speeds = self.scenario.file.evacuee.speeds();
        let (mut at, mut t) = (self.evacuee, self.time_s);
        let (mut cells, mut times_s) = (vec![at], vec![t]);
        let mut length_cells = 0.0;
        loop {
            let i = grid.index(at);
            if t + margin > e.tick_time_s(ticks[i]) {
                return None;
            }
            if self.exits.contains(&at) {
                break;
            }
            let step = *crate::grid::NEIGHBOURS_8.get(usize::from(tree.next_of(i)?))?;
            let open = |c| map.is_traversable(c, Some(&self.blocked));
            let from = at;
            at = grid.neighbour(at, step)?;
            if !open(at)
                || !crate::grid::diagonal_allowed(from, step, open)
                || cells.len() > grid.len()
            {
                return None;
            }
            t += step.length_cells() * map.cell_size_m() / speeds.on(map.class(at));
            length_cells += step.length_cells();
            cells.push(at);
            times_s.push(t);
        }
        Some(TimedRoute {
            cells,
            times_s,
            length_m: length_cells * map.cell_size_m(),
            min_margin_s: f64::INFINITY,
            expanded: 0,
        })
    }
}
