//! Scans made from a bend set's shape, for tests, benchmarks and trying `measure`
//! without a scanner: centre-line points, or a one-sided surface cloud with stray
//! points, with Gaussian noise, placed at a pose. Seeded by the caller's RNG.

use crate::bend::{BendSet, forward_chain};
use crate::geom::{Frame, Vec3};
use rand::Rng;

/// A standard normal sample.
pub fn gauss(rng: &mut impl Rng) -> f64 {
    rng.sample(rand_distr::StandardNormal)
}

fn jitter(rng: &mut impl Rng, sigma: f64) -> Vec3 {
    Vec3::new(gauss(rng), gauss(rng), gauss(rng)) * sigma
}

/// Centre-line points every `spacing` (m) with noise `sigma` (m), placed by `pose`.
pub fn centreline_scan(
    set: &BendSet,
    pose: &Frame,
    spacing: f64,
    sigma: f64,
    rng: &mut impl Rng,
) -> Vec<Vec3> {
    let chain = forward_chain(set);
    let n = (chain.length() / spacing) as usize;
    (0..=n)
        .map(|k| {
            let p = chain.frame_at(k as f64 * spacing).pos + jitter(rng, sigma);
            pose.point(p)
        })
        .collect()
}

/// `count` points on the wire's surface facing `view` (a unit direction in wire
/// coordinates: the camera looks along −view), noise `sigma` (m), and a `stray`
/// fraction of them uniform in the part's box grown by 20 mm; placed by `pose`.
pub fn surface_scan(
    set: &BendSet,
    pose: &Frame,
    view: Vec3,
    count: usize,
    sigma: f64,
    stray: f64,
    rng: &mut impl Rng,
) -> Vec<Vec3> {
    let chain = forward_chain(set);
    let length = chain.length();
    let r = set.wire_diameter / 2.0;
    let strays = (count as f64 * stray) as usize;
    let mut out = Vec::with_capacity(count);
    let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
    while out.len() < count - strays {
        let f = chain.frame_at(rng.random_range(0.0..length));
        let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let n = f.x() * phi.cos() + f.z() * phi.sin();
        if n.dot(view) <= 0.0 {
            continue;
        }
        let p = f.pos + n * r + jitter(rng, sigma);
        lo = lo.min(p);
        hi = hi.max(p);
        out.push(p);
    }
    let grow = Vec3::splat(0.02);
    let (lo, hi) = (lo - grow, hi + grow);
    for _ in 0..strays {
        out.push(Vec3::new(
            rng.random_range(lo.x..hi.x),
            rng.random_range(lo.y..hi.y),
            rng.random_range(lo.z..hi.z),
        ));
    }
    out.iter().map(|&p| pose.point(p)).collect()
}
