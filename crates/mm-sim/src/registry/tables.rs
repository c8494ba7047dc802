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
use crate::config::extensions::{boxed, DynTable};
pub use crate::config::extensions::{Extensions, TableKind, NO_EXTENSIONS};
use schemars::JsonSchema;
use serde::de::{DeserializeSeed, IntoDeserializer, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;
use std::marker::PhantomData;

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
    Ok(boxed::<T>(T::Config::deserialize(v)?))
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

    /// Registers the key `T::NAME` of the `[robot]` table with the value type `T::Config`
    /// (replacing a registered key of the same name): the parse hands it to its type
    /// ([`crate::models::RobotConfig::extensions`]), the schema lists it among `[robot]`'s
    /// keys, and without the registration it is an unknown key as before. A key of the core
    /// `[robot]` table (`file`, `ee`, …) cannot be registered: the core key wins.
    pub fn add_robot_key<T: TableKind>(&mut self) -> &mut Self {
        let entry = TableEntry {
            name: T::NAME,
            parse: parse_table::<T>,
            schema: <T::Config as JsonSchema>::json_schema,
        };
        match self.robot_keys.iter_mut().find(|e| e.name == T::NAME) {
            Some(e) => *e = entry,
            None => self.robot_keys.push(entry),
        }
        self
    }

    /// The names of the registered `[robot]` keys.
    pub fn robot_key_names(&self) -> Vec<&'static str> {
        self.robot_keys.iter().map(|e| e.name).collect()
    }
}

/// Which registered entries a [`WithTables`] parse splits off.
pub(crate) trait Registered {
    /// What is expected (for serde's messages).
    const WHAT: &'static str;
    /// The entries of `r`.
    fn entries(r: &Registry) -> &[TableEntry];
}

/// The registered top-level tables.
pub(crate) struct TopLevel;

impl Registered for TopLevel {
    const WHAT: &'static str = "a scenario table";
    fn entries(r: &Registry) -> &[TableEntry] {
        &r.tables
    }
}

/// The registered keys of `[robot]`.
pub(crate) struct RobotKeys;

impl Registered for RobotKeys {
    const WHAT: &'static str = "the [robot] table";
    fn entries(r: &Registry) -> &[TableEntry] {
        &r.robot_keys
    }
}

/// A table (the scenario, or `[robot]`: `W`) deserialized with the entries the parse's
/// registry registered for it split off into its [`Extensions`].
pub(crate) struct WithTables<S, W = TopLevel>(
    pub(crate) S,
    pub(crate) Extensions,
    pub(crate) PhantomData<W>,
);

impl<'de, S: Deserialize<'de>, W: Registered> Deserialize<'de> for WithTables<S, W> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(WithTablesVisitor(PhantomData))
    }
}

struct WithTablesVisitor<S, W>(PhantomData<(S, W)>);

impl<'de, S: Deserialize<'de>, W: Registered> Visitor<'de> for WithTablesVisitor<S, W> {
    type Value = WithTables<S, W>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(W::WHAT)
    }

    fn visit_map<M: MapAccess<'de>>(self, map: M) -> Result<WithTables<S, W>, M::Error> {
        let mut found = Extensions::default();
        let s = S::deserialize(serde::de::value::MapAccessDeserializer::new(Filtering {
            inner: map,
            found: &mut found,
            which: PhantomData::<W>,
        }))?;
        Ok(WithTables(s, found, PhantomData))
    }
}

/// The keys of a table with the registered entries taken out.
struct Filtering<'a, M, W> {
    inner: M,
    found: &'a mut Extensions,
    which: PhantomData<W>,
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

impl<'de, M: MapAccess<'de>, W: Registered> MapAccess<'de> for Filtering<'_, M, W> {
    type Error = M::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, M::Error> {
        loop {
            let Some(key) = self.inner.next_key::<String>()? else {
                return Ok(None);
            };
            let parse = with_current(|r| {
                W::entries(r)
                    .iter()
                    .find(|e| e.name == key)
                    .map(|e| e.parse)
            });
            match parse {
                Some(parse) => {
                    let table = self.inner.next_value_seed(TableSeed(parse))?;
                    self.found.push_parsed(table);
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
