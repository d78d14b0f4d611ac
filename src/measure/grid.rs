//! Nearest model point to a query, on a dense uniform grid over the model's box (the
//! model is a sampled wire of a few thousand points; queries are scan points, up to
//! hundreds of thousands, many of them strays far from it).

use crate::geom::Vec3;

pub struct Grid {
    cell: f64,
    lo: Vec3,
    dims: [i64; 3],
    /// Cell k's points are `index[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    index: Vec<u32>,
    pub points: Vec<Vec3>,
}

/// Beyond this many rings a query scans a thinned copy of the points instead (a wide
/// search early in registration needs no precision).
const MAX_RINGS: i64 = 4;
/// The thinned copy keeps every this-many-th point.
const THIN: usize = 4;

impl Grid {
    pub fn new(points: Vec<Vec3>, cell: f64) -> Grid {
        let lo = points
            .iter()
            .copied()
            .fold(Vec3::splat(f64::INFINITY), Vec3::min);
        let hi = points
            .iter()
            .copied()
            .fold(Vec3::splat(f64::NEG_INFINITY), Vec3::max);
        let span = ((hi - lo) / cell).floor();
        let dims = [span.x as i64 + 1, span.y as i64 + 1, span.z as i64 + 1];
        let total = (dims[0] * dims[1] * dims[2]) as usize;
        let mut count = vec![0u32; total + 1];
        let cell_of = |p: Vec3| {
            let k = ((p - lo) / cell).floor();
            let (x, y, z) = (
                (k.x as i64).clamp(0, dims[0] - 1),
                (k.y as i64).clamp(0, dims[1] - 1),
                (k.z as i64).clamp(0, dims[2] - 1),
            );
            ((x * dims[1] + y) * dims[2] + z) as usize
        };
        for p in &points {
            count[cell_of(*p) + 1] += 1;
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let start = count.clone();
        let mut fill = count;
        let mut index = vec![0u32; points.len()];
        for (i, p) in points.iter().enumerate() {
            let c = cell_of(*p);
            index[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Grid {
            cell,
            lo,
            dims,
            start,
            index,
            points,
        }
    }

    /// The nearest point within `max` (m), with its distance.
    pub fn nearest(&self, q: Vec3, max: f64) -> Option<(usize, f64)> {
        let rings = (max / self.cell).ceil() as i64 + 1;
        if rings > MAX_RINGS {
            return self
                .points
                .iter()
                .enumerate()
                .step_by(THIN)
                .map(|(i, p)| (i, p.distance(q)))
                .filter(|(_, d)| *d <= max)
                .min_by(|a, b| a.1.total_cmp(&b.1));
        }
        let f = ((q - self.lo) / self.cell).floor();
        let k = [f.x as i64, f.y as i64, f.z as i64];
        // Entirely outside the model's box grown by the search: nothing near.
        if (0..3).any(|a| k[a] < -rings || k[a] >= self.dims[a] + rings) {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        for r in 0..=rings {
            // Everything in ring r is at least (r − 1)·cell away.
            if let Some((_, d)) = best
                && d < (r as f64 - 1.0) * self.cell
            {
                break;
            }
            let range = |a: usize| (k[a] - r).max(0)..=(k[a] + r).min(self.dims[a] - 1);
            for x in range(0) {
                for y in range(1) {
                    for z in range(2) {
                        let ring = (x - k[0]).abs().max((y - k[1]).abs()).max((z - k[2]).abs());
                        if ring != r {
                            continue;
                        }
                        let c = ((x * self.dims[1] + y) * self.dims[2] + z) as usize;
                        for &i in &self.index[self.start[c] as usize..self.start[c + 1] as usize] {
                            let d = self.points[i as usize].distance(q);
                            if d <= max && best.is_none_or(|(_, b)| d < b) {
                                best = Some((i as usize, d));
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn agrees_with_brute_force() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let pts: Vec<Vec3> = (0..500)
            .map(|k| Vec3::new(k as f64 * 1e-4, (k as f64 * 0.01).sin() * 0.01, 0.0))
            .collect();
        let grid = Grid::new(pts.clone(), 2e-3);
        for _ in 0..2000 {
            let q = Vec3::new(
                rng.random_range(-0.01..0.06),
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.01..0.01),
            );
            let want = pts
                .iter()
                .map(|p| p.distance(q))
                .fold(f64::INFINITY, f64::min);
            match grid.nearest(q, 5e-3) {
                Some((_, d)) => assert!((d - want).abs() < 1e-15),
                None => assert!(want > 5e-3),
            }
        }
    }
}
