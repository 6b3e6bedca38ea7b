//! `emberpath fire-behavior`: surface fire spread of one fuel model.

use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use serde_json::json;

use emberpath::fire::crown::{CanopyFuel, CrownFire, SurfaceInput, crown_fire};
use emberpath::fire::fuel_models;
use emberpath::fire::rothermel::{Moisture, surface_fire};
use emberpath::fire::wind::{Canopy, wind_adjustment_factor};
use emberpath::units::{FT_PER_MIN_PER_CH_PER_H, FT_PER_MIN_PER_MPH, M_PER_FT};

/// Surface fire spread of a fuel model (Rothermel).
///
/// Head fire rate of spread, its direction, length-to-width ratio, flame length and intensities
/// of a surface fire in one of the 13 standard fuel models or Scott & Burgan's 40 (Rothermel
/// 1972 with Albini 1976, as BehavePlus computes it; no wind limit). The wind is a midflame wind
/// entered directly, or a 20-ft wind with the wind adjustment factor computed from the fuel bed
/// depth and any canopy (Albini & Baughman 1979, as behave's UseCrownRatio method). Wind and
/// slope add as vectors when the wind does not blow upslope.
#[derive(Debug, Args)]
pub struct FireBehaviorArgs {
    /// Fuel model: 1–13 or FM1–FM13 (Anderson 1982), 101–204 or GR1…SB4 (Scott & Burgan 2005),
    /// codes in any case.
    #[arg(long)]
    fuel_model: String,
    /// Midflame wind speed in miles per hour (entered directly, no wind adjustment factor).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "wind20_mph")]
    midflame_wind_mph: Option<f64>,
    /// 20-ft wind speed in miles per hour; the midflame wind is it times the computed wind
    /// adjustment factor.
    #[arg(long, allow_hyphen_values = true)]
    wind20_mph: Option<f64>,
    /// Canopy cover in percent, for the wind adjustment factor (default 0: in the open).
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        requires = "wind20_mph"
    )]
    canopy_cover_pct: f64,
    /// Canopy height in feet, for the wind adjustment factor.
    #[arg(long, allow_hyphen_values = true, requires = "wind20_mph")]
    canopy_height_ft: Option<f64>,
    /// Crown ratio (crown length over tree height, 0–1); default (height − base) / height when
    /// --canopy-base-height-ft is given, required with a canopy otherwise.
    #[arg(long, allow_hyphen_values = true, requires = "wind20_mph")]
    crown_ratio: Option<f64>,
    /// Canopy base height in feet (sets the crown ratio when --crown-ratio is not given).
    #[arg(long, allow_hyphen_values = true)]
    canopy_base_height_ft: Option<f64>,
    /// Canopy bulk density in kg/m³: with a base height and foliar moisture, the crown fire too
    /// (needs --wind20-mph and --canopy-height-ft).
    #[arg(long, allow_hyphen_values = true, requires_all = ["canopy_base_height_ft", "foliar_moisture_pct"])]
    canopy_bulk_density_kg_m3: Option<f64>,
    /// Foliar moisture content in percent, for crown fire initiation.
    #[arg(
        long,
        allow_hyphen_values = true,
        requires = "canopy_bulk_density_kg_m3"
    )]
    foliar_moisture_pct: Option<f64>,
    /// Direction the wind blows toward, degrees clockwise from upslope (0 = upslope).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    wind_toward_deg_from_upslope: f64,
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

/// The fastest wind taken, mph (60 m/s, a strong hurricane): above it the model's fits are
/// meaningless.
const MAX_WIND_MPH: f64 = 134.2;

fn check_number(flag: &str, value: f64, lo: f64, hi: f64, what: &str) -> anyhow::Result<()> {
    if !(value.is_finite() && value >= lo && value <= hi) {
        bail!("{flag} {value}: {what}");
    }
    Ok(())
}

/// The canopy the wind adjustment factor sees, checked.
fn canopy(args: &FireBehaviorArgs) -> anyhow::Result<Option<Canopy>> {
    check_number(
        "--canopy-cover-pct",
        args.canopy_cover_pct,
        0.0,
        100.0,
        "must be a percentage from 0 to 100",
    )?;
    // Checked wherever given (also in the open, cover 0, where neither enters the wind
    // adjustment), so that a value out of range is never passed over in silence.
    if let Some(r) = args.crown_ratio {
        check_number("--crown-ratio", r, 0.0, 1.0, "must be from 0 to 1")?;
    }
    if let Some(h) = args.canopy_height_ft {
        check_number(
            "--canopy-height-ft",
            h,
            0.0,
            400.0,
            "must be a height from 0 to 400 ft",
        )?;
    }
    if args.canopy_cover_pct == 0.0 {
        return Ok(None);
    }
    let Some(height_ft) = args.canopy_height_ft else {
        bail!(
            "--canopy-cover-pct {}: give --canopy-height-ft too",
            args.canopy_cover_pct
        );
    };
    let crown_ratio = match (args.crown_ratio, args.canopy_base_height_ft) {
        (Some(r), _) => r,
        (None, Some(base)) => {
            check_number(
                "--canopy-base-height-ft",
                base,
                0.0,
                height_ft,
                &format!("must be from 0 to the canopy height ({height_ft} ft)"),
            )?;
            if height_ft <= 0.0 {
                bail!("--canopy-height-ft {height_ft}: a base height needs a canopy above it");
            }
            Canopy::crown_ratio_from_base(height_ft, base)
        }
        (None, None) => bail!(
            "--canopy-cover-pct {}: give --crown-ratio or --canopy-base-height-ft too",
            args.canopy_cover_pct
        ),
    };
    // A ratio from a base height within the canopy lies in 0–1 by its construction.
    Ok(Some(Canopy {
        cover_fraction: args.canopy_cover_pct / 100.0,
        height_ft,
        crown_ratio,
    }))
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
    Ok(Moisture::from_pct([one, ten, hundred, herb, woody]))
}

pub fn run(args: FireBehaviorArgs) -> anyhow::Result<ExitCode> {
    let fuel =
        fuel_models::parse(&args.fuel_model).map_err(|e| anyhow::anyhow!("--fuel-model: {e}"))?;
    if let Some(base) = args.canopy_base_height_ft {
        check_number(
            "--canopy-base-height-ft",
            base,
            0.0,
            400.0,
            "must be a height from 0 to 400 ft",
        )?;
        if let Some(h) = args.canopy_height_ft
            && base > h
        {
            bail!("--canopy-base-height-ft {base}: above the canopy height ({h} ft)");
        }
    }
    let (midflame_mph, waf) = match (args.midflame_wind_mph, args.wind20_mph) {
        (_, Some(u20)) => {
            check_number(
                "--wind20-mph",
                u20,
                0.0,
                MAX_WIND_MPH,
                &format!("must be a speed from 0 to {MAX_WIND_MPH} mph"),
            )?;
            let waf = wind_adjustment_factor(fuel.depth_ft, canopy(&args)?);
            (u20 * waf, Some(waf))
        }
        (Some(u), None) => {
            check_number(
                "--midflame-wind-mph",
                u,
                0.0,
                MAX_WIND_MPH,
                &format!("must be a speed of 0 or more, at most {MAX_WIND_MPH} mph"),
            )?;
            (u, None)
        }
        (None, None) => (0.0, None),
    };
    check_number(
        "--wind-toward-deg-from-upslope",
        args.wind_toward_deg_from_upslope,
        -360.0,
        360.0,
        "must be an angle from -360 to 360 degrees",
    )?;
    check_number(
        "--slope-percent",
        args.slope_percent,
        0.0,
        1000.0,
        "must be 0 or more (at most 1000 %)",
    )?;
    let moisture = parse_moisture(&args.moisture)?;
    let fire = surface_fire(
        fuel,
        &moisture,
        midflame_mph * FT_PER_MIN_PER_MPH,
        args.wind_toward_deg_from_upslope.to_radians(),
        args.slope_percent / 100.0,
    );
    let direction_deg = fire.head_from_upslope_rad.to_degrees().rem_euclid(360.0);
    let crown = match args.canopy_bulk_density_kg_m3 {
        None => None,
        Some(cbd) => {
            check_number(
                "--canopy-bulk-density-kg-m3",
                cbd,
                1e-3,
                2.0,
                "must be a density from 0.001 to 2 kg/m³",
            )?;
            let fmc = args.foliar_moisture_pct.unwrap_or(100.0);
            check_number(
                "--foliar-moisture-pct",
                fmc,
                30.0,
                300.0,
                "must be a percentage from 30 to 300",
            )?;
            let (Some(u20), Some(waf), Some(height_ft), Some(base_height_ft)) = (
                args.wind20_mph,
                waf,
                args.canopy_height_ft,
                args.canopy_base_height_ft,
            ) else {
                bail!(
                    "--canopy-bulk-density-kg-m3: the crown fire needs --wind20-mph, --canopy-height-ft and --canopy-base-height-ft"
                );
            };
            let canopy = CanopyFuel {
                base_height_ft,
                height_ft,
                bulk_density_kg_per_m3: cbd,
                foliar_moisture: fmc / 100.0,
            };
            let heading = args.wind_toward_deg_from_upslope.to_radians();
            let slope = args.slope_percent / 100.0;
            let o_active = emberpath::fire::crown::critical_open_wind_ft_per_min(&moisture, cbd);
            let at_o = surface_fire(fuel, &moisture, o_active * waf, heading, slope);
            let surface = SurfaceInput {
                ros_ft_per_min: fire.head_ros_ft_per_min,
                fireline_btu_per_ft_s: fire.fireline_intensity_btu_per_ft_s,
                flame_length_ft: fire.flame_length_ft,
                heat_per_unit_area_btu_per_ft2: fire.heat_per_unit_area_btu_per_ft2,
                ros_at_critical_open_wind_ft_per_min: at_o.head_ros_ft_per_min,
            };
            Some(crown_fire(
                &surface,
                &canopy,
                &moisture,
                u20 * FT_PER_MIN_PER_MPH,
            ))
        }
    };
    let values = [
        fire.head_ros_ch_per_h(),
        fire.length_to_width,
        fire.flame_length_ft,
        fire.fireline_intensity_btu_per_ft_s,
        fire.reaction_intensity,
        fire.heat_per_unit_area_btu_per_ft2,
        direction_deg,
    ];
    let crown_values = crown.map_or(Vec::new(), |c| crown_numbers(&c));
    if values
        .iter()
        .chain(crown_values.iter().map(|(_, v)| v))
        .any(|v| !v.is_finite())
    {
        bail!(
            "fuel model {} under these inputs gives a non-finite result: nothing printed",
            fuel.code
        );
    }
    if args.json {
        let mut out = json!({
                "fuel_model": fuel.number,
                "fuel_code": fuel.code,
                "midflame_wind_mph": midflame_mph,
                "waf": waf,
                "slope_percent": args.slope_percent,
                "ros_ch_per_h": fire.head_ros_ch_per_h(),
                "ros_m_per_min": fire.head_ros_m_per_min(),
                "direction_of_max_spread_deg_from_upslope": direction_deg,
                "length_to_width": fire.length_to_width,
                "flame_length_ft": fire.flame_length_ft,
                "flame_length_m": fire.flame_length_ft * M_PER_FT,
                "fireline_intensity_btu_per_ft_s": fire.fireline_intensity_btu_per_ft_s,
                "reaction_intensity_btu_per_ft2_min": fire.reaction_intensity,
                "heat_per_unit_area_btu_per_ft2": fire.heat_per_unit_area_btu_per_ft2,
                "effective_wind_mph": fire.effective_wind_mph,
        });
        if let Some(c) = &crown {
            out["fire_type"] = json!(c.fire_type.name());
            for (key, v) in &crown_values {
                out[*key] = json!(v);
            }
            out["critical_open_wind_mph"] = json!(critical_open_wind_mph(c));
        }
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "fuel model     {} {} ({})",
            fuel.number, fuel.code, fuel.name
        );
        if let Some(w) = waf {
            println!("wind           WAF {w:.4}: midflame {midflame_mph:.3} mph");
        }
        println!(
            "head spread    {:.4} ch/h = {:.4} m/min, {direction_deg:.1}° from upslope",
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
            "intensity      {:.1} BTU/ft/s (Byram), reaction {:.1} BTU/ft²/min, {:.1} BTU/ft²",
            fire.fireline_intensity_btu_per_ft_s,
            fire.reaction_intensity,
            fire.heat_per_unit_area_btu_per_ft2
        );
        println!("effective wind {:.2} mph", fire.effective_wind_mph);
        if let Some(c) = &crown {
            println!(
                "crown fire     {} (transition ratio {:.3}, active ratio {:.3}): crown ROS {:.4} ch/h, final {:.4} ch/h, crown fraction burned {:.3}",
                c.fire_type.name(),
                c.transition_ratio,
                c.active_ratio,
                c.crown_ros_ft_per_min / FT_PER_MIN_PER_CH_PER_H,
                c.sr_final_ros_ft_per_min / FT_PER_MIN_PER_CH_PER_H,
                c.crown_fraction_burned
            );
            match critical_open_wind_mph(c) {
                Some(mph) => {
                    println!("crown active   from a 20-ft wind of {mph:.2} mph (O'active)")
                }
                None => println!(
                    "crown active   at no wind: fuel model 10 does not burn at this moisture"
                ),
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The crown fire's numbers under their JSON keys.
fn crown_numbers(c: &CrownFire) -> Vec<(&'static str, f64)> {
    let ch = |ft_per_min: f64| ft_per_min / FT_PER_MIN_PER_CH_PER_H;
    vec![
        ("crown_ros_ch_per_h", ch(c.crown_ros_ft_per_min)),
        // Scott & Reinhardt's final ROS: passive crown fire spread when torching.
        ("final_ros_ch_per_h", ch(c.sr_final_ros_ft_per_min)),
        ("crown_fraction_burned", c.crown_fraction_burned),
        (
            "critical_surface_fireline_btu_ft_s",
            c.critical_surface_intensity_btu_per_ft_s,
        ),
        ("transition_ratio", c.transition_ratio),
        (
            "critical_crown_ros_ch_per_h",
            ch(c.critical_crown_ros_ft_per_min),
        ),
        ("active_ratio", c.active_ratio),
        ("crown_fireline_btu_ft_s", c.crown_fireline_btu_per_ft_s),
        ("crown_flame_length_ft", c.crown_flame_length_ft),
        ("crown_length_to_width", c.crown_length_to_width),
        ("final_fireline_btu_ft_s", c.sr_final_fireline_btu_per_ft_s),
        ("final_flame_length_ft", c.sr_final_flame_length_ft),
    ]
}

/// O'_active in mph, `None` where no wind makes the crown fire active (fuel model 10 does not
/// burn at this moisture): a result, not a failure.
fn critical_open_wind_mph(c: &CrownFire) -> Option<f64> {
    let mph = c.critical_open_wind_ft_per_min / FT_PER_MIN_PER_MPH;
    mph.is_finite().then_some(mph)
}
