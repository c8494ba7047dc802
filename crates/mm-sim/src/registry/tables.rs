//! Top-level tables beyond the core scenario: a registration adds a table (`[ros2]`,
//! `[mujoco]`, …) with one configuration type that is the single source of its keys and
//! docs, parsed like every table (unknown keys are errors, with the file's line) and part of
//! the schema, and reachable from the parsed scenario by type:
//!
//! ```
//! use mm_sim::registry::{Registry, TableKind};
//!
//! /// `[logging]`: where a program of the user's writes its log.
//! #[derive(Debug, Clone, PartialEq, serde::Deserialize, schemars::JsonSchema)]
//! #[serde(deny_unknown_fields)]
//! struct Logging {
//!     /// Log file.
//!     file: String,
//! }
//!
//! struct LoggingTable;
//! impl TableKind for LoggingTable {
//!     const NAME: &'static str = "logging";
//!     type Config = Logging;
//! }
//!
//! let mut registry = Registry::builtin();
//! registry.add_table::<LoggingTable>();
//! # let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"),
//! #     "/../../scenarios/fig5_11_ellipse.toml")).unwrap();
//! let text = format!("{text}\n[logging]\nfile = \"run.log\"\n");
//! let s = mm_sim::scenario::parse_with(&registry, "x.toml", &text).unwrap();
//! assert_eq!(s.extensions.get::<LoggingTable>().unwrap().file, "run.log");
//! // Without the registration the table is an unknown key, as before.
//! assert!(mm_sim::scenario::parse("x.toml", &text).is_err());
//! ```
//!
//! The core [`Scenario`](crate::scenario::Scenario) struct never changes for an added
//! table: the parse hands the registered tables to their types and the rest to the struct.

use super::{with_current, Registry, SchemaFn};
use schemars::JsonSchema;
use serde::de::{DeserializeOwned, DeserializeSeed, IntoDeserializer, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::any::Any;
use std::fmt;
use std::marker::PhantomData;

/// A top-level table of a scenario file that a registration adds.
pub trait TableKind: 'static {
    /// The table's name (`"ros2"` for `[ros2]`).
    const NAME: &'static str;
    /// Its keys (`Deserialize` with `#[serde(deny_unknown_fields)]`, `JsonSchema`: its doc
    /// comments are the table's docs in the schema).
    type Config: DeserializeOwned
        + JsonSchema
        + Clone
        + PartialEq
        + fmt::Debug
        + Send
        + Sync
        + 'static;
}

trait DynTable: Send + Sync {
    fn name(&self) -> &'static str;
    fn clone_box(&self) -> Box<dyn DynTable>;
    fn eq_dyn(&self, other: &dyn DynTable) -> bool;
    fn debug(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result;
    fn as_any(&self) -> &dyn Any;
}

struct Table<T: TableKind> {
    config: T::Config,
    kind: PhantomData<fn() -> T>,
}

impl<T: TableKind> DynTable for Table<T> {
    fn name(&self) -> &'static str {
        T::NAME
    }
    fn clone_box(&self) -> Box<dyn DynTable> {
        Box::new(Table::<T> {
            config: self.config.clone(),
            kind: PhantomData,
        })
    }
    fn eq_dyn(&self, other: &dyn DynTable) -> bool {
        other
            .as_any()
            .downcast_ref::<Table<T>>()
            .is_some_and(|o| o.config == self.config)
    }
    fn debug(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}] {:?}", T::NAME, self.config)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// The registered tables a scenario file holds, by type ([`Extensions::get`]).
#[derive(Default)]
pub struct Extensions(Vec<Box<dyn DynTable>>);

impl Extensions {
    /// The configuration of the table `T`, if the file has it.
    pub fn get<T: TableKind>(&self) -> Option<&T::Config> {
        self.0
            .iter()
            .find_map(|t| t.as_any().downcast_ref::<Table<T>>())
            .map(|t| &t.config)
    }

    /// Sets the table `T` (replacing the one the file had).
    pub fn insert<T: TableKind>(&mut self, config: T::Config) {
        self.0.retain(|t| t.name() != T::NAME);
        self.0.push(Box::new(Table::<T> {
            config,
            kind: PhantomData,
        }));
    }

    /// The names of the tables held.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.0.iter().map(|t| t.name())
    }
}

impl Clone for Extensions {
    fn clone(&self) -> Self {
        Extensions(self.0.iter().map(|t| t.clone_box()).collect())
    }
}

impl PartialEq for Extensions {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len()
            && self
                .0
                .iter()
                .all(|t| other.0.iter().any(|o| o.eq_dyn(&**t)))
    }
}

impl fmt::Debug for Extensions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut l = f.debug_list();
        for t in &self.0 {
            l.entry(&format_args!("{}", DebugTable(&**t)));
        }
        l.finish()
    }
}

struct DebugTable<'a>(&'a dyn DynTable);

impl fmt::Display for DebugTable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.debug(f)
    }
}

type TableParse = fn(toml::Value) -> Result<Box<dyn DynTable>, toml::de::Error>;

/// One registered table.
#[derive(Clone)]
pub(crate) struct TableEntry {
    pub(crate) name: &'static str,
    parse: TableParse,
    pub(crate) schema: SchemaFn,
}

impl fmt::Debug for TableEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

fn parse_table<T: TableKind>(v: toml::Value) -> Result<Box<dyn DynTable>, toml::de::Error> {
    let config = T::Config::deserialize(v)?;
    Ok(Box::new(Table::<T> {
        config,
        kind: PhantomData,
    }))
}

impl Registry {
    /// Registers the top-level table `T` (replacing a table of the same name).
    pub fn add_table<T: TableKind>(&mut self) -> &mut Self {
        let entry = TableEntry {
            name: T::NAME,
            parse: parse_table::<T>,
            schema: <T::Config as JsonSchema>::json_schema,
        };
        match self.tables.iter_mut().find(|e| e.name == T::NAME) {
            Some(e) => *e = entry,
            None => self.tables.push(entry),
        }
        self
    }

    /// The names of the registered top-level tables.
    pub fn table_names(&self) -> Vec<&'static str> {
        self.tables.iter().map(|e| e.name).collect()
    }
}

/// A document (the scenario) deserialized with the registered tables of the parse's
/// registry split off into its [`Extensions`].
pub(crate) struct WithTables<S>(pub(crate) S, pub(crate) Extensions);

impl<'de, S: Deserialize<'de>> Deserialize<'de> for WithTables<S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(WithTablesVisitor(PhantomData))
    }
}

struct WithTablesVisitor<S>(PhantomData<S>);

impl<'de, S: Deserialize<'de>> Visitor<'de> for WithTablesVisitor<S> {
    type Value = WithTables<S>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a scenario table")
    }

    fn visit_map<M: MapAccess<'de>>(self, map: M) -> Result<WithTables<S>, M::Error> {
        let mut found = Extensions::default();
        let s = S::deserialize(serde::de::value::MapAccessDeserializer::new(Filtering {
            inner: map,
            found: &mut found,
        }))?;
        Ok(WithTables(s, found))
    }
}

/// The top-level keys with the registered tables taken out.
struct Filtering<'a, M> {
    inner: M,
    found: &'a mut Extensions,
}

struct TableSeed(TableParse);

impl<'de> DeserializeSeed<'de> for TableSeed {
    type Value = Box<dyn DynTable>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        use serde::de::Error;
        let v = toml::Value::deserialize(d)?;
        (self.0)(v).map_err(|e| D::Error::custom(e.message().trim()))
    }
}

impl<'de, M: MapAccess<'de>> MapAccess<'de> for Filtering<'_, M> {
    type Error = M::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, M::Error> {
        loop {
            let Some(key) = self.inner.next_key::<String>()? else {
                return Ok(None);
            };
            let parse = with_current(|r| r.tables.iter().find(|e| e.name == key).map(|e| e.parse));
            match parse {
                Some(parse) => {
                    let table = self.inner.next_value_seed(TableSeed(parse))?;
                    self.found.0.push(table);
                }
                None => {
                    let key: serde::de::value::StringDeserializer<M::Error> =
                        key.into_deserializer();
                    return seed.deserialize(key).map(Some);
                }
            }
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, M::Error> {
        self.inner.next_value_seed(seed)
    }
}
