//! How many cases each fuzz target runs, and where its findings are kept.

use proptest::test_runner::{Config, FileFailurePersistence};

/// `ci` cases (the CI budget), times `SWARM_FUZZ_SCALE` when it is set;
/// `PROPTEST_CASES`, when set, gives every target that many instead.
/// Failures found are written beside the source file, as
/// `NAME.proptest-regressions`, to be committed.
pub fn cases(ci: u32) -> Config {
    let from_env = |name: &str| {
        std::env::var(name).ok().map(|v| {
            v.parse::<u32>()
                .unwrap_or_else(|_| panic!("{name}={v} is not a count"))
        })
    };
    let cases = match (from_env("PROPTEST_CASES"), from_env("SWARM_FUZZ_SCALE")) {
        (Some(cases), _) => cases,
        (None, Some(scale)) => ci.saturating_mul(scale),
        (None, None) => ci,
    };
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        // A failing case of a process-starting target is slow to shrink.
        max_shrink_iters: 200,
        ..Config::default()
    }
}
