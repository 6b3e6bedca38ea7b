//! What the fire is doing in a cell at a moment: one rule, used by the renderer, the recorder and
//! the CLI's pictures alike.

/// The state of a cell's fire at a moment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FireState {
    Unburned,
    /// The flaming front is in the cell.
    Burning,
    /// The front has passed; the cell is burned out.
    Burned,
}

/// How long a cell counts as burning after fire reaches it, seconds: the larger of
/// [`MIN_BURNING_S`] and two steps. Surface fires' flaming fronts pass in about a minute or two
/// (a residence time of 384/σ min, Anderson 1969, is under a minute for fine fuels, longer in
/// slash); two steps keep every newly burning cell visible for at least two frames.
pub fn burning_window_s(step_s: f64) -> f64 {
    (2.0 * step_s).max(MIN_BURNING_S)
}

/// The shortest burning window, seconds.
pub const MIN_BURNING_S: f64 = 120.0;

/// The state at `now_s` of a cell that fire reached at `burn_time_s` (infinity: never).
pub fn fire_state(burn_time_s: f64, now_s: f64, step_s: f64) -> FireState {
    // NaN (no time) counts as never reached, like infinity.
    match now_s - burn_time_s {
        since if since >= 0.0 && since <= burning_window_s(step_s) => FireState::Burning,
        since if since > 0.0 => FireState::Burned,
        _ => FireState::Unburned,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_burns_for_the_window_then_is_burned() {
        assert_eq!(fire_state(f64::INFINITY, 100.0, 10.0), FireState::Unburned);
        assert_eq!(
            fire_state(200.0, 100.0, 10.0),
            FireState::Unburned,
            "not yet"
        );
        assert_eq!(fire_state(100.0, 100.0, 10.0), FireState::Burning);
        assert_eq!(
            fire_state(100.0, 220.0, 10.0),
            FireState::Burning,
            "120 s window"
        );
        assert_eq!(fire_state(100.0, 221.0, 10.0), FireState::Burned);
        // Long steps: two of them.
        assert_eq!(burning_window_s(300.0), 600.0);
        assert_eq!(fire_state(0.0, 600.0, 300.0), FireState::Burning);
        assert_eq!(fire_state(0.0, 900.0, 300.0), FireState::Burned);
    }
}
