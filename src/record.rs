//! The Rerun recorder: `World` → a Rerun recording (the one module that imports `rerun`).
//!
//! Timelines `step` (sequence) and `sim_time` (seconds). Static: the road map image, the
//! terrain as a mesh, start and goal, the fire's annotation context and a blueprint (3D view,
//! 2D map, time series, log). Per step, only what changed: the fire as a segmentation image
//! (1 burning, 2 burned), smoke particles as 3D points and their concentration as an image, the
//! route ahead as 2D and 3D line strips, the evacuee, scalars and text-log events.
//!
//! A file recording is written under a temporary name and renamed when [`Recorder::finish`]
//! has flushed it, so a complete-looking `.rrd` is always complete.

use std::path::{Path, PathBuf};

use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, Spatial3DView, TextLogView, TimeSeriesView, Vertical,
};

use crate::grid::Cell;
use crate::roads::mask;
use crate::sim::{FireState, World};
use crate::style;

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write the recording {}: {message}", path.display())]
    Open { path: PathBuf, message: String },
    #[error("no Rerun viewer at {url}: {message}")]
    NoViewer { url: String, message: String },
    #[error("could not start the Rerun viewer {viewer}: {message}")]
    Spawn { viewer: String, message: String },
    #[error("recording failed: {0}")]
    Log(String),
    #[error("cannot finish the recording {}: {source}", path.display())]
    Finish {
        path: PathBuf,
        source: std::io::Error,
    },
}

fn log_err(e: impl std::fmt::Display) -> RecordError {
    RecordError::Log(e.to_string())
}

/// Where a recording goes.
#[derive(Clone, Debug)]
pub enum Sink {
    File(PathBuf),
    /// Start a Rerun viewer and stream to it: `rerun` on the PATH, or this executable.
    Spawn {
        viewer: Option<PathBuf>,
    },
    /// Stream to a running viewer at this gRPC URL, waiting this long for it to answer.
    Connect {
        url: String,
        wait: std::time::Duration,
    },
}

/// Fails unless something accepts a connection at the URL's host and port within `wait`
/// (Rerun's own client would buffer and retry silently for as long as the run lasts).
fn check_viewer(url: &str, wait: std::time::Duration) -> Result<(), RecordError> {
    let no_viewer = |message: String| RecordError::NoViewer {
        url: url.into(),
        message,
    };
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let authority = rest.split('/').next().unwrap_or(rest);
    let default_port = if url.starts_with("rerun+https") || url.starts_with("https") {
        443
    } else {
        9876
    };
    let address = if authority.starts_with('[') || authority.matches(':').count() == 1 {
        authority.to_string()
    } else {
        format!("{authority}:{default_port}")
    };
    use std::net::ToSocketAddrs as _;
    let deadline = std::time::Instant::now() + wait;
    let mut last = String::from("nothing answered");
    loop {
        match address.to_socket_addrs() {
            Ok(addrs) => {
                for a in addrs {
                    let left = deadline.saturating_duration_since(std::time::Instant::now());
                    match std::net::TcpStream::connect_timeout(
                        &a,
                        left.max(std::time::Duration::from_millis(100)),
                    ) {
                        Ok(_) => return Ok(()),
                        Err(e) => last = format!("{a}: {e}"),
                    }
                }
            }
            Err(e) => last = format!("{address}: {e}"),
        }
        if std::time::Instant::now() >= deadline {
            return Err(no_viewer(format!(
                "{last} (waited {:.0} s; --connect-wait sets how long)",
                wait.as_secs_f64()
            )));
        }
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
}

/// Logs a world to Rerun, step by step.
pub struct Recorder {
    rec: rerun::RecordingStream,
    /// The temporary file and final path of a file recording.
    file: Option<(crate::io::PendingFile, PathBuf)>,
    last_route: Vec<Cell>,
    /// The fire image last logged (0 unburned, 1 burning, 2 burned per cell), the fire types
    /// of the cells alight (where the model has them), and how many spot fires were alight.
    last_fire: Vec<u8>,
    last_fire_types: Vec<u8>,
    last_spots: usize,
    logged_events: usize,
    cell_size_m: f32,
    /// The start of the forecast whose risk image was logged last.
    last_forecast_t0_s: Option<f64>,
    /// When a file recording's writer was last found alive (see [`Recorder::check_writer`]).
    writer_checked: std::time::Instant,
}

/// How often, in wall time, a file recording's writer is checked during a run.
const WRITER_CHECK_EVERY: std::time::Duration = std::time::Duration::from_secs(1);

const APP_ID: &str = "emberpath";

fn blueprint() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Spatial3DView::new("3D").with_origin("/world").into(),
        Vertical::new([
            Spatial2DView::new("map").with_origin("/map").into(),
            TimeSeriesView::new("metrics").with_origin("/stats").into(),
            TextLogView::new("events").with_origin("/log").into(),
        ])
        .into(),
    ]))
}

impl Recorder {
    /// Opens the sink before any simulation work, so an unwritable path fails at once.
    pub fn open(sink: &Sink, world: &World) -> Result<Self, RecordError> {
        let builder = rerun::RecordingStreamBuilder::new(APP_ID)
            .recording_name(world.scenario().name.clone())
            .with_blueprint(blueprint());
        let (rec, file) = match sink {
            Sink::File(path) => {
                // Creating the file first gives a plain error for a bad folder, permissions or a
                // target that is not a regular file; it is removed on any failure or signal.
                let open_err = |e: std::io::Error| RecordError::Open {
                    path: path.clone(),
                    message: e.to_string(),
                };
                let pending = crate::io::PendingFile::create(path).map_err(open_err)?;
                let rec = builder
                    .save(pending.temporary())
                    .map_err(|e| RecordError::Open {
                        path: path.clone(),
                        message: e.to_string(),
                    })?;
                (rec, Some((pending, path.clone())))
            }
            Sink::Spawn { viewer } => (
                builder
                    .spawn_opts(&rerun::SpawnOptions {
                        executable_path: viewer.as_ref().map(|p| p.display().to_string()),
                        ..Default::default()
                    })
                    .map_err(|e| RecordError::Spawn {
                        viewer: viewer
                            .as_ref()
                            .map_or("`rerun` (on the PATH)".into(), |p| p.display().to_string()),
                        message: e.to_string(),
                    })?,
                None,
            ),
            Sink::Connect { url, wait } => (
                {
                    check_viewer(url, *wait)?;
                    builder
                }
                .connect_grpc_opts(url.clone())
                .map_err(|e| RecordError::Open {
                    path: url.into(),
                    message: e.to_string(),
                })?,
                None,
            ),
        };
        rec.set_log_time_enabled(false);
        let mut recorder = Self {
            rec,
            file,
            last_route: Vec::new(),
            last_fire: Vec::new(),
            last_fire_types: Vec::new(),
            last_spots: 0,
            last_forecast_t0_s: None,
            logged_events: 0,
            cell_size_m: world.scenario().map.cell_size_m() as f32,
            writer_checked: std::time::Instant::now(),
        };
        recorder.log_static(world)?;
        recorder.log_step(world)?;
        Ok(recorder)
    }

    fn log_static(&mut self, world: &World) -> Result<(), RecordError> {
        let s = world.scenario();
        let (w, h) = (s.map.width(), s.map.height());
        let roads = mask::to_image(&s.map);
        self.rec
            .log_static(
                "map/roads",
                &rerun::Image::from_rgb24(roads.into_raw(), [w, h]),
            )
            .map_err(log_err)?;
        self.rec
            .log_static(
                "map/fire",
                &rerun::AnnotationContext::new([
                    (1, "burning", rgb32(style::BURNING_RGB)),
                    (2, "burned", rgb32(style::BURNED_RGB)),
                ]),
            )
            .map_err(log_err)?;
        let types = [
            (1, "surface fire", style::SURFACE_FIRE_RGB),
            (2, "torching", style::TORCHING_RGB),
            (3, "conditional crown fire", style::CONDITIONAL_CROWN_RGB),
            (4, "crowning", style::CROWNING_RGB),
        ];
        self.rec
            .log_static(
                "map/fire_type",
                &rerun::AnnotationContext::new(types.map(|(i, l, c)| (i, l, rgb32(c)))),
            )
            .map_err(log_err)?;
        let point = |c: Cell| [c.x as f32 + 0.5, c.y as f32 + 0.5];
        self.rec
            .log_static(
                "map/start",
                &rerun::Points2D::new([point(world.start())])
                    .with_colors([style::START_RGB])
                    .with_radii([4.0]),
            )
            .map_err(log_err)?;
        self.rec
            .log_static(
                "map/goal",
                &rerun::Points2D::new([point(world.goal())])
                    .with_colors([style::GOAL_RGB])
                    .with_radii([4.0]),
            )
            .map_err(log_err)?;
        self.rec
            .log_static(
                "map/exits",
                &rerun::Points2D::new(world.exits().iter().map(|c| point(*c)))
                    .with_colors([style::GOAL_RGB])
                    .with_radii([6.0]),
            )
            .map_err(log_err)?;
        // The terrain as a mesh on a grid of at most 128 × 128 vertices, in metres, z up.
        let stride = (w.max(h) / 128).max(1);
        let (vw, vh) = (w.div_ceil(stride), h.div_ceil(stride));
        let mut positions = Vec::with_capacity((vw * vh) as usize);
        let mut colours = Vec::with_capacity((vw * vh) as usize);
        for vy in 0..vh {
            for vx in 0..vw {
                let c = Cell::new((vx * stride).min(w - 1), (vy * stride).min(h - 1));
                let z = s.terrain.elevation_m(c) as f32;
                positions.push([
                    c.x as f32 * self.cell_size_m,
                    c.y as f32 * self.cell_size_m,
                    z,
                ]);
                colours.push(match s.map.class(c) {
                    crate::RoadClass::Good => style::PAPER_GOOD_RGB,
                    crate::RoadClass::Bad => style::PAPER_BAD_RGB,
                    crate::RoadClass::Background => style::NATURAL_GROUND_RGB,
                });
            }
        }
        let mut triangles = Vec::new();
        for vy in 0..vh.saturating_sub(1) {
            for vx in 0..vw.saturating_sub(1) {
                let i = vy * vw + vx;
                triangles.push([i, i + 1, i + vw]);
                triangles.push([i + 1, i + vw + 1, i + vw]);
            }
        }
        self.rec
            .log_static(
                "world/terrain",
                &rerun::Mesh3D::new(positions)
                    .with_vertex_colors(colours)
                    .with_triangle_indices(triangles),
            )
            .map_err(log_err)?;
        Ok(())
    }

    /// The position of a cell's centre on the terrain, metres (a little above the ground).
    fn on_ground(&self, world: &World, c: Cell) -> [f32; 3] {
        let z = world.scenario().terrain.elevation_m(c) as f32 + 3.0;
        [
            (c.x as f32 + 0.5) * self.cell_size_m,
            (c.y as f32 + 0.5) * self.cell_size_m,
            z,
        ]
    }

    /// Logs the state after a step (or the initial state).
    pub fn log_step(&mut self, world: &World) -> Result<(), RecordError> {
        self.check_writer()?;
        self.rec.set_time_sequence("step", world.steps() as i64);
        self.rec.set_duration_secs("sim_time", world.time_s());
        let s = world.scenario();
        let (w, h) = (s.map.width(), s.map.height());

        // Fire: only when a cell's state changed (caught fire, or burned out).
        let ids: Vec<u8> = s
            .map
            .classes()
            .iter_cells()
            .map(|(c, _)| match world.fire_state(c) {
                FireState::Unburned => 0,
                FireState::Burning => 1,
                FireState::Burned => 2,
            })
            .collect();
        if ids != self.last_fire {
            self.rec
                .log(
                    "map/fire",
                    &rerun::SegmentationImage::new(
                        ids.clone(),
                        rerun::components::ImageFormat::segmentation(
                            [w, h],
                            rerun::ChannelDatatype::U8,
                        ),
                    )
                    .with_opacity(0.8),
                )
                .map_err(log_err)?;
            self.last_fire = ids;
        }

        // How the cells alight burn, and the spot fires among them (Rothermel model).
        let model = world.fire_model();
        if let Some(types) = model.fire_types() {
            let alight = |i: usize| self.last_fire.get(i).is_some_and(|&f| f != 0);
            let ids: Vec<u8> = (0..types.as_slice().len())
                .map(|i| if alight(i) { types.as_slice()[i] } else { 0 })
                .collect();
            let spots: Vec<[f32; 2]> = (model.spot_fires().iter())
                .filter(|&&i| alight(i as usize))
                .map(|&i| [(i % w) as f32 + 0.5, (i / w) as f32 + 0.5])
                .collect();
            if ids != self.last_fire_types {
                let format = rerun::components::ImageFormat::segmentation(
                    [w, h],
                    rerun::ChannelDatatype::U8,
                );
                let image = rerun::SegmentationImage::new(ids.clone(), format).with_opacity(0.8);
                self.rec.log("map/fire_type", &image).map_err(log_err)?;
                self.last_fire_types = ids;
            }
            if spots.len() != self.last_spots {
                let points = rerun::Points2D::new(spots.iter().copied())
                    .with_colors([style::SPOT_FIRE_RGB])
                    .with_radii([2.0]);
                self.rec.log("map/spot_fires", &points).map_err(log_err)?;
                self.last_spots = spots.len();
            }
        }

        // Smoke: particles move every step.
        if let Some(smoke) = world.smoke() {
            let points: Vec<[f32; 3]> = smoke
                .particles()
                .iter()
                .map(|p| {
                    let c = Cell::new(
                        (p.x_m / self.cell_size_m) as u32,
                        (p.y_m / self.cell_size_m) as u32,
                    );
                    let ground = if s.map.contains(c) {
                        s.terrain.elevation_m(c) as f32
                    } else {
                        0.0
                    };
                    [p.x_m, p.y_m, ground + 10.0 + p.z_m]
                })
                .collect();
            self.rec
                .log(
                    "world/smoke",
                    &rerun::Points3D::new(points)
                        .with_colors([[150, 150, 150, 120]])
                        .with_radii([6.0]),
                )
                .map_err(log_err)?;
            let density: Vec<u8> = smoke
                .concentration()
                .as_slice()
                .iter()
                .map(|&c| (c * 40.0).min(255.0) as u8)
                .collect();
            self.rec
                .log(
                    "map/smoke",
                    &rerun::Image::from_l8(density, [w, h]).with_opacity(0.5),
                )
                .map_err(log_err)?;
        }

        // Route ahead and evacuee, when they changed.
        let ahead = world.route_ahead().to_vec();
        if ahead != self.last_route {
            let strip2: Vec<[f32; 2]> = ahead
                .iter()
                .map(|c| [c.x as f32 + 0.5, c.y as f32 + 0.5])
                .collect();
            let strip3: Vec<[f32; 3]> = ahead.iter().map(|&c| self.on_ground(world, c)).collect();
            self.rec
                .log(
                    "map/route",
                    &rerun::LineStrips2D::new([strip2])
                        .with_colors([style::ROUTE_RGB])
                        .with_radii([1.5]),
                )
                .map_err(log_err)?;
            self.rec
                .log(
                    "world/route",
                    &rerun::LineStrips3D::new([strip3])
                        .with_colors([style::ROUTE_RGB])
                        .with_radii([8.0]),
                )
                .map_err(log_err)?;
            let e = world.evacuee();
            self.rec
                .log(
                    "map/evacuee",
                    &rerun::Points2D::new([[e.x as f32 + 0.5, e.y as f32 + 0.5]])
                        .with_colors([style::EVACUEE_ON_MAP_RGB])
                        .with_radii([3.0]),
                )
                .map_err(log_err)?;
            self.rec
                .log(
                    "world/evacuee",
                    &rerun::Points3D::new([self.on_ground(world, e)])
                        .with_colors([style::EVACUEE_ON_MAP_RGB])
                        .with_radii([20.0]),
                )
                .map_err(log_err)?;
            self.last_route = ahead;
        }

        // Metrics.
        let summary = world.summary();
        let route = world.route();
        let scalars = [
            ("stats/route_cost", route.map(|r| r.cost)),
            ("stats/route_length_m", route.map(|r| r.length_m)),
            ("stats/travel_time_s", Some(summary.travel_time_s)),
            ("stats/safety_margin_s", summary.min_margin_s),
            ("stats/burned_area_cells", Some(summary.burned_cells as f64)),
            ("stats/replan_ms", Some(world.last_replan_ms())),
            ("stats/p_safe", world.p_safe()),
            ("stats/forecast_age_s", world.forecast_age_s()),
        ];
        for (path, value) in scalars {
            if let Some(v) = value.filter(|v| v.is_finite()) {
                self.rec
                    .log(path, &rerun::Scalars::single(v))
                    .map_err(log_err)?;
            }
        }

        // A new forecast: the chance each road cell is unusable by the time the evacuee could get
        // there (grey 0 → red 1; off road, or out of reach, transparent black).
        if let Some(o) = world.outlook()
            && self.last_forecast_t0_s != Some(o.ensemble.t0_s())
        {
            if let Some(risk) = world.risk_on_arrival() {
                let risk = risk.clone();
                let mut rgba = Vec::with_capacity(risk.len() * 4);
                for &p in risk.as_slice() {
                    if p.is_nan() {
                        rgba.extend_from_slice(&[0, 0, 0, 0]);
                    } else {
                        let [r, g, b] = style::risk_rgb(p);
                        rgba.extend_from_slice(&[r, g, b, 255]);
                    }
                }
                self.rec
                    .log(
                        "map/forecast/p_unusable_on_arrival",
                        &rerun::Image::from_rgba32(rgba, [w, h]),
                    )
                    .map_err(log_err)?;
            }
            self.last_forecast_t0_s = Some(o.ensemble.t0_s());
        }

        // Events since the last step.
        for e in &world.events()[self.logged_events..] {
            let level = if e.text.starts_with("outcome") {
                rerun::TextLogLevel::WARN
            } else {
                rerun::TextLogLevel::INFO
            };
            self.rec
                .log(
                    "log",
                    &rerun::TextLog::new(e.text.clone()).with_level(level),
                )
                .map_err(log_err)?;
        }
        self.logged_events = world.events().len();
        Ok(())
    }

    /// A file writer that died (a full disk) is found within a second of wall time, so the run
    /// stops then rather than simulating to its end for nothing; flushing is what tells.
    fn check_writer(&mut self) -> Result<(), RecordError> {
        let Some((pending, path)) = &self.file else {
            return Ok(());
        };
        if self.writer_checked.elapsed() < WRITER_CHECK_EVERY {
            return Ok(());
        }
        self.writer_checked = std::time::Instant::now();
        self.rec.flush_blocking().map_err(|e| RecordError::Finish {
            source: diagnose(pending.temporary(), &e.to_string()),
            path: path.clone(),
        })
    }

    /// Flushes and closes the recording; a file recording gets its final name only now.
    pub fn finish(self) -> Result<(), RecordError> {
        let flushed = self.rec.flush_blocking();
        // Dropping the stream writes the file's footer and closes it.
        drop(self.rec);
        match (flushed, self.file) {
            (Ok(()), Some((pending, path))) => {
                let source = match std::fs::metadata(pending.temporary()) {
                    Ok(m) if m.len() > 0 => match pending.commit() {
                        Ok(()) => return Ok(()),
                        Err(e) => e,
                    },
                    _ => std::io::Error::other("the recording was not written"),
                };
                Err(RecordError::Finish { path, source })
            }
            (Ok(()), None) => Ok(()),
            (Err(e), Some((pending, path))) => Err(RecordError::Finish {
                source: diagnose(pending.temporary(), &e.to_string()),
                path,
            }),
            (Err(e), None) => Err(log_err(e)),
        }
    }
}

/// Rerun's file writer reports only that its thread stopped: writing to the same file again
/// gives the OS's reason (a full disk, a removed folder), or else the writer's message.
fn diagnose(tmp: &Path, message: &str) -> std::io::Error {
    use std::io::Write as _;
    let probe = std::fs::OpenOptions::new()
        .append(true)
        .open(tmp)
        .and_then(|mut f| {
            f.write_all(&[0u8; 64 * 1024])?;
            f.sync_all()
        });
    match probe {
        Err(e) => e,
        Ok(()) => std::io::Error::other(message.to_string()),
    }
}

impl Recorder {
    /// The final path of a file recording.
    pub fn path(&self) -> Option<&Path> {
        self.file.as_ref().map(|(_, p)| p.as_path())
    }
}

fn rgb32([r, g, b]: [u8; 3]) -> rerun::Rgba32 {
    rerun::Rgba32::from_rgb(r, g, b)
}
