//! Fire behaviour fuel models: the 13 standard ones (Anderson 1982, after Albini 1976) here,
//! Scott & Burgan's (2005) 40 in [`super::sb40`], and the lookup by number or code for both.
//!
//! The values are BehavePlus's (firelab/behave `fuelModels.cpp`, the reference we validate
//! against): loads in lb/ft² to three decimals, Albini's (1976) units, rather than Anderson's
//! (1982) tons per acre converted exactly, and fuel model 7's live woody surface-area-to-volume
//! ratio 1500 ft⁻¹ rather than Anderson's 1550. With the exact conversion and 1550, model 7 ran
//! 0.57 % slow with no wind and no slope and model 10 0.19 % fast (the rounding of the loads is
//! most of the rest). The 10-h and 100-h classes have surface-area-to-volume ratios of 109 and
//! 30 ft⁻¹ in every model, and every class has a heat content of 8000 BTU/lb.

pub use super::fuel::FuelModel;

#[allow(clippy::too_many_arguments)]
const fn model(
    number: u8,
    code: &'static str,
    name: &'static str,
    loads_lb_per_ft2: [f64; 5],
    sav_1h: f64,
    sav_live: [f64; 2],
    depth_ft: f64,
    dead_extinction_moisture_pct: f64,
) -> FuelModel {
    FuelModel {
        number,
        code,
        name,
        loads_lb_per_ft2,
        sav_per_ft: [sav_1h, 109.0, 30.0, sav_live[0], sav_live[1]],
        depth_ft,
        dead_extinction_moisture_pct,
        heat_content_btu_per_lb: 8000.0,
        dynamic: false,
    }
}

/// Fuel models 1–13, index = number − 1.
pub const STANDARD_13: [FuelModel; 13] = [
    model(
        1,
        "FM1",
        "short grass",
        [0.034, 0.000, 0.000, 0.000, 0.000],
        3500.0,
        [1500.0, 1500.0],
        1.0,
        12.0,
    ),
    model(
        2,
        "FM2",
        "timber (grass and understory)",
        [0.092, 0.046, 0.023, 0.023, 0.000],
        3000.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        3,
        "FM3",
        "tall grass",
        [0.138, 0.000, 0.000, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        4,
        "FM4",
        "chaparral",
        [0.230, 0.184, 0.092, 0.000, 0.230],
        2000.0,
        [1500.0, 1500.0],
        6.0,
        20.0,
    ),
    model(
        5,
        "FM5",
        "brush",
        [0.046, 0.023, 0.000, 0.000, 0.092],
        2000.0,
        [1500.0, 1500.0],
        2.0,
        20.0,
    ),
    model(
        6,
        "FM6",
        "dormant brush",
        [0.069, 0.115, 0.092, 0.000, 0.000],
        1750.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        7,
        "FM7",
        "southern rough",
        [0.052, 0.086, 0.069, 0.000, 0.017],
        1750.0,
        [1500.0, 1500.0],
        2.5,
        40.0,
    ),
    model(
        8,
        "FM8",
        "closed timber litter",
        [0.069, 0.046, 0.115, 0.000, 0.000],
        2000.0,
        [1500.0, 1500.0],
        0.2,
        30.0,
    ),
    model(
        9,
        "FM9",
        "hardwood litter",
        [0.134, 0.019, 0.007, 0.000, 0.000],
        2500.0,
        [1500.0, 1500.0],
        0.2,
        25.0,
    ),
    model(
        10,
        "FM10",
        "timber (litter and understory)",
        [0.138, 0.092, 0.230, 0.000, 0.092],
        2000.0,
        [1500.0, 1500.0],
        1.0,
        25.0,
    ),
    model(
        11,
        "FM11",
        "light logging slash",
        [0.069, 0.207, 0.253, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        12,
        "FM12",
        "medium logging slash",
        [0.184, 0.644, 0.759, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        2.3,
        20.0,
    ),
    model(
        13,
        "FM13",
        "heavy logging slash",
        [0.322, 1.058, 1.288, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        3.0,
        25.0,
    ),
];

/// The standard model with this number (1–13).
pub fn standard(number: u8) -> Option<&'static FuelModel> {
    STANDARD_13.get(usize::from(number).checked_sub(1)?)
}

/// The model with this number: 1–13 or one of Scott & Burgan's 101–204.
pub fn by_number(number: u8) -> Option<&'static FuelModel> {
    standard(number).or_else(|| {
        super::sb40::SCOTT_BURGAN_40
            .iter()
            .find(|m| m.number == number)
    })
}

/// Every model, the 13 then the 40.
pub fn all() -> impl Iterator<Item = &'static FuelModel> {
    STANDARD_13
        .iter()
        .chain(super::sb40::SCOTT_BURGAN_40.iter())
}

/// A model named by its number (`7`, `102`) or its code in any case (`fm7`, `GR2`, `tl8`).
pub fn parse(text: &str) -> Result<&'static FuelModel, String> {
    let t = text.trim();
    let found = match t.parse::<u16>() {
        Ok(n) => u8::try_from(n).ok().and_then(by_number),
        Err(_) => all().find(|m| m.code.eq_ignore_ascii_case(t)),
    };
    found.ok_or_else(|| {
        format!(
            "unknown fuel model {text:?}: give 1–13 or FM1–FM13 (Anderson), or a Scott & Burgan number or code (101–109 GR1–GR9, 121–124 GS1–GS4, 141–149 SH1–SH9, 161–165 TU1–TU5, 181–189 TL1–TL9, 201–204 SB1–SB4)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn models_are_found_by_number_and_by_code_in_any_case() {
        assert_eq!(all().count(), 53);
        for m in all() {
            assert_eq!(by_number(m.number), Some(m));
            assert_eq!(parse(&m.code.to_lowercase()), Ok(m));
            assert_eq!(parse(&m.number.to_string()), Ok(m));
        }
        assert_eq!(parse("gr2").map(|m| m.number), Ok(102));
        assert_eq!(parse(" SB4 ").map(|m| m.number), Ok(204));
        for bad in ["0", "14", "99", "110", "205", "300", "GR0", "XX1", "", "-1"] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
    }
}
