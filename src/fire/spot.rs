//! Maximum spotting distance: Albini's firebrand models for torching trees (1979), burning
//! piles (1981) and wind-driven surface fires (1983), over flat and ridge-to-valley terrain
//! (Albini 1983), as behave's Spot module codes them. US units (ft, mi, mph), as the models.

/// The tree species Albini's torching-tree model knows, with the flame height `a DBH^b` and
/// flame duration `c DBH^d` coefficients of one tree (Albini 1979, Table 1; behave's order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Species {
    EngelmannSpruce,
    DouglasFir,
    SubalpineFir,
    WesternHemlock,
    PonderosaPine,
    LodgepolePine,
    WesternWhitePine,
    GrandFir,
    BalsamFir,
    SlashPine,
    LongleafPine,
    PondPine,
    ShortleafPine,
    LoblollyPine,
}

impl Species {
    pub const ALL: [Species; 14] = [
        Species::EngelmannSpruce,
        Species::DouglasFir,
        Species::SubalpineFir,
        Species::WesternHemlock,
        Species::PonderosaPine,
        Species::LodgepolePine,
        Species::WesternWhitePine,
        Species::GrandFir,
        Species::BalsamFir,
        Species::SlashPine,
        Species::LongleafPine,
        Species::PondPine,
        Species::ShortleafPine,
        Species::LoblollyPine,
    ];

    /// The kebab-case name (`engelmann-spruce`).
    pub fn name(self) -> &'static str {
        match self {
            Species::EngelmannSpruce => "engelmann-spruce",
            Species::DouglasFir => "douglas-fir",
            Species::SubalpineFir => "subalpine-fir",
            Species::WesternHemlock => "western-hemlock",
            Species::PonderosaPine => "ponderosa-pine",
            Species::LodgepolePine => "lodgepole-pine",
            Species::WesternWhitePine => "western-white-pine",
            Species::GrandFir => "grand-fir",
            Species::BalsamFir => "balsam-fir",
            Species::SlashPine => "slash-pine",
            Species::LongleafPine => "longleaf-pine",
            Species::PondPine => "pond-pine",
            Species::ShortleafPine => "shortleaf-pine",
            Species::LoblollyPine => "loblolly-pine",
        }
    }

    /// A species by its kebab-case name (underscores and case accepted).
    pub fn parse(text: &str) -> Option<Species> {
        let t = text.trim().to_ascii_lowercase().replace('_', "-");
        Species::ALL.into_iter().find(|s| s.name() == t)
    }

    /// Steady flame height of one tree `a DBH^b`: (a, b), DBH in inches, ft.
    fn flame_height_coefficients(self) -> (f64, f64) {
        use Species::*;
        match self {
            EngelmannSpruce | DouglasFir | SubalpineFir | WesternHemlock => (15.7, 0.451),
            PonderosaPine | LodgepolePine | WesternWhitePine => (12.9, 0.453),
            GrandFir | BalsamFir => (16.5, 0.515),
            SlashPine | LongleafPine | PondPine | ShortleafPine | LoblollyPine => (2.71, 1.0),
        }
    }

    /// Steady flame duration of one tree `c DBH^d`: (c, d), DBH in inches, dimensionless
    /// (Albini's scaled time).
    fn flame_duration_coefficients(self) -> (f64, f64) {
        use Species::*;
        match self {
            EngelmannSpruce | PonderosaPine | LodgepolePine => (12.6, -0.256),
            DouglasFir | SubalpineFir | WesternWhitePine | GrandFir | BalsamFir => (10.7, -0.278),
            WesternHemlock => (6.30, -0.249),
            SlashPine | LongleafPine => (11.9, -0.389),
            PondPine | ShortleafPine => (7.91, -0.344),
            LoblollyPine => (13.5, -0.544),
        }
    }
}

/// Where the spot fire lands in ridge-to-valley terrain; the value is Albini's (1983) location
/// index L (behave's order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    MidslopeWindward = 0,
    ValleyBottom = 1,
    MidslopeLeeward = 2,
    RidgeTop = 3,
}

impl Location {
    pub fn parse(text: &str) -> Option<Location> {
        match text.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "midslope-windward" => Some(Location::MidslopeWindward),
            "valley-bottom" => Some(Location::ValleyBottom),
            "midslope-leeward" => Some(Location::MidslopeLeeward),
            "ridge-top" => Some(Location::RidgeTop),
            _ => None,
        }
    }
}

/// Terrain between the source and where the firebrand lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terrain {
    pub location: Location,
    /// Horizontal distance from ridge to valley, mi.
    pub ridge_to_valley_mi: f64,
    /// Elevation difference from ridge to valley, ft.
    pub ridge_to_valley_ft: f64,
}

/// What sends the firebrands up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Source {
    TorchingTrees {
        species: Species,
        dbh_in: f64,
        tree_height_ft: f64,
        trees: f64,
    },
    BurningPile {
        flame_height_ft: f64,
    },
    SurfaceFire {
        flame_length_ft: f64,
    },
}

/// The result, with the intermediate quantities behave reports.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Spotting {
    pub firebrand_height_ft: f64,
    pub cover_height_used_ft: f64,
    pub flat_distance_mi: f64,
    pub mountain_distance_mi: f64,
    /// Torching trees only: steady flame height (ft), tree height over it, and flame duration.
    pub torch_flame_height_ft: f64,
    pub torch_flame_ratio: f64,
    pub torch_flame_duration: f64,
}

/// The cover height the flat-terrain model uses: the downwind cover, at least
/// `2.2 z^0.337 − 4` ft for firebrands lofted to z ft (Albini 1979).
pub fn cover_height_used_ft(firebrand_height_ft: f64, cover_height_ft: f64) -> f64 {
    let critical = if firebrand_height_ft > 0.0 {
        2.2 * firebrand_height_ft.powf(0.337) - 4.0
    } else {
        0.0
    };
    cover_height_ft.max(critical)
}

/// Flat-terrain maximum spotting distance `0.000718 U √H (0.362 + √(z/H)/2 ln(z/H))`, U the
/// 20-ft wind in mph, H the cover height used and z the firebrand height in ft, mi (Albini 1979).
pub fn flat_distance_mi(firebrand_height_ft: f64, cover_height_ft: f64, wind20_mph: f64) -> f64 {
    if cover_height_ft <= 0.0 {
        return 0.0;
    }
    let r = firebrand_height_ft / cover_height_ft;
    0.000718 * wind20_mph * cover_height_ft.sqrt() * (0.362 + r.sqrt() / 2.0 * r.ln())
}

/// The distance over ridge-to-valley terrain, by fixed-point iteration of Albini's (1983)
/// `x = a − b (cos(π x − L π/2) − cos(L π/2))`, a the flat distance over the ridge-to-valley
/// distance, b the elevation difference / (10 π) / 1000, mi.
pub fn mountain_distance_mi(flat_mi: f64, terrain: &Terrain) -> f64 {
    let (d, e) = (terrain.ridge_to_valley_mi, terrain.ridge_to_valley_ft);
    if !(d > 0.0 && e > 0.0) {
        return flat_mi;
    }
    let l = f64::from(terrain.location as u8) * std::f64::consts::FRAC_PI_2;
    let (a, b) = (flat_mi / d, e / (10.0 * std::f64::consts::PI) / 1000.0);
    let mut x = a;
    for _ in 0..6 {
        x = a - b * ((std::f64::consts::PI * x - l).cos() - l.cos());
    }
    x * d
}

/// Firebrand height from torching trees `z = f0 T^f1 h + H/2`, with the steady flame height h,
/// duration T and the factors by flame ratio (Albini 1979), and the flame quantities.
fn torching_firebrand(
    species: Species,
    dbh_in: f64,
    tree_height_ft: f64,
    trees: f64,
) -> (f64, f64, f64, f64) {
    let (a, b) = species.flame_height_coefficients();
    let (c, d) = species.flame_duration_coefficients();
    let flame_h = a * dbh_in.powf(b) * trees.powf(0.4);
    let ratio = tree_height_ft / flame_h;
    let duration = c * dbh_in.powf(d) * trees.powf(-0.2);
    let (f0, f1) = if ratio >= 1.0 {
        (4.24, 0.332)
    } else if ratio >= 0.5 {
        (3.64, 0.391)
    } else if duration < 3.5 {
        (2.78, 0.418)
    } else {
        (4.70, 0.0)
    };
    let z = f0 * duration.powf(f1) * flame_h + tree_height_ft / 2.0;
    (z, flame_h, ratio, duration)
}

/// The wind's factor `f = 322 (0.474 U)^−1.01` relating a surface fire's intensity to its
/// firebrands' height, U the 20-ft wind in mph (Albini 1983).
pub fn surface_fire_wind_factor(wind20_mph: f64) -> f64 {
    322.0 * (0.474 * wind20_mph).powf(-1.01)
}

/// Maximum spotting distance from `source` with a 20-ft wind, over cover `cover_height_ft` tall
/// downwind (halved when the canopy there is open).
pub fn spotting(
    source: &Source,
    wind20_mph: f64,
    cover_height_ft: f64,
    open_canopy: bool,
    terrain: &Terrain,
) -> Spotting {
    let factor = match source {
        Source::SurfaceFire { .. } => surface_fire_wind_factor(wind20_mph),
        _ => f64::NAN,
    };
    spotting_with(
        source,
        wind20_mph,
        cover_height_ft,
        open_canopy,
        terrain,
        factor,
    )
}

/// [`spotting`] with a surface fire's [`surface_fire_wind_factor`] known (read for a surface
/// fire alone): found once for the many cells of one wind.
pub fn spotting_with(
    source: &Source,
    wind20_mph: f64,
    cover_height_ft: f64,
    open_canopy: bool,
    terrain: &Terrain,
    surface_wind_factor: f64,
) -> Spotting {
    let cover = if open_canopy {
        cover_height_ft * 0.5
    } else {
        cover_height_ft
    };
    let mut out = Spotting::default();
    if wind20_mph <= 0.0 {
        return out;
    }
    let mut drift_mi = 0.0;
    out.firebrand_height_ft = match *source {
        Source::TorchingTrees {
            species,
            dbh_in,
            tree_height_ft,
            trees,
        } => {
            if !(dbh_in > 0.0 && trees >= 1.0) {
                return out;
            }
            let (z, h, r, t) = torching_firebrand(species, dbh_in, tree_height_ft, trees);
            (
                out.torch_flame_height_ft,
                out.torch_flame_ratio,
                out.torch_flame_duration,
            ) = (h, r, t);
            z
        }
        // z = 12.2 h (Albini 1981).
        Source::BurningPile { flame_height_ft } => 12.2 * flame_height_ft.max(0.0),
        Source::SurfaceFire { flame_length_ft } => {
            if flame_length_ft <= 0.0 {
                return out;
            }
            // Byram's intensity back from the flame length; f relates it to the wind (Albini 1983).
            let f = surface_wind_factor;
            let intensity = (flame_length_ft / 0.45).powf(1.0 / 0.46);
            let z = 1.055 * (f * intensity).sqrt();
            drift_mi = 0.000278 * wind20_mph * z.powf(0.643);
            z
        }
    };
    if out.firebrand_height_ft <= 0.0 {
        return out;
    }
    out.cover_height_used_ft = cover_height_used_ft(out.firebrand_height_ft, cover);
    out.flat_distance_mi = flat_distance_mi(
        out.firebrand_height_ft,
        out.cover_height_used_ft,
        wind20_mph,
    ) + drift_mi;
    out.mountain_distance_mi = mountain_distance_mi(out.flat_distance_mi, terrain);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_flat_terrain_changes_nothing() {
        for s in Species::ALL {
            assert_eq!(Species::parse(s.name()), Some(s));
        }
        assert_eq!(
            Species::parse("Engelmann_Spruce"),
            Some(Species::EngelmannSpruce)
        );
        assert_eq!(Species::parse("oak"), None);
        let flat = Terrain {
            location: Location::RidgeTop,
            ridge_to_valley_mi: 0.0,
            ridge_to_valley_ft: 0.0,
        };
        assert_eq!(mountain_distance_mi(0.3, &flat), 0.3);
        let none = spotting(
            &Source::BurningPile {
                flame_height_ft: 5.0,
            },
            0.0,
            30.0,
            false,
            &flat,
        );
        assert_eq!(none.flat_distance_mi, 0.0, "no wind carries no firebrand");
    }
}
