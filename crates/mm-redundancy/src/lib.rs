//! `mm-redundancy`: see the crate description.
