//! A small Levenberg–Marquardt for the table fit: dense normal equations, the Jacobian by
//! forward differences computed in parallel, and a hint per parameter of which residual
//! blocks it can move (a table value at one temperature moves only the logs near that
//! temperature), so a column costs a replay of those logs only.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// The problem: residual blocks (one per log, then the priors), and which blocks each
/// parameter touches.
pub trait Problem: Sync {
    fn blocks(&self) -> usize;
    /// Residuals of block `b` at `theta`.
    fn block(&self, b: usize, theta: &[f64]) -> Vec<f64>;
    /// The blocks parameter `p` can change.
    fn touches(&self, p: usize) -> Vec<usize>;
}

pub struct Solution {
    pub theta: Vec<f64>,
    pub iterations: usize,
    pub evaluations: usize,
    pub converged: bool,
}

fn all(pr: &dyn Problem, theta: &[f64]) -> Vec<Vec<f64>> {
    (0..pr.blocks())
        .into_par_iter()
        .map(|b| pr.block(b, theta))
        .collect()
}

fn cost(r: &[Vec<f64>]) -> f64 {
    r.iter().flatten().map(|x| x * x).sum::<f64>()
}

/// Minimises the sum of squares from `theta`, at most `max_iter` iterations.
pub fn solve(pr: &dyn Problem, mut theta: Vec<f64>, max_iter: usize) -> Solution {
    let n = theta.len();
    let mut r = all(pr, &theta);
    let mut c = cost(&r);
    let mut evaluations = 1;
    let mut lambda = 1e-3;
    let mut converged = false;
    let mut iterations = 0;
    let offsets: Vec<usize> = r
        .iter()
        .scan(0, |acc, b| {
            let o = *acc;
            *acc += b.len();
            Some(o)
        })
        .collect();
    let m: usize = r.iter().map(Vec::len).sum();
    for _ in 0..max_iter {
        iterations += 1;
        let columns: Vec<Vec<(usize, Vec<f64>)>> = (0..n)
            .into_par_iter()
            .map(|p| {
                let h = 1e-5 * theta[p].abs().max(1e-2);
                let mut t = theta.clone();
                t[p] += h;
                pr.touches(p)
                    .into_iter()
                    .map(|b| {
                        let d: Vec<f64> = pr
                            .block(b, &t)
                            .iter()
                            .zip(&r[b])
                            .map(|(a, b0)| (a - b0) / h)
                            .collect();
                        (b, d)
                    })
                    .collect()
            })
            .collect();
        evaluations += n;
        let mut j = DMatrix::<f64>::zeros(m, n);
        for (p, col) in columns.iter().enumerate() {
            for (b, d) in col {
                for (k, v) in d.iter().enumerate() {
                    j[(offsets[*b] + k, p)] = *v;
                }
            }
        }
        let rv = DVector::from_iterator(m, r.iter().flatten().copied());
        let a = j.transpose() * &j;
        let g = j.transpose() * rv;
        let mut improved = false;
        for _ in 0..10 {
            let mut damped = a.clone();
            for k in 0..n {
                damped[(k, k)] += lambda * a[(k, k)].max(1e-9) + 1e-12;
            }
            let Some(ch) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = ch.solve(&(-&g));
            let trial: Vec<f64> = theta.iter().zip(step.iter()).map(|(t, s)| t + s).collect();
            let rt = all(pr, &trial);
            evaluations += 1;
            let ct = cost(&rt);
            if ct.is_finite() && ct < c {
                let gain = (c - ct) / c.max(1e-300);
                theta = trial;
                r = rt;
                c = ct;
                lambda = (lambda / 3.0).max(1e-9);
                improved = true;
                if gain < 1e-7 {
                    converged = true;
                }
                break;
            }
            lambda *= 4.0;
        }
        if !improved || converged {
            converged = true;
            break;
        }
    }
    Solution {
        theta,
        iterations,
        evaluations,
        converged,
    }
}
