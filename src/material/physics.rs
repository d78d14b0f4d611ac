//! Springback of a round wire from its elastic modulus and yield stress.
//!
//! Bending to the centre-line curvature κ = 1/R and letting go unloads elastically:
//! the curvature drops by Δκ = M(κ) / (E·I), I = π d⁴/64, while the wound arc keeps its
//! length, so the released angle is θ = θ_c · (1 − R·Δκ). M(κ) is the moment of an
//! elastic–perfectly-plastic round section with an elastic core of half-depth
//! c = ε_y / κ (closed form below). For c → 0 it is the fully plastic moment
//! M_p = σ_y d³/6 of the textbook estimate Δκ = 32 σ_y / (3π E d); the core matters on
//! large rollers and soft, thin wire, where the plain formula over-predicts springback.
//! Strain hardening and the Bauschinger effect are neglected: that is what the linear
//! and table laws (calibrated from coupons) are for.

/// Bending moment (N·m) of a round section of radius `a` (m) bent to curvature `kappa`
/// (1/m), elastic–perfectly-plastic with modulus `e` and yield stress `sy` (Pa).
pub fn moment(a: f64, kappa: f64, e: f64, sy: f64) -> f64 {
    let c = sy / (e * kappa);
    if c >= a {
        return e * kappa * std::f64::consts::PI * a.powi(4) / 4.0;
    }
    // M = 4 σ_y [ ((2c² − a²)·√(a² − c²) + a⁴·asin(c/a)/c) / 8 + (a² − c²)^{3/2} / 3 ]:
    // the elastic core |y| < c carries σ_y·y/c, the rest ±σ_y, over the width 2√(a² − y²).
    let root = (a * a - c * c).sqrt();
    let core = if c > 0.0 {
        ((2.0 * c * c - a * a) * root + a.powi(4) * (c / a).asin() / c) / 8.0
    } else {
        0.0
    };
    4.0 * sy * (core + root.powi(3) / 3.0)
}

/// Ratio released / commanded angle for a wire of diameter `d` bent at centre-line
/// radius `r` (m), or why the wire does not take a permanent bend there.
pub fn springback_gain(d: f64, r: f64, e: f64, sy: f64) -> Result<f64, String> {
    let a = d / 2.0;
    let kappa = 1.0 / r;
    let yield_strain = sy / e;
    let strain = a * kappa;
    if strain <= yield_strain {
        return Err(format!(
            "the wire stays elastic at a {:.2} mm bend radius (outer-fibre strain {:.4} ≤ yield strain {:.4}): \
             it would spring back straight",
            r * 1e3,
            strain,
            yield_strain
        ));
    }
    let inertia = std::f64::consts::PI * a.powi(4) / 4.0;
    let dk = moment(a, kappa, e, sy) / (e * inertia);
    Ok(1.0 - r * dk)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same moment by direct numerical integration over the section.
    fn integrated(a: f64, kappa: f64, e: f64, sy: f64) -> f64 {
        let n = 20_000;
        let h = 2.0 * a / n as f64;
        (0..n)
            .map(|i| {
                let y = -a + (i as f64 + 0.5) * h;
                let sigma = (e * kappa * y).clamp(-sy, sy);
                sigma * y * 2.0 * (a * a - y * y).sqrt() * h
            })
            .sum()
    }

    #[test]
    fn closed_form_moment_agrees_with_integration() {
        let (e, sy) = (200e9, 400e6);
        for (d, r) in [
            (1.6e-3, 10.8e-3),
            (2.6e-3, 11.3e-3),
            (1.0e-3, 0.1),
            (1.6e-3, 0.35),
        ] {
            let a = d / 2.0;
            let m = moment(a, 1.0 / r, e, sy);
            let n = integrated(a, 1.0 / r, e, sy);
            assert!((m - n).abs() < 1e-5 * n, "d {d} r {r}: {m} vs {n}");
        }
    }

    #[test]
    fn small_cores_give_the_fully_plastic_estimate() {
        // The figures: 1.6 mm galvanised steel on the 10 mm roller, σ_y 350–500 MPa.
        let (d, r, e) = (1.6e-3, 10.8e-3, 200e9);
        for sy in [350e6, 500e6] {
            let plain = 32.0 * sy * r / (3.0 * std::f64::consts::PI * e * d);
            let exact = 1.0 - springback_gain(d, r, e, sy).unwrap();
            assert!(exact < plain && exact > 0.99 * plain, "{exact} vs {plain}");
        }
        let g = springback_gain(1.6e-3, 10.8e-3, 200e9, 400e6).unwrap();
        // About 4.1° back from a 90° bend.
        assert!(
            ((1.0 - g) * 90.0 - 4.12).abs() < 0.05,
            "{}",
            (1.0 - g) * 90.0
        );
        assert!(springback_gain(0.5e-3, 1.0, 200e9, 400e6).is_err());
    }
}
