//! The fire model a scenario asks for, built for a World: the paper model's sources, or the
//! Rothermel spread on the scenario's landscape (fuel, canopy, foliar moisture) with its
//! firebrands seeded from the run's own stream.

use crate::fire::firebrands::SpotParams;
use crate::fire::landscape::Landscape;
use crate::fire::model::FireModel;
use crate::fire::paper::{PaperFire, PaperFireParams, PaperModel, Source};
use crate::fire::rothermel::Moisture;
use crate::fire::surface::RothermelModel;
use crate::grid::Cell;
use crate::scenario::{FireModelKind, Scenario};
use crate::weather::Wind;

/// The scenario's fire model, ready at time 0 under `wind` (the paper model predicting
/// `prediction_steps` ahead).
pub(super) fn build_fire_model(
    scenario: &Scenario,
    wind: Wind,
    prediction_steps: u32,
) -> Box<dyn FireModel> {
    let (w, h) = (scenario.map.width(), scenario.map.height());
    let run = &scenario.file.run;
    match scenario.file.fire.model {
        FireModelKind::Paper => {
            let sources = scenario
                .sources
                .iter()
                .map(|s| Source {
                    x: f64::from(s.x),
                    y: f64::from(s.y),
                    radius_cells: s.radius_cells,
                    turn_rad: 0.0,
                    starts_in_steps: (s.start_s / run.step_s).ceil().max(0.0) as u32,
                })
                .collect();
            let params = PaperFireParams {
                spread_probability: scenario.file.fire.spread_probability,
                max_turn_deg: scenario.file.fire.max_turn_deg,
                ..PaperFireParams::default()
            };
            Box::new(PaperModel::new(
                PaperFire::new(w, h, sources, params, run.seed),
                scenario.map.cell_size_m(),
                prediction_steps,
            ))
        }
        FireModelKind::Rothermel => {
            let RothermelInputs {
                landscape,
                ignitions,
                spotting,
            } = rothermel_inputs(scenario);
            Box::new(RothermelModel::on(
                landscape,
                scenario.terrain.clone(),
                &ignitions,
                wind,
                run.duration_s,
                Some(spotting),
            ))
        }
    }
}

/// What a run's Rothermel model is built from, besides the wind and the horizon.
pub struct RothermelInputs {
    /// The scenario's fuel and canopy, with its fuel and foliar moisture.
    pub landscape: Landscape,
    /// Each source's cell and start time, s.
    pub ignitions: Vec<(Cell, f64)>,
    /// The scenario's spotting settings and the firebrands' seed.
    pub spotting: (SpotParams, u64),
}

/// The Rothermel model's inputs as a run of `scenario` builds them (the spread benchmark
/// builds the shipped dry scenario from them too).
pub fn rothermel_inputs(scenario: &Scenario) -> RothermelInputs {
    let ignitions = (scenario.sources.iter())
        .map(|s| (Cell::new(s.x, s.y), s.start_s))
        .collect();
    let mut landscape = Landscape {
        foliar_moisture: scenario.file.fire.foliar_moisture_pct / 100.0,
        ..Landscape::surface(scenario.fuel.clone())
    };
    if let Some(m) = scenario.file.fire.moisture_pct {
        landscape.moisture = Moisture::from_pct(m);
    }
    RothermelInputs {
        landscape: landscape.with_canopy(scenario.canopy.clone()),
        ignitions,
        // Firebrands from the run's own stream, apart from the paper fire's and the smoke's.
        spotting: (
            scenario.file.spotting,
            crate::rng::substream(scenario.file.run.seed, 0x5B07),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drier fuel burns more of the default scene in the same time, with the same wind.
    #[test]
    fn the_scenario_sets_the_fuel_moisture() {
        let burned = |moisture: Option<[f64; 5]>| {
            let mut s = Scenario::default_scene().expect("default scene");
            s.file.fire.model = FireModelKind::Rothermel;
            s.file.fire.moisture_pct = moisture;
            s.file.run.duration_s = 1800.0;
            let wind = Wind {
                speed_mps: 4.0,
                from_deg: 250.0,
            };
            let fire = build_fire_model(&s, wind, 1);
            let burn = crate::grid::Grid::new(s.map.width(), s.map.height(), f64::INFINITY);
            fire.predicted_arrival_s(&burn, 0.0, 30.0, wind)
                .iter_cells()
                .filter(|(_, t)| t.is_finite())
                .count()
        };
        let reference = burned(None);
        let dry = burned(Some([3.0, 3.0, 3.0, 30.0, 60.0]));
        assert!(dry > 2 * reference, "dry {dry}, reference {reference}");
    }
}
