//! The wind adjustment factor: the midflame wind as a share of the 20-ft wind, from the fuel bed
//! depth in the open and from the canopy under trees (Albini & Baughman 1979, as Andrews 2012,
//! RMRS-GTR-266, gives it and behave's `UseCrownRatio` method computes it). US units inside, as
//! the rest of [`super::rothermel`].

/// A canopy over the surface fuel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Canopy {
    /// Canopy cover, fraction (0.5 = 50 %).
    pub cover_fraction: f64,
    /// Canopy (stand) height, ft.
    pub height_ft: f64,
    /// Crown ratio: crown length over tree height, fraction.
    pub crown_ratio: f64,
}

impl Canopy {
    /// The crown ratio of trees `height_ft` tall with crowns from `base_height_ft` up:
    /// `(H − base) / H`.
    pub fn crown_ratio_from_base(height_ft: f64, base_height_ft: f64) -> f64 {
        (height_ft - base_height_ft) / height_ft
    }
}

/// Unsheltered WAF `1.83 / ln((20 + 0.36 δ) / (0.13 δ))`, δ the fuel bed depth in ft,
/// dimensionless (Albini & Baughman 1979; Andrews 2012 eq. 6).
pub fn unsheltered_waf(fuel_bed_depth_ft: f64) -> f64 {
    let d = fuel_bed_depth_ft;
    1.83 / ((20.0 + 0.36 * d) / (0.13 * d)).ln()
}

/// Crown fill portion `f = crown ratio × cover / 3`, the share of the canopy layer's volume
/// filled by crowns (cones), fraction (Andrews 2012 eq. 9).
pub fn crown_fill_portion(cover_fraction: f64, crown_ratio: f64) -> f64 {
    crown_ratio * cover_fraction / 3.0
}

/// Sheltered WAF `0.555 / (√(f H) ln((20 + 0.36 H) / (0.13 H)))`, H the canopy height in ft,
/// dimensionless (Albini & Baughman 1979; Andrews 2012 eq. 8).
pub fn sheltered_waf(canopy_height_ft: f64, crown_fill: f64) -> f64 {
    let h = canopy_height_ft;
    0.555 / ((crown_fill * h).sqrt() * ((20.0 + 0.36 * h) / (0.13 * h)).ln())
}

/// The WAF for a fuel bed `fuel_bed_depth_ft` deep under `canopy`: sheltered where there is a
/// canopy with cover, a crown fill of at least 5 % and a height of at least 6 ft, unsheltered
/// otherwise (Andrews 2012's conditions, as behave applies them).
pub fn wind_adjustment_factor(fuel_bed_depth_ft: f64, canopy: Option<Canopy>) -> f64 {
    match canopy {
        Some(c) if c.cover_fraction > 0.0 => {
            let f = crown_fill_portion(c.cover_fraction, c.crown_ratio);
            if f >= 0.05 && c.height_ft >= 6.0 {
                sheltered_waf(c.height_ft, f)
            } else {
                unsheltered_waf(fuel_bed_depth_ft)
            }
        }
        _ => unsheltered_waf(fuel_bed_depth_ft),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_or_low_canopies_shelter_nothing() {
        let open = wind_adjustment_factor(1.0, None);
        assert!((open - 0.362104).abs() < 1e-6, "{open}");
        let thin = Canopy {
            cover_fraction: 0.1,
            height_ft: 30.0,
            crown_ratio: 0.5,
        };
        // f = 0.0167 < 0.05: as in the open.
        assert_eq!(wind_adjustment_factor(1.0, Some(thin)), open);
        let low = Canopy {
            cover_fraction: 0.8,
            height_ft: 5.0,
            crown_ratio: 0.5,
        };
        assert_eq!(wind_adjustment_factor(1.0, Some(low)), open);
        assert_eq!(Canopy::crown_ratio_from_base(40.0, 10.0), 0.75);
    }
}
