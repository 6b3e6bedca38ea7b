//! The 13 standard fire behaviour fuel models (Anderson 1982, after Albini 1976).
//!
//! Loads are in tons per acre as published; [`FuelModel::load_lb_per_ft2`] converts. The 10-h and
//! 100-h classes have surface-area-to-volume ratios of 109 and 30 ft⁻¹ in every model, and every
//! class has a heat content of 8000 BTU/lb.

/// One standard fuel model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelModel {
    pub number: u8,
    pub name: &'static str,
    /// 1-h, 10-h, 100-h dead, live herbaceous and live woody loads, tons/acre.
    pub load_tons_per_acre: [f64; 5],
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
        self.load_tons_per_acre[class] * crate::units::LB_PER_FT2_PER_TON_PER_ACRE
    }
}

const fn model(
    number: u8,
    name: &'static str,
    load_tons_per_acre: [f64; 5],
    sav_1h: f64,
    sav_live: [f64; 2],
    depth_ft: f64,
    dead_extinction_moisture_pct: f64,
) -> FuelModel {
    FuelModel {
        number,
        name,
        load_tons_per_acre,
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
        [0.74, 0.0, 0.0, 0.0, 0.0],
        3500.0,
        [1500.0, 1500.0],
        1.0,
        12.0,
    ),
    model(
        2,
        "timber (grass and understory)",
        [2.0, 1.0, 0.5, 0.5, 0.0],
        3000.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        3,
        "tall grass",
        [3.01, 0.0, 0.0, 0.0, 0.0],
        1500.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        4,
        "chaparral",
        [5.01, 4.01, 2.0, 0.0, 5.01],
        2000.0,
        [1500.0, 1500.0],
        6.0,
        20.0,
    ),
    model(
        5,
        "brush",
        [1.0, 0.5, 0.0, 0.0, 2.0],
        2000.0,
        [1500.0, 1500.0],
        2.0,
        20.0,
    ),
    model(
        6,
        "dormant brush",
        [1.5, 2.5, 2.0, 0.0, 0.0],
        1750.0,
        [1500.0, 1500.0],
        2.5,
        25.0,
    ),
    model(
        7,
        "southern rough",
        [1.13, 1.87, 1.5, 0.0, 0.37],
        1750.0,
        [1500.0, 1550.0],
        2.5,
        40.0,
    ),
    model(
        8,
        "closed timber litter",
        [1.5, 1.0, 2.5, 0.0, 0.0],
        2000.0,
        [1500.0, 1500.0],
        0.2,
        30.0,
    ),
    model(
        9,
        "hardwood litter",
        [2.92, 0.41, 0.15, 0.0, 0.0],
        2500.0,
        [1500.0, 1500.0],
        0.2,
        25.0,
    ),
    model(
        10,
        "timber (litter and understory)",
        [3.01, 2.0, 5.01, 0.0, 2.0],
        2000.0,
        [1500.0, 1500.0],
        1.0,
        25.0,
    ),
    model(
        11,
        "light logging slash",
        [1.5, 4.51, 5.51, 0.0, 0.0],
        1500.0,
        [1500.0, 1500.0],
        1.0,
        15.0,
    ),
    model(
        12,
        "medium logging slash",
        [4.01, 14.03, 16.53, 0.0, 0.0],
        1500.0,
        [1500.0, 1500.0],
        2.3,
        20.0,
    ),
    model(
        13,
        "heavy logging slash",
        [7.01, 23.04, 28.05, 0.0, 0.0],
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
