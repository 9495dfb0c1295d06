//! Parses JSON text into a `serde_json::Value` and finds a key that appears twice in one
//! object, in the same pass.
//!
//! `serde_json` keeps the last of two equal keys and says nothing, so a population file
//! with `"degree"` twice would be read with whichever came last. [`parse`] builds the value
//! as `serde_json::from_str` does (the same parser, the same errors, the same value) with a
//! visitor that also notes the first repeated key in the order of the text. The path of
//! the object that holds it is put together on the way back up: each container adds its
//! own step when the key was found inside the entry it just read, so that reading a
//! document with no repeated key costs no more than building its value.

use std::fmt;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};

/// One step of a JSON path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Step {
    Key(String),
    Index(usize),
}

/// The first key given twice in one object: the path of that object and the key.
pub(crate) type Duplicate = (Vec<Step>, String);

/// The first repeated key while it is being read; its path, from the object that holds it
/// up, grows as the containers above return.
struct Found {
    up: Vec<Step>,
    key: String,
}

/// The value of `text` exactly as `serde_json::from_str::<Value>` reads it (and its error
/// where it fails), with the first key that appears twice in one object of it, if any.
///
/// # Errors
/// The error of `serde_json::from_str::<Value>(text)`.
pub(crate) fn parse(text: &str) -> Result<(Value, Option<Duplicate>), serde_json::Error> {
    let Checked { value, duplicate } = serde_json::from_str(text)?;
    Ok((value, duplicate))
}

/// A JSON value and the first key given twice in one of its objects: deserializing it
/// reads what `serde_json::Value` reads, from any `serde_json` deserializer.
pub(crate) struct Checked {
    pub(crate) value: Value,
    pub(crate) duplicate: Option<Duplicate>,
}

impl<'de> de::Deserialize<'de> for Checked {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut found = None;
        let value = Build { found: &mut found }.deserialize(d)?;
        let duplicate = found.map(|Found { mut up, key }| {
            up.reverse();
            (up, key)
        });
        Ok(Self { value, duplicate })
    }
}

/// Builds one value; notes the first repeated key in `found`.
struct Build<'a> {
    found: &'a mut Option<Found>,
}

impl Build<'_> {
    /// Reads one entry with `read`; when the repeated key was found inside it, adds `step`
    /// (the entry's place in this container) to its path.
    fn entry<T, E>(
        &mut self,
        step: impl FnOnce() -> Step,
        read: impl FnOnce(Build<'_>) -> Result<T, E>,
    ) -> Result<T, E> {
        let before = self.found.is_some();
        let out = read(Build {
            found: &mut *self.found,
        })?;
        if !before {
            if let Some(found) = self.found.as_mut() {
                found.up.push(step());
            }
        }
        Ok(out)
    }
}

impl<'de> DeserializeSeed<'de> for Build<'_> {
    type Value = Value;

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Build<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any valid JSON value")
    }

    fn visit_bool<E>(self, value: bool) -> Result<Value, E> {
        Ok(Value::Bool(value))
    }

    fn visit_i64<E>(self, value: i64) -> Result<Value, E> {
        Ok(Value::Number(value.into()))
    }

    fn visit_u64<E>(self, value: u64) -> Result<Value, E> {
        Ok(Value::Number(value.into()))
    }

    fn visit_f64<E>(self, value: f64) -> Result<Value, E> {
        Ok(Number::from_f64(value).map_or(Value::Null, Value::Number))
    }

    fn visit_str<E>(self, value: &str) -> Result<Value, E> {
        Ok(Value::String(value.to_owned()))
    }

    fn visit_string<E>(self, value: String) -> Result<Value, E> {
        Ok(Value::String(value))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(mut self, mut seq: A) -> Result<Value, A::Error> {
        let mut values = Vec::with_capacity(seq.size_hint().unwrap_or(0));
        loop {
            let index = values.len();
            let next = self.entry(|| Step::Index(index), |seed| seq.next_element_seed(seed))?;
            match next {
                Some(value) => values.push(value),
                None => return Ok(Value::Array(values)),
            }
        }
    }

    fn visit_map<A: MapAccess<'de>>(mut self, mut map: A) -> Result<Value, A::Error> {
        let mut values = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if self.found.is_none() && values.contains_key(&key) {
                *self.found = Some(Found {
                    up: Vec::new(),
                    key: key.clone(),
                });
            }
            let value = self.entry(|| Step::Key(key.clone()), |seed| map.next_value_seed(seed))?;
            values.insert(key, value);
        }
        Ok(Value::Object(values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first repeated key of `text` and the path of its object.
    fn first_duplicate(text: &str) -> Option<Duplicate> {
        let (value, found) = parse(text).unwrap();
        assert_eq!(value, serde_json::from_str::<Value>(text).unwrap());
        found
    }

    #[test]
    fn finds_the_first_repeated_key_and_its_object() {
        assert_eq!(
            first_duplicate(r#"{"a": [1, {"b": 2}], "c": {"b": 3}}"#),
            None
        );
        let (path, key) =
            first_duplicate(r#"{"shapes": [{"x": 1}, {"y": [1], "degree": 2, "degree": 3}]}"#)
                .unwrap();
        assert_eq!(key, "degree");
        assert_eq!(path, [Step::Key("shapes".into()), Step::Index(1)]);
        let (path, key) = first_duplicate(r#"{"shapes": [], "shapes": []}"#).unwrap();
        assert_eq!((path.len(), key.as_str()), (0, "shapes"));
        // Escapes spell the same key.
        let (_, key) = first_duplicate(r#"{"a": 1, "\u0061": 2}"#).unwrap();
        assert_eq!(key, "a");
        // The first in the text, wherever later ones are; inside a repeated key's value.
        let (path, key) =
            first_duplicate(r#"{"s": [0, [1, {"k": {"x": 1, "x": 2}}]], "t": {"y": 1, "y": 2}}"#)
                .unwrap();
        assert_eq!(key, "x");
        assert_eq!(
            path,
            [
                Step::Key("s".into()),
                Step::Index(1),
                Step::Index(1),
                Step::Key("k".into())
            ]
        );
        let (path, key) =
            first_duplicate(r#"{"a": {"b": 1, "a": {"c": 1, "c": 2}, "b": 2}}"#).unwrap();
        assert_eq!(key, "c");
        assert_eq!(path, [Step::Key("a".into()), Step::Key("a".into())]);
    }

    #[test]
    fn values_and_errors_are_those_of_serde_json() {
        for text in [
            r#"{"a": [1, -2, 3.5, 1e300, -0.0, 18446744073709551615, -9223372036854775808]}"#,
            r#"[null, true, false, "s\u00e9\n", {}, [], {"": {"": []}}]"#,
            r#"  {"x": 0.1, "y": 2.2250738585072014e-308, "z": 5e-324}  "#,
            r#""only a string""#,
        ] {
            let (value, found) = parse(text).unwrap();
            assert_eq!(
                value,
                serde_json::from_str::<Value>(text).unwrap(),
                "{text}"
            );
            assert!(found.is_none());
        }
        for text in [
            r#"{"a": 1,}"#,
            r#"{"a": 1} x"#,
            r#"{"a": NaN}"#,
            r#"{"a": 1e999}"#,
            r#"{"a": [1, 2"#,
            r#"{"a": 1, "a": [1, 2}"#,
            &format!("{}1{}", "[".repeat(200), "]".repeat(200)),
            "",
        ] {
            let ours = parse(text).unwrap_err();
            let theirs = serde_json::from_str::<Value>(text).unwrap_err();
            assert_eq!(ours.to_string(), theirs.to_string(), "{text}");
            assert_eq!(
                (ours.line(), ours.column(), ours.classify()),
                (theirs.line(), theirs.column(), theirs.classify())
            );
        }
    }
}
