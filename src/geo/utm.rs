//! Universal Transverse Mercator on WGS84, by the Krüger series to third order in the third
//! flattening n (the form given by Karney 2011 and in the UTM literature). Within a zone the
//! series is good to well under a millimetre, far below a 10 m cell.

/// WGS84 semi-major axis, m.
const A_M: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;
/// UTM scale on the central meridian.
const K0: f64 = 0.9996;
const FALSE_EASTING_M: f64 = 500_000.0;
const FALSE_NORTHING_SOUTH_M: f64 = 10_000_000.0;

/// A UTM zone: 1–60 and the hemisphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Zone {
    pub number: u8,
    pub north: bool,
}

impl Zone {
    /// The zone a point lies in (the regular 6° zones; the Norway and Svalbard exceptions are
    /// not applied, which only changes which zone is used, not the accuracy).
    pub fn containing(lon_deg: f64, lat_deg: f64) -> Zone {
        let number = (((lon_deg + 180.0) / 6.0).floor() as i64).rem_euclid(60) + 1;
        Zone {
            number: number as u8,
            north: lat_deg >= 0.0,
        }
    }

    /// From an EPSG code of the WGS84 UTM family (326zz north, 327zz south).
    pub fn from_epsg(code: u32) -> Option<Zone> {
        match code {
            32601..=32660 => Some(Zone {
                number: (code - 32600) as u8,
                north: true,
            }),
            32701..=32760 => Some(Zone {
                number: (code - 32700) as u8,
                north: false,
            }),
            _ => None,
        }
    }

    /// The zone's coordinate system as OGC WKT 1 (WGS 84 / UTM zone zzN or zzS, with its EPSG
    /// code), as GDAL writes it: what a `.aux.xml` holds in its `<SRS>`.
    pub fn wkt(self) -> String {
        let central_meridian = i32::from(self.number) * 6 - 183;
        let false_northing = if self.north { 0 } else { 10_000_000 };
        format!(
            concat!(
                r#"PROJCS["WGS 84 / UTM zone {n}{h}",GEOGCS["WGS 84",DATUM["WGS_1984","#,
                r#"SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],"#,
                r#"AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],"#,
                r#"UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],"#,
                r#"AUTHORITY["EPSG","4326"]],PROJECTION["Transverse_Mercator"],"#,
                r#"PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",{cm}],"#,
                r#"PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],"#,
                r#"PARAMETER["false_northing",{fnorth}],UNIT["metre",1,AUTHORITY["EPSG","9001"]],"#,
                r#"AXIS["Easting",EAST],AXIS["Northing",NORTH],AUTHORITY["EPSG","{epsg}"]]"#
            ),
            n = self.number,
            h = if self.north { "N" } else { "S" },
            cm = central_meridian,
            fnorth = false_northing,
            epsg = self.epsg(),
        )
    }

    pub fn epsg(self) -> u32 {
        let base = if self.north { 32600 } else { 32700 };
        base + u32::from(self.number)
    }

    /// How much the projection stretches distances at the point farthest from the central
    /// meridian in a lon/lat box, as a fraction (0.01 = 1 %): k/k0 − 1 ≈ (Δλ·cos φ)²/2
    /// (Snyder 1987, eq. 8-14, first term), at the box's latitude nearest the equator.
    pub fn worst_scale_error(self, west: f64, south: f64, east: f64, north: f64) -> f64 {
        let centre = self.central_meridian_rad();
        let dlon = (west.to_radians() - centre)
            .abs()
            .max((east.to_radians() - centre).abs());
        let nearest_equator = if south <= 0.0 && north >= 0.0 {
            0.0
        } else {
            south.abs().min(north.abs())
        };
        let x = dlon * nearest_equator.to_radians().cos();
        x * x / 2.0
    }

    fn central_meridian_rad(self) -> f64 {
        (f64::from(self.number) * 6.0 - 183.0).to_radians()
    }

    fn false_northing_m(self) -> f64 {
        if self.north {
            0.0
        } else {
            FALSE_NORTHING_SOUTH_M
        }
    }
}

struct Series {
    a: f64,
    alpha: [f64; 3],
    beta: [f64; 3],
    delta: [f64; 3],
    two_root_n: f64,
}

fn series() -> Series {
    let n = F / (2.0 - F);
    let (n2, n3) = (n * n, n * n * n);
    Series {
        a: A_M / (1.0 + n) * (1.0 + n2 / 4.0 + n2 * n2 / 64.0),
        alpha: [
            n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0,
            13.0 * n2 / 48.0 - 3.0 * n3 / 5.0,
            61.0 * n3 / 240.0,
        ],
        beta: [
            n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0,
            n2 / 48.0 + n3 / 15.0,
            17.0 * n3 / 480.0,
        ],
        delta: [
            2.0 * n - 2.0 * n2 / 3.0 - 2.0 * n3,
            7.0 * n2 / 3.0 - 8.0 * n3 / 5.0,
            56.0 * n3 / 15.0,
        ],
        two_root_n: 2.0 * n.sqrt() / (1.0 + n),
    }
}

/// Longitude and latitude (degrees) to easting and northing (m) in `zone`.
pub fn forward(zone: Zone, lon_deg: f64, lat_deg: f64) -> (f64, f64) {
    let s = series();
    let phi = lat_deg.to_radians();
    let lambda = lon_deg.to_radians() - zone.central_meridian_rad();
    let t = (phi.sin().atanh() - s.two_root_n * (s.two_root_n * phi.sin()).atanh()).sinh();
    let xi0 = t.atan2(lambda.cos());
    let eta0 = (lambda.sin() / (1.0 + t * t).sqrt()).atanh();
    let (mut xi, mut eta) = (xi0, eta0);
    for (j, a) in s.alpha.iter().enumerate() {
        let k = 2.0 * (j as f64 + 1.0);
        xi += a * (k * xi0).sin() * (k * eta0).cosh();
        eta += a * (k * xi0).cos() * (k * eta0).sinh();
    }
    (
        FALSE_EASTING_M + K0 * s.a * eta,
        zone.false_northing_m() + K0 * s.a * xi,
    )
}

/// Easting and northing (m) in `zone` to longitude and latitude (degrees).
pub fn inverse(zone: Zone, easting_m: f64, northing_m: f64) -> (f64, f64) {
    let s = series();
    let xi = (northing_m - zone.false_northing_m()) / (K0 * s.a);
    let eta = (easting_m - FALSE_EASTING_M) / (K0 * s.a);
    let (mut xi0, mut eta0) = (xi, eta);
    for (j, b) in s.beta.iter().enumerate() {
        let k = 2.0 * (j as f64 + 1.0);
        xi0 -= b * (k * xi).sin() * (k * eta).cosh();
        eta0 -= b * (k * xi).cos() * (k * eta).sinh();
    }
    let chi = (xi0.sin() / eta0.cosh()).asin();
    let mut phi = chi;
    for (j, d) in s.delta.iter().enumerate() {
        phi += d * (2.0 * (j as f64 + 1.0) * chi).sin();
    }
    let lambda = eta0.sinh().atan2(xi0.cos());
    (
        (zone.central_meridian_rad() + lambda).to_degrees(),
        phi.to_degrees(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Our Krüger series against proj4rs (a port of PROJ) on points across the zone and both
    /// hemispheres, out to 6° from the central meridian (a zone is 6° wide) and 84°N / 80°S:
    /// within 1 mm both ways.
    #[test]
    fn the_series_agrees_with_proj4rs_to_a_millimetre() {
        use proj4rs::Proj;
        use proj4rs::adaptors::transform_vertex_2d;
        let geographic = Proj::from_proj_string("+proj=latlong +ellps=WGS84").expect("latlong");
        let mut checked = 0;
        for number in [1u8, 17, 31, 60] {
            for north in [true, false] {
                let zone = Zone { number, north };
                let proj = format!(
                    "+proj=utm +zone={number} +ellps=WGS84{}",
                    if north { "" } else { " +south" }
                );
                let utm = Proj::from_proj_string(&proj).expect("utm");
                let central = f64::from(number) * 6.0 - 183.0;
                for dlon in [-6.0, -3.0, -0.5, 0.0, 1.7, 4.0, 6.0] {
                    for lat in [0.0f64, 5.0, 23.5, 42.5, 60.0, 80.0, 84.0] {
                        let lat = if north { lat } else { -lat.min(80.0) };
                        let lon = central + dlon;
                        let (e, n) = forward(zone, lon, lat);
                        let (pe, pn) = transform_vertex_2d(
                            &geographic,
                            &utm,
                            (lon.to_radians(), lat.to_radians()),
                        )
                        .expect("proj4rs forward");
                        // proj4rs gives the southern false northing on +south.
                        assert!(
                            (e - pe).abs() < 1e-3 && (n - pn).abs() < 1e-3,
                            "zone {number}{}, lon {lon}, lat {lat}: ours {e:.4}, {n:.4}; proj4rs {pe:.4}, {pn:.4}",
                            if north { "N" } else { "S" }
                        );
                        let (lo, la) = inverse(zone, e, n);
                        let (plo, pla) = transform_vertex_2d(&utm, &geographic, (pe, pn))
                            .expect("proj4rs inverse");
                        // 1 mm of ground is about 9e-9 degrees of latitude.
                        // Longitudes compared round the antimeridian (zone 1 reaches −183°).
                        let dlon = (lo - plo.to_degrees() + 540.0).rem_euclid(360.0) - 180.0;
                        assert!(
                            dlon.abs() * lat.to_radians().cos() < 1e-8
                                && (la - pla.to_degrees()).abs() < 1e-8,
                            "inverse at lon {lon}, lat {lat}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 4 * 2 * 7 * 7);
    }

    #[test]
    fn scale_error_grows_away_from_the_central_meridian_and_the_equator() {
        let z = Zone::containing(3.0, 45.0);
        assert!(z.worst_scale_error(2.5, 44.0, 3.5, 45.0) < 1e-4);
        // 10° off at 45°: (0.1745·0.707)²/2 = 0.76 %, ignoring the far (polar) edge.
        let e = z.worst_scale_error(-7.0, 45.0, 3.0, 60.0);
        assert!((e - 0.00762).abs() < 1e-4, "{e}");
        // A box across the equator is measured at the equator.
        let e = z.worst_scale_error(-7.0, -5.0, 3.0, 60.0);
        assert!((e - 0.01523).abs() < 1e-4, "{e}");
    }

    #[test]
    fn the_wkt_names_the_zone_its_meridian_and_hemisphere() {
        let south = Zone {
            number: 33,
            north: false,
        };
        let w = south.wkt();
        assert!(w.starts_with("PROJCS[\"WGS 84 / UTM zone 33S\""), "{w}");
        assert!(w.contains("PARAMETER[\"central_meridian\",15]"), "{w}");
        assert!(w.contains("PARAMETER[\"false_northing\",10000000]"), "{w}");
        assert!(w.ends_with("AUTHORITY[\"EPSG\",\"32733\"]]"), "{w}");
        let north = Zone {
            number: 31,
            north: true,
        }
        .wkt();
        assert!(north.contains("zone 31N") && north.contains("\"central_meridian\",3]"));
    }

    /// Reference values from PROJ (pyproj 3, EPSG:4326 → EPSG:326zz/327zz).
    #[test]
    fn matches_proj_to_a_millimetre() {
        let cases = [
            (31, true, 1.5211, 42.5078, 378498.4136, 4707218.8415),
            (31, true, 1.422, 42.435, 370206.1356, 4699281.7917),
            (31, true, 1.78, 42.657, 400007.8458, 4723447.7911),
            (31, true, 3.0, 0.0, 500000.0, 0.0),
            (31, true, 6.0, 60.0, 667294.8211, 6655205.4836),
            (10, true, -123.3, 58.1, 482316.7363, 6439882.8598),
            (33, false, 13.2, -8.8, 302016.0998, 9026783.2547),
        ];
        for (number, north, lon, lat, e, n) in cases {
            let zone = Zone { number, north };
            let (ge, gn) = forward(zone, lon, lat);
            assert!(
                (ge - e).abs() < 1e-3 && (gn - n).abs() < 1e-3,
                "{lon},{lat}: {ge} {gn}"
            );
            let (glon, glat) = inverse(zone, e, n);
            // 1e-8° is about a millimetre.
            assert!(
                (glon - lon).abs() < 1e-8 && (glat - lat).abs() < 1e-8,
                "{glon} {glat}"
            );
        }
        let (lon, lat) = inverse(Zone::from_epsg(32610).expect("zone"), 478880.0, 6439940.0);
        assert!((lon + 123.358308843).abs() < 1e-8 && (lat - 58.100362669).abs() < 1e-8);
    }

    #[test]
    fn zones() {
        assert_eq!(
            Zone::containing(1.52, 42.5),
            Zone {
                number: 31,
                north: true
            }
        );
        assert_eq!(Zone::containing(-123.3, 58.1).epsg(), 32610);
        assert_eq!(Zone::containing(13.2, -8.8).epsg(), 32733);
        assert_eq!(Zone::containing(180.0, 0.0).number, 1);
        assert_eq!(Zone::from_epsg(4326), None);
    }
}
