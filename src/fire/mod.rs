//! Fire behaviour. [`rothermel`] computes surface spread from fuel, moisture, wind and slope
//! with the [`fuel_models`] of Anderson (1982); [`model`] puts the paper's circles and the
//! Rothermel spread behind one [`model::FireModel`] trait.

pub mod fuel_models;
pub mod model;
pub mod paper;
pub mod rothermel;
pub mod spread;
