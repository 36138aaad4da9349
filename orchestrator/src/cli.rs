//! The `swarm` command line.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use swarm_campaign::Shard;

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
    Campaign(CampaignArgs),
    /// Print a recording's summary; re-export its trajectory.
    Replay(ReplayArgs),
    /// Draw a run's figures (its --out folder or recording) or a campaign's
    /// (--campaign).
    Plot(PlotArgs),
    /// Measure tick latency, start-up time and robot memory (see BENCHMARKS.md).
    Bench(crate::bench::BenchArgs),
    /// Print the wire protocol of this binary: payload layouts, services,
    /// event ids, codes (see PROTOCOL.md).
    Protocol(ProtocolArgs),
    /// Lend this machine's robots to runs elsewhere: a run's `[[host]]`
    /// names this address (README, "Robots on other hosts").
    Host(HostArgs),
    /// Steer a running run of yours: pause, resume, step, kill, jam, stop
    /// (README, "Steering").
    Control(ControlArgs),
}

#[derive(Debug, Clone, Args)]
pub struct ControlArgs {
    /// The run's --domain-tag (a run without one printed the tag it chose).
    #[arg(value_name = "TAG")]
    pub tag: String,
    /// The request: pause | resume | step [K] | stop | rate TICKS_PER_S |
    /// kill ID | kill cut-vertex | kill random [COUNT] | kill max-degree |
    /// kill area X,Y,Z R | kill area robot ID R | kill area random-robot R |
    /// jam X,Y,Z R | unjam JAM
    #[arg(value_name = "REQUEST", required = true, num_args = 1.., allow_hyphen_values = true)]
    pub request: Vec<String>,
    /// Print the answer as one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Args)]
pub struct HostArgs {
    /// Where to listen, HOST:PORT (port 0: any free one). Only this machine
    /// by default: give this machine's address on the lab's network (or
    /// 0.0.0.0) to lend robots to another.
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:7447")]
    pub listen: String,
    /// Read the token from this file (yours, mode 600) instead of
    /// SWARM_HOST_TOKEN.
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// A command line an `[[agent]]` robot may run here, exactly as the
    /// run's scenario gives it (e.g. --allow "python3 paper_p.py"); run in
    /// this folder. Without any, only robot-agent robots.
    #[arg(long = "allow", value_name = "COMMAND")]
    pub allow: Vec<String>,
    /// Put TAG in the names of the runs' iceoryx2 domains here (default
    /// `host`), to find them from outside.
    #[arg(long, value_name = "TAG")]
    pub domain_tag: Option<String>,
}

impl Cli {
    /// Whether the command was asked for JSON on stdout (then even its
    /// failure is one JSON object there).
    pub fn wants_json(&self) -> bool {
        match &self.command {
            None => self.run.json,
            Some(Commands::Run(args)) => args.json,
            Some(Commands::Replay(args)) => args.json,
            Some(Commands::Protocol(args)) => args.json,
            Some(Commands::Control(args)) => args.json,
            _ => false,
        }
    }

    /// Whether iceoryx2's own log is wanted (`--verbose`), in every process.
    pub fn verbose(&self) -> bool {
        match &self.command {
            None => self.run.verbose,
            Some(Commands::Run(args)) => args.verbose,
            Some(Commands::Campaign(args)) => args.verbose,
            _ => false,
        }
    }
}

#[derive(Debug, Clone, Args)]
pub struct ProtocolArgs {
    /// Print every fact as one JSON object, for an agent in another
    /// language to check itself against.
    #[arg(long)]
    pub json: bool,
    /// N, the robot count the services are sized for.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 10,
        allow_negative_numbers = true,
        value_parser = clap::value_parser!(u32).range(1..=i64::from(swarm_engine::scenario::MAX_ROBOTS)),
    )]
    pub robots: u32,
}

#[derive(Debug, Clone, Args)]
pub struct PlotArgs {
    /// A run's --out folder or its recording (--record R.mcap), or with
    /// --campaign a campaign's folder.
    pub dir: PathBuf,
    /// DIR is a campaign's folder.
    #[arg(long)]
    pub campaign: bool,
    /// Write the figures here instead of into DIR (for R.mcap: the folder R
    /// beside it).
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
    /// Write the run's velocity.csv, from the recording's /velocity.
    #[arg(long, value_name = "FILE")]
    pub velocity: Option<PathBuf>,
    /// Write the run's agent_values.csv, from the recording's
    /// /agents/ID/values.
    #[arg(long, value_name = "FILE")]
    pub agent_values: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Serve the recording to Foxglove live (a Foxglove WebSocket server,
    /// default 127.0.0.1:8765) at simulated speed, then end.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = swarm_reports::live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// With --live: times simulated speed (2: twice as fast).
    #[arg(long, default_value_t = 1.0, requires = "live")]
    pub speed: f64,
    /// With --live: hold the start until a viewer connects.
    #[arg(long, requires = "live")]
    pub live_wait: bool,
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
    /// Point the scenario's `[[host]]` NAME at another address, e.g.
    /// `--host lab2=192.168.1.20:7447`.
    #[arg(long = "host", value_name = "NAME=ADDR")]
    pub hosts: Vec<String>,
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
    /// and root folder), to find them from outside and to steer it with
    /// `swarm control TAG` (default: r and the pid).
    #[arg(long, value_name = "TAG")]
    pub domain_tag: Option<String>,
    /// Threads for the radar's detections when N >= 128 (default: one per
    /// core). The results are the same on any number.
    #[arg(long, value_name = "N", default_value_t = 0, hide_default_value = true)]
    pub radar_threads: usize,
    /// Pin the run's processes to these CPUs, e.g. `--cpus 0,1`. By
    /// default a lockstep run of at most 100 robots is pinned to the core
    /// `swarm` started on: a wake-up across cores costs far more than one
    /// on a core, and such a tick is mostly wake-ups (BENCHMARKS.md).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "CPU,...",
        conflicts_with = "no_pin"
    )]
    pub cpus: Vec<usize>,
    /// Do not pin the run's processes (see --cpus).
    #[arg(long)]
    pub no_pin: bool,
    /// Serve the run live to Foxglove (a Foxglove WebSocket server, default
    /// 127.0.0.1:8765; port 0: any free one) for as long as it lasts.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = swarm_reports::live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// With --live in lockstep: stream at most this many ticks per second
    /// (the run waits for the stream; its results do not change); 0: as
    /// fast as the run. Default 10. A realtime run streams as it goes.
    #[arg(
        long,
        value_name = "TICKS_PER_S",
        requires = "live",
        allow_negative_numbers = true
    )]
    pub live_rate: Option<f64>,
    /// With --live: hold the start until a viewer connects.
    #[arg(long, requires = "live")]
    pub live_wait: bool,
    /// Let iceoryx2 log at debug level in every process of the run (its
    /// lines are prefixed like the processes' other output), for debugging
    /// the IPC. Without it iceoryx2 logs only fatal errors.
    #[arg(long)]
    pub verbose: bool,
}

#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CampaignArgs {
    #[command(subcommand)]
    pub command: Option<CampaignCommand>,
    /// The campaign file (TOML).
    #[arg(required = true)]
    pub campaign: Option<PathBuf>,
    /// Runs per cell (J), overriding the file's `runs`.
    #[arg(long)]
    pub runs: Option<u32>,
    /// Runs at once, each in its own iceoryx2 domain (default: the cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder (default: a new timestamped folder under results/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Finish the campaign recorded in --out DIR, skipping its finished runs.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Resume the campaign in --out DIR if DIR holds one, start it there
    /// otherwise: one command for a scheduler's first attempt and its
    /// requeues (Slurm's `scontrol requeue`, a rerun of an array task).
    #[arg(long, requires = "out", conflicts_with = "resume")]
    pub resume_or_start: bool,
    /// Record every run of these cells (indices in table order, from 0) as
    /// MCAP files in DIR/recordings/.
    #[arg(long, value_delimiter = ',', value_name = "CELL")]
    pub record_cells: Vec<usize>,
    /// Keep what the agents logged (`context.log`) of every run, as
    /// DIR/agent-values/cellC-runJ.csv (agent_values.csv's columns).
    #[arg(long)]
    pub keep_agent_values: bool,
    /// Start fresh processes for every run instead of reusing a job's
    /// processes across its runs of the same N (slower; for comparison).
    #[arg(long)]
    pub fresh_processes: bool,
    /// Run only shard I of K (1 <= I <= K): run p of the campaign's run
    /// list, cell by cell, is shard p mod K + 1's. Join the shards' folders
    /// with `swarm campaign merge`.
    #[arg(long, value_name = "I/K")]
    pub shard: Option<Shard>,
    /// Do not pin each job's processes to a core of its own (they are
    /// pinned when there is a core for every job).
    #[arg(long)]
    pub no_pin: bool,
    /// Let iceoryx2 log at debug level in every process (see `swarm run
    /// --verbose`).
    #[arg(long)]
    pub verbose: bool,
}

#[derive(Debug, Clone, Subcommand)]
pub enum CampaignCommand {
    /// Join the folders of a campaign's shards (--shard I/K) into one
    /// campaign folder, with the tables of the whole campaign.
    Merge(MergeArgs),
}

#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The campaign folder to create (it must not exist, or be empty).
    pub out: PathBuf,
    /// The shards' folders, one per shard.
    #[arg(required = true, value_name = "DIR")]
    pub shards: Vec<PathBuf>,
    /// Merge the shards given even if some are missing; finish the result
    /// with `swarm campaign OUT/campaign.toml --out OUT --resume`.
    #[arg(long)]
    pub partial: bool,
}
