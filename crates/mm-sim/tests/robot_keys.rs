//! Keys of `[robot]` added by a registration (`Registry::add_robot_key`): parsed into the
//! robot's `extensions` by type, listed in the schema among `[robot]`'s keys, handed to the
//! block builders (`BuildCtx::robot_keys`); unknown without the registration, as before.

use mm_sim::registry::{Registry, TableKind};
use mm_sim::scenario::{self, ScenarioError};
use std::path::Path;

/// A user's `[robot] drive = "..."` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
enum Drive {
    /// Omnidirectional.
    Omni,
    /// Differential drive.
    DiffDrive,
}

struct DriveKey;
impl TableKind for DriveKey {
    const NAME: &'static str = "drive";
    type Config = Drive;
}

fn urdf_scenario() -> (String, std::path::PathBuf) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/blocks/urdf_file.toml");
    (std::fs::read_to_string(&path).unwrap(), path)
}

/// `text` with `line` added right after the `[robot]` header.
fn with_robot_line(text: &str, line: &str) -> String {
    text.replacen("[robot]\n", &format!("[robot]\n{line}\n"), 1)
}

fn registry() -> Registry {
    let mut r = Registry::builtin();
    r.add_robot_key::<DriveKey>();
    r
}

#[test]
fn a_registered_robot_key_is_parsed_by_type_beside_the_core_keys() {
    let (text, _) = urdf_scenario();
    let text = with_robot_line(&text, "drive = \"diff_drive\"");
    let s = scenario::parse_with(&registry(), "x.toml", &text).unwrap();
    let robot = s.robot.as_ref().unwrap();
    assert_eq!(robot.extensions.get::<DriveKey>(), Some(&Drive::DiffDrive));
    // The core keys are read as before.
    let plain = scenario::parse("x.toml", &urdf_scenario().0).unwrap();
    let mut core = robot.clone();
    core.extensions = Default::default();
    assert_eq!(&core, plain.robot.as_ref().unwrap());
    assert_eq!(registry().robot_key_names(), ["drive"]);
}

#[test]
fn without_the_registration_the_key_is_unknown_and_a_bad_value_names_its_line() {
    let (text, _) = urdf_scenario();
    let text = with_robot_line(&text, "drive = \"diff_drive\"");
    let line = text.lines().position(|l| l.starts_with("drive")).unwrap() + 1;
    match scenario::parse("x.toml", &text).unwrap_err() {
        ScenarioError::Parse {
            line: l, message, ..
        } => {
            assert_eq!(l, line, "{message}");
            assert!(message.contains("drive"), "{message}");
        }
        e => panic!("expected a parse error, got {e}"),
    }
    let bad = with_robot_line(&urdf_scenario().0, "drive = \"tracks\"");
    match scenario::parse_with(&registry(), "x.toml", &bad).unwrap_err() {
        ScenarioError::Parse {
            line: l, message, ..
        } => {
            assert_eq!(l, line, "{message}");
            assert!(message.contains("diff_drive"), "{message}");
        }
        e => panic!("expected a parse error, got {e}"),
    }
    // An unknown key stays an error with the registration too.
    let unknown = with_robot_line(&urdf_scenario().0, "drivee = \"omni\"");
    assert!(scenario::parse_with(&registry(), "x.toml", &unknown).is_err());
}

#[test]
fn the_schema_lists_the_registered_robot_key_and_checks_its_values() {
    let schema = registry().scenario_schema();
    let props = &schema["$defs"]["RobotConfig"]["properties"];
    assert!(props.get("drive").is_some(), "{props}");
    assert!(props.get("ee").is_some(), "the core keys stay: {props}");
    assert!(
        Registry::builtin().scenario_schema()["$defs"]["RobotConfig"]["properties"]
            .get("drive")
            .is_none()
    );
    let v = jsonschema::validator_for(&schema).unwrap();
    let json = |text: &str| {
        let t: toml::Value = toml::from_str(text).unwrap();
        serde_json::to_value(t).unwrap()
    };
    let (text, _) = urdf_scenario();
    assert!(v.is_valid(&json(&with_robot_line(&text, "drive = \"omni\""))));
    assert!(!v.is_valid(&json(&with_robot_line(&text, "drive = \"tracks\""))));
}

/// A test force law (zero offset) whose kind refuses to build on a differential drive:
/// it reads the robot key at build time, as a plug-in would.
#[derive(Debug)]
struct ZeroOffset;

impl mm_sim::mm_core::ForceLaw for ZeroOffset {
    fn update(
        &mut self,
        _dt: f64,
        _f_desired: &mm_sim::mm_core::na::Vector3<f64>,
        _f_measured: &mm_sim::mm_core::na::Vector3<f64>,
        p_f: &mut mm_sim::mm_core::na::Vector3<f64>,
    ) -> Result<(), mm_sim::mm_core::MmError> {
        *p_f = mm_sim::mm_core::na::Vector3::zeros();
        Ok(())
    }
    fn reset(&mut self) {}
}

/// `kind = "needs_omni"` (no keys).
#[derive(Debug, Clone, PartialEq, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct NeedsOmniConfig {}

struct NeedsOmni;

impl mm_sim::registry::BlockKind for NeedsOmni {
    type Family = mm_sim::registry::ForceLawFamily;
    const KIND: &'static str = "needs_omni";
    type Config = NeedsOmniConfig;
    fn build(
        _c: &NeedsOmniConfig,
        ctx: &mm_sim::registry::BuildCtx<'_>,
        _key: &str,
    ) -> Result<mm_sim::registry::Built<mm_sim::registry::ForceLawFamily>, ScenarioError> {
        match ctx.robot_keys.get::<DriveKey>() {
            Some(Drive::DiffDrive) => {
                Err(ctx.invalid("robot.drive", "needs an omnidirectional base"))
            }
            _ => Ok(mm_sim::registry::Built::new(ZeroOffset)),
        }
    }
}

#[test]
fn the_block_builders_get_the_robot_keys() {
    let (text, path) = urdf_scenario();
    let mut r = registry();
    r.add::<NeedsOmni>();
    let build = |drive: &str| {
        let text = with_robot_line(&text, &format!("drive = \"{drive}\""))
            + "\n[controller.force_law]\nkind = \"needs_omni\"\n";
        let s = scenario::parse_with(&r, &path.display().to_string(), &text).unwrap();
        let loaded = scenario::LoadedScenario {
            path: path.clone(),
            scenario: s,
            source: None,
            registry: r.clone(),
        };
        mm_sim::run::Simulation::build(&loaded).map(|_| ())
    };
    build("omni").unwrap_or_else(|e| panic!("{e}"));
    let e = build("diff_drive").unwrap_err().to_string();
    assert!(
        e.contains("robot.drive: needs an omnidirectional base"),
        "{e}"
    );
}
