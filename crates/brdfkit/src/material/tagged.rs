//! Tagged objects: every description object names its kind in a `type` field. The objects are
//! read with a hand-written visitor rather than serde's internally tagged enums, which buffer
//! their content and so lose the position of an error: this way an error names the full path
//! of the field.

use serde::de::{self, Deserialize, Deserializer, MapAccess};

/// Checks the value of `type` against the known names, so that an unknown one is reported at
/// the `type` field itself.
pub(crate) struct TagSeed {
    pub(crate) variants: &'static [&'static str],
}

impl<'de> de::DeserializeSeed<'de> for TagSeed {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        let t = String::deserialize(d)?;
        if self.variants.contains(&t.as_str()) { Ok(t) } else { Err(de::Error::unknown_variant(&t, self.variants)) }
    }
}

/// The entries of a tagged object after its `type`: any entries that came before `type`
/// (buffered), then the rest of the live map.
pub(crate) struct TaggedRest<M> {
    pub(crate) before: std::vec::IntoIter<(String, serde_json::Value)>,
    pub(crate) pending: Option<(String, serde_json::Value)>,
    pub(crate) map: M,
}

impl<'de, M: MapAccess<'de>> MapAccess<'de> for TaggedRest<M> {
    type Error = M::Error;
    fn next_key_seed<K: de::DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, M::Error> {
        if let Some((k, v)) = self.before.next() {
            let key = seed.deserialize(de::value::StringDeserializer::<M::Error>::new(k.clone()))?;
            self.pending = Some((k, v));
            return Ok(Some(key));
        }
        self.map.next_key_seed(seed)
    }
    fn next_value_seed<V: de::DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, M::Error> {
        if let Some((k, v)) = self.pending.take() {
            return seed.deserialize(v).map_err(|e| de::Error::custom(format!("{k}: {e}")));
        }
        self.map.next_value_seed(seed)
    }
}

/// Read a tagged object: `dispatch` deserialises the variant named by `type` from the rest.
macro_rules! tagged_enum_deserialize {
    ($ty:ident, $what:literal, { $($tag:literal => $variant:ident($inner:ty)),* $(,)? }) => {
        impl<'de> ::serde::Deserialize<'de> for $ty {
            fn deserialize<D: ::serde::Deserializer<'de>>(d: D) -> Result<$ty, D::Error> {
                const VARIANTS: &[&str] = &[$($tag),*];
                struct V;
                impl<'de> ::serde::de::Visitor<'de> for V {
                    type Value = $ty;
                    fn expecting(&self, f: &mut ::std::fmt::Formatter) -> ::std::fmt::Result {
                        f.write_str(concat!($what, " object with a `type` field"))
                    }
                    fn visit_map<M: ::serde::de::MapAccess<'de>>(self, mut map: M) -> Result<$ty, M::Error> {
                        let mut before = Vec::new();
                        loop {
                            match map.next_key::<String>()? {
                                Some(k) if k == "type" => {
                                    let t = map.next_value_seed($crate::material::tagged::TagSeed { variants: VARIANTS })?;
                                    let rest = ::serde::de::value::MapAccessDeserializer::new($crate::material::tagged::TaggedRest {
                                        before: before.into_iter(),
                                        pending: None,
                                        map,
                                    });
                                    return match t.as_str() {
                                        $($tag => <$inner as ::serde::Deserialize>::deserialize(rest).map($ty::$variant),)*
                                        _ => Err(<M::Error as ::serde::de::Error>::unknown_variant(&t, VARIANTS)),
                                    };
                                }
                                Some(k) => {
                                    let v: serde_json::Value = map.next_value()?;
                                    before.push((k, v));
                                }
                                None => return Err(<M::Error as ::serde::de::Error>::missing_field("type")),
                            }
                        }
                    }
                }
                d.deserialize_map(V)
            }
        }
    };
}

pub(crate) use tagged_enum_deserialize;
