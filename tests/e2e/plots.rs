//! `swarm plot`: the figures of a real run and of a real campaign.

use std::path::Path;

use crate::harness::*;

fn check_figures(files: &[String]) {
    assert!(!files.is_empty());
    for f in files {
        let bytes = std::fs::read(f).unwrap();
        assert!(bytes.len() > 1000, "{f} is too small to be a figure");
        if f.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        } else {
            assert!(f.ends_with(".svg"), "{f}");
            let text = String::from_utf8(bytes).unwrap();
            roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{f}: {e}"));
        }
    }
}

fn plot(args: &[&str]) -> std::process::Output {
    command(SWARM).arg("plot").args(args).output().unwrap()
}

#[test]
fn a_run_and_a_campaign_are_drawn_as_svg_and_png() {
    let run = TempDir::new("plot");
    let figure1 = scenario_path("figure1.toml");
    let r = run_swarm(
        "plot",
        &[
            "run",
            figure1.to_str().unwrap(),
            "--out",
            run.path().to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let out = plot(&[run.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let files: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect();
    for name in [
        "figure2-trajectories",
        "figure3-final-positions",
        "figure4-final-ranges",
        "scene",
        "connectivity",
    ] {
        for ext in ["svg", "png"] {
            assert!(
                Path::new(&format!("{}/{name}.{ext}", run.path().display())).exists(),
                "{name}.{ext}"
            );
        }
    }
    check_figures(&files);

    let campaign = TempDir::new("plot");
    let c = command(SWARM)
        .args([
            "campaign",
            fixture_path("two-n-campaign.toml").to_str().unwrap(),
            "--runs",
            "2",
            "--out",
        ])
        .arg(campaign.path())
        .output()
        .unwrap();
    assert!(c.status.success(), "{}", stderr(&c));
    let out = plot(&["--campaign", campaign.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let files: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect();
    // Its random deployments split now and then: a resilience figure too,
    // exactly when the table has the failure columns.
    let table = std::fs::read_to_string(campaign.path().join("table.csv")).unwrap();
    let resilience = table
        .lines()
        .next()
        .unwrap()
        .split(',')
        .any(|c| c == "split");
    assert_eq!(files.len(), if resilience { 6 } else { 4 }, "{files:?}");
    assert_eq!(
        files.iter().any(|f| f.ends_with("campaign-resilience.svg")),
        resilience
    );
    check_figures(&files);
}

#[test]
fn a_folder_that_is_not_a_run_is_refused_with_exit_2() {
    let empty = TempDir::new("plotbad");
    for args in [
        vec![empty.path().to_str().unwrap()],
        vec!["--campaign", empty.path().to_str().unwrap()],
    ] {
        let out = plot(&args);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(
            stderr(&out).contains(empty.path().to_str().unwrap()),
            "{}",
            stderr(&out)
        );
    }
}
