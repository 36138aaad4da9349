//! `velocity.csv`'s rows, frame by frame: frame k carries the velocity of
//! the step into it (k − 1 → k), which is row k − 1 of every robot alive
//! at tick k − 1. The final tick gets no row: no step follows it.

use swarm_results::VelocityRow;

use crate::Frame;

/// The rows each frame completes.
#[derive(Debug, Default)]
pub struct Velocities {
    /// The last frame's tick and who was alive at it.
    last: Option<(u64, Vec<bool>)>,
    rows: Vec<VelocityRow>,
}

impl Velocities {
    pub fn new() -> Self {
        Self::default()
    }

    /// The rows of the step that led to `frame` (none for a run's first
    /// frame).
    pub fn observe(&mut self, frame: &Frame) -> &[VelocityRow] {
        self.rows.clear();
        if let Some((tick, alive)) = &self.last
            && tick + 1 == frame.tick
        {
            for (index, v) in frame.velocities.iter().enumerate() {
                if alive.get(index) == Some(&true) {
                    self.rows
                        .push(VelocityRow::new(*tick, index as u32 + 1, v.to_array()));
                }
            }
        }
        let alive = frame.bodies.iter().map(|b| b.is_alive()).collect();
        self.last = Some((frame.tick, alive));
        &self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::{Body, DVec3, DeathCause};

    fn frame(tick: u64, alive: &[bool], velocities: &[f64]) -> Frame {
        let mut f = Frame::new(alive.len());
        f.tick = tick;
        for &a in alive {
            let mut body = Body::new(DVec3::ZERO, 5.0);
            if !a {
                body.destroy(DeathCause::Scheduled);
            }
            f.bodies.push(body);
        }
        f.velocities = velocities
            .iter()
            .map(|&x| DVec3::new(x, 0.0, 0.0))
            .collect();
        f
    }

    #[test]
    fn a_frame_completes_the_rows_of_the_tick_before_for_the_robots_alive_then() {
        let mut v = Velocities::new();
        assert!(
            v.observe(&frame(0, &[true, true, false], &[0.0; 3]))
                .is_empty()
        );
        // Robot 2 is destroyed at tick 1 after moving into it: its row of
        // tick 0 is kept; robot 3 was dead at tick 0.
        let rows = v
            .observe(&frame(1, &[true, false, false], &[0.1, 0.2, 0.0]))
            .to_vec();
        assert_eq!(
            rows,
            [
                VelocityRow::new(0, 1, [0.1, 0.0, 0.0]),
                VelocityRow::new(0, 2, [0.2, 0.0, 0.0])
            ]
        );
        let rows = v
            .observe(&frame(2, &[true, false, false], &[0.3, 0.0, 0.0]))
            .to_vec();
        assert_eq!(rows, [VelocityRow::new(1, 1, [0.3, 0.0, 0.0])]);
    }
}
