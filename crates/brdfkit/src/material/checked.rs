//! Reading a description's text into a value tree, with the limits every reader applies: a
//! duplicate key is an error naming the key (JSON's last-wins would silently drop a value; TOML
//! refuses duplicates by itself), and a tree has at most [`MAX_VALUES`] values, so that the
//! memory a description takes is bounded by far less than its size cap allows.

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};
use std::cell::Cell;
use std::fmt;

/// The most values (numbers, strings, objects, arrays) a description may hold. The largest
/// description of the schema, a mix of 64 Lafortune materials of 64 lobes each, holds about
/// 40,000.
pub const MAX_VALUES: usize = 1 << 20;

/// Parse JSON text into a value tree under the limits above.
pub fn json_value(text: &str) -> Result<Value, serde_json::Error> {
    let budget = Cell::new(MAX_VALUES);
    let mut d = serde_json::Deserializer::from_str(text);
    let v = Checked { budget: &budget }.deserialize(&mut d)?;
    d.end()?;
    Ok(v)
}

/// Count a TOML value tree against [`MAX_VALUES`].
pub fn toml_within_limits(v: &toml::Value) -> bool {
    fn count(v: &toml::Value, left: &mut usize) -> bool {
        if *left == 0 {
            return false;
        }
        *left -= 1;
        match v {
            toml::Value::Table(t) => t.values().all(|v| count(v, left)),
            toml::Value::Array(a) => a.iter().all(|v| count(v, left)),
            _ => true,
        }
    }
    let mut left = MAX_VALUES;
    count(v, &mut left)
}

struct Checked<'a> {
    budget: &'a Cell<usize>,
}

impl Checked<'_> {
    fn take<E: de::Error>(&self) -> Result<(), E> {
        match self.budget.get() {
            0 => Err(E::custom(format!("more than {MAX_VALUES} values: no description holds that many"))),
            n => {
                self.budget.set(n - 1);
                Ok(())
            }
        }
    }
}

impl<'de> DeserializeSeed<'de> for Checked<'_> {
    type Value = Value;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Checked<'_> {
    type Value = Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<Value, E> {
        self.take()?;
        Ok(Value::Bool(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Value, E> {
        self.take()?;
        Ok(Value::Number(v.into()))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Value, E> {
        self.take()?;
        Ok(Value::Number(v.into()))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        self.take()?;
        // JSON text cannot spell a non-finite number; serde_json reads an overflow as an error.
        Ok(Number::from_f64(v).map(Value::Number).unwrap_or(Value::Null))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Value, E> {
        self.take()?;
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E: de::Error>(self, v: String) -> Result<Value, E> {
        self.take()?;
        Ok(Value::String(v))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Value, E> {
        self.take()?;
        Ok(Value::Null)
    }
    fn visit_none<E: de::Error>(self) -> Result<Value, E> {
        self.visit_unit()
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        self.take()?;
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(Checked { budget: self.budget })? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        self.take()?;
        let mut out = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if out.contains_key(&k) {
                return Err(de::Error::custom(format!(
                    "duplicate key `{}` (each key may appear once in an object)",
                    crate::text::excerpt(&k)
                )));
            }
            let v = map.next_value_seed(Checked { budget: self.budget })?;
            out.insert(k, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_are_refused_by_name() {
        let e = json_value(r#"{"type":"lambertian","reflectance":0.5,"reflectance":0.9}"#).unwrap_err().to_string();
        assert!(e.contains("duplicate key `reflectance`"), "{e}");
        let e = json_value(r#"{"type":"lambertian","type":"ward"}"#).unwrap_err().to_string();
        assert!(e.contains("duplicate key `type`"), "{e}");
        assert!(json_value(r#"{"a":{"x":1},"b":{"x":1}}"#).is_ok(), "the same key in two objects is fine");
    }

    #[test]
    fn trees_are_bounded() {
        let big = format!("[{}0]", "0,".repeat(MAX_VALUES));
        let e = json_value(&big).unwrap_err().to_string();
        assert!(e.contains("no description holds that many"), "{e}");
        let ok = format!("[{}0]", "0,".repeat(1000));
        assert_eq!(json_value(&ok).unwrap().as_array().unwrap().len(), 1001);
    }
}
