//! The proptest configuration of the fuzz suites (the dsl's and the workspace's `fuzz_props`, which
//! includes this file by path).

/// The proptest configuration of the fuzz suites: `cases` cases from a fixed seed, so that every run
/// (CI's included) tries the same inputs and a failure reproduces by running the test again; set
/// `PROPTEST_RNG_SEED` (a `u64`) to explore other inputs and `PROPTEST_CASES` for more of them
/// (`docs/reliability.md`). A failure prints its shrunk input.
pub fn fuzz_config(cases: u32) -> proptest::test_runner::Config {
    use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
    let env = Config::default();
    Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            env.cases
        } else {
            cases
        },
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            env.rng_seed
        } else {
            RngSeed::Fixed(0x5EED_5E11)
        },
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..env
    }
}
