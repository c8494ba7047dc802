//! The property tests of the workspace are deterministic: `.cargo/config.toml` fixes
//! proptest's seed for every `cargo` command in the repository, so the README's test command
//! passes or fails by the code, never by the draw (`scripts/test_random_seed.sh` is the
//! developers' random run).

#[test]
fn proptest_seed_is_fixed_by_the_repository_config() {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .expect("PROPTEST_RNG_SEED is set (.cargo/config.toml, or the random-seed script)");
    assert!(
        seed.trim().parse::<u64>().is_ok(),
        "PROPTEST_RNG_SEED = {seed:?} is not a u64: proptest would ignore it and draw at random"
    );
}
