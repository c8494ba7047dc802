//! [`Extensions`]: the values of registered tables (`[ros2]`, `[mujoco]`, …) and registered
//! `[robot]` keys, held by type. A [`TableKind`] names one and is the single source of its
//! keys ([`crate::registry::Registry::add_table`], `add_robot_key`); the parse fills them.

use schemars::JsonSchema;
use serde::de::DeserializeOwned;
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

pub(crate) trait DynTable: Send + Sync {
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

/// The registered tables a scenario file holds (or the registered keys of its `[robot]`
/// table), by type ([`Extensions::get`]).
#[derive(Default)]
pub struct Extensions(Vec<Box<dyn DynTable>>);

/// An empty [`Extensions`] (a scenario without `[robot]` has no robot keys).
pub static NO_EXTENSIONS: Extensions = Extensions(Vec::new());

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

    pub(crate) fn push_parsed(&mut self, table: Box<dyn DynTable>) {
        self.0.push(table);
    }
}

/// `config` of the table `T`, type-erased (for the parse).
pub(crate) fn boxed<T: TableKind>(config: T::Config) -> Box<dyn DynTable> {
    Box::new(Table::<T> {
        config,
        kind: PhantomData,
    })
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
