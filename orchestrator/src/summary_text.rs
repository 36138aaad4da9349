//! A run's summary for a person (`swarm run` without `--json`): a line per
//! figure, lists of robots shortened to min / median / max or a count
//! beyond [`LISTED_ROBOTS`] (the JSON keeps every one).

use std::collections::BTreeMap;

use swarm_results::{DeathEvent, DroppedValues, Quantiles, Summary, Timing};

/// Lists of at most this many robots are given in full.
pub const LISTED_ROBOTS: usize = 24;

/// What the orchestrator dropped of the agents' values, in all and by why
/// (`12 dropped (4 non-finite, 8 bad name)`), and from which robots while
/// they are few.
fn dropped_values(dropped: &BTreeMap<String, DroppedValues>) -> String {
    let mut all = DroppedValues::default();
    for d in dropped.values() {
        all.nonfinite += d.nonfinite;
        all.bad_name += d.bad_name;
        all.repeated_name += d.repeated_name;
        all.too_many_names += d.too_many_names;
        all.late += d.late;
        all.wrong_tick += d.wrong_tick;
    }
    let why: Vec<String> = [
        (all.nonfinite, "non-finite"),
        (all.bad_name, "bad name"),
        (all.repeated_name, "repeated name"),
        (all.too_many_names, "too many names"),
        (all.late, "late"),
        (all.wrong_tick, "wrong tick"),
    ]
    .into_iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    let robots = if dropped.len() <= LISTED_ROBOTS {
        let ids: Vec<&str> = dropped.keys().map(String::as_str).collect();
        format!(
            " from robot{} {}",
            if ids.len() == 1 { "" } else { "s" },
            ids.join(", ")
        )
    } else {
        format!(" from {} robots", dropped.len())
    };
    format!("{} dropped ({}){robots}", all.total(), why.join(", "))
}

/// The result line of a task other than the rendezvous: its success (the
/// criterion MODEL.md "Tasks" states) and the score it names.
fn task_result(s: &Summary, task: &swarm_results::TaskSummary) -> String {
    let o = task.outcome();
    let kind = task.kind();
    let when = match o.time_to_success_s {
        _ if s.interrupted => format!("interrupted at tick {}", s.ticks),
        Some(t) if o.success_at_end => format!("success at t = {t:.1} s, held at the end"),
        Some(t) => format!("success at t = {t:.1} s, lost by the end"),
        None => format!("no success within {:.1} s", s.horizon_s),
    };
    let recovery = match (o.failure_s, o.time_to_success_after_failure_s) {
        (Some(f), Some(r)) => format!("; after the failure at {f:.1} s, success again in {r:.1} s"),
        (Some(f), None) => format!("; not again after the failure at {f:.1} s"),
        _ => String::new(),
    };
    format!("{kind}: {when} ({} ticks){recovery}", s.ticks)
}

/// A score command's numbers, or why it gave none (none without one).
fn own_scores(scores: &swarm_results::TaskScores) -> String {
    if let Some(error) = &scores.score_error {
        return format!("  score          failed: {error}\n");
    }
    if scores.own.is_empty() {
        return String::new();
    }
    let listed: Vec<String> = scores
        .own
        .iter()
        .map(|(name, value)| format!("{name} {value}"))
        .collect();
    format!(
        "  score          {} (task.NAME in --json)\n",
        listed.join(", ")
    )
}

pub fn readable(s: &Summary) -> String {
    // "No rendezvous" only when a rendezvous was asked for.
    let result = match (s.task_summary(), s.rendezvous_time_s) {
        (Some(task), _) => task_result(s, task),
        (None, _) if s.interrupted => {
            format!("interrupted at tick {}, no rendezvous by then", s.ticks)
        }
        (None, Some(t)) => format!("rendezvous at t = {t:.1} s (tick {})", s.ticks),
        (None, None) => format!(
            "no rendezvous within {:.1} s ({} ticks)",
            s.horizon_s, s.ticks
        ),
    };
    let energy: f64 = s.radar_energy.values().sum();
    // A run whose robots all ran robot-agent names its controller in the
    // first line, as it always has; programs get a line of their own.
    let controllers = match s.controllers.is_empty() {
        true => format!(", controller {}", s.controllers_in_words()),
        false => String::new(),
    };
    let programs = match s.controllers.is_empty() {
        true => String::new(),
        false => format!("  controllers    {}\n", s.controllers_in_words()),
    };
    let mut text = format!(
        "swarm run: {} robots{controllers}, seed {}{}\n\
         {programs}\
         \x20 success        {}\n\
         \x20 result         {result}\n\
         \x20 wall time      {:.3} s ticking{}, {:.3} s starting {} processes\n\
         {}\
         \x20 alive          {} of {}\n\
         \x20 final ranges   {}\n\
         \x20 radar energy   {energy:.4} in all (sum of (S/S_u)^4 over ticks)\n",
        s.robots,
        s.seed,
        if s.planar { ", planar" } else { "" },
        match s.task_summary() {
            Some(task) if task.outcome().success => "yes",
            None if s.success => "yes",
            _ => "no",
        },
        s.wall_s,
        s.timing
            .as_ref()
            .map(|t| format!(" in {}", t.mode))
            .unwrap_or_default(),
        s.startup_s,
        s.robots + 2,
        s.timing
            .as_ref()
            .filter(|t| t.mode == "realtime")
            .map(realtime_lines)
            .unwrap_or_default(),
        s.alive,
        s.robots,
        final_ranges(&s.final_ranges()),
    );
    if let Some(scores) = &s.task {
        text.push_str(&own_scores(scores));
    }
    if let Some(t) = s.timing.as_ref().filter(|t| t.stalled_ticks > 0) {
        text.push_str(&format!(
            "  stalls         {} ticks the emulator itself published after their cutoff: \
             {} missed and {} late commands, not charged to the robots (who missed {} and were late {} on their own)\n",
            t.stalled_ticks, t.missed_during_stalls, t.late_during_stalls, t.missed, t.late
        ));
    }
    if let (Some(first), Some(last)) = (s.interventions.first(), s.interventions.last()) {
        let n = s.interventions.len();
        text.push_str(&format!(
            "  steered        {n} intervention{} from tick {} to {} (every one in --json)\n",
            if n == 1 { "" } else { "s" },
            first.tick,
            last.tick
        ));
    }
    let c = s.corrected_commands;
    if !c.is_zero() {
        text.push_str(&format!(
            "  corrected      {} non-finite, {} over-speed, {} bad range, {} wrong-tick, {} flood commands\n",
            c.nonfinite, c.overspeed, c.invalid_range, c.wrong_tick, c.flood
        ));
    }
    if !s.dropped_agent_values.is_empty() {
        text.push_str(&format!(
            "  agent values   {} (every one by robot and why in --json)\n",
            dropped_values(&s.dropped_agent_values)
        ));
    }
    if s.deaths.len() > LISTED_ROBOTS {
        text.push_str(&format!(
            "  destroyed      {}\n",
            deaths_in_short(&s.deaths)
        ));
    } else {
        for d in &s.deaths {
            text.push_str(&format!(
                "  destroyed      robot {} at tick {} ({}): {}\n",
                d.robot, d.tick, d.cause, d.how
            ));
        }
    }
    for j in &s.jams {
        text.push_str(&format!(
            "  jammed         ticks {}..{} within {} km of {:?}: {} (at most {} at once)\n",
            j.tick,
            j.until_tick,
            j.radius_km,
            j.center_km,
            robot_ids(&j.robots),
            j.most_at_once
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
        let r = &s.resilience;
        text.push_str(&format!(
            "  resilience     largest component ≥ {:.0} % of the live robots (mean {:.0} %), split {:.1} s, {} stranded\n",
            100.0 * r.largest_share_min,
            100.0 * r.largest_share_mean,
            r.time_split_s,
            r.stranded
        ));
    }
    if let Some(radio) = &s.radio {
        let m = &radio.messages;
        let graph = match (radio.split, radio.recovered, radio.time_to_recover_s) {
            (false, ..) => "never split".to_string(),
            (true, true, Some(t)) => format!(
                "split {} time(s), recovered, the last after {t:.1} s",
                radio.splits.len()
            ),
            (true, ..) => format!("split {} time(s), not recovered", radio.splits.len()),
        };
        text.push_str(&format!(
            "  radio          {} sent, {} heard, {} lost, {} refused, {} late; its graph {graph}\n",
            m.sent, m.heard, m.lost, m.refused, m.late
        ));
    }
    text
}

/// A realtime run's timing: the time scale, the commands, the jitter.
fn realtime_lines(t: &Timing) -> String {
    let scale = |v: Option<f64>| v.map_or("?".into(), |v| v.to_string());
    format!(
        "  time scale     {} asked, {} achieved, {} overrun{}; the world {}\n\
         \x20 commands       {} late, {} missed; latency {}\n\
         \x20 jitter         ticks published late by {}\n",
        scale(t.time_scale),
        t.achieved_time_scale
            .map_or("?".into(), |v| format!("{v:.2}")),
        t.overruns,
        if t.overruns == 1 { "" } else { "s" },
        if t.realtime_priority {
            "under SCHED_FIFO"
        } else {
            "at normal priority (SCHED_FIFO refused)"
        },
        t.late,
        t.missed,
        quantiles(&t.command_latency_us),
        t.tick_start_late_us.as_ref().map_or("?".into(), quantiles),
    ) + &pause_line(t)
        + &host_lines(t)
}

/// Steering's pauses: the clock shifted by them, so nothing in them is late.
fn pause_line(t: &Timing) -> String {
    match t.pauses {
        0 => String::new(),
        n => format!(
            "  paused         {:.2} s in {n} pause{}, off the clock (no tick was due, late or missed in it)\n",
            t.paused_s,
            if n == 1 { "" } else { "s" }
        ),
    }
}

/// A run with hosts: the commands by machine, home first.
fn host_lines(t: &Timing) -> String {
    t.hosts
        .iter()
        .map(|h| {
            format!(
                "  on {:<12} {} robots: {} late, {} missed; latency {}\n",
                h.host,
                h.robots,
                h.late,
                h.missed,
                quantiles(&h.latency_us)
            )
        })
        .collect()
}

/// `p50 120 µs, p99 900 µs, max 2.1 ms`.
fn quantiles(q: &Quantiles) -> String {
    format!(
        "p50 {}, p99 {}, max {}",
        micros(q.p50),
        micros(q.p99),
        micros(q.max)
    )
}

/// A time in µs, in the unit that reads best.
fn micros(us: u64) -> String {
    match us {
        0..1000 => format!("{us} µs"),
        1000..1_000_000 => format!("{:.1} ms", us as f64 / 1e3),
        _ => format!("{:.2} s", us as f64 / 1e6),
    }
}

/// Every robot's final range, or their min / median / max beyond
/// [`LISTED_ROBOTS`].
fn final_ranges(ranges: &[(u32, f64)]) -> String {
    if ranges.len() <= LISTED_ROBOTS {
        let each: Vec<String> = ranges
            .iter()
            .map(|(id, r)| format!("{id}:{r:.1}"))
            .collect();
        return format!("km by robot: {}", each.join(" "));
    }
    let mut values: Vec<f64> = ranges.iter().map(|&(_, r)| r).collect();
    let (min, median, max) = min_median_max(&mut values);
    format!(
        "km, {} robots: min {min:.1}, median {median:.1}, max {max:.1} (every robot's in --json)",
        ranges.len()
    )
}

/// The smallest, the median (the mean of the middle two of an even count)
/// and the largest of `values`, not empty.
pub fn min_median_max(values: &mut [f64]) -> (f64, f64, f64) {
    // The benchmark's median, which leaves the values sorted.
    let median = crate::bench::stats::median(values);
    (values[0], median, values[values.len() - 1])
}

/// `robots 3, 7`, `none`, or a count beyond [`LISTED_ROBOTS`].
fn robot_ids(ids: &[u32]) -> String {
    match ids.len() {
        0 => "robots none".into(),
        n if n > LISTED_ROBOTS => format!("{n} robots (every id in --json)"),
        _ => {
            let ids: Vec<String> = ids.iter().map(u32::to_string).collect();
            format!("robots {}", ids.join(", "))
        }
    }
}

/// Many deaths in one line: how many, over which ticks, by cause.
fn deaths_in_short(deaths: &[DeathEvent]) -> String {
    let mut causes: BTreeMap<&str, usize> = BTreeMap::new();
    for d in deaths {
        *causes.entry(d.cause.as_str()).or_default() += 1;
    }
    let causes: Vec<String> = causes.iter().map(|(c, n)| format!("{n} {c}")).collect();
    let first = deaths.iter().map(|d| d.tick).min().unwrap_or(0);
    let last = deaths.iter().map(|d| d.tick).max().unwrap_or(0);
    format!(
        "{} robots from tick {first} to {last}: {} (every one in --json)",
        deaths.len(),
        causes.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_engine::scenario::ControllerKind;
    use swarm_results::{JamEvent, RanBy, Resilience};

    /// A lockstep run of `robots` robots that met, robot i ending at range i.
    fn summary(robots: u32) -> Summary {
        Summary {
            success: true,
            rendezvous_time_s: Some(89.0),
            ticks: 89,
            robots,
            alive: robots,
            controller: "P".into(),
            controllers: Vec::new(),
            planar: false,
            seed: 1,
            wall_s: 0.016,
            startup_s: 0.066,
            horizon_s: 300.0,
            rendezvous_km: 3.0,
            anchor: 1,
            final_ranges_km: (1..=robots)
                .map(|i| (i.to_string(), f64::from(i)))
                .collect(),
            radar_energy: BTreeMap::new(),
            corrected_commands: Default::default(),
            corrected_commands_by_robot: BTreeMap::new(),
            dropped_agent_values: BTreeMap::new(),
            deaths: vec![],
            no_cut_vertex_ticks: vec![],
            split: false,
            recovered: true,
            time_to_recover_s: None,
            splits: vec![],
            resilience: Resilience::default(),
            jams: vec![],
            timing: Some(Timing {
                mode: "lockstep".into(),
                ..Timing::default()
            }),
            interrupted: false,
            interventions: vec![],
            task: None,
            radio: None,
        }
    }

    fn realtime(s: &mut Summary) {
        s.timing = Some(Timing {
            mode: "realtime".into(),
            time_scale: Some(10.0),
            achieved_time_scale: Some(9.987),
            tick_start_late_us: Some(Quantiles {
                p50: 12,
                p99: 80,
                max: 2100,
                count: 89,
            }),
            overruns: 1,
            command_latency_us: Quantiles {
                p50: 120,
                p99: 900,
                max: 1_500_000,
                count: 890,
            },
            late: 3,
            missed: 2,
            ..Timing::default()
        });
    }

    fn line<'a>(text: &'a str, name: &str) -> &'a str {
        text.lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no {name:?} line in:\n{text}"))
    }

    #[test]
    fn a_steered_and_paused_run_says_so() {
        let mut s = summary(10);
        realtime(&mut s);
        if let Some(t) = &mut s.timing {
            (t.paused_s, t.pauses) = (1.5, 1);
        }
        let step = |tick, what: &str| swarm_results::Intervention {
            tick,
            what: what.into(),
            by: "swarm control (pid 1)".into(),
            destroyed: None,
            center_km: None,
        };
        s.interventions = vec![step(12, "pause"), step(12, "resume")];
        let text = readable(&s);
        assert_eq!(
            line(&text, "paused"),
            "  paused         1.50 s in 1 pause, off the clock (no tick was due, late or missed in it)"
        );
        assert_eq!(
            line(&text, "steered"),
            "  steered        2 interventions from tick 12 to 12 (every one in --json)"
        );
    }

    #[test]
    fn dropped_agent_values_are_counted_by_why_and_robot() {
        let mut s = summary(10);
        let d = |nonfinite, bad_name| swarm_results::DroppedValues {
            nonfinite,
            bad_name,
            ..Default::default()
        };
        s.dropped_agent_values = BTreeMap::from([("3".into(), d(2, 1)), ("7".into(), d(0, 4))]);
        assert_eq!(
            line(&readable(&s), "agent values"),
            "  agent values   7 dropped (2 non-finite, 5 bad name) from robots 3, 7 (every one by robot and why in --json)"
        );
    }

    #[test]
    fn a_lockstep_summary_names_its_clock_and_keeps_its_seven_lines() {
        let text = readable(&summary(10));
        assert_eq!(text.lines().count(), 7, "{text}");
        assert_eq!(
            line(&text, "wall time"),
            "  wall time      0.016 s ticking in lockstep, 0.066 s starting 12 processes"
        );
        assert!(!text.contains("time scale"), "{text}");
    }

    #[test]
    fn a_run_of_programs_names_them_on_a_line_of_their_own() {
        let text = readable(&summary(10));
        assert!(
            text.starts_with("swarm run: 10 robots, controller [P], seed 1\n  success"),
            "{text}"
        );
        let mut s = summary(30);
        s.planar = true;
        s.controllers = swarm_results::controllers::group(30, |id| match id {
            1 => RanBy::RobotAgent(ControllerKind::Static),
            _ => RanBy::Program("python3 flock.py".into()),
        });
        let text = readable(&s);
        assert!(
            text.starts_with(
                "swarm run: 30 robots, seed 1, planar\n  \
                 controllers    [static] robot 1 (anchor); python3 flock.py robots 2-30\n  success"
            ),
            "{text}"
        );
    }

    #[test]
    fn a_realtime_summary_gives_its_time_scale_commands_and_jitter() {
        let mut s = summary(10);
        realtime(&mut s);
        let text = readable(&s);
        assert!(
            line(&text, "wall time").contains("ticking in realtime"),
            "{text}"
        );
        assert_eq!(
            line(&text, "time scale"),
            "  time scale     10 asked, 9.99 achieved, 1 overrun; the world at normal priority (SCHED_FIFO refused)"
        );
        assert_eq!(
            line(&text, "commands"),
            "  commands       3 late, 2 missed; latency p50 120 µs, p99 900 µs, max 1.50 s"
        );
        assert_eq!(
            line(&text, "jitter"),
            "  jitter         ticks published late by p50 12 µs, p99 80 µs, max 2.1 ms"
        );
    }

    #[test]
    fn final_ranges_are_listed_up_to_the_limit_then_summarised() {
        let text = readable(&summary(LISTED_ROBOTS as u32));
        let listed = line(&text, "final ranges");
        assert!(
            listed.contains(" 1:1.0 ") && listed.ends_with(" 24:24.0"),
            "{listed}"
        );
        let text = readable(&summary(1000));
        assert_eq!(
            line(&text, "final ranges"),
            "  final ranges   km, 1000 robots: min 1.0, median 500.5, max 1000.0 (every robot's in --json)"
        );
    }

    #[test]
    fn many_deaths_and_a_large_jam_are_counted_not_listed() {
        let mut s = summary(100);
        s.deaths = (1..=30)
            .map(|i| DeathEvent {
                tick: 10 + u64::from(i),
                robot: i,
                cause: if i % 3 == 0 { "died" } else { "random" }.into(),
                how: "killed by the orchestrator (SIGKILL)".into(),
            })
            .collect();
        s.jams = vec![JamEvent {
            tick: 5,
            until_tick: 9,
            center_km: [0.0; 3],
            radius_km: 50.0,
            robots: (1..=40).collect(),
            most_at_once: 40,
        }];
        let text = readable(&s);
        assert_eq!(text.matches("destroyed").count(), 1, "{text}");
        assert_eq!(
            line(&text, "destroyed"),
            "  destroyed      30 robots from tick 11 to 40: 10 died, 20 random (every one in --json)"
        );
        assert!(
            line(&text, "jammed")
                .ends_with(": 40 robots (every id in --json) (at most 40 at once)"),
            "{text}"
        );
        s.deaths.truncate(2);
        s.jams[0].robots = vec![3, 7];
        let text = readable(&s);
        assert_eq!(text.matches("destroyed").count(), 2, "{text}");
        assert!(
            line(&text, "jammed").contains(": robots 3, 7 (at most"),
            "{text}"
        );
    }

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(min_median_max(&mut [3.0, 1.0, 2.0]), (1.0, 2.0, 3.0));
        assert_eq!(min_median_max(&mut [4.0, 1.0, 2.0, 10.0]), (1.0, 3.0, 10.0));
        assert_eq!(min_median_max(&mut [5.0]), (5.0, 5.0, 5.0));
    }
}
