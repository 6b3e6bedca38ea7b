//! One fire class's fire under an update's wind: the rate the search reads, what the update
//! reports of the class's cells and how they loft firebrands. The search computes a class when
//! it first needs one, or the thread beside it has computed it ahead of the front
//! ([`super::ahead`]): a class's fire depends only on its key and the update's wind, so both
//! give the same bits.

use crate::fire::behavior::{FireContext, search_fire_in};
use crate::fire::classes::{ASPECTS, ClassKey, LandscapeClasses, aspect_heading_rad};
use crate::fire::crown::FireType;
use crate::fire::firebrands::Lofting;
use crate::fire::fuel_models;
use crate::fire::rate::CellRate;
use crate::fire::rothermel::WindFromUpslope;
use crate::units::M_PER_FT;

/// The search's class of the cells in landscape class `k` is `k + FIRST_CLASS` (0: none), with
/// [`LOFTS`] set where the class lofts firebrands.
pub(crate) const FIRST_CLASS: u32 = 2;

/// Set in the search's class of a class that lofts firebrands, so that the search hands over
/// a burning cell's firebrands without reading a table (a cache miss at each cell) to learn
/// that it lofts none. Only where every class's number fits below it (a landscape of fewer
/// than 2³¹ classes: always, short of a map of 64 GiB of search records); else unset, and
/// every burning cell is looked up.
pub(crate) const LOFTS: u32 = 1 << 31;

/// What an update reports of the cells of one class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClassOutcome {
    /// The head fire's intensity (the crown fire's where crowns burn), kW/m.
    pub fireline_kw_per_m: f32,
    pub fire_type: FireType,
}

/// The fire types in the order of their codes in [`ClassOutcome::packed`].
const FIRE_TYPES: [FireType; 4] = [
    FireType::Surface,
    FireType::Torching,
    FireType::ConditionalCrown,
    FireType::Crowning,
];

impl ClassOutcome {
    /// In one word, never zero, so that a table of them comes zeroed from the allocator with
    /// zero for "not computed" (8 bytes a landscape class, only its pages touched).
    pub(crate) fn packed(self) -> u64 {
        let code = FIRE_TYPES
            .iter()
            .position(|&t| t == self.fire_type)
            .unwrap_or(0) as u64;
        u64::from(self.fireline_kw_per_m.to_bits()) | (code + 1) << 32
    }

    pub(crate) fn unpacked(word: u64) -> Option<Self> {
        let code = (word >> 32).checked_sub(1)?;
        Some(ClassOutcome {
            fireline_kw_per_m: f32::from_bits(word as u32),
            fire_type: *FIRE_TYPES.get(code as usize)?,
        })
    }
}

/// One class's fire.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ClassFire {
    pub rate: CellRate,
    /// `None` where the class does not burn.
    pub outcome: Option<ClassOutcome>,
    /// Where the class lofts firebrands (its crowns burn, or surface fires spot).
    pub lofting: Option<Lofting>,
}

/// What every class's fire shares in one update, to be computed on any thread.
#[derive(Clone, Copy)]
pub(crate) struct ClassFires<'a> {
    pub landscape_classes: &'a LandscapeClasses,
    /// Where the wind blows towards, radians clockwise from north.
    pub wind_heading_rad: f64,
    /// Multiplies every rate (a forecast member's error).
    pub ros_factor: f64,
    /// `None` without spotting; else whether surface fires loft firebrands too.
    pub surface_fire_spotting: Option<bool>,
    /// Whether a class that lofts has [`LOFTS`] set in its search class.
    flags_lofting: bool,
    /// Per upslope direction class, the wind's heading from it and its own sine and cosine:
    /// the same for every class of that direction, found once per update instead of per class.
    turns: [Turn; ASPECTS as usize],
}

/// The wind from one upslope direction, and that direction as its sine and cosine.
#[derive(Clone, Copy)]
struct Turn {
    wind: WindFromUpslope,
    sin_up: f64,
    cos_up: f64,
}

impl Turn {
    fn of(wind_heading_rad: f64, upslope_rad: f64) -> Self {
        let (sin_up, cos_up) = upslope_rad.sin_cos();
        Turn {
            wind: WindFromUpslope::of_rad(wind_heading_rad - upslope_rad),
            sin_up,
            cos_up,
        }
    }
}

/// Whether the classes of a landscape of `classes` classes can carry [`LOFTS`]: every class's
/// number `k + FIRST_CLASS` must lie below it.
fn flags_lofting(classes: usize) -> bool {
    classes as u64 + u64::from(FIRST_CLASS) <= u64::from(LOFTS)
}

impl<'a> ClassFires<'a> {
    pub(crate) fn new(
        landscape_classes: &'a LandscapeClasses,
        wind_heading_rad: f64,
        ros_factor: f64,
        surface_fire_spotting: Option<bool>,
    ) -> Self {
        ClassFires {
            landscape_classes,
            wind_heading_rad,
            ros_factor,
            surface_fire_spotting,
            flags_lofting: flags_lofting(landscape_classes.len()),
            turns: std::array::from_fn(|a| {
                Turn::of(wind_heading_rad, aspect_heading_rad(a as u16))
            }),
        }
    }

    /// The bits of a search class, one of which is set in every class that lofts firebrands
    /// (all of them where the classes are not flagged).
    pub(crate) fn lofting_bits(&self) -> u32 {
        if self.flags_lofting { LOFTS } else { u32::MAX }
    }

    /// The landscape class of search class `c` (`None`: no class, bare ground).
    pub(crate) fn landscape_class(&self, c: u32) -> Option<u32> {
        let c = if self.flags_lofting { c & !LOFTS } else { c };
        c.checked_sub(FIRST_CLASS)
    }

    /// The fire of landscape class `k`.
    pub(crate) fn fire(&self, context: &mut FireContext, k: usize) -> ClassFire {
        self.fire_of(context, k, self.landscape_classes.key(k))
    }

    /// [`Self::fire`] with the class's key already read (a caller reading many keys reads
    /// them together, so that their cache misses overlap).
    pub(crate) fn fire_of(&self, context: &mut FireContext, k: usize, key: ClassKey) -> ClassFire {
        let Some(fuel) = fuel_models::by_number(key.fuel) else {
            return ClassFire {
                rate: CellRate::BARE,
                outcome: None,
                lofting: None,
            };
        };
        let turn = (self.turns.get(usize::from(key.aspect)).copied())
            .unwrap_or_else(|| Turn::of(self.wind_heading_rad, key.upslope_heading_rad()));
        let fire = search_fire_in(context, fuel, key.canopy, turn.wind, key.slope_fraction());
        // The head's heading is upslope + α; its sine and cosine by the angle sum, from α's.
        let (cos_a, sin_a) = fire.head_from_upslope();
        let head = (
            turn.sin_up * cos_a + turn.cos_up * sin_a,
            turn.cos_up * cos_a - turn.sin_up * sin_a,
        );
        let lofts = self
            .surface_fire_spotting
            .is_some_and(|surface| fire.crowns_burn() || surface);
        let flag = if lofts && self.flags_lofting {
            LOFTS
        } else {
            0
        };
        let rate = CellRate::of_head(
            fire.head_ros_mps * self.ros_factor,
            fire.eccentricity(),
            head,
            (k as u32 + FIRST_CLASS) | flag,
        );
        ClassFire {
            rate,
            outcome: rate.burns().then_some(ClassOutcome {
                fireline_kw_per_m: fire.fireline_kw_per_m as f32,
                fire_type: fire.fire_type,
            }),
            lofting: lofts.then(|| Lofting {
                fireline_kw_per_m: fire.fireline_kw_per_m,
                heat_per_area_kj_per_m2: fire.heat_per_area_kj_per_m2,
                flame_length_m: fire.flame_length_m(),
                // The cover downwind: the canopy, or the fuel bed.
                cover_height_m: if key.canopy.height_dm > 0 {
                    f64::from(key.canopy.height_dm) / 10.0
                } else {
                    fuel.depth_ft * M_PER_FT
                },
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flag is set only where no class's number reaches it, so that a class flagged is
    /// never taken for another.
    #[test]
    fn classes_are_flagged_only_below_the_flag() {
        let most = (LOFTS - FIRST_CLASS) as usize;
        assert!(flags_lofting(0) && flags_lofting(most));
        assert!(!flags_lofting(most + 1));
        // The largest class number flagged keeps clear of the flag bit.
        assert_eq!((most as u32 - 1 + FIRST_CLASS) & LOFTS, 0);
    }

    #[test]
    fn outcomes_pack_into_a_nonzero_word_and_back() {
        for fire_type in FIRE_TYPES {
            for fireline_kw_per_m in [0.0f32, 1.5, 31_000.0] {
                let o = ClassOutcome {
                    fireline_kw_per_m,
                    fire_type,
                };
                assert_ne!(o.packed(), 0);
                assert_eq!(ClassOutcome::unpacked(o.packed()), Some(o));
            }
        }
        assert_eq!(ClassOutcome::unpacked(0), None, "not computed");
    }
}
