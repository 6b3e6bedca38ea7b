//! Scenarios: what a run starts from. [`generate`] makes the embedded default scene.

pub mod generate;
