//! Stochastic spotting: the firebrands a burning cell lofts, where they land and whether they
//! light a spot fire. Seeded, so a run (and each forecast member, from its own seed) is
//! repeatable.
//!
//! The shape follows ELMFIRE's and pyretechnics' lognormal spotting model:
//! - a burning cell lofts a Poisson number of firebrands, `firebrands_per_gj` per GJ of heat it
//!   releases (heat per unit area × cell area);
//! - each flies downwind a lognormal distance whose mean grows with the fireline intensity and
//!   the 20-ft wind, `E[ΔX] = mean_jump_m (I / 1000 kW/m)^a (U_20 / 5 m/s)^b`, with a variance
//!   `jump_variance_to_mean_m × E[ΔX]`, and sideways a normal offset;
//! - a firebrand past Albini's maximum spotting distance for the cell's flame length (behave's
//!   surface fire source, [`super::spot`]) burns out before it lands;
//! - one that lands on fuel lights it with Schroeder's (1969) probability at the air
//!   temperature and the 1-h fuel moisture, after its flight (at the wind speed) and an
//!   ignition delay.
//!
//! Only cells whose crowns burn (torching or crowning) loft firebrands unless
//! `surface_fire_spotting` is set, as in ELMFIRE's default.

use rand_distr::{Distribution, LogNormal, Normal, Poisson};
use serde::Deserialize;

use crate::fire::spot::{Location, Source, Terrain, spotting_with, surface_fire_wind_factor};
use crate::rng::{self, Rng as _};
use crate::units::FT_PER_M;

/// Metres in one statute mile.
const M_PER_MI: f64 = 1609.344;
/// mph in one m/s.
const MPH_PER_MPS: f64 = 3600.0 / M_PER_MI;

/// The `[spotting]` section: the firebrand model's settings.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SpotParams {
    /// Whether burning cells loft firebrands at all (Rothermel model only).
    pub enabled: bool,
    /// Whether a surface fire lofts firebrands too, not only torching and crowning cells.
    pub surface_fire_spotting: bool,
    /// Firebrands lofted per GJ of heat a cell releases.
    pub firebrands_per_gj: f64,
    /// Mean downwind jump at 1000 kW/m and a 5 m/s 20-ft wind, m.
    pub mean_jump_m: f64,
    /// Exponent of the fireline intensity in the mean jump.
    pub intensity_exponent: f64,
    /// Exponent of the 20-ft wind in the mean jump.
    pub wind_exponent: f64,
    /// Variance of the downwind jump over its mean, m (ELMFIRE's normalised variance).
    pub jump_variance_to_mean_m: f64,
    /// Standard deviation of the crosswind offset as a share of the mean jump.
    pub crosswind_sd_fraction: f64,
    /// Air temperature for the ignition probability, °C.
    pub temperature_c: f64,
    /// Time from a firebrand's landing to a spot fire that spreads, s.
    pub ignition_delay_s: f64,
}

impl Default for SpotParams {
    fn default() -> Self {
        Self {
            enabled: true,
            surface_fire_spotting: false,
            firebrands_per_gj: 1.0,
            mean_jump_m: 100.0,
            intensity_exponent: 0.5,
            wind_exponent: 1.0,
            jump_variance_to_mean_m: 250.0,
            crosswind_sd_fraction: 0.2,
            temperature_c: 30.0,
            ignition_delay_s: 120.0,
        }
    }
}

/// Expected number of firebrands from a cell: `n = f × H_A × A`, H_A in kJ/m², A in m², f per
/// GJ (the heat-proportional production of ELMFIRE and pyretechnics).
pub fn expected_firebrands(per_gj: f64, heat_per_area_kj_per_m2: f64, cell_area_m2: f64) -> f64 {
    per_gj * heat_per_area_kj_per_m2 * cell_area_m2 * 1e-6
}

/// Mean downwind jump `E[ΔX] = m (I / 1000)^a (U / 5)^b`, I in kW/m, U the 20-ft wind in m/s, m.
pub fn mean_jump_m(params: &SpotParams, fireline_kw_per_m: f64, wind20_mps: f64) -> f64 {
    mean_jump_with_m(
        params,
        fireline_kw_per_m,
        jump_wind_factor(params, wind20_mps),
    )
}

/// The wind's factor `(U / 5)^b` of [`mean_jump_m`], U the 20-ft wind in m/s.
pub fn jump_wind_factor(params: &SpotParams, wind20_mps: f64) -> f64 {
    (wind20_mps / 5.0).max(0.0).powf(params.wind_exponent)
}

/// [`mean_jump_m`] with its wind factor known ([`jump_wind_factor`]), m.
pub fn mean_jump_with_m(params: &SpotParams, fireline_kw_per_m: f64, wind_factor: f64) -> f64 {
    params.mean_jump_m
        * (fireline_kw_per_m / 1000.0)
            .max(0.0)
            .powf(params.intensity_exponent)
        * wind_factor
}

/// The lognormal's (μ, σ) with mean `m` and variance `v`: `σ² = ln(1 + v/m²)`, `μ = ln m − σ²/2`.
pub fn lognormal_from_moments(mean: f64, variance: f64) -> (f64, f64) {
    let s2 = (1.0 + variance / (mean * mean)).ln();
    (mean.ln() - s2 / 2.0, s2.sqrt())
}

/// Heat of pre-ignition of fine fuel, `Q_ig = 144.512 − 0.266 T − 0.00058 T² − T M
/// + 18.54 (1 − e^(−15.1 M)) + 640 M`, T in °C, M the moisture fraction, cal/g (Schroeder 1969).
pub fn heat_of_preignition_cal_per_g(temperature_c: f64, moisture: f64) -> f64 {
    let (t, m) = (temperature_c, moisture);
    144.512 - 0.266 * t - 0.00058 * t * t - t * m + 18.54 * (1.0 - (-15.1 * m).exp()) + 640.0 * m
}

/// Probability that a firebrand lights fine fuel, `P = 0.000048 X^4.3 / 50` with
/// `X = (400 − Q_ig) / 10`, within 0–1 (Schroeder 1969).
pub fn ignition_probability(temperature_c: f64, moisture: f64) -> f64 {
    let x = ((400.0 - heat_of_preignition_cal_per_g(temperature_c, moisture)) / 10.0).max(0.0);
    (0.000048 * x.powf(4.3) / 50.0).clamp(0.0, 1.0)
}

/// Albini's maximum spotting distance over flat ground from a surface fire with flames
/// `flame_length_m` long, the 20-ft wind `wind20_mps` and cover `cover_height_m` tall, m.
pub fn albini_max_distance_m(flame_length_m: f64, wind20_mps: f64, cover_height_m: f64) -> f64 {
    let factor = surface_fire_wind_factor(wind20_mps * MPH_PER_MPS);
    albini_max_distance_with_m(flame_length_m, wind20_mps, cover_height_m, factor)
}

/// [`albini_max_distance_m`] with the wind's factor known ([`surface_fire_wind_factor`] of the
/// 20-ft wind in mph), m.
pub fn albini_max_distance_with_m(
    flame_length_m: f64,
    wind20_mps: f64,
    cover_height_m: f64,
    wind_factor: f64,
) -> f64 {
    let flat = Terrain {
        location: Location::RidgeTop,
        ridge_to_valley_mi: 0.0,
        ridge_to_valley_ft: 0.0,
    };
    let s = spotting_with(
        &Source::SurfaceFire {
            flame_length_ft: flame_length_m * FT_PER_M,
        },
        wind20_mps * MPH_PER_MPS,
        cover_height_m * FT_PER_M,
        false,
        &flat,
        wind_factor,
    );
    let d = s.flat_distance_mi * M_PER_MI;
    if d.is_finite() { d.max(0.0) } else { 0.0 }
}

/// What a burning cell brings to the firebrand model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lofting {
    pub fireline_kw_per_m: f64,
    pub heat_per_area_kj_per_m2: f64,
    pub flame_length_m: f64,
    /// Height of the cover downwind (the canopy, or the fuel bed), m.
    pub cover_height_m: f64,
}

/// Where the firebrands of one cell land: offsets in metres (east, south) and the time after
/// the cell ignites, for each one that lights a spot fire.
#[derive(Clone, Copy, Debug)]
pub struct Firebrands {
    pub params: SpotParams,
    /// Direction the wind blows towards, radians clockwise from north.
    pub wind_heading_rad: f64,
    pub wind20_mps: f64,
    /// 1-h dead fuel moisture, fraction.
    pub fine_moisture: f64,
    pub cell_area_m2: f64,
    pub seed: u64,
}

/// What every class's firebrands share in one search (they hang on the wind and the weather
/// alone), found once for many cells: three powers and an exponential of each class's ten.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchTerms {
    /// [`Firebrands::downwind`].
    pub downwind: (f64, f64),
    /// Schroeder's ignition probability.
    p_ignite: f64,
    /// [`jump_wind_factor`].
    jump_wind_factor: f64,
    /// [`surface_fire_wind_factor`] of the 20-ft wind in mph.
    spot_wind_factor: f64,
}

impl Firebrands {
    /// What every class's firebrands share under this wind and weather.
    pub fn terms(&self) -> SearchTerms {
        let p = &self.params;
        SearchTerms {
            downwind: self.downwind(),
            p_ignite: ignition_probability(p.temperature_c, self.fine_moisture),
            jump_wind_factor: jump_wind_factor(p, self.wind20_mps),
            spot_wind_factor: surface_fire_wind_factor(self.wind20_mps * MPH_PER_MPS),
        }
    }

    /// What the firebrands of a cell lofting as `lofting` does draw from (the same for every
    /// cell of a fire class): `None` when none can light a spot fire.
    pub fn jumps(&self, lofting: &Lofting) -> Option<Jumps> {
        self.jumps_with(&self.terms(), lofting)
    }

    /// [`Self::jumps`] with this search's [`Self::terms`] known.
    pub fn jumps_with(&self, terms: &SearchTerms, lofting: &Lofting) -> Option<Jumps> {
        let p = &self.params;
        if self.wind20_mps <= 0.0 || lofting.heat_per_area_kj_per_m2 <= 0.0 {
            return None;
        }
        let lambda = expected_firebrands(
            p.firebrands_per_gj,
            lofting.heat_per_area_kj_per_m2,
            self.cell_area_m2,
        );
        let mean = mean_jump_with_m(p, lofting.fireline_kw_per_m, terms.jump_wind_factor);
        let max_m = albini_max_distance_with_m(
            lofting.flame_length_m,
            self.wind20_mps,
            lofting.cover_height_m,
            terms.spot_wind_factor,
        );
        let p_ignite = terms.p_ignite;
        if !(lambda > 0.0 && mean > 0.0 && max_m > 0.0 && p_ignite > 0.0) {
            return None;
        }
        let (mu, sigma) = lognormal_from_moments(mean, p.jump_variance_to_mean_m * mean);
        // Refused here, once, if the count cannot be drawn from.
        Poisson::new(lambda).ok()?;
        Some(Jumps {
            firebrands_mean: lambda,
            along: LogNormal::new(mu, sigma.max(1e-9)).ok()?,
            across: Normal::new(0.0, (p.crosswind_sd_fraction * mean).max(0.0)).ok()?,
            max_m,
            p_ignite,
        })
    }

    /// The spot fires lit from the cell numbered `cell_index` (its draws seeded by it alone, so
    /// they do not depend on the order the cells burn in): (east m, south m, delay s).
    pub fn landings(&self, cell_index: usize, lofting: &Lofting, out: &mut Vec<(f64, f64, f64)>) {
        if let Some(jumps) = self.jumps(lofting) {
            self.landings_toward(cell_index, &jumps, self.downwind(), out);
        }
    }

    /// The downwind unit vector's components (sine and cosine of the wind's heading), for
    /// [`Self::landings_toward`]: the same for every cell of a search.
    pub fn downwind(&self) -> (f64, f64) {
        self.wind_heading_rad.sin_cos()
    }

    /// [`Self::landings`] with the cell's [`Jumps`] and the wind's [`Self::downwind`] known
    /// (found once for many cells: the downwind vector was a twentieth of the firebrands'
    /// thread).
    pub fn landings_toward(
        &self,
        cell_index: usize,
        jumps: &Jumps,
        (sin_h, cos_h): (f64, f64),
        out: &mut Vec<(f64, f64, f64)>,
    ) {
        // One generator per cell, its seed mixed from the run's and the cell's number.
        let mut rng =
            rng::seeded(self.seed ^ (cell_index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        // Made per cell: a Poisson distribution holds a dozen precomputed numbers, too many to
        // keep for each of a landscape's hundreds of thousands of classes (`jumps` checked it).
        let Ok(poisson) = Poisson::new(jumps.firebrands_mean) else {
            return;
        };
        let count = poisson.sample(&mut rng) as u64;
        for _ in 0..count.min(10_000) {
            let along: f64 = jumps.along.sample(&mut rng);
            let across: f64 = jumps.across.sample(&mut rng);
            let lights = rng.random::<f64>() < jumps.p_ignite;
            if along > jumps.max_m || !lights {
                continue;
            }
            // Downwind unit vector (east, south) = (sin h, −cos h); crosswind (cos h, sin h).
            let east = along * sin_h + across * cos_h;
            let south = -along * cos_h + across * sin_h;
            let delay = along / self.wind20_mps + self.params.ignition_delay_s;
            out.push((east, south, delay));
        }
    }
}

/// A burning cell's firebrands, to be drawn on any thread: the cell (row-major index), when it
/// caught fire, and its landscape class, whose [`Lofting`] the drawing thread looks up
/// ([`ClassLoftings`]): the search hands over no table read of its own (they were a tenth of
/// its dry update, each a cache miss).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lofted {
    pub cell: u32,
    pub t_s: f64,
    pub class: u32,
}

/// How each landscape class that lofts does so, as a thread beside the search learns it: the
/// search sends each class's [`Lofting`] once, when it keeps the class's fire (before any of
/// its cells can burn), and the thread numbers them in that order for its [`JumpsByClass`].
#[derive(Clone, Debug, Default)]
pub struct ClassLoftings {
    /// By landscape class: 1 + its number (0: not known to loft).
    number: Vec<u32>,
    loftings: Vec<Lofting>,
}

impl ClassLoftings {
    /// Learns these classes' loftings (landscape class, lofting); a class learned twice keeps
    /// its first (a class's fire is the same whichever thread computed it).
    pub fn learn(&mut self, new: &[(u32, Lofting)]) {
        for &(k, lofting) in new {
            let k = k as usize;
            if self.number.len() <= k {
                self.number.resize(k + 1, 0);
            }
            if self.number[k] == 0 {
                self.loftings.push(lofting);
                self.number[k] = self.loftings.len() as u32;
            }
        }
    }

    /// Landscape class `k`'s number and lofting, if it lofts.
    pub fn of(&self, k: u32) -> Option<(u32, Lofting)> {
        let n = self.number.get(k as usize)?.checked_sub(1)?;
        Some((n, *self.loftings.get(n as usize)?))
    }
}

/// Fire classes' [`Jumps`], found when one of their cells first lofts (`None` inside: it lights
/// none), kept by whoever draws the firebrands: every class's ([`Default`], a slot for each class
/// up to the highest seen), or the last few classes' ([`JumpsByClass::recent`]).
#[derive(Clone, Debug)]
pub struct JumpsByClass(Kept);

#[derive(Clone, Debug)]
enum Kept {
    Every(Vec<Option<Option<Jumps>>>),
    /// Slot `class % RECENT_SLOTS`, with its class.
    Recent(Vec<Option<(u32, Option<Jumps>)>>),
}

/// Slots of [`JumpsByClass::recent`].
const RECENT_SLOTS: usize = 256;

impl Default for JumpsByClass {
    fn default() -> Self {
        JumpsByClass(Kept::Every(Vec::new()))
    }
}

impl JumpsByClass {
    /// A few classes' jumps alone (a few dozen kilobytes), for a thread that draws now and then
    /// beside one that keeps every class's (some 64 bytes for each of up to a million classes).
    pub fn recent() -> Self {
        JumpsByClass(Kept::Recent(vec![None; RECENT_SLOTS]))
    }

    /// Class `class`'s jumps if kept (`Some(None)`: it lights none), `None` if not yet made: a
    /// look-up alone, for a caller that reads many slots together before it draws.
    pub fn kept(&self, class: u32) -> Option<Option<Jumps>> {
        match &self.0 {
            Kept::Every(slots) => slots.get(class as usize).copied().flatten(),
            Kept::Recent(slots) => match slots[class as usize % RECENT_SLOTS] {
                Some((c, jumps)) if c == class => Some(jumps),
                _ => None,
            },
        }
    }

    /// Class `class`'s jumps, made by `make` if not kept.
    fn of(&mut self, class: u32, make: impl FnOnce() -> Option<Jumps>) -> Option<Jumps> {
        match &mut self.0 {
            Kept::Every(slots) => {
                let k = class as usize;
                if slots.len() <= k {
                    slots.resize(k + 1, None);
                }
                *slots[k].get_or_insert_with(make)
            }
            Kept::Recent(slots) => {
                let slot = &mut slots[class as usize % RECENT_SLOTS];
                match *slot {
                    Some((c, jumps)) if c == class => jumps,
                    _ => {
                        let jumps = make();
                        *slot = Some((class, jumps));
                        jumps
                    }
                }
            }
        }
    }
}

/// Where the firebrands of one search land on its map: what a thread beside the search needs to
/// turn [`Lofted`] cells into spot fires (each cell's draws are its own, so any thread gives the
/// same ones).
#[derive(Clone, Copy, Debug)]
pub struct EmberSampler {
    pub brands: Firebrands,
    pub width: u32,
    pub height: u32,
    pub cell_size_m: f64,
    /// No spot fire is lit before this time (the search's start).
    pub not_before_s: f64,
}

impl EmberSampler {
    /// The least time from a cell's ignition to a spot fire it lights: every firebrand flies,
    /// then waits the ignition delay. A search may sample a cell's firebrands this much later.
    pub fn min_delay_s(&self) -> f64 {
        self.brands.params.ignition_delay_s.max(0.0)
    }

    /// The spot fires `job` lights, pushed onto `out` as (cell index, ignition time s); the
    /// number of firebrands that landed on the map and lit, whether or not the fire had got
    /// there first. `lofting`: the job's class's number (the key of `jumps`) and lofting, as
    /// the drawing thread knows them; `terms` the search's ([`Firebrands::terms`]).
    /// `kept`: the class's jumps as [`JumpsByClass::kept`] read them, if read before (else
    /// looked up here). `scratch` holds the landings meanwhile.
    #[allow(clippy::too_many_arguments)]
    pub fn land(
        &self,
        terms: &SearchTerms,
        job: &Lofted,
        (number, lofting): (u32, Lofting),
        kept: Option<Option<Jumps>>,
        jumps: &mut JumpsByClass,
        scratch: &mut Vec<(f64, f64, f64)>,
        out: &mut Vec<(u32, f64)>,
    ) -> usize {
        let class_jumps = match kept {
            Some(kept) => kept,
            None => jumps.of(number, || self.brands.jumps_with(terms, &lofting)),
        };
        let Some(class_jumps) = class_jumps else {
            return 0;
        };
        scratch.clear();
        let i = job.cell as usize;
        self.brands
            .landings_toward(i, &class_jumps, terms.downwind, scratch);
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let (cx, cy) = (
            (i % self.width as usize) as f64,
            (i / self.width as usize) as f64,
        );
        let mut landed = 0;
        for &(east, south, delay) in scratch.iter() {
            // The cell a landing lies in: its coordinates' floors, which off the map's negative
            // side are never wanted, so a truncation (no `floor` call: the baseline x86-64 has
            // no rounding instruction) on the rest; against the map's (whole) width and height
            // a coordinate and its floor compare alike.
            let x = cx + 0.5 + east / self.cell_size_m;
            let y = cy + 0.5 + south / self.cell_size_m;
            if x < 0.0 || y < 0.0 || x >= w || y >= h {
                continue;
            }
            let j = y as u32 * self.width + x as u32;
            if j == job.cell {
                continue;
            }
            landed += 1;
            out.push((j, (job.t_s + delay).max(self.not_before_s)));
        }
        landed
    }
}

/// The distributions one fire class's firebrands are drawn from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jumps {
    /// Mean firebrands lofted (the Poisson count's λ).
    firebrands_mean: f64,
    along: LogNormal<f64>,
    across: Normal<f64>,
    /// Albini's maximum spotting distance, m.
    pub max_m: f64,
    /// Schroeder's ignition probability.
    pub p_ignite: f64,
}

#[cfg(test)]
mod tests;
