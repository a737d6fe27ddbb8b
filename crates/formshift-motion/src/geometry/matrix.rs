//! Small dense matrices in D dimensions (D = 2 or 3): the few operations the
//! continuum planner needs, with nalgebra for the decompositions.

use super::Point;
use nalgebra::DMatrix;

/// A D × D matrix, row-major: `m[row][column]`.
pub type Mat<const D: usize> = [[f64; D]; D];

/// The identity.
pub fn identity<const D: usize>() -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }))
}

/// All entries zero.
pub fn zero<const D: usize>() -> Mat<D> {
    [[0.0; D]; D]
}

/// The all-ones matrix J (the text's quadratic family uses the same coefficient in every entry).
pub fn ones<const D: usize>() -> Mat<D> {
    [[1.0; D]; D]
}

/// a · b.
pub fn mul<const D: usize>(a: &Mat<D>, b: &Mat<D>) -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..D).map(|k| a[i][k] * b[k][j]).sum()))
}

/// m · v.
pub fn apply<const D: usize>(m: &Mat<D>, v: &Point<D>) -> Point<D> {
    std::array::from_fn(|i| (0..D).map(|k| m[i][k] * v[k]).sum())
}

/// a + f · b.
pub fn add_scaled<const D: usize>(a: &Mat<D>, f: f64, b: &Mat<D>) -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + f * b[i][j]))
}

/// f · a.
pub fn scaled<const D: usize>(f: f64, a: &Mat<D>) -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| f * a[i][j]))
}

/// Transpose.
pub fn transpose<const D: usize>(a: &Mat<D>) -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// Frobenius norm (an upper bound on the spectral norm).
pub fn frobenius<const D: usize>(a: &Mat<D>) -> f64 {
    a.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
}

/// Determinant (closed form for D ≤ 3).
pub fn det<const D: usize>(a: &Mat<D>) -> f64 {
    match D {
        1 => a[0][0],
        2 => a[0][0] * a[1][1] - a[0][1] * a[1][0],
        3 => {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        }
        _ => to_na(a).determinant(),
    }
}

/// Singular values, largest first.
pub fn singular_values<const D: usize>(a: &Mat<D>) -> [f64; D] {
    if D == 2 {
        let f = a.iter().flatten().map(|x| x * x).sum::<f64>();
        let d = det(a).abs();
        let root = ((f - 2.0 * d) * (f + 2.0 * d)).max(0.0).sqrt();
        let big = 0.5 * (f + root);
        let small = if big > 0.0 { d * d / big } else { 0.0 };
        return std::array::from_fn(|i| if i == 0 { big.sqrt() } else { small.sqrt() });
    }
    if D == 3 {
        // Static 3 × 3: no heap allocation in the hot certificate loops.
        let sv = nalgebra::Matrix3::from_fn(|i, j| a[i][j]).singular_values();
        let mut v: [f64; D] = std::array::from_fn(|i| sv[i]);
        v.sort_by(|x, y| y.total_cmp(x));
        return v;
    }
    let sv = to_na(a).singular_values();
    let mut v: [f64; D] = std::array::from_fn(|i| sv[i]);
    v.sort_by(|x, y| y.total_cmp(x));
    v
}

/// Smallest singular value.
pub fn sigma_min<const D: usize>(a: &Mat<D>) -> f64 {
    singular_values(a)[D - 1]
}

/// Spectral norm (largest singular value).
pub fn spectral_norm<const D: usize>(a: &Mat<D>) -> f64 {
    singular_values(a)[0]
}

/// Eigen-decomposition of a symmetric matrix: (eigenvalues, eigenvectors as columns).
pub fn symmetric_eigen<const D: usize>(a: &Mat<D>) -> ([f64; D], Mat<D>) {
    let e = to_na(a).symmetric_eigen();
    let values = std::array::from_fn(|i| e.eigenvalues[i]);
    let vectors = std::array::from_fn(|i| std::array::from_fn(|j| e.eigenvectors[(i, j)]));
    (values, vectors)
}

/// Polar decomposition `a = R S` with R a rotation and S symmetric positive
/// definite, returned as (R, log S). Requires det a > 0: for det a < 0 the
/// orthogonal factor is a reflection, which no rotation can be.
pub fn polar_log<const D: usize>(a: &Mat<D>) -> Option<(Mat<D>, Mat<D>)> {
    if !(det(a) > 0.0) {
        return None;
    }
    let svd = to_na(a).svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let r = &u * &vt;
    if !(r.determinant() > 0.0) {
        return None;
    }
    let v = vt.transpose();
    let mut log_s = DMatrix::zeros(D, D);
    for k in 0..D {
        let s = svd.singular_values[k];
        if !(s > 0.0) {
            return None;
        }
        let col = v.column(k);
        log_s += s.ln() * col * col.transpose();
    }
    // Symmetrise against rounding.
    let log_s = 0.5 * (&log_s + log_s.transpose());
    Some((from_na(&r), from_na(&log_s)))
}

/// The skew generator Ω of a rotation R = exp(Ω) with angle in [0, π]: in 2-D
/// Ω = θ [[0, −1], [1, 0]]; in 3-D Ω = `[ω]×` with ω = θ · axis.
pub fn rotation_generator<const D: usize>(r: &Mat<D>) -> Mat<D> {
    match D {
        2 => {
            let theta = r[1][0].atan2(r[0][0]);
            let mut g = zero::<D>();
            g[0][1] = -theta;
            g[1][0] = theta;
            g
        }
        3 => {
            let m = nalgebra::Matrix3::from_fn(|i, j| r[i][j]);
            let rot = nalgebra::Rotation3::from_matrix(&m);
            let w = rot.scaled_axis();
            skew3([w[0], w[1], w[2]])
        }
        _ => zero(),
    }
}

/// The matrix `[w]×` (so that `[w]× v = w × v`), as a D = 3 matrix.
pub fn skew3<const D: usize>(w: [f64; 3]) -> Mat<D> {
    let mut g = zero::<D>();
    if D == 3 {
        g[0][1] = -w[2];
        g[0][2] = w[1];
        g[1][0] = w[2];
        g[1][2] = -w[0];
        g[2][0] = -w[1];
        g[2][1] = w[0];
    }
    g
}

/// exp(Ω) of a skew generator (Rodrigues in 3-D, a rotation by θ in 2-D).
pub fn rotation_exp<const D: usize>(g: &Mat<D>) -> Mat<D> {
    match D {
        2 => {
            let (s, c) = g[1][0].sin_cos();
            let mut r = identity::<D>();
            r[0][0] = c;
            r[0][1] = -s;
            r[1][0] = s;
            r[1][1] = c;
            r
        }
        3 => {
            let w = [g[2][1], g[0][2], g[1][0]];
            let theta = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            // R = I + a Ω + b Ω², a = sin θ / θ, b = (1 − cos θ) / θ² (series near 0).
            let (a, b) = if theta < 1e-4 {
                let t2 = theta * theta;
                (1.0 - t2 / 6.0, 0.5 - t2 / 24.0)
            } else {
                (theta.sin() / theta, (1.0 - theta.cos()) / (theta * theta))
            };
            let g2 = mul(g, g);
            let mut r = identity::<D>();
            for i in 0..D {
                for j in 0..D {
                    r[i][j] += a * g[i][j] + b * g2[i][j];
                }
            }
            r
        }
        _ => identity(),
    }
}

/// The adjugate (transpose of the cofactor matrix): adj(A) A = det(A) I.
pub fn adjugate<const D: usize>(a: &Mat<D>) -> Mat<D> {
    match D {
        2 => {
            let mut m = zero::<D>();
            m[0][0] = a[1][1];
            m[0][1] = -a[0][1];
            m[1][0] = -a[1][0];
            m[1][1] = a[0][0];
            m
        }
        3 => std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                // Cofactor of (j, i).
                let rows: Vec<usize> = (0..3).filter(|&r| r != j).collect();
                let cols: Vec<usize> = (0..3).filter(|&c| c != i).collect();
                let minor = a[rows[0]][cols[0]] * a[rows[1]][cols[1]] - a[rows[0]][cols[1]] * a[rows[1]][cols[0]];
                if (i + j) % 2 == 0 {
                    minor
                } else {
                    -minor
                }
            })
        }),
        _ => zero(),
    }
}

fn to_na<const D: usize>(a: &Mat<D>) -> DMatrix<f64> {
    DMatrix::from_fn(D, D, |i, j| a[i][j])
}

fn from_na<const D: usize>(m: &DMatrix<f64>) -> Mat<D> {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close<const D: usize>(a: &Mat<D>, b: &Mat<D>, tol: f64) -> bool {
        a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn polar_reassembles_and_rejects_mirrors() {
        let a: Mat<3> = [[2.0, 0.3, -0.1], [0.1, 0.5, 0.2], [-0.4, 0.2, 1.5]];
        let (r, log_s) = polar_log(&a).expect("det > 0");
        let (values, vectors) = symmetric_eigen(&log_s);
        let s: Mat<3> =
            std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| vectors[i][k] * values[k].exp() * vectors[j][k]).sum()));
        assert!(close(&mul(&r, &s), &a, 1e-12), "R S = A");
        assert!((det(&r) - 1.0).abs() < 1e-12, "R is a rotation");
        assert!(close(&rotation_exp(&rotation_generator(&r)), &r, 1e-12), "exp(log R) = R");
        let mirror: Mat<2> = [[-1.0, 0.0], [0.0, 1.0]];
        assert!(polar_log(&mirror).is_none(), "a reflection has no rotation factor");
    }

    #[test]
    fn sigma_min_is_not_the_smallest_eigenvalue() {
        // The design notes' example: eigenvalues 1 and 1, σ_min ≈ 0.1.
        let shear: Mat<2> = [[1.0, 10.0], [0.0, 1.0]];
        let s = sigma_min(&shear);
        assert!((s - singular_values(&shear)[1]).abs() < 1e-14, "closed form agrees with the SVD");
        assert!((s - 0.09901951359278483).abs() < 1e-14, "σ_min = {s}");
    }

    #[test]
    fn adjugate_inverts() {
        let a: Mat<3> = [[2.0, 0.3, -0.1], [0.1, 0.5, 0.2], [-0.4, 0.2, 1.5]];
        assert!(
            close(&mul(&adjugate(&a), &a), &scaled(det(&a), &identity()), 1e-14),
            "adj(A) A = det A I"
        );
        let b: Mat<2> = [[2.0, 0.3], [-0.4, 1.5]];
        assert!(close(&mul(&adjugate(&b), &b), &scaled(det(&b), &identity()), 1e-14), "2-D too");
    }
}
