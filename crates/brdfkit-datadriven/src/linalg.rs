//! Small dense linear algebra on faer matrices: symmetric eigendecompositions, SPD solves.

use faer::{Mat, Side};

/// Eigenvalues (descending) and eigenvectors (as columns, same order) of a symmetric matrix.
pub fn sym_eigen_desc(a: &Mat<f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    if !all_finite(a) {
        return None;
    }
    let evd = a.self_adjoint_eigen(Side::Lower).ok()?;
    let s = evd.S();
    let u = evd.U();
    let vals: Vec<f64> = (0..n).rev().map(|i| s[i]).collect();
    let vecs = Mat::from_fn(n, n, |r, c| u[(r, n - 1 - c)]);
    Some((vals, vecs))
}

/// Solve the symmetric positive definite system `a x = b` (Cholesky); None if `a` is not SPD.
pub fn solve_spd(a: &Mat<f64>, b: &Mat<f64>) -> Option<Mat<f64>> {
    use faer::linalg::solvers::Solve;
    let llt = a.llt(Side::Lower).ok()?;
    let x = llt.solve(b);
    if all_finite(&x) { Some(x) } else { None }
}

/// The lower Cholesky factor of an SPD matrix.
pub fn cholesky_lower(a: &Mat<f64>) -> Option<Mat<f64>> {
    let llt = a.llt(Side::Lower).ok()?;
    Some(llt.L().to_owned())
}

/// Solve `l x = b` for lower-triangular `l`.
pub fn solve_lower(l: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let mut x = b.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l.as_ref(), x.as_mut(), faer::Par::Seq);
    x
}

/// Solve `l^T x = b` for lower-triangular `l`.
pub fn solve_lower_transpose(l: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let mut x = b.clone();
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(l.transpose(), x.as_mut(), faer::Par::Seq);
    x
}

/// `a * b`.
pub fn mul(a: faer::MatRef<'_, f64>, b: faer::MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), b.ncols());
    faer::linalg::matmul::matmul(out.as_mut(), faer::Accum::Replace, a, b, 1.0, faer::Par::Seq);
    out
}

/// A row-major `rows x cols` slice as a faer matrix.
pub fn from_row_major(v: &[f64], rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |r, c| v[r * cols + c])
}

/// Whether every entry is finite.
pub fn all_finite(a: &Mat<f64>) -> bool {
    (0..a.ncols()).all(|c| (0..a.nrows()).all(|r| a[(r, c)].is_finite()))
}
