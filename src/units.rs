//! Conversion factors between the SI units of the simulation and the US customary units of the
//! fire-behaviour equations (Rothermel 1972, Andrews 2018), in one place. Each constant's name
//! says what one of the second unit is in the first: `FT_PER_M` is feet in one metre.

/// Feet in one metre (1 ft = 0.3048 m exactly).
pub const FT_PER_M: f64 = 1.0 / M_PER_FT;
/// Metres in one foot.
pub const M_PER_FT: f64 = 0.3048;
/// ft/min in one m/s (60 s / 0.3048 m).
pub const FT_PER_MIN_PER_MPS: f64 = 60.0 / M_PER_FT;
/// ft/min in one mph (5280 ft / 60 min).
pub const FT_PER_MIN_PER_MPH: f64 = 88.0;
/// ft/min in one chain per hour (66 ft / 60 min).
pub const FT_PER_MIN_PER_CH_PER_H: f64 = 66.0 / 60.0;
/// kW/m in one BTU/ft/s (1.055056 kJ per BTU / 0.3048 m per ft).
pub const KW_PER_M_PER_BTU_PER_FT_S: f64 = 3.461_478;
/// kJ/m² in one BTU/ft² (1.055056 kJ per BTU / 0.092903 m² per ft²).
pub const KJ_PER_M2_PER_BTU_PER_FT2: f64 = 11.356_527;
/// lb/ft² in one short ton per acre (2000 lb / 43 560 ft²).
pub const LB_PER_FT2_PER_TON_PER_ACRE: f64 = 2000.0 / 43_560.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_agree_with_each_other() {
        assert!((FT_PER_M * M_PER_FT - 1.0).abs() < 1e-15);
        assert!((FT_PER_MIN_PER_MPS - 196.850_393_7).abs() < 1e-6);
        // 1 mph = 0.44704 m/s.
        assert!((FT_PER_MIN_PER_MPH / FT_PER_MIN_PER_MPS - 0.447_04).abs() < 1e-12);
        // 1 BTU = 1.055 056 kJ; the factor is given to 7 figures.
        assert!((KW_PER_M_PER_BTU_PER_FT_S * M_PER_FT - 1.055_056).abs() < 1e-5);
    }
}
