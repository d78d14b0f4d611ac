//! The predicted error envelope of a planned part: how far from the planned shape a
//! real part may come when each bend's released angle scatters about the material's
//! law by its stated (or calibrated) σ. Monte Carlo over the exact forward model: each
//! sample draws independent N(0, σ) angle errors, keeps the wound lengths, and measures
//! how far every point of the wire moves (the held end fixed, as in the cell).

use super::document::Envelope;
use crate::bend::{BendSet, forward_chain};
use crate::measure::synthetic::gauss;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Samples drawn (the 95th percentile of 400 is within a few percent).
const SAMPLES: usize = 400;
/// Points along the wire where the envelope is reported.
const STATIONS: usize = 200;
pub const CONFIDENCE: f64 = 0.95;

pub fn envelope(set: &BendSet, sigma_deg: f64, seed: u64) -> Envelope {
    let nominal = forward_chain(set);
    let length = set.stock_length;
    let s: Vec<f64> = (0..=STATIONS)
        .map(|k| length * k as f64 / STATIONS as f64)
        .collect();
    let base: Vec<_> = s.iter().map(|&q| nominal.point_at(q)).collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let sigma = sigma_deg.to_radians();
    let mut per_station: Vec<Vec<f64>> = vec![Vec::with_capacity(SAMPLES); s.len()];
    let mut worst = Vec::with_capacity(SAMPLES);
    for _ in 0..SAMPLES {
        let mut bent = set.clone();
        for b in &mut bent.bends {
            b.angle += gauss(&mut rng) * sigma * b.angle.signum();
        }
        let chain = forward_chain(&bent);
        let mut max = 0.0f64;
        for (k, &q) in s.iter().enumerate() {
            let d = chain.point_at(q).distance(base[k]);
            per_station[k].push(d);
            max = max.max(d);
        }
        worst.push(max);
    }
    let quantile = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[((v.len() as f64 * CONFIDENCE) as usize).min(v.len() - 1)]
    };
    Envelope {
        confidence: CONFIDENCE,
        sigma_deg,
        deviation: quantile(&mut worst),
        s,
        radius: per_station.iter_mut().map(quantile).collect(),
    }
}
