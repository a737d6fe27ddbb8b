//! Exact check of a homotopy path against the discriminant variety.
//!
//! `H(s, z) = (1 - s) γ P_a(z) + s P_b(z)` has a double root iff `H = H' = 0`.
//! Eliminating s, the double root must be a zero of the Wronskian
//! `W = P_a P_b' - P_a' P_b` (degree ≤ 2n - 2, independent of γ), and then
//! `s* = γ P_a / (γ P_a - P_b) = 1 / (1 - ρ/γ)` with `ρ = P_b/P_a` at that zero.
//! The path collides iff some s* is real and in [0, 1]. This replaces the text's
//! τ₂ construction (Sec. III.B.2). The zeros of W are found by Aberth iteration on
//! `W/W' = F / (F (S_a + S_b) + F')`, `F = S_b - S_a`, evaluated in product form,
//! so no coefficient is ever expanded; the degree of W comes from the power sums.

use super::kernel::ScaledComplex;
use super::problem::Reduced;
use num_complex::Complex64 as C64;

/// Largest group for which the check runs by default (it costs O(n²) per sweep
/// with a few hundred sweeps; beyond this the tracker's certificates stand alone).
pub const EXACT_CHECK_MAX_AGENTS: usize = 200;

/// A parameter value at which the path meets the discriminant variety (complex in general).
#[derive(Clone, Debug)]
pub struct Crossing {
    /// The parameter s* (the text's λ), complex in general.
    pub s: C64,
    /// The double root's position, normalised.
    pub z: C64,
    /// Whether s* is real and in [0, 1]: a collision on the path.
    pub on_path: bool,
    /// ln |λ*|, λ* = s*/(1 - s*): where along the tracked parameter μ it lies.
    pub mu: f64,
}

/// Largest |arg λ*| (radians) counted as real: the precision of the zeros of W.
pub const ANGLE_TOLERANCE: f64 = 1e-9;

/// The critical points of a start/goal pair, independent of γ.
#[derive(Clone, Debug)]
pub struct CriticalPoints {
    /// Zeros of the reduced Wronskian, and fixed agents' positions, each with ρ = P_b/P_a.
    pub points: Vec<(C64, ScaledComplex)>,
    /// Whether the Aberth iteration converged for every zero.
    pub converged: bool,
}

impl CriticalPoints {
    /// Crossing parameters for a given γ, in the order of the critical points.
    ///
    /// On the path iff λ* = s*/(1 - s*) = -γ/ρ is real and positive: the test is on
    /// the angle of λ*, which stays accurate when s* is within e^-1000 of 0 or 1.
    pub fn crossings(&self, gamma: C64) -> Vec<Crossing> {
        self.points
            .iter()
            .map(|&(z, rho)| {
                // λ* = -γ/ρ, carried with its exponent.
                let lambda = ScaledComplex {
                    mantissa: -gamma / rho.mantissa,
                    exp: -rho.exp,
                };
                let on_path = lambda.mantissa.arg().abs() <= ANGLE_TOLERANCE;
                let ln_lambda = lambda.ln_abs();
                // s* = λ/(1 + λ), formed without overflow.
                let s = if ln_lambda > 0.0 {
                    let inv = lambda.recip().value();
                    (1.0 + inv).inv()
                } else {
                    let l = lambda.value();
                    l / (1.0 + l)
                };
                Crossing {
                    s,
                    z,
                    on_path,
                    mu: ln_lambda,
                }
            })
            .collect()
    }

    /// Parameters s in (0, 1) where `(1 - s) γ + s = 0` (the degree drops and agents escape to infinity).
    pub fn leading_vanishes(gamma: C64) -> Option<f64> {
        // (1-s)γ + s = 0  ⇔  s = γ/(γ - 1), real in (0,1) iff γ real negative.
        if gamma.im.abs() <= 1e-14 * gamma.norm() && gamma.re < 0.0 {
            Some(gamma.re / (gamma.re - 1.0))
        } else {
            None
        }
    }
}

fn power_sums(points: &[C64], count: usize) -> Vec<C64> {
    let mut sums = vec![C64::new(0.0, 0.0); count + 1];
    for &p in points {
        let mut x = C64::new(1.0, 0.0);
        for item in sums.iter_mut() {
            *item += x;
            x *= p;
        }
    }
    sums
}

/// Finds the critical points of the reduced problem (normalised coordinates).
pub(crate) fn critical_points(reduced: &Reduced) -> CriticalPoints {
    let a = reduced.moving_start();
    let b = reduced.moving_goal();
    let m = a.len();
    let mut points = Vec::new();
    let mut converged = true;
    if m >= 1 {
        // Degree of W from the first power sum that differs.
        let terms = m + 60;
        let pa = power_sums(&a, terms);
        let pb = power_sums(&b, terms);
        let delta: Vec<C64> = pa.iter().zip(&pb).map(|(x, y)| y - x).collect();
        let tol = 1e-11 * m as f64;
        let first = (1..=m).find(|&p| delta[p].norm() > tol);
        if let Some(m0) = first {
            let degree = 2 * m - 1 - m0;
            if degree > 0 {
                let (zeros, ok) = wronskian_zeros(&a, &b, &delta, m0, degree);
                converged &= ok;
                for z in zeros {
                    points.push((z, ratio(&a, &b, z)));
                }
            }
        }
    }
    // With no moving root the polynomial is the same at every s (γ P_a and P_b have
    // the same roots): nothing can meet, and ρ = 1 would give s* = γ/(γ − 1), which
    // is no crossing (for γ = 1 it is not even finite).
    if m == 0 {
        return CriticalPoints { points, converged };
    }
    for p in reduced.fixed_points() {
        // A moving root passes through a fixed agent iff the reduced H vanishes there.
        points.push((p, ratio(&a, &b, p)));
    }
    CriticalPoints { points, converged }
}

/// ρ = P_b(z)/P_a(z) in product form.
fn ratio(a: &[C64], b: &[C64], z: C64) -> ScaledComplex {
    let mut acc = ScaledComplex::ONE;
    for (x, y) in a.iter().zip(b) {
        acc = acc.mul_c((z - y) / (z - x));
    }
    acc
}

/// `(F, F')` with `F = S_b - S_a`; by series outside radius 4 to avoid cancellation.
fn f_and_derivative(a: &[C64], b: &[C64], delta: &[C64], m0: usize, z: C64) -> (C64, C64, C64) {
    let mut sa = C64::new(0.0, 0.0);
    let mut sb = C64::new(0.0, 0.0);
    let mut f_prime = C64::new(0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let ia = (z - x).inv();
        let ib = (z - y).inv();
        sa += ia;
        sb += ib;
        f_prime += ia * ia - ib * ib;
    }
    let mut f = sb - sa;
    if z.norm() > 4.0 {
        // F = Σ_p δ_p / z^{p+1}, F' = -Σ (p+1) δ_p / z^{p+2}.
        let w = z.inv();
        let mut wp = w.powu(m0 as u32 + 1);
        f = C64::new(0.0, 0.0);
        f_prime = C64::new(0.0, 0.0);
        for (p, d) in delta.iter().enumerate().skip(m0) {
            f += d * wp;
            f_prime -= d * wp * w * (p as f64 + 1.0);
            wp *= w;
        }
    }
    (f, f_prime, sa + sb)
}

fn wronskian_zeros(a: &[C64], b: &[C64], delta: &[C64], m0: usize, degree: usize) -> (Vec<C64>, bool) {
    // Initial guesses on a circle, off any symmetry axis.
    let mut z: Vec<C64> = (0..degree)
        .map(|k| C64::from_polar(1.3, 2.0 * std::f64::consts::PI * (k as f64 + 0.25) / degree as f64 + 0.4))
        .collect();
    let mut done = vec![false; degree];
    for _iteration in 0..800 {
        let mut max_corr: f64 = 0.0;
        let current = z.clone();
        for j in 0..degree {
            if done[j] {
                continue;
            }
            let zj = current[j];
            let (f, fp, s_ab) = f_and_derivative(a, b, delta, m0, zj);
            // W'/W = S_a + S_b + F'/F
            let newton = if f.norm() == 0.0 { C64::new(0.0, 0.0) } else { f / (f * s_ab + fp) };
            let mut aberth_sum = C64::new(0.0, 0.0);
            for (k, &zk) in current.iter().enumerate() {
                if k != j {
                    aberth_sum += (zj - zk).inv();
                }
            }
            let corr = newton / (1.0 - newton * aberth_sum);
            if !corr.re.is_finite() || !corr.im.is_finite() {
                continue;
            }
            z[j] = zj - corr;
            let rel = corr.norm() / zj.norm().max(1.0);
            max_corr = max_corr.max(rel);
            if rel < 1e-15 {
                done[j] = true;
            }
        }
        if max_corr < 1e-14 {
            return (z, true);
        }
    }
    (z, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reduced(a: &[(f64, f64)], b: &[(f64, f64)]) -> Reduced {
        let a: Vec<C64> = a.iter().map(|&(x, y)| C64::new(x, y)).collect();
        let b: Vec<C64> = b.iter().map(|&(x, y)| C64::new(x, y)).collect();
        Reduced::new(&a, &b)
    }

    #[test]
    fn two_agents_axis_swap_cross_at_half() {
        // z² - 1 → z² + 1: H = z² - 1 + 2s has a double root at s = 1/2, z = 0.
        let r = reduced(&[(1.0, 0.0), (-1.0, 0.0)], &[(0.0, 1.0), (0.0, -1.0)]);
        let cp = critical_points(&r);
        assert!(cp.converged, "iteration converged");
        let c = cp.crossings(C64::new(1.0, 0.0));
        let on: Vec<_> = c.iter().filter(|c| c.on_path).collect();
        assert_eq!(on.len(), 1, "one crossing: {c:?}");
        assert!((on[0].s - C64::new(0.5, 0.0)).norm() < 1e-12, "s* = 1/2");
        assert!(on[0].z.norm() < 1e-12, "at the origin");
        let rotated = cp.crossings(C64::from_polar(1.0, 0.5));
        assert!(rotated.iter().all(|c| !c.on_path), "γ = e^(0.5i) avoids it: {rotated:?}");
    }

    #[test]
    fn crossings_make_the_homotopy_singular() {
        // At every reported (s*, z): H(s*, z) = H'(s*, z) = 0, checked directly.
        let a = [(0.3, 0.1), (-0.5, 0.4), (0.2, -0.7), (0.9, 0.5), (-0.4, -0.3)];
        let b = [(0.0, 0.8), (0.6, -0.2), (-0.7, 0.0), (0.1, 0.1), (0.5, 0.6)];
        let r = reduced(&a, &b);
        let cp = critical_points(&r);
        assert!(cp.converged, "iteration converged");
        assert_eq!(cp.points.len(), 2 * 5 - 2, "generic degree 2n-2");
        let gamma = C64::from_polar(1.0, 1.1);
        let pa: Vec<C64> = r.start.clone();
        let pb: Vec<C64> = r.goal.clone();
        for c in cp.crossings(gamma) {
            let eval = |pts: &[C64], z: C64| pts.iter().fold(C64::new(1.0, 0.0), |acc, &p| acc * (z - p));
            let deriv = |pts: &[C64], z: C64| {
                (0..pts.len())
                    .map(|i| {
                        pts.iter()
                            .enumerate()
                            .filter(|&(k, _)| k != i)
                            .fold(C64::new(1.0, 0.0), |acc, (_, &p)| acc * (z - p))
                    })
                    .sum::<C64>()
            };
            let h = gamma * (1.0 - c.s) * eval(&pa, c.z) + c.s * eval(&pb, c.z);
            let hp = gamma * (1.0 - c.s) * deriv(&pa, c.z) + c.s * deriv(&pb, c.z);
            let scale = eval(&pa, c.z).norm() + eval(&pb, c.z).norm();
            assert!(h.norm() < 1e-9 * scale * (1.0 + c.s.norm()), "H vanishes at {c:?}");
            assert!(
                hp.norm() < 1e-8 * (deriv(&pa, c.z).norm() + deriv(&pb, c.z).norm()) * (1.0 + c.s.norm()),
                "H' vanishes at {c:?}"
            );
        }
    }

    #[test]
    fn centred_formations_drop_the_degree() {
        // Both centroids at 0: W has degree 2n - 3.
        let r = reduced(
            &[(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)],
            &[(0.2, 0.9), (-0.2, -0.9), (0.6, 0.1), (-0.6, -0.1)],
        );
        let cp = critical_points(&r);
        assert!(cp.converged, "iteration converged");
        assert_eq!(cp.points.len(), 5, "degree 2n - 3 = 5");
    }
}
