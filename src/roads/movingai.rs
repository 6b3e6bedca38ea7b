//! Moving AI benchmark files: `.map` grids and `.scen` problem lists.
//!
//! `.map`: a header `type octile`, `height H`, `width W`, `map`, then H rows of W characters.
//! `.` `G` `S` are passable (good road here); everything else (`@` `O` `T` `W` …) is blocked.
//! CRLF line endings and a missing final newline are accepted.
//!
//! `.scen`: `version 1`, then one problem a line, 9 tab-separated fields:
//! `bucket map width height start_x start_y goal_x goal_y optimal_length`.

use std::path::{Path, PathBuf};

use super::class::RoadClass;
use super::map::{MapError, RoadMap};
use crate::grid::{Cell, Grid};

fn read_text(path: &Path) -> Result<String, MapError> {
    read_text_up_to(path, u64::MAX)
}

fn read_text_up_to(path: &Path, max_bytes: u64) -> Result<String, MapError> {
    let text =
        crate::io::read_input_text_up_to(path, max_bytes).map_err(|source| MapError::Read {
            path: path.to_path_buf(),
            source,
        })?;
    if text.is_empty() {
        return Err(MapError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(text)
}

/// Reads a Moving AI `.map` file.
pub fn read_map(path: &Path) -> Result<RoadMap, MapError> {
    parse_map(&read_text(path)?, path)
}

/// Parses the text of a Moving AI `.map` file; `path` only names it in errors.
pub fn parse_map(text: &str, path: &Path) -> Result<RoadMap, MapError> {
    let parse_err = |line: usize, message: String| MapError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    // `lines()` strips "\n" and "\r\n" alike and does not invent a last empty line.
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut width = None;
    let mut height = None;
    let mut saw_map = false;
    for (number, line) in lines.by_ref() {
        let mut words = line.split_whitespace();
        match (words.next(), words.next()) {
            (Some("type"), Some(_)) => {}
            (Some(key @ ("height" | "width")), Some(value)) => {
                let n: u32 = value.parse().ok().filter(|&n| n > 0).ok_or_else(|| {
                    parse_err(
                        number,
                        format!("{key} must be a positive integer, got {value:?}"),
                    )
                })?;
                if key == "height" {
                    height = Some(n);
                } else {
                    width = Some(n);
                }
            }
            (Some("map"), None) => {
                saw_map = true;
                break;
            }
            (None, None) => {}
            _ => {
                return Err(parse_err(
                    number,
                    format!("unexpected header line {line:?} (want type/height/width/map)"),
                ));
            }
        }
    }
    let (Some(width), Some(height), true) = (width, height, saw_map) else {
        return Err(MapError::Invalid {
            path: path.to_path_buf(),
            message: "missing header: a .map starts with type, height, width and map lines".into(),
        });
    };
    // The header is checked against the budget before anything is allocated for it.
    let count = crate::limits::current()
        .grid_cells(u64::from(width), u64::from(height))
        .map_err(|e| MapError::Invalid {
            path: path.to_path_buf(),
            message: format!("the header declares {e}"),
        })?;
    let mut cells = Vec::with_capacity(count);
    let mut rows = 0u32;
    for (number, line) in lines {
        if rows == height {
            if line.trim().is_empty() {
                continue;
            }
            return Err(parse_err(
                number,
                format!("more rows than the header's height {height}"),
            ));
        }
        let len = line.chars().count();
        if len != width as usize {
            return Err(parse_err(
                number,
                format!("row {rows} has {len} cells, the header says width {width}"),
            ));
        }
        cells.extend(line.chars().map(|ch| match ch {
            '.' | 'G' | 'S' => RoadClass::Good,
            _ => RoadClass::Background,
        }));
        rows += 1;
    }
    if rows != height {
        return Err(MapError::Invalid {
            path: path.to_path_buf(),
            message: format!("{rows} rows of cells, the header says height {height}"),
        });
    }
    let classes = Grid::from_vec(width, height, cells).ok_or_else(|| MapError::Invalid {
        path: path.to_path_buf(),
        message: "cell count does not match the header".into(),
    })?;
    Ok(RoadMap::new(classes, RoadMap::DEFAULT_CELL_SIZE_M))
}

/// One problem of a scenario file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenProblem {
    /// 1-based line in the file, for messages.
    pub line: usize,
    pub bucket: u32,
    /// The map field as written (old files carry a `maps/dao/` prefix).
    pub map: String,
    pub width: u32,
    pub height: u32,
    pub start: Cell,
    pub goal: Cell,
    pub optimal_length: f64,
}

/// Reads a Moving AI `.scen` file.
pub fn read_scen(path: &Path) -> Result<Vec<ScenProblem>, MapError> {
    parse_scen(&read_text_up_to(path, MAX_SCEN_BYTES)?, path)
}

/// The largest `.scen` read: each line becomes a problem several times its size (the
/// benchmark's largest files are a few megabytes).
const MAX_SCEN_BYTES: u64 = 64 << 20;

/// Parses the text of a `.scen` file; `path` only names it in errors.
pub fn parse_scen(text: &str, path: &Path) -> Result<Vec<ScenProblem>, MapError> {
    let mut problems = Vec::new();
    let mut lines = text.lines().enumerate();
    // The format's one version: later ones may mean other fields, so they are not guessed at.
    match lines.next() {
        Some((_, first)) => {
            let words: Vec<&str> = first.split_whitespace().collect();
            match words[..] {
                ["version", "1" | "1.0"] => {}
                ["version", other] => {
                    return Err(MapError::Parse {
                        path: path.to_path_buf(),
                        line: 1,
                        message: format!(
                            "scenario version {other:?}: only version 1 files are read"
                        ),
                    });
                }
                _ => {
                    return Err(MapError::Parse {
                        path: path.to_path_buf(),
                        line: 1,
                        message: format!(
                            "expected the header \"version 1\", found {:?}",
                            first.chars().take(60).collect::<String>()
                        ),
                    });
                }
            }
        }
        None => {
            return Err(MapError::Empty {
                path: path.to_path_buf(),
            });
        }
    }
    for (i, line) in lines {
        let number = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let err = |message: String| MapError::Parse {
            path: path.to_path_buf(),
            line: number,
            message,
        };
        let fields: Vec<&str> = line.split('\t').map(str::trim).collect();
        if fields.len() != 9 {
            return Err(err(format!(
                "expected 9 tab-separated fields, found {}",
                fields.len()
            )));
        }
        let int = |k: usize, name: &str| -> Result<u32, MapError> {
            fields[k].parse().map_err(|_| {
                err(format!(
                    "{name} must be a non-negative integer, got {:?}",
                    fields[k]
                ))
            })
        };
        let optimal_length: f64 = fields[8]
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                err(format!(
                    "optimal length must be a number, got {:?}",
                    fields[8]
                ))
            })?;
        problems.push(ScenProblem {
            line: number,
            bucket: int(0, "bucket")?,
            map: fields[1].to_string(),
            width: int(2, "width")?,
            height: int(3, "height")?,
            start: Cell::new(int(4, "start x")?, int(5, "start y")?),
            goal: Cell::new(int(6, "goal x")?, int(7, "goal y")?),
            optimal_length,
        });
    }
    Ok(problems)
}

/// Where the map of a scenario lives: beside the scenario file, under the basename of the
/// problems' map field.
pub fn map_beside(scen_path: &Path, problems: &[ScenProblem]) -> Option<PathBuf> {
    let field = &problems.first()?.map;
    let basename = field.rsplit(['/', '\\']).next()?;
    Some(
        scen_path
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(basename),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crlf_and_missing_final_newline() {
        let text = "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@G\r\nTS.";
        let map = parse_map(text, Path::new("t.map")).expect("valid map");
        assert_eq!((map.width(), map.height()), (3, 2));
        assert_eq!(map.class(Cell::new(1, 0)), RoadClass::Background);
        assert_eq!(map.class(Cell::new(2, 0)), RoadClass::Good);
        assert_eq!(map.class(Cell::new(0, 1)), RoadClass::Background);
        assert_eq!(map.class(Cell::new(1, 1)), RoadClass::Good);
    }

    #[test]
    fn rows_that_disagree_with_the_header() {
        let short = "type octile\nheight 2\nwidth 3\nmap\n...\n..\n";
        let e = parse_map(short, Path::new("t.map")).expect_err("row too short");
        assert!(e.to_string().contains("t.map:6"), "{e}");
        let few = "type octile\nheight 3\nwidth 3\nmap\n...\n...\n";
        let e = parse_map(few, Path::new("t.map")).expect_err("too few rows");
        assert!(e.to_string().contains("2 rows"), "{e}");
    }

    #[test]
    fn scen_lines() {
        let text = "version 1\n0\tmaps/dao/a.map\t49\t49\t1\t11\t1\t12\t1\n";
        let p = parse_scen(text, Path::new("a.scen")).expect("valid scen");
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].start, Cell::new(1, 11));
        assert_eq!(
            map_beside(Path::new("/d/a.map.scen"), &p),
            Some(PathBuf::from("/d/a.map"))
        );
        let bad = "version 1\n0\ta.map\t49\t49\tx\t11\t1\t12\t1\n";
        let e = parse_scen(bad, Path::new("a.scen")).expect_err("x is not a number");
        assert!(e.to_string().contains("a.scen:2"), "{e}");
    }
}
