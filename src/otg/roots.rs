//! Bounded root finding: bracketed Brent (inverse quadratic / secant / bisection) with a
//! fixed maximal number of iterations, so that a worst-case calculation time exists; the real
//! roots of quadratics (closed form) and of cubics on an interval (split at the closed-form
//! critical points into monotone pieces, each solved by bracketed Newton with bisection
//! safeguard and a fixed iteration cap).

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

/// Iteration cap of the safeguarded Newton in [`cubic_roots_in`]; bisection alone shrinks the
/// bracket by 2⁻⁸⁰ in as many steps, and Newton converges in a handful on simple roots.
const POLY_ITERATIONS: usize = 80;

/// The real roots of `a x² + b x + c` (any of the coefficients may be zero), ascending; the
/// count is 0, 1 or 2 (a double root is reported once). Cancellation-free formula.
#[inline]
pub(crate) fn quadratic_roots(a: Real, b: Real, c: Real) -> ([Real; 2], usize) {
    if a == 0.0 {
        if b == 0.0 {
            return ([0.0; 2], 0);
        }
        return ([-c / b, 0.0], 1);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return ([0.0; 2], 0);
    }
    if disc == 0.0 {
        return ([-0.5 * b / a, 0.0], 1);
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    if q == 0.0 {
        // b == 0 and c == 0 with disc > 0 is impossible; b == 0: ±sqrt(-c/a).
        return ([0.0; 2], 0);
    }
    let (x1, x2) = (q / a, c / q);
    if x1 < x2 {
        ([x1, x2], 2)
    } else {
        ([x2, x1], 2)
    }
}

/// `c[0] + c[1] x + c[2] x² + c[3] x³` and its derivative.
#[inline]
fn cubic_eval(c: &[Real; 4], x: Real) -> (Real, Real) {
    let p = c[0] + x * (c[1] + x * (c[2] + x * c[3]));
    let d = c[1] + x * (2.0 * c[2] + x * 3.0 * c[3]);
    (p, d)
}

/// The roots of odd multiplicity (sign changes) of the cubic `c[0] + c[1] x + c[2] x² +
/// c[3] x³` inside the open interval `(lo, hi)`, ascending, written to `out`; returns the
/// count. Leading coefficients may vanish. Bounded: at most 3 monotone pieces, each with at
/// most [`POLY_ITERATIONS`] safeguarded Newton steps, started from the closed-form root of
/// the piece ([`cubic_closed_forms`]) so that one or two steps usually reach the resolution.
pub(crate) fn cubic_roots_in(c: &[Real; 4], lo: Real, hi: Real, out: &mut [Real; 3]) -> usize {
    roots_in_pieces(c, lo, hi, out, true)
}

/// [`cubic_roots_in`], each piece's Newton started from the closed-form root when
/// `closed_form_start`, else from the secant point (the tests' reference path).
#[inline]
fn roots_in_pieces(
    c: &[Real; 4],
    lo: Real,
    hi: Real,
    out: &mut [Real; 3],
    closed_form_start: bool,
) -> usize {
    let mut pts = [lo, 0.0, 0.0, hi];
    let mut n = 1;
    let (crit, nc) = quadratic_roots(3.0 * c[3], 2.0 * c[2], c[1]);
    for &x in &crit[..nc] {
        if x > lo && x < hi {
            pts[n] = x;
            n += 1;
        }
    }
    pts[n] = hi;
    n += 1;
    let mut count = 0;
    let (mut fa, _) = cubic_eval(c, lo);
    // The closed-form roots, computed once for all pieces (one `acos` and one `sin_cos`).
    let mut forms = None;
    for k in 1..n {
        let (a, b) = (pts[k - 1], pts[k]);
        let (fb, _) = cubic_eval(c, b);
        if k < n - 1 && fb == 0.0 {
            out[count] = b;
            count += 1;
        } else if (fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0) {
            // The piece lies between critical points: its root is the one of rank
            // `#critical points ≤ a` among the real roots (they interlace).
            let start = if closed_form_start {
                let rank = crit[..nc].iter().filter(|&&x| x <= a).count();
                let (roots, m) = *forms.get_or_insert_with(|| cubic_closed_forms(c));
                if m == 0 {
                    Real::NAN
                } else {
                    roots[rank.min(m - 1)]
                }
            } else {
                Real::NAN
            };
            out[count] = safe_newton(c, a, b, fa, fb, start);
            count += 1;
        }
        fa = fb;
    }
    count
}

/// The real root of rank `rank` (ascending from 0) of the cubic `c[0] + c[1] x + c[2] x² +
/// c[3] x³` in closed form ([`cubic_closed_forms`]; the only one when there is one); NaN when
/// there is none.
#[cfg(test)]
fn cubic_closed_form(c: &[Real; 4], rank: usize) -> Real {
    let (roots, n) = cubic_closed_forms(c);
    if n == 0 {
        Real::NAN
    } else {
        roots[rank.min(n - 1)]
    }
}

/// The real roots of the cubic `c[0] + c[1] x + c[2] x² + c[3] x³` in closed form, ascending,
/// and their count: Cardano with one real root, the trigonometric form with three (one
/// `acos` and one `sin_cos` for all three), a quadratic or a line when `c[3] = 0`; possibly
/// inaccurate (cancellation) or NaN: only starts for [`safe_newton`], which keeps the
/// bracket.
fn cubic_closed_forms(c: &[Real; 4]) -> ([Real; 3], usize) {
    if c[3] == 0.0 {
        let (r, n) = quadratic_roots(c[2], c[1], c[0]);
        return ([r[0], r[1], Real::NAN], n);
    }
    // x = t − a/3 gives t³ + p·t + q = 0 with p = b − a²/3, q = 2a³/27 − ab/3 + d.
    let (a, b, d) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
    let shift = a / 3.0;
    let p = b - a * shift;
    let q = 2.0 * shift * shift * shift - shift * b + d;
    let (hp, hq) = (p / 3.0, 0.5 * q);
    let disc = hq * hq + hp * hp * hp;
    if disc > 0.0 {
        // One real root: t = u − p/(3u) with u = ∛(−q/2 − sign(q)·√disc) (no cancellation).
        let u = (-hq - disc.sqrt().copysign(hq)).cbrt();
        let t = if u == 0.0 { 0.0 } else { u - hp / u };
        return ([t - shift, Real::NAN, Real::NAN], 1);
    }
    // Three real roots (p ≤ 0): t_k = 2r·cos(θ − 2πk/3), θ = φ/3, r = √(−p/3),
    // cos φ = −q/(2r³); k = 0, 1, 2 give the largest, the middle and the smallest, and
    // cos(θ ∓ 2π/3) = −cos θ / 2 ± (√3/2)·sin θ.
    let r = (-hp).sqrt();
    let cos_phi = if r == 0.0 {
        0.0
    } else {
        (-hq / (r * r * r)).clamp(-1.0, 1.0)
    };
    let (sin, cos) = (cos_phi.acos() / 3.0).sin_cos();
    const HALF_SQRT_3: Real = 0.866_025_403_784_438_6;
    let (mid, far) = (-0.5 * cos, HALF_SQRT_3 * sin);
    let two_r = 2.0 * r;
    (
        [
            two_r * (mid - far) - shift,
            two_r * (mid + far) - shift,
            two_r * cos - shift,
        ],
        3,
    )
}

/// A root of the cubic in `[a, b]`, monotone there with `f(a) = fa` and `f(b) = fb` of
/// opposite signs: Newton steps kept inside the shrinking bracket (from `start` when it lies
/// inside the bracket, else from the secant point), bisection otherwise; stops at the
/// resolution of `f64` relative to the bracket's scale (also for a root at or near zero), or
/// as soon as `f(x)` is within the rounding noise of its evaluation.
fn safe_newton(c: &[Real; 4], mut a: Real, mut b: Real, fa: Real, fb: Real, start: Real) -> Real {
    let rising = fa < 0.0;
    let tol = 2.0 * Real::EPSILON * a.abs().max(b.abs());
    let mut x = if start > a && start < b {
        start
    } else {
        a - fa * (b - a) / (fb - fa)
    };
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    for _ in 0..POLY_ITERATIONS {
        let (f, d) = cubic_eval(c, x);
        // Inside the rounding noise of the evaluation no step can improve `x` (the cubics of
        // step 1 are differences of nearly equal squares, so this noise can exceed the
        // resolution of `x` by far and would only make Newton wander).
        let ax = x.abs();
        let noise = 0.5
            * Real::EPSILON
            * (c[0].abs() + ax * (c[1].abs() + ax * (c[2].abs() + ax * c[3].abs())));
        if f.abs() <= noise {
            return x;
        }
        if (f < 0.0) == rising {
            a = x;
        } else {
            b = x;
        }
        let newton = x - f / d;
        let next = if newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= tol || b - a <= 2.0 * tol {
            return next;
        }
        x = next;
    }
    x
}

/// One evaluation of `D − Δp` on a monotone parameter range: `(g, T, dg/dx, rounding of g)`.
pub(crate) type Point = (Real, Real, Real, Real);

/// The root of a monotone `g` (step 1's `D − Δp` in the peak velocity or in the turning
/// acceleration) in `[a, b]` (`a < b`), where `g` is monotone and `ga = g(a)`, `gb = g(b)`
/// have opposite signs, as `(x, T, g)` of the evaluated point of smallest residual: Newton
/// steps with the closed-form slope kept inside the shrinking bracket (bisection otherwise),
/// from the secant point. It stops
/// when `g` is within the rounding of its evaluation, when the bracket reaches the resolution
/// of `x`, or when the step does and `g` is within 64 times that rounding (a tiny step with a
/// larger residual bisects: near a vanishing turning peak `u` the slope grows without bound);
/// at most [`MAX_ITERATIONS`] evaluations.
#[inline]
pub(crate) fn monotone_root(
    f: impl Fn(Real) -> Point,
    a: Real,
    b: Real,
    ga: Real,
    gb: Real,
) -> (Real, Real, Real) {
    let curved = |x: Real| {
        let (g, t, d, noise) = f(x);
        (g, t, d, 0.0, noise)
    };
    curved_root(curved, a, b, ga, gb)
}

/// One evaluation with the curvature: `(g, T, dg/dx, d²g/dx², rounding of g)`.
pub(crate) type CurvedPoint = (Real, Real, Real, Real, Real);

/// [`monotone_root`] with Halley steps where the curvature is known (non-zero): the step
/// `g·g' / (g'² − g·g''/2)` converges cubically near the root, one evaluation fewer than
/// Newton's from the same start on most of step 1's peak roots; it falls back to the Newton
/// step where the denominator's sign is not that of `g'²` (far from the root).
#[inline]
pub(crate) fn curved_root(
    f: impl Fn(Real) -> CurvedPoint,
    mut a: Real,
    mut b: Real,
    ga: Real,
    gb: Real,
) -> (Real, Real, Real) {
    let rising = ga < 0.0;
    let (mut fa, mut fb) = (ga, gb);
    let mut x = a - ga * (b - a) / (gb - ga);
    if !(x > a && x < b) {
        x = 0.5 * (a + b);
    }
    let mut best = (Real::INFINITY, x, Real::NAN, Real::NAN);
    for _ in 0..MAX_ITERATIONS {
        let (g, t, d, d2, noise) = f(x);
        if g.abs() < best.0 {
            best = (g.abs(), x, t, g);
        }
        if g.abs() <= noise {
            return (x, t, g);
        }
        if (g < 0.0) == rising {
            (a, fa) = (x, g);
        } else {
            (b, fb) = (x, g);
        }
        if b - a <= 2.0 * Real::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        // The Newton step itself decides convergence, before the bracket test: at the root
        // `x` has just become a bracket end, where a step below the resolution of `x` is
        // outside the open bracket (a bisection then restarted the search from its middle:
        // up to 50 evaluations, wide case 9505).
        let newton = if d2 == 0.0 {
            x - g / d
        } else {
            let den = d * d - 0.5 * g * d2;
            if den > 0.0 {
                x - g * d / den
            } else {
                x - g / d
            }
        };
        if (newton - x).abs() <= 2.0 * Real::EPSILON * x.abs() {
            if g.abs() <= 64.0 * noise {
                return (x, t, g);
            }
            // The rounding of `g` can exceed that estimate (differences of larger terms), and
            // a huge slope (a vanishing turning peak `u`) makes any step tiny: a sign change
            // within the resolution towards the root tells the two apart, else bisect.
            let towards = if (g < 0.0) == rising { 1.0 } else { -1.0 };
            let xr = x + towards * 2.0 * Real::EPSILON * a.abs().max(b.abs());
            if xr > a && xr < b {
                let (gr, tr, _, _, _) = f(xr);
                if gr.abs() < best.0 {
                    best = (gr.abs(), xr, tr, gr);
                }
                if (gr < 0.0) != (g < 0.0) {
                    return if gr.abs() < g.abs() {
                        (xr, tr, gr)
                    } else {
                        (x, t, g)
                    };
                }
                if (gr < 0.0) == rising {
                    (a, fa) = (xr, gr);
                } else {
                    (b, fb) = (xr, gr);
                }
            }
            x = 0.5 * (a + b);
        } else if newton > a && newton < b {
            x = newton;
        } else {
            x = 0.5 * (a + b);
        }
    }
    // A bracket end never evaluated here (an end of the range) may be closer.
    let xe = if fa.abs() < fb.abs() { a } else { b };
    if fa.abs().min(fb.abs()) < best.0 {
        let (g, t, _, _, _) = f(xe);
        return (xe, t, g);
    }
    (best.1, best.2, best.3)
}

/// Golden-section iterations of [`golden_min`] (the bracket shrinks to 0.618^60 ≈ 3e-13).
const GOLDEN_ITERATIONS: usize = 60;

/// A minimum `(x, f(x))` of `f` on `[a, b]` by a bounded golden section (exact for unimodal
/// `f`; otherwise some local minimum); it stops early at the first negative value found, since
/// its callers look for a sign change of `f`. Used on step 2's failure path only.
pub(crate) fn golden_min(f: impl Fn(Real) -> Real, mut a: Real, mut b: Real) -> (Real, Real) {
    const R: Real = 0.618_033_988_749_894_8;
    let mut c = b - R * (b - a);
    let mut d = a + R * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..GOLDEN_ITERATIONS {
        if fc < 0.0 || fd < 0.0 {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - R * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + R * (b - a);
            fd = f(d);
        }
    }
    if fc < fd { (c, fc) } else { (d, fd) }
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
    fn quadratic_roots_are_accurate() {
        let (r, n) = quadratic_roots(1.0, -1e8, 1.0);
        assert_eq!(n, 2);
        assert!((r[0] - 1e-8).abs() < 1e-22 && (r[1] - 1e8).abs() < 1e-6);
        assert_eq!(quadratic_roots(0.0, 2.0, -1.0), ([0.5, 0.0], 1));
        assert_eq!(quadratic_roots(1.0, 0.0, 1.0).1, 0);
    }

    #[test]
    fn cubic_roots_inside_an_interval() {
        // (x - 1)(x - 2)(x + 3) = x³ - 7x + 6.
        let c = [6.0, -7.0, 0.0, 1.0];
        let mut out = [0.0; 3];
        let n = cubic_roots_in(&c, -10.0, 10.0, &mut out);
        assert_eq!(n, 3);
        for (x, e) in out.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((x - e).abs() < 1e-14, "{x} {e}");
        }
        assert_eq!(cubic_roots_in(&c, 1.5, 10.0, &mut out), 1);
        assert!((out[0] - 2.0).abs() < 1e-14);
        // Degenerate leading coefficients: a line.
        assert_eq!(
            cubic_roots_in(&[-1.0, 2.0, 0.0, 0.0], 0.0, 1.0, &mut out),
            1
        );
        assert!((out[0] - 0.5).abs() < 1e-15);
        // Two close roots: (x - 1)(x - 1 - 1e-7).
        let c = [1.0 + 1e-7, -(2.0 + 1e-7), 1.0, 0.0];
        assert_eq!(cubic_roots_in(&c, 0.0, 2.0, &mut out), 2);
        assert!((out[0] - 1.0).abs() < 1e-8 && (out[1] - 1.0 - 1e-7).abs() < 1e-8);
    }

    /// The roots of `cubic_roots_in` with the secant start alone (the numerical path
    /// before the closed-form start).
    fn roots_by_secant(c: &[Real; 4], lo: Real, hi: Real, out: &mut [Real; 3]) -> usize {
        roots_in_pieces(c, lo, hi, out, false)
    }

    #[test]
    fn closed_form_start_gives_the_roots_of_the_secant_start() {
        // Random cubics from random roots (some clustered, some leading coefficients tiny or
        // zero): the same number of roots as the numerical path, each equal to it within a
        // few ulp of the interval's scale or within the evaluation noise of the cubic.
        let mut r = crate::math::SplitMix(29);
        let mut roots = 0;
        let mut three = 0;
        for i in 0..20_000 {
            let scale = [1e-3, 1.0, 1e3][i % 3];
            let mut x = [0.0; 3];
            for v in &mut x {
                *v = scale * r.range([-2.0, 2.0]);
            }
            if i % 5 == 0 {
                x[1] = x[0] + scale * 1e-6 * r.range([-1.0, 1.0]);
            }
            let k = r.range([-3.0, 3.0]);
            let mut c = [
                -k * x[0] * x[1] * x[2],
                k * (x[0] * x[1] + x[1] * x[2] + x[0] * x[2]),
                -k * (x[0] + x[1] + x[2]),
                k,
            ];
            match i % 7 {
                0 => c[3] = 0.0,
                1 => c[3] *= 1e-9,
                _ => {}
            }
            if i % 7 > 1 && i % 5 != 0 {
                // Three distinct roots: the closed form gives each by its rank.
                let mut sorted = x;
                sorted.sort_by(Real::total_cmp);
                for (rank, &e) in sorted.iter().enumerate() {
                    let z = cubic_closed_form(&c, rank);
                    assert!(
                        (z - e).abs() <= 1e-6 * scale,
                        "{c:?} rank {rank}: {z} vs {e}"
                    );
                }
            }
            let (lo, hi) = (scale * r.range([-3.0, 0.0]), scale * r.range([0.0, 3.0]));
            let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
            let na = cubic_roots_in(&c, lo, hi, &mut a);
            let nb = roots_by_secant(&c, lo, hi, &mut b);
            assert_eq!(na, nb, "{c:?} on ({lo}, {hi}): {a:?} vs {b:?}");
            three += usize::from(na == 3);
            for (&ra, &rb) in a[..na].iter().zip(&b[..nb]) {
                roots += 1;
                let (fa, fb) = (cubic_eval(&c, ra).0, cubic_eval(&c, rb).0);
                let ax = ra.abs().max(rb.abs());
                let noise = 4.0
                    * Real::EPSILON
                    * (c[0].abs() + ax * (c[1].abs() + ax * (c[2].abs() + ax * c[3].abs())));
                let close = (ra - rb).abs() <= 8.0 * Real::EPSILON * lo.abs().max(hi.abs());
                assert!(
                    close || (fa.abs() <= noise && fb.abs() <= noise),
                    "{c:?} on ({lo}, {hi}): {ra} vs {rb} ({fa} / {fb}, noise {noise})"
                );
            }
        }
        assert!(roots > 20_000 && three > 500, "{roots} {three}");
    }

    #[test]
    fn cubic_root_at_zero_converges() {
        // x (x - 1)(x + 1) = x³ - x: the middle root is exactly 0.
        let mut out = [0.0; 3];
        let n = cubic_roots_in(&[0.0, -1.0, 0.0, 1.0], -0.5, 2.0, &mut out);
        assert_eq!(n, 2);
        assert!(
            out[0].abs() < 1e-15 && (out[1] - 1.0).abs() < 1e-15,
            "{out:?}"
        );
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

    #[test]
    fn monotone_root_stops_at_the_rounding_floor() {
        // `g` rounded to steps of 1e-14 (about one ulp of `x` times the slope 55; never 0),
        // with a rounding estimate 500 times too small, as step 1's `D − Δp` can be (wide case
        // 9787): the Newton step at the root is below the resolution of `x` while `|g|`
        // stays above the estimate. The sign change one resolution step away shows the root
        // (before: a bisection restarted the search, 50 evaluations). On a huge slope near a
        // vanishing peak (`g = √x − c`, slope → ∞ at 0) a tiny step far from the root still
        // bisects.
        for (k, r) in [0.3, 1.006_142_572_771_06, 2.5].into_iter().enumerate() {
            for side in [false, true] {
                let evals = core::cell::Cell::new(0);
                let g = |x: Real| {
                    evals.set(evals.get() + 1);
                    let y = ((55.0 * (x - r) / 1e-14).floor() + 0.5) * 1e-14;
                    (y, x, 55.0, 1e-17)
                };
                let (a, b) = if side {
                    (r - 0.3, r + 1e-3)
                } else {
                    (r - 1e-3, r + 0.2)
                };
                let (x, _, _) = monotone_root(g, a, b, g(a).0, g(b).0);
                assert!(
                    (x - r).abs() <= 4.0 * Real::EPSILON * r,
                    "{k} {side}: {x} vs {r}"
                );
                assert!(evals.get() <= 14, "{k} {side}: {} evaluations", evals.get());
            }
        }
        let c = 0.2;
        let g = |x: Real| {
            let u = x.max(0.0).sqrt();
            (u - c, x, 0.5 / u, 1e-17)
        };
        let (x, _, _) = monotone_root(g, 0.0, 1.0, -c, 1.0 - c);
        assert!((x - c * c).abs() <= 1e-12, "{x}");
    }
}
