//! Fire behaviour. [`rothermel`] computes surface spread from fuel, moisture, wind and slope
//! with the [`fuel_models`] of Anderson (1982).

pub mod fuel_models;
pub mod paper;
pub mod rothermel;
pub mod spread;
