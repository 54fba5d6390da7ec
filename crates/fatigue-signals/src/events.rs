//! Events drawn from channels: the TTL sync line.

use crate::capture::Channel;

/// Time of the first upward crossing of `threshold_v` (linear interpolation between the two
/// samples around it), on the capture's time base. A line already high at the start does not
/// count: the take starts when the line is raised.
pub fn rising_edge(ttl: &Channel, threshold_v: f64) -> Option<f64> {
    let mut edge = RisingEdge::new(threshold_v);
    for &v in &ttl.samples {
        if edge.push(v) {
            break;
        }
    }
    edge.time_s(ttl.start_s, ttl.rate_hz)
}

/// [`rising_edge`] as the samples arrive, so a reader need not keep the TTL line.
#[derive(Debug, Clone)]
pub struct RisingEdge {
    threshold_v: f64,
    previous: Option<f64>,
    seen: usize,
    /// Sample index before the crossing, and the fraction of a step past it.
    found: Option<(usize, f64)>,
}

impl RisingEdge {
    pub fn new(threshold_v: f64) -> Self {
        RisingEdge {
            threshold_v,
            previous: None,
            seen: 0,
            found: None,
        }
    }

    /// The next sample; true once the edge is found (later samples change nothing).
    pub fn push(&mut self, v: f64) -> bool {
        if self.found.is_some() {
            return true;
        }
        if let Some(p) = self.previous {
            if p.is_finite() && v.is_finite() && p < self.threshold_v && v >= self.threshold_v {
                let frac = (self.threshold_v - p) / (v - p);
                self.found = Some((self.seen - 1, frac));
                return true;
            }
        }
        self.previous = Some(v);
        self.seen += 1;
        false
    }

    /// The edge's time for a line sampled at `rate_hz` from `start_s`.
    pub fn time_s(&self, start_s: f64, rate_hz: f64) -> Option<f64> {
        self.found
            .map(|(i, frac)| start_s + i as f64 / rate_hz + frac / rate_hz)
    }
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
