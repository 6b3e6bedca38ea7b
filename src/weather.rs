//! The wind: one [`Wind`] type for every layer, a [`Weather`] that holds a scenario's schedule
//! and a what-if override without touching the schedule.
//!
//! Directions follow weather reports: `from_deg` is where the wind blows *from*, degrees
//! clockwise from north (270 = a west wind, blowing towards the east). On the grid east is +x
//! and south is +y (the row grows downwards).

use serde::Deserialize;

/// The wind of a moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wind {
    pub speed_mps: f64,
    /// Where it blows from, degrees clockwise from north.
    pub from_deg: f64,
}

impl Wind {
    pub const CALM: Wind = Wind {
        speed_mps: 0.0,
        from_deg: 0.0,
    };

    /// The direction the wind blows towards, radians clockwise from north.
    pub fn heading_rad(self) -> f64 {
        (self.from_deg + 180.0).to_radians()
    }

    /// The wind's velocity on the grid: (east, south) in m/s.
    pub fn east_south_mps(self) -> (f64, f64) {
        let heading = self.heading_rad();
        (
            self.speed_mps * heading.sin(),
            -self.speed_mps * heading.cos(),
        )
    }
}

/// The wind from a time on, as a scenario file writes it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WeatherEntry {
    pub time_s: f64,
    /// The 20-ft (6.1 m) wind, m/s: what the Rothermel model adjusts to midflame per cell (a
    /// 10-m wind is about 1.15 times it). Smoke drifts with it and the paper model's sources
    /// move by it.
    pub wind_speed_mps: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub wind_from_deg: f64,
}

impl WeatherEntry {
    pub fn wind(self) -> Wind {
        Wind {
            speed_mps: self.wind_speed_mps,
            from_deg: self.wind_from_deg,
        }
    }
}

/// The wind at `time_s` under `schedule`: its last entry at or before that time (the first
/// entry before the schedule starts; calm for an empty schedule).
pub fn scheduled_wind(schedule: &[WeatherEntry], time_s: f64) -> Wind {
    schedule
        .iter()
        .rev()
        .find(|w| w.time_s <= time_s)
        .or(schedule.first())
        .map_or(Wind::CALM, |w| w.wind())
}

/// A run's weather: the scenario's schedule, and a what-if wind that overrides it from a time on.
#[derive(Clone, Debug, PartialEq)]
pub struct Weather {
    schedule: Vec<WeatherEntry>,
    /// (from when, which wind): the schedule gives way to it from that time on.
    what_if: Option<(f64, Wind)>,
}

impl Weather {
    pub fn new(schedule: Vec<WeatherEntry>) -> Self {
        Self {
            schedule,
            what_if: None,
        }
    }

    /// The wind at `time_s`.
    pub fn wind_at(&self, time_s: f64) -> Wind {
        match self.what_if {
            Some((since_s, wind)) if time_s >= since_s => wind,
            _ => scheduled_wind(&self.schedule, time_s),
        }
    }

    /// From `since_s` on, `wind` instead of the schedule.
    pub fn set_what_if(&mut self, since_s: f64, wind: Wind) {
        self.what_if = Some((since_s, wind));
    }

    /// The what-if wind, if one is set.
    pub fn what_if(&self) -> Option<Wind> {
        self.what_if.map(|(_, w)| w)
    }

    pub fn schedule(&self) -> &[WeatherEntry] {
        &self.schedule
    }

    /// The wind at `t0_s` and every later change of it, as (from when, which wind): what a
    /// forecast from `t0_s` follows (a what-if wind from before `t0_s` has no later change).
    pub fn changes_from(&self, t0_s: f64) -> Vec<(f64, Wind)> {
        let mut out = vec![(t0_s, self.wind_at(t0_s))];
        let what_if_since = self.what_if.map(|(since, _)| since);
        for e in &self.schedule {
            if e.time_s > t0_s && what_if_since.is_none_or(|since| e.time_s < since) {
                out.push((e.time_s, e.wind()));
            }
        }
        if let Some((since, wind)) = self.what_if
            && since > t0_s
        {
            out.push((since, wind));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(time_s: f64, speed: f64, from: f64) -> WeatherEntry {
        WeatherEntry {
            time_s,
            wind_speed_mps: speed,
            wind_from_deg: from,
        }
    }

    #[test]
    fn a_west_wind_blows_east() {
        let (east, south) = Wind {
            speed_mps: 2.0,
            from_deg: 270.0,
        }
        .east_south_mps();
        assert!((east - 2.0).abs() < 1e-12 && south.abs() < 1e-12);
        let (east, south) = Wind {
            speed_mps: 3.0,
            from_deg: 0.0,
        }
        .east_south_mps();
        assert!(
            east.abs() < 1e-12 && (south - 3.0).abs() < 1e-12,
            "a north wind blows south"
        );
    }

    #[test]
    fn the_schedule_and_a_what_if_override() {
        let mut weather = Weather::new(vec![entry(0.0, 1.0, 10.0), entry(100.0, 2.0, 20.0)]);
        assert_eq!(weather.wind_at(-5.0).speed_mps, 1.0);
        assert_eq!(weather.wind_at(99.0).speed_mps, 1.0);
        assert_eq!(weather.wind_at(100.0).speed_mps, 2.0);
        let what_if = Wind {
            speed_mps: 9.0,
            from_deg: 90.0,
        };
        weather.set_what_if(50.0, what_if);
        assert_eq!(
            weather.wind_at(40.0).speed_mps,
            1.0,
            "the past keeps its wind"
        );
        assert_eq!(weather.wind_at(50.0), what_if);
        assert_eq!(weather.wind_at(500.0), what_if, "later entries give way");
        assert_eq!(weather.schedule().len(), 2, "the schedule is untouched");
        assert_eq!(scheduled_wind(&[], 3.0), Wind::CALM);
    }
}
