//! First contact of a roller with a wire arc that is not a circle in the bending plane
//! (its axis tilted by an earlier rotation, or a helix from a lift), converged on the
//! arc itself rather than on its chords.
//!
//! Seen from above, a vertical roller of radius r touches the wire (radius w) where the
//! horizontal distance from the roller's axis to the wire's centre line is r + w = ρ:
//! the distance from a point to a vertical line is its horizontal distance. So the
//! contact is where the roller centre's path first comes within ρ of the arc's
//! projection on the bending plane, restricted to the rollers' slab.

use crate::geom::Piece;
use glamx::DVec2 as Vec2;

/// The projection of one arc piece on the bending plane, where it lies in the slab.
#[derive(Clone, Debug)]
pub struct TiltedArc {
    piece: Piece,
    /// Arc length into the piece of each sample, its projection, and whether it lies
    /// within the slab.
    samples: Vec<(f64, Vec2, bool)>,
    half_height: f64,
}

/// Samples are at most this far apart along the arc (m) and this much of its turning
/// apart (rad): fine enough that the nearest point of the arc to any point lies between
/// the neighbours of the nearest sample.
const SAMPLE_LENGTH: f64 = 0.5e-3;
const SAMPLE_TURN: f64 = 0.05;

/// The punch's travel is converged until the gap is below this (m).
const GAP: f64 = 1e-10;

impl TiltedArc {
    /// `piece` in the bender's frame; `None` when no part of it is in the slab.
    pub fn new(piece: Piece, half_height: f64) -> Option<TiltedArc> {
        let turn = piece.screw.map_or(0.0, |s| (s.rate * piece.length).abs());
        let n = ((piece.length / SAMPLE_LENGTH)
            .max(turn / SAMPLE_TURN)
            .ceil() as usize)
            .max(2);
        let samples: Vec<(f64, Vec2, bool)> = (0..=n)
            .map(|k| {
                let sigma = piece.length * k as f64 / n as f64;
                let p = piece.frame_at(sigma).pos;
                (sigma, p.truncate(), p.z.abs() <= half_height)
            })
            .collect();
        samples.iter().any(|s| s.2).then_some(TiltedArc {
            piece,
            samples,
            half_height,
        })
    }

    /// Horizontal distance from `p` to the arc's part in the slab (m).
    pub fn distance(&self, p: Vec2) -> f64 {
        let Some((k, best)) = self
            .samples
            .iter()
            .enumerate()
            .filter(|(_, s)| s.2)
            .map(|(k, s)| (k, s.1.distance_squared(p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return f64::INFINITY;
        };
        let lo = self.samples[k.saturating_sub(1)].0;
        let hi = self.samples[(k + 1).min(self.samples.len() - 1)].0;
        let refined = self.nearest_between(p, lo, hi);
        let q = self.piece.frame_at(refined).pos;
        if q.z.abs() <= self.half_height {
            best.min(q.truncate().distance_squared(p)).sqrt()
        } else {
            best.sqrt()
        }
    }

    /// The arc length in `lo..=hi` whose projection is nearest `p`: a golden-section
    /// search (the squared distance is unimodal between a sample's neighbours).
    fn nearest_between(&self, p: Vec2, mut lo: f64, mut hi: f64) -> f64 {
        let f = |sigma: f64| {
            self.piece
                .frame_at(sigma)
                .pos
                .truncate()
                .distance_squared(p)
        };
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        while hi - lo > 1e-12 {
            if f1 < f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
        (lo + hi) / 2.0
    }
}

/// Travel `u ∈ [0, max_travel]` at which the point `c·(cos(a0 + dir·u), sin(a0 + dir·u))`
/// first comes within `rho` of `arc`; `Some(0.0)` if it starts there.
///
/// Sphere tracing: the point moves `c` per radian, so while it is a gap `g` beyond `rho`
/// it cannot touch before `g / c` more travel; each step goes exactly that far, which
/// converges on the first contact from before it and never passes it.
pub fn first_contact_tilted(
    c: f64,
    a0: f64,
    dir: f64,
    max_travel: f64,
    arc: &TiltedArc,
    rho: f64,
) -> Option<f64> {
    let at = |u: f64| Vec2::from_angle(a0 + dir * u) * c;
    let mut u = 0.0;
    for _ in 0..100_000 {
        let gap = arc.distance(at(u)) - rho;
        if gap <= GAP {
            return Some(u);
        }
        u += gap / c;
        if u > max_travel {
            return None;
        }
    }
    // A graze that never closes within the iterations: no contact.
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Frame, Screw, Vec3};

    /// A quarter turn of radius 10.8 mm about an axis tilted `tilt` from vertical, with
    /// `advance` along it, starting near the roller circle.
    fn arc(tilt: f64, advance: f64, start: Vec3) -> Piece {
        let axis = Vec3::new(tilt.sin(), 0.0, tilt.cos());
        let axis_point = start - Vec3::new(0.0, 10.8e-3, 0.0);
        Piece {
            s0: 0.0,
            length: 10.8e-3 * 1.6,
            start: Frame::from_translation(start),
            screw: Some(Screw {
                axis_point,
                axis,
                rate: 1.0 / 10.8e-3,
                advance,
            }),
        }
    }

    /// The first travel at which a sweep of the roller (1 mrad steps, then 1 µrad in the
    /// step that met) meets the arc drawn as 2000 chords: an independent measure of the
    /// same contact.
    fn swept(c: f64, a0: f64, piece: &Piece, rho: f64, h: f64) -> Option<f64> {
        let pts: Vec<Vec3> = (0..=2000)
            .map(|k| piece.frame_at(piece.length * k as f64 / 2000.0).pos)
            .collect();
        let segs: Vec<[Vec2; 2]> = pts
            .windows(2)
            .filter(|w| w[0].z.abs() <= h && w[1].z.abs() <= h)
            .map(|w| [w[0].truncate(), w[1].truncate()])
            .collect();
        let meets = |u: f64| {
            let q = Vec2::from_angle(a0 + u) * c;
            segs.iter()
                .any(|s| super::super::contact::point_segment(q, s[0], s[1]) <= rho)
        };
        let coarse = (0..=3000).map(|i| i as f64 * 1e-3).find(|&u| meets(u))?;
        if coarse == 0.0 {
            return Some(0.0);
        }
        (0..=1000)
            .map(|i| coarse - 1e-3 + i as f64 * 1e-6)
            .find(|&u| meets(u))
    }

    #[test]
    fn the_traced_contact_agrees_with_a_dense_sweep_on_tilted_and_helical_arcs() {
        let (c, rho, h) = (23.5e-3, 7.3e-3, 20e-3);
        let mut met = 0;
        for (tilt, advance) in [(0.3, 0.0), (0.8, 0.0), (0.5, 0.2), (1.2, -0.1)] {
            for start in [Vec3::new(0.0, 0.04, 0.0), Vec3::new(-0.02, 0.035, 0.002)] {
                let piece = arc(tilt, advance, start);
                let tilted = TiltedArc::new(piece, h).unwrap();
                let traced = first_contact_tilted(c, 0.2, 1.0, 3.0, &tilted, rho);
                let dense = swept(c, 0.2, &piece, rho, h);
                match (traced, dense) {
                    (Some(t), Some(d)) => {
                        met += 1;
                        // The sweep's last step is 1 µrad.
                        assert!((t - d).abs() < 2e-6, "{tilt} {advance}: {t} vs {d}");
                    }
                    (None, None) => {}
                    other => panic!("{tilt} {advance} {start}: {other:?}"),
                }
            }
        }
        assert!(met >= 4, "the cases must mostly meet the arc: {met}");
    }

    #[test]
    fn the_nearest_point_is_converged_beyond_the_samples() {
        let piece = arc(0.6, 0.05, Vec3::new(0.0, 0.04, 0.0));
        let tilted = TiltedArc::new(piece, 1.0).unwrap();
        let p = Vec2::new(0.01, 0.02);
        let dense = (0..=200_000)
            .map(|k| {
                piece
                    .frame_at(piece.length * k as f64 / 200_000.0)
                    .pos
                    .truncate()
                    .distance(p)
            })
            .fold(f64::INFINITY, f64::min);
        assert!((tilted.distance(p) - dense).abs() < 1e-9);
        assert!(tilted.distance(p) <= dense + 1e-12);
    }
}
