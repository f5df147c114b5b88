//! TOML to a scenario with the field path, line and column of every error: the path from
//! `serde_path_to_error`, the position from the TOML parser's spans.

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};

use crate::error::ScenarioError;

/// Deserialises `text`; errors name `file`, the dotted field path, its line and column.
pub(crate) fn from_toml<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, ScenarioError> {
    let invalid = |field: String, span: Option<std::ops::Range<usize>>, reason: String| {
        let line_column = span
            .map(|span| line_column(text, span.start))
            .or_else(|| line_column_of(text, &field));
        ScenarioError::Invalid {
            file: file.to_string(),
            field,
            line_column,
            reason,
        }
    };
    let deserializer = toml::Deserializer::parse(text)
        .map_err(|err| invalid(String::new(), err.span(), err.message().to_string()))?;
    serde_path_to_error::deserialize(deserializer).map_err(|err| {
        let path = err.path().to_string();
        let path = if path == "." { String::new() } else { path };
        let inner = err.into_inner();
        let message = inner.message().to_string();
        // A missing or unknown key is the field itself, not the table that holds it. The
        // path of an unknown key already ends with it (it was read before it was refused).
        let key = ["missing field `", "unknown field `"]
            .iter()
            .find_map(|prefix| message.strip_prefix(prefix))
            .and_then(|rest| rest.split('`').next());
        let named = |key: &str| path == key || path.ends_with(&format!(".{key}"));
        let field = match key {
            Some(key) if message.starts_with("unknown field") && named(key) => path,
            Some(key) if path.is_empty() => key.to_string(),
            // The path may already end with the key (an unknown key of a vehicle file).
            Some(key) if path == key || path.ends_with(&format!(".{key}")) => path,
            Some(key) => format!("{path}.{key}"),
            None => path,
        };
        // The parser's span points at the table for a missing key: prefer the key's own
        // line when the file has it.
        let span = if message.starts_with("unknown field") {
            None
        } else {
            inner.span()
        };
        invalid(field, span, message)
    })
}

/// Line and column (1-based) of the value at the dotted `field` path
/// (`controllers[6].settings.model`), or of its deepest ancestor the file writes.
pub(crate) fn line_column_of(text: &str, field: &str) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let root = root.get_ref();
    let mut node: Option<&toml::Spanned<DeValue<'_>>> = None;
    let mut found = None;
    for segment in segments(field) {
        let next = match (node, segment) {
            (None, Segment::Key(key)) => root.get(key),
            (None, Segment::Index(_)) => None,
            (Some(value), Segment::Key(key)) => value.get_ref().get(key),
            (Some(value), Segment::Index(i)) => value.get_ref().get(i),
        };
        match next {
            Some(next) => {
                node = Some(next);
                found = Some(next.span().start);
            }
            None => break,
        }
    }
    found.map(|offset| line_column(text, offset))
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[2].c` as `a`, `b`, `2`, `c`.
fn segments(field: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in field.split('.').filter(|p| !p.is_empty()) {
        let mut pieces = part.split('[');
        if let Some(key) = pieces.next().filter(|k| !k.is_empty()) {
            out.push(Segment::Key(key));
        }
        for index in pieces {
            match index.trim_end_matches(']').parse() {
                Ok(i) => out.push(Segment::Index(i)),
                Err(_) => return out,
            }
        }
    }
    out
}

/// Line and column (1-based, in characters) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}
