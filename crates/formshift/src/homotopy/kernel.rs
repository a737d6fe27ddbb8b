//! The O(n²) hot loop: product-form evaluation of the homotopy at every root.
//!
//! For a root approximation z and the path
//! `H(s, z) = (1 - s) γ P_a(z) + s P_b(z)` we never expand coefficients. One pass
//! over k accumulates, in structure-of-arrays lanes that the compiler vectorises:
//! `S_a = Σ 1/(z - a_k)`, `S_b = Σ 1/(z - b_k)`, the Aberth sum `Σ_{k≠j} 1/(z - z_k)`,
//! the products `Π (z - a_k)`, `Π (z - b_k)` and `Π_{k≠j} (z - z_k)` (with binary
//! exponent scaling so they cannot overflow for any n), which give the ratio
//! `q = P_b/P_a` and the Weierstrass ratio `u = Π (z - a_k)/(z - z_k)` at the end,
//! and the nearest other root. The three reciprocals of a pair share one division;
//! a chunk of four pairs costs about forty vector instructions.

use num_complex::Complex64 as C64;
use rayon::prelude::*;

/// Number of independent accumulator lanes (two SSE2 or one AVX2 register of f64).
/// Eight lanes in AVX-512 registers were slower (6.3 against 3.5 ms a sweep at
/// n = 1000 before the products were fused) and no faster after. For the per-root
/// pass eight lanes are faster only in 512-bit registers (143 against 171 µs per 64
/// passes at n = 1000), which the compiler keeps to 256 bits on this target without an
/// unstable flag; as two 256-bit registers each they were slower (322 against 225 µs).
const LANES: usize = 4;
/// Chunks of `LANES` between two renormalisations of the running products: at most
/// sixteen factors per lane, each a distance between 1e-9 (the duplicate tolerance,
/// about 2⁻³⁰) and a few diameters of the normalised formation (radius 1), so no
/// product can overflow or underflow.
const RENORM_CHUNKS: usize = 16;
/// Binary exponent of the far point's offset [`FAR`]: masked and padding lanes sit
/// at `z + 2^FAR_EXP`, where they change no nearest distance of the normalised
/// formation (radius 1).
const FAR_EXP: i64 = 20;
/// `2^FAR_EXP`.
const FAR: f64 = (1u64 << FAR_EXP) as f64;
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

/// `a b + c`, fused where the target has FMA (one rounding, one instruction), and
/// plain elsewhere: without the hardware, `mul_add` is a slow library call.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    if cfg!(target_feature = "fma") {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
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

/// [`renormalize`] without branches, for the accumulator lanes (it vectorises, so
/// the accumulators stay in registers across it): zero, subnormal and non-finite
/// values are left as they are, and the exponent moved is clamped to ±1022 so that
/// the scale factor is a normal number.
#[inline(always)]
fn renormalize_lanes(re: &mut [f64; LANES], im: &mut [f64; LANES], exp: &mut [i64; LANES]) {
    for l in 0..LANES {
        renormalize_branchless(&mut re[l], &mut im[l], &mut exp[l]);
    }
}

/// One lane of [`renormalize_lanes`].
#[inline(always)]
fn renormalize_branchless(re: &mut f64, im: &mut f64, exp: &mut i64) {
    let (x, y) = (re.abs(), im.abs());
    let m = if x > y { x } else { y };
    let biased = ((m.to_bits() >> 52) & 0x7ff) as i64;
    let ordinary = ((biased != 0) & (biased != 0x7ff)) as i64;
    let e = (biased - 1023).clamp(-1022, 1022) * ordinary;
    let scale = f64::from_bits(((1023 - e) as u64) << 52);
    *re *= scale;
    *im *= scale;
    *exp += e;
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
#[derive(Clone, Copy)]
struct Chunk {
    ar: [f64; LANES],
    ai: [f64; LANES],
    br: [f64; LANES],
    bi: [f64; LANES],
    wr: [f64; LANES],
    wi: [f64; LANES],
}

impl Chunk {
    /// The pairs k .. k + LANES of the slices.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn load(k: usize, ar: &[f64], ai: &[f64], br: &[f64], bi: &[f64], wr: &[f64], wi: &[f64]) -> Chunk {
        let lanes = |x: &[f64]| -> [f64; LANES] { x[k..k + LANES].try_into().expect("a whole chunk") };
        Chunk {
            ar: lanes(ar),
            ai: lanes(ai),
            br: lanes(br),
            bi: lanes(bi),
            wr: lanes(wr),
            wi: lanes(wi),
        }
    }
}

#[derive(Clone, Copy)]
struct Lanes {
    sa_re: [f64; LANES],
    sa_im: [f64; LANES],
    sb_re: [f64; LANES],
    sb_im: [f64; LANES],
    sz_re: [f64; LANES],
    sz_im: [f64; LANES],
    /// Running products Π (z - a_k), Π (z - b_k) and Π (z - z_k), scaled: the ratios
    /// q and u are formed once at the end, so a pair costs no complex division.
    pa_re: [f64; LANES],
    pa_im: [f64; LANES],
    pa_exp: [i64; LANES],
    pb_re: [f64; LANES],
    pb_im: [f64; LANES],
    pb_exp: [i64; LANES],
    pz_re: [f64; LANES],
    pz_im: [f64; LANES],
    pz_exp: [i64; LANES],
    near2: [f64; LANES],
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
            pa_re: [1.0; LANES],
            pa_im: [0.0; LANES],
            pa_exp: [0; LANES],
            pb_re: [1.0; LANES],
            pb_im: [0.0; LANES],
            pb_exp: [0; LANES],
            pz_re: [1.0; LANES],
            pz_im: [0.0; LANES],
            pz_exp: [0; LANES],
            near2: [f64::INFINITY; LANES],
        }
    }

    #[inline(always)]
    fn renormalize(&mut self) {
        renormalize_lanes(&mut self.pa_re, &mut self.pa_im, &mut self.pa_exp);
        renormalize_lanes(&mut self.pb_re, &mut self.pb_im, &mut self.pb_exp);
        renormalize_lanes(&mut self.pz_re, &mut self.pz_im, &mut self.pz_exp);
    }

    /// Adds the terms of the chunk's pairs (a_k, b_k, z_k).
    #[inline(always)]
    fn add_full(&mut self, zr: f64, zi: f64, k: &Chunk) {
        for l in 0..LANES {
            let dar = zr - k.ar[l];
            let dai = zi - k.ai[l];
            let dbr = zr - k.br[l];
            let dbi = zi - k.bi[l];
            let dzr = zr - k.wr[l];
            let dzi = zi - k.wi[l];
            // An iterate exactly on (or within 1e-100 of) a point makes this NaN; the
            // tracker then evaluates a hair away.
            let na = fma(dar, dar, dai * dai);
            let nb = fma(dbr, dbr, dbi * dbi);
            let nz = fma(dzr, dzr, dzi * dzi);
            let nab = na * nb;
            let inv = 1.0 / (nab * nz);
            let nz_inv = nz * inv;
            let ia = nb * nz_inv;
            let ib = na * nz_inv;
            let iz = nab * inv;
            // Reciprocals 1/d = conj(d)/|d|², summed.
            self.sa_re[l] = fma(dar, ia, self.sa_re[l]);
            self.sa_im[l] = fma(-dai, ia, self.sa_im[l]);
            self.sb_re[l] = fma(dbr, ib, self.sb_re[l]);
            self.sb_im[l] = fma(-dbi, ib, self.sb_im[l]);
            self.sz_re[l] = fma(dzr, iz, self.sz_re[l]);
            self.sz_im[l] = fma(-dzi, iz, self.sz_im[l]);
            let (pr, pi) = (self.pa_re[l], self.pa_im[l]);
            self.pa_re[l] = fma(pr, dar, -pi * dai);
            self.pa_im[l] = fma(pr, dai, pi * dar);
            let (pr, pi) = (self.pb_re[l], self.pb_im[l]);
            self.pb_re[l] = fma(pr, dbr, -pi * dbi);
            self.pb_im[l] = fma(pr, dbi, pi * dbr);
            let (pr, pi) = (self.pz_re[l], self.pz_im[l]);
            self.pz_re[l] = fma(pr, dzr, -pi * dzi);
            self.pz_im[l] = fma(pr, dzi, pi * dzr);
            // A NaN distance (an iterate on a point) leaves the minimum alone.
            self.near2[l] = if nz < self.near2[l] { nz } else { self.near2[l] };
        }
    }

    /// Adds one chunk, renormalising the products every [`RENORM_CHUNKS`] chunks.
    #[inline(always)]
    fn add_chunk(&mut self, zr: f64, zi: f64, c: &Chunk, since_renorm: &mut usize) {
        self.add_full(zr, zi, c);
        *since_renorm += 1;
        if *since_renorm == RENORM_CHUNKS {
            self.renormalize();
            *since_renorm = 0;
        }
    }

    /// Adds every pair k < `moving` for root `j` at z, in whole chunks. Inlined into
    /// [`Homotopy::eval`], whose accumulators are a local, so that they live in
    /// registers: through a `&mut` that escapes, each chunk stored and reloaded all
    /// of them, and the product chains waited on memory.
    ///
    /// One pass with no tail loop: root j's own lane takes the far point
    /// `F = z + 2^20` in place of z_j, and the last chunk is padded with a = b = w = F.
    /// The factors `z - F` cancel in the ratios Pb/Pa and Pa/Pz (j's lane adds one
    /// to Pz alone: [`FAR_EXP`] takes it out again) and the terms `1/(z - F)`, which
    /// are -2⁻²⁰ to 1e-22, are subtracted from the sums by the caller.
    /// Returns the number of padding lanes.
    #[inline(always)]
    fn accumulate_moving(&mut self, zr: f64, zi: f64, ends: &Endpoints, roots: &Roots, moving: usize, j: usize) -> usize {
        let (ar, ai, br, bi) = (
            &ends.a_re[..moving],
            &ends.a_im[..moving],
            &ends.b_re[..moving],
            &ends.b_im[..moving],
        );
        let (wr, wi) = (&roots.re[..moving], &roots.im[..moving]);
        let (far_r, far_i) = (zr + FAR, zi);
        let whole = moving / LANES;
        let own_chunk = j / LANES;
        let acc = self;
        let mut since_renorm = 0;
        let load = |chunk: usize| Chunk::load(chunk * LANES, ar, ai, br, bi, wr, wi);
        // The chunk holding j is patched on its own, so that the loops load straight
        // into registers.
        for chunk in 0..own_chunk.min(whole) {
            acc.add_chunk(zr, zi, &load(chunk), &mut since_renorm);
        }
        if own_chunk < whole {
            let mut c = load(own_chunk);
            (c.wr[j % LANES], c.wi[j % LANES]) = (far_r, far_i);
            acc.add_chunk(zr, zi, &c, &mut since_renorm);
        }
        for chunk in own_chunk + 1..whole {
            acc.add_chunk(zr, zi, &load(chunk), &mut since_renorm);
        }
        let k = whole * LANES;
        if k == moving {
            return 0;
        }
        let mut c = Chunk {
            ar: [far_r; LANES],
            ai: [far_i; LANES],
            br: [far_r; LANES],
            bi: [far_i; LANES],
            wr: [far_r; LANES],
            wi: [far_i; LANES],
        };
        for (l, i) in (k..moving).enumerate() {
            (c.ar[l], c.ai[l], c.br[l], c.bi[l]) = (ar[i], ai[i], br[i], bi[i]);
            (c.wr[l], c.wi[l]) = if i == j { (far_r, far_i) } else { (wr[i], wi[i]) };
        }
        acc.add_chunk(zr, zi, &c, &mut since_renorm);
        k + LANES - moving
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
    x.iter().sum()
}

/// The product of the lanes. Each lane is renormalised first (|mantissa| < 2√2), so
/// the mantissas multiply without overflow and only the result is renormalised.
#[inline(always)]
fn product_lanes(mut re: [f64; LANES], mut im: [f64; LANES], mut exp: [i64; LANES]) -> ScaledComplex {
    renormalize_lanes(&mut re, &mut im, &mut exp);
    let mut mantissa = C64::new(1.0, 0.0);
    for l in 0..LANES {
        mantissa *= C64::new(re[l], im[l]);
    }
    let mut out = ScaledComplex {
        mantissa,
        exp: exp.iter().sum(),
    };
    renormalize_branchless(&mut out.mantissa.re, &mut out.mantissa.im, &mut out.exp);
    out
}

/// The homotopy `γ P_a + λ P_b` at one parameter value μ = ln λ.
///
/// The text's path `(1 - s) γ P_a + s P_b` has the same roots with λ = s/(1 - s).
/// In s, the motion of a large group is squeezed into a sliver of width e^-n near 0
/// or 1; in μ it is spread out, and λ is carried as a binary exponent so any μ works.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Homotopy {
    pub gamma: C64,
    /// ln |γ + λ| (the same for every root: computed once, not per evaluation).
    ln_leading: f64,
    /// λ = `lambda_mantissa · 2^lambda_exp`, split once (not per evaluation).
    lambda_mantissa: f64,
    lambda_exp: i64,
}

impl Homotopy {
    /// The homotopy at μ = ln λ.
    pub fn at_mu(gamma: C64, mu: f64) -> Self {
        let ln_leading = if mu > 30.0 {
            mu + (1.0 + gamma * (-mu).exp()).norm().ln()
        } else {
            (gamma + mu.exp()).norm().ln()
        };
        let bits = mu / std::f64::consts::LN_2;
        let whole = bits.floor();
        Homotopy {
            gamma,
            ln_leading,
            lambda_mantissa: (bits - whole).exp2(),
            lambda_exp: whole as i64,
        }
    }

    /// The homotopy at the text's parameter s ∈ (0, 1).
    #[cfg(test)]
    pub fn at_s(gamma: C64, s: f64) -> Self {
        Homotopy::at_mu(gamma, (s / (1.0 - s)).ln())
    }

    /// `λ q` with λ = e^μ, scaled.
    pub fn lambda_times(&self, q: ScaledComplex) -> ScaledComplex {
        ScaledComplex {
            mantissa: q.mantissa * self.lambda_mantissa,
            exp: q.exp + self.lambda_exp,
        }
    }

    /// Newton correction `H/H'`, tangent `dz/dμ` and `H/P_a` (scaled) from the sums at z.
    pub fn combine(&self, sa: C64, sb: C64, q: ScaledComplex) -> (C64, C64, ScaledComplex) {
        let mut r = self.lambda_times(q);
        renormalize(&mut r.mantissa.re, &mut r.mantissa.im, &mut r.exp);
        let g = self.gamma;
        // Switch roles by the size of r = λ P_b/P_a so that nothing overflows. With
        // the mantissa's larger part in [1, 2), exp ≥ 0 means |r| ≥ 1 (no logarithm).
        if r.exp >= 0 {
            let rinv = r.recip().value();
            let num = g * rinv + 1.0;
            let den = g * rinv * sa + sb;
            (num / den, -den.inv(), r.mul_c(num))
        } else {
            let rv = r.value();
            let num = g + rv;
            let den = g * sa + rv * sb;
            (num / den, -rv / den, ScaledComplex { mantissa: num, exp: 0 })
        }
    }

    /// Evaluates root `j` (moving) at point `z`, against the other root
    /// approximations in `roots` (its own entry is skipped).
    pub fn eval(&self, ends: &Endpoints, roots: &Roots, moving: usize, j: usize, z: C64) -> RootEval {
        let (zr, zi) = (z.re, z.im);
        let mut lanes = Lanes::new();
        let padding = lanes.accumulate_moving(zr, zi, ends, roots, moving, j);
        lanes.accumulate_fixed(zr, zi, &roots.re[moving..], &roots.im[moving..]);
        // The far point's terms, 1/(z - F) = -2⁻²⁰ (to 1e-22), out of the sums.
        let far_term = C64::new(1.0 / FAR, 0.0);
        let sa = C64::new(sum_lanes(&lanes.sa_re), sum_lanes(&lanes.sa_im)) + far_term * padding as f64;
        let sb = C64::new(sum_lanes(&lanes.sb_re), sum_lanes(&lanes.sb_im)) + far_term * padding as f64;
        let sz = C64::new(sum_lanes(&lanes.sz_re), sum_lanes(&lanes.sz_im)) + far_term * (padding + 1) as f64;
        let pa = product_lanes(lanes.pa_re, lanes.pa_im, lanes.pa_exp);
        let pb = product_lanes(lanes.pb_re, lanes.pb_im, lanes.pb_exp);
        // Root j's own lane multiplied Pz by z - F = -2^20.
        let mut pz = product_lanes(lanes.pz_re, lanes.pz_im, lanes.pz_exp);
        pz.mantissa = -pz.mantissa;
        pz.exp -= FAR_EXP;
        let q = pb.mul(pa.recip());
        let u = pa.mul(pz.recip());
        let near2 = lanes.near2.iter().copied().fold(f64::INFINITY, f64::min);
        // Only the far point: no other root (a lone agent).
        let near2 = if near2 >= 0.25 * FAR * FAR { f64::INFINITY } else { near2 };
        self.finish(sa, sb, sz, q, u, near2)
    }

    fn finish(&self, sa: C64, sb: C64, sz: C64, q: ScaledComplex, u: ScaledComplex, near2: f64) -> RootEval {
        let (newton, tangent, h_over_pa) = self.combine(sa, sb, q);
        let aberth = newton / (1.0 - newton * sz);
        // |W| = |u| |H/P_a| / |γ + λ|: one logarithm of the scaled product.
        let ln_weierstrass = u.mul(h_over_pa).ln_abs() - self.ln_leading;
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

/// What one root's O(n) pass over the start and goal points gives at z (the per-root
/// tracker's evaluation; see [`root_pass`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RootPass {
    /// Σ 1/(z - a_k) and Σ 1/(z - b_k).
    pub sa: C64,
    pub sb: C64,
    /// Σ 1/(z - a_k)² - Σ 1/(z - b_k)².
    pub g2: C64,
    /// P_b(z)/P_a(z), scaled.
    pub ratio: ScaledComplex,
    /// The nearest point: 2k for a_k, 2k + 1 for b_k.
    pub nearest: usize,
    /// The second-nearest point, coded alike (the nearest's code if there is none).
    pub second: usize,
    /// Squared distances of the nearest and second-nearest points.
    pub nearest_q: f64,
    pub second_q: f64,
    /// Σ 1/|z - p|² over every point p but the nearest (kept apart: next to a point
    /// its terms dwarf the rest), and an upper bound on Σ 1/|z - p|³ over the same.
    pub s2_rest: f64,
    pub s3_rest: f64,
    /// Σ 1/|z - p|⁴ over the same points.
    pub s4_rest: f64,
}

/// Accumulator lanes of [`root_pass`].
#[derive(Clone, Copy)]
struct PassLanes {
    sa_re: [f64; LANES],
    sa_im: [f64; LANES],
    sb_re: [f64; LANES],
    sb_im: [f64; LANES],
    g2_re: [f64; LANES],
    /// Half the imaginary part (the factor 2 is applied once, after the sum).
    g2_half_im: [f64; LANES],
    pa_re: [f64; LANES],
    pa_im: [f64; LANES],
    pa_exp: [i64; LANES],
    pb_re: [f64; LANES],
    pb_im: [f64; LANES],
    pb_exp: [i64; LANES],
    /// Σ 1/|z - p|² and Σ 1/|z - p|⁴ over every point but the hinted one.
    s2: [f64; LANES],
    s4: [f64; LANES],
    /// The nearest point other than the hinted one, per lane: squared distance and
    /// chunk (as f64, exact below 2^53, so that the selects stay in vector registers);
    /// which of a_k, b_k it is is found again after the pass.
    best_q: [f64; LANES],
    best_chunk: [f64; LANES],
}

/// The hinted point's place in its chunk, for [`PassLanes::add_chunk`].
#[derive(Clone, Copy)]
struct Excluded {
    lane: usize,
    goal: bool,
}

impl PassLanes {
    /// Rescales the running products (at most [`RENORM_CHUNKS`] factors apart).
    #[inline(always)]
    fn renormalize(&mut self) {
        renormalize_lanes(&mut self.pa_re, &mut self.pa_im, &mut self.pa_exp);
        renormalize_lanes(&mut self.pb_re, &mut self.pb_im, &mut self.pb_exp);
    }

    /// Adds the whole chunks `chunks` of the start and goal points `ends` (real and
    /// imaginary parts of a, then of b), renormalising every [`RENORM_CHUNKS`]. The
    /// accumulators are copied into a local for the loop and back after it: through
    /// `&mut self` (or by value across a call) every chunk stored and reloaded them,
    /// and the sums' chains waited on memory.
    #[inline(always)]
    fn add_chunks<const MASKED: bool>(&mut self, zr: f64, zi: f64, ends: [&[f64]; 4], chunks: std::ops::Range<usize>, excluded: Excluded) {
        let mut acc = *self;
        let lanes = |x: &[f64], chunk: usize| -> [f64; LANES] { x[chunk * LANES..(chunk + 1) * LANES].try_into().expect("a whole chunk") };
        for chunk in chunks {
            let (ar, ai, br, bi) = (
                lanes(ends[0], chunk),
                lanes(ends[1], chunk),
                lanes(ends[2], chunk),
                lanes(ends[3], chunk),
            );
            acc.add_chunk::<MASKED>(zr, zi, &ar, &ai, &br, &bi, chunk as f64, excluded);
            if chunk % RENORM_CHUNKS == RENORM_CHUNKS - 1 {
                acc.renormalize();
            }
        }
        *self = acc;
    }

    /// Adds the pairs (a_k, b_k) of one chunk. With `MASKED`, the point `excluded` is
    /// left out of s2, s4 and the nearest (only the hinted point's chunk pays for it).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_chunk<const MASKED: bool>(
        &mut self,
        zr: f64,
        zi: f64,
        ar: &[f64; LANES],
        ai: &[f64; LANES],
        br: &[f64; LANES],
        bi: &[f64; LANES],
        chunk: f64,
        excluded: Excluded,
    ) {
        for l in 0..LANES {
            let (dar, dai, dbr, dbi) = (zr - ar[l], zi - ai[l], zr - br[l], zi - bi[l]);
            let na = fma(dar, dar, dai * dai);
            let nb = fma(dbr, dbr, dbi * dbi);
            let inv = 1.0 / (na * nb);
            let (ra, rb) = (nb * inv, na * inv);
            // 1/(z - a) and 1/(z - b).
            let (ur, ui) = (dar * ra, -dai * ra);
            let (vr, vi) = (dbr * rb, -dbi * rb);
            self.sa_re[l] += ur;
            self.sa_im[l] += ui;
            self.sb_re[l] += vr;
            self.sb_im[l] += vi;
            // 1/(z - a)² - 1/(z - b)², each term apart so that the sums' chains stay short.
            self.g2_re[l] += fma(ur, ur, -ui * ui) - fma(vr, vr, -vi * vi);
            self.g2_half_im[l] += fma(ur, ui, -vr * vi);
            let (pr, pi) = (self.pa_re[l], self.pa_im[l]);
            self.pa_re[l] = fma(pr, dar, -pi * dai);
            self.pa_im[l] = fma(pr, dai, pi * dar);
            let (pr, pi) = (self.pb_re[l], self.pb_im[l]);
            self.pb_re[l] = fma(pr, dbr, -pi * dbi);
            self.pb_im[l] = fma(pr, dbi, pi * dbr);
            let (skip_a, skip_b) = if MASKED && l == excluded.lane {
                (!excluded.goal, excluded.goal)
            } else {
                (false, false)
            };
            let (ra, rb) = (if skip_a { 0.0 } else { ra }, if skip_b { 0.0 } else { rb });
            let (na, nb) = (if skip_a { f64::INFINITY } else { na }, if skip_b { f64::INFINITY } else { nb });
            self.s2[l] += ra + rb;
            self.s4[l] += fma(ra, ra, rb * rb);
            let q = if nb < na { nb } else { na };
            let better = q < self.best_q[l];
            self.best_chunk[l] = if better { chunk } else { self.best_chunk[l] };
            self.best_q[l] = if better { q } else { self.best_q[l] };
        }
    }
}

/// One root's pass at z over the start and goal points (O(n), no other root needed):
/// the sums and products of [`RootPass`]. `hint` is the code of the point expected
/// nearest (the last pass's): its terms are kept apart from the sums, and if another
/// point is nearer the pass runs again with that one. Accumulates in lanes the
/// compiler vectorises, like [`Homotopy::eval`]; an exact hit on a point gives
/// non-finite sums.
pub(crate) fn root_pass(ends: &Endpoints, z: C64, hint: usize) -> RootPass {
    let first = root_pass_with(ends, z, hint);
    if first.nearest == hint {
        first
    } else {
        let again = root_pass_with(ends, z, first.nearest);
        if again.nearest == first.nearest {
            again
        } else {
            first
        }
    }
}

fn root_pass_with(ends: &Endpoints, z: C64, hint: usize) -> RootPass {
    let m = ends.a_re.len();
    let (zr, zi) = (z.re, z.im);
    let mut acc = PassLanes {
        sa_re: [0.0; LANES],
        sa_im: [0.0; LANES],
        sb_re: [0.0; LANES],
        sb_im: [0.0; LANES],
        g2_re: [0.0; LANES],
        g2_half_im: [0.0; LANES],
        pa_re: [1.0; LANES],
        pa_im: [0.0; LANES],
        pa_exp: [0; LANES],
        pb_re: [1.0; LANES],
        pb_im: [0.0; LANES],
        pb_exp: [0; LANES],
        s2: [0.0; LANES],
        s4: [0.0; LANES],
        best_q: [f64::INFINITY; LANES],
        best_chunk: [0.0; LANES],
    };
    let (ar, ai, br, bi) = (&ends.a_re[..m], &ends.a_im[..m], &ends.b_re[..m], &ends.b_im[..m]);
    let whole = m / LANES;
    let excluded = Excluded {
        lane: (hint / 2) % LANES,
        goal: hint % 2 == 1,
    };
    let hint_chunk = (hint / 2) / LANES;
    // The hinted point's chunk on its own, so that the others test nothing.
    let ends = [ar, ai, br, bi];
    acc.add_chunks::<false>(zr, zi, ends, 0..hint_chunk.min(whole), excluded);
    if hint_chunk < whole {
        acc.add_chunks::<true>(zr, zi, ends, hint_chunk..hint_chunk + 1, excluded);
        acc.add_chunks::<false>(zr, zi, ends, hint_chunk + 1..whole, excluded);
    }
    // The tail, padded with the far point z + 2^20 for both a and b: its factors cancel
    // in P_b/P_a and its terms in φ' and φ''; its s2, s4 terms are taken out below.
    let tail = m - whole * LANES;
    if tail > 0 {
        let far = [zr + FAR; LANES];
        let (mut a_re, mut a_im, mut b_re, mut b_im) = (far, [zi; LANES], far, [zi; LANES]);
        for l in 0..tail {
            let k = whole * LANES + l;
            (a_re[l], a_im[l], b_re[l], b_im[l]) = (ar[k], ai[k], br[k], bi[k]);
        }
        acc.add_chunk::<true>(
            zr,
            zi,
            &a_re,
            &a_im,
            &b_re,
            &b_im,
            whole as f64,
            if hint_chunk == whole {
                excluded
            } else {
                Excluded { lane: LANES, goal: false }
            },
        );
    }
    let padding = if tail > 0 { LANES - tail } else { 0 } as f64;
    let s2 = sum_lanes(&acc.s2) - 2.0 * padding / (FAR * FAR);
    // Σ r^{3/2} ≤ (Σ r · Σ r²)^{1/2} (Cauchy–Schwarz): no square root per point.
    let s4 = sum_lanes(&acc.s4) - 2.0 * padding / (FAR * FAR * FAR * FAR);
    let s3 = (s2 * s4).sqrt();
    let winner = (0..LANES).fold(0, |w, l| if acc.best_q[l] < acc.best_q[w] { l } else { w });
    let other_q = acc.best_q[winner];
    // Which of the winning chunk's pair is the nearest (the hinted point is not).
    let k = acc.best_chunk[winner] as usize * LANES + winner;
    let other = if k >= m {
        None
    } else if 2 * k == hint {
        Some(2 * k + 1)
    } else if 2 * k + 1 == hint {
        Some(2 * k)
    } else {
        let q = |x: f64, y: f64| fma(zr - x, zr - x, (zi - y) * (zi - y));
        Some(if q(br[k], bi[k]) < q(ar[k], ai[k]) { 2 * k + 1 } else { 2 * k })
    };
    let (other_q, other) = match other {
        Some(code) => (other_q, code),
        None => (f64::INFINITY, hint),
    };
    // The hinted point's own distance.
    let k = (hint / 2).min(m.saturating_sub(1));
    let hint_q = if m == 0 {
        f64::INFINITY
    } else if hint % 2 == 0 {
        (z - C64::new(ar[k], ai[k])).norm_sqr()
    } else {
        (z - C64::new(br[k], bi[k])).norm_sqr()
    };
    let (nearest, second, nearest_q, second_q) = if hint_q <= other_q {
        (hint, other, hint_q, other_q)
    } else {
        // Not the nearest: the caller's pass runs again with `other` as the hint.
        (other, hint, other_q, hint_q)
    };
    let pa = product_lanes(acc.pa_re, acc.pa_im, acc.pa_exp);
    let pb = product_lanes(acc.pb_re, acc.pb_im, acc.pb_exp);
    // The far point's terms 1/(z - F) = -2⁻²⁰ (to 1e-22), out of the sums.
    let far_terms = C64::new(padding / FAR, 0.0);
    RootPass {
        sa: C64::new(sum_lanes(&acc.sa_re), sum_lanes(&acc.sa_im)) + far_terms,
        sb: C64::new(sum_lanes(&acc.sb_re), sum_lanes(&acc.sb_im)) + far_terms,
        g2: C64::new(sum_lanes(&acc.g2_re), 2.0 * sum_lanes(&acc.g2_half_im)),
        ratio: pb.mul(pa.recip()),
        nearest,
        second,
        nearest_q,
        second_q,
        s2_rest: s2,
        s3_rest: s3,
        s4_rest: s4,
    }
}

/// `Π_k (x - p_k) / Π_{k≠skip} (x - r_k)` for the tangents at the exact ends of the path.
///
/// The numerator and the denominator run as products of their own in [`LANES`]
/// lanes, renormalised every [`RENORM_CHUNKS`] chunks like the pass's products, and
/// divide once at the end: a division and a renormalisation per factor cost several
/// times the pass itself (every root needs two of these per leg).
pub(crate) fn ratio_product(x: C64, numer: &[C64], denom: &[C64], skip: usize) -> ScaledComplex {
    let one = ([1.0; LANES], [0.0; LANES], [0; LANES]);
    let (mut num, mut den) = (one, one);
    let count = numer.len().max(denom.len());
    let factor = |points: &[C64], k: usize| match points.get(k) {
        Some(&p) => x - p,
        None => C64::new(1.0, 0.0),
    };
    let multiply = |acc: &mut ([f64; LANES], [f64; LANES], [i64; LANES]), f: [C64; LANES]| {
        for ((re, im), f) in acc.0.iter_mut().zip(acc.1.iter_mut()).zip(f) {
            let (pr, pi) = (*re, *im);
            *re = fma(pr, f.re, -pi * f.im);
            *im = fma(pr, f.im, pi * f.re);
        }
    };
    for chunk in 0..count.div_ceil(LANES) {
        let base = chunk * LANES;
        let (mut nf, mut df) = ([C64::new(1.0, 0.0); LANES], [C64::new(1.0, 0.0); LANES]);
        if base + LANES <= numer.len().min(denom.len()) {
            for l in 0..LANES {
                nf[l] = x - numer[base + l];
                df[l] = x - denom[base + l];
            }
        } else {
            for l in 0..LANES {
                nf[l] = factor(numer, base + l);
                df[l] = factor(denom, base + l);
            }
        }
        if skip / LANES == chunk {
            df[skip % LANES] = C64::new(1.0, 0.0);
        }
        multiply(&mut num, nf);
        multiply(&mut den, df);
        if chunk % RENORM_CHUNKS == RENORM_CHUNKS - 1 {
            renormalize_lanes(&mut num.0, &mut num.1, &mut num.2);
            renormalize_lanes(&mut den.0, &mut den.1, &mut den.2);
        }
    }
    product_lanes(num.0, num.1, num.2).mul(product_lanes(den.0, den.1, den.2).recip())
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

    /// The lanes' ratio against the plain product of the quotients, for sizes with and
    /// without a partial last chunk and every skipped index; and with more factors
    /// than a plain product can hold (ln |ratio| against the sum of the logarithms).
    #[test]
    fn ratio_product_matches_the_plain_product() {
        for n in [1, 2, 3, 4, 5, 13, 16, 67, 70] {
            let numer = sample_points(n, 7 + n as u64);
            let denom = sample_points(n, 1000 + n as u64);
            for skip in 0..n {
                let x = denom[skip];
                let plain: C64 = (0..n)
                    .map(|k| if k == skip { x - numer[k] } else { (x - numer[k]) / (x - denom[k]) })
                    .product();
                let lanes = ratio_product(x, &numer, &denom, skip).value();
                assert!(
                    (lanes - plain).norm() <= 1e-12 * plain.norm(),
                    "n {n}, skip {skip}: {lanes} against {plain}"
                );
            }
        }
        // 3000 factors of about 10 over factors of about 0.1: |ratio| near 10^6000.
        let n = 3000;
        let denom = sample_points(n, 5).into_iter().map(|p| p * 0.01).collect::<Vec<_>>();
        let numer = sample_points(n, 6)
            .into_iter()
            .map(|p| p * 5.0 + C64::new(10.0, 0.0))
            .collect::<Vec<_>>();
        let x = denom[17];
        let ln_plain: f64 = (0..n)
            .map(|k| (x - numer[k]).norm().ln() - if k == 17 { 0.0 } else { (x - denom[k]).norm().ln() })
            .sum();
        let ln_lanes = ratio_product(x, &numer, &denom, 17).ln_abs();
        assert!(
            ln_plain > 1000.0 && (ln_lanes - ln_plain).abs() <= 1e-9 * ln_plain,
            "{ln_lanes} against {ln_plain}"
        );
    }

    #[test]
    fn product_form_matches_direct_evaluation() {
        // Sizes with and without a padded last chunk, and with root j's own lane in
        // a whole chunk or in the padded one.
        for n in [1, 2, 4, 13, 16, 67] {
            product_form_matches_direct_evaluation_for(n);
        }
    }

    fn product_form_matches_direct_evaluation_for(n: usize) {
        let a = sample_points(n, 1);
        let b = sample_points(n, 2);
        let z_points = sample_points(n, 3);
        let ends = Endpoints::new(&a, &b);
        let roots = Roots::from_points(&z_points);
        let h = Homotopy::at_s(C64::from_polar(1.0, 0.7), 0.37);
        for j in 0..n {
            let z = z_points[j];
            let e = h.eval(&ends, &roots, n, j, z);
            let lambda = 0.37 / (1.0 - 0.37);
            let hv = h.gamma * poly_eval(&a, z) + lambda * poly_eval(&b, z);
            let hd = h.gamma * poly_deriv(&a, z) + lambda * poly_deriv(&b, z);
            let newton = hv / hd;
            // dz/dμ = λ dz/dλ = -λ P_b / (γ P_a' + λ P_b'), λ = s/(1-s).
            let tangent = -(poly_eval(&b, z) * lambda) / (h.gamma * poly_deriv(&a, z) + lambda * poly_deriv(&b, z));
            assert!(
                (e.tangent - tangent).norm() <= 1e-11 * tangent.norm(),
                "tangent mismatch at {j} of {n}"
            );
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
            assert!(
                (e.ln_weierstrass - w.norm().ln()).abs() < 1e-10,
                "weierstrass mismatch at {j} of {n}"
            );
            let aberth = newton / (1.0 - newton * sz);
            assert!((e.aberth - aberth).norm() <= 1e-10 * aberth.norm(), "aberth mismatch at {j} of {n}");
            assert!(
                e.nearest2 == near2 || (e.nearest2 - near2).abs() <= 1e-14,
                "nearest mismatch at {j} of {n}: {} vs {near2}",
                e.nearest2
            );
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

    /// The per-root pass against plain sums over every point, for every hint (right or
    /// wrong) and lengths that leave a tail: the sums, the ratio, the nearest point,
    /// the sums without it, and the bound on Σ 1/d³.
    #[test]
    fn root_pass_matches_plain_sums() {
        // 150 points: the products are renormalised inside and after the hinted chunk.
        for (n, seed) in [(1, 3), (3, 5), (4, 7), (9, 11), (37, 13), (150, 17)] {
            let a = sample_points(n, seed);
            let b = sample_points(n, seed + 100);
            let ends = Endpoints::new(&a, &b);
            let z = C64::new(0.123, -0.457);
            let points: Vec<C64> = (0..2 * n).map(|c| if c % 2 == 0 { a[c / 2] } else { b[c / 2] }).collect();
            let sa: C64 = a.iter().map(|&p| (z - p).inv()).sum();
            let sb: C64 = b.iter().map(|&p| (z - p).inv()).sum();
            let g2: C64 = a.iter().map(|&p| (z - p).powi(-2)).sum::<C64>() - b.iter().map(|&p| (z - p).powi(-2)).sum::<C64>();
            let ratio = poly_eval(&b, z) / poly_eval(&a, z);
            let nearest = (0..2 * n)
                .min_by(|&i, &j| (z - points[i]).norm().total_cmp(&(z - points[j]).norm()))
                .expect("points");
            let rest = || (0..2 * n).filter(|&c| c != nearest).map(|c| (z - points[c]).norm());
            let s2: f64 = rest().map(|d| d.powi(-2)).sum();
            let s3: f64 = rest().map(|d| d.powi(-3)).sum();
            let s4: f64 = rest().map(|d| d.powi(-4)).sum();
            let second = rest().fold(f64::INFINITY, f64::min);
            let second_code = (0..2 * n)
                .filter(|&c| c != nearest)
                .min_by(|&i, &j| (z - points[i]).norm().total_cmp(&(z - points[j]).norm()));
            for hint in 0..2 * n {
                let pass = root_pass(&ends, z, hint);
                let close = |x: C64, y: C64| (x - y).norm() <= 1e-12 * (1.0 + y.norm());
                assert!(
                    close(pass.sa, sa) && close(pass.sb, sb) && close(pass.g2, g2),
                    "n {n} hint {hint}: sums"
                );
                assert!(close(pass.ratio.value(), ratio), "n {n} hint {hint}: ratio");
                assert_eq!(pass.nearest, nearest, "n {n} hint {hint}: nearest");
                assert!(
                    (pass.nearest_q.sqrt() - (z - points[nearest]).norm()).abs() <= 1e-15,
                    "nearest distance"
                );
                assert!((pass.second_q.sqrt() - second).abs() <= 1e-15 || n == 1, "second distance");
                if let Some(code) = second_code {
                    assert_eq!(pass.second, code, "n {n} hint {hint}: second");
                }
                assert!(
                    (pass.s2_rest - s2).abs() <= 1e-12 * s2.max(1.0),
                    "n {n} hint {hint}: s2 {} vs {s2}",
                    pass.s2_rest
                );
                assert!(pass.s3_rest >= s3 * (1.0 - 1e-12), "n {n}: s3 bound {} below {s3}", pass.s3_rest);
                assert!(
                    (pass.s4_rest - s4).abs() <= 1e-12 * s4.max(1.0),
                    "n {n}: s4 {} vs {s4}",
                    pass.s4_rest
                );
            }
        }
    }
}
