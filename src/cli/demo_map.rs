//! `emberpath demo-map`: writes the demo road map (the one in `assets/`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use emberpath::roads::{demo, mask};

/// Write the demo road map as a paper-colour PNG (it is `assets/demo_roads.png`).
#[derive(Debug, Args)]
pub struct DemoMapArgs {
    /// Where to write the PNG.
    #[arg(long, default_value = "assets/demo_roads.png")]
    out: PathBuf,
}

pub fn run(args: DemoMapArgs) -> anyhow::Result<ExitCode> {
    super::check_outputs([("--out", Some(args.out.as_path()))])?;
    let map = demo::demo_map();
    mask::write_map_png(&map, &args.out)
        .with_context(|| format!("writing the demo map to {}", args.out.display()))?;
    println!(
        "wrote {} ({}×{} cells of {} m)",
        args.out.display(),
        map.width(),
        map.height(),
        map.cell_size_m()
    );
    Ok(ExitCode::SUCCESS)
}
