//! `scripts/results.py`: RESULTS.md's Table 2 is what the binary gives, and
//! the check finds a cell edited by hand, on a small document of its own.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::Duration;

use crate::campaigns::campaign_tag;
use crate::harness::*;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `python3 scripts/results.py ARGS --swarm SWARM` to its end.
fn results_py(args: &[&str]) -> Output {
    let mut c = command("python3");
    c.arg(repo().join("scripts/results.py"))
        .args(args)
        .args(["--swarm", SWARM]);
    wait_with_deadline(spawn(c), Duration::from_secs(900))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Every campaign the script ran left nothing behind (each announces its
/// domain tag on stderr).
fn assert_campaigns_clean(o: &Output) {
    let text = stderr(o);
    let mut tags = 0;
    for (at, _) in text.match_indices("domain tag ") {
        assert_clean(&campaign_tag(&text[at..]));
        tags += 1;
    }
    assert!(tags > 0, "no campaign ran: {text}");
}

/// The one table CI checks: 600 lockstep runs of N = 10, every cell but
/// m(Tc) equal to RESULTS.md's. A change that moves results fails here;
/// `scripts/results.py table2` (and the others, README "Results:
/// RESULTS.md") then regenerates the document.
#[test]
fn results_md_table2_is_what_the_binary_gives() {
    let _machine = machine_lock();
    let doc = repo().join("RESULTS.md");
    let out = results_py(&["--check", "table2", "--doc", doc.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "RESULTS.md's Table 2 differs from the binary's (regenerate it with \
         scripts/results.py table2):\n{}{}",
        stdout(&out),
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("table2: every cell of its 3 rows equals the document's"),
        "{}",
        stdout(&out)
    );
    assert_campaigns_clean(&out);
}

const TINY_CAMPAIGN: &str = "name = \"tiny\"\nruns = 4\nseed = 1\n\
    [base]\nrobots = 5\nmax_time_s = 60.0\n\
    [grid]\n\"controller.kind\" = [\"P\", \"R\"]\n";

const BEFORE: &str = "# Tiny results\n\nProse before, kept as written.\n\n\
    <!-- results:tiny begin campaign=tiny.toml -->\n";
const AFTER: &str = "<!-- results:tiny end -->\n\nProse after, kept too.\n";

/// The cells of the tiny table's row of controller `kind`.
fn row_of(doc: &str, kind: &str) -> Vec<String> {
    let line = doc
        .lines()
        .find(|l| l.starts_with(&format!("| {kind} |")))
        .unwrap_or_else(|| panic!("no row {kind} in:\n{doc}"));
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_owned())
        .collect()
}

/// The document with one cell of row `kind` replaced.
fn edited(doc: &str, kind: &str, column: usize, value: &str) -> String {
    let mut cells = row_of(doc, kind);
    let old = format!("| {} |", cells.join(" | "));
    cells[column] = value.to_owned();
    doc.replace(&old, &format!("| {} |", cells.join(" | ")))
}

#[test]
fn a_cell_edited_by_hand_fails_the_check_naming_it_and_both_values() {
    let dir = TempDir::new("results");
    std::fs::write(dir.path().join("tiny.toml"), TINY_CAMPAIGN).unwrap();
    let path = dir.path().join("TINY.md");
    let doc_arg = path.to_str().unwrap();
    std::fs::write(&path, format!("{BEFORE}{AFTER}")).unwrap();

    let made = results_py(&["tiny", "--doc", doc_arg]);
    assert!(made.status.success(), "{}", stderr(&made));
    assert_campaigns_clean(&made);
    let doc = std::fs::read_to_string(&path).unwrap();
    assert!(doc.starts_with(BEFORE) && doc.ends_with(AFTER), "{doc}");
    assert!(
        doc.contains(
            "| controller.kind | runs | failed | m(S) [95 % CI] | m(Tr) s [95 % CI] | m(Tc) s |"
        ),
        "{doc}"
    );
    assert_eq!(row_of(&doc, "P")[1], "4", "{doc}");
    assert!(doc.contains("`swarm campaign tiny.toml` (8 runs)"), "{doc}");

    let check = |text: &str| {
        std::fs::write(&path, text).unwrap();
        let out = results_py(&["--check", "tiny", "--doc", doc_arg]);
        assert_campaigns_clean(&out);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            text,
            "the check wrote the document"
        );
        out
    };
    let same = check(&doc);
    assert!(same.status.success(), "{}{}", stdout(&same), stderr(&same));
    assert!(
        stdout(&same).contains("tiny: every cell of its 2 rows equals the document's"),
        "{}",
        stdout(&same)
    );

    // m(Tc), wall-clock time, is not compared.
    let wall = check(&edited(&doc, "R", 5, "9.999"));
    assert!(wall.status.success(), "{}{}", stdout(&wall), stderr(&wall));

    let tr = row_of(&doc, "P")[4].clone();
    let out = check(&edited(&doc, "P", 4, "1.5 [1.0, 2.0]"));
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}{}",
        stdout(&out),
        stderr(&out)
    );
    let expected = format!(
        "tiny, row controller.kind = P, column 5 'm(Tr) s [95 % CI]': \
         the document has '1.5 [1.0, 2.0]', the binary gives '{tr}'"
    );
    assert!(
        stdout(&out).contains(&expected),
        "{expected}\nnot in:\n{}",
        stdout(&out)
    );
    assert_eq!(
        stdout(&out).matches(", column ").count(),
        1,
        "{}",
        stdout(&out)
    );
}

#[test]
fn realtime_checks_unknown_blocks_and_bad_markers_are_refused_with_exit_2() {
    let dir = TempDir::new("results");
    let realtime = "name = \"rt\"\nruns = 2\n[base]\nrobots = 5\nclock.mode = \"realtime\"\n\
                    [grid]\n\"controller.kind\" = [\"P\"]\n";
    std::fs::write(dir.path().join("rt.toml"), realtime).unwrap();
    let path = dir.path().join("RT.md");
    let doc = path.to_str().unwrap();
    let write = |text: &str| std::fs::write(&path, text).unwrap();
    let refused = |args: &[&str], needle: &str| {
        let out = results_py(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}{}",
            stdout(&out),
            stderr(&out)
        );
        assert!(
            stderr(&out).contains(needle),
            "{args:?}: {needle:?} not in {}",
            stderr(&out)
        );
    };

    write("<!-- results:rt begin campaign=rt.toml -->\n<!-- results:rt end -->\n");
    refused(
        &["--check", "rt", "--doc", doc],
        "rt: realtime, so not checkable",
    );
    // Unnamed, a realtime block is skipped, saying why, and nothing runs.
    let all = results_py(&["--check", "--doc", doc]);
    assert!(all.status.success(), "{}", stderr(&all));
    assert!(
        stdout(&all).contains("rt: not checked: it runs on the wall clock"),
        "{}",
        stdout(&all)
    );
    assert!(!stderr(&all).contains("domain tag"), "{}", stderr(&all));
    refused(&["--check", "nope", "--doc", doc], "no block named nope");

    write("<!-- results:rt begin campaign=rt.toml speed=fast -->\n<!-- results:rt end -->\n");
    refused(&["--check", "--doc", doc], "block 'rt': unknown speed=fast");
    write("<!-- results:rt begin campaign=rt.toml runs=0 -->\n<!-- results:rt end -->\n");
    refused(&["--doc", doc], "runs=0 is not a whole number above 0");
    write("<!-- results:rt begin campaign=rt.toml -->\n");
    refused(&["--doc", doc], "block 'rt' has no end marker");
    write("<!-- results:d begin derive=magic -->\n<!-- results:d end -->\n");
    refused(&["--doc", doc], "derive=magic is unknown");
}
