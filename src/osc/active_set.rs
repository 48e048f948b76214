//! An exact dense active-set step for the controller's small QP, tried before clarabel.
//!
//! The problem is clarabel's (`min ½ xᵀ P x + cᵀ x  s.t.  A x ≤ b`, P symmetric positive
//! definite, n ≤ a dozen variables, a few dozen rows). For a working set `W` of rows taken as
//! equalities, the KKT system is solved by the Schur complement on a Cholesky factor `P = L Lᵀ`:
//!
//! ```text
//! x₀ = −P⁻¹ c                           (the equality-free optimum)
//! Y  = P⁻¹ A_Wᵀ,  S = A_W Y              (|W|×|W|, SPD when the rows of W are independent)
//! S λ = A_W x₀ − b_W,   x = x₀ − Y λ      (so that A_W x = b_W and P x + c + A_Wᵀ λ = 0)
//! ```
//!
//! Starting from a guess of `W` (the previous cycle's active rows; empty gives the plain
//! fast path `x = x₀`), a bounded number of primal-dual active-set corrections follow: a row
//! with a negative multiplier leaves `W`, else the most violated row joins it. A point is
//! **accepted only when the KKT conditions are verified**: every row `aᵣ·x ≤ bᵣ + ε(1 + |bᵣ|)`,
//! every row of `W` at equality within the same `ε`, `λ ≥ 0`, and the stationarity residual
//! `‖P x + c + A_Wᵀ λ‖∞ ≤ ε (1 + ‖c‖∞ + ‖A_Wᵀ λ‖∞)`, with `ε` = [`ActiveSet::TOLERANCE`]
//! (tighter than clarabel's own tolerance). P being positive definite, the QP's optimum is
//! unique, so an accepted point *is* clarabel's solution up to both tolerances. Anything else
//! (iteration limit, a dependent row, a non-finite value) is a [`Miss`] and the caller calls
//! clarabel.
//!
//! Cost: one n×n Cholesky, then per correction `O(|W| n² + |W|³ + rows·n)`; all buffers are
//! sized at construction. Hot path: no allocation.

use nalgebra::DMatrix;

use crate::math::Real;

/// Why the active-set step did not return a verified optimum (the caller then uses clarabel).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Miss {
    /// P is not numerically positive definite.
    Hessian,
    /// A row joining the working set is (numerically) dependent on the others, or the
    /// working set would exceed n rows.
    Degenerate,
    /// The correction limit was reached without a verified optimum.
    Iterations,
    /// The verification failed (residual above tolerance, or a non-finite value).
    Unverified,
}

/// Buffers of the active-set step, sized for `n` variables and `rows` rows.
#[derive(Clone, Debug)]
pub(crate) struct ActiveSet {
    n: usize,
    rows: usize,
    /// Cholesky factor of P, row-major lower triangle, n×n.
    l: Vec<Real>,
    /// Equality-free optimum x₀ = −P⁻¹ c.
    x0: Vec<Real>,
    /// Current point.
    x: Vec<Real>,
    /// Working set (row indices), at most n.
    working: Vec<usize>,
    /// Y = P⁻¹ A_Wᵀ, column k in `y[k n .. (k+1) n]`.
    y: Vec<Real>,
    /// Schur complement S = A_W Y and its factor, row-major n×n (leading |W| block used).
    s: Vec<Real>,
    /// Multipliers of the working rows.
    lambda: Vec<Real>,
    /// Scratch of length n.
    tmp: Vec<Real>,
    /// Corrections made by the last call.
    corrections: u32,
}

/// `a[(r, ·)] · x`.
#[inline]
fn row_dot(a: &DMatrix<Real>, r: usize, x: &[Real]) -> Real {
    let mut s = 0.0;
    for (j, xj) in x.iter().enumerate() {
        s += a[(r, j)] * xj;
    }
    s
}

/// In-place Cholesky of the leading k×k block of the row-major `m` (stride `ld`): the lower
/// triangle becomes L. False when a pivot is not positive relative to its diagonal entry
/// (`d ≤ rel · m_jj`) or not finite.
fn cholesky(m: &mut [Real], k: usize, ld: usize, rel: Real) -> bool {
    for j in 0..k {
        let mut d = m[j * ld + j];
        let diag = d;
        for p in 0..j {
            d -= m[j * ld + p] * m[j * ld + p];
        }
        if !(d.is_finite() && d > rel * diag.abs() && d > 0.0) {
            return false;
        }
        let ljj = d.sqrt();
        m[j * ld + j] = ljj;
        for i in j + 1..k {
            let mut s = m[i * ld + j];
            for p in 0..j {
                s -= m[i * ld + p] * m[j * ld + p];
            }
            m[i * ld + j] = s / ljj;
        }
    }
    true
}

/// Solves `L Lᵀ v = v` in place with the factor from [`cholesky`] (leading k×k, stride `ld`).
fn cholesky_solve(l: &[Real], k: usize, ld: usize, v: &mut [Real]) {
    for i in 0..k {
        let mut s = v[i];
        for p in 0..i {
            s -= l[i * ld + p] * v[p];
        }
        v[i] = s / l[i * ld + i];
    }
    for i in (0..k).rev() {
        let mut s = v[i];
        for p in i + 1..k {
            s -= l[p * ld + i] * v[p];
        }
        v[i] = s / l[i * ld + i];
    }
}

impl ActiveSet {
    /// Relative tolerance of the KKT verification (primal, complementarity, stationarity).
    pub(crate) const TOLERANCE: Real = 1e-9;

    /// Buffers for `n` variables and `rows` rows. Set-up time (allocates).
    pub(crate) fn new(n: usize, rows: usize) -> Self {
        Self {
            n,
            rows,
            l: vec![0.0; n * n],
            x0: vec![0.0; n],
            x: vec![0.0; n],
            working: Vec::with_capacity(n),
            y: vec![0.0; n * n],
            s: vec![0.0; n * n],
            lambda: vec![0.0; n],
            tmp: vec![0.0; n],
            corrections: 0,
        }
    }

    /// The accepted point (valid after an `Ok` from [`ActiveSet::solve`]).
    pub(crate) fn x(&self) -> &[Real] {
        &self.x
    }

    /// The accepted working set and its multipliers (after an `Ok`).
    pub(crate) fn active(&self) -> (&[usize], &[Real]) {
        (&self.working, &self.lambda[..self.working.len()])
    }

    /// Corrections (working-set changes) made by the last call.
    pub(crate) fn corrections(&self) -> u32 {
        self.corrections
    }

    /// Tries to solve `min ½ xᵀ P x + cᵀ x s.t. A x ≤ b` (P full symmetric n×n, A rows×n)
    /// starting from the working set `guess` (row indices; out-of-range or zero rows are
    /// ignored), with at most `max_corrections` working-set changes. `Ok(())`: the point
    /// [`ActiveSet::x`] satisfies the KKT conditions within [`ActiveSet::TOLERANCE`]. Hot
    /// path: no allocation.
    pub(crate) fn solve(
        &mut self,
        p: &DMatrix<Real>,
        c: &[Real],
        a: &DMatrix<Real>,
        b: &[Real],
        guess: &[usize],
        max_corrections: u32,
    ) -> Result<(), Miss> {
        let n = self.n;
        self.corrections = 0;
        for i in 0..n {
            for j in 0..=i {
                self.l[i * n + j] = p[(i, j)];
            }
        }
        if !cholesky(&mut self.l, n, n, 1e-13) {
            return Err(Miss::Hessian);
        }
        for (x, ci) in self.x0.iter_mut().zip(c) {
            *x = -ci;
        }
        cholesky_solve(&self.l, n, n, &mut self.x0);
        self.working.clear();
        for &r in guess {
            if r < self.rows
                && self.working.len() < n
                && !self.working.contains(&r)
                && (0..n).any(|j| a[(r, j)] != 0.0)
            {
                self.working.push(r);
            }
        }
        loop {
            if !self.equality_step(a, b) {
                // The guessed set is dependent: restart from the empty set once.
                if self.working.is_empty() {
                    return Err(Miss::Degenerate);
                }
                self.working.clear();
                self.count(max_corrections)?;
                continue;
            }
            // A negative multiplier: that row leaves.
            let k = self.working.len();
            let (mut worst, mut worst_k) = (0.0, usize::MAX);
            for (kk, &l) in self.lambda[..k].iter().enumerate() {
                if l < worst {
                    worst = l;
                    worst_k = kk;
                }
            }
            if worst_k != usize::MAX {
                self.working.swap_remove(worst_k);
                self.count(max_corrections)?;
                continue;
            }
            // The most violated row joins.
            let (mut viol, mut viol_r) = (0.0, usize::MAX);
            for (r, br) in b.iter().enumerate().take(self.rows) {
                let e = (row_dot(a, r, &self.x) - br) / (1.0 + br.abs());
                if !e.is_finite() {
                    return Err(Miss::Unverified);
                }
                if e > Self::TOLERANCE && e > viol && !self.working.contains(&r) {
                    viol = e;
                    viol_r = r;
                }
            }
            if viol_r == usize::MAX {
                return self.verify(p, c, a, b);
            }
            if self.working.len() == n {
                return Err(Miss::Degenerate);
            }
            self.working.push(viol_r);
            self.count(max_corrections)?;
        }
    }

    fn count(&mut self, max_corrections: u32) -> Result<(), Miss> {
        self.corrections += 1;
        if self.corrections > max_corrections {
            Err(Miss::Iterations)
        } else {
            Ok(())
        }
    }

    /// x and λ for the working set taken as equalities. False if S is not positive definite.
    fn equality_step(&mut self, a: &DMatrix<Real>, b: &[Real]) -> bool {
        let n = self.n;
        let k = self.working.len();
        self.x.copy_from_slice(&self.x0);
        if k == 0 {
            return true;
        }
        for (kk, &r) in self.working.iter().enumerate() {
            let col = &mut self.y[kk * n..(kk + 1) * n];
            for (j, v) in col.iter_mut().enumerate() {
                *v = a[(r, j)];
            }
            cholesky_solve(&self.l, n, n, col);
        }
        for (i, &ri) in self.working.iter().enumerate() {
            for jj in 0..=i {
                self.s[i * n + jj] = row_dot(a, ri, &self.y[jj * n..(jj + 1) * n]);
            }
            self.lambda[i] = row_dot(a, ri, &self.x0) - b[ri];
        }
        if !cholesky(&mut self.s, k, n, 1e-10) {
            return false;
        }
        cholesky_solve(&self.s, k, n, &mut self.lambda[..k]);
        for kk in 0..k {
            let l = self.lambda[kk];
            for j in 0..n {
                self.x[j] -= l * self.y[kk * n + j];
            }
        }
        true
    }

    /// The KKT check of an accepted point (primal feasibility was checked by the caller).
    fn verify(
        &mut self,
        p: &DMatrix<Real>,
        c: &[Real],
        a: &DMatrix<Real>,
        b: &[Real],
    ) -> Result<(), Miss> {
        let n = self.n;
        let k = self.working.len();
        let eps = Self::TOLERANCE;
        for kk in 0..k {
            let r = self.working[kk];
            let e = (row_dot(a, r, &self.x) - b[r]).abs() / (1.0 + b[r].abs());
            if !(e <= eps && self.lambda[kk] >= 0.0) {
                return Err(Miss::Unverified);
            }
        }
        // tmp = A_Wᵀ λ; residual P x + c + tmp.
        self.tmp.fill(0.0);
        for kk in 0..k {
            let (r, l) = (self.working[kk], self.lambda[kk]);
            for j in 0..n {
                self.tmp[j] += a[(r, j)] * l;
            }
        }
        let (mut res, mut c_max, mut t_max): (Real, Real, Real) = (0.0, 0.0, 0.0);
        for (i, (ci, ti)) in c.iter().zip(&self.tmp).enumerate() {
            let mut s = ci + ti;
            for (j, xj) in self.x.iter().enumerate() {
                s += p[(i, j)] * xj;
            }
            res = res.max(s.abs());
            c_max = c_max.max(ci.abs());
            t_max = t_max.max(ti.abs());
        }
        if res <= eps * (1.0 + c_max + t_max) {
            Ok(())
        } else {
            Err(Miss::Unverified)
        }
    }
}
