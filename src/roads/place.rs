//! Named places on a map (towns, villages, hamlets, main roads), for labels in the 3D view: from
//! an OpenStreetMap extract's `place=*` nodes and named main roads, or a generated scene's towns.

use crate::grid::Cell;

/// Longest name kept, characters (a label, not a document).
pub const MAX_NAME_CHARS: usize = 64;
/// Most places a map keeps (labels beyond this many would cover the view anyway).
pub const MAX_PLACES: usize = 10_000;

/// What a named place is; larger places are drawn larger and kept when labels crowd.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlaceKind {
    /// `place=city` or `place=town`.
    Town,
    Village,
    Hamlet,
    /// A named main road (motorway, trunk, primary, secondary), labelled at its middle.
    Road,
}

impl PlaceKind {
    /// The kind of an OSM `place=*` value worth a label.
    pub fn from_osm_place(value: &str) -> Option<Self> {
        match value {
            "city" | "town" => Some(Self::Town),
            "village" => Some(Self::Village),
            "hamlet" => Some(Self::Hamlet),
            _ => None,
        }
    }
}

/// A name at a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub name: String,
    pub kind: PlaceKind,
    pub cell: Cell,
}

/// `name` trimmed of surrounding space and control characters and cut to [`MAX_NAME_CHARS`];
/// `None` when nothing is left.
pub fn clean_name(name: &str) -> Option<String> {
    let text: String = name
        .trim()
        .chars()
        .filter(|c| !c.is_control())
        .take(MAX_NAME_CHARS)
        .collect();
    (!text.is_empty()).then_some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_cleaned_and_kinds_read() {
        assert_eq!(clean_name("  Canillo \n"), Some("Canillo".into()));
        assert_eq!(clean_name("\u{7}\u{1b}"), None);
        assert_eq!(
            clean_name(&"x".repeat(500)).map(|n| n.len()),
            Some(MAX_NAME_CHARS)
        );
        assert_eq!(PlaceKind::from_osm_place("town"), Some(PlaceKind::Town));
        assert_eq!(PlaceKind::from_osm_place("locality"), None);
    }
}
