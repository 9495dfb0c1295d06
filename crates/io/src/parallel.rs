//! The parallel road of [`crate::parse_population`] for a valid population file.
//!
//! A file of many shapes is `{"shapes": [e_0, e_1, ...]}` with every `e_i` a small object.
//! Its `"shapes"` array is cut into pieces, one per thread, and each piece is read entry by
//! entry: the entry is parsed into a `serde_json::Value` on its own (the same parser, so
//! the same value as in the whole document), read into its shape, and its value dropped
//! at once, which keeps the memory of the document's tree small and warm.
//!
//! A piece begins where a cut is guessed (a `{` after a comma, from the middle of the text
//! on): the guess is right when the piece before it, read entry by entry from a known
//! beginning, ends there exactly. Every check of this road is one that the text passes when
//! it is a valid population: the outline is `{"shapes": [` and `]}` with JSON whitespace,
//! every entry parses with no key given twice, reads as a shape, and all shapes are of one
//! kind and one dimension. Anything else (a wrong guess, an escaped key, any error) gives
//! `None`, and the caller reads the text the other way, one parse of the whole document,
//! which names the error. A shape that reads is shallow (every field has a type of a few
//! levels), so the parser's depth limit, counted from the document's root, cannot matter.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde_json::Value;

use crate::duplicates::Checked;
use crate::population::Population;
use crate::read::{one_shape, OneShape};

/// Below this many bytes the text is one piece.
const PIECE_BYTES: usize = 1 << 18;

/// JSON whitespace, as `serde_json` skips it.
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\n' | b'\t' | b'\r')
}

/// The first position at or after `at` that is not whitespace.
fn skip_space(bytes: &[u8], mut at: usize) -> usize {
    while at < bytes.len() && is_space(bytes[at]) {
        at += 1;
    }
    at
}

/// The population of `text` when it is a valid population file read this way, else `None`.
pub(crate) fn population(text: &str) -> Option<Population> {
    let bytes = text.as_bytes();
    // `{ "shapes" : [` at the start ...
    let mut at = skip_space(bytes, 0);
    let open = b"{";
    let key = b"\"shapes\"";
    at = skip_space(bytes, at + bytes.get(at..)?.starts_with(open).then_some(1)?);
    at = skip_space(
        bytes,
        at + bytes.get(at..)?.starts_with(key).then_some(key.len())?,
    );
    at = skip_space(bytes, at + (bytes.get(at) == Some(&b':')).then_some(1)?);
    at += (bytes.get(at) == Some(&b'[')).then_some(1)?;
    let first = skip_space(bytes, at);
    // ... and `] }` at the end: `end` is the position of the `]`.
    let mut end = bytes.len();
    while end > 0 && is_space(bytes[end - 1]) {
        end -= 1;
    }
    end = end.checked_sub(1).filter(|&e| bytes[e] == b'}')?;
    while end > 0 && is_space(bytes[end - 1]) {
        end -= 1;
    }
    end = end.checked_sub(1).filter(|&e| bytes[e] == b']')?;
    if first >= end {
        return None;
    }
    let pieces = rayon::current_num_threads()
        .min((end - first) / PIECE_BYTES)
        .max(1);
    let mut starts = vec![first];
    for k in 1..pieces {
        let from = (first + (end - first) * k / pieces).max(starts[starts.len() - 1] + 1);
        if let Some(cut) = guess_cut(bytes, from, end) {
            starts.push(cut);
        }
    }
    // A piece that does not read stops the others: the text is read the other way.
    let failed = AtomicBool::new(false);
    let read: Vec<Option<Vec<OneShape>>> = (0..starts.len())
        .into_par_iter()
        .with_max_len(1)
        .map(|k| {
            let shapes = piece(text, starts[k], starts.get(k + 1).copied(), end, &failed);
            if shapes.is_none() {
                failed.store(true, Ordering::Relaxed);
            }
            shapes
        })
        .collect();
    assemble(read.into_iter().collect::<Option<_>>()?)
}

/// The first `{` after a comma and whitespace at or after `from`, before `end`.
fn guess_cut(bytes: &[u8], from: usize, end: usize) -> Option<usize> {
    let mut at = from;
    while at < end {
        if bytes[at] == b',' {
            let next = skip_space(bytes, at + 1);
            if next < end && bytes[next] == b'{' {
                return Some(next);
            }
            at = next;
        } else {
            at += 1;
        }
    }
    None
}

/// The shapes of the entries from `start` (the first byte of an entry) on, up to the
/// entry that begins at `stop`, or for the last piece up to the `]` at `end`; `None` where
/// the text does not read so, or once another piece has `failed`.
fn piece(
    text: &str,
    start: usize,
    stop: Option<usize>,
    end: usize,
    failed: &AtomicBool,
) -> Option<Vec<OneShape>> {
    let bytes = text.as_bytes();
    let mut at = start;
    let mut shapes = Vec::new();
    loop {
        if failed.load(Ordering::Relaxed) {
            return None;
        }
        let mut entries = serde_json::Deserializer::from_str(text.get(at..)?).into_iter();
        let Checked { value, duplicate } = entries.next()?.ok()?;
        if duplicate.is_some() {
            return None;
        }
        let shape = read_entry(shapes.len(), &value)?;
        drop(value);
        let length = entries.byte_offset();
        if shapes.is_empty() {
            // As many entries as the first one's length fits into the piece, and some more.
            let room = stop.unwrap_or(end).saturating_sub(start) / length.max(1);
            shapes.reserve(room + room / 8 + 1);
        }
        shapes.push(shape);
        at = skip_space(bytes, at + length);
        match bytes.get(at).copied()? {
            b',' => {
                at = skip_space(bytes, at + 1);
                match stop {
                    Some(stop) if at == stop => return Some(shapes),
                    Some(stop) if at > stop => return None,
                    _ => {}
                }
            }
            b']' if stop.is_none() && at == end => return Some(shapes),
            _ => return None,
        }
    }
}

/// One entry as a shape, `None` for an error.
fn read_entry(index: usize, value: &Value) -> Option<OneShape> {
    one_shape(index, value).ok()
}

/// The population of the shapes of the pieces, in order, when they are of one kind and one
/// dimension.
fn assemble(pieces: Vec<Vec<OneShape>>) -> Option<Population> {
    fn all<T>(
        pieces: Vec<Vec<OneShape>>,
        take: impl Fn(OneShape) -> Option<T>,
        dim: impl Fn(&T) -> usize,
    ) -> Option<Vec<T>> {
        let mut shapes = Vec::with_capacity(pieces.iter().map(Vec::len).sum());
        for shape in pieces.into_iter().flatten() {
            shapes.push(take(shape)?);
        }
        let first = dim(shapes.first()?);
        shapes.iter().all(|s| dim(s) == first).then_some(shapes)
    }
    Some(match pieces.first()?.first()? {
        OneShape::Curve(_) => Population::Curves(all(
            pieces,
            |s| match s {
                OneShape::Curve(c) => Some(c),
                _ => None,
            },
            |c| c.dim(),
        )?),
        OneShape::Closed(_) => Population::Closed(all(
            pieces,
            |s| match s {
                OneShape::Closed(c) => Some(c),
                _ => None,
            },
            |c| c.dim(),
        )?),
        OneShape::Surface(_) => Population::Surfaces(all(
            pieces,
            |s| match s {
                OneShape::Surface(c) => Some(c),
                _ => None,
            },
            |c| c.dim(),
        )?),
        OneShape::Points(_) => Population::Points(all(
            pieces,
            |s| match s {
                OneShape::Points(c) => Some(c),
                _ => None,
            },
            |c| c.dim(),
        )?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_population;

    fn curve(name: &str, y: f64) -> String {
        format!(
            r#"{{"type": "curve", "name": "{name}", "degree": 1, "knots": [0, 0, 1, 1],
                "control_points": [[0, {y}], [1, 0.5]]}}"#
        )
    }

    /// The population of the one-parse road.
    fn whole(text: &str) -> Population {
        let (value, duplicate) = crate::duplicates::parse(text).unwrap();
        assert!(duplicate.is_none());
        crate::population_from_json(&value).unwrap()
    }

    #[test]
    fn pieces_read_what_the_whole_document_reads() {
        let shapes: Vec<String> = (0..400)
            .map(|i| curve(&format!("c{i}"), i as f64))
            .collect();
        let text = format!("\n {{ \"shapes\" :\t[{}\r\n] }} \n", shapes.join(",\n "));
        // Cut anywhere: every guess is checked by the piece before it.
        let bytes = text.as_bytes();
        let first = text.find('[').unwrap() + 1;
        let end = text.rfind(']').unwrap();
        let expected = whole(&text);
        let failed = AtomicBool::new(false);
        for pieces in [1, 2, 3, 7, 50] {
            let mut starts = vec![skip_space(bytes, first)];
            for k in 1..pieces {
                let from = first + (end - first) * k / pieces;
                if let Some(cut) = guess_cut(bytes, from, end) {
                    if cut > *starts.last().unwrap() {
                        starts.push(cut);
                    }
                }
            }
            let shapes = (0..starts.len())
                .map(|k| piece(&text, starts[k], starts.get(k + 1).copied(), end, &failed).unwrap())
                .collect();
            assert_eq!(assemble(shapes).unwrap(), expected, "{pieces} pieces");
        }
        assert_eq!(population(&text).unwrap(), expected);
        assert_eq!(parse_population(&text).unwrap(), expected);
    }

    #[test]
    fn a_cut_guessed_inside_a_string_is_found_wrong() {
        let tricky = r#"{"type": "curve", "name": "a, {\"type\": 1}", "degree": 1,
            "knots": [0, 0, 1, 1], "control_points": [[0, 0], [1, 1]]}"#;
        let text = format!(
            r#"{{"shapes": [{}, {tricky}, {}]}}"#,
            curve("a", 0.0),
            curve("b", 1.0)
        );
        let bytes = text.as_bytes();
        let first = text.find('[').unwrap() + 1;
        let end = text.rfind(']').unwrap();
        let inside = text.find(", {\\\"type").unwrap();
        let cut = guess_cut(bytes, inside, end).unwrap();
        assert_eq!(&text[cut..cut + 2], "{\\");
        // The piece before the guess passes it by, the guessed piece does not read.
        let failed = AtomicBool::new(false);
        assert!(piece(&text, first, Some(cut), end, &failed).is_none());
        assert!(piece(&text, cut, None, end, &failed).is_none());
        assert_eq!(parse_population(&text).unwrap(), whole(&text));
    }

    #[test]
    fn anything_but_a_plain_valid_file_takes_the_other_road() {
        let a = curve("a", 0.0);
        let point = r#"{"type": "points", "points": [[0, 0], [1, 1]]}"#;
        let three_d = r#"{"type": "curve", "degree": 1, "knots": [0, 0, 1, 1],
            "control_points": [[0, 0, 0], [1, 1, 1]]}"#;
        let twice = r#"{"type": "curve", "degree": 1, "degree": 1, "knots": [0, 0, 1, 1],
            "control_points": [[0, 0], [1, 1]]}"#;
        for text in [
            r#"{"shapes": []}"#.to_owned(),
            format!(r#"{{"shapes": [{a}], "other": 1}}"#),
            format!(r#"{{"\u0073hapes": [{a}]}}"#),
            format!(r#"{{"shapes": [{a}, {point}]}}"#),
            format!(r#"{{"shapes": [{a}, {three_d}]}}"#),
            format!(r#"{{"shapes": [{a}, {twice}]}}"#),
            format!(r#"{{"shapes": [{a},]}}"#),
            format!(r#"{{"shapes": [{a}, 1]}}"#),
            format!(r#"{{"shapes": [{a}] x}}"#),
            format!(r#"{{"shapes": [{a}]}} x"#),
            format!(r#"{{"shapes": [{a}]"#),
            format!(r#"[{a}]"#),
        ] {
            assert!(population(&text).is_none(), "{text}");
        }
        // An escaped key is the same key: the other road reads it.
        let escaped = format!(r#"{{"\u0073hapes": [{a}]}}"#);
        assert_eq!(parse_population(&escaped).unwrap().len(), 1);
    }
}
