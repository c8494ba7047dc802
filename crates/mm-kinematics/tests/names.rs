//! Looking frames and joints up by name: errors that carry the missing name and close
//! candidates, and views sharing one model through `Arc`.

use mm_core::{ArmTaskKind, BaseCoordinates, MmError};
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::tree::{FrameId, JointId, ModelError, TreeKinematics};
use mm_kinematics::MobileTree;
use std::sync::Arc;

const BASE: BaseCoordinates = BaseCoordinates {
    x: Some(0),
    y: Some(1),
    theta: Some(2),
};

#[test]
fn every_frame_and_joint_is_found_by_its_own_name() {
    let m = ridgeback_ur10();
    for (i, f) in m.frames().iter().enumerate() {
        assert_eq!(m.frame_id(f.name()), Ok(FrameId(i)));
        assert_eq!(m.find_frame(f.name()), Some(FrameId(i)));
    }
    for (i, b) in m.bodies().iter().enumerate() {
        assert_eq!(m.joint_id(b.joint_name()), Ok(JointId(i)));
        assert_eq!(m.find_joint(b.joint_name()), Some(JointId(i)));
        assert_eq!(m.joint_body(JointId(i)).idx_v(), b.idx_v());
    }
}

#[test]
fn unknown_frame_error_names_the_model_the_link_and_close_candidates() {
    let m = ur10();
    assert_eq!(m.find_frame("tool"), None);
    let e = m.frame_id("tool").unwrap_err();
    let ModelError::UnknownFrame {
        model,
        file,
        name,
        candidates,
    } = &e
    else {
        panic!("expected UnknownFrame, got {e:?}");
    };
    assert_eq!((model.as_str(), name.as_str()), ("ur10", "tool"));
    assert_eq!(file, "models/ur10.urdf");
    assert_eq!(candidates, &["tool0"]);
    let msg = e.to_string();
    assert!(msg.starts_with("models/ur10.urdf: "), "{msg}");
    assert!(msg.contains("`tool`") && msg.contains("`tool0`"), "{msg}");
    // Far from every link: no candidates, no hint.
    let e = m.frame_id("gripper_camera").unwrap_err();
    assert!(matches!(&e, ModelError::UnknownFrame { candidates, .. } if candidates.is_empty()));
    assert!(!e.to_string().contains("did you mean"), "{e}");
}

#[test]
fn unknown_joint_error_lists_the_movable_joints_close_to_the_name() {
    let m = ridgeback_ur10();
    // A link name is not a joint name.
    assert_eq!(m.find_joint("tool0"), None);
    let e = m.joint_id("wrist_4_joint").unwrap_err();
    let ModelError::UnknownJoint { candidates, .. } = &e else {
        panic!("expected UnknownJoint, got {e:?}");
    };
    assert_eq!(
        candidates,
        &["wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    let e = MobileTree::base_coordinates_of(&m, Some("base_x"), None, None).unwrap_err();
    assert!(
        matches!(&e, ModelError::UnknownJoint { name, candidates, .. }
            if name == "base_x" && candidates[0] == "base_x_joint"),
        "{e:?}"
    );
}

#[test]
fn constructors_by_name_report_the_missing_link() {
    let e = TreeKinematics::with_ee_name(ur10(), "tool_0").unwrap_err();
    assert!(e.to_string().contains("`tool_0`"), "{e}");
    assert!(matches!(
        MmError::from(e),
        MmError::InvalidParameter { name: "frame", .. }
    ));
    let e = MobileTree::new(
        ridgeback_ur10(),
        "tool0",
        "arm_base",
        BASE,
        ArmTaskKind::Pose,
    )
    .unwrap_err();
    assert!(
        matches!(&e, ModelError::UnknownFrame { name, candidates, .. }
            if name == "arm_base" && candidates.contains(&"arm_base_link".to_string())),
        "{e:?}"
    );
}

#[test]
fn a_mount_that_moves_with_the_arm_is_reported_with_the_joint() {
    let e = MobileTree::new(
        ridgeback_ur10(),
        "tool0",
        "upper_arm_link",
        BASE,
        ArmTaskKind::Pose,
    )
    .unwrap_err();
    assert_eq!(
        e,
        ModelError::MountMovesWithArm {
            file: "models/ridgeback_ur10.urdf".into(),
            mount: "upper_arm_link".into(),
            joint: "shoulder_lift_joint".into(),
        }
    );
    let e = MobileTree::new(
        ridgeback_ur10(),
        "tool0",
        "arm_base_link",
        BASE,
        ArmTaskKind::Position,
    )
    .unwrap_err();
    assert!(
        matches!(e, ModelError::Invalid(MmError::DimensionMismatch { .. })),
        "{e:?}"
    );
}

#[test]
fn views_built_from_one_arc_share_the_model() {
    let model = Arc::new(ridgeback_ur10());
    let ee = model.frame_id("tool0").unwrap();
    let a = TreeKinematics::new(Arc::clone(&model), ee).unwrap();
    let b = TreeKinematics::with_ee_name(Arc::clone(&model), "wrist_3_link").unwrap();
    let m = MobileTree::new(
        Arc::clone(&model),
        "tool0",
        "arm_base_link",
        BASE,
        ArmTaskKind::Pose,
    )
    .unwrap();
    let c = a.clone();
    for view in [
        a.shared_model(),
        b.shared_model(),
        m.shared_model(),
        c.shared_model(),
    ] {
        assert!(Arc::ptr_eq(view, &model));
    }
    assert_eq!(Arc::strong_count(&model), 5);
    // A model passed by value gets its own Arc.
    let own = TreeKinematics::with_default_ee(ridgeback_ur10()).unwrap();
    assert!(!Arc::ptr_eq(own.shared_model(), &model));
    assert_eq!(own.model(), &*model);
}
