//! Flat TOML tables whose keys are declared by plug-ins (friction models, output writers):
//! each plug-in's file declares its parameter struct with its keys and defaults, a registry
//! lists the plug-ins, and the table accepts exactly the keys they declare, in one flat table
//! so that a sweep can switch plug-ins with every plug-in's settings in one file.

use serde::de::{Deserializer, Error as _};
use serde::ser::{SerializeMap, Serializer};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::marker::PhantomData;

/// A bad value of one key of a plug-in table: the key and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyProblem {
    /// The key (`zeta`, `cohesion_cutoff`, ...).
    pub key: String,
    /// What is wrong and what was expected.
    pub message: String,
}

/// The keys one kind of table may hold.
pub trait KeyRegistry: 'static {
    /// Every key, in the order the table is written.
    fn keys() -> Vec<&'static str>;
    /// The keys that have a default, with it (an optional key has none).
    fn defaults() -> Vec<(&'static str, toml::Value)>;
    /// Whether `value` has the type `key` takes (the plug-ins that declare the key read it);
    /// `Err` says what was expected. Ranges are checked later, against the whole scenario.
    fn check_value(_key: &str, _value: &toml::Value) -> Result<(), String> {
        Ok(())
    }
}

/// The keys and values of a flat table being deserialised, in the file's order: each key
/// checked against `keys` and each value by `check` while the deserialiser is at it, so that
/// an error carries the key's path and the value's place in the file (`friction.mu_static`,
/// line 12), not only the table's.
pub fn deserialize_flat<'de, D: Deserializer<'de>>(
    d: D,
    keys: &[&str],
    check: fn(&str, &toml::Value) -> Result<(), String>,
) -> Result<Vec<(String, toml::Value)>, D::Error> {
    struct Value<'k> {
        key: &'k str,
        check: fn(&str, &toml::Value) -> Result<(), String>,
    }
    impl<'de> serde::de::DeserializeSeed<'de> for Value<'_> {
        type Value = toml::Value;
        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<toml::Value, D::Error> {
            let v = toml::Value::deserialize(d)?;
            (self.check)(self.key, &v).map_err(D::Error::custom)?;
            Ok(v)
        }
    }
    struct Flat<'k> {
        keys: &'k [&'k str],
        check: fn(&str, &toml::Value) -> Result<(), String>,
    }
    impl<'de> serde::de::Visitor<'de> for Flat<'_> {
        type Value = Vec<(String, toml::Value)>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out: Vec<(String, toml::Value)> = Vec::new();
            while let Some(key) = map.next_key::<String>()? {
                if !self.keys.contains(&key.as_str()) {
                    return Err(A::Error::custom(format!(
                        "unknown field `{key}`, expected one of {}",
                        self.keys.join(", ")
                    )));
                }
                let value = map.next_value_seed(Value { key: &key, check: self.check })?;
                out.push((key, value));
            }
            Ok(out)
        }
    }
    d.deserialize_map(Flat { keys, check })
}

/// A plug-in's parameters: a serde struct whose fields are its TOML keys.
pub trait PluginParams: Serialize + DeserializeOwned + Default + Clone + PartialEq + std::fmt::Debug {
    /// The TOML keys: the struct's serde field names (renames applied), in field order,
    /// read from its `Deserialize` impl, so they are never a hand copy that can drift.
    fn keys() -> &'static [&'static str] {
        serde_fields::<Self>()
    }
}

/// The field names a serde struct's `Deserialize` impl asks for: a deserializer that records
/// the `fields` of `deserialize_struct` and then stops the deserialization.
pub fn serde_fields<T: DeserializeOwned>() -> &'static [&'static str] {
    struct Probe<'a>(&'a mut &'static [&'static str]);
    impl<'de> Deserializer<'de> for Probe<'_> {
        type Error = serde::de::value::Error;
        fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(Self::Error::custom("not a struct"))
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            _visitor: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(Self::Error::custom("fields read"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
            option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
            ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}

/// A plug-in's keys with the values of `params`, as TOML values (an unset optional key is
/// left out).
pub(crate) fn values_of<P: PluginParams>(params: &P) -> Vec<(&'static str, toml::Value)> {
    let table = toml::Table::try_from(params.clone()).expect("plug-in parameters serialise to a table");
    P::keys().iter().filter_map(|&k| table.get(k).map(|v| (k, v.clone()))).collect()
}

/// The keys of several plug-ins, each once, in order.
pub(crate) fn union(lists: impl IntoIterator<Item = &'static [&'static str]>) -> Vec<&'static str> {
    let mut keys = Vec::new();
    for list in lists {
        for &k in list {
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
    }
    keys
}

/// A plug-in's parameters read from a table's values (only its own keys; missing keys take
/// their defaults), or the first bad key and what is wrong with it.
pub(crate) fn read_params<P: PluginParams>(values: &[(String, toml::Value)]) -> Result<P, (String, String)> {
    let own: toml::Table = values.iter().filter(|(k, _)| P::keys().contains(&k.as_str())).cloned().collect();
    serde_path_to_error::deserialize::<_, P>(toml::Value::Table(own))
        .map_err(|e| (e.path().to_string(), e.inner().to_string()))
}

/// A table of registered keys and their values, in the registry's order. A full table holds
/// every key; a partial one (a cylinder's own friction) only those given.
pub struct KeyTable<R: KeyRegistry> {
    entries: Vec<(String, toml::Value)>,
    registry: PhantomData<R>,
}

impl<R: KeyRegistry> KeyTable<R> {
    /// A table with no key.
    pub fn empty() -> Self {
        Self { entries: Vec::new(), registry: PhantomData }
    }

    /// Every key at its default.
    pub fn full_default() -> Self {
        let mut t = Self::empty();
        for (k, v) in R::defaults() {
            if t.get(k).is_none() {
                t.set(k, v).expect("a default is for a registered key");
            }
        }
        t
    }

    /// A table of these keys and values (each key once, the last value wins); `Err` names a
    /// key the registry does not hold.
    pub fn from_entries(values: &[(String, toml::Value)]) -> Result<Self, String> {
        let mut t = Self::empty();
        for (k, v) in values {
            t.set(k, v.clone())?;
        }
        Ok(t)
    }

    /// The keys and values, in order.
    pub fn entries(&self) -> &[(String, toml::Value)] {
        &self.entries
    }

    /// The value of `key`, if the table holds it.
    pub fn get(&self, key: &str) -> Option<&toml::Value> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The value of a numeric key (an integer reads as a number too).
    pub fn number(&self, key: &str) -> Option<f64> {
        self.get(key).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    }

    /// Sets one registered key (kept in the registry's order).
    pub fn set(&mut self, key: &str, value: toml::Value) -> Result<(), String> {
        let order = R::keys();
        let rank = |k: &str| order.iter().position(|o| *o == k);
        let Some(mine) = rank(key) else {
            return Err(format!("unknown field `{key}`, expected one of {}", order.join(", ")));
        };
        match self.entries.iter_mut().find(|(k, _)| k == key) {
            Some(entry) => entry.1 = value,
            None => {
                let at = self
                    .entries
                    .iter()
                    .position(|(k, _)| rank(k).is_some_and(|r| r > mine))
                    .unwrap_or(self.entries.len());
                self.entries.insert(at, (key.to_string(), value));
            }
        }
        Ok(())
    }

    /// This table's keys put over `base`.
    pub fn over(&self, base: &Self) -> Self {
        let mut t = base.clone();
        for (k, v) in &self.entries {
            t.set(k, v.clone()).expect("a table only holds registered keys");
        }
        t
    }

    /// This table with every missing key at its default.
    pub fn filled(&self) -> Self {
        self.over(&Self::full_default())
    }
}

impl<R: KeyRegistry> Clone for KeyTable<R> {
    fn clone(&self) -> Self {
        Self { entries: self.entries.clone(), registry: PhantomData }
    }
}

impl<R: KeyRegistry> PartialEq for KeyTable<R> {
    fn eq(&self, other: &Self) -> bool {
        self.entries == other.entries
    }
}

impl<R: KeyRegistry> std::fmt::Debug for KeyTable<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map().entries(self.entries.iter().map(|(k, v)| (k, v))).finish()
    }
}

impl<R: KeyRegistry> Default for KeyTable<R> {
    fn default() -> Self {
        Self::full_default()
    }
}

impl<R: KeyRegistry> Serialize for KeyTable<R> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.entries.len()))?;
        for (k, v) in &self.entries {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de, R: KeyRegistry> Deserialize<'de> for KeyTable<R> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut t = Self::empty();
        for (k, v) in deserialize_flat(d, &R::keys(), R::check_value)? {
            t.set(&k, v).map_err(D::Error::custom)?;
        }
        Ok(t)
    }
}
