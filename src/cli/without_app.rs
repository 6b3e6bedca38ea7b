//! What a build without the `app` feature (`--no-default-features`: the core and its readers,
//! no wgpu, egui or rerun, built in minutes) has in place of the app, `render` and the Rerun
//! recorder: the same command line, and a clear error where one of them is asked for.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;

use emberpath::sim::World;

/// The error for `what`, which this build lacks.
pub fn missing(what: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "{what} needs the app feature, and this emberpath was built without it \
         (--no-default-features); build it with the default features for the app, \
         `render` and Rerun recordings"
    )
}

/// Render a scenario to a PNG with the app's renderer (not in this build: it needs the app
/// feature).
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The arguments of a build with the app feature, not read here.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    rest: Vec<OsString>,
}

pub fn run(_: RenderArgs) -> anyhow::Result<ExitCode> {
    Err(missing("emberpath render"))
}

/// Where a recording would go, as the recorder's own `Sink` has it.
pub enum Sink {
    File(PathBuf),
    Spawn {
        #[expect(dead_code, reason = "the recorder's field; this build has none")]
        viewer: Option<PathBuf>,
    },
    Connect {
        url: String,
        #[expect(dead_code, reason = "the recorder's field; this build has none")]
        wait: Duration,
    },
}

/// No recorder in this build: a type with no values, so that a run's `Option<Recorder>` is
/// always `None` and the recording code after opening one is never reached.
pub enum Recorder {}

impl Recorder {
    pub fn open(sink: &Sink, _world: &World) -> anyhow::Result<Self> {
        Err(missing(&match sink {
            Sink::File(path) => format!("--rrd {}", path.display()),
            Sink::Spawn { .. } => "--spawn".to_owned(),
            Sink::Connect { url, .. } => format!("--connect {url}"),
        }))
    }

    pub fn log_step(&mut self, _world: &World) -> anyhow::Result<()> {
        match *self {}
    }

    pub fn path(&self) -> Option<&Path> {
        match *self {}
    }

    pub fn finish(self) -> anyhow::Result<()> {
        match self {}
    }
}
