//! Every colour emberpath draws with, in one place (sRGB bytes). The 3D view, the app's legend,
//! the Rerun recording and the PNG pictures of the CLI all take theirs from here, so a burning
//! cell, a route or a start looks the same in each.

/// The paper's mask colours: what its road-condition images use for good road, bad road and
/// background, and what its route pictures draw the route, start and goal in. The mask reader
/// classifies against these.
pub mod mask {
    pub const GOOD_RGB: [u8; 3] = [0, 255, 0];
    pub const BAD_RGB: [u8; 3] = [255, 255, 255];
    pub const BACKGROUND_RGB: [u8; 3] = [0, 0, 0];
    pub const ROUTE_RGB: [u8; 3] = [255, 0, 0];
    pub const START_RGB: [u8; 3] = [0, 0, 255];
    pub const GOAL_RGB: [u8; 3] = [255, 255, 0];
}

/// The route ahead (red, as the paper draws it).
pub const ROUTE_RGB: [u8; 3] = [230, 20, 20];
/// The way already travelled.
pub const TRAVELLED_RGB: [u8; 3] = [255, 110, 190];
pub const START_RGB: [u8; 3] = [30, 60, 255];
pub const GOAL_RGB: [u8; 3] = [255, 230, 0];
pub const EVACUEE_RGB: [u8; 3] = [255, 255, 255];
/// The evacuee on a flat map, where white bad roads would hide a white marker.
pub const EVACUEE_ON_MAP_RGB: [u8; 3] = [0, 120, 255];
/// Where a click landed before it snapped to a road.
pub const PIN_RGB: [u8; 3] = [200, 200, 200];
pub const BURNING_RGB: [u8; 3] = [255, 120, 10];
/// Charred ground: dark red, so that it shows on the paper palette's near-black ground too.
pub const BURNED_RGB: [u8; 3] = [96, 32, 20];
pub const SMOKE_RGB: [u8; 3] = [185, 185, 190];
/// How a cell burns (the Rothermel model's fire types): surface, torching, conditional crown
/// (a surface fire the crowns would carry if lit), crowning; and a spot fire's cell.
pub const SURFACE_FIRE_RGB: [u8; 3] = [255, 200, 60];
pub const TORCHING_RGB: [u8; 3] = [255, 110, 0];
pub const CONDITIONAL_CROWN_RGB: [u8; 3] = [200, 140, 255];
pub const CROWNING_RGB: [u8; 3] = [200, 0, 40];
pub const SPOT_FIRE_RGB: [u8; 3] = [255, 0, 200];

/// A burning cell's colour by how it burns: a spot fire's cell, torching or crowning (by the
/// Rothermel model's fire-type codes: 2 torching, 4 crowning), else the plain burning colour
/// (surface fire, or a model that tells no fire types).
pub fn burning_rgb(spot_fire: bool, fire_type: Option<u8>) -> [u8; 3] {
    match (spot_fire, fire_type) {
        (true, _) => SPOT_FIRE_RGB,
        (false, Some(2)) => TORCHING_RGB,
        (false, Some(4)) => CROWNING_RGB,
        _ => BURNING_RGB,
    }
}
/// The paper model's fire circles.
pub const CIRCLE_RGB: [u8; 3] = [255, 170, 40];
pub const WIND_RGB: [u8; 3] = [90, 200, 255];
pub const SKY_RGB: [u8; 3] = [18, 22, 30];
/// Fire detected in a satellite image.
pub const DETECTED_FIRE_RGB: [u8; 3] = [255, 40, 0];

/// Road and ground colours in the paper's palette: green good, white bad, near-black ground.
pub const PAPER_GOOD_RGB: [u8; 3] = [0, 210, 0];
pub const PAPER_BAD_RGB: [u8; 3] = [240, 240, 240];
pub const PAPER_GROUND_RGB: [u8; 3] = [30, 30, 34];

/// Road colours in the natural palette: asphalt and dirt; the ground goes by height
/// ([`natural_ground`]).
pub const NATURAL_GOOD_RGB: [u8; 3] = [205, 205, 195];
pub const NATURAL_BAD_RGB: [u8; 3] = [176, 136, 88];
/// Unshaded mid-slope ground of the natural palette (for a flat map and the recording's mesh).
pub const NATURAL_GROUND_RGB: [u8; 3] = [92, 118, 60];

/// The two series of the app's metrics plot.
pub const PLOT_COST_RGB: [u8; 3] = [230, 40, 40];
pub const PLOT_TIME_RGB: [u8; 3] = [80, 160, 255];

/// The time slider's marks: a road closed, a re-plan, the outcome.
pub const MARK_ROAD_CLOSED: [u8; 3] = [255, 90, 40];
pub const MARK_REPLAN: [u8; 3] = [90, 200, 255];
pub const MARK_OUTCOME: [u8; 3] = [255, 230, 0];

/// Valley greens to rock and snow with height (`t` from 0 at the lowest to 1 at the highest).
pub fn natural_ground(t: f32) -> [u8; 3] {
    let stops: [(f32, [f32; 3]); 4] = [
        (0.0, [62.0, 104.0, 48.0]),
        (0.45, [92.0, 118.0, 60.0]),
        (0.8, [128.0, 116.0, 98.0]),
        (1.0, [235.0, 235.0, 240.0]),
    ];
    let mut c = stops[0].1;
    for pair in stops.windows(2) {
        let ((t0, a), (t1, b)) = (pair[0], pair[1]);
        if t >= t0 && t <= t1 {
            let f = (t - t0) / (t1 - t0).max(1e-6);
            c = [
                a[0] + (b[0] - a[0]) * f,
                a[1] + (b[1] - a[1]) * f,
                a[2] + (b[2] - a[2]) * f,
            ];
        }
    }
    [c[0] as u8, c[1] as u8, c[2] as u8]
}

/// An sRGB colour as floats in 0–1 with `alpha`, as the shaders take it.
pub fn rgba(rgb: [u8; 3], alpha: f32) -> [f32; 4] {
    [
        f32::from(rgb[0]) / 255.0,
        f32::from(rgb[1]) / 255.0,
        f32::from(rgb[2]) / 255.0,
        alpha,
    ]
}

/// The colour of a risk (a probability, 0–1): grey when none, through orange to red.
pub fn risk_rgb(p: f32) -> [u8; 3] {
    let p = p.clamp(0.0, 1.0);
    let lerp = |a: f32, b: f32| (a + (b - a) * p).round() as u8;
    [lerp(120.0, 230.0), lerp(120.0, 20.0), lerp(120.0, 20.0)]
}

/// The route ribbon's colour where a forecast rates it (robust runs): white where no member
/// closes the cell before the evacuee passes it, through yellow, to the route's red where all do.
pub fn route_risk_rgb(p: f32) -> [u8; 3] {
    let p = p.clamp(0.0, 1.0);
    let mix = |a: [u8; 3], b: [u8; 3], t: f32| {
        let l = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
        [l(a[0], b[0]), l(a[1], b[1]), l(a[2], b[2])]
    };
    const YELLOW: [u8; 3] = [255, 200, 0];
    if p < 0.5 {
        mix([255, 255, 255], YELLOW, p * 2.0)
    } else {
        mix(YELLOW, ROUTE_RGB, (p - 0.5) * 2.0)
    }
}

/// Colour classes of minutes left to leave (the departure map and layer): (upper bound in
/// minutes, colour): dark red none, red under 5, orange 5–15, yellow 15–30, light green 30–60,
/// green more or never threatened within the horizon.
pub const DEPARTURE_CLASSES: [(f64, [u8; 3]); 6] = [
    (0.0, [110, 0, 0]),
    (5.0, [230, 30, 30]),
    (15.0, [250, 140, 20]),
    (30.0, [245, 220, 40]),
    (60.0, [150, 220, 90]),
    (f64::INFINITY, [20, 150, 60]),
];

/// The colour of `minutes` left to leave (negative: none; NaN as none).
pub fn departure_rgb(minutes: f32) -> [u8; 3] {
    let last = DEPARTURE_CLASSES[DEPARTURE_CLASSES.len() - 1].1;
    if minutes.is_nan() {
        return DEPARTURE_CLASSES[0].1;
    }
    DEPARTURE_CLASSES
        .iter()
        .find(|(upper, _)| f64::from(minutes) < *upper)
        .map_or(last, |(_, c)| *c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn burning_cells_take_the_colour_of_how_they_burn() {
        assert_eq!(burning_rgb(true, Some(4)), SPOT_FIRE_RGB);
        assert_eq!(burning_rgb(false, Some(2)), TORCHING_RGB);
        assert_eq!(burning_rgb(false, Some(4)), CROWNING_RGB);
        assert_eq!(burning_rgb(false, Some(1)), BURNING_RGB);
        assert_eq!(burning_rgb(false, None), BURNING_RGB);
    }

    #[test]
    fn the_natural_ground_runs_from_green_valleys_to_white_peaks() {
        assert_eq!(natural_ground(0.0), [62, 104, 48]);
        assert_eq!(natural_ground(1.0), [235, 235, 240]);
        let mid = natural_ground(0.45);
        assert_eq!(mid, NATURAL_GROUND_RGB);
        assert_eq!(rgba([255, 0, 51], 0.5), [1.0, 0.0, 0.2, 0.5]);
    }
}
