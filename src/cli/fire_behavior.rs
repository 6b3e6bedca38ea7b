//! `emberpath fire-behavior`: surface fire spread of one standard fuel model.

use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use serde_json::json;

use emberpath::fire::fuel_models;
use emberpath::fire::rothermel::{Moisture, surface_fire};
use emberpath::units::{FT_PER_MIN_PER_MPH, M_PER_FT};

/// Surface fire spread of a standard fuel model (Rothermel).
///
/// Head fire rate of spread, length-to-width ratio and flame length of a surface fire in one of
/// the 13 standard fuel models (Rothermel 1972 with Albini 1976, as BehavePlus computes it),
/// with the wind blowing upslope and no wind limit.
#[derive(Debug, Args)]
pub struct FireBehaviorArgs {
    /// Standard fuel model, 1–13 (Anderson 1982).
    #[arg(long)]
    fuel_model: u8,
    /// Midflame wind speed in miles per hour (entered directly, no wind adjustment factor).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    midflame_wind_mph: f64,
    /// Slope in percent (rise over run × 100).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    slope_percent: f64,
    /// Fuel moisture in percent: 1-h, 10-h, 100-h dead, live herbaceous, live woody.
    #[arg(long, default_value = "6,7,8,60,90")]
    moisture: String,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_moisture(text: &str) -> anyhow::Result<Moisture> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--moisture {text:?}: expected five numbers like 6,7,8,60,90"))?;
    let [one, ten, hundred, herb, woody] = values[..] else {
        bail!(
            "--moisture {text:?}: expected five numbers (1-h, 10-h, 100-h, live herb, live woody), got {}",
            values.len()
        );
    };
    if values
        .iter()
        .any(|v| !v.is_finite() || *v < 0.0 || *v > 500.0)
    {
        bail!("--moisture {text:?}: each value must be a percentage between 0 and 500");
    }
    if one <= 0.0 {
        bail!("--moisture {text:?}: 1-h moisture must be above 0 %");
    }
    Ok(Moisture {
        one_hour: one / 100.0,
        ten_hour: ten / 100.0,
        hundred_hour: hundred / 100.0,
        live_herb: herb / 100.0,
        live_woody: woody / 100.0,
    })
}

pub fn run(args: FireBehaviorArgs) -> anyhow::Result<ExitCode> {
    let Some(fuel) = fuel_models::standard(args.fuel_model) else {
        bail!(
            "--fuel-model {}: choose a standard fuel model from 1 to 13",
            args.fuel_model
        );
    };
    if !args.midflame_wind_mph.is_finite() || args.midflame_wind_mph < 0.0 {
        bail!(
            "--midflame-wind-mph {}: must be a speed of 0 or more",
            args.midflame_wind_mph
        );
    }
    if !args.slope_percent.is_finite() || args.slope_percent < 0.0 {
        bail!("--slope-percent {}: must be 0 or more", args.slope_percent);
    }
    let moisture = parse_moisture(&args.moisture)?;
    let fire = surface_fire(
        fuel,
        &moisture,
        args.midflame_wind_mph * FT_PER_MIN_PER_MPH,
        0.0,
        args.slope_percent / 100.0,
    );
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&json!({
                "fuel_model": fuel.number,
                "midflame_wind_mph": args.midflame_wind_mph,
                "slope_percent": args.slope_percent,
                "ros_ch_per_h": fire.head_ros_ch_per_h(),
                "ros_m_per_min": fire.head_ros_m_per_min(),
                "length_to_width": fire.length_to_width,
                "flame_length_ft": fire.flame_length_ft,
                "flame_length_m": fire.flame_length_ft * M_PER_FT,
                "fireline_intensity_btu_per_ft_s": fire.fireline_intensity_btu_per_ft_s,
                "effective_wind_mph": fire.effective_wind_mph,
            }))?
        );
    } else {
        println!("fuel model     {} ({})", fuel.number, fuel.name);
        println!(
            "head spread    {:.4} ch/h = {:.4} m/min",
            fire.head_ros_ch_per_h(),
            fire.head_ros_m_per_min()
        );
        println!("length/width   {:.4}", fire.length_to_width);
        println!(
            "flame length   {:.4} ft = {:.3} m",
            fire.flame_length_ft,
            fire.flame_length_ft * M_PER_FT
        );
        println!(
            "intensity      {:.1} BTU/ft/s (Byram)",
            fire.fireline_intensity_btu_per_ft_s
        );
        println!("effective wind {:.2} mph", fire.effective_wind_mph);
    }
    Ok(ExitCode::SUCCESS)
}
