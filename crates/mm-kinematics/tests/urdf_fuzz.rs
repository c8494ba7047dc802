//! Fuzzing the URDF loader with structured bad input: the shipped URDFs of `models/`,
//! mutated one attribute or one element at a time (bad numbers, wrong counts, huge and
//! tiny values, renamed, deleted and duplicated elements).
//!
//! Laws: the loader never panics; a rejected file gives one line that names the file, the
//! line and the element (for a bad number: the line of the element that carries the
//! attribute, and the attribute's name); an accepted model has unit joint axes and finite
//! world placements and frame Jacobians at q = 0, whose columns are those of unit screws
//! (revolute: ‖ω‖ = 1, prismatic: ‖v‖ = 1, zero for a joint that does not move the frame).
#![allow(non_snake_case)]

use mm_kinematics::tree::{
    fk, frame_jacobian, Data, FrameId, Joint, Model, UrdfError, UrdfProblem,
};
use proptest::prelude::*;
use std::ops::Range;

/// The shipped URDFs: (file name, text).
const MODELS: [(&str, &str); 4] = [
    ("planar3.urdf", include_str!("../models/planar3.urdf")),
    ("spatial6.urdf", include_str!("../models/spatial6.urdf")),
    (
        "ridgeback_ur10.urdf",
        include_str!("../models/ridgeback_ur10.urdf"),
    ),
    ("ur10.urdf", include_str!("../models/ur10.urdf")),
];

/// The source name the mutated text is loaded under.
const SOURCE: &str = "fuzz.urdf";

/// Attribute values that hold numbers.
const NUMERIC: [&str; 12] = [
    "xyz", "rpy", "value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "lower", "upper", "effort",
];

/// Replacement texts for an attribute value: non-numbers, non-finite, extreme and
/// degenerate numbers, wrong component counts.
const BAD_VALUES: [&str; 22] = [
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e400",
    "-1",
    "0",
    "1e-300",
    "5e-324",
    "abc",
    "",
    " ",
    "1,2,3",
    "1 2",
    "1 2 3 4",
    "0 0 0",
    "1e-300 1e-300 0",
    "NaN 0 0",
    "1 inf 0",
    "0x10",
    "1_000",
];

/// One attribute of the document: its element's byte range, its value's byte range, its
/// name and the element's tag.
#[derive(Debug, Clone)]
struct Attr {
    element: Range<usize>,
    value: Range<usize>,
    name: String,
    tag: String,
    /// The `name` of the `<joint>` the element belongs to, if any.
    joint: Option<String>,
}

/// Every attribute and every element (except `<robot>`) of `text`.
fn inventory(text: &str) -> (Vec<Attr>, Vec<Range<usize>>) {
    let doc = roxmltree::Document::parse(text).expect("shipped URDF parses");
    let mut attrs = Vec::new();
    let mut elements = Vec::new();
    for node in doc.descendants().filter(|n| n.is_element()) {
        if node.has_tag_name("robot") {
            continue;
        }
        elements.push(node.range());
        for a in node.attributes() {
            attrs.push(Attr {
                element: node.range(),
                value: a.range_value(),
                name: a.name().to_string(),
                tag: node.tag_name().name().to_string(),
                joint: node
                    .ancestors()
                    .find(|a| a.has_tag_name("joint"))
                    .and_then(|j| j.attribute("name"))
                    .map(str::to_string),
            });
        }
    }
    (attrs, elements)
}

/// 1-based line of byte `offset`.
fn line_of(text: &str, offset: usize) -> u32 {
    text[..offset].matches('\n').count() as u32 + 1
}

/// One mutation of a shipped URDF.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of attribute `attr` (index into the inventory) by `value`.
    Value { attr: usize, value: String },
    /// Remove one element (with its children).
    Delete { element: usize },
    /// Insert a copy of one element right after it (duplicate names, two parents, ...).
    Duplicate { element: usize },
    /// Replace a name-like attribute (`name`, `link`, `type`) by a given text.
    Rename { attr: usize, value: String },
}

/// A vector component: zero, tiny or large, below the magnitude (√f64::MAX ≈ 1.3e154)
/// whose square overflows.
fn component() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1.0..1.0, -1e150..1e150, (-1e-150..1e-150),]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let bad_value = prop_oneof![
        4 => prop::sample::select(BAD_VALUES.to_vec()).prop_map(str::to_string),
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
        1 => (component(), component(), component())
            .prop_map(|(a, b, c)| format!("{a:e} {b:e} {c:e}")),
    ];
    let name = prop_oneof![
        Just(String::new()),
        Just("x".repeat(300)),
        Just("world".to_string()),
        Just("base_link".to_string()),
        Just("tool0".to_string()),
        Just("floating".to_string()),
        Just("planar".to_string()),
        Just("fixed".to_string()),
        Just("continuous".to_string()),
        Just("&lt;odd&gt; &amp; \"".replace('"', "&quot;")),
        "[a-z_]{1,12}",
    ];
    prop_oneof![
        4 => (any::<usize>(), bad_value).prop_map(|(attr, value)| Mutation::Value { attr, value }),
        1 => any::<usize>().prop_map(|element| Mutation::Delete { element }),
        1 => any::<usize>().prop_map(|element| Mutation::Duplicate { element }),
        2 => (any::<usize>(), name).prop_map(|(attr, value)| Mutation::Rename { attr, value }),
    ]
}

/// What the mutation changed, for the error-message law.
enum Changed {
    /// A numeric attribute of the element at this line.
    Number {
        line: u32,
        attr: String,
        tag: String,
        /// The joint of an edited `<axis xyz>` and the text written.
        axis: Option<(String, String)>,
    },
    /// Anything else (structure, names).
    Structure,
}

/// Applies `m` to `text`: the mutated text and what changed (`None` if the mutation does
/// not apply to this file, e.g. no name-like attribute was picked).
fn apply(text: &str, m: &Mutation) -> (String, Changed) {
    let (attrs, elements) = inventory(text);
    let splice =
        |r: Range<usize>, with: &str| format!("{}{}{}", &text[..r.start], with, &text[r.end..]);
    match m {
        Mutation::Value { attr, value } => {
            let numeric: Vec<&Attr> = attrs
                .iter()
                .filter(|a| NUMERIC.contains(&a.name.as_str()) || a.name == "velocity")
                .collect();
            let a = numeric[*attr % numeric.len()];
            (
                splice(a.value.clone(), value),
                Changed::Number {
                    line: line_of(text, a.element.start),
                    attr: a.name.clone(),
                    tag: a.tag.clone(),
                    axis: (a.tag == "axis")
                        .then(|| a.joint.clone().map(|j| (j, value.clone())))
                        .flatten(),
                },
            )
        }
        Mutation::Delete { element } => {
            let r = elements[*element % elements.len()].clone();
            (splice(r, ""), Changed::Structure)
        }
        Mutation::Duplicate { element } => {
            let r = elements[*element % elements.len()].clone();
            let copy = text[r.clone()].to_string();
            (splice(r.end..r.end, &copy), Changed::Structure)
        }
        Mutation::Rename { attr, value } => {
            let names: Vec<&Attr> = attrs
                .iter()
                .filter(|a| matches!(a.name.as_str(), "name" | "link" | "type"))
                .collect();
            let a = names[*attr % names.len()];
            (splice(a.value.clone(), value), Changed::Structure)
        }
    }
}

/// The rejection law: one line naming the source, a line number and an element.
fn check_rejection(text: &str, e: &UrdfError, changed: &Changed) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(!msg.contains('\n'), "more than one line: {msg:?}");
    prop_assert!(msg.starts_with(&format!("{SOURCE}:")), "no file: {msg}");
    let line = e.line();
    prop_assert!(line.is_some(), "no line: {msg}");
    let line = line.unwrap_or(0);
    prop_assert!(
        line >= 1 && line as usize <= text.lines().count().max(1),
        "line {line} out of the file: {msg}"
    );
    if let UrdfError::Invalid { element, .. } = e {
        prop_assert!(element.starts_with('<'), "no element: {msg}");
        if let Changed::Number {
            line: at,
            attr,
            tag,
            ..
        } = changed
        {
            prop_assert_eq!(
                line,
                *at,
                "blames another line than the edited <{}>: {}",
                tag,
                msg
            );
            prop_assert!(
                element.contains(&format!("<{tag}")),
                "does not name <{tag}>: {msg}"
            );
            if let Some(UrdfProblem::BadNumber { attribute, .. }) = e.problem() {
                prop_assert_eq!(attribute, attr, "names another attribute: {}", msg);
            }
        }
    }
    Ok(())
}

/// The acceptance law: unit axes, finite placements, unit-screw Jacobian columns at q = 0.
fn check_accepted(model: &Model) -> Result<(), TestCaseError> {
    for (i, b) in model.bodies().iter().enumerate() {
        let n = b.joint().axis().norm();
        prop_assert!(
            (n - 1.0).abs() <= 1e-12,
            "joint {} (body {i}) axis {:?} has norm {n}",
            b.joint_name(),
            b.joint().axis()
        );
    }
    let mut data = Data::new(model);
    let q = vec![0.0; model.nq()];
    let placements = fk(model, &mut data, &q).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for (i, x) in placements.iter().enumerate() {
        prop_assert!(
            x.rotation
                .iter()
                .chain(x.translation.iter())
                .all(|v| v.is_finite()),
            "body {i} placement not finite: {x:?}"
        );
    }
    for f in 0..model.frames().len() {
        let frame = FrameId(f);
        let J = frame_jacobian(model, &mut data, &q, frame)
            .map_err(|e| TestCaseError::fail(e.to_string()))?
            .clone();
        prop_assert!(
            J.iter().all(|v| v.is_finite()),
            "frame {f} Jacobian not finite"
        );
        for (k, b) in model.bodies().iter().enumerate() {
            let col = J.column(b.idx_v());
            let lin = col.rows(0, 3).norm();
            let ang = col.rows(3, 3).norm();
            let moves = model
                .frame(frame)
                .body()
                .is_some_and(|fb| model.is_ancestor(k, fb));
            if !moves {
                prop_assert!(
                    lin == 0.0 && ang == 0.0,
                    "frame {f} column {k} of a joint that does not move it is non-zero"
                );
                continue;
            }
            match b.joint() {
                Joint::Revolute { .. } => prop_assert!(
                    (ang - 1.0).abs() <= 1e-9,
                    "frame {f} revolute column {k}: ‖ω‖ = {ang}, not 1"
                ),
                Joint::Prismatic { .. } => prop_assert!(
                    (lin - 1.0).abs() <= 1e-9 && ang == 0.0,
                    "frame {f} prismatic column {k}: ‖v‖ = {lin}, ‖ω‖ = {ang}, not (1, 0)"
                ),
                _ => {}
            }
        }
    }
    Ok(())
}

/// The axis law: an accepted `<axis xyz>` edit gives the written direction, normalised
/// (the oracle scales by the largest component first, so it cannot overflow).
fn check_axis(model: &Model, changed: &Changed) -> Result<(), TestCaseError> {
    let Changed::Number {
        axis: Some((joint, text)),
        ..
    } = changed
    else {
        return Ok(());
    };
    let Some(id) = model.find_joint(joint) else {
        return Ok(()); // a fixed joint: its axis is not used
    };
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|x| x.parse().expect("accepted axes are numbers"))
        .collect();
    let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let u: Vec<f64> = v.iter().map(|x| x / scale).collect();
    let n = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    let got = model.joint_body(id).joint().axis();
    for k in 0..3 {
        prop_assert!(
            (got[k] - u[k] / n).abs() <= 1e-12,
            "joint {joint}: axis {text:?} loaded as {got:?}, not the written direction"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// Mutated shipped URDFs are rejected with a message naming file, line and element, or
    /// load into a model with finite, unit-screw kinematics at q = 0.
    #[test]
    fn mutated_urdfs_are_rejected_by_name_or_give_finite_unit_screw_kinematics(
        which in 0..MODELS.len(),
        m in mutation(),
    ) {
        let (_, original) = MODELS[which];
        let (text, changed) = apply(original, &m);
        match Model::from_urdf_str(&text, SOURCE) {
            Ok(model) => {
                check_accepted(&model)?;
                check_axis(&model, &changed)?;
            }
            Err(e) => check_rejection(&text, &e, &changed)?,
        }
    }
}

#[test]
fn shipped_urdfs_satisfy_the_acceptance_law() {
    for (name, text) in MODELS {
        let model = Model::from_urdf_str(text, name).unwrap();
        check_accepted(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
