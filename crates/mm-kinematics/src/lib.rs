//! `mm-kinematics`: see the crate description.
