//! Where a field is written in scenario text, so that validation errors can name its line and
//! column.

/// Line and column (1-based) of a field such as `weather[1].wind_from_deg` in TOML text: of the
/// deepest part of the path that is written there (the table when the key itself is missing).
pub(super) fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    use toml_edit::Item;
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let span_of = |item: &Item| match item {
        Item::Value(v) => v.span(),
        Item::Table(t) => t.span(),
        Item::ArrayOfTables(a) => a.span(),
        Item::None => None,
    };
    let mut item = doc.as_item();
    let mut span = None;
    for part in field.split('.') {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (name, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let Some(next) = item.get(name) else { break };
        item = next;
        span = span_of(item).or(span);
        if let Some(i) = index {
            let Some(next) = item.get(i) else { break };
            item = next;
            span = span_of(item).or(span);
        }
    }
    let offset = span?.start;
    let before = text.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}

/// Line and column (1-based) of the first key named `key` anywhere in TOML text, for the
/// parser's "unknown field" errors, which inside an internally tagged table (`[map]`) point at
/// the table instead of the key.
pub(super) fn locate_key(text: &str, key: &str) -> Option<(usize, usize)> {
    use toml_edit::{Item, Table};
    fn find(table: &Table, key: &str) -> Option<std::ops::Range<usize>> {
        for (name, item) in table.iter() {
            if name == key {
                return table.key(name).and_then(|k| k.span());
            }
            let found = match item {
                Item::Table(t) => find(t, key),
                Item::ArrayOfTables(a) => a.iter().find_map(|t| find(t, key)),
                Item::Value(toml_edit::Value::InlineTable(t)) => t
                    .iter()
                    .find(|(n, _)| *n == key)
                    .and_then(|(n, _)| t.key(n))
                    .and_then(|k| k.span()),
                _ => None,
            };
            if found.is_some() {
                return found;
            }
        }
        None
    }
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let offset = find(doc.as_table(), key)?.start;
    let before = text.get(..offset)?;
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, column))
}
