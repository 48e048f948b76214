//! Bounded root finding: bracketed Brent (inverse quadratic / secant / bisection) with a
//! fixed maximal number of iterations, so that a worst-case calculation time exists.

use crate::Real;

/// Maximal iterations of [`brent`]; bisection alone halves the bracket each step, so 100
/// steps reach the resolution of `f64` on any bracket.
pub(crate) const MAX_ITERATIONS: usize = 100;

/// A root of `f` in `[a, b]` given `fa = f(a)`, `fb = f(b)` of opposite signs (or one zero).
#[inline]
pub(crate) fn brent(
    mut f: impl FnMut(Real) -> Real,
    mut a: Real,
    mut b: Real,
    mut fa: Real,
    mut fb: Real,
) -> Real {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    if fa.abs() < fb.abs() {
        core::mem::swap(&mut a, &mut b);
        core::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITERATIONS {
        if fb == 0.0 {
            return b;
        }
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * Real::EPSILON * b.abs() + 1e-300;
        let m = 0.5 * (c - b);
        if m.abs() <= tol {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_cube_root() {
        let r = brent(|x| x * x * x - 2.0, 0.0, 2.0, -2.0, 6.0);
        assert!((r - 2f64.cbrt()).abs() < 1e-15);
    }

    #[test]
    fn flat_function_terminates() {
        let mut n = 0;
        let r = brent(
            |x| {
                n += 1;
                if x < 0.3 { -1.0 } else { 1.0 }
            },
            0.0,
            1.0,
            -1.0,
            1.0,
        );
        assert!((r - 0.3).abs() < 1e-12);
        assert!(n <= MAX_ITERATIONS);
    }
}
