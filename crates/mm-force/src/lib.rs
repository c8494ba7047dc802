//! `mm-force`: see the crate description.
