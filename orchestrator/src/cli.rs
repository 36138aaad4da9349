//! The `swarm` command line.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use clap::{Args, Parser, Subcommand};

use crate::exit_codes;
use crate::output;
use crate::run::{RunOptions, run};
use crate::scenario;
use crate::score::Summary;

/// A zero-copy multi-process swarm emulator: every robot its own process,
/// all traffic through iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "swarm", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Commands>,
    /// Without a subcommand, `swarm` is `swarm run`.
    #[command(flatten)]
    pub run: RunArgs,
}

#[derive(Debug, Subcommand)]
pub enum Commands {
    /// Run one scenario (the paper's defaults without a file) and score it.
    Run(RunArgs),
    /// Run a Monte-Carlo campaign: J seeded runs per cell of a grid, tables.
    Campaign(crate::campaign::runner::CampaignArgs),
    /// Print a recording's summary; re-export its trajectory.
    Replay(ReplayArgs),
    /// Draw a run's figures (its --out folder) or a campaign's (--campaign).
    Plot(PlotArgs),
    /// Measure tick latency, start-up time and robot memory (see BENCHMARKS.md).
    Bench(crate::bench::BenchArgs),
}

#[derive(Debug, Clone, Args)]
pub struct PlotArgs {
    /// A run's --out folder, or with --campaign a campaign's folder.
    pub dir: PathBuf,
    /// DIR is a campaign's folder.
    #[arg(long)]
    pub campaign: bool,
    /// Write the figures here instead of into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// A recording made with `swarm run --record`.
    pub recording: PathBuf,
    /// Write the run's trajectory.csv, rebuilt from the recording alone.
    #[arg(long, value_name = "FILE")]
    pub trajectory: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Scenario file (TOML); every key is optional.
    pub scenario: Option<PathBuf>,
    /// Override a scenario key, e.g. `--set robots=20 --set controller.kind=R`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print exactly one JSON object on stdout (logs go to stderr).
    #[arg(long)]
    pub json: bool,
    /// Write summary.json, trajectory.csv and connectivity.csv into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Record the run as an MCAP file (Foxglove opens it; see README).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Put TAG in the names of the run's iceoryx2 domain (its /dev/shm files
    /// and root folder), to find them from outside.
    #[arg(long, value_name = "TAG")]
    pub domain_tag: Option<String>,
}

/// Ctrl-C and SIGTERM set this flag; runs poll it and stop in order.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        let _ = signal_hook::flag::register(signal, Arc::clone(&flag));
    }
    flag
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let code = match cli.command {
        Some(Commands::Run(args)) => run_command(&args),
        None => run_command(&cli.run),
        Some(Commands::Campaign(args)) => crate::campaign::runner::main(&args),
        Some(Commands::Replay(args)) => replay_command(&args),
        Some(Commands::Plot(args)) => plot_command(&args),
        Some(Commands::Bench(args)) => crate::bench::main(&args),
    };
    ExitCode::from(code)
}

fn run_command(args: &RunArgs) -> u8 {
    let scenario = match scenario::load(args.scenario.as_deref(), &args.sets, args.seed) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("swarm: bad scenario: {e}");
            return exit_codes::BAD_INPUT;
        }
    };
    if let Some(dir) = &args.out
        && let Err(e) = output::prepare_dir(dir)
    {
        eprintln!("swarm: bad --out: {e}");
        return exit_codes::BAD_INPUT;
    }
    if let Some(file) = &args.record
        && let Err(e) = output::prepare_dir(
            file.parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(std::path::Path::new(".")),
        )
    {
        eprintln!("swarm: bad --record: {e}");
        return exit_codes::BAD_INPUT;
    }
    let executable = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("swarm: cannot find its own executable: {e}");
            return exit_codes::INTERNAL;
        }
    };
    if let Some(tag) = &args.domain_tag
        && !swarm_protocol::domain::valid_tag(tag)
    {
        eprintln!("swarm: bad --domain-tag {tag:?}: use 1 to 10 lowercase letters or digits");
        return exit_codes::BAD_INPUT;
    }
    swarm_protocol::domain::remove_stale(None);
    let interrupted = interrupt_flag();
    let mut options = RunOptions::new(executable);
    options.domain_tag = args.domain_tag.clone();
    let outcome = match run(&scenario, &options, &interrupted) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("swarm: {e}");
            return e.exit_code();
        }
    };
    if let Some(dir) = &args.out
        && let Err(e) = output::write_run(dir, &outcome.summary, &outcome.frames)
    {
        eprintln!("swarm: {e}");
        return exit_codes::RUN_FAILED;
    }
    if let Some(file) = &args.record
        && let Err(e) = crate::recording::write(file, &scenario, &outcome.summary, &outcome.frames)
    {
        eprintln!("swarm: {e}");
        return exit_codes::RUN_FAILED;
    }
    print_summary(&outcome.summary, args.json);
    exit_codes::OK
}

fn print_summary(summary: &Summary, json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string(summary).expect("a summary always serialises")
        );
    } else {
        print!("{}", readable(summary));
    }
}

fn plot_command(args: &PlotArgs) -> u8 {
    let drawn = if args.campaign {
        crate::plot::plot_campaign(&args.dir, args.out.as_deref())
    } else {
        crate::plot::plot_run(&args.dir, args.out.as_deref())
    };
    match drawn {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            exit_codes::OK
        }
        Err(e) => {
            eprintln!("swarm plot: {e}");
            exit_codes::BAD_INPUT
        }
    }
}

fn replay_command(args: &ReplayArgs) -> u8 {
    let recording = match crate::recording::read(&args.recording) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("swarm replay: {e}");
            return exit_codes::BAD_INPUT;
        }
    };
    if let Some(path) = &args.trajectory {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."));
        let name = path.file_name().map_or("trajectory.csv".into(), |n| {
            n.to_string_lossy().into_owned()
        });
        if let Err(e) = output::prepare_dir(dir).and_then(|()| {
            output::write_file(dir, &name, &crate::recording::trajectory_csv(&recording))
        }) {
            eprintln!("swarm replay: {e}");
            return exit_codes::BAD_INPUT;
        }
    }
    print_summary(&recording.summary, args.json);
    exit_codes::OK
}

/// The summary for a person.
pub fn readable(s: &Summary) -> String {
    let result = match s.rendezvous_time_s {
        Some(t) => format!("rendezvous at t = {t:.1} s (tick {})", s.ticks),
        None => format!(
            "no rendezvous within {:.1} s ({} ticks)",
            s.horizon_s, s.ticks
        ),
    };
    let ranges: Vec<String> = sorted_by_id(&s.final_ranges_km)
        .map(|(id, r)| format!("{id}:{r:.1}"))
        .collect();
    let energy: f64 = s.radar_energy.values().sum();
    let mut text = format!(
        "swarm run: {} robots, controller [{}], seed {}\n\
         \x20 success        {}\n\
         \x20 result         {result}\n\
         \x20 wall time      {:.3} s ticking, {:.3} s starting {} processes\n\
         \x20 alive          {} of {}\n\
         \x20 final ranges   km by robot: {}\n\
         \x20 radar energy   {energy:.4} in all (sum of (S/S_u)^4 over ticks)\n",
        s.robots,
        s.controller,
        s.seed,
        if s.success { "yes" } else { "no" },
        s.wall_s,
        s.startup_s,
        s.robots + 2,
        s.alive,
        s.robots,
        ranges.join(" "),
    );
    let c = s.corrected_commands;
    if c.nonfinite + c.overspeed + c.invalid_range + c.wrong_tick + c.flood > 0 {
        text.push_str(&format!(
            "  corrected      {} non-finite, {} over-speed, {} bad range, {} wrong-tick, {} flood commands\n",
            c.nonfinite, c.overspeed, c.invalid_range, c.wrong_tick, c.flood
        ));
    }
    for d in &s.deaths {
        text.push_str(&format!(
            "  destroyed      robot {} at tick {} ({}): {}\n",
            d.robot, d.tick, d.cause, d.how
        ));
    }
    for t in &s.no_cut_vertex_ticks {
        text.push_str(&format!("  no cut vertex  at tick {t}: nobody killed\n"));
    }
    if s.split {
        let recovery = match s.time_to_recover_s {
            Some(t) if s.recovered => format!("recovered, the last after {t:.1} s"),
            _ => "not recovered".into(),
        };
        text.push_str(&format!(
            "  network        split {} time(s), {recovery}\n",
            s.splits.len()
        ));
    }
    text
}

fn sorted_by_id<V: Copy>(
    map: &std::collections::BTreeMap<String, V>,
) -> impl Iterator<Item = (u32, V)> {
    let mut v: Vec<(u32, V)> = map
        .iter()
        .filter_map(|(k, v)| Some((k.parse().ok()?, *v)))
        .collect();
    v.sort_by_key(|(id, _)| *id);
    v.into_iter()
}
