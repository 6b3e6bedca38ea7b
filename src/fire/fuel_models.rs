//! The 13 standard fire behaviour fuel models (Anderson 1982, after Albini 1976).
//!
//! The values are BehavePlus's (firelab/behave `fuelModels.cpp`, the reference we validate
//! against): loads in lb/ft² to three decimals, Albini's (1976) units, rather than Anderson's
//! (1982) tons per acre converted exactly, and fuel model 7's live woody surface-area-to-volume
//! ratio 1500 ft⁻¹ rather than Anderson's 1550. With the exact conversion and 1550, model 7 ran
//! 0.57 % slow with no wind and no slope and model 10 0.19 % fast (the rounding of the loads is
//! most of the rest). The 10-h and 100-h classes have surface-area-to-volume ratios of 109 and
//! 30 ft⁻¹ in every model, and every class has a heat content of 8000 BTU/lb.

/// One standard fuel model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelModel {
    pub number: u8,
    pub name: &'static str,
    /// 1-h, 10-h, 100-h dead, live herbaceous and live woody loads, lb/ft².
    pub loads_lb_per_ft2: [f64; 5],
    /// Surface-area-to-volume ratio of the same five classes, ft⁻¹.
    pub sav_per_ft: [f64; 5],
    pub depth_ft: f64,
    /// Dead fuel moisture of extinction, percent.
    pub dead_extinction_moisture_pct: f64,
    pub heat_content_btu_per_lb: f64,
}

impl FuelModel {
    /// The load of one of the five classes, lb/ft².
    pub fn load_lb_per_ft2(&self, class: usize) -> f64 {
        self.loads_lb_per_ft2[class]
    }
}

const fn model(
    number: u8,
    name: &'static str,
    loads_lb_per_ft2: [f64; 5],
    sav_1h: f64,
    sav_live: [f64; 2],
    depth_ft: f64,
    dead_extinction_moisture_pct: f64,
) -> FuelModel {
    FuelModel {
        number,
        name,
        loads_lb_per_ft2,
        sav_per_ft: [sav_1h, 109.0, 30.0, sav_live[0], sav_live[1]],
        depth_ft,
        dead_extinction_moisture_pct,
        heat_content_btu_per_lb: 8000.0,
    }
}

/// Fuel models 1–13, index = number − 1.
pub const STANDARD_13: [FuelModel; 13] = [
    model(
        1,
        "short grass",
        [0.034, 0.000, 0.000, 0.000, 0.000],
        3500.0,
        [1500.0, 1500.0],
        1.0,
        12.0,
    ),
    model(
        2,
        "timber (grass and understory)",
        [0.092, 0.046, 0.023, 0.023, 0.000],
        3000.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        3,
        "tall grass",
        [0.138, 0.000, 0.000, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        4,
        "chaparral",
        [0.230, 0.184, 0.092, 0.000, 0.230],
        2000.0,
        [1500.0, 1500.0],
        6.0,
        20.0,
    ),
    model(
        5,
        "brush",
        [0.046, 0.023, 0.000, 0.000, 0.092],
        2000.0,
        [1500.0, 1500.0],
        2.0,
        20.0,
    ),
    model(
        6,
        "dormant brush",
        [0.069, 0.115, 0.092, 0.000, 0.000],
        1750.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        7,
        "southern rough",
        [0.052, 0.086, 0.069, 0.000, 0.017],
        1750.0,
        [1500.0, 1500.0],
        2.5,
        40.0,
    ),
    model(
        8,
        "closed timber litter",
        [0.069, 0.046, 0.115, 0.000, 0.000],
        2000.0,
        [1500.0, 1500.0],
        0.2,
        30.0,
    ),
    model(
        9,
        "hardwood litter",
        [0.134, 0.019, 0.007, 0.000, 0.000],
        2500.0,
        [1500.0, 1500.0],
        0.2,
        25.0,
    ),
    model(
        10,
        "timber (litter and understory)",
        [0.138, 0.092, 0.230, 0.000, 0.092],
        2000.0,
        [1500.0, 1500.0],
        1.0,
        25.0,
    ),
    model(
        11,
        "light logging slash",
        [0.069, 0.207, 0.253, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        12,
        "medium logging slash",
        [0.184, 0.644, 0.759, 0.000, 0.000],
        1500.0,
        [1500.0, 1500.0],
        2.3,
        20.0,
    ),
    model(
        13,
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
