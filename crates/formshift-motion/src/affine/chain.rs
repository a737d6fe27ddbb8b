//! A chain of boxes: the continuum method among obstacles (Sec. IV.E of the text).
//!
//! The group's bounding box moves through a list of poses. Between two poses its
//! centre, its orientation (one rotation generator per leg) and the logarithms of
//! its stretches along its own axes are interpolated, never the matrix entries
//! (entrywise, R(0) → R(π) passes through Q = 0 and collapses the group). Each leg
//! runs on the quintic smoothstep, so the group rests at every pose with zero
//! velocity and acceleration, and the chain is C² in s:
//!
//! Q(s) = R(s) diag(e^{l(s)}) Vᵀ,  b(s) = c(s) − Q(s) c₀,
//!
//! with V the reference box's axes and c₀ its centre. det Q = e^{Σ l} > 0 at every
//! s, and σ_min(Q) = e^{min l} exactly; both are extreme at the poses.

use super::Jet;
use crate::data::{DataError, DataRule};
use crate::geometry::matrix::{self, Mat};
use crate::path::{Point, MAX_COORDINATE};
use serde::{Deserialize, Serialize};

/// Most poses a chain may have (plan files are checked against it).
pub const MAX_BOX_KNOTS: usize = 10_000;

/// max |h'|, |h''|, |h'''| of the quintic smoothstep h(u) = 6u⁵ − 15u⁴ + 10u³ on [0, 1].
const STEP_BOUNDS: [f64; 3] = [1.875, 5.773_502_691_896_258, 60.0];

/// The quintic smoothstep and its first two derivatives.
pub fn smoothstep(u: f64) -> [f64; 3] {
    let u = u.clamp(0.0, 1.0);
    let w = u * (1.0 - u);
    [u * u * u * (10.0 + u * (6.0 * u - 15.0)), 30.0 * w * w, 60.0 * w * (1.0 - 2.0 * u)]
}

/// The u ∈ [0, 1] with smoothstep(u) = h (h is increasing): by bisection.
pub fn smoothstep_inverse(h: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    if h <= 0.0 {
        return 0.0;
    }
    if h >= 1.0 {
        return 1.0;
    }
    for _ in 0..64 {
        let m = 0.5 * (lo + hi);
        if smoothstep(m)[0] < h {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// One pose of the group's box.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxKnot<const D: usize> {
    /// The group parameter s at which the box is here.
    pub s: f64,
    /// The box's centre.
    pub center: Point<D>,
    /// The turn from the previous pose, a skew generator Ω (R_k = R_{k−1} exp Ω; zero
    /// at the first pose). In 2-D Ω = θ [[0, −1], [1, 0]], so turns beyond π are kept.
    pub turn: Mat<D>,
    /// log of the box's stretch along each of its own axes, relative to the reference box.
    pub log_scale: [f64; D],
}

/// The box's pose at one s: where agents X go is `rotation · diag(e^log_scale) ·
/// Vᵀ (X − c₀) + center`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxPose<const D: usize> {
    /// The box's centre.
    pub center: Point<D>,
    /// The box's axes in the world, as columns.
    pub rotation: Mat<D>,
    /// log of the stretch along each axis.
    pub log_scale: [f64; D],
}

/// The map of a chain of box poses; see the module notes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxChain<const D: usize> {
    reference: Point<D>,
    axes: Mat<D>,
    knots: Vec<BoxKnot<D>>,
    rotations: Vec<Mat<D>>,
}

/// The stored form of one pose.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxKnotSpec {
    /// s.
    pub s: f64,
    /// The centre.
    pub center: Vec<f64>,
    /// The turn from the previous pose (skew).
    pub turn: Vec<Vec<f64>>,
    /// log-stretches along the box's axes.
    pub log_scale: Vec<f64>,
}

/// A chain of `got` poses: 2 to [`MAX_BOX_KNOTS`] are allowed.
fn knot_count(got: usize) -> DataError {
    DataError::new(
        "knots",
        DataRule::Count {
            min: 2,
            max: MAX_BOX_KNOTS,
            got,
        },
    )
}

impl<const D: usize> BoxChain<D> {
    /// A chain from the reference box's centre c₀ and axes V (orthonormal columns,
    /// det +1) and its poses. The first pose must be the reference box itself (s = 0,
    /// centre c₀, no turn, no stretch), so every agent starts where it is; the last
    /// has s = 1, and s increases strictly.
    pub fn new(reference: Point<D>, axes: Mat<D>, knots: Vec<BoxKnot<D>>) -> Result<Self, DataError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.abs() <= MAX_COORDINATE);
        if !finite(&reference) {
            return Err(DataError::new("reference", DataRule::NotFinite));
        }
        let vtv = matrix::mul(&matrix::transpose(&axes), &axes);
        let orthonormal = (0..D).all(|i| (0..D).all(|j| (vtv[i][j] - if i == j { 1.0 } else { 0.0 }).abs() <= 1e-12));
        if !orthonormal || !(matrix::det(&axes) > 0.0) {
            return Err(DataError::new("axes", DataRule::NotRotation));
        }
        if knots.len() < 2 || knots.len() > MAX_BOX_KNOTS {
            return Err(knot_count(knots.len()));
        }
        for (k, knot) in knots.iter().enumerate() {
            let what = |field: &str| format!("knots[{k}].{field}");
            if !finite(&knot.center) {
                return Err(DataError::new(what("center"), DataRule::NotFinite));
            }
            if let Some(l) = knot.log_scale.iter().find(|l| !(l.abs() <= super::MAX_LOG_STRETCH)) {
                return Err(DataError::new(
                    what("log_scale"),
                    DataRule::StretchTooLarge {
                        size: l.abs(),
                        max: super::MAX_LOG_STRETCH,
                    },
                ));
            }
            let g = &knot.turn;
            if !g.iter().flatten().all(|x| x.is_finite())
                || (0..D).any(|i| (0..D).any(|j| (g[i][j] + g[j][i]).abs() > 1e-12 * (1.0 + g[i][j].abs())))
            {
                return Err(DataError::new(what("turn"), DataRule::NotSkew));
            }
            if matrix::frobenius(g) / std::f64::consts::SQRT_2 > super::MAX_ROTATION {
                return Err(DataError::new(what("turn"), DataRule::TurnTooLarge { max: super::MAX_ROTATION }));
            }
            if k == 0 {
                let at_rest = knot.s == 0.0 && knot.center == reference && knot.turn == matrix::zero() && knot.log_scale == [0.0; D];
                if !at_rest {
                    return Err(DataError::new("knots[0]", DataRule::NotReference));
                }
            } else if !(knot.s > knots[k - 1].s) {
                return Err(DataError::new(
                    what("s"),
                    DataRule::NotIncreasing {
                        value: knot.s,
                        previous: knots[k - 1].s,
                    },
                ));
            }
        }
        let last = knots.len() - 1;
        if knots[last].s != 1.0 {
            return Err(DataError::new(format!("knots[{last}].s"), DataRule::NotOne { got: knots[last].s }));
        }
        let mut rotations = Vec::with_capacity(knots.len());
        rotations.push(axes);
        for knot in &knots[1..] {
            let previous = rotations[rotations.len() - 1];
            rotations.push(matrix::mul(&previous, &matrix::rotation_exp(&knot.turn)));
        }
        Ok(BoxChain {
            reference,
            axes,
            knots,
            rotations,
        })
    }

    /// c₀, the reference box's centre.
    pub fn reference(&self) -> &Point<D> {
        &self.reference
    }

    /// V, the reference box's axes as columns.
    pub fn axes(&self) -> &Mat<D> {
        &self.axes
    }

    /// The poses.
    pub fn knots(&self) -> &[BoxKnot<D>] {
        &self.knots
    }

    /// The box's pose at pose k.
    pub fn knot_pose(&self, k: usize) -> BoxPose<D> {
        BoxPose {
            center: self.knots[k].center,
            rotation: self.rotations[k],
            log_scale: self.knots[k].log_scale,
        }
    }

    /// The leg holding s and the fraction u along it.
    fn leg(&self, s: f64) -> (usize, f64) {
        let s = s.clamp(0.0, 1.0);
        let k = self.knots.partition_point(|k| k.s <= s).clamp(1, self.knots.len() - 1) - 1;
        let (a, b) = (self.knots[k].s, self.knots[k + 1].s);
        (k, ((s - a) / (b - a)).clamp(0.0, 1.0))
    }

    /// The box's pose on leg k at the fraction h ∈ [0, 1] of the way (in the pose's
    /// interpolation, not in s).
    pub fn leg_pose(&self, k: usize, h: f64) -> BoxPose<D> {
        let (a, b) = (&self.knots[k], &self.knots[k + 1]);
        BoxPose {
            center: std::array::from_fn(|i| a.center[i] + h * (b.center[i] - a.center[i])),
            rotation: matrix::mul(&self.rotations[k], &matrix::rotation_exp(&matrix::scaled(h, &b.turn))),
            log_scale: std::array::from_fn(|i| a.log_scale[i] + h * (b.log_scale[i] - a.log_scale[i])),
        }
    }

    /// The box's pose at s.
    pub fn pose(&self, s: f64) -> BoxPose<D> {
        let (k, u) = self.leg(s);
        self.leg_pose(k, smoothstep(u)[0])
    }

    /// M = R diag(e^l) (the map before Vᵀ).
    fn stretched(rotation: &Mat<D>, log_scale: &[f64; D]) -> Mat<D> {
        std::array::from_fn(|i| std::array::from_fn(|j| rotation[i][j] * log_scale[j].exp()))
    }

    /// M Vᵀ.
    fn with_axes(&self, m: &Mat<D>) -> Mat<D> {
        matrix::mul(m, &matrix::transpose(&self.axes))
    }

    /// Q(s), b(s).
    pub(super) fn at(&self, s: f64) -> (Mat<D>, Point<D>) {
        if s <= 0.0 {
            // The reference pose is the identity exactly (V Vᵀ rounds).
            return (matrix::identity(), [0.0; D]);
        }
        let pose = self.pose(s);
        let q = self.with_axes(&Self::stretched(&pose.rotation, &pose.log_scale));
        let qc = matrix::apply(&q, &self.reference);
        (q, std::array::from_fn(|i| pose.center[i] - qc[i]))
    }

    /// Q, b and their first two s-derivatives.
    pub(super) fn jet(&self, s: f64) -> Jet<D> {
        let (k, u) = self.leg(s);
        let [h, h1, h2] = smoothstep(u);
        let (a, b) = (&self.knots[k], &self.knots[k + 1]);
        let span = b.s - a.s;
        let (g1, g2) = (h1 / span, h2 / (span * span));
        let pose = self.leg_pose(k, h);
        let omega = &b.turn;
        let dl: [f64; D] = std::array::from_fn(|i| b.log_scale[i] - a.log_scale[i]);
        let dc: Point<D> = std::array::from_fn(|i| b.center[i] - a.center[i]);
        let scale_cols =
            |m: &Mat<D>, f: &dyn Fn(usize) -> f64| -> Mat<D> { std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] * f(j))) };
        // M = R E; M_h = R (Ω E + E L); M_hh = R (Ω² E + 2 Ω E L + E L²), E and L diagonal.
        let e = |j: usize| pose.log_scale[j].exp();
        let oe = scale_cols(omega, &e);
        let o2e = matrix::mul(omega, &oe);
        let ident = matrix::identity::<D>();
        let el = scale_cols(&ident, &|j| e(j) * dl[j]);
        let el2 = scale_cols(&ident, &|j| e(j) * dl[j] * dl[j]);
        let m0 = Self::stretched(&pose.rotation, &pose.log_scale);
        let m1 = matrix::mul(&pose.rotation, &matrix::add_scaled(&oe, 1.0, &el));
        let inner2 = matrix::add_scaled(&matrix::add_scaled(&o2e, 2.0, &scale_cols(omega, &|j| e(j) * dl[j])), 1.0, &el2);
        let m2 = matrix::mul(&pose.rotation, &inner2);
        let q0 = if s <= 0.0 { matrix::identity() } else { self.with_axes(&m0) };
        let q1 = self.with_axes(&matrix::scaled(g1, &m1));
        let q2 = self.with_axes(&matrix::add_scaled(&matrix::scaled(g1 * g1, &m2), g2, &m1));
        let c = &self.reference;
        let (qc0, qc1, qc2) = (matrix::apply(&q0, c), matrix::apply(&q1, c), matrix::apply(&q2, c));
        let b0 = if s <= 0.0 {
            [0.0; D]
        } else {
            std::array::from_fn(|i| pose.center[i] - qc0[i])
        };
        Jet {
            q: [q0, q1, q2],
            b: [
                b0,
                std::array::from_fn(|i| g1 * dc[i] - qc1[i]),
                std::array::from_fn(|i| g2 * dc[i] - qc2[i]),
            ],
        }
    }

    /// Per leg: (e_max, ρ, span): ‖d^k M/dh^k‖ ≤ e_max ρ^k.
    fn leg_rates(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        self.knots.windows(2).map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let e_max = (0..D)
                .map(|i| a.log_scale[i].max(b.log_scale[i]))
                .fold(f64::NEG_INFINITY, f64::max)
                .exp();
            let turn = matrix::frobenius(&b.turn) / std::f64::consts::SQRT_2;
            let dl = (0..D).map(|i| (b.log_scale[i] - a.log_scale[i]).abs()).fold(0.0, f64::max);
            let dc = crate::geometry::norm(&std::array::from_fn::<f64, D, _>(|i| b.center[i] - a.center[i]));
            (e_max, turn + dl, b.s - a.s, dc)
        })
    }

    /// Bounds on ‖d^k M/ds^k‖ of one leg, k = 0..=3 (Faà di Bruno with h's bounds).
    fn leg_q_bounds(e_max: f64, rho: f64, span: f64) -> [f64; 4] {
        let [h1, h2, h3] = STEP_BOUNDS;
        [
            e_max,
            e_max * rho * h1 / span,
            e_max * (rho * rho * h1 * h1 + rho * h2) / (span * span),
            e_max * (rho.powi(3) * h1.powi(3) + 3.0 * rho * rho * h1 * h2 + rho * h3) / span.powi(3),
        ]
    }

    /// Upper bounds over s ∈ [0, 1] on ‖d^k Q/ds^k‖₂, k = 0..=3.
    pub(super) fn q_bounds(&self) -> [f64; 4] {
        let mut out = [0.0f64; 4];
        for (e_max, rho, span, _) in self.leg_rates() {
            let b = Self::leg_q_bounds(e_max, rho, span);
            for k in 0..4 {
                out[k] = out[k].max(b[k]);
            }
        }
        out.map(|x| x * (1.0 + 1e-12))
    }

    /// Upper bounds over s ∈ [0, 1] on |d^k b/ds^k|, k = 0..=3.
    pub(super) fn b_bounds(&self) -> [f64; 4] {
        let c0 = crate::geometry::norm(&self.reference);
        let [h1, h2, h3] = STEP_BOUNDS;
        let mut out = [0.0f64; 4];
        out[0] = self.knots.iter().map(|k| crate::geometry::norm(&k.center)).fold(0.0, f64::max);
        let mut q0 = 0.0f64;
        for (e_max, rho, span, dc) in self.leg_rates() {
            let q = Self::leg_q_bounds(e_max, rho, span);
            q0 = q0.max(q[0]);
            let c = [0.0, dc * h1 / span, dc * h2 / (span * span), dc * h3 / span.powi(3)];
            for k in 1..4 {
                out[k] = out[k].max(c[k] + q[k] * c0);
            }
        }
        out[0] += q0 * c0;
        out.map(|x| x * (1.0 + 1e-12))
    }

    /// min over s of det Q(s) = e^{Σ l}, exact (Σ l is affine along each leg), and where.
    pub fn det_min(&self) -> (f64, f64) {
        self.extreme_at_knots(|l| l.iter().sum::<f64>().exp())
    }

    /// min over s of σ_min(Q(s)) = e^{min l}, exact (min l is concave along each leg,
    /// so least at a pose), and where.
    pub fn sigma_min(&self) -> (f64, f64) {
        self.extreme_at_knots(|l| l.iter().copied().fold(f64::INFINITY, f64::min).exp())
    }

    fn extreme_at_knots(&self, f: impl Fn(&[f64; D]) -> f64) -> (f64, f64) {
        self.knots
            .iter()
            .map(|k| (f(&k.log_scale), k.s))
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// min over s of |Q(s) d| and where: on each leg |Q d|² = Σ_m a_m e^{2 l_m(h)},
    /// a_m = (Vᵀ d)_m², is convex in h, minimised by bisection on its slope.
    pub fn min_stretched(&self, d: &Point<D>) -> (f64, f64) {
        let vd: [f64; D] = std::array::from_fn(|m| (0..D).map(|i| self.axes[i][m] * d[i]).sum());
        let a: [f64; D] = vd.map(|x| x * x);
        let mut best = (f64::INFINITY, 0.0);
        for w in self.knots.windows(2) {
            let (l0, l1) = (w[0].log_scale, w[1].log_scale);
            let dl: [f64; D] = std::array::from_fn(|m| l1[m] - l0[m]);
            let g = |h: f64| (0..D).map(|m| a[m] * (2.0 * (l0[m] + h * dl[m])).exp()).sum::<f64>();
            let dg = |h: f64| (0..D).map(|m| 2.0 * dl[m] * a[m] * (2.0 * (l0[m] + h * dl[m])).exp()).sum::<f64>();
            let h = super::convex_argmin(dg);
            let v = g(h).max(0.0).sqrt();
            if v < best.0 {
                best = (v, w[0].s + smoothstep_inverse(h) * (w[1].s - w[0].s));
            }
        }
        best
    }

    /// The stored form's parts.
    pub fn spec_parts(&self) -> (Vec<f64>, Vec<Vec<f64>>, Vec<BoxKnotSpec>) {
        let m = |a: &Mat<D>| a.iter().map(|r| r.to_vec()).collect::<Vec<_>>();
        (
            self.reference.to_vec(),
            m(&self.axes),
            self.knots
                .iter()
                .map(|k| BoxKnotSpec {
                    s: k.s,
                    center: k.center.to_vec(),
                    turn: m(&k.turn),
                    log_scale: k.log_scale.to_vec(),
                })
                .collect(),
        )
    }

    /// From the stored form's parts, checking dimensions and every rule of [`BoxChain::new`].
    pub fn from_spec_parts(reference: &[f64], axes: &[Vec<f64>], knots: &[BoxKnotSpec]) -> Result<Self, DataError> {
        let vector = super::spec_vector::<D>;
        let mat = super::spec_matrix::<D>;
        if knots.len() > MAX_BOX_KNOTS {
            return Err(knot_count(knots.len()));
        }
        let parsed = knots
            .iter()
            .enumerate()
            .map(|(k, spec)| {
                if !spec.s.is_finite() {
                    return Err(DataError::new(format!("knots[{k}].s"), DataRule::NotFinite));
                }
                let log_scale = vector(&spec.log_scale, &format!("knots[{k}].log_scale"))?;
                Ok(BoxKnot {
                    s: spec.s,
                    center: vector(&spec.center, &format!("knots[{k}].center"))?,
                    turn: mat(&spec.turn, &format!("knots[{k}].turn"))?,
                    log_scale,
                })
            })
            .collect::<Result<Vec<_>, DataError>>()?;
        BoxChain::new(vector(reference, "reference")?, mat(axes, "axes")?, parsed)
    }
}

#[cfg(test)]
mod tests {
    use super::super::AffineMap;
    use super::*;

    fn chain2() -> BoxChain<2> {
        let turn = |t: f64| [[0.0, -t], [t, 0.0]];
        let (c, v) = ([1.0, 2.0], matrix::rotation_exp(&turn(0.3)));
        BoxChain::new(
            c,
            v,
            vec![
                BoxKnot {
                    s: 0.0,
                    center: c,
                    turn: matrix::zero(),
                    log_scale: [0.0, 0.0],
                },
                BoxKnot {
                    s: 0.4,
                    center: [6.0, 1.0],
                    turn: turn(2.5),
                    log_scale: [0.5, -0.5],
                },
                BoxKnot {
                    s: 1.0,
                    center: [10.0, -4.0],
                    turn: turn(1.5),
                    log_scale: [0.2, -0.9],
                },
            ],
        )
        .expect("a valid chain")
    }

    fn chain3() -> BoxChain<3> {
        let c = [0.5, -1.0, 2.0];
        BoxChain::new(
            c,
            matrix::rotation_exp(&matrix::skew3([0.1, 0.2, -0.3])),
            vec![
                BoxKnot {
                    s: 0.0,
                    center: c,
                    turn: matrix::zero(),
                    log_scale: [0.0; 3],
                },
                BoxKnot {
                    s: 0.7,
                    center: [3.0, 1.0, 0.0],
                    turn: matrix::skew3([0.4, -1.1, 0.7]),
                    log_scale: [0.3, -0.4, 0.1],
                },
                BoxKnot {
                    s: 1.0,
                    center: [5.0, 2.0, -1.0],
                    turn: matrix::skew3([-0.2, 0.5, 0.1]),
                    log_scale: [0.3, -0.4, 0.1],
                },
            ],
        )
        .expect("a valid chain")
    }

    #[test]
    fn smoothstep_derivatives_and_bounds() {
        let h = 1e-6;
        let mut seen = [0.0f64; 3];
        for k in 0..=1000 {
            let u = k as f64 / 1000.0;
            let [v, d1, d2] = smoothstep(u);
            if (h..=1.0 - h).contains(&u) {
                assert!(
                    ((smoothstep(u + h)[0] - smoothstep(u - h)[0]) / (2.0 * h) - d1).abs() < 1e-6,
                    "h' at {u}"
                );
                assert!(
                    ((smoothstep(u + h)[1] - smoothstep(u - h)[1]) / (2.0 * h) - d2).abs() < 1e-5,
                    "h'' at {u}"
                );
                let d3 = (smoothstep(u + h)[2] - smoothstep(u - h)[2]) / (2.0 * h);
                seen[2] = seen[2].max(d3.abs());
            }
            seen[0] = seen[0].max(d1.abs());
            seen[1] = seen[1].max(d2.abs());
            assert!(
                (smoothstep_inverse(v) - u).abs() < 1e-9 || v == smoothstep(u.max(1e-9))[0],
                "inverse at {u}"
            );
        }
        for k in 0..3 {
            assert!(
                seen[k] <= STEP_BOUNDS[k] && seen[k] > 0.98 * STEP_BOUNDS[k],
                "bound {k}: {} vs {}",
                seen[k],
                STEP_BOUNDS[k]
            );
        }
        assert_eq!(smoothstep(0.0), [0.0, 0.0, 0.0], "at rest at the start");
        assert_eq!(smoothstep(1.0), [1.0, 0.0, 0.0], "at rest at the end");
    }

    fn check_chain<const D: usize>(chain: &BoxChain<D>) {
        let map = AffineMap::Boxes(chain.clone());
        let (q0, b0) = map.at(0.0);
        assert_eq!((q0, b0), (matrix::identity(), [0.0; D]), "Q(0) = I, b(0) = 0");
        let bounds = map.q_bounds();
        let bb = map.b_bounds();
        let hs = 1e-6;
        for k in 0..=200 {
            let s = k as f64 / 200.0;
            let j = map.jet(s);
            for (d, (q, bound)) in j.q.iter().zip(bounds).enumerate() {
                assert!(matrix::spectral_norm(q) <= bound, "‖Q^({d})({s})‖ bound");
            }
            for (d, (b, bound)) in j.b.iter().zip(bb).enumerate() {
                assert!(crate::geometry::norm(b) <= bound, "|b^({d})({s})| bound");
            }
            let det = matrix::det(&j.q[0]);
            assert!(det >= chain.det_min().0 * (1.0 - 1e-12), "det above its minimum at {s}");
            assert!(
                matrix::sigma_min(&j.q[0]) >= chain.sigma_min().0 * (1.0 - 1e-12),
                "σ_min above its minimum at {s}"
            );
            if s > hs && s < 1.0 - hs {
                let (a, b) = (map.jet(s - hs), map.jet(s + hs));
                for i in 0..D {
                    for c in 0..D {
                        let d1 = (b.q[0][i][c] - a.q[0][i][c]) / (2.0 * hs);
                        let d2 = (b.q[1][i][c] - a.q[1][i][c]) / (2.0 * hs);
                        assert!((d1 - j.q[1][i][c]).abs() < 1e-5 * (1.0 + d1.abs()), "dQ/ds at {s}");
                        // Central differences of Q' err by up to h times the bound on the third derivative.
                        assert!(
                            (d2 - j.q[2][i][c]).abs() < 1e-4 * (1.0 + d2.abs()) + hs * bounds[3],
                            "d²Q/ds² at {s}: {d2} vs {}",
                            j.q[2][i][c]
                        );
                    }
                    let d1 = (b.b[0][i] - a.b[0][i]) / (2.0 * hs);
                    let d2 = (b.b[1][i] - a.b[1][i]) / (2.0 * hs);
                    assert!((d1 - j.b[1][i]).abs() < 1e-5 * (1.0 + d1.abs()), "db/ds at {s}");
                    assert!((d2 - j.b[2][i]).abs() < 1e-4 * (1.0 + d2.abs()) + hs * bb[3], "d²b/ds² at {s}");
                }
            }
            if s > 0.0 {
                assert_eq!(map.at(s), (j.q[0], j.b[0]), "at and jet agree at {s}");
            }
        }
        // At the poses the group rests, and the box is where the pose says.
        for (k, knot) in chain.knots().iter().enumerate() {
            let j = map.jet(knot.s);
            assert!(j.q[1].iter().flatten().all(|x| x.abs() < 1e-9), "at rest at pose {k}");
            let c = matrix::apply(&j.q[0], chain.reference());
            assert!(
                (0..D).all(|i| (c[i] + j.b[0][i] - knot.center[i]).abs() < 1e-9),
                "the reference centre goes to pose {k}'s centre"
            );
        }
        let spec = map.spec();
        assert_eq!(
            AffineMap::<D>::from_spec(&spec).expect("round trip"),
            map,
            "stored form round-trips"
        );
    }

    #[test]
    fn chains_are_smooth_bounded_and_round_trip() {
        check_chain(&chain2());
        check_chain(&chain3());
    }

    #[test]
    fn min_stretched_matches_dense_sampling() {
        let chain = chain2();
        let map = AffineMap::Boxes(chain.clone());
        for d in [[1.0, 0.0], [0.0, 1.0], [0.6, -0.8], [3.0, 1.0]] {
            let (v, s) = chain.min_stretched(&d);
            let dense = (0..=20000)
                .map(|k| crate::geometry::norm(&matrix::apply(&map.at(k as f64 / 20000.0).0, &d)))
                .fold(f64::INFINITY, f64::min);
            assert!(v <= dense + 1e-12 && dense - v < 1e-6, "exact {v} against dense {dense}");
            assert!(
                (crate::geometry::norm(&matrix::apply(&map.at(s).0, &d)) - v).abs() < 1e-9,
                "attained at s = {s}"
            );
        }
    }

    #[test]
    fn bad_chains_are_refused() {
        let good = chain2();
        let mut knots = good.knots().to_vec();
        knots[1].s = 0.0;
        assert!(BoxChain::new(*good.reference(), *good.axes(), knots).is_err(), "s must increase");
        let mut knots = good.knots().to_vec();
        knots[0].log_scale = [0.1, 0.0];
        assert!(
            BoxChain::new(*good.reference(), *good.axes(), knots).is_err(),
            "the first pose is the reference"
        );
        let mut knots = good.knots().to_vec();
        knots[2].turn = [[0.0, 1.0], [1.0, 0.0]];
        assert!(BoxChain::new(*good.reference(), *good.axes(), knots).is_err(), "turns are skew");
        let mut knots = good.knots().to_vec();
        knots[2].center = [f64::NAN, 0.0];
        assert!(BoxChain::new(*good.reference(), *good.axes(), knots).is_err(), "finite centres");
        let mirror = [[1.0, 0.0], [0.0, -1.0]];
        assert!(
            BoxChain::new(*good.reference(), mirror, good.knots().to_vec()).is_err(),
            "axes are a rotation"
        );
    }
}
