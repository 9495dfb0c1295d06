//! Turns a JSON syntax error into an error that names the shape and the field.
//!
//! `serde_json` reports where the text stops being JSON as a line and column. This module
//! maps that position to a byte offset and walks the document with a small, forgiving
//! scanner (strings with escapes, nesting, object keys, array indices; any other run of
//! characters is one bare token) that tracks the JSON path, e.g.
//! `shapes[3].control_points[2][1]`, and collects every shape's `"name"`, which may come
//! after the error. A bare token that Rust reads as a non-finite `f64` (`NaN`, `Infinity`,
//! `-Infinity`, `1e999`) becomes [`PopulationError::NotFiniteNumber`], anything else
//! [`PopulationError::Syntax`].

use std::collections::HashMap;

use crate::error::{PopulationError, ShapeId};

/// One step of a JSON path.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// An open container while scanning.
enum Frame {
    /// An object; `key` is the key of the value being read, `None` while a key is expected;
    /// `done` once that value is complete (then an error lies between fields).
    Object { key: Option<String>, done: bool },
    /// An array and the index of the entry being read.
    Array { index: usize },
}

/// What the scanner learnt about the document.
#[derive(Default)]
struct Scan {
    /// The path at the target offset.
    path: Vec<Step>,
    /// The bare token that holds the target offset, if one does.
    token: Option<String>,
    /// `"name"` of `shapes[k]`, by `k`.
    names: HashMap<usize, String>,
}

/// The error for `err`, a syntax error of `serde_json` while parsing `text`.
pub(crate) fn syntax_error(text: &str, err: &serde_json::Error) -> PopulationError {
    let (line, column) = (err.line(), err.column());
    let message = err.to_string();
    let suffix = format!(" at line {line} column {column}");
    let message = message.strip_suffix(&suffix).unwrap_or(&message).to_owned();
    let scan = scan(text, offset_of(text, line, column));
    let shape = match scan.path.as_slice() {
        [Step::Key(k), Step::Index(i), ..] if k == "shapes" => {
            Some(ShapeId::new(*i, scan.names.get(i).map(String::as_str)))
        }
        _ => None,
    };
    let field = match scan.path.as_slice() {
        [_, _, Step::Key(f), ..] if shape.is_some() => Some(f.clone()),
        _ => None,
    };
    match scan.token {
        Some(token) if is_non_finite(&token) => {
            let skip = if field.is_some() { 2 } else { 0 };
            PopulationError::NotFiniteNumber {
                shape,
                field,
                location: render(&scan.path[skip.min(scan.path.len())..]),
                token,
                line,
                column,
            }
        }
        _ => PopulationError::Syntax {
            shape,
            field,
            line,
            column,
            message,
        },
    }
}

/// Whether a bare token is a number that is NaN or infinite (or overflows `f64`).
fn is_non_finite(token: &str) -> bool {
    token.parse::<f64>().is_ok_and(|x| !x.is_finite())
}

/// The byte offset of `serde_json`'s (line, column): column `c >= 1` is byte `c - 1` of the
/// line; column 0 (an error at a line break) is the line break before the line.
fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let line_start = if line <= 1 {
        0
    } else {
        text.match_indices('\n')
            .nth(line - 2)
            .map_or(text.len(), |(i, _)| i + 1)
    };
    (line_start + column)
        .saturating_sub(1)
        .min(text.len().saturating_sub(1))
}

/// `control_points[2][1]`, `reparam.knots[0]`, `shapes[3]`.
fn render(path: &[Step]) -> String {
    let mut out = String::new();
    for step in path {
        match step {
            Step::Key(k) if out.is_empty() => out.push_str(k),
            Step::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Step::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    if out.is_empty() {
        out.push_str("the top level");
    }
    out
}

/// The current path: one step per open container that is reading a value.
fn path_of(stack: &[Frame]) -> Vec<Step> {
    stack
        .iter()
        .filter_map(|f| match f {
            Frame::Object {
                key: Some(k),
                done: false,
            } => Some(Step::Key(k.clone())),
            Frame::Object { .. } => None,
            Frame::Array { index } => Some(Step::Index(*index)),
        })
        .collect()
}

/// Walks all of `text`, recording the path at byte `target` and the shapes' names.
fn scan(text: &str, target: usize) -> Scan {
    let bytes = text.as_bytes();
    let mut out = Scan::default();
    let mut found = false;
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let start = i;
        let c = bytes[i];
        // The end of the token that starts here (one byte for punctuation).
        let end = match c {
            b'"' => string_end(bytes, i),
            b'{' | b'}' | b'[' | b']' | b',' | b':' => i + 1,
            c if c.is_ascii_whitespace() => i + 1,
            _ => bare_end(bytes, i),
        };
        if !found && target < end {
            found = true;
            out.path = path_of(&stack);
            if !matches!(c, b'"' | b'{' | b'}' | b'[' | b']' | b',' | b':')
                && !c.is_ascii_whitespace()
            {
                out.token = Some(text[start..end].to_owned());
            }
        }
        match c {
            b'{' => stack.push(Frame::Object {
                key: None,
                done: false,
            }),
            b'[' => stack.push(Frame::Array { index: 0 }),
            b'}' | b']' => {
                stack.pop();
                value_done(&mut stack);
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array { index }) => *index += 1,
                Some(Frame::Object { key, done }) => (*key, *done) = (None, false),
                None => {}
            },
            b'"' => {
                let value = decode(&text[start..end]);
                match stack.last_mut() {
                    Some(Frame::Object { key, .. }) if key.is_none() => *key = Some(value),
                    _ => {
                        // A shape's name is a string at depth 3: shapes[k].name.
                        let path = if stack.len() == 3 {
                            path_of(&stack)
                        } else {
                            Vec::new()
                        };
                        if let [Step::Key(s), Step::Index(k), Step::Key(n)] = path.as_slice() {
                            if s == "shapes" && n == "name" {
                                out.names.entry(*k).or_insert(value);
                            }
                        }
                        value_done(&mut stack);
                    }
                }
            }
            c if c.is_ascii_whitespace() || c == b':' => {}
            _ => value_done(&mut stack),
        }
        i = end;
    }
    if !found {
        out.path = path_of(&stack);
    }
    out
}

/// Marks the value of the innermost object's current key as complete.
fn value_done(stack: &mut [Frame]) {
    if let Some(Frame::Object { key: Some(_), done }) = stack.last_mut() {
        *done = true;
    }
}

/// The index just past the closing quote of the string that opens at `start` (or the end of
/// the text for an unterminated string). Escapes are skipped.
fn string_end(bytes: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < bytes.len() {
        match bytes[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    bytes.len()
}

/// The index just past a bare token (number, literal or garbage) that starts at `start`.
fn bare_end(bytes: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < bytes.len()
        && !matches!(bytes[i], b'"' | b'{' | b'}' | b'[' | b']' | b',' | b':')
        && !bytes[i].is_ascii_whitespace()
    {
        i += 1;
    }
    // `i` is at an ASCII byte or at the end, so it is a char boundary.
    i
}

/// The value of a JSON string literal (with its quotes), or its raw text if it is broken.
fn decode(literal: &str) -> String {
    serde_json::from_str(literal).unwrap_or_else(|_| {
        literal
            .trim_start_matches('"')
            .trim_end_matches('"')
            .to_owned()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(text: &str) -> PopulationError {
        let err = serde_json::from_str::<serde_json::Value>(text).unwrap_err();
        syntax_error(text, &err)
    }

    #[test]
    fn nan_is_located_in_its_shape_and_field() {
        let text = r#"{"shapes": [{"type": "points", "points": [[0, 0]]},
            {"type": "points", "points": [[1, 2], [3, NaN]], "name": "late \"name\""}]}"#;
        let msg = error_of(text).to_string();
        assert!(
            msg.starts_with(
                r#"shape 1 ("late \"name\""): field "points": NaN at points[1][1] (line 2"#
            ),
            "{msg}"
        );
        assert!(msg.ends_with("is not a finite number (NaN and Infinity are not JSON numbers)"));
    }

    #[test]
    fn infinities_and_overflow_are_not_finite() {
        for token in ["Infinity", "-Infinity", "1e999", "-2.5e400"] {
            let text = format!(r#"{{"shapes": [{{"type": "curve", "knots": [0, {token}]}}]}}"#);
            match error_of(&text) {
                PopulationError::NotFiniteNumber {
                    shape,
                    field,
                    token: t,
                    location,
                    ..
                } => {
                    assert_eq!(shape, Some(ShapeId::new(0, None)));
                    assert_eq!(field.as_deref(), Some("knots"));
                    assert_eq!(t, token);
                    assert_eq!(location, "knots[1]");
                }
                other => panic!("{token}: {other}"),
            }
        }
    }

    #[test]
    fn other_syntax_errors_keep_the_parser_message_and_the_place() {
        let text = "{\"shapes\": [\n {\"type\": \"curve\", \"name\": \"a\", \"knots\": [0, 1,]}]}";
        let msg = error_of(text).to_string();
        assert_eq!(
            msg,
            r#"shape 0 ("a"): field "knots": not valid JSON at line 2 column 48: trailing comma"#
        );
    }

    #[test]
    fn errors_outside_shapes_have_no_shape() {
        let msg = error_of("{\"shapes\" [1]}").to_string();
        assert_eq!(msg, "not valid JSON at line 1 column 11: expected `:`");
        let msg = error_of("").to_string();
        assert!(
            msg.starts_with("not valid JSON at line 1 column 0: EOF"),
            "{msg}"
        );
    }

    #[test]
    fn garbage_never_panics() {
        for text in [
            "\"",
            "\"\\",
            "]]]",
            "{{{",
            "{\"shapes\": [\"\\u12",
            "{\"shapes\": [{\"name\": 5, \"x\": é}]}",
            "{\"shapes\": [{\"name\": \"é\", \"x\": ]}",
            "\n\n\n",
            "{\"shapes\":[{},{},{\"a\":[1,2,,]}]}",
        ] {
            if let Err(err) = serde_json::from_str::<serde_json::Value>(text) {
                let _ = syntax_error(text, &err).to_string();
            }
        }
    }
}
