//! The open block registry: which `kind`s a scenario file may name in each block table, how
//! each kind's keys are parsed and how its block is built.
//!
//! A block kind is one [`BlockKind`] implementation (its `kind` name, one configuration type
//! that is the single source of its keys and defaults, and a build function returning the
//! boxed block) and one registration line, [`Registry::add`]. The shipped kinds register in
//! [`crate::blocks::register`] exactly as a user's kinds would register in theirs; no closed
//! enum decides which kinds exist. A later registration of a kind name replaces the earlier
//! one (a user may override a shipped kind).
//!
//! ```
//! use mm_sim::registry::{BlockKind, Built, ForceLawFamily, Registry};
//! use mm_sim::blocks::BuildCtx;
//! use mm_sim::scenario::ScenarioError;
//! use mm_sim::mm_core::na::Vector3;
//! use mm_sim::mm_core::{ForceLaw, MmError};
//!
//! /// `p_f = gain · (f_d − f)`: a proportional force law.
//! #[derive(Debug)]
//! struct Proportional(f64);
//! impl ForceLaw for Proportional {
//!     fn update(&mut self, _dt: f64, f_d: &Vector3<f64>, f: &Vector3<f64>,
//!               p_f: &mut Vector3<f64>) -> Result<(), MmError> {
//!         *p_f = (f_d - f) * self.0;
//!         Ok(())
//!     }
//!     fn reset(&mut self) {}
//! }
//!
//! /// The keys of `kind = "proportional"`.
//! #[derive(Debug, Clone, PartialEq, serde::Deserialize, schemars::JsonSchema)]
//! #[serde(deny_unknown_fields)]
//! struct ProportionalConfig {
//!     /// Gain, m/N.
//!     gain: f64,
//! }
//!
//! struct ProportionalKind;
//! impl BlockKind for ProportionalKind {
//!     type Family = ForceLawFamily;
//!     const KIND: &'static str = "proportional";
//!     type Config = ProportionalConfig;
//!     fn build(c: &ProportionalConfig, ctx: &BuildCtx<'_>, key: &str)
//!         -> Result<Built<ForceLawFamily>, ScenarioError> {
//!         if !(c.gain.is_finite() && c.gain >= 0.0) {
//!             return Err(ctx.invalid(&format!("{key}.gain"), "must be finite and >= 0"));
//!         }
//!         Ok(Built::new(Proportional(c.gain)))
//!     }
//! }
//!
//! let mut registry = Registry::builtin();
//! registry.add::<ProportionalKind>();
//! assert!(registry.kinds_of("controller.force_law").unwrap().contains(&"proportional"));
//! ```
//!
//! # Parsing with the file's line numbers
//! A scenario file is deserialized in one pass ([`crate::scenario::parse_with`]); each block
//! table is a [`BlockConfig`], whose `Deserialize` reads the table's `kind`, looks it up in
//! the registry of the parse and deserializes the rest of the table into that kind's
//! configuration. Errors inside a block table carry the table's position, which the
//! scenario errors move to the line of the offending key, as for every other table.
//!
//! Why a parse-scoped registry instead of a `DeserializeSeed` threaded through the scenario
//! types: a kind's configuration is a user's type with a derived `Deserialize`, and a nested
//! block inside it (`hybrid.inner`, a [`BlockConfig`] field) has to reach the registry
//! through that derive, which no seed can pass through. The registry is therefore set for
//! the duration of one parse call on the parsing thread (and removed when it returns, also
//! on a panic); it is an explicit value of the caller, never a global table that code
//! mutates. Without a parse in progress (a `BlockConfig` deserialized by other code) the
//! shipped kinds apply.

mod ctx;
pub mod families;
pub mod tables;

pub use families::{
    ComposerDeclared, ComposerFamily, ForceLawFamily, MotionDeclared, MotionFamily,
    ObserverDeclared, ObserverFamily, PlantDeclared, PlantFamily, PlantProvided, ResolverDeclared,
    ResolverFamily,
};
pub use tables::{Extensions, TableKind, NO_EXTENSIONS};

use crate::error::ScenarioError;
pub use ctx::BuildCtx;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer};
use std::any::Any;
use std::borrow::Cow;
use std::cell::RefCell;
use std::fmt;
use std::marker::PhantomData;

/// A family of blocks: the blocks that may fill one table of a scenario file (the
/// resolver, observer, force law, composer, motion controller or plant).
///
/// The families are fixed by the controller's structure (thesis Fig. 4.6); the kinds within
/// each are open.
pub trait Family: Sized + 'static {
    /// The dotted key of the family's table in a scenario file (`"controller.force_law"`).
    const KEY: &'static str;
    /// What a block of the family is: the trait object the build returns
    /// (`dyn ForceLaw + Send`).
    type Block: ?Sized;
    /// What a kind's configuration declares to the rest of the build before anything is
    /// built (e.g. a resolver's ρ limits, which the model's ρ map is built with).
    type Declared: Default + Clone + fmt::Debug;
    /// What a built block provides to the blocks built after it (e.g. a plant's velocity
    /// limits, the inverse-kinematics controller's defaults); `()` for most families.
    type Provided;
    /// The family's kinds in `registry`.
    fn kinds(registry: &Registry) -> &Kinds<Self>;
    /// The family's kinds in `registry`, mutably.
    fn kinds_mut(registry: &mut Registry) -> &mut Kinds<Self>;
}

/// A built block and what it provides to the rest of the build.
pub struct Built<F: Family> {
    /// The block.
    pub block: Box<F::Block>,
    /// What it provides (see [`Family::Provided`]).
    pub provided: F::Provided,
}

impl<F: Family<Provided = ()>> Built<F> {
    /// A built block that provides nothing further: `Built::new(my_law)` (boxed here).
    pub fn new(block: impl IntoBlock<F>) -> Self {
        Self {
            block: block.into_block(),
            provided: (),
        }
    }

    /// A built block, already boxed (e.g. one of several types chosen at run time).
    pub fn boxed(block: Box<F::Block>) -> Self {
        Self {
            block,
            provided: (),
        }
    }
}

/// A value that becomes the block of family `F`: every `T: ForceLaw + Send + 'static` for
/// the force laws, and so on for each family.
pub trait IntoBlock<F: Family> {
    /// The boxed block.
    fn into_block(self) -> Box<F::Block>;
}

impl<F: Family> fmt::Debug for Built<F>
where
    F::Provided: fmt::Debug,
{
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Built")
            .field("family", &F::KEY)
            .field("provided", &self.provided)
            .finish_non_exhaustive()
    }
}

/// One kind of block: its name in the family's table, its configuration and its build.
pub trait BlockKind: 'static {
    /// The family (the table) the kind belongs to.
    type Family: Family;
    /// The `kind = "…"` name (snake case by convention).
    const KIND: &'static str;
    /// The kind's keys: the single source of their names, types, defaults and docs.
    /// Derive `Deserialize` with `#[serde(deny_unknown_fields)]` so that a misspelt key is an
    /// error; the `kind` key itself is consumed by the registry.
    /// Derive `schemars::JsonSchema` too: its schema (with the doc comments as
    /// descriptions) is the kind's part of `mm-sim schema`.
    type Config: DeserializeOwned
        + JsonSchema
        + Clone
        + PartialEq
        + fmt::Debug
        + Send
        + Sync
        + 'static;

    /// The kind's description in the schema (and the docs tables rendered from it); empty:
    /// the doc comment of [`BlockKind::Config`] (for a kind whose configuration type is
    /// shared, e.g. one without keys, say here what the kind does).
    const DESCRIPTION: &'static str = "";

    /// What the configuration declares before anything is built (default: the family's
    /// default declaration).
    fn declare(_config: &Self::Config) -> <Self::Family as Family>::Declared {
        Default::default()
    }

    /// Builds the block; `key` is the dotted key of the table (`controller.force_law`, or
    /// `controller.force_law.inner` for a nested block), for messages.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming the dotted key of the rejected value.
    fn build(
        config: &Self::Config,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<Self::Family>, ScenarioError>;
}

/// The type-erased configuration of one block (see [`BlockConfig`]).
trait DynConfig<F: Family>: Send + Sync {
    fn kind(&self) -> &'static str;
    fn declare(&self) -> F::Declared;
    fn build(&self, ctx: &BuildCtx<'_>, key: &str) -> Result<Built<F>, ScenarioError>;
    fn clone_box(&self) -> Box<dyn DynConfig<F>>;
    fn eq_dyn(&self, other: &dyn DynConfig<F>) -> bool;
    fn debug(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result;
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

struct Config<K: BlockKind> {
    config: K::Config,
    kind: PhantomData<fn() -> K>,
}

impl<K: BlockKind> DynConfig<K::Family> for Config<K> {
    fn kind(&self) -> &'static str {
        K::KIND
    }
    fn declare(&self) -> <K::Family as Family>::Declared {
        K::declare(&self.config)
    }
    fn build(&self, ctx: &BuildCtx<'_>, key: &str) -> Result<Built<K::Family>, ScenarioError> {
        K::build(&self.config, ctx, key)
    }
    fn clone_box(&self) -> Box<dyn DynConfig<K::Family>> {
        Box::new(Config::<K> {
            config: self.config.clone(),
            kind: PhantomData,
        })
    }
    fn eq_dyn(&self, other: &dyn DynConfig<K::Family>) -> bool {
        other.kind() == K::KIND
            && other
                .as_any()
                .downcast_ref::<Config<K>>()
                .is_some_and(|o| o.config == self.config)
    }
    fn debug(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {:?}", K::KIND, self.config)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// The configuration of one block table of a scenario file: its kind and that kind's keys.
///
/// Deserializing reads `kind` and dispatches through the registry of the parse (see the
/// module docs); [`BlockConfig::build`] builds the block.
pub struct BlockConfig<F: Family>(Box<dyn DynConfig<F>>);

impl<F: Family> BlockConfig<F> {
    /// The configuration `config` of kind `K`.
    pub fn new<K: BlockKind<Family = F>>(config: K::Config) -> Self {
        BlockConfig(Box::new(Config::<K> {
            config,
            kind: PhantomData,
        }))
    }

    /// The `kind` name.
    pub fn kind(&self) -> &'static str {
        self.0.kind()
    }

    /// What the configuration declares before anything is built.
    pub fn declared(&self) -> F::Declared {
        self.0.declare()
    }

    /// Builds the block; `key` names the table in messages.
    ///
    /// # Errors
    /// The kind's [`ScenarioError`] naming the rejected key.
    pub fn build(&self, ctx: &BuildCtx<'_>, key: &str) -> Result<Built<F>, ScenarioError> {
        self.0.build(ctx, key)
    }

    /// The configuration if it is of kind `K`.
    pub fn config<K: BlockKind<Family = F>>(&self) -> Option<&K::Config> {
        self.0
            .as_any()
            .downcast_ref::<Config<K>>()
            .map(|c| &c.config)
    }

    /// The configuration, mutably, if it is of kind `K`.
    pub fn config_mut<K: BlockKind<Family = F>>(&mut self) -> Option<&mut K::Config> {
        self.0
            .as_any_mut()
            .downcast_mut::<Config<K>>()
            .map(|c| &mut c.config)
    }

    /// Whether the configuration is of kind `K`.
    pub fn is<K: BlockKind<Family = F>>(&self) -> bool {
        self.config::<K>().is_some()
    }
}

impl<F: Family> Clone for BlockConfig<F> {
    fn clone(&self) -> Self {
        BlockConfig(self.0.clone_box())
    }
}

impl<F: Family> PartialEq for BlockConfig<F> {
    fn eq(&self, other: &Self) -> bool {
        self.0.eq_dyn(&*other.0)
    }
}

impl<F: Family> fmt::Debug for BlockConfig<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.debug(f)
    }
}

type ParseFn<F> = fn(toml::Value) -> Result<BlockConfig<F>, toml::de::Error>;
pub(crate) type SchemaFn = fn(&mut SchemaGenerator) -> Schema;

/// One registered kind: its name, parse and schema.
struct Entry<F: Family> {
    kind: &'static str,
    parse: ParseFn<F>,
    schema: SchemaFn,
}

impl<F: Family> Clone for Entry<F> {
    fn clone(&self) -> Self {
        Self {
            kind: self.kind,
            parse: self.parse,
            schema: self.schema,
        }
    }
}

fn schema_of<K: BlockKind>(generator: &mut SchemaGenerator) -> Schema {
    let mut s = <K::Config as JsonSchema>::json_schema(generator);
    if !K::DESCRIPTION.is_empty() {
        s.ensure_object()
            .insert("description".into(), K::DESCRIPTION.into());
    }
    s
}

fn parse_as<K: BlockKind>(value: toml::Value) -> Result<BlockConfig<K::Family>, toml::de::Error> {
    let config = K::Config::deserialize(value)?;
    Ok(BlockConfig::new::<K>(config))
}

/// The kinds of one family, in registration order.
pub struct Kinds<F: Family> {
    entries: Vec<Entry<F>>,
}

impl<F: Family> Kinds<F> {
    fn empty() -> Self {
        Self {
            entries: Vec::new(),
        }
    }

    /// The kind names, in registration order.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.entries.iter().map(|e| e.kind)
    }

    fn find(&self, kind: &str) -> Option<ParseFn<F>> {
        self.entries
            .iter()
            .find(|e| e.kind == kind)
            .map(|e| e.parse)
    }
}

impl<F: Family> Clone for Kinds<F> {
    fn clone(&self) -> Self {
        Self {
            entries: self.entries.clone(),
        }
    }
}

impl<F: Family> fmt::Debug for Kinds<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}

/// The block kinds a scenario file may name, per family.
#[derive(Clone, Debug)]
pub struct Registry {
    pub(crate) resolver: Kinds<ResolverFamily>,
    pub(crate) observer: Kinds<ObserverFamily>,
    pub(crate) force_law: Kinds<ForceLawFamily>,
    pub(crate) composer: Kinds<ComposerFamily>,
    pub(crate) motion: Kinds<MotionFamily>,
    pub(crate) plant: Kinds<PlantFamily>,
    pub(crate) tables: Vec<tables::TableEntry>,
    pub(crate) robot_keys: Vec<tables::TableEntry>,
}

impl PartialEq for Registry {
    /// The same kind names in every family, in the same order.
    fn eq(&self, other: &Self) -> bool {
        Self::FAMILY_KEYS
            .iter()
            .all(|k| self.kinds_of(k) == other.kinds_of(k))
            && self.table_names() == other.table_names()
    }
}

impl Default for Registry {
    /// The shipped kinds ([`Registry::builtin`]).
    fn default() -> Self {
        Self::builtin()
    }
}

impl Registry {
    /// A registry without any kind.
    pub fn empty() -> Self {
        Self {
            resolver: Kinds::empty(),
            observer: Kinds::empty(),
            force_law: Kinds::empty(),
            composer: Kinds::empty(),
            motion: Kinds::empty(),
            plant: Kinds::empty(),
            tables: Vec::new(),
            robot_keys: Vec::new(),
        }
    }

    /// Registers the kind `K` (replacing a kind of the same name in its family).
    pub fn add<K: BlockKind>(&mut self) -> &mut Self {
        let kinds = <K::Family as Family>::kinds_mut(self);
        let entry = Entry {
            kind: K::KIND,
            parse: parse_as::<K>,
            schema: schema_of::<K>,
        };
        match kinds.entries.iter_mut().find(|e| e.kind == K::KIND) {
            Some(e) => *e = entry,
            None => kinds.entries.push(entry),
        }
        self
    }

    /// The kinds of family `F`, in registration order.
    pub fn kinds<F: Family>(&self) -> Vec<&'static str> {
        F::kinds(self).names().collect()
    }

    /// The kinds of the family whose table is `key` (`"controller.resolver"`, `"plant"`, …);
    /// `None` if no family has that table.
    pub fn kinds_of(&self, key: &str) -> Option<Vec<&'static str>> {
        Some(match key {
            ResolverFamily::KEY => self.kinds::<ResolverFamily>(),
            ObserverFamily::KEY => self.kinds::<ObserverFamily>(),
            ForceLawFamily::KEY => self.kinds::<ForceLawFamily>(),
            ComposerFamily::KEY => self.kinds::<ComposerFamily>(),
            MotionFamily::KEY => self.kinds::<MotionFamily>(),
            PlantFamily::KEY => self.kinds::<PlantFamily>(),
            _ => return None,
        })
    }

    /// The keys (besides `kind`) of `kind` in the family whose table is `key`, from the
    /// scenario schema (sorted); `None` if there is no such family or kind.
    pub fn keys_of(&self, key: &str, kind: &str) -> Option<Vec<String>> {
        let schema = self.scenario_schema();
        let branches = schema["$defs"][key]["allOf"].as_array()?;
        let then = branches
            .iter()
            .map(|b| &b["then"])
            .find(|t| t["properties"]["kind"]["const"] == kind)?;
        let mut keys: Vec<String> = then["properties"]
            .as_object()
            .map(|p| p.keys().filter(|k| *k != "kind").cloned().collect())
            .unwrap_or_default();
        keys.sort();
        Some(keys)
    }

    /// The table keys of the families.
    pub const FAMILY_KEYS: [&'static str; 6] = [
        ResolverFamily::KEY,
        ObserverFamily::KEY,
        ForceLawFamily::KEY,
        ComposerFamily::KEY,
        MotionFamily::KEY,
        PlantFamily::KEY,
    ];

    /// The JSON Schema (draft 2020-12) of the document type `S` (the scenario: see
    /// [`Registry::scenario_schema`]) read with this registry: its block tables the
    /// registered kinds, the registered tables added, every number within ±1e12.
    pub(crate) fn document_schema<S: JsonSchema>(&self) -> serde_json::Value {
        let bound = crate::config::limits::MAX_MAGNITUDE;
        let magnitude = schemars::transform::RecursiveTransform(move |s: &mut Schema| {
            let numeric = match s.get("type") {
                Some(serde_json::Value::String(t)) => t == "number" || t == "integer",
                Some(serde_json::Value::Array(ts)) => {
                    ts.iter().any(|t| t == "number" || t == "integer")
                }
                _ => false,
            };
            if numeric {
                if let Some(obj) = s.as_object_mut() {
                    obj.entry("minimum").or_insert(serde_json::json!(-bound));
                    obj.entry("maximum").or_insert(serde_json::json!(bound));
                }
            }
        });
        let mut generator = schemars::generate::SchemaSettings::draft2020_12()
            .for_deserialize()
            .with_transform(magnitude)
            .into_generator();
        let (mut schema, tables, robot_keys) = self.scope(|| {
            let mut of = |entries: &[tables::TableEntry]| -> Vec<(&str, Schema)> {
                entries
                    .iter()
                    .map(|t| (t.name, (t.schema)(&mut generator)))
                    .collect()
            };
            let tables = of(&self.tables);
            let robot_keys = of(&self.robot_keys);
            (generator.into_root_schema_for::<S>(), tables, robot_keys)
        });
        if let Some(props) = schema
            .as_object_mut()
            .and_then(|o| o.get_mut("properties"))
            .and_then(|p| p.as_object_mut())
        {
            for (name, s) in tables {
                props.insert(name.to_string(), s.to_value());
            }
        }
        // The registered [robot] keys join the properties of `[robot]`'s definition.
        if let Some(props) = schema
            .as_object_mut()
            .and_then(|o| o.get_mut("$defs"))
            .and_then(|d| d.get_mut("RobotConfig"))
            .and_then(|r| r.get_mut("properties"))
            .and_then(|p| p.as_object_mut())
        {
            for (name, s) in robot_keys {
                props.entry(name.to_string()).or_insert(s.to_value());
            }
        }
        if let Some(obj) = schema.as_object_mut() {
            obj.insert(
                "title".into(),
                serde_json::json!("mm scenario file (docs/scenarios.md)"),
            );
        }
        schema.to_value()
    }

    /// Runs `f` (a parse) with this registry as the parse's registry on this thread.
    pub(crate) fn scope<T>(&self, f: impl FnOnce() -> T) -> T {
        struct Pop;
        impl Drop for Pop {
            fn drop(&mut self) {
                PARSING.with(|p| {
                    p.borrow_mut().pop();
                });
            }
        }
        PARSING.with(|p| p.borrow_mut().push(self.clone()));
        let _pop = Pop;
        f()
    }
}

thread_local! {
    /// The registries of the parses in progress on this thread (innermost last).
    static PARSING: RefCell<Vec<Registry>> = const { RefCell::new(Vec::new()) };
}

static BUILTIN: std::sync::OnceLock<Registry> = std::sync::OnceLock::new();

/// `f` of the current parse's registry (the shipped kinds outside a parse).
fn with_current<T>(f: impl FnOnce(&Registry) -> T) -> T {
    PARSING.with(|p| {
        let stack = p.borrow();
        f(stack
            .last()
            .unwrap_or_else(|| BUILTIN.get_or_init(Registry::builtin)))
    })
}

/// The parse function of `kind` in family `F` of the current parse's registry, or the
/// message for an unknown kind.
fn lookup<F: Family>(kind: &str) -> Result<ParseFn<F>, String> {
    with_current(|reg| {
        F::kinds(reg).find(kind).ok_or_else(|| {
            let names: Vec<&str> = F::kinds(reg).names().collect();
            unknown_kind(kind, &names)
        })
    })
}

impl<F: Family> JsonSchema for BlockConfig<F> {
    // Not inlined: a definition per family, referenced where the table appears, so that a
    // nested block of the same family (`hybrid.inner`) refers back to it.
    fn inline_schema() -> bool {
        false
    }

    fn schema_name() -> Cow<'static, str> {
        Cow::Borrowed(F::KEY)
    }

    /// A table with a `kind` among the registered kinds of `F` (of the registry whose
    /// [`Registry::scenario_schema`] is being written), and for each kind its configuration's
    /// schema with `kind` as a constant property (`if kind = … then …`, so that a validator
    /// names the offending key inside the kind's table, not only "no kind matched").
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let kinds: Vec<(&'static str, SchemaFn)> = with_current(|reg| {
            F::kinds(reg)
                .entries
                .iter()
                .map(|e| (e.kind, e.schema))
                .collect()
        });
        let mut branches = Vec::with_capacity(kinds.len());
        for (kind, schema) in &kinds {
            let mut s = schema(generator);
            let obj = s.ensure_object();
            let props = obj
                .entry("properties")
                .or_insert_with(|| serde_json::Value::Object(Default::default()));
            if let Some(props) = props.as_object_mut() {
                props.insert("kind".into(), serde_json::json!({ "const": kind }));
            }
            let required = obj
                .entry("required")
                .or_insert_with(|| serde_json::Value::Array(Vec::new()));
            if let Some(r) = required.as_array_mut() {
                r.insert(0, serde_json::json!("kind"));
            }
            branches.push(serde_json::json!({
                "if": { "properties": { "kind": { "const": kind } }, "required": ["kind"] },
                "then": s,
            }));
        }
        let names: Vec<&str> = kinds.iter().map(|(k, _)| *k).collect();
        schemars::json_schema!({
            "type": "object",
            "description": format!("The block of `[{}]`: its `kind` and that kind's keys.", F::KEY),
            "required": ["kind"],
            "properties": { "kind": { "type": "string", "enum": names } },
            "allOf": branches,
        })
    }
}

/// `unknown kind `x`, expected one of `a`, `b`; did you mean `a`?`
fn unknown_kind(kind: &str, names: &[&str]) -> String {
    let list = names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut m = if names.is_empty() {
        format!("unknown kind `{kind}`: no kind is registered for this table")
    } else {
        format!("unknown kind `{kind}`, expected one of {list}")
    };
    if let Some(best) = mm_core::format::close_names(kind, names.iter().copied()).first() {
        m.push_str(&format!("; did you mean `{best}`?"));
    }
    m
}

impl<'de, F: Family> Deserialize<'de> for BlockConfig<F> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = toml::Table::deserialize(d)?;
        let kind = match table.remove("kind") {
            Some(toml::Value::String(k)) => k,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "`kind` must be a string, got {}",
                    other.type_str()
                )))
            }
            None => return Err(D::Error::missing_field("kind")),
        };
        let parse = lookup::<F>(&kind).map_err(D::Error::custom)?;
        parse(toml::Value::Table(table)).map_err(|e| D::Error::custom(e.message().trim()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_kind_is_suggested_only_when_close() {
        let names = ["analytic", "smooth", "qp"];
        assert!(unknown_kind("smoth", &names).ends_with("did you mean `smooth`?"));
        assert!(!unknown_kind("zzzzzzzz", &names).contains("did you mean"));
        let m = unknown_kind("anlytic", &names);
        assert_eq!(
            m,
            "unknown kind `anlytic`, expected one of `analytic`, `smooth`, `qp`; did you mean `analytic`?"
        );
    }

    #[test]
    fn every_family_of_the_builtin_registry_has_kinds() {
        let r = Registry::builtin();
        for key in Registry::FAMILY_KEYS {
            let kinds = r.kinds_of(key).unwrap();
            assert!(!kinds.is_empty(), "{key}");
            let mut sorted = kinds.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), kinds.len(), "{key}: duplicate kinds");
        }
        assert_eq!(r.kinds_of("controller.nothing"), None);
    }
}
