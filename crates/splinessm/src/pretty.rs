//! Pretty JSON as `serde_json::to_writer_pretty` writes it (two spaces per level), with
//! fewer and larger writes: the line break, the comma and the indentation before a value
//! are one write, into a buffer of its own. Large files of numbers (a model's scores)
//! spend most of their writing time in those small writes.

use std::io::{self, Write};

use serde::Serialize;
use serde_json::ser::Formatter;

/// `",\n"` and then spaces: the bytes before an entry after the first, any entry a line
/// break and indentation from it.
const BREAKS: &[u8] = b",\n                                                                ";

/// The same bytes as `serde_json::ser::PrettyFormatter` with its default indentation.
#[derive(Default)]
struct Pretty {
    level: usize,
    has_value: bool,
}

impl Pretty {
    /// `,` (unless `first`), a line break and the indentation of the current level.
    fn line<W: ?Sized + Write>(&self, writer: &mut W, first: bool) -> io::Result<()> {
        let from = usize::from(first);
        let spaces = 2 * self.level;
        match BREAKS.get(from..2 + spaces) {
            Some(bytes) => writer.write_all(bytes),
            None => {
                writer.write_all(&BREAKS[from..2])?;
                for _ in 0..self.level {
                    writer.write_all(b"  ")?;
                }
                Ok(())
            }
        }
    }
}

impl Formatter for Pretty {
    fn begin_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level += 1;
        self.has_value = false;
        writer.write_all(b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level -= 1;
        if self.has_value {
            self.line(writer, true)?;
        }
        writer.write_all(b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.line(writer, first)
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level += 1;
        self.has_value = false;
        writer.write_all(b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.level -= 1;
        if self.has_value {
            self.line(writer, true)?;
        }
        writer.write_all(b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.line(writer, first)
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }
}

/// Writes `value` to `out` as `serde_json::to_writer_pretty` does, through a buffer of its
/// own (the small writes stay in it, `out` gets blocks of 64 KiB), and flushes it.
///
/// # Errors
/// The error of serializing `value` or of writing to `out`.
pub(crate) fn write<T: ?Sized + Serialize>(
    out: &mut impl Write,
    value: &T,
    end: &[u8],
) -> serde_json::Result<()> {
    let mut buffer = io::BufWriter::with_capacity(1 << 16, out);
    let mut ser = serde_json::Serializer::with_formatter(&mut buffer, Pretty::default());
    value.serialize(&mut ser)?;
    buffer.write_all(end).map_err(serde_json::Error::io)?;
    buffer.flush().map_err(serde_json::Error::io)
}

/// `value` as the bytes of `serde_json::to_vec_pretty`.
#[cfg(test)]
fn to_vec<T: ?Sized + Serialize>(value: &T) -> serde_json::Result<Vec<u8>> {
    let mut out = Vec::new();
    write(&mut out, value, b"")?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_bytes_of_serde_json_at_every_depth() {
        let mut deep = json!([1.5, -0.0, null]);
        for level in 0..40 {
            deep = json!({"a": deep, "b": [], "c": {}, "d": [level, {"e": "x"}], "n": f64::NAN});
        }
        for value in [
            json!(null),
            json!([]),
            json!({}),
            json!([[], {}, [[]], {"a": {}}]),
            json!({"z": 1, "a": [1e300, 5e-324, 0.1, -7], "m": "s\n\"", "t": true}),
            deep,
        ] {
            assert_eq!(
                String::from_utf8(to_vec(&value).unwrap()).unwrap(),
                serde_json::to_string_pretty(&value).unwrap()
            );
        }
    }
}
