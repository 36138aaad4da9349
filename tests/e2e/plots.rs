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
    // exactly when a run lost a robot or split.
    let resilience = lost_a_robot_or_split(campaign.path());
    assert_eq!(files.len(), if resilience { 6 } else { 4 }, "{files:?}");
    assert_eq!(
        files.iter().any(|f| f.ends_with("campaign-resilience.svg")),
        resilience
    );
    check_figures(&files);
}

/// Whether a cell of the campaign's table.csv has deaths or splits.
fn lost_a_robot_or_split(dir: &Path) -> bool {
    let table = std::fs::read_to_string(dir.join("table.csv")).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name| header.iter().position(|c| *c == name).unwrap();
    let (deaths, split) = (column("deaths_mean"), column("split"));
    // The settings here are numbers and single letters: no quoted commas.
    lines.any(|line| {
        let fields: Vec<&str> = line.split(',').collect();
        let positive = |i: usize| fields[i].parse::<f64>().is_ok_and(|v| v > 0.0);
        positive(deaths) || positive(split)
    })
}

/// Runs the campaign `file` with `args` into a new folder, plots it and
/// gives back the folder and the files the plot wrote.
fn campaign_plotted(test: &str, file: &Path, args: &[&str]) -> (TempDir, Vec<String>) {
    let dir = TempDir::new(test);
    let c = command(SWARM)
        .arg("campaign")
        .arg(file)
        .args(args)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(c.status.success(), "{}", stderr(&c));
    let out = plot(&["--campaign", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let files = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(String::from)
        .collect();
    (dir, files)
}

#[test]
fn resilience_is_drawn_only_when_a_run_lost_a_robot_or_split() {
    // [P] from seeds whose runs neither lose a robot nor split.
    let calm = TempDir::new("plotcalm");
    let file = calm.path().join("calm.toml");
    std::fs::write(
        &file,
        "name = \"calm\"\nruns = 2\nseed = 1\n[base]\nmax_time_s = 150.0\n\
         [grid]\nrobots = [4, 5]\n",
    )
    .unwrap();
    let (dir, files) = campaign_plotted("plotcalm", &file, &[]);
    assert!(
        !lost_a_robot_or_split(dir.path()),
        "the calm campaign lost a robot or split"
    );
    assert_eq!(files.len(), 4, "{files:?}");
    assert!(!dir.path().join("campaign-resilience.png").exists());
    assert!(!dir.path().join("campaign-resilience.svg").exists());

    // Every run of this one loses robots to scheduled kills.
    let (dir, files) = campaign_plotted(
        "plotkills",
        &fixture_path("kills-campaign.toml"),
        &["--runs", "1"],
    );
    assert!(lost_a_robot_or_split(dir.path()));
    for ext in ["svg", "png"] {
        let name = format!("campaign-resilience.{ext}");
        assert!(files.iter().any(|f| f.ends_with(&name)), "{files:?}");
    }
    check_figures(&files);
}

#[test]
fn a_recording_is_drawn_like_its_run_folder() {
    let dir = TempDir::new("plotrec");
    let recording = dir.path().join("R.mcap");
    let figure1 = scenario_path("figure1.toml");
    let r = run_swarm(
        "plotrec",
        &[
            "run",
            figure1.to_str().unwrap(),
            "--out",
            dir.path().join("run").to_str().unwrap(),
            "--record",
            recording.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let from_folder = plot(&[dir.path().join("run").to_str().unwrap()]);
    assert!(from_folder.status.success(), "{}", stderr(&from_folder));
    let from_recording = plot(&[recording.to_str().unwrap()]);
    assert!(
        from_recording.status.success(),
        "{}",
        stderr(&from_recording)
    );
    let files: Vec<String> = String::from_utf8_lossy(&from_recording.stdout)
        .lines()
        .map(String::from)
        .collect();
    // Into the folder named like the recording, the same figures, byte for byte.
    assert_eq!(files.len(), 10, "{files:?}");
    check_figures(&files);
    for file in &files {
        let file = Path::new(file);
        assert_eq!(file.parent(), Some(dir.path().join("R").as_path()));
        let name = file.file_name().unwrap();
        assert!(
            std::fs::read(file).unwrap()
                == std::fs::read(dir.path().join("run").join(name)).unwrap(),
            "{} differs from the run folder's",
            name.to_string_lossy()
        );
    }
}

#[test]
fn a_folder_that_is_not_a_run_is_refused_with_exit_2() {
    let empty = TempDir::new("plotbad");
    // A file that is no recording is refused by name too, as is a missing
    // recording, and a file given as a campaign's folder.
    let not_mcap = empty.path().join("R.mcap");
    std::fs::write(&not_mcap, "tick,robot\n").unwrap();
    let missing = empty.path().join("gone.mcap");
    let (empty_dir, not_mcap, missing) = (
        empty.path().to_str().unwrap(),
        not_mcap.to_str().unwrap(),
        missing.to_str().unwrap(),
    );
    for (args, says) in [
        (vec![empty_dir], "not a run's output folder"),
        (vec!["--campaign", empty_dir], "not a campaign's folder"),
        (vec![not_mcap], "not a whole MCAP file"),
        (vec![missing], "cannot read recording"),
        (vec!["--campaign", not_mcap], "not a campaign's folder"),
    ] {
        let out = plot(&args);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let named = args.last().unwrap();
        assert!(stderr(&out).contains(named), "{}", stderr(&out));
        assert!(stderr(&out).contains(says), "{}", stderr(&out));
    }
}
