//! `emberpath compare` and `emberpath compare-merge`: which planner gets people out, over many
//! varied runs of a scenario, on one machine or as shards of a job array.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;

use emberpath::PlannerKind;
use emberpath::scenario::Scenario;
use emberpath::sim::compare::{
    CompareOptions, PlannerStats, RunRecord, Shard, merge, run_records, summarize,
};

/// Compare the planners over many varied runs of a scenario.
///
/// Run a scenario many times, varying the ignitions (up to 5 % of the map) and the wind (±30°,
/// ×0.7–1.3) by seed, with each planner. Prints per planner the people escaped with a 95 %
/// Wilson interval, overtaken and trapped, the median and mean travel time of those who
/// escaped, the 5th-percentile margin to the fire, and the mean P(safe) of the first route
/// under the ensemble forecast at departure. `clairvoyant` is a bound no real planner can
/// reach: it knows the run's future.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scenario file (TOML); default: the embedded default scene.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Runs per planner.
    #[arg(long, default_value_t = 50)]
    runs: u32,
    /// Planners, comma-separated (default: all).
    #[arg(long, value_delimiter = ',', value_parser = parse_planner)]
    planners: Vec<PlannerKind>,
    /// Runs at once (threads); the table is the same for any number.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Only shard I of N (runs k with k mod N = I, I from 0), written with --out for
    /// `compare-merge`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard, requires = "out")]
    shard: Option<(u32, u32)>,
    /// Write the runs' records (JSON) here, for `compare-merge`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
}

/// Merge the records of `compare --shard i/n --out part.json` and print the table.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' files (every i/n once).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Print the table as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_planner(text: &str) -> Result<PlannerKind, String> {
    text.trim().parse()
}

/// `I/N` with 0 ≤ I < N.
fn parse_shard(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("expected I/N with 0 ≤ I < N (for example 0/4), got {text:?}");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let i: u32 = i.trim().parse().map_err(|_| bad())?;
    let n: u32 = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || i >= n {
        return Err(format!(
            "shard {i}/{n}: I must be below N (shards are 0/{n} … {}/{n})",
            n.max(1) - 1
        ));
    }
    Ok((i, n))
}

/// The most threads `--jobs` may ask for.
const MAX_JOBS: usize = 256;
/// The most runs one comparison may ask for: every run's record is kept until the table is
/// made, and at a tenth of a second or more per run this is already days of work.
const MAX_RUNS: u32 = 1_000_000;
/// The most run records `compare-merge` holds: a full comparison's at most (every planner on
/// the most runs). A 1 GiB shard of 5.2 M records merged at a peak of 1.1 GB.
const MAX_MERGED_RECORDS: usize = MAX_RUNS as usize * PlannerKind::ALL.len();

pub fn run(args: CompareArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([("--out", args.out.as_deref())])?;
    if args.runs == 0 {
        bail!("--runs 0: at least one run is needed");
    }
    if args.runs > MAX_RUNS {
        bail!(
            "--runs {}: at most {MAX_RUNS} runs (their records are all kept for the table)",
            args.runs
        );
    }
    if !(1..=MAX_JOBS).contains(&args.jobs) {
        bail!(
            "--jobs {}: from 1 to {MAX_JOBS} threads (each holds a World)",
            args.jobs
        );
    }
    let base = match &args.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::default_scene().context("building the embedded default scene")?,
    };
    // Each thread holds a World of its own: all of them together stay within the budget.
    let all = base.world_bytes().saturating_mul(args.jobs as u64);
    emberpath::limits::current()
        .world_bytes(all)
        .with_context(|| {
            format!(
                "--jobs {}: one World per thread on {} (use fewer threads, or raise the limit)",
                args.jobs, base.name
            )
        })?;
    let planners = if args.planners.is_empty() {
        PlannerKind::ALL.to_vec()
    } else {
        args.planners.clone()
    };
    let options = CompareOptions {
        runs: args.runs,
        planners: planners.clone(),
        shard: args.shard,
    };
    let my_runs = match args.shard {
        Some((i, n)) => (0..args.runs).filter(|k| k % n == i).count() as u64,
        None => u64::from(args.runs),
    };
    let bar = indicatif::ProgressBar::new(my_runs);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs ({eta} left)")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs)
        .build()
        .context("starting the worker threads")?;
    let records = pool
        .install(|| run_records(&base, &options, || bar.inc(1)))
        .context("running the comparison")?;
    bar.finish_and_clear();
    let shard = Shard {
        scenario: base.name.clone(),
        runs: args.runs,
        shard: args.shard.unwrap_or((0, 1)),
        planners: planners.clone(),
        records,
    };
    if let Some(out) = &args.out {
        let json = serde_json::to_vec(&shard)?;
        emberpath::io::write_atomically(out, &json)
            .with_context(|| format!("writing {}", out.display()))?;
        eprintln!("wrote {} records to {}", shard.records.len(), out.display());
        if args.shard.is_some() {
            return Ok(ExitCode::SUCCESS);
        }
    }
    print_table(&shard, &summarize(&shard.records, &planners), args.json)?;
    Ok(ExitCode::SUCCESS)
}

pub fn run_merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let mut shards: Vec<Shard> = Vec::new();
    let mut records = 0usize;
    for p in &args.parts {
        // Parsed from the file as it is read, so the text is never held whole: a shard at the
        // file limit (1 GiB, about 4.7 M records) then needs about a third of that in memory.
        let (file, _) = emberpath::io::open_input_within(p, u64::MAX)
            .with_context(|| format!("reading {}", p.display()))?;
        let shard: Shard =
            serde_json::from_reader(std::io::BufReader::new(file)).with_context(|| {
                format!(
                    "{}: not the output of `compare --shard i/n --out`",
                    p.display()
                )
            })?;
        records += shard.records.len();
        if records > MAX_MERGED_RECORDS {
            bail!(
                "{}: the shards so far hold {records} records, more than the {MAX_MERGED_RECORDS} \
                 one merge keeps in memory",
                p.display()
            );
        }
        shards.push(shard);
    }
    let merged = merge(&shards).context("merging the shards")?;
    let table = summarize(&merged.records, &merged.planners);
    print_table(&merged, &table, args.json)?;
    Ok(ExitCode::SUCCESS)
}

fn print_table(shard: &Shard, table: &[PlannerStats], json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string(table)?);
        return Ok(());
    }
    let opt = |v: Option<f64>, digits: usize| {
        v.map_or_else(|| "–".to_string(), |x| format!("{x:.digits$}"))
    };
    let runs: Vec<&RunRecord> = shard.records.iter().collect();
    let people = table.first().map_or(0, |s| s.people);
    println!(
        "{} ({} runs, {} people per planner; clairvoyant is a bound no planner can reach)",
        shard.scenario,
        runs.len() / shard.planners.len().max(1),
        people
    );
    println!(
        "| planner | escaped | 95 % interval | overtaken | trapped | median travel (s) | mean travel (s) | p5 margin (s) | mean P(safe) at departure |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for s in table {
        println!(
            "| {} | {:.0} % | {:.0}–{:.0} % | {} | {} | {} | {} | {} | {} |",
            s.planner,
            s.escape_rate() * 100.0,
            s.escaped_ci95.0 * 100.0,
            s.escaped_ci95.1 * 100.0,
            s.overtaken,
            s.trapped,
            opt(s.median_travel_time_s, 0),
            opt(s.mean_travel_time_s, 0),
            opt(s.p5_margin_s, 0),
            opt(s.mean_p_safe_at_departure.map(|p| p * 100.0), 0)
                + if s.mean_p_safe_at_departure.is_some() {
                    " %"
                } else {
                    ""
                },
        );
    }
    Ok(())
}
