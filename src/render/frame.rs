//! What one frame shows: the world, the camera, the palette and the layers.

use super::camera::OrbitCamera;
use crate::grid::Cell;
use crate::sim::World;

/// How the ground is coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Palette {
    /// Vegetation and rock by elevation, asphalt and dirt roads: what the app opens in.
    #[default]
    Natural,
    /// The paper's: good road green, bad road white, the rest near-black.
    Paper,
}

/// What is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    pub fire: bool,
    /// Burning cells by how they burn where the model knows (Rothermel): torching, crowning,
    /// lit by a spot fire.
    pub fire_types: bool,
    pub smoke: bool,
    pub route: bool,
    pub markers: bool,
    pub wind: bool,
    pub shading: bool,
    /// Road cells coloured by the forecast's risk (robust runs): grey safe to red.
    pub risk: bool,
    /// Road cells coloured by the minutes left to leave them safely (robust runs; over `risk`).
    pub departure: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            fire: true,
            fire_types: true,
            smoke: true,
            route: true,
            markers: true,
            wind: true,
            shading: true,
            risk: true,
            departure: false,
        }
    }
}

/// One frame's worth of what to show.
pub struct Frame<'a> {
    pub world: &'a World,
    /// Changes whenever the world is rebuilt from another scenario or map, so the renderer
    /// rebuilds the terrain mesh.
    pub scene_id: u64,
    pub camera: OrbitCamera,
    pub size_px: (u32, u32),
    pub palette: Palette,
    pub layers: Layers,
    /// Wall-clock seconds, for the fire's flicker.
    pub clock_s: f32,
    /// Extra markers, e.g. where a click landed before it snapped to a road.
    pub pins: &'a [(Cell, [u8; 3])],
}
