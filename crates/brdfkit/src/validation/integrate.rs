//! Adaptive Simpson quadrature, in one dimension and nested in two.

/// ∫_a^b f with adaptive Simpson's rule to absolute tolerance `eps`, at most `depth` halvings.
pub fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64, depth: u32) -> f64 {
    let fa = f(a);
    let fb = f(b);
    let m = 0.5 * (a + b);
    let fm = f(m);
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    recurse(f, a, b, fa, fm, fb, whole, eps, depth)
}

#[allow(clippy::too_many_arguments)]
fn recurse(f: &dyn Fn(f64) -> f64, a: f64, b: f64, fa: f64, fm: f64, fb: f64, whole: f64, eps: f64, depth: u32) -> f64 {
    let m = 0.5 * (a + b);
    let lm = 0.5 * (a + m);
    let rm = 0.5 * (m + b);
    let flm = f(lm);
    let frm = f(rm);
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let delta = left + right - whole;
    if depth == 0 || delta.abs() <= 15.0 * eps {
        return left + right + delta / 15.0;
    }
    recurse(f, a, m, fa, flm, fm, left, 0.5 * eps, depth - 1)
        + recurse(f, m, b, fm, frm, fb, right, 0.5 * eps, depth - 1)
}

/// ∫∫ f(x, y) over [x0, x1] x [y0, y1], as nested adaptive Simpson integrals, after splitting the
/// rectangle into `pre` x `pre` sub-rectangles so that features narrower than the rectangle are
/// seen by the first samples.
#[allow(clippy::too_many_arguments)]
pub fn adaptive_simpson_2d(
    f: &dyn Fn(f64, f64) -> f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    eps: f64,
    depth: u32,
    pre: usize,
) -> f64 {
    let pre = pre.max(1);
    let (dx, dy) = ((x1 - x0) / pre as f64, (y1 - y0) / pre as f64);
    let cell_eps = eps / (pre * pre) as f64;
    let mut sum = 0.0;
    for i in 0..pre {
        let (a, b) = (x0 + i as f64 * dx, x0 + (i + 1) as f64 * dx);
        let inner_eps = cell_eps / (b - a).max(1e-300);
        for j in 0..pre {
            let (c, d) = (y0 + j as f64 * dy, y0 + (j + 1) as f64 * dy);
            let outer = |x: f64| adaptive_simpson(&|y: f64| f(x, y), c, d, inner_eps, depth);
            sum += adaptive_simpson(&outer, a, b, cell_eps, depth);
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_known_functions() {
        let v = adaptive_simpson(&|x: f64| x.sin(), 0.0, std::f64::consts::PI, 1e-12, 30);
        assert!((v - 2.0).abs() < 1e-10);
        let v = adaptive_simpson_2d(&|x, y| (-(x * x + y * y) * 400.0).exp(), -1.0, 1.0, -1.0, 1.0, 1e-10, 20, 4);
        assert!((v - std::f64::consts::PI / 400.0).abs() < 1e-8, "{v}");
    }
}
