//! A campaign's jobs: each takes runs until none are left, reusing one
//! [`Pool`] of processes for as long as its runs have the same N, and
//! reports each finished run.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crossbeam::channel;
use swarm_engine::scenario::Scenario;
use swarm_engine::{Pool, RunError, RunOptions};
use swarm_results::{AgentValuesFile, Fault, ResultsError, RunFolder, Summary, TickSink};

use crate::config::{Campaign, run_seed};
use crate::folder;
use crate::runner::Recorder;

/// One run to do.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Task {
    pub cell: usize,
    pub run: u32,
}

/// A finished task, as a worker reports it.
pub(crate) struct Done {
    pub task: Task,
    pub outcome: Result<Summary, (String, Fault)>,
    /// Seconds this run took in all (pool start, if any, included).
    pub elapsed_s: f64,
}

/// What a worker needs to know about its campaign.
pub(crate) struct Job<'a> {
    pub campaign: &'a Campaign,
    pub options: &'a RunOptions,
    pub fresh_processes: bool,
    pub record: &'a [bool],
    pub recorder: Option<&'a dyn Recorder>,
    pub recordings: PathBuf,
    /// Where each run's agent values go (none: not kept).
    pub agent_values: Option<PathBuf>,
    /// Where a run's files go while its score command reads them.
    pub scored_runs: PathBuf,
}

/// Each job's run options: with a core for each job, each job's processes
/// stay on its core (a wake-up across cores costs this VM ~45 µs against
/// ~3 µs on one, and a small run's tick is mostly wake-ups: BENCHMARKS.md).
/// Job j's core is the j-th of `cpus`, the CPUs this process may use (its
/// affinity mask: a Slurm task's, a container's cpuset), never CPU j.
pub(crate) fn job_options(
    run_options: &RunOptions,
    jobs: usize,
    pin_jobs: bool,
    cpus: &[usize],
) -> Vec<RunOptions> {
    let pinned = pin_jobs && jobs <= cpus.len();
    (0..jobs)
        .map(|j| {
            let mut o = run_options.clone();
            if pinned {
                o.cpus = vec![cpus[j]];
                o.radar_threads = 1;
            }
            o
        })
        .collect()
}

/// One job: takes tasks until none are left, reusing its processes while
/// the runs' N stays the same; a failed run's processes are replaced.
pub(crate) fn worker(
    job: &Job<'_>,
    tasks: &channel::Receiver<Task>,
    done: &channel::Sender<Done>,
    interrupted: &AtomicBool,
) {
    let Job {
        campaign,
        options,
        fresh_processes,
        ..
    } = *job;
    // A pinned job's own thread (it drains and scores the frames) stays on
    // its core too, out of the other job's way.
    if let Some(set) = swarm_engine::supervisor::cpu_set(&options.cpus) {
        let _ = rustix::thread::sched_setaffinity(None, &set);
    }
    let mut pool: Option<Pool> = None;
    for task in tasks.iter() {
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        let began = Instant::now();
        let cell = &campaign.cells[task.cell];
        let scenario = cell.scenario_for_run(run_seed(campaign.seed, task.run));
        if pool
            .as_ref()
            .is_some_and(|p| fresh_processes || !p.serves(&scenario))
            && let Some(old) = pool.take()
        {
            old.close();
        }
        let scoring = job.scoring_dir(task, &scenario);
        let result = job
            .sinks(task, &scenario, scoring.as_deref())
            .and_then(|mut sinks| {
                let outcome = match pool.as_mut() {
                    Some(p) => p.run(&scenario, options, interrupted, &mut sinks),
                    None => Pool::start(&scenario, options, interrupted).and_then(|mut p| {
                        let r = p.run(&scenario, options, interrupted, &mut sinks);
                        pool = Some(p);
                        r
                    }),
                }?;
                let mut summary = outcome.summary;
                let mut sinks = sinks.into_iter();
                if let Some(dir) = &scoring {
                    // The run's files, then its score, which the other outputs hold.
                    let folder = sinks.next().expect("the run folder is the first output");
                    folder.finish(&summary)?;
                    let section = &scenario.task_section;
                    if swarm_engine::score_command::score_into(section, dir, &mut summary).is_ok() {
                        let _ = std::fs::remove_dir_all(dir);
                    }
                }
                for sink in sinks {
                    sink.finish(&summary)?;
                }
                Ok(summary)
            });
        if let (Err(_), Some(dir)) = (&result, &scoring) {
            // A run that failed wrote no file: its folder is empty.
            let _ = std::fs::remove_dir(dir);
        }
        if matches!(result, Err(RunError::Interrupted { .. })) {
            break;
        }
        let finished = Done {
            task,
            outcome: result.map_err(|e| (e.to_string(), fault(&e))),
            elapsed_s: began.elapsed().as_secs_f64(),
        };
        if done.send(finished).is_err() {
            break;
        }
    }
    if let Some(p) = pool {
        p.close();
    }
}

impl Job<'_> {
    /// Where a run's files go for its score command, if it has one.
    fn scoring_dir(&self, task: Task, scenario: &Scenario) -> Option<PathBuf> {
        let name = format!("cell{}-run{}", task.cell, task.run);
        (!scenario.task_section.score.is_empty()).then(|| self.scored_runs.join(name))
    }

    /// The outputs of one run: its files in `scoring` for its score command
    /// (first), its recording, if its cell is recorded, and its agents'
    /// values, if kept.
    fn sinks(
        &self,
        task: Task,
        scenario: &Scenario,
        scoring: Option<&std::path::Path>,
    ) -> Result<Vec<Box<dyn TickSink>>, RunError> {
        let mut sinks: Vec<Box<dyn TickSink>> = Vec::new();
        if let Some(dir) = scoring {
            std::fs::create_dir_all(dir).map_err(|e| ResultsError::write(dir, e))?;
            let mut folder = RunFolder::create(dir, &scenario.to_resolved_toml())?;
            if !scenario.task().is_default() {
                folder = folder.with_task(scenario.task().metric_names())?;
            }
            if scenario.radio.is_some() {
                folder = folder.with_radio()?;
            }
            sinks.push(Box::new(folder));
        }
        if let Some(recorder) = self.recorder
            && self.record[task.cell]
        {
            let file = self
                .recordings
                .join(folder::run_file(task.cell, task.run, "mcap"));
            sinks.push(recorder.recorder(&file, scenario)?);
        }
        if let Some(dir) = &self.agent_values {
            let file = dir.join(folder::run_file(task.cell, task.run, "csv"));
            sinks.push(Box::new(AgentValuesFile::create(&file)?));
        }
        Ok(sinks)
    }
}

/// Whose fault a failed run was: a robot's own program's if it could not
/// start or ended before it was ready, else the infrastructure's (a robot
/// lost in a run does not fail the run: it dies in the model).
fn fault(error: &RunError) -> Fault {
    match error {
        RunError::AgentSpawn { .. }
        | RunError::FailedAtStart {
            command: Some(_), ..
        } => Fault::Robots,
        _ => Fault::Infrastructure,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_are_pinned_to_the_cpus_the_process_was_given_in_their_order() {
        let options = RunOptions::new(std::path::PathBuf::from("swarm"));
        let pinned: Vec<Vec<usize>> = job_options(&options, 2, true, &[4, 6])
            .into_iter()
            .map(|o| o.cpus)
            .collect();
        assert_eq!(pinned, [vec![4], vec![6]]);
        // More jobs than CPUs given, or pinning not chosen: nobody pinned.
        for (jobs, pin) in [(3, true), (2, false)] {
            assert!(
                job_options(&options, jobs, pin, &[4, 6])
                    .iter()
                    .all(|o| o.cpus.is_empty())
            );
        }
    }

    #[test]
    fn a_failure_is_the_robots_only_when_an_agent_program_could_not_start() {
        use std::os::unix::process::ExitStatusExt;
        use swarm_engine::supervisor::{Death, Role};
        let death = |role: Role| Death {
            role,
            label: role.to_string(),
            pid: 7,
            status: std::process::ExitStatus::from_raw(256),
        };
        let agent = RunError::FailedAtStart {
            death: death(Role::Robot(2)),
            command: Some("./agent, run in /tmp".into()),
            output: String::new(),
            hint: String::new(),
        };
        assert_eq!(fault(&agent), Fault::Robots);
        let missing = RunError::AgentSpawn {
            id: 2,
            program: "./agent".into(),
            looked: String::new(),
            source: std::io::ErrorKind::NotFound.into(),
        };
        assert_eq!(fault(&missing), Fault::Robots);
        // The built-in robot-agent failing at start, the radar, a stall.
        let builtin = RunError::FailedAtStart {
            death: death(Role::Robot(2)),
            command: None,
            output: String::new(),
            hint: String::new(),
        };
        let radar = RunError::ProcessDied {
            death: death(Role::Radar),
            tick: 3,
            output: String::new(),
        };
        let stall = RunError::Stalled {
            tick: 3,
            seconds: 10.0,
            who: "the world".into(),
        };
        for error in [builtin, radar, stall] {
            assert_eq!(fault(&error), Fault::Infrastructure, "{error}");
        }
    }
}
