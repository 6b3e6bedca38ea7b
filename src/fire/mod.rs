//! Fire behaviour. [`rothermel`] computes surface spread from fuel, moisture, wind and slope
//! with the [`fuel_models`] of Anderson (1982); [`spread`] turns spread rates into arrival times
//! over a map; [`model`] is the one [`model::FireModel`] trait that the paper's circles
//! ([`paper`], whose moving circles are [`source::Source`]s) and the Rothermel spread on a map
//! ([`surface`]) implement.

pub mod ahead;
pub mod behavior;
pub mod class_fire;
pub mod classes;
pub mod crown;
pub mod ember_queue;
pub mod field;
pub mod firebrands;
pub mod fuel;
pub mod fuel_models;
pub mod landscape;
pub mod model;
pub mod nodes;
pub mod paper;
pub mod rate;
pub mod rothermel;
pub mod sb40;
pub mod source;
pub mod spot;
pub mod spread;
pub mod stencil;
pub mod surface;
pub mod wind;
