//! What a fire behaviour fuel model is: the particle loads and sizes, depth, moisture of
//! extinction and heat content that Rothermel's equations take ([`super::fuel_models`] has the
//! 13 and the lookup, [`super::sb40`] the 40).

/// One fuel model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelModel {
    /// 1–13 (Anderson), 101–204 (Scott & Burgan: GR 101–109, GS 121–124, SH 141–149,
    /// TU 161–165, TL 181–189, SB 201–204).
    pub number: u8,
    /// FM1…FM13, GR1…SB4.
    pub code: &'static str,
    pub name: &'static str,
    /// 1-h, 10-h, 100-h dead, live herbaceous and live woody loads, lb/ft².
    pub loads_lb_per_ft2: [f64; 5],
    /// Surface-area-to-volume ratio of the same five classes, ft⁻¹.
    pub sav_per_ft: [f64; 5],
    pub depth_ft: f64,
    /// Dead fuel moisture of extinction, percent.
    pub dead_extinction_moisture_pct: f64,
    /// Heat content of every class, dead and live alike in all 53 models, BTU/lb.
    pub heat_content_btu_per_lb: f64,
    /// Whether the live herbaceous load cures into a dead class with its moisture (Scott &
    /// Burgan's dynamic models).
    pub dynamic: bool,
}

impl FuelModel {
    /// The load of one of the five classes, lb/ft².
    pub fn load_lb_per_ft2(&self, class: usize) -> f64 {
        self.loads_lb_per_ft2[class]
    }
}
