//! The resource budget: how big an input may be before anything is allocated for it.
//!
//! Every reader checks what a file *declares* (a header's width and height, a zip entry's size,
//! an image's dimensions) against these limits with checked arithmetic, before it allocates, and
//! reads streams through [`LimitedReader`], which stops at the limit; a refusal names the file,
//! the size and the limit. One budget holds for the whole process: the command line sets it
//! once at start ([`set`]), from `--max-cells` and the `EMBERPATH_MAX_*` variables
//! ([`Limits::from_env`]); the library reads it with [`current`].
//!
//! | limit | default | variable |
//! |---|---|---|
//! | grid cells (maps, elevation models, rasters, generated scenes) | 100 000 000 | `EMBERPATH_MAX_CELLS` (`--max-cells`) |
//! | decoded image bytes | 1 GiB | `EMBERPATH_MAX_IMAGE_BYTES` |
//! | a file read whole into memory | 1 GiB | `EMBERPATH_MAX_FILE_BYTES` |
//! | one decompressed entry or stream (gzip, zip) | 4 GiB | `EMBERPATH_MAX_DECOMPRESSED_BYTES` |
//! | one XML tag or text run (OSM) | 1 MiB | `EMBERPATH_MAX_XML_TOKEN_BYTES` |
//! | OSM nodes kept | 30 000 000 | `EMBERPATH_MAX_OSM_NODES` |
//! | live smoke particles | 200 000 | `EMBERPATH_MAX_PARTICLES` |
//! | fire perimeter snapshots (GeoJSON) | 10 000 | `EMBERPATH_MAX_SNAPSHOTS` |
//! | simulation steps (duration ÷ step) | 10 000 000 | `EMBERPATH_MAX_STEPS` |
//! | a World's memory (cells × bytes per cell of its fire model, plus its ensemble; `compare` holds one per thread) | 2 GiB | `EMBERPATH_MAX_WORLD_BYTES` |

use std::io::Read;
use std::sync::RwLock;

/// The budget; see the module's table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub max_cells: u64,
    pub max_image_bytes: u64,
    pub max_file_bytes: u64,
    pub max_decompressed_bytes: u64,
    pub max_xml_token_bytes: u64,
    pub max_osm_nodes: u64,
    pub max_particles: u64,
    pub max_snapshots: u64,
    pub max_steps: u64,
    pub max_world_bytes: u64,
}

impl Limits {
    pub const DEFAULT: Limits = Limits {
        max_cells: 100_000_000,
        max_image_bytes: 1 << 30,
        max_file_bytes: 1 << 30,
        max_decompressed_bytes: 4 << 30,
        max_xml_token_bytes: 1 << 20,
        max_osm_nodes: 30_000_000,
        max_particles: 200_000,
        max_snapshots: 10_000,
        max_steps: 10_000_000,
        max_world_bytes: 2 << 30,
    };

    /// The variable each limit is read from, and the field it sets.
    const VARIABLES: [(&'static str, FieldOf); 10] = [
        ("EMBERPATH_MAX_CELLS", |l| &mut l.max_cells),
        ("EMBERPATH_MAX_IMAGE_BYTES", |l| &mut l.max_image_bytes),
        ("EMBERPATH_MAX_FILE_BYTES", |l| &mut l.max_file_bytes),
        ("EMBERPATH_MAX_DECOMPRESSED_BYTES", |l| {
            &mut l.max_decompressed_bytes
        }),
        ("EMBERPATH_MAX_XML_TOKEN_BYTES", |l| {
            &mut l.max_xml_token_bytes
        }),
        ("EMBERPATH_MAX_OSM_NODES", |l| &mut l.max_osm_nodes),
        ("EMBERPATH_MAX_PARTICLES", |l| &mut l.max_particles),
        ("EMBERPATH_MAX_SNAPSHOTS", |l| &mut l.max_snapshots),
        ("EMBERPATH_MAX_STEPS", |l| &mut l.max_steps),
        ("EMBERPATH_MAX_WORLD_BYTES", |l| &mut l.max_world_bytes),
    ];

    /// The defaults, with each `EMBERPATH_MAX_*` variable that is set in its place; a variable
    /// that is not a positive integer is an error naming it.
    pub fn from_env() -> Result<Limits, String> {
        Self::from_vars(|name| std::env::var(name).ok())
    }

    fn from_vars(get: impl Fn(&str) -> Option<String>) -> Result<Limits, String> {
        let mut limits = Limits::DEFAULT;
        for (name, field) in Self::VARIABLES {
            if let Some(text) = get(name) {
                *field(&mut limits) = parse_limit(&text).map_err(|e| format!("{name}: {e}"))?;
            }
        }
        Ok(limits)
    }

    /// The number of cells of a `width`×`height` grid, when it is within the budget.
    pub fn grid_cells(&self, width: u64, height: u64) -> Result<usize, LimitExceeded> {
        let cells = width.checked_mul(height);
        match cells {
            Some(n) if n <= self.max_cells => usize::try_from(n).map_err(|_| LimitExceeded {
                what: format!("{width}×{height} cells"),
                size: Some(n),
                limit: self.max_cells,
                unit: "cells",
                raise: "--max-cells or EMBERPATH_MAX_CELLS",
            }),
            _ => Err(LimitExceeded {
                what: format!("a grid of {width}×{height}"),
                size: cells,
                limit: self.max_cells,
                unit: "cells",
                raise: "--max-cells or EMBERPATH_MAX_CELLS",
            }),
        }
    }

    /// The bytes of a decoded `width`×`height` image of `bytes_per_pixel`, within the budget
    /// of cells (each pixel becomes a cell) and of image bytes.
    pub fn image_bytes(
        &self,
        width: u64,
        height: u64,
        bytes_per_pixel: u64,
    ) -> Result<u64, LimitExceeded> {
        self.grid_cells(width, height)?;
        let bytes = width
            .checked_mul(height)
            .and_then(|n| n.checked_mul(bytes_per_pixel));
        match bytes {
            Some(b) if b <= self.max_image_bytes => Ok(b),
            _ => Err(LimitExceeded {
                what: format!("a decoded {width}×{height} image"),
                size: bytes,
                limit: self.max_image_bytes,
                unit: "bytes",
                raise: "EMBERPATH_MAX_IMAGE_BYTES",
            }),
        }
    }

    /// Checks the size of a file to be read whole into memory.
    pub fn file_bytes(&self, len: u64) -> Result<(), LimitExceeded> {
        exceeds(
            "the file",
            len,
            self.max_file_bytes,
            "bytes",
            "EMBERPATH_MAX_FILE_BYTES",
        )
    }

    /// Checks a count of live smoke particles.
    pub fn particles(&self, count: u64) -> Result<(), LimitExceeded> {
        exceeds(
            "the smoke",
            count,
            self.max_particles,
            "particles",
            "EMBERPATH_MAX_PARTICLES",
        )
    }

    /// Checks a number of fire perimeter snapshots.
    pub fn snapshots(&self, count: u64) -> Result<(), LimitExceeded> {
        exceeds(
            "the fire perimeters",
            count,
            self.max_snapshots,
            "snapshots",
            "EMBERPATH_MAX_SNAPSHOTS",
        )
    }

    /// Checks the memory a World would take.
    pub fn world_bytes(&self, bytes: u64) -> Result<(), LimitExceeded> {
        exceeds(
            "the simulation",
            bytes,
            self.max_world_bytes,
            "bytes",
            "EMBERPATH_MAX_WORLD_BYTES",
        )
    }

    /// Checks a number of simulation steps.
    pub fn steps(&self, count: u64) -> Result<(), LimitExceeded> {
        exceeds(
            "the run",
            count,
            self.max_steps,
            "steps",
            "EMBERPATH_MAX_STEPS",
        )
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::DEFAULT
    }
}

fn exceeds(
    what: &str,
    size: u64,
    limit: u64,
    unit: &'static str,
    raise: &'static str,
) -> Result<(), LimitExceeded> {
    if size <= limit {
        return Ok(());
    }
    Err(LimitExceeded {
        what: what.to_string(),
        size: Some(size),
        limit,
        unit,
        raise,
    })
}

/// Parses a limit: a positive integer, with `_` allowed between digits.
pub fn parse_limit(text: &str) -> Result<u64, String> {
    text.trim()
        .replace('_', "")
        .parse::<u64>()
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| format!("expected a positive integer, got {text:?}"))
}

/// Something is over the budget; the reader that found it adds the file's name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what}: {}over the limit of {limit} {unit} (raise it with {raise})", size.map_or_else(String::new, |s| format!("{s} {unit}, ")))]
pub struct LimitExceeded {
    pub what: String,
    /// `None` when it is not known (a stream cut at the limit) or does not fit in 64 bits.
    pub size: Option<u64>,
    pub limit: u64,
    pub unit: &'static str,
    pub raise: &'static str,
}

impl LimitExceeded {
    /// The refusal as an I/O error, for readers that only pass `std::io::Error` on; find it
    /// again with [`LimitExceeded::in_io`].
    pub fn into_io(self) -> std::io::Error {
        std::io::Error::other(self)
    }

    /// The refusal inside an I/O error, if that is what it carries.
    pub fn in_io(e: &std::io::Error) -> Option<&LimitExceeded> {
        e.get_ref().and_then(|inner| inner.downcast_ref())
    }
}

/// A limit's field in [`Limits`].
type FieldOf = fn(&mut Limits) -> &mut u64;

static LIMITS: RwLock<Limits> = RwLock::new(Limits::DEFAULT);

/// The budget in force.
pub fn current() -> Limits {
    *LIMITS
        .read()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Sets the budget for the whole process (the command line does, once, at start).
pub fn set(limits: Limits) {
    *LIMITS
        .write()
        .unwrap_or_else(|poisoned| poisoned.into_inner()) = limits;
}

/// A reader that fails once more than `limit` bytes have come through it: decompressed streams
/// and entries are read through one, so a small file cannot expand without end.
pub struct LimitedReader<R> {
    inner: R,
    read: u64,
    limit: u64,
    what: String,
}

impl<R> LimitedReader<R> {
    /// `what` names the stream in the refusal ("the decompressed stream", "entry N42E001.hgt").
    pub fn new(inner: R, limit: u64, what: impl Into<String>) -> Self {
        Self {
            inner,
            read: 0,
            limit,
            what: what.into(),
        }
    }
}

impl<R: Read> Read for LimitedReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        // Ask for one byte past the limit, so reaching it exactly is not an error.
        let room = (self.limit - self.read.min(self.limit)).saturating_add(1);
        let want = buf.len().min(usize::try_from(room).unwrap_or(usize::MAX));
        let n = self.inner.read(&mut buf[..want])?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(LimitExceeded {
                what: self.what.clone(),
                size: None,
                limit: self.limit,
                unit: "bytes",
                raise: "EMBERPATH_MAX_DECOMPRESSED_BYTES",
            }
            .into_io());
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_over_the_budget_are_refused_without_overflow() {
        let l = Limits::DEFAULT;
        assert_eq!(l.grid_cells(10_000, 10_000), Ok(100_000_000));
        let e = l.grid_cells(10_001, 10_000).expect_err("over");
        assert!(e.to_string().contains("100010000 cells"), "{e}");
        let e = l
            .grid_cells(u64::from(u32::MAX), u64::from(u32::MAX))
            .expect_err("over");
        assert!(e.to_string().contains("limit of 100000000 cells"), "{e}");
        let e = l.grid_cells(u64::MAX, 2).expect_err("overflows");
        assert!(e.to_string().contains("over the limit"), "{e}");
        assert!(l.image_bytes(20_000, 5_000, 16).is_err());
        assert!(l.image_bytes(10_000, 10_000, 4).is_ok());
    }

    #[test]
    fn variables_set_limits_and_bad_ones_are_named() {
        let l = Limits::from_vars(|n| (n == "EMBERPATH_MAX_CELLS").then(|| "1_000".into()))
            .expect("valid");
        assert_eq!(l.max_cells, 1000);
        assert_eq!(l.max_particles, Limits::DEFAULT.max_particles);
        let e = Limits::from_vars(|n| (n == "EMBERPATH_MAX_PARTICLES").then(|| "-3".into()))
            .expect_err("negative");
        assert!(e.starts_with("EMBERPATH_MAX_PARTICLES"), "{e}");
        assert!(Limits::from_vars(|_| Some("0".into())).is_err());
    }

    #[test]
    fn a_limited_reader_stops_past_its_limit() {
        let data = vec![7u8; 1000];
        let mut ok = Vec::new();
        LimitedReader::new(&data[..], 1000, "exact")
            .read_to_end(&mut ok)
            .expect("at the limit");
        assert_eq!(ok.len(), 1000);
        let mut over = Vec::new();
        let e = LimitedReader::new(&data[..], 999, "the stream")
            .read_to_end(&mut over)
            .expect_err("past the limit");
        let limit = LimitExceeded::in_io(&e).expect("a limit error");
        assert_eq!(limit.limit, 999);
        assert!(over.len() <= 1000);
    }
}
