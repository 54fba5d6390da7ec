//! Events drawn from channels: the TTL sync line.

use crate::capture::Channel;

/// Time of the first upward crossing of `threshold_v` (linear interpolation between the two
/// samples around it), on the capture's time base. A line already high at the start does not
/// count: the take starts when the line is raised.
pub fn rising_edge(ttl: &Channel, threshold_v: f64) -> Option<f64> {
    let x = &ttl.samples;
    (1..x.len())
        .find(|&i| {
            x[i - 1].is_finite()
                && x[i].is_finite()
                && x[i - 1] < threshold_v
                && x[i] >= threshold_v
        })
        .map(|i| {
            let frac = (threshold_v - x[i - 1]) / (x[i] - x[i - 1]);
            ttl.time_of(i - 1) + frac / ttl.rate_hz
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capture::Role;

    #[test]
    fn rising_edge_is_interpolated() {
        let ttl = Channel {
            name: "ttl".into(),
            role: Role::Ttl,
            unit: "V".into(),
            rate_hz: 10.0,
            start_s: 1.0,
            samples: vec![5.0, 0.0, 0.0, 0.0, 5.0, 5.0],
        };
        // 0 -> 5 V between samples 3 and 4: 2.5 V is halfway, at 1.0 + 0.35 s.
        assert!((rising_edge(&ttl, 2.5).unwrap() - 1.35).abs() < 1e-12);
        assert_eq!(rising_edge(&ttl, 6.0), None);
    }
}
