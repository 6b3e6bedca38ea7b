//! A moving, growing fire source of the paper's model, as fire models report it for drawing.

/// One moving, growing fire source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    pub x: f64,
    pub y: f64,
    pub radius_cells: f64,
    /// Accumulated random turn relative to the wind heading, radians.
    pub turn_rad: f64,
    /// Steps before the source starts (its start time, in steps).
    pub starts_in_steps: u32,
}
