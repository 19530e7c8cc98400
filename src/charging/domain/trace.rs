//! The speed trace of a sampled trip (MODEL.md §15.3, **Decision**): by
//! its mean speed, Artemis urban (< 35 km/h), rural (35–75) or motorway
//! 130 (≥ 75), repeated and cut at the first sample where the distance is
//! reached, then a deceleration at 1.5 m/s² to standstill. Pure.

use crate::cycles::{Cycle, CycleError};

/// Deceleration to standstill after the cut, m/s².
const STOP_DECEL_MPS2: f64 = 1.5;

/// One base cycle with its cumulative distance per sample.
#[derive(Debug, Clone)]
struct Base {
    name: &'static str,
    /// Speeds at 1 Hz, m/s (first and last sample at standstill).
    speed: Vec<f64>,
}

/// The three Artemis traces, ready to cut.
#[derive(Debug, Clone)]
pub struct Traces {
    bases: [Base; 3],
}

impl Traces {
    /// The built-in Artemis urban, rural and motorway 130 cycles.
    pub fn new() -> Result<Self, CycleError> {
        let load = |name: &'static str| -> Result<Base, CycleError> {
            Ok(Base {
                name,
                speed: Cycle::builtin(name)?.speed_mps,
            })
        };
        Ok(Self {
            bases: [
                load("artemis_urban")?,
                load("artemis_rural")?,
                load("artemis_motorway130")?,
            ],
        })
    }

    /// Which base a trip of mean speed `kmh` takes (0 urban, 1 rural, 2 motorway).
    pub fn pick(kmh: f64) -> usize {
        if kmh < 35.0 {
            0
        } else if kmh < 75.0 {
            1
        } else {
            2
        }
    }

    /// Name of base `i`.
    pub fn name(&self, i: usize) -> &'static str {
        self.bases[i].name
    }

    /// Fills `out` with the trace (m/s at 1 Hz) of a trip of `distance_m` on
    /// base `i`: the base repeated (consecutive repetitions share their
    /// standstill sample) up to the first sample whose distance (trapezoid
    /// rule) reaches `distance_m`, then the stop. Returns the trace's distance, m.
    pub fn build(&self, i: usize, distance_m: f64, out: &mut Vec<f64>) -> f64 {
        let speed = &self.bases[i].speed;
        out.clear();
        out.push(0.0);
        let mut s = 0.0;
        let mut v = 0.0;
        'outer: loop {
            for &next in &speed[1..] {
                s += 0.5 * (v + next);
                v = next;
                out.push(v);
                if s >= distance_m {
                    break 'outer;
                }
            }
        }
        while v > 0.0 {
            let next = (v - STOP_DECEL_MPS2).max(0.0);
            s += 0.5 * (v + next);
            v = next;
            out.push(v);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn traces_reach_the_distance_and_stop() {
        let t = Traces::new().unwrap();
        let mut out = Vec::new();
        for (i, d) in [(0, 300.0), (0, 12_000.0), (1, 5_000.0), (2, 80_000.0)] {
            let s = t.build(i, d, &mut out);
            assert!(s >= d, "{i} {d} {s}");
            assert_eq!(*out.last().unwrap(), 0.0);
            assert_eq!(out[0], 0.0);
            // The trace's own distance equals the trapezoid sum returned.
            let sum: f64 = out.windows(2).map(|w| 0.5 * (w[0] + w[1])).sum();
            assert!((sum - s).abs() < 1e-6 * s.max(1.0));
            // Past the distance only the stop: at most v/1.5 + 1 samples.
            let vmax = out.iter().cloned().fold(0.0, f64::max);
            assert!(s - d <= vmax + vmax * vmax / (2.0 * STOP_DECEL_MPS2) + vmax);
        }
        assert_eq!(Traces::pick(20.0), 0);
        assert_eq!(Traces::pick(35.0), 1);
        assert_eq!(Traces::pick(75.0), 2);
    }
}
