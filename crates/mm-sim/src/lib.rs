//! `mm-sim`: see the crate description.
