//! Affine motion maps x(s) = Q(s) X + b(s) of a whole formation, s ∈ [0, 1].

use crate::data::{DataError, DataRule};
use crate::geometry::matrix::{self, Mat};
use crate::path::{Point, MAX_COORDINATE};
use serde::{Deserialize, Serialize};

pub mod chain;

pub use chain::{BoxChain, BoxKnot, BoxKnotSpec, BoxPose};

/// A map's value and its first two derivatives in s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const D: usize> {
    /// Q, dQ/ds, d²Q/ds².
    pub q: [Mat<D>; 3],
    /// b, db/ds, d²b/ds².
    pub b: [Point<D>; 3],
}

/// The polar path: Q(s) = R(s) E(s) with R(s) = exp(sΩ) a rotation and
/// E(s) = exp(sL), L = log S symmetric; the formation turns about `center`
/// while the center moves straight by `shift`:
/// x(s) = Q(s)(X − c) + c + s · shift. det Q(s) = exp(s tr L) > 0 for every s.
#[derive(Clone, Debug, PartialEq)]
pub struct PolarMap<const D: usize> {
    /// c: the point the formation turns and stretches about (its centroid).
    pub center: Point<D>,
    /// Displacement of c over the whole motion.
    pub shift: Point<D>,
    /// Ω, skew: the rotation generator (angle θ in 2-D, θ · axis in 3-D).
    pub generator: Mat<D>,
    /// L = log S, symmetric.
    pub log_stretch: Mat<D>,
    eigenvalues: [f64; D],
    eigenvectors: Mat<D>,
}

/// Polynomial entries: Q(s) = Σ_k Q_k s^k, b(s) = Σ_k b_k s^k (the text's
/// quadratic-in-time family, with s = t/T).
#[derive(Clone, Debug, PartialEq)]
pub struct PolynomialMap<const D: usize> {
    /// Q_k, k = 0, 1, ….
    pub q: Vec<Mat<D>>,
    /// b_k, k = 0, 1, ….
    pub b: Vec<Point<D>>,
}

/// An affine motion of the formation.
#[derive(Clone, Debug, PartialEq)]
pub enum AffineMap<const D: usize> {
    /// Rotation and stretch interpolated geometrically.
    Polar(PolarMap<D>),
    /// Polynomial entries.
    Polynomial(PolynomialMap<D>),
    /// The group's bounding box through a chain of poses (among obstacles).
    Boxes(BoxChain<D>),
}

/// The stored form of a map (plan files): nested lists, any dimension.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "family", rename_all = "snake_case", deny_unknown_fields)]
pub enum MapSpec {
    /// See [`PolarMap`].
    Polar {
        /// c.
        center: Vec<f64>,
        /// Displacement of c.
        shift: Vec<f64>,
        /// Ω (skew).
        generator: Vec<Vec<f64>>,
        /// L = log S (symmetric).
        log_stretch: Vec<Vec<f64>>,
    },
    /// See [`PolynomialMap`].
    Polynomial {
        /// Q_k.
        q: Vec<Vec<Vec<f64>>>,
        /// b_k.
        b: Vec<Vec<f64>>,
    },
    /// See [`BoxChain`].
    Boxes {
        /// c₀, the reference box's centre.
        reference: Vec<f64>,
        /// V, the reference box's axes as columns.
        axes: Vec<Vec<f64>>,
        /// The poses.
        knots: Vec<BoxKnotSpec>,
    },
}

impl MapSpec {
    /// How many numbers the map holds: the whole shared plan of a continuum plan.
    pub fn size(&self) -> usize {
        match self {
            MapSpec::Polar {
                center,
                shift,
                generator,
                log_stretch,
            } => {
                center.len() + shift.len() + generator.iter().map(Vec::len).sum::<usize>() + log_stretch.iter().map(Vec::len).sum::<usize>()
            }
            MapSpec::Polynomial { q, b } => q.iter().flatten().map(Vec::len).sum::<usize>() + b.iter().map(Vec::len).sum::<usize>(),
            MapSpec::Boxes { reference, axes, knots } => {
                reference.len()
                    + axes.iter().map(Vec::len).sum::<usize>()
                    + knots
                        .iter()
                        .map(|k| 1 + k.center.len() + k.turn.iter().map(Vec::len).sum::<usize>() + k.log_scale.len())
                        .sum::<usize>()
            }
        }
    }
}

impl<const D: usize> PolarMap<D> {
    /// From its parts; `log_stretch` is symmetrised.
    pub fn new(center: Point<D>, shift: Point<D>, generator: Mat<D>, log_stretch: Mat<D>) -> Self {
        let l = matrix::scaled(0.5, &matrix::add_scaled(&log_stretch, 1.0, &matrix::transpose(&log_stretch)));
        let (eigenvalues, eigenvectors) = matrix::symmetric_eigen(&l);
        PolarMap {
            center,
            shift,
            generator,
            log_stretch: l,
            eigenvalues,
            eigenvectors,
        }
    }

    /// Eigenvalues of L: the log-stretches along its principal axes.
    pub fn stretch_logs(&self) -> [f64; D] {
        self.eigenvalues
    }

    /// Eigenvectors of L as columns.
    pub fn stretch_axes(&self) -> Mat<D> {
        self.eigenvectors
    }

    /// V diag(f(λ)) Vᵀ.
    fn spectral(&self, f: impl Fn(f64) -> f64) -> Mat<D> {
        let v = &self.eigenvectors;
        let fl: [f64; D] = std::array::from_fn(|k| f(self.eigenvalues[k]));
        std::array::from_fn(|i| std::array::from_fn(|j| (0..D).map(|k| v[i][k] * fl[k] * v[j][k]).sum()))
    }
}

/// Largest rotation a polar map file may ask for, in radians.
pub const MAX_ROTATION: f64 = 1e6;
/// Largest norm of a polar map's log-stretch: stretches stay within e^230 ≈ 10¹⁰⁰,
/// so positions stay finite.
pub const MAX_LOG_STRETCH: f64 = 230.0;
/// Most coefficients of a polynomial map (in s) a map file may have.
pub const MAX_COEFFICIENTS: usize = 8;

impl<const D: usize> AffineMap<D> {
    /// Q(s) and b(s).
    pub fn at(&self, s: f64) -> (Mat<D>, Point<D>) {
        match self {
            AffineMap::Polar(p) => {
                let r = matrix::rotation_exp(&matrix::scaled(s, &p.generator));
                let q = matrix::mul(&r, &p.spectral(|l| (s * l).exp()));
                let qc = matrix::apply(&q, &p.center);
                (q, std::array::from_fn(|i| p.center[i] + s * p.shift[i] - qc[i]))
            }
            AffineMap::Polynomial(m) => (poly_mat(&m.q, s, 0), poly_vec(&m.b, s, 0)),
            AffineMap::Boxes(c) => c.at(s),
        }
    }

    /// Value and first two s-derivatives.
    pub fn jet(&self, s: f64) -> Jet<D> {
        match self {
            AffineMap::Polar(p) => {
                let g = &p.generator;
                let r = matrix::rotation_exp(&matrix::scaled(s, g));
                let e = p.spectral(|l| (s * l).exp());
                let le = p.spectral(|l| l * (s * l).exp());
                let lle = p.spectral(|l| l * l * (s * l).exp());
                let q = matrix::mul(&r, &e);
                let rle = matrix::mul(&r, &le);
                // Q' = ΩQ + R L E; Q'' = Ω²Q + 2Ω R L E + R L² E (Ω commutes with R).
                let q1 = matrix::add_scaled(&matrix::mul(g, &q), 1.0, &rle);
                let q2 = matrix::add_scaled(
                    &matrix::add_scaled(&matrix::mul(g, &matrix::mul(g, &q)), 2.0, &matrix::mul(g, &rle)),
                    1.0,
                    &matrix::mul(&r, &lle),
                );
                let c = &p.center;
                let (qc, q1c, q2c) = (matrix::apply(&q, c), matrix::apply(&q1, c), matrix::apply(&q2, c));
                Jet {
                    q: [q, q1, q2],
                    b: [
                        std::array::from_fn(|i| c[i] + s * p.shift[i] - qc[i]),
                        std::array::from_fn(|i| p.shift[i] - q1c[i]),
                        std::array::from_fn(|i| -q2c[i]),
                    ],
                }
            }
            AffineMap::Polynomial(m) => Jet {
                q: [poly_mat(&m.q, s, 0), poly_mat(&m.q, s, 1), poly_mat(&m.q, s, 2)],
                b: [poly_vec(&m.b, s, 0), poly_vec(&m.b, s, 1), poly_vec(&m.b, s, 2)],
            },
            AffineMap::Boxes(c) => c.jet(s),
        }
    }

    /// Upper bounds over s ∈ [0, 1] on ‖d^k Q/ds^k‖₂ for k = 0..=3.
    pub fn q_bounds(&self) -> [f64; 4] {
        match self {
            AffineMap::Polar(p) => {
                // d^k/ds^k (R E) = Σ binom(k, j) Ω^j R L^(k−j) E: ‖·‖ ≤ (θ + ‖L‖)^k ‖E‖.
                let theta = matrix::frobenius(&p.generator) / std::f64::consts::SQRT_2;
                let l_norm = p.eigenvalues.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                let e_max = p.eigenvalues.iter().fold(0.0f64, |a, &x| a.max(x)).exp();
                let rate = theta + l_norm;
                std::array::from_fn(|k| rate.powi(k as i32) * e_max * (1.0 + 1e-12))
            }
            AffineMap::Polynomial(m) => std::array::from_fn(|k| {
                m.q.iter()
                    .enumerate()
                    .skip(k)
                    .map(|(j, qj)| falling(j, k) * matrix::frobenius(qj))
                    .sum::<f64>()
                    * (1.0 + 1e-12)
            }),
            AffineMap::Boxes(c) => c.q_bounds(),
        }
    }

    /// Upper bounds over s ∈ [0, 1] on |d^k b/ds^k| for k = 0..=3.
    pub fn b_bounds(&self) -> [f64; 4] {
        match self {
            AffineMap::Polar(p) => {
                let q = self.q_bounds();
                let c = crate::geometry::norm(&p.center);
                let shift = crate::geometry::norm(&p.shift);
                [c + shift + q[0] * c, shift + q[1] * c, q[2] * c, q[3] * c].map(|x| x * (1.0 + 1e-12))
            }
            AffineMap::Polynomial(m) => std::array::from_fn(|k| {
                m.b.iter()
                    .enumerate()
                    .skip(k)
                    .map(|(j, bj)| falling(j, k) * crate::geometry::norm(bj))
                    .sum::<f64>()
                    * (1.0 + 1e-12)
            }),
            AffineMap::Boxes(c) => c.b_bounds(),
        }
    }

    /// The stored form.
    pub fn spec(&self) -> MapSpec {
        let m = |a: &Mat<D>| a.iter().map(|r| r.to_vec()).collect::<Vec<_>>();
        match self {
            AffineMap::Polar(p) => MapSpec::Polar {
                center: p.center.to_vec(),
                shift: p.shift.to_vec(),
                generator: m(&p.generator),
                log_stretch: m(&p.log_stretch),
            },
            AffineMap::Polynomial(pm) => MapSpec::Polynomial {
                q: pm.q.iter().map(m).collect(),
                b: pm.b.iter().map(|v| v.to_vec()).collect(),
            },
            AffineMap::Boxes(c) => {
                let (reference, axes, knots) = c.spec_parts();
                MapSpec::Boxes { reference, axes, knots }
            }
        }
    }

    /// From the stored form, checking dimensions and finiteness.
    pub fn from_spec(spec: &MapSpec) -> Result<Self, DataError> {
        let vector = spec_vector::<D>;
        let mat = spec_matrix::<D>;
        match spec {
            MapSpec::Polar {
                center,
                shift,
                generator,
                log_stretch,
            } => {
                let g = mat(generator, "generator")?;
                if (0..D).any(|i| (0..D).any(|j| (g[i][j] + g[j][i]).abs() > 1e-12 * (1.0 + g[i][j].abs()))) {
                    return Err(DataError::new("generator", DataRule::NotSkew));
                }
                let frobenius = |m: &Mat<D>| m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
                if frobenius(&g) / std::f64::consts::SQRT_2 > MAX_ROTATION {
                    return Err(DataError::new("generator", DataRule::TurnTooLarge { max: MAX_ROTATION }));
                }
                let l = mat(log_stretch, "log_stretch")?;
                if (0..D).any(|i| (0..D).any(|j| (l[i][j] - l[j][i]).abs() > 1e-12 * (1.0 + l[i][j].abs()))) {
                    return Err(DataError::new("log_stretch", DataRule::NotSymmetric));
                }
                if frobenius(&l) > MAX_LOG_STRETCH {
                    return Err(DataError::new(
                        "log_stretch",
                        DataRule::StretchTooLarge {
                            size: frobenius(&l),
                            max: MAX_LOG_STRETCH,
                        },
                    ));
                }
                Ok(AffineMap::Polar(PolarMap::new(
                    vector(center, "center")?,
                    vector(shift, "shift")?,
                    g,
                    mat(log_stretch, "log_stretch")?,
                )))
            }
            MapSpec::Polynomial { q, b } => {
                for (field, got) in [("q", q.len()), ("b", b.len())] {
                    if !(1..=MAX_COEFFICIENTS).contains(&got) {
                        return Err(DataError::new(
                            field,
                            DataRule::Count {
                                min: 1,
                                max: MAX_COEFFICIENTS,
                                got,
                            },
                        ));
                    }
                }
                Ok(AffineMap::Polynomial(PolynomialMap {
                    q: q.iter().map(|m| mat(m, "q")).collect::<Result<_, _>>()?,
                    b: b.iter().map(|v| vector(v, "b")).collect::<Result<_, _>>()?,
                }))
            }
            MapSpec::Boxes { reference, axes, knots } => Ok(AffineMap::Boxes(BoxChain::from_spec_parts(reference, axes, knots)?)),
        }
    }

    /// Positions of all agents at s into `out` (one entry per start point): the
    /// hot loop of evaluation, parallel over chunks of agents for large groups.
    pub fn positions_into(&self, s: f64, start: &[Point<D>], out: &mut [Point<D>]) {
        use rayon::prelude::*;
        let (q, b) = self.at(s);
        let apply = |(x, y): (&Point<D>, &mut Point<D>)| {
            *y = std::array::from_fn(|i| {
                let mut acc = b[i];
                for k in 0..D {
                    acc = q[i][k].mul_add(x[k], acc);
                }
                acc
            })
        };
        const CHUNK: usize = 1 << 14;
        if start.len() >= 4 * CHUNK {
            start
                .par_chunks(CHUNK)
                .zip(out.par_chunks_mut(CHUNK))
                .for_each(|(xs, ys)| xs.iter().zip(ys.iter_mut()).for_each(apply));
        } else {
            start.iter().zip(out.iter_mut()).for_each(apply);
        }
    }
}

impl<const D: usize> AffineMap<D> {
    /// Positions of all agents at many values of s, streamed block by block: for each
    /// block of `block` agents and each s (in order), `consume(sample, first_agent,
    /// positions)` gets that block's positions. The block stays in cache across all
    /// samples, so this runs at arithmetic speed rather than memory speed; blocks are
    /// processed in parallel (the consumer must be `Sync`).
    pub fn stream_positions(&self, s_values: &[f64], start: &[Point<D>], block: usize, consume: impl Fn(usize, usize, &[Point<D>]) + Sync) {
        use rayon::prelude::*;
        let maps: Vec<(Mat<D>, Point<D>)> = s_values.iter().map(|&s| self.at(s)).collect();
        let block = block.max(1);
        start.par_chunks(block).enumerate().for_each_init(
            || vec![[0.0; D]; block],
            |buffer, (k, xs)| {
                let out = &mut buffer[..xs.len()];
                for (sample, (q, b)) in maps.iter().enumerate() {
                    for (x, y) in xs.iter().zip(out.iter_mut()) {
                        *y = std::array::from_fn(|i| {
                            let mut acc = b[i];
                            for c in 0..D {
                                acc = q[i][c].mul_add(x[c], acc);
                            }
                            acc
                        });
                    }
                    consume(sample, k * block, out);
                }
            },
        );
    }
}

fn falling(j: usize, k: usize) -> f64 {
    (0..k).map(|i| (j - i) as f64).product()
}

fn poly_mat<const D: usize>(c: &[Mat<D>], s: f64, deriv: usize) -> Mat<D> {
    let mut out = matrix::zero::<D>();
    for (j, cj) in c.iter().enumerate().skip(deriv) {
        let f = falling(j, deriv) * s.powi((j - deriv) as i32);
        out = matrix::add_scaled(&out, f, cj);
    }
    out
}

/// A stored vector of D finite numbers within ±[`MAX_COORDINATE`]; `what` names it in errors.
pub(crate) fn spec_vector<const D: usize>(v: &[f64], what: &str) -> Result<Point<D>, DataError> {
    if v.len() != D || !v.iter().all(|x| x.abs() <= MAX_COORDINATE) {
        return Err(DataError::new(
            what,
            DataRule::Vector {
                expected: D,
                got: v.to_vec(),
            },
        ));
    }
    Ok(std::array::from_fn(|i| v[i]))
}

/// A stored D × D matrix of such numbers, row by row.
pub(crate) fn spec_matrix<const D: usize>(m: &[Vec<f64>], what: &str) -> Result<Mat<D>, DataError> {
    if m.len() != D {
        return Err(DataError::new(what, DataRule::Rows { expected: D, got: m.len() }));
    }
    let rows = m.iter().map(|r| spec_vector::<D>(r, what)).collect::<Result<Vec<_>, _>>()?;
    Ok(std::array::from_fn(|i| rows[i]))
}

/// The minimiser over [0, 1] of a convex function from its slope: an end where the
/// slope says so, else bisection on the sign of the slope to the last bit.
pub fn convex_argmin(slope: impl Fn(f64) -> f64) -> f64 {
    if slope(0.0) >= 0.0 {
        return 0.0;
    }
    if slope(1.0) <= 0.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if slope(m) < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

fn poly_vec<const D: usize>(c: &[Point<D>], s: f64, deriv: usize) -> Point<D> {
    let mut out = [0.0; D];
    for (j, cj) in c.iter().enumerate().skip(deriv) {
        let f = falling(j, deriv) * s.powi((j - deriv) as i32);
        for i in 0..D {
            out[i] += f * cj[i];
        }
    }
    out
}

/// A map applied to a formation, as a group path in s (for CSV, pictures and tracking).
pub struct AffineFormation<'a, const D: usize> {
    /// The map.
    pub map: &'a AffineMap<D>,
    /// The formation X.
    pub start: &'a [Point<D>],
}

impl<const D: usize> crate::path::GroupPath<D> for AffineFormation<'_, D> {
    fn agent_count(&self) -> usize {
        self.start.len()
    }

    fn position(&self, agent: usize, s: f64) -> Point<D> {
        let (q, b) = self.map.at(s);
        let x = matrix::apply(&q, &self.start[agent]);
        std::array::from_fn(|i| x[i] + b[i])
    }

    fn velocity(&self, agent: usize, s: f64) -> Point<D> {
        let j = self.map.jet(s);
        let x = matrix::apply(&j.q[1], &self.start[agent]);
        std::array::from_fn(|i| x[i] + j.b[1][i])
    }

    fn acceleration(&self, agent: usize, s: f64) -> Point<D> {
        let j = self.map.jet(s);
        let x = matrix::apply(&j.q[2], &self.start[agent]);
        std::array::from_fn(|i| x[i] + j.b[2][i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polar3() -> AffineMap<3> {
        AffineMap::Polar(PolarMap::new(
            [1.0, -2.0, 0.5],
            [3.0, 1.0, -1.0],
            matrix::skew3([0.4, -1.1, 0.7]),
            [[0.3, 0.1, -0.2], [0.1, -0.5, 0.05], [-0.2, 0.05, 0.2]],
        ))
    }

    #[test]
    fn jet_matches_finite_differences() {
        let quad = AffineMap::Polynomial(PolynomialMap {
            q: vec![matrix::identity(), [[0.5, -0.2], [0.1, 0.3]], [[0.2, 0.2], [0.2, 0.2]]],
            b: vec![[0.0, 0.0], [10.0, -20.0], [-1.0, -1.0]],
        });
        for s in [0.0, 0.3, 0.77, 1.0] {
            check_jet(&polar3(), s);
            check_jet(&quad, s);
        }
    }

    fn check_jet<const D: usize>(m: &AffineMap<D>, s: f64) {
        let h = 1e-5;
        let (a, b) = (m.jet(s - h), m.jet(s + h));
        let j = m.jet(s);
        for i in 0..D {
            for k in 0..D {
                let d1 = (b.q[0][i][k] - a.q[0][i][k]) / (2.0 * h);
                let d2 = (b.q[1][i][k] - a.q[1][i][k]) / (2.0 * h);
                assert!((d1 - j.q[1][i][k]).abs() < 1e-8, "dQ/ds at {s}");
                assert!((d2 - j.q[2][i][k]).abs() < 1e-7, "d²Q/ds² at {s}");
            }
            let d1 = (b.b[0][i] - a.b[0][i]) / (2.0 * h);
            assert!((d1 - j.b[1][i]).abs() < 1e-7, "db/ds at {s}");
        }
        let (q, bb) = m.at(s);
        assert_eq!((q, bb), (j.q[0], j.b[0]), "at and jet agree");
    }

    #[test]
    fn streamed_positions_equal_the_full_evaluation() {
        let m = polar3();
        let start: Vec<Point<3>> = (0..1000).map(|k| [k as f64, (k * k % 17) as f64, -(k as f64) * 0.5]).collect();
        let s_values = [0.0, 0.25, 0.9, 1.0];
        let seen = std::sync::Mutex::new(vec![vec![[f64::NAN; 3]; start.len()]; s_values.len()]);
        m.stream_positions(&s_values, &start, 64, |sample, first, block| {
            let mut seen = seen.lock().expect("not poisoned");
            seen[sample][first..first + block.len()].copy_from_slice(block);
        });
        let seen = seen.into_inner().expect("not poisoned");
        let mut full = vec![[0.0; 3]; start.len()];
        for (k, &s) in s_values.iter().enumerate() {
            m.positions_into(s, &start, &mut full);
            assert_eq!(seen[k], full, "sample {k} streamed as evaluated");
        }
    }

    #[test]
    fn polar_determinant_is_exponential_and_bounds_hold() {
        let m = polar3();
        let AffineMap::Polar(p) = &m else { unreachable!("polar") };
        let trace: f64 = (0..3).map(|i| p.log_stretch[i][i]).sum();
        let bounds = m.q_bounds();
        for k in 0..=20 {
            let s = k as f64 / 20.0;
            let j = m.jet(s);
            assert!((matrix::det(&j.q[0]) - (s * trace).exp()).abs() < 1e-12, "det Q(s) = exp(s tr L)");
            for (d, (q, bound)) in j.q.iter().zip(bounds).enumerate() {
                assert!(matrix::spectral_norm(q) <= bound, "bound on the {d}th derivative");
            }
        }
        let (q0, b0) = m.at(0.0);
        assert!(
            q0.iter()
                .flatten()
                .zip(matrix::identity::<3>().iter().flatten())
                .all(|(a, b)| (a - b).abs() < 1e-15),
            "Q(0) = I"
        );
        assert!(b0.iter().all(|x| x.abs() < 1e-15), "b(0) = 0");
        let spec = m.spec();
        assert_eq!(
            AffineMap::<3>::from_spec(&spec).expect("round trip").spec(),
            spec,
            "stored form round-trips"
        );
    }
}
