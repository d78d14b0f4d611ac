use crate::robot::{JointLimits, Joints};

/// A joint trajectory: samples of time (s) and joint positions (rad).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub q: Vec<Joints>,
}

impl Trajectory {
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
}

/// Times a piecewise-linear joint path: each segment is a straight joint-space move that
/// starts and ends at rest, with a trapezoidal (or triangular) speed profile whose
/// slowest joint sets the pace, never exceeding any joint's velocity or acceleration
/// limit. Sampled every `dt` seconds (plus every waypoint).
pub fn time_parameterise(path: &[Joints], limits: &JointLimits, dt: f64) -> Trajectory {
    let mut out = Trajectory::default();
    let Some(first) = path.first() else {
        return out;
    };
    out.t.push(0.0);
    out.q.push(*first);
    let mut t0 = 0.0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        // Progress s ∈ [0, 1] along the segment; joint i moves |Δ_i|·s. Limits on s:
        let mut vmax = f64::INFINITY;
        let mut amax = f64::INFINITY;
        for i in 0..6 {
            let d = (b[i] - a[i]).abs();
            if d > 0.0 {
                vmax = vmax.min(limits.velocity[i] / d);
                amax = amax.min(limits.acceleration[i] / d);
            }
        }
        if !vmax.is_finite() {
            continue; // a repeated waypoint
        }
        // Trapezoid on s from 0 to 1 (triangle when the cruise speed is never reached).
        let (ta, tc, peak) = if vmax * vmax / amax >= 1.0 {
            let ta = (1.0 / amax).sqrt();
            (ta, 0.0, amax * ta)
        } else {
            let ta = vmax / amax;
            (ta, 1.0 / vmax - ta, vmax)
        };
        let total = 2.0 * ta + tc;
        let s_at = |t: f64| {
            if t < ta {
                0.5 * amax * t * t
            } else if t < ta + tc {
                0.5 * amax * ta * ta + peak * (t - ta)
            } else {
                let r = total - t;
                1.0 - 0.5 * amax * r * r
            }
        };
        let n = ((total / dt).ceil() as usize).max(1);
        for k in 1..=n {
            let t = total * k as f64 / n as f64;
            let s = s_at(t).clamp(0.0, 1.0);
            out.t.push(t0 + t);
            out.q
                .push(std::array::from_fn(|i| a[i] + s * (b[i] - a[i])));
        }
        t0 += total;
    }
    out
}
