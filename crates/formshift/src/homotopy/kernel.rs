//! The O(n²) hot loop: product-form evaluation of the homotopy at every root.
//!
//! For a root approximation z and the path
//! `H(s, z) = (1 - s) γ P_a(z) + s P_b(z)` we never expand coefficients. One pass
//! over k accumulates, in structure-of-arrays lanes that the compiler vectorises:
//! `S_a = Σ 1/(z - a_k)`, `S_b = Σ 1/(z - b_k)`, the Aberth sum `Σ_{k≠j} 1/(z - z_k)`,
//! the ratio `q = P_b/P_a = Π (z - b_k)/(z - a_k)` and the Weierstrass ratio
//! `u = Π_{k≠j} (z - a_k)/(z - z_k)`, both with binary exponent scaling so they
//! cannot overflow for any n, and the nearest other root. The three reciprocals
//! of a pair share one division.

use num_complex::Complex64 as C64;
use rayon::prelude::*;

/// Number of independent accumulator lanes (two SSE2 or one AVX2 register of f64).
const LANES: usize = 4;
/// Chunks of `LANES` between two renormalisations of the running products: at most
/// sixteen factors per lane, each bounded by the normalised formation's aspect ratio
/// (diameter over the 1e-9 duplicate tolerance), so no product can overflow.
const RENORM_CHUNKS: usize = 16;
/// Below this many moving roots a sweep is not worth splitting across threads.
const PARALLEL_MIN_ROOTS: usize = 200;

/// Start and goal points of the moving agents, normalised, as structure of arrays.
#[derive(Clone, Debug)]
pub(crate) struct Endpoints {
    pub a_re: Vec<f64>,
    pub a_im: Vec<f64>,
    pub b_re: Vec<f64>,
    pub b_im: Vec<f64>,
}

impl Endpoints {
    pub fn new(a: &[C64], b: &[C64]) -> Self {
        Endpoints {
            a_re: a.iter().map(|z| z.re).collect(),
            a_im: a.iter().map(|z| z.im).collect(),
            b_re: b.iter().map(|z| z.re).collect(),
            b_im: b.iter().map(|z| z.im).collect(),
        }
    }

    pub fn a(&self, k: usize) -> C64 {
        C64::new(self.a_re[k], self.a_im[k])
    }

    pub fn b(&self, k: usize) -> C64 {
        C64::new(self.b_re[k], self.b_im[k])
    }
}

/// Root approximations: the first `moving` entries are roots of the reduced
/// homotopy; the rest are agents whose start equals a goal point and never move.
#[derive(Clone, Debug)]
pub(crate) struct Roots {
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

impl Roots {
    pub fn from_points(points: &[C64]) -> Self {
        Roots {
            re: points.iter().map(|z| z.re).collect(),
            im: points.iter().map(|z| z.im).collect(),
        }
    }

    pub fn get(&self, j: usize) -> C64 {
        C64::new(self.re[j], self.im[j])
    }

    pub fn set(&mut self, j: usize, z: C64) {
        self.re[j] = z.re;
        self.im[j] = z.im;
    }

    pub fn len(&self) -> usize {
        self.re.len()
    }
}

/// A complex number kept as mantissa times `2^exp`, for products of many factors.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScaledComplex {
    pub mantissa: C64,
    pub exp: i64,
}

impl ScaledComplex {
    pub const ONE: ScaledComplex = ScaledComplex {
        mantissa: C64::new(1.0, 0.0),
        exp: 0,
    };

    pub fn mul(self, other: ScaledComplex) -> ScaledComplex {
        let mut out = ScaledComplex {
            mantissa: self.mantissa * other.mantissa,
            exp: self.exp + other.exp,
        };
        renormalize(&mut out.mantissa.re, &mut out.mantissa.im, &mut out.exp);
        out
    }

    pub fn mul_c(self, factor: C64) -> ScaledComplex {
        self.mul(ScaledComplex { mantissa: factor, exp: 0 })
    }

    /// Natural logarithm of the modulus (−∞ for zero). The mantissa is kept near 1,
    /// so |m|² cannot under- or overflow.
    pub fn ln_abs(self) -> f64 {
        0.5 * self.mantissa.norm_sqr().ln() + self.exp as f64 * std::f64::consts::LN_2
    }

    /// The value as a plain complex number (may overflow to ∞ or underflow to 0).
    pub fn value(self) -> C64 {
        let scale = pow2(self.exp);
        self.mantissa * scale
    }

    /// `1 / self`, still scaled.
    pub fn recip(self) -> ScaledComplex {
        ScaledComplex {
            mantissa: self.mantissa.inv(),
            exp: -self.exp,
        }
    }
}

/// `1/z` without underflow in |z|² for tiny z (NaN for z = 0: the caller handles
/// an iterate sitting exactly on a start or goal point).
pub(crate) fn robust_inv(z: C64) -> C64 {
    let m = z.re.abs().max(z.im.abs());
    if m == 0.0 {
        return C64::new(f64::NAN, f64::NAN);
    }
    let w = z / m;
    w.conj() / (w.norm_sqr() * m)
}

/// `2^e` saturating to 0 or ∞ outside the f64 range.
pub(crate) fn pow2(e: i64) -> f64 {
    if e > 1023 {
        f64::INFINITY
    } else if e < -1074 {
        0.0
    } else if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        // Subnormal range: build in two steps.
        f64::from_bits(((e + 1023 + 60) as u64) << 52) * f64::from_bits(((1023 - 60) as u64) << 52)
    }
}

/// Moves the binary exponent of `max(|re|, |im|)` into `exp`.
#[inline]
fn renormalize(re: &mut f64, im: &mut f64, exp: &mut i64) {
    let m = re.abs().max(im.abs());
    if m == 0.0 || !m.is_finite() {
        return;
    }
    let e = ((m.to_bits() >> 52) & 0x7ff) as i64 - 1023;
    if e != 0 {
        let scale = pow2(-e);
        *re *= scale;
        *im *= scale;
        *exp += e;
    }
}

/// Everything one sweep learns about one moving root.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RootEval {
    /// Aberth–Ehrlich correction `N / (1 - N Σ_{k≠j} 1/(z_j - z_k))`.
    pub aberth: C64,
    /// Tangent of the root path in μ, `dz/dμ = -w_b P_b / H'`.
    pub tangent: C64,
    /// `ln |W_j|`, the Weierstrass correction `H(z_j) / (lc Π_{k≠j} (z_j - z_k))`.
    pub ln_weierstrass: f64,
    /// Squared distance to the nearest other root (moving or not).
    pub nearest2: f64,
}

impl RootEval {
    pub fn is_finite(&self) -> bool {
        self.aberth.re.is_finite()
            && self.aberth.im.is_finite()
            && self.tangent.re.is_finite()
            && self.tangent.im.is_finite()
            && !self.ln_weierstrass.is_nan()
    }
}

/// One chunk of `LANES` consecutive pairs (a_k, b_k, z_k), by value so the
/// compiler keeps it in registers.
#[derive(Clone, Copy, Default)]
struct Chunk {
    ar: [f64; LANES],
    ai: [f64; LANES],
    br: [f64; LANES],
    bi: [f64; LANES],
    wr: [f64; LANES],
    wi: [f64; LANES],
}

#[derive(Clone, Copy)]
struct Lanes {
    sa_re: [f64; LANES],
    sa_im: [f64; LANES],
    sb_re: [f64; LANES],
    sb_im: [f64; LANES],
    sz_re: [f64; LANES],
    sz_im: [f64; LANES],
    q_re: [f64; LANES],
    q_im: [f64; LANES],
    q_exp: [i64; LANES],
    u_re: [f64; LANES],
    u_im: [f64; LANES],
    u_exp: [i64; LANES],
    near2: [f64; LANES],
    /// Chunks added since the last renormalisation (carried across calls).
    since_renorm: usize,
}

impl Lanes {
    fn new() -> Self {
        Lanes {
            sa_re: [0.0; LANES],
            sa_im: [0.0; LANES],
            sb_re: [0.0; LANES],
            sb_im: [0.0; LANES],
            sz_re: [0.0; LANES],
            sz_im: [0.0; LANES],
            q_re: [1.0; LANES],
            q_im: [0.0; LANES],
            q_exp: [0; LANES],
            u_re: [1.0; LANES],
            u_im: [0.0; LANES],
            u_exp: [0; LANES],
            near2: [f64::INFINITY; LANES],
            since_renorm: 0,
        }
    }

    fn renormalize(&mut self) {
        for l in 0..LANES {
            renormalize(&mut self.q_re[l], &mut self.q_im[l], &mut self.q_exp[l]);
            renormalize(&mut self.u_re[l], &mut self.u_im[l], &mut self.u_exp[l]);
        }
    }

    /// Adds the terms of pairs k with (a_k, b_k, z_k) for the first `count` lanes.
    #[inline(always)]
    fn add_full(&mut self, zr: f64, zi: f64, k: Chunk, count: usize) {
        for l in 0..count {
            let dar = zr - k.ar[l];
            let dai = zi - k.ai[l];
            let dbr = zr - k.br[l];
            let dbi = zi - k.bi[l];
            let dzr = zr - k.wr[l];
            let dzi = zi - k.wi[l];
            // An iterate exactly on (or within 1e-100 of) a point makes this NaN; the
            // tracker then evaluates a hair away.
            let na = dar * dar + dai * dai;
            let nb = dbr * dbr + dbi * dbi;
            let nz = dzr * dzr + dzi * dzi;
            let nab = na * nb;
            let inv = 1.0 / (nab * nz);
            let ia = nb * nz * inv;
            let ib = na * nz * inv;
            let iz = nab * inv;
            // Reciprocals 1/d = conj(d)/|d|².
            let rar = dar * ia;
            let rai = -dai * ia;
            let rbr = dbr * ib;
            let rbi = -dbi * ib;
            let rzr = dzr * iz;
            let rzi = -dzi * iz;
            self.sa_re[l] += rar;
            self.sa_im[l] += rai;
            self.sb_re[l] += rbr;
            self.sb_im[l] += rbi;
            self.sz_re[l] += rzr;
            self.sz_im[l] += rzi;
            // q *= (z - b_k)/(z - a_k)
            let fr = dbr * rar - dbi * rai;
            let fi = dbr * rai + dbi * rar;
            let qr = self.q_re[l];
            let qi = self.q_im[l];
            self.q_re[l] = qr * fr - qi * fi;
            self.q_im[l] = qr * fi + qi * fr;
            // u *= (z - a_k)/(z - z_k)
            let gr = dar * rzr - dai * rzi;
            let gi = dar * rzi + dai * rzr;
            let ur = self.u_re[l];
            let ui = self.u_im[l];
            self.u_re[l] = ur * gr - ui * gi;
            self.u_im[l] = ur * gi + ui * gr;
            self.near2[l] = self.near2[l].min(nz);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn accumulate_full(&mut self, zr: f64, zi: f64, ar: &[f64], ai: &[f64], br: &[f64], bi: &[f64], wr: &[f64], wi: &[f64]) {
        let n = ar.len();
        let whole = n / LANES * LANES;
        let mut k = 0;
        while k < whole {
            let lanes = |x: &[f64]| -> [f64; LANES] { x[k..k + LANES].try_into().expect("a whole chunk") };
            let c = Chunk {
                ar: lanes(ar),
                ai: lanes(ai),
                br: lanes(br),
                bi: lanes(bi),
                wr: lanes(wr),
                wi: lanes(wi),
            };
            self.add_full(zr, zi, c, LANES);
            k += LANES;
            self.since_renorm += 1;
            if self.since_renorm == RENORM_CHUNKS {
                self.renormalize();
                self.since_renorm = 0;
            }
        }
        if whole < n {
            let mut c = Chunk::default();
            for (l, i) in (whole..n).enumerate() {
                (c.ar[l], c.ai[l], c.br[l], c.bi[l], c.wr[l], c.wi[l]) = (ar[i], ai[i], br[i], bi[i], wr[i], wi[i]);
            }
            self.add_full(zr, zi, c, n - whole);
            self.since_renorm += 1;
            if self.since_renorm == RENORM_CHUNKS {
                self.renormalize();
                self.since_renorm = 0;
            }
        }
    }

    /// Nearest-distance update against agents that never move.
    fn accumulate_fixed(&mut self, zr: f64, zi: f64, wr: &[f64], wi: &[f64]) {
        for (k, (&xr, &xi)) in wr.iter().zip(wi).enumerate() {
            let dr = zr - xr;
            let di = zi - xi;
            let l = k % LANES;
            self.near2[l] = self.near2[l].min(dr * dr + di * di);
        }
    }
}

fn sum_lanes(x: &[f64; LANES]) -> f64 {
    (x[0] + x[1]) + (x[2] + x[3])
}

fn product_lanes(re: &[f64; LANES], im: &[f64; LANES], exp: &[i64; LANES]) -> ScaledComplex {
    let mut acc = ScaledComplex::ONE;
    for l in 0..LANES {
        acc = acc.mul(ScaledComplex {
            mantissa: C64::new(re[l], im[l]),
            exp: exp[l],
        });
    }
    acc
}

/// The homotopy `γ P_a + λ P_b` at one parameter value μ = ln λ.
///
/// The text's path `(1 - s) γ P_a + s P_b` has the same roots with λ = s/(1 - s).
/// In s, the motion of a large group is squeezed into a sliver of width e^-n near 0
/// or 1; in μ it is spread out, and λ is carried as a binary exponent so any μ works.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Homotopy {
    pub gamma: C64,
    /// μ = ln λ.
    pub mu: f64,
    /// ln |γ + λ| (the same for every root: computed once, not per evaluation).
    ln_leading: f64,
}

impl Homotopy {
    /// The homotopy at μ = ln λ.
    pub fn at_mu(gamma: C64, mu: f64) -> Self {
        let ln_leading = if mu > 30.0 {
            mu + (1.0 + gamma * (-mu).exp()).norm().ln()
        } else {
            (gamma + mu.exp()).norm().ln()
        };
        Homotopy { gamma, mu, ln_leading }
    }

    /// The homotopy at the text's parameter s ∈ (0, 1).
    #[cfg(test)]
    pub fn at_s(gamma: C64, s: f64) -> Self {
        Homotopy::at_mu(gamma, (s / (1.0 - s)).ln())
    }

    /// `λ q` with λ = e^μ, scaled.
    pub fn lambda_times(&self, q: ScaledComplex) -> ScaledComplex {
        let bits = self.mu / std::f64::consts::LN_2;
        let whole = bits.floor();
        ScaledComplex {
            mantissa: q.mantissa * (bits - whole).exp2(),
            exp: q.exp + whole as i64,
        }
    }

    /// Newton correction `H/H'`, tangent `dz/dμ` and `ln |H/P_a|` from the sums at z.
    pub fn combine(&self, sa: C64, sb: C64, q: ScaledComplex) -> (C64, C64, f64) {
        let r = self.lambda_times(q);
        let g = self.gamma;
        let ln_r = r.ln_abs();
        // Switch roles by the size of r = λ P_b/P_a so that nothing overflows.
        if ln_r > 0.0 {
            let rinv = r.recip().value();
            let num = g * rinv + 1.0;
            let den = g * rinv * sa + sb;
            (num / den, -den.inv(), ln_r + 0.5 * num.norm_sqr().ln())
        } else {
            let rv = r.value();
            let num = g + rv;
            let den = g * sa + rv * sb;
            (num / den, -rv / den, 0.5 * num.norm_sqr().ln())
        }
    }

    /// Evaluates root `j` (moving) at point `z`, against the other root
    /// approximations in `roots` (its own entry is skipped).
    pub fn eval(&self, ends: &Endpoints, roots: &Roots, moving: usize, j: usize, z: C64) -> RootEval {
        let (zr, zi) = (z.re, z.im);
        let mut lanes = Lanes::new();
        lanes.accumulate_full(
            zr,
            zi,
            &ends.a_re[..j],
            &ends.a_im[..j],
            &ends.b_re[..j],
            &ends.b_im[..j],
            &roots.re[..j],
            &roots.im[..j],
        );
        lanes.accumulate_full(
            zr,
            zi,
            &ends.a_re[j + 1..moving],
            &ends.a_im[j + 1..moving],
            &ends.b_re[j + 1..moving],
            &ends.b_im[j + 1..moving],
            &roots.re[j + 1..moving],
            &roots.im[j + 1..moving],
        );
        lanes.accumulate_fixed(zr, zi, &roots.re[moving..], &roots.im[moving..]);

        let da = z - ends.a(j);
        let db = z - ends.b(j);
        let sa = C64::new(sum_lanes(&lanes.sa_re), sum_lanes(&lanes.sa_im)) + robust_inv(da);
        let sb = C64::new(sum_lanes(&lanes.sb_re), sum_lanes(&lanes.sb_im)) + robust_inv(db);
        let sz = C64::new(sum_lanes(&lanes.sz_re), sum_lanes(&lanes.sz_im));
        let q = product_lanes(&lanes.q_re, &lanes.q_im, &lanes.q_exp).mul_c(db * robust_inv(da));
        let u = product_lanes(&lanes.u_re, &lanes.u_im, &lanes.u_exp);
        let near2 = lanes.near2.iter().copied().fold(f64::INFINITY, f64::min);
        self.finish(sa, sb, sz, q, u, da, near2)
    }

    #[allow(clippy::too_many_arguments)]
    #[allow(clippy::too_many_arguments)]
    fn finish(&self, sa: C64, sb: C64, sz: C64, q: ScaledComplex, u: ScaledComplex, da: C64, near2: f64) -> RootEval {
        let (newton, tangent, ln_h_over_pa) = self.combine(sa, sb, q);
        let aberth = newton / (1.0 - newton * sz);
        let ln_weierstrass = u.ln_abs() + 0.5 * da.norm_sqr().ln() + ln_h_over_pa - self.ln_leading;
        RootEval {
            aberth,
            tangent,
            ln_weierstrass,
            nearest2: near2,
        }
    }

    /// One simultaneous sweep: evaluates every moving root at its current approximation.
    ///
    /// Only the roots listed in `active` are evaluated (in that order); every root
    /// still takes part in the others' sums.
    pub fn sweep(&self, ends: &Endpoints, roots: &Roots, moving: usize, active: &[usize], out: &mut Vec<RootEval>) {
        let eval = |&j: &usize| self.eval(ends, roots, moving, j, roots.get(j));
        out.clear();
        if active.len() * moving >= PARALLEL_MIN_ROOTS * PARALLEL_MIN_ROOTS {
            active.par_iter().with_min_len(8).map(eval).collect_into_vec(out);
        } else {
            out.extend(active.iter().map(eval));
        }
    }
}

/// `Π_k (x - p_k) / Π_{k≠skip} (x - r_k)` for the tangents at the exact ends of the path.
pub(crate) fn ratio_product(x: C64, numer: &[C64], denom: &[C64], skip: usize) -> ScaledComplex {
    let mut acc = ScaledComplex::ONE;
    for (k, &p) in numer.iter().enumerate() {
        let mut f = x - p;
        if let Some(&r) = denom.get(k) {
            if k != skip {
                f /= x - r;
            }
        }
        acc = acc.mul_c(f);
    }
    for (k, &r) in denom.iter().enumerate().skip(numer.len()) {
        if k != skip {
            acc = acc.mul_c((x - r).inv());
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_eval(roots: &[C64], z: C64) -> C64 {
        roots.iter().fold(C64::new(1.0, 0.0), |acc, &r| acc * (z - r))
    }

    fn poly_deriv(roots: &[C64], z: C64) -> C64 {
        let mut sum = C64::new(0.0, 0.0);
        for i in 0..roots.len() {
            let mut p = C64::new(1.0, 0.0);
            for (k, &r) in roots.iter().enumerate() {
                if k != i {
                    p *= z - r;
                }
            }
            sum += p;
        }
        sum
    }

    fn sample_points(n: usize, seed: u64) -> Vec<C64> {
        let mut state = seed;
        (0..n)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let x = (state >> 11) as f64 / (1u64 << 53) as f64;
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let y = (state >> 11) as f64 / (1u64 << 53) as f64;
                C64::new(2.0 * x - 1.0, 2.0 * y - 1.0)
            })
            .collect()
    }

    #[test]
    fn product_form_matches_direct_evaluation() {
        let n = 13;
        let a = sample_points(n, 1);
        let b = sample_points(n, 2);
        let z_points = sample_points(n, 3);
        let ends = Endpoints::new(&a, &b);
        let roots = Roots::from_points(&z_points);
        let h = Homotopy::at_s(C64::from_polar(1.0, 0.7), 0.37);
        for j in 0..n {
            let z = z_points[j];
            let e = h.eval(&ends, &roots, n, j, z);
            let lambda = h.mu.exp();
            let hv = h.gamma * poly_eval(&a, z) + lambda * poly_eval(&b, z);
            let hd = h.gamma * poly_deriv(&a, z) + lambda * poly_deriv(&b, z);
            let newton = hv / hd;
            // dz/dμ = λ dz/dλ = -λ P_b / (γ P_a' + λ P_b'), λ = s/(1-s).
            let tangent = -(poly_eval(&b, z) * lambda) / (h.gamma * poly_deriv(&a, z) + lambda * poly_deriv(&b, z));
            assert!((e.tangent - tangent).norm() <= 1e-11 * tangent.norm(), "tangent mismatch at {j}");
            let mut others = C64::new(1.0, 0.0);
            let mut sz = C64::new(0.0, 0.0);
            let mut near2 = f64::INFINITY;
            for (k, &w) in z_points.iter().enumerate() {
                if k != j {
                    others *= z - w;
                    sz += (z - w).inv();
                    near2 = near2.min((z - w).norm_sqr());
                }
            }
            let w = hv / ((h.gamma + lambda) * others);
            assert!((e.ln_weierstrass - w.norm().ln()).abs() < 1e-10, "weierstrass mismatch at {j}");
            let aberth = newton / (1.0 - newton * sz);
            assert!((e.aberth - aberth).norm() <= 1e-10 * aberth.norm(), "aberth mismatch at {j}");
            assert!((e.nearest2 - near2).abs() <= 1e-14, "nearest mismatch at {j}");
        }
    }

    #[test]
    fn products_do_not_overflow_for_many_factors() {
        // q = Π (z - b_k)/(z - a_k) with |ratio| = 10 per factor for 1000 factors: 10^1000.
        let n = 1000;
        let a: Vec<C64> = (0..n).map(|_| C64::new(0.1, 0.0)).collect();
        let b: Vec<C64> = (0..n).map(|_| C64::new(1.0, 0.0)).collect();
        let ends = Endpoints::new(&a, &b);
        let far: Vec<C64> = (0..n).map(|k| C64::new(5.0 + k as f64, 3.0)).collect();
        let roots = Roots::from_points(&far);
        let h = Homotopy::at_s(C64::new(1.0, 0.0), 0.5);
        let e = h.eval(&ends, &roots, n, 0, C64::new(0.0, 0.0));
        assert!(e.is_finite(), "evaluation must stay finite: {e:?}");
        // Near z = 0 the goal term dominates: H/H' -> P_b/P_b' = 1/Σ 1/(z - b_k) = -1/n.
        let newton = C64::new(-1.0 / n as f64, 0.0);
        let sz: C64 = far[1..].iter().map(|&w| (C64::new(0.0, 0.0) - w).inv()).sum();
        let aberth = newton / (1.0 - newton * sz);
        assert!((e.aberth - aberth).norm() < 1e-12, "aberth {:?} vs {aberth:?}", e.aberth);
    }

    #[test]
    fn extreme_mu_stays_finite() {
        // λ = e^{±2000}: far outside f64, carried as an exponent.
        let a = [C64::new(0.0, 0.0), C64::new(1.0, 0.0)];
        let b = [C64::new(0.0, 1.0), C64::new(1.0, 1.0)];
        let ends = Endpoints::new(&a, &b);
        let roots = Roots::from_points(&[C64::new(0.1, 0.05), C64::new(0.9, 0.95)]);
        for mu in [-2000.0, 2000.0] {
            let e = Homotopy::at_mu(C64::new(1.0, 0.0), mu).eval(&ends, &roots, 2, 0, roots.get(0));
            assert!(e.is_finite(), "finite at μ = {mu}: {e:?}");
            // Only the dominant polynomial counts: P_a for μ ≪ 0, P_b for μ ≫ 0.
            let (p, q) = if mu < 0.0 { (a, [a[0], a[1]]) } else { (b, [b[0], b[1]]) };
            let z = roots.get(0);
            let newton = (z - p[0]) * (z - q[1]) / ((z - p[0]) + (z - q[1]));
            let aberth = newton / (1.0 - newton * (z - roots.get(1)).inv());
            assert!((e.aberth - aberth).norm() < 1e-12, "Aberth on the dominant polynomial at μ = {mu}");
        }
    }

    #[test]
    fn pow2_matches_powi() {
        for e in [-1074i64, -1050, -1022, -3, 0, 5, 1023] {
            assert_eq!(pow2(e), 2f64.powi(e as i32), "2^{e}");
        }
        assert_eq!(pow2(1024), f64::INFINITY, "overflow saturates");
        assert_eq!(pow2(-1100), 0.0, "underflow saturates");
    }
}
