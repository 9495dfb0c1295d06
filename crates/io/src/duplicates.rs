//! Finds a key that appears twice in one JSON object.
//!
//! `serde_json` keeps the last of two equal keys and says nothing, so a population file
//! with `"degree"` twice would be read with whichever came last. This module walks the
//! text once more (after it parsed) with a serde visitor that remembers the keys of every
//! open object and the JSON path to it, and stops at the first repeated key.

use std::collections::HashSet;
use std::fmt;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};

/// One step of a JSON path.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Step {
    Key(String),
    Index(usize),
}

/// The first key that appears twice in one object of `text` (valid JSON), with the path of
/// that object, or `None`.
pub(crate) fn first_duplicate(text: &str) -> Option<(Vec<Step>, String)> {
    let mut found = None;
    let mut path = Vec::new();
    let mut de = serde_json::Deserializer::from_str(text);
    // Deep documents were refused by the parse before (the same recursion limit).
    let _ = Walk {
        path: &mut path,
        found: &mut found,
    }
    .deserialize(&mut de);
    found
}

/// Walks one value at `path`; sets `found` and fails at the first repeated key.
struct Walk<'a> {
    path: &'a mut Vec<Step>,
    found: &'a mut Option<(Vec<Step>, String)>,
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut index = 0;
        loop {
            self.path.push(Step::Index(index));
            let more = seq.next_element_seed(Walk {
                path: &mut *self.path,
                found: &mut *self.found,
            })?;
            self.path.pop();
            if more.is_none() {
                return Ok(());
            }
            index += 1;
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                *self.found = Some((self.path.clone(), key));
                return Err(de::Error::custom("duplicate key"));
            }
            self.path.push(Step::Key(key));
            map.next_value_seed(Walk {
                path: &mut *self.path,
                found: &mut *self.found,
            })?;
            self.path.pop();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
