//! The axis of one straight of wire from its scan points, with how sure it is: a line
//! for centre-line points, a cylinder of the wire's known radius for a surface cloud
//! (a depth camera sees only the half facing it, whose points lie a radius in front of
//! the axis, not on it), each with the standard deviation of its direction.

use crate::geom::Vec3;

/// A straight's fitted axis.
#[derive(Clone, Copy, Debug)]
pub struct AxisFit {
    pub centre: Vec3,
    pub dir: Vec3,
    /// Standard deviation of the direction, each way across it (rad).
    pub sigma: f64,
}

/// Refines the line `(centre, dir)` through `points` into the wire's axis: a cylinder
/// of `radius` (m) when `radius > 0`, else the line itself. `None` when the points do
/// not pin an axis down.
pub fn axis_fit(points: &[Vec3], (centre, dir): (Vec3, Vec3), radius: f64) -> Option<AxisFit> {
    if points.len() < 8 {
        return None;
    }
    if radius <= 0.0 {
        return line_spread(points, centre, dir);
    }
    let mut kept = points.to_vec();
    let mut fit = cylinder(&kept, centre, dir, radius)?;
    // Strays near the wire: dropped once, beyond three robust deviations.
    let residuals: Vec<f64> = kept.iter().map(|&p| residual(p, &fit, radius)).collect();
    let mut sorted: Vec<f64> = residuals.iter().map(|r| r.abs()).collect();
    sorted.sort_by(f64::total_cmp);
    let cut = (3.0 * 1.4826 * sorted[sorted.len() / 2]).max(0.02e-3);
    kept = kept
        .into_iter()
        .zip(&residuals)
        .filter(|(_, r)| r.abs() <= cut)
        .map(|(p, _)| p)
        .collect();
    if kept.len() >= 8 {
        fit = cylinder(&kept, fit.centre, fit.dir, radius)?;
    }
    Some(fit)
}

fn residual(p: Vec3, fit: &AxisFit, radius: f64) -> f64 {
    let d = p - fit.centre;
    (d - fit.dir * d.dot(fit.dir)).length() - radius
}

/// A line's direction spread from its points' scatter about it: σ / √Σ(t − t̄)².
fn line_spread(points: &[Vec3], centre: Vec3, dir: Vec3) -> Option<AxisFit> {
    let n = points.len() as f64;
    let t: Vec<f64> = points.iter().map(|&p| (p - centre).dot(dir)).collect();
    let mean = t.iter().sum::<f64>() / n;
    let sxx: f64 = t.iter().map(|x| (x - mean).powi(2)).sum();
    let off2: f64 = points
        .iter()
        .map(|&p| {
            let d = p - centre;
            (d - dir * d.dot(dir)).length_squared()
        })
        .sum();
    // Two components across the line share the scatter.
    let sigma = (off2 / (2.0 * (n - 2.0))).sqrt();
    (sxx > 0.0).then(|| AxisFit {
        centre,
        dir,
        sigma: sigma / sxx.sqrt(),
    })
}

/// Two unit vectors across `u`.
fn across(u: Vec3) -> (Vec3, Vec3) {
    let helper = if u.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let e1 = u.cross(helper).normalize();
    (e1, u.cross(e1))
}

/// Least squares of |distance to the axis| − radius over the axis (a point across it
/// and two tilts), by Gauss–Newton from the circle that best fits the points seen down
/// the line (Kåsa's algebraic fit).
fn cylinder(points: &[Vec3], centre: Vec3, dir: Vec3, radius: f64) -> Option<AxisFit> {
    let (e1, e2) = across(dir);
    let start = kasa(points, centre, e1, e2)?;
    let mut params = [start.0, start.1, 0.0, 0.0];
    let axis = |q: &[f64; 4]| -> (Vec3, Vec3) {
        (
            centre + e1 * q[0] + e2 * q[1],
            (dir + e1 * q[2] + e2 * q[3]).normalize(),
        )
    };
    let residuals = |q: &[f64; 4]| -> Vec<f64> {
        let (c, u) = axis(q);
        points
            .iter()
            .map(|&p| {
                let d = p - c;
                (d - u * d.dot(u)).length() - radius
            })
            .collect()
    };
    let mut jtj = [[0.0; 4]; 4];
    let mut rss = 0.0;
    for _ in 0..20 {
        let r0 = residuals(&params);
        let h = 1e-7;
        let columns: Vec<Vec<f64>> = (0..4)
            .map(|k| {
                let mut q = params;
                q[k] += h;
                residuals(&q)
                    .iter()
                    .zip(&r0)
                    .map(|(a, b)| (a - b) / h)
                    .collect()
            })
            .collect();
        let mut jtr = [0.0; 4];
        for (i, ji) in columns.iter().enumerate() {
            for (k, jk) in columns.iter().enumerate() {
                jtj[i][k] = ji.iter().zip(jk).map(|(a, b)| a * b).sum();
            }
            jtr[i] = ji.iter().zip(&r0).map(|(a, b)| a * b).sum();
        }
        rss = r0.iter().map(|r| r * r).sum();
        let step = solve4(jtj, jtr.map(|x| -x))?;
        for k in 0..4 {
            params[k] += step[k];
        }
        if step.iter().map(|s| s.abs()).fold(0.0, f64::max) < 1e-12 {
            break;
        }
    }
    let n = points.len() as f64;
    let variance = rss / (n - 4.0).max(1.0);
    // The tilts' variances: the diagonal of (JᵀJ)⁻¹ times the residuals' variance.
    let tilt = |k: usize| {
        let mut unit = [0.0; 4];
        unit[k] = 1.0;
        solve4(jtj, unit).map(|col| col[k] * variance)
    };
    let (a, b) = (tilt(2)?, tilt(3)?);
    let (c, u) = axis(&params);
    Some(AxisFit {
        centre: c,
        dir: u,
        sigma: a.max(b).max(0.0).sqrt(),
    })
}

/// The circle (centre across the line) that best fits the points' projections, in the
/// (e1, e2) plane through `centre`.
fn kasa(points: &[Vec3], centre: Vec3, e1: Vec3, e2: Vec3) -> Option<(f64, f64)> {
    // Minimise Σ (x² + y² + D x + E y + F)²: three normal equations.
    let mut m = [[0.0; 3]; 3];
    let mut v = [0.0; 3];
    for &p in points {
        let d = p - centre;
        let (x, y) = (d.dot(e1), d.dot(e2));
        let row = [x, y, 1.0];
        let rhs = -(x * x + y * y);
        for i in 0..3 {
            for k in 0..3 {
                m[i][k] += row[i] * row[k];
            }
            v[i] += row[i] * rhs;
        }
    }
    let mut a = [[0.0; 4]; 4];
    let mut b = [0.0; 4];
    for i in 0..3 {
        a[i][..3].copy_from_slice(&m[i]);
        b[i] = v[i];
    }
    a[3][3] = 1.0;
    let s = solve4(a, b)?;
    Some((-s[0] / 2.0, -s[1] / 2.0))
}

/// `a x = b` by Gaussian elimination with partial pivoting; `None` when singular.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let s: f64 = (row + 1..4).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A half-cylinder's points, as a camera sees them, give back the axis (not the
    /// points' own centre line, which lies 2r/π in front of it).
    #[test]
    fn a_half_seen_wire_gives_its_axis() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(4);
        let (r, dir) = (0.8e-3, Vec3::new(1.0, 0.2, -0.1).normalize());
        let (e1, e2) = across(dir);
        let axis_point = Vec3::new(0.01, -0.02, 0.3);
        let points: Vec<Vec3> = (0..2000)
            .map(|_| {
                let t = rng.random_range(0.0..0.02);
                let phi: f64 = rng.random_range(-1.5..1.5);
                let noise = crate::measure::synthetic::gauss(&mut rng) * 0.05e-3;
                axis_point + dir * t + (e1 * phi.cos() + e2 * phi.sin()) * (r + noise)
            })
            .collect();
        let (c, axes, _) = crate::geom::linalg::principal_axes(&points);
        let u = axes.x_axis.normalize();
        let u = if u.dot(dir) < 0.0 { -u } else { u };
        let fit = axis_fit(&points, (c, u), r).unwrap();
        let d = fit.centre - axis_point;
        assert!((d - dir * d.dot(dir)).length() < 0.02e-3, "{:?}", d);
        assert!(fit.dir.dot(dir).acos() < 3.0 * fit.sigma + 1e-6);
        assert!(fit.sigma > 0.0 && fit.sigma < 1e-3);
    }
}
