//! A fast start for the exact evaluation of one large strongly connected component:
//! the linear system `(I - g P_CC) x_C = b_C` solved by restarted GMRES, preconditioned by an
//! incomplete LU factorisation with no fill (ILU(0)).
//!
//! Gauss-Seidel sweeps shrink the error of an undiscounted quantity (success, length)
//! by the chain's slowest mode per sweep, which on a large slippery grid is tens of
//! thousands of sweeps; a Krylov method needs a few hundred matrix products whatever
//! the mixing time. A sparse direct solve would be exact in one go, but on a grid its
//! fill grows as `n log n` (faer's sparse LU on a 1000 x 1000 grid: 27 s, 2.5 GB).
//!
//! The matrix is a nonsingular M-matrix (non-positive off-diagonal entries, rows
//! diagonally dominant, the component leaks): ILU(0) exists with positive pivots
//! (Meijerink and van der Vorst). Restarted GMRES never lets the residual grow, but it may stall, so this is only a
//! start: its iterations are capped ([`MAX_ITERATIONS`]), a worse residual keeps the values it started from, and the caller's Gauss-Seidel sweeps
//! decide convergence by their usual rule and within the usual work budget.

use super::chain::{Chain, Edge};
use super::evaluate::Work;

/// Components of at least this many states get a Krylov start; smaller ones converge
/// in few sweeps, and keep the exact numbers of plain Gauss-Seidel.
pub(crate) const KRYLOV_STATES: usize = 1024;
/// Cap on GMRES iterations over one component.
pub(crate) const MAX_ITERATIONS: usize = 1000;
/// Krylov vectors of a GMRES cycle: long cycles keep the slow, smooth modes of an
/// undiscounted quantity that short ones lose at each restart (30 stalls on a slippery
/// 300 x 300 lake), within [`BASIS_VALUES`] values of memory.
const RESTART: usize = 150;
/// The most `f64`s the Krylov basis may hold (128 MiB); larger components get shorter
/// cycles (at least [`MIN_RESTART`]).
const BASIS_VALUES: usize = 1 << 24;
const MIN_RESTART: usize = 10;
/// ILU(0) solves in one application of the preconditioner.
const SMOOTHING: usize = 8;
/// Stop once the largest residual is below this, relative to the values' size (at
/// least 1): then one Gauss-Seidel sweep changes no value by more than about that.
const TOLERANCE: f64 = 1e-14;
/// From this many iterations of a cycle on, at each power of two, the tolerance is
/// rescaled to the size of the iterate so far (see [`gmres`]).
const SCALE_CHECK: usize = 16;

/// The component's system in compressed rows, the diagonal included, columns sorted.
struct System {
    row_start: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f64>,
    diag: Vec<usize>,
    b: Vec<f64>,
}

/// The states of a component in the order its Krylov start factors them, and its
/// sweeps visit them: descending state numbers, the grid's rows from the bottom up.
/// ILU(0) works best in the grid's natural order, and a sweep in memory order reads
/// its states' edges and values in runs (the graph search's order jumps about: on an
/// 800 x 800 lake a sweep of it cost three times as much).
pub(crate) fn order(comp: &[u32]) -> Vec<u32> {
    let mut order = comp.to_vec();
    order.sort_unstable_by(|a, b| b.cmp(a));
    order
}

/// Improves `x` on the states of a component towards the solution of
/// `x(s) = sum_e p_e (c_e + g x(s'_e))`, with `x` outside the component already final.
/// `order` is the component's [`order`]. `local` is scratch of one slot per chain
/// state, `u32::MAX` everywhere, left so.
#[allow(clippy::cast_possible_truncation)] // local indices fit u32 as state numbers do
pub(crate) fn start(
    chain: &Chain,
    order: &[u32],
    g: f64,
    cost: &impl Fn(&Edge) -> f64,
    x: &mut [f64],
    local: &mut [u32],
    work: &mut Work,
) {
    for (i, &s) in order.iter().enumerate() {
        local[s as usize] = i as u32;
    }
    let system = System::build(chain, order, g, cost, x, local);
    for &s in order {
        local[s as usize] = u32::MAX;
    }
    if !work.spend(order.len()) {
        return;
    }
    let Some(lu) = system.ilu0() else { return };
    let x0: Vec<f64> = order.iter().map(|&s| x[s as usize]).collect();
    let solved = gmres(&system, &lu, x0.clone(), order.len(), work);
    if residual(&system, &solved) < residual(&system, &x0) {
        for (&s, v) in order.iter().zip(solved) {
            x[s as usize] = v;
        }
    }
}

impl System {
    fn build(
        chain: &Chain,
        order: &[u32],
        g: f64,
        cost: &impl Fn(&Edge) -> f64,
        x: &[f64],
        local: &[u32],
    ) -> System {
        let mut sys = System {
            row_start: Vec::with_capacity(order.len() + 1),
            cols: Vec::new(),
            vals: Vec::new(),
            diag: Vec::with_capacity(order.len()),
            b: Vec::with_capacity(order.len()),
        };
        sys.row_start.push(0);
        let mut row: Vec<(u32, f64)> = Vec::new();
        for (i, &s) in order.iter().enumerate() {
            row.clear();
            #[allow(clippy::cast_possible_truncation)] // as in `start`
            row.push((i as u32, 1.0));
            let mut b = 0.0;
            for e in chain.edges(s as usize) {
                b += e.prob * cost(e);
                if e.ends {
                    continue;
                }
                let j = local[e.next as usize];
                if j == u32::MAX {
                    b += e.prob * g * x[e.next as usize];
                } else {
                    row.push((j, -g * e.prob));
                }
            }
            row.sort_unstable_by_key(|&(j, _)| j);
            let first = sys.cols.len();
            for &(j, v) in &row {
                if sys.cols.len() > first && sys.cols.last() == Some(&j) {
                    if let Some(last) = sys.vals.last_mut() {
                        *last += v;
                    }
                } else {
                    sys.cols.push(j);
                    sys.vals.push(v);
                }
            }
            let d = sys.cols[first..].iter().position(|&j| j as usize == i);
            // Invariant: the row was seeded with its diagonal entry.
            sys.diag
                .push(first + d.expect("the diagonal is in its row"));
            sys.row_start.push(sys.cols.len());
            sys.b.push(b);
        }
        sys
    }

    fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i]..self.row_start[i + 1]
    }

    /// `out = A v`.
    fn apply(&self, v: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let r = self.row(i);
            *o = self.cols[r.clone()]
                .iter()
                .zip(&self.vals[r])
                .map(|(&j, a)| a * v[j as usize])
                .sum();
        }
    }

    /// The ILU(0) factors in the matrix's own pattern (unit lower part below the
    /// diagonal, upper part from it); `None` if a pivot is not positive.
    fn ilu0(&self) -> Option<Vec<f64>> {
        let n = self.b.len();
        let mut lu = self.vals.clone();
        let mut at = vec![usize::MAX; n];
        for i in 0..n {
            let r = self.row(i);
            for p in r.clone() {
                at[self.cols[p] as usize] = p;
            }
            for p in r.start..self.diag[i] {
                let k = self.cols[p] as usize;
                let l = lu[p] / lu[self.diag[k]];
                lu[p] = l;
                for q in self.diag[k] + 1..self.row_start[k + 1] {
                    let slot = at[self.cols[q] as usize];
                    if slot != usize::MAX {
                        lu[slot] -= l * lu[q];
                    }
                }
            }
            for p in r {
                at[self.cols[p] as usize] = usize::MAX;
            }
            let pivot = lu[self.diag[i]];
            if !(pivot > 0.0 && pivot.is_finite()) {
                return None;
            }
        }
        Some(lu)
    }

    /// `out = (LU)^-1 r` with the factors of [`System::ilu0`].
    fn precondition(&self, lu: &[f64], r: &[f64], out: &mut [f64]) {
        for i in 0..out.len() {
            let lower: f64 = (self.row_start[i]..self.diag[i])
                .map(|p| lu[p] * out[self.cols[p] as usize])
                .sum();
            out[i] = r[i] - lower;
        }
        for i in (0..out.len()).rev() {
            let upper: f64 = (self.diag[i] + 1..self.row_start[i + 1])
                .map(|p| lu[p] * out[self.cols[p] as usize])
                .sum();
            out[i] = (out[i] - upper) / lu[self.diag[i]];
        }
    }
}

impl System {
    /// The preconditioner `out = M^-1 r`: [`SMOOTHING`] steps of Richardson iteration
    /// on `A z = r` from 0 with the ILU(0) factors, a fixed linear map (as GMRES needs)
    /// much closer to `A^-1` than one ILU solve, for few products.
    fn smooth(&self, lu: &[f64], r: &[f64], out: &mut [f64], scratch: &mut [Vec<f64>; 2]) {
        self.precondition(lu, r, out);
        let [az, dz] = scratch;
        for _ in 1..SMOOTHING {
            self.apply(out, az);
            for (a, ri) in az.iter_mut().zip(r) {
                *a = ri - *a;
            }
            self.precondition(lu, az, dz);
            for (o, d) in out.iter_mut().zip(dz.iter()) {
                *o += d;
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// `max |b - A x|`, infinite when `x` is not finite.
fn residual(sys: &System, x: &[f64]) -> f64 {
    let mut ax = vec![0.0; x.len()];
    sys.apply(x, &mut ax);
    // `f64::max` would skip a NaN entry: any non-finite one makes the residual infinite.
    ax.iter().zip(&sys.b).fold(0.0, |m: f64, (a, b)| {
        let d = (b - a).abs();
        if d.is_finite() {
            m.max(d)
        } else {
            f64::INFINITY
        }
    })
}

/// Restarted GMRES, preconditioned on the right (Saad and Schultz, 1986), from `x`:
/// the residual never grows, whatever the matrix. Iteration `k` of a cycle costs a
/// product, a preconditioner solve and `k` orthogonalisations, charged as `3 + k / 8`
/// sweeps (a vector update costs about an eighth of a state's backup). It stops at the
/// tolerance, when a cycle fails to halve the residual (it stalls, or rounding is
/// reached), or at the cap. The tolerance is relative to the values' size: a cycle from
/// `x = 0` reads their size from its iterate at iterations [`SCALE_CHECK`], twice that,
/// and so on (charged as an iteration each), since the estimate of a cycle asked for a
/// tolerance far below rounding only stagnates (150 iterations instead of 32 for the
/// expected length on a 300 x 300 lake).
fn gmres(sys: &System, lu: &[f64], mut x: Vec<f64>, n: usize, work: &mut Work) -> Vec<f64> {
    let m = RESTART.min(BASIS_VALUES / n.max(1)).max(MIN_RESTART).min(n);
    let mut basis: Vec<Vec<f64>> = vec![vec![0.0; n]; m + 1];
    let mut h = vec![vec![0.0; m]; m + 1];
    let (mut cs, mut sn, mut g) = (vec![0.0; m], vec![0.0; m], vec![0.0; m + 1]);
    let (mut z, mut w) = (vec![0.0; n], vec![0.0; n]);
    let mut scratch = [vec![0.0; n], vec![0.0; n]];
    let mut iterations = 0;
    let mut last = f64::INFINITY;
    while iterations < MAX_ITERATIONS {
        sys.apply(&x, &mut w);
        for (wi, bi) in w.iter_mut().zip(&sys.b) {
            *wi = bi - *wi;
        }
        let mut tolerance = TOLERANCE * norm_inf(&x).max(1.0);
        let size = norm_inf(&w);
        // Converged, or a whole cycle that did not halve the residual: rounding rules.
        if size <= tolerance || size >= 0.5 * last || size.is_nan() || !work.spend(n) {
            break;
        }
        last = size;
        let beta = dot(&w, &w).sqrt();
        #[allow(clippy::cast_precision_loss)] // a component's size, far below 2^52
        let root_n = (n as f64).sqrt();
        for (v, wi) in basis[0].iter_mut().zip(&w) {
            *v = wi / beta;
        }
        g.fill(0.0);
        g[0] = beta;
        let mut k = 0;
        // The `k` whose least-squares step `z` holds, if any (a rescaling computed it).
        let mut stepped = None;
        while k < m && iterations < MAX_ITERATIONS && work.spend((3 + k / 8) * n) {
            iterations += 1;
            sys.smooth(lu, &basis[k], &mut z, &mut scratch);
            sys.apply(&z, &mut w);
            for i in 0..=k {
                let hik = dot(&w, &basis[i]);
                h[i][k] = hik;
                for (wj, vj) in w.iter_mut().zip(&basis[i]) {
                    *wj -= hik * vj;
                }
            }
            let norm = dot(&w, &w).sqrt();
            h[k + 1][k] = norm;
            if norm > 0.0 {
                for (v, wi) in basis[k + 1].iter_mut().zip(&w) {
                    *v = wi / norm;
                }
            }
            for i in 0..k {
                let (a, b) = (h[i][k], h[i + 1][k]);
                h[i][k] = cs[i] * a + sn[i] * b;
                h[i + 1][k] = -sn[i] * a + cs[i] * b;
            }
            let r = h[k][k].hypot(h[k + 1][k]);
            (cs[k], sn[k]) = if r > 0.0 {
                (h[k][k] / r, h[k + 1][k] / r)
            } else {
                (1.0, 0.0)
            };
            h[k][k] = r;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            k += 1;
            if k.is_power_of_two() && k >= SCALE_CHECK {
                // As much work as an iteration: charged as one.
                if !work.spend((3 + k / 8) * n) {
                    break;
                }
                // The cycle started from `x` (from 0, often): the values it is making
                // may be thousands of times larger, and so may be the rounding floor
                // of the estimate below. Read their size from the iterate so far.
                step(sys, lu, &h, &g, k, &basis, &mut w, &mut z, &mut scratch);
                stepped = Some(k);
                let size = x
                    .iter()
                    .zip(&z)
                    .fold(0.0, |m: f64, (a, b)| m.max((a + b).abs()));
                tolerance = tolerance.max(TOLERANCE * size);
            }
            // `|g[k]|` is the residual's 2-norm: as small as one with every entry at
            // the tolerance, the cycle ends and the true residual decides.
            let estimate = g[k].abs();
            if estimate <= tolerance * root_n || estimate.is_nan() || norm == 0.0 {
                break;
            }
        }
        // A cycle that ends at a rescaling has its step already.
        if stepped != Some(k) {
            step(sys, lu, &h, &g, k, &basis, &mut w, &mut z, &mut scratch);
        }
        for (xi, zi) in x.iter_mut().zip(&z) {
            *xi += zi;
        }
        if k == 0 {
            break;
        }
    }
    x
}

/// The least-squares step of the first `k` iterations of a cycle: solves the triangle
/// `h y = g`, then `z = M^-1 V y` (the correction to the cycle's start); `w` is scratch.
#[allow(clippy::too_many_arguments)] // the cycle's own state, passed rather than bundled
fn step(
    sys: &System,
    lu: &[f64],
    h: &[Vec<f64>],
    g: &[f64],
    k: usize,
    basis: &[Vec<f64>],
    w: &mut [f64],
    z: &mut [f64],
    scratch: &mut [Vec<f64>; 2],
) {
    let mut y = g[..k].to_vec();
    for i in (0..k).rev() {
        let tail: f64 = (i + 1..k).map(|j| h[i][j] * y[j]).sum();
        y[i] = if h[i][i] == 0.0 {
            0.0
        } else {
            (y[i] - tail) / h[i][i]
        };
    }
    w.fill(0.0);
    for (yi, v) in y.iter().zip(basis) {
        for (wj, vj) in w.iter_mut().zip(v) {
            *wj += yi * vj;
        }
    }
    sys.smooth(lu, w, z, scratch);
}
