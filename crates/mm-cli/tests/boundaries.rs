//! The simulator library stays free of command-line dependencies: clap and indicatif are
//! this crate's, not `mm-sim`'s (a program embedding the simulator, a Python extension or a
//! real-time node does not build them).

#[test]
fn the_simulator_library_depends_on_no_command_line_crate() {
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../mm-sim/Cargo.toml");
    let text = std::fs::read_to_string(manifest).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    let deps = doc["dependencies"].as_table().unwrap();
    for cli in ["clap", "indicatif"] {
        assert!(!deps.contains_key(cli), "mm-sim depends on {cli}");
    }
    // And this crate does (the check above would pass vacuously on a renamed table).
    let own: toml::Table = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"),
    )
    .unwrap()
    .parse()
    .unwrap();
    assert!(own["dependencies"].as_table().unwrap().contains_key("clap"));
}
