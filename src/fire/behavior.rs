//! One cell's fire: the surface fire of its fuel under the 20-ft wind (adjusted to midflame by
//! its fuel bed and canopy) and its slope, and the crown fire where a canopy can carry one.
//!
//! The fire type decides the cell's spread: a crowning cell runs at the active crown fire's
//! rate with the crown fire's ellipse (L/W `1 + 0.125 U_20`, Rothermel 1991); a torching cell
//! at Scott & Reinhardt's (2001) passive crown fire rate with the surface fire's ellipse; any
//! other at the surface rate. The head keeps the surface fire's direction of maximum spread (as
//! behave and FlamMap do).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::fire::crown::{
    CanopyFuel, CrownStand, FireType, SurfaceInput, critical_open_wind_ft_per_min,
    crown_ros_ft_per_min,
};
use crate::fire::fuel::FuelModel;
use crate::fire::landscape::CanopyCell;
use crate::fire::rothermel::{Bed, HeadFire, Moisture, WindFromUpslope, prepare_bed};
use crate::fire::wind::wind_adjustment_factor;
use crate::units::{KJ_PER_M2_PER_BTU_PER_FT2, KW_PER_M_PER_BTU_PER_FT_S, M_PER_FT};

/// The fire of one cell, its head direction relative to the cell's upslope direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellFire {
    /// Head fire rate of spread, m/s.
    pub head_ros_mps: f64,
    /// Head direction, radians clockwise from upslope.
    pub head_from_upslope_rad: f64,
    pub length_to_width: f64,
    pub fire_type: FireType,
    /// Fireline intensity of the head fire (the crown fire's where the crowns burn), kW/m.
    pub fireline_kw_per_m: f64,
    /// Heat released per unit area, surface and burning crowns together, kJ/m².
    pub heat_per_area_kj_per_m2: f64,
    /// Flame length (the crown fire's where the crowns burn), m.
    pub flame_length_m: f64,
    /// Midflame wind as a share of the 20-ft wind.
    pub waf: f64,
}

impl CellFire {
    /// Eccentricity of the fire ellipse.
    pub fn eccentricity(&self) -> f64 {
        eccentricity(self.length_to_width)
    }

    /// Whether the crowns take part (passive or active crown fire).
    pub fn crowns_burn(&self) -> bool {
        self.fire_type.crowns_burn()
    }
}

/// Eccentricity of a fire ellipse of length-to-width ratio `lw`, `√(LW² − 1) / LW`.
fn eccentricity(lw: f64) -> f64 {
    (lw * lw - 1.0).max(0.0).sqrt() / lw
}

/// What every cell's fire shares in one update: the moisture, the 20-ft wind, each fuel's bed
/// (prepared once), the active crown fire's rate (one fuel model 10 fire), per bulk density
/// the critical open wind, and per fuel and canopy a [`Stand`].
#[derive(Clone, Debug)]
pub struct FireContext {
    pub moisture: Moisture,
    pub foliar_moisture: f64,
    pub wind20_ft_per_min: f64,
    beds: Vec<Option<Bed>>,
    crown_ros_ft_per_min: f64,
    open_winds: Vec<(u16, f64)>,
    /// By fuel number and canopy ([`stand_key`]): a LANDFIRE landscape may hold thousands of
    /// both together.
    stands: HashMap<u64, Stand, BuildHasherDefault<KeyMixer>>,
}

/// Stands kept at most by one context (each some 240 bytes): a few thousand make a LANDFIRE
/// landscape's, and the bound holds the cache to a few megabytes whatever the canopy.
const MAX_STANDS: usize = 1 << 14;

/// A fuel number and canopy in one integer (8 + 8 + 3 × 16 bits: nothing is lost).
fn stand_key(fuel: u8, c: CanopyCell) -> u64 {
    u64::from(fuel)
        | u64::from(c.cover_pct) << 8
        | u64::from(c.height_dm) << 16
        | u64::from(c.base_height_dm) << 32
        | u64::from(c.bulk_density_cg_per_m3) << 48
}

/// The stands' hasher: the keys are not chosen by anyone hostile (they come from the fuel and
/// canopy of the map's cells), so one multiply and shift mixing the 64 bits is enough; SipHash
/// cost a tenth of a class's fire.
#[derive(Default)]
struct KeyMixer(u64);

impl Hasher for KeyMixer {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, k: u64) {
        // An odd constant near 2⁶⁴/φ spreads every input bit into the high bits, folded down.
        let m = (self.0 ^ k).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.0 = m ^ (m >> 29);
    }
}

/// What every cell of one fuel under one canopy shares under the update's wind, so that a cell
/// costs only what its slope and aspect decide.
#[derive(Clone, Copy, Debug)]
struct Stand {
    bed: Bed,
    waf: f64,
    /// The bed's wind factor at the midflame wind.
    phi_w: f64,
    /// Where crowns are: the crown fire's shares, and the wind factor at the midflame wind of
    /// O'_active (the 20-ft wind that makes the crown fire active).
    crown: Option<(CrownStand, f64)>,
}

impl FireContext {
    pub fn new(moisture: Moisture, foliar_moisture: f64, wind20_ft_per_min: f64) -> Self {
        Self {
            crown_ros_ft_per_min: crown_ros_ft_per_min(&moisture, wind20_ft_per_min),
            moisture,
            foliar_moisture,
            wind20_ft_per_min,
            beds: vec![None; 256],
            open_winds: Vec::new(),
            stands: HashMap::default(),
        }
    }

    /// Whether every cell of `fuel` burns in this context, whatever its slope, wind and canopy:
    /// its surface fire spreads (wind and slope only multiply its rate) and, where a canopy
    /// may torch, the crown fire it would pass to spreads too (a torching cell's rate is
    /// `R_s (1 − CFB) + CFB R_active`, zero at CFB 1 if `R_active` is).
    pub fn fuel_always_burns(&mut self, fuel: &FuelModel) -> bool {
        self.bed(fuel).spreads() && self.crown_ros_ft_per_min > 0.0
    }

    fn bed(&mut self, fuel: &FuelModel) -> Bed {
        let slot = &mut self.beds[usize::from(fuel.number)];
        *slot.get_or_insert_with(|| prepare_bed(fuel, &self.moisture))
    }

    fn stand(&mut self, fuel: &FuelModel, canopy: CanopyCell) -> Stand {
        let key = stand_key(fuel.number, canopy);
        if let Some(s) = self.stands.get(&key) {
            return *s;
        }
        let bed = self.bed(fuel);
        let waf = wind_adjustment_factor(fuel.depth_ft, canopy.wind_canopy());
        let crown = canopy.has_crowns().then(|| {
            let canopy_fuel = CanopyFuel {
                base_height_ft: canopy.base_height_ft(),
                height_ft: canopy.height_ft(),
                bulk_density_kg_per_m3: canopy.bulk_density_kg_per_m3(),
                foliar_moisture: self.foliar_moisture,
            };
            let o_active = self.open_wind(canopy.bulk_density_cg_per_m3);
            let stand = CrownStand::new(
                &canopy_fuel,
                bed.heat_per_area_btu_per_ft2(),
                self.wind20_ft_per_min,
                self.crown_ros_ft_per_min,
                o_active,
            );
            (stand, bed.wind_factor(o_active * waf))
        });
        let stand = Stand {
            bed,
            waf,
            phi_w: bed.wind_factor(self.wind20_ft_per_min * waf),
            crown,
        };
        // A landscape whose every cell has a canopy of its own would make the cache as large
        // as the map and save nothing; past this many it computes the rest as it meets them.
        if self.stands.len() < MAX_STANDS {
            self.stands.insert(key, stand);
        }
        stand
    }

    /// O'_active for a bulk density in LANDFIRE's units (kg/m³ × 100).
    fn open_wind(&mut self, cbd: u16) -> f64 {
        if let Some(&(_, o)) = self.open_winds.iter().find(|(c, _)| *c == cbd) {
            return o;
        }
        let o = critical_open_wind_ft_per_min(&self.moisture, f64::from(cbd) / 100.0);
        self.open_winds.push((cbd, o));
        o
    }
}

/// The fire of a cell with `fuel` under `canopy`, a 20-ft wind of `wind20_ft_per_min` heading
/// `wind_from_upslope_rad` (clockwise from upslope) and a slope of `slope_fraction`.
pub fn cell_fire(
    fuel: &FuelModel,
    canopy: CanopyCell,
    moisture: &Moisture,
    foliar_moisture: f64,
    wind20_ft_per_min: f64,
    wind_from_upslope_rad: f64,
    slope_fraction: f64,
) -> CellFire {
    let mut context = FireContext::new(*moisture, foliar_moisture, wind20_ft_per_min);
    cell_fire_in(
        &mut context,
        fuel,
        canopy,
        wind_from_upslope_rad,
        slope_fraction,
    )
}

/// [`cell_fire`] under a shared [`FireContext`].
pub fn cell_fire_in(
    context: &mut FireContext,
    fuel: &FuelModel,
    canopy: CanopyCell,
    wind_from_upslope_rad: f64,
    slope_fraction: f64,
) -> CellFire {
    let wind = WindFromUpslope::of_rad(wind_from_upslope_rad);
    let fire = search_fire_in(context, fuel, canopy, wind, slope_fraction);
    CellFire {
        head_ros_mps: fire.head_ros_mps,
        head_from_upslope_rad: fire.head.from_upslope_rad(),
        length_to_width: fire.length_to_width,
        fire_type: fire.fire_type,
        fireline_kw_per_m: fire.fireline_kw_per_m,
        heat_per_area_kj_per_m2: fire.heat_per_area_kj_per_m2,
        flame_length_m: fire.flame_length_m(),
        waf: fire.waf,
    }
}

/// A cell's fire as an update's search takes it: [`CellFire`] with the surface head fire's
/// direction as its factor vector, not an angle, and the flame length computed only when
/// asked. An update computes one per fire class and needs neither for most (an `atan2`, a
/// sine and cosine back, and a power each).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SearchFire {
    pub head_ros_mps: f64,
    /// The surface head fire: the head's direction is its factor vector's.
    pub head: HeadFire,
    pub length_to_width: f64,
    pub fire_type: FireType,
    pub fireline_kw_per_m: f64,
    pub heat_per_area_kj_per_m2: f64,
    pub waf: f64,
    /// Where crowns burn, their flame length, ft (else the surface fire's, from `head`).
    crown_flame_length_ft: Option<f64>,
}

impl SearchFire {
    /// The head's direction clockwise from upslope as a unit vector (along upslope, across
    /// it): (1, 0) where wind and slope cancel, as [`HeadFire::from_upslope_rad`] gives 0.
    pub fn head_from_upslope(&self) -> (f64, f64) {
        let h = &self.head;
        if h.phi_e > 0.0 {
            (h.factor.0 / h.phi_e, h.factor.1 / h.phi_e)
        } else {
            (1.0, 0.0)
        }
    }

    /// Flame length (the crown fire's where the crowns burn), m.
    pub fn flame_length_m(&self) -> f64 {
        (self.crown_flame_length_ft).unwrap_or_else(|| self.head.flame_length_ft()) * M_PER_FT
    }

    pub fn eccentricity(&self) -> f64 {
        eccentricity(self.length_to_width)
    }

    pub fn crowns_burn(&self) -> bool {
        self.fire_type.crowns_burn()
    }
}

/// The fire of a cell with `fuel` under `canopy` with the wind `wind` (its heading from
/// upslope) and a slope of `slope_fraction`, under a shared [`FireContext`].
pub(crate) fn search_fire_in(
    context: &mut FireContext,
    fuel: &FuelModel,
    canopy: CanopyCell,
    wind: WindFromUpslope,
    slope_fraction: f64,
) -> SearchFire {
    let stand = context.stand(fuel, canopy);
    let bed = &stand.bed;
    let head = bed.head_fire_with(stand.phi_w, wind, slope_fraction);
    let heat_per_area_btu = bed.heat_per_area_btu_per_ft2();
    let surface_only = SearchFire {
        head_ros_mps: head.ros_ft_per_min * M_PER_FT / 60.0,
        head,
        length_to_width: head.length_to_width,
        fire_type: FireType::Surface,
        fireline_kw_per_m: head.fireline_btu_per_ft_s * KW_PER_M_PER_BTU_PER_FT_S,
        heat_per_area_kj_per_m2: heat_per_area_btu * KJ_PER_M2_PER_BTU_PER_FT2,
        waf: stand.waf,
        crown_flame_length_ft: None,
    };
    let Some((crown_stand, phi_w_at_o)) = stand.crown else {
        return surface_only;
    };
    if head.ros_ft_per_min <= 0.0 {
        return surface_only;
    }
    // R'_SA: the surface fire at the 20-ft wind that makes the crown fire active (O'_active).
    let ros_at_o = bed.head_ros_with_ft_per_min(phi_w_at_o, wind, slope_fraction);
    let input = SurfaceInput {
        ros_ft_per_min: head.ros_ft_per_min,
        fireline_btu_per_ft_s: head.fireline_btu_per_ft_s,
        // Not read here: the crown fire passes it on only where the crowns do not burn, and
        // there the flame length is the surface fire's, from `head` when asked.
        flame_length_ft: f64::NAN,
        heat_per_unit_area_btu_per_ft2: heat_per_area_btu,
        ros_at_critical_open_wind_ft_per_min: ros_at_o,
    };
    let crown = crown_stand.fire(&input);
    if !crown.fire_type.crowns_burn() {
        return SearchFire {
            fire_type: crown.fire_type,
            ..surface_only
        };
    }
    let length_to_width = match crown.fire_type {
        FireType::Crowning => crown.crown_length_to_width,
        _ => head.length_to_width,
    };
    let ros_ft_per_min = crown.sr_final_ros_ft_per_min;
    let fireline_btu = crown.sr_final_fireline_btu_per_ft_s;
    // H_A = 60 I / R: the surface's heat and the burning share of the crowns'.
    let hpua_btu = if ros_ft_per_min > 0.0 {
        60.0 * fireline_btu / ros_ft_per_min
    } else {
        heat_per_area_btu
    };
    SearchFire {
        head_ros_mps: ros_ft_per_min * M_PER_FT / 60.0,
        head,
        length_to_width: length_to_width.max(1.0),
        fire_type: crown.fire_type,
        fireline_kw_per_m: fireline_btu * KW_PER_M_PER_BTU_PER_FT_S,
        heat_per_area_kj_per_m2: hpua_btu * KJ_PER_M2_PER_BTU_PER_FT2,
        waf: stand.waf,
        crown_flame_length_ft: Some(crown.sr_final_flame_length_ft),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fire::fuel_models;
    use crate::fire::rothermel::surface_fire;
    use crate::units::FT_PER_MIN_PER_MPH;

    fn timber() -> CanopyCell {
        CanopyCell {
            cover_pct: 40,
            height_dm: 200,
            base_height_dm: 10,
            bulk_density_cg_per_m3: 20,
        }
    }

    /// Without a canopy a cell has its surface fire; a low, dense canopy in a strong wind over
    /// brush crowns and then runs at the active crown rate, with the crown ellipse.
    #[test]
    fn the_fire_type_sets_the_spread() {
        let m = Moisture::REFERENCE;
        let fm10 = fuel_models::standard(10).expect("fm10");
        let calm = cell_fire(fm10, timber(), &m, 1.0, 0.0, 0.0, 0.0);
        let open = cell_fire(fm10, CanopyCell::NONE, &m, 1.0, 0.0, 0.0, 0.0);
        assert_eq!(open.fire_type, FireType::Surface);
        assert!(!calm.crowns_burn(), "{:?}", calm.fire_type);
        assert!((calm.head_ros_mps - open.head_ros_mps).abs() < 1e-12);

        let wind = 30.0 * FT_PER_MIN_PER_MPH;
        let strong = cell_fire(fm10, timber(), &m, 1.0, wind, 0.0, 0.0);
        assert_eq!(strong.fire_type, FireType::Crowning);
        let crown_mps = crown_ros_ft_per_min(&m, wind) * M_PER_FT / 60.0;
        assert!((strong.head_ros_mps / crown_mps - 1.0).abs() < 1e-9);
        assert!((strong.length_to_width - (1.0 + 0.125 * 30.0)).abs() < 1e-9);
        let surface = cell_fire(fm10, CanopyCell::NONE, &m, 1.0, wind, 0.0, 0.0);
        assert!(strong.fireline_kw_per_m > surface.fireline_kw_per_m);
        assert!(strong.heat_per_area_kj_per_m2 > surface.heat_per_area_kj_per_m2);
        // The canopy shelters the surface fire from the wind.
        assert!(strong.waf < surface.waf);
    }

    /// One context shared by many cells gives each the fire a fresh one gives it: what it keeps
    /// per fuel and canopy is kept for that fuel and canopy only.
    #[test]
    fn a_shared_context_gives_each_cell_its_own_fire() {
        let m = Moisture {
            one_hour: 0.03,
            ten_hour: 0.04,
            hundred_hour: 0.05,
            live_herb: 0.3,
            live_woody: 0.6,
        };
        let wind = 25.0 * FT_PER_MIN_PER_MPH;
        let mut context = FireContext::new(m, 1.0, wind);
        let canopies = [
            CanopyCell::NONE,
            timber(),
            CanopyCell {
                bulk_density_cg_per_m3: 5,
                ..timber()
            },
            CanopyCell {
                base_height_dm: 40,
                ..timber()
            },
            CanopyCell {
                bulk_density_cg_per_m3: 35,
                ..timber()
            },
        ];
        let mut types = std::collections::HashSet::new();
        for round in 0..2 {
            for number in [2, 8, 10, 165] {
                let fuel = fuel_models::by_number(number).expect("fuel");
                for canopy in canopies {
                    for (k, slope) in [0.0, 0.2, 0.6].into_iter().enumerate() {
                        let heading = 0.7 * k as f64 + f64::from(round);
                        let shared = cell_fire_in(&mut context, fuel, canopy, heading, slope);
                        let fresh = cell_fire(fuel, canopy, &m, 1.0, wind, heading, slope);
                        assert_eq!(shared, fresh, "fuel {number}, {canopy:?}, slope {slope}");
                        types.insert(fresh.fire_type.name());
                    }
                }
            }
        }
        assert!(types.len() >= 3, "{types:?}");
    }

    /// A landscape with a canopy of its own in every cell keeps the context's stands bounded,
    /// and the cells met past the bound get the fire a fresh context gives them.
    #[test]
    fn the_stands_kept_stay_bounded_and_the_rest_are_computed_alike() {
        let m = Moisture::REFERENCE;
        let wind = 15.0 * FT_PER_MIN_PER_MPH;
        let mut context = FireContext::new(m, 1.0, wind);
        let fuel = fuel_models::by_number(10).expect("FM10");
        let canopy = |k: u16| CanopyCell {
            height_dm: 150 + k % 200,
            base_height_dm: 20 + k / 200,
            ..timber()
        };
        let count = u16::try_from(MAX_STANDS + 2_000).expect("fits");
        for k in 0..count {
            cell_fire_in(&mut context, fuel, canopy(k), 0.3, 0.2);
        }
        assert_eq!(context.stands.len(), MAX_STANDS);
        for k in [0, count / 2, count - 1] {
            let shared = cell_fire_in(&mut context, fuel, canopy(k), 0.3, 0.2);
            let fresh = cell_fire(fuel, canopy(k), &m, 1.0, wind, 0.3, 0.2);
            assert_eq!(shared, fresh, "canopy {k}");
        }
    }

    /// Between the surface and the active crown fire lies the torching cell: faster than its
    /// surface fire (crown fraction burned above zero) and slower than the crown fire.
    #[test]
    fn torching_runs_between_surface_and_crown() {
        let m = Moisture::REFERENCE;
        let fm10 = fuel_models::standard(10).expect("fm10");
        let sparse = CanopyCell {
            bulk_density_cg_per_m3: 3,
            ..timber()
        };
        let mut seen = false;
        for mph_20 in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0] {
            let wind = mph_20 * FT_PER_MIN_PER_MPH;
            let fire = cell_fire(fm10, sparse, &m, 1.0, wind, 0.0, 0.0);
            if fire.fire_type == FireType::Torching {
                seen = true;
                let waf = fire.waf;
                let s = surface_fire(fm10, &m, wind * waf, 0.0, 0.0);
                let crown = crown_ros_ft_per_min(&m, wind);
                let ros = fire.head_ros_mps * 60.0 / M_PER_FT;
                assert!(ros >= s.head_ros_ft_per_min && ros <= crown, "{mph_20} mph");
            }
        }
        assert!(seen, "a sparse canopy torches at some wind");
    }
}
