//! A run's summary for a person (`swarm run` without `--json`).

use swarm_results::Summary;

pub fn readable(s: &Summary) -> String {
    let result = match s.rendezvous_time_s {
        _ if s.interrupted => format!("interrupted at tick {}, no rendezvous by then", s.ticks),
        Some(t) => format!("rendezvous at t = {t:.1} s (tick {})", s.ticks),
        None => format!(
            "no rendezvous within {:.1} s ({} ticks)",
            s.horizon_s, s.ticks
        ),
    };
    let ranges: Vec<String> = s
        .final_ranges()
        .into_iter()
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
    if let Some(t) = s.timing.as_ref().filter(|t| t.stalled_ticks > 0) {
        text.push_str(&format!(
            "  stalls         {} ticks the emulator itself published after their cutoff: \
             {} missed and {} late commands, not charged to the robots (who missed {} and were late {} on their own)\n",
            t.stalled_ticks, t.missed_during_stalls, t.late_during_stalls, t.missed, t.late
        ));
    }
    let c = s.corrected_commands;
    if !c.is_zero() {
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
    for j in &s.jams {
        let ids: Vec<String> = j.robots.iter().map(u32::to_string).collect();
        text.push_str(&format!(
            "  jammed         ticks {}..{} within {} km of {:?}: robots {} (at most {} at once)\n",
            j.tick,
            j.until_tick,
            j.radius_km,
            j.center_km,
            if ids.is_empty() {
                "none".into()
            } else {
                ids.join(", ")
            },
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
    text
}
