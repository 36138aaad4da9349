//! Consensus's law (MODEL.md "Tasks: consensus"): average consensus with
//! Metropolis's weights over the messages heard. A message is 16 bytes,
//! the sender's value then how many messages it heard, two little-endian
//! f64s; the robot holds still at the task's radar range.

/// The bytes of a message: `value`, then `heard`, little-endian f64s.
pub fn encode(value: f64, heard: usize) -> [u8; 16] {
    let mut out = [0; 16];
    out[..8].copy_from_slice(&value.to_le_bytes());
    out[8..].copy_from_slice(&(heard as f64).to_le_bytes());
    out
}

/// A message's value and count heard; None when it is not 16 bytes (a
/// message of another law, which the robot ignores).
pub fn decode(payload: &[u8]) -> Option<(f64, f64)> {
    let bytes: &[u8; 16] = payload.try_into().ok()?;
    let half = |i: usize| f64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    Some((half(0), half(8)))
}

/// x ← x + Σ_j (x_j − x) / (1 + max(d, d_j)) over the messages heard, in
/// their order (d: how many this robot heard, d_j: how many its sender
/// had). A sender that had heard nobody yet (d_j = 0, every robot's first
/// message) does not count in the sum: its weight would not be the one it
/// gives back, and the average would drift. A non-finite value is ignored.
pub fn update(value: f64, heard: &[(f64, f64)]) -> f64 {
    let d = heard.len() as f64;
    let mut next = value;
    for &(x, d_j) in heard {
        if x.is_finite() && d_j.is_finite() && d_j >= 1.0 {
            next += (x - value) / (1.0 + d.max(d_j));
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_read_back_and_others_are_ignored() {
        assert_eq!(decode(&encode(0.25, 3)), Some((0.25, 3.0)));
        assert_eq!(decode(b"short"), None);
    }

    #[test]
    fn a_connected_pair_or_triangle_keeps_its_average_and_converges() {
        // A path 0 - 1 - 2, everyone hearing its neighbours.
        let mut x = [0.0, 0.3, 0.9];
        let mean = x.iter().sum::<f64>() / 3.0;
        let neighbours: [&[usize]; 3] = [&[1], &[0, 2], &[1]];
        for _ in 0..200 {
            let degree: Vec<f64> = neighbours.iter().map(|n| n.len() as f64).collect();
            let next: Vec<f64> = (0..3)
                .map(|i| {
                    let heard: Vec<(f64, f64)> =
                        neighbours[i].iter().map(|&j| (x[j], degree[j])).collect();
                    update(x[i], &heard)
                })
                .collect();
            x.copy_from_slice(&next);
        }
        for v in x {
            assert!((v - mean).abs() < 1e-9, "{x:?} against {mean}");
        }
    }
}
