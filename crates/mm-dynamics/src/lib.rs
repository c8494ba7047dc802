//! `mm-dynamics`: see the crate description.
