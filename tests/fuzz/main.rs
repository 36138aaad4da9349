//! Fuzzing on stable Rust: garbage, structured and byte by byte, given to
//! every parser and reader of `swarm` — scenarios and `--set`, campaign
//! files, runs.jsonl and shard folders to `--resume` and `merge`, MCAP
//! files to replay, run and campaign folders to plot — and a robot that
//! writes arbitrary bits into every field of its commands. Nothing may
//! panic or hang, and every refusal must name its input.
//!
//! Library functions are called in-process where they exist (fast, many
//! cases); the real binary runs a few cases end to end. Case counts are
//! sized for CI (about a minute in release, see `budget.rs`);
//! `SWARM_FUZZ_SCALE=K` runs K times as many (scripts/fuzz.sh). Failures
//! proptest finds are kept in `tests/fuzz/*.proptest-regressions` and
//! replayed first on every run; seed inputs are the repository's
//! scenarios and fixtures, and `tests/fuzz/seeds/`.

mod agent;
mod budget;
mod campaigns;
mod garbage;
#[path = "../e2e/harness.rs"]
#[allow(dead_code)]
mod harness;
mod made;
mod plots;
mod recordings;
mod records;
mod scenarios;
mod steering;
