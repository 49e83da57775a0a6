//! The one solve path: value iteration on a [`Loaded`] model and the exact evaluation of
//! its greedy policy, within the loaded limits. Training solves through it for the
//! optimum of a report ([`Loaded::train`]), and so does `rlscript solve` with its
//! `--discount`, `--iterations`, `--method` and `--tolerance`.

use crate::Loaded;
use crate::plan::{self, Evaluation, Method, Policy, Solution, SweepProgress, Sweeps};

use super::RunWarning;

/// How to solve: by default the scenario's discount, to the default tolerance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct SolveOptions {
    /// This discount instead of the scenario's.
    pub discount: Option<f64>,
    /// Exactly this many sweeps from V_0 = 0 (CS188's V_k) instead of solving to tolerance
    /// (in-place and prioritized: single-state updates, as CS188 counts them).
    pub iterations: Option<u64>,
    /// The order of the Bellman updates.
    pub method: Method,
    /// This stopping tolerance instead of [`plan::DEFAULT_TOLERANCE`]; with `iterations`,
    /// the prioritized method's θ instead of [`plan::CS188_THETA`].
    pub tolerance: Option<f64>,
}

/// The optimum of a model: value iteration's solution, the exact evaluation of its policy
/// from the start distribution, and what they must be read with.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Solved {
    /// Value iteration's values, Q table and greedy policy.
    pub solution: Solution,
    /// The exact evaluation of its greedy policy from the start distribution.
    pub evaluation: Evaluation,
    /// A solve to tolerance cut short by the sweep budget, values that underflowed, an
    /// evaluation that did not converge; in that order.
    pub warnings: Vec<RunWarning>,
}

/// Options that cannot be solved with.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SolveError {
    /// A discount outside [0, 1] (or not a number).
    Discount(f64),
    /// A tolerance that is not a positive finite number.
    Tolerance(f64),
    /// More sweeps than the limits allow on the model's `states`; `by_work`: the
    /// state-sweep budget sets the cap, not `--max-sweeps`.
    Iterations {
        /// The sweeps asked for.
        iterations: u64,
        /// The most sweeps the limits allow.
        cap: u64,
        /// States of the model.
        states: usize,
        /// The state-sweep budget sets the cap.
        by_work: bool,
        /// The iterations count single-state updates (in-place, prioritized).
        updates: bool,
    },
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            SolveError::Discount(discount) => {
                write!(f, "`--discount` must be between 0 and 1, not {discount}")
            }
            SolveError::Tolerance(tolerance) => {
                write!(
                    f,
                    "`--tolerance` must be a positive number, not {tolerance}"
                )
            }
            SolveError::Iterations {
                iterations,
                cap,
                states,
                by_work,
                updates,
            } => write!(
                f,
                "`--iterations {iterations}` is more than the limit of {cap} {} on {states} states; raise it with `{}`",
                if updates { "updates" } else { "sweeps" },
                sweep_flag(by_work)
            ),
        }
    }
}

impl std::error::Error for SolveError {}

/// The flag that raises value iteration's sweep cap.
fn sweep_flag(by_work: bool) -> &'static str {
    if by_work {
        "--max-state-sweeps"
    } else {
        "--max-sweeps"
    }
}

impl Loaded {
    /// Solve the model exactly: value iteration, then the exact evaluation of its greedy
    /// policy, each within the limits it was loaded under.
    ///
    /// # Errors
    /// [`SolveError`] when the discount is not in [0, 1] or the iterations are more than
    /// the sweep cap ([`crate::Limits::sweep_cap`]).
    pub fn solve(&self, options: &SolveOptions) -> Result<Solved, SolveError> {
        self.solve_observed(options, None)
    }

    /// As [`Loaded::solve`], recording the sweeps done in `progress` as they are made
    /// (for a progress bar drawn by another thread).
    ///
    /// # Errors
    /// As [`Loaded::solve`].
    #[doc(hidden)]
    pub fn solve_observed(
        &self,
        options: &SolveOptions,
        progress: Option<&SweepProgress>,
    ) -> Result<Solved, SolveError> {
        let discount = options.discount.unwrap_or(self.mdp.discount);
        if !(0.0..=1.0).contains(&discount) {
            return Err(SolveError::Discount(discount));
        }
        if let Some(t) = options.tolerance.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(SolveError::Tolerance(t));
        }
        let sweeps = self.sweeps(options)?;
        Ok(self.solve_within_limits(discount, sweeps, progress))
    }

    /// The stopping rule of `options` within the limits: the sweep cap (in updates for a
    /// method that counts them, the cap times the states and CS188's idle slot).
    fn sweeps(&self, options: &SolveOptions) -> Result<Sweeps, SolveError> {
        let n_states = self.mdp.n_states;
        let updates = options.method.counts_updates(options.iterations.is_some());
        let mut cap = self.limits.sweep_cap(n_states);
        if updates {
            cap = cap.saturating_mul(n_states as u64 + 1);
        }
        let sweeps = match options.iterations {
            Some(k) if k > cap => {
                return Err(SolveError::Iterations {
                    iterations: k,
                    cap,
                    states: n_states,
                    by_work: self.limits.sweeps_capped_by_work(n_states),
                    updates,
                });
            }
            Some(k) => Sweeps {
                theta: options.tolerance.unwrap_or(plan::CS188_THETA),
                ..Sweeps::exactly(k)
            },
            None => Sweeps {
                max_sweeps: self.limits.sweep_cap(n_states),
                tolerance: options.tolerance.unwrap_or(plan::DEFAULT_TOLERANCE),
                ..Sweeps::default()
            },
        };
        Ok(sweeps.with_method(options.method))
    }

    /// The optimum of a report: the scenario's discount (checked when it loaded), to
    /// tolerance.
    pub(super) fn optimum(&self) -> Solved {
        let sweeps = Sweeps {
            max_sweeps: self.limits.sweep_cap(self.mdp.n_states),
            ..Sweeps::default()
        };
        self.solve_within_limits(self.mdp.discount, sweeps, None)
    }

    /// Value iteration with `discount` and `sweeps`, and the evaluation of its policy.
    fn solve_within_limits(
        &self,
        discount: f64,
        sweeps: Sweeps,
        progress: Option<&SweepProgress>,
    ) -> Solved {
        let mdp = &self.mdp;
        let cap = self.limits.sweep_cap(mdp.n_states);
        let exactly = sweeps.tolerance <= 0.0;
        let solution = plan::value_iteration_with(mdp, discount, sweeps, progress);
        if let Some(p) = progress {
            p.swept.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        let policy = Policy::Deterministic(&solution.policy);
        let evaluation = plan::evaluate_within(mdp, discount, policy, self.limits.max_state_sweeps);
        let mut warnings = Vec::new();
        // Only a solve to tolerance can run out of sweeps; one that diverged would not
        // converge with more of them.
        // Prioritized sweeping's cap is in updates, `cap` sweeps' worth of them.
        let sweeps_made = if solution.updates {
            solution.iterations / mdp.n_states.max(1) as u64
        } else {
            solution.iterations
        };
        let cut_short = !solution.converged && !solution.diverged && sweeps_made >= cap;
        if !exactly && cut_short {
            warnings.push(RunWarning::SweepBudget {
                sweeps: sweeps_made,
                by_work: self.limits.sweeps_capped_by_work(mdp.n_states),
            });
        }
        if !exactly && solution.underflow {
            warnings.push(RunWarning::Underflow);
        }
        if !evaluation.converged {
            warnings.push(RunWarning::Evaluation { learner: None });
        }
        Solved {
            solution,
            evaluation,
            warnings,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Method, SolveError, SolveOptions};
    use crate::learn::Parallelism;
    use crate::report::TrainOptions;
    use crate::{Limits, Loaded};

    fn corridor(limits: Limits) -> Loaded {
        let source = "grid {\n  S..G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n\
                      discount 0.9\nlearner q {\n  algorithm q-learning\n  episodes 3\n}\n";
        crate::load_str(source, "corridor.rlgrid", limits).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_report_takes_its_optimum_from_the_default_solve() {
        let loaded = corridor(Limits::default());
        let solved = loaded.solve(&SolveOptions::default()).unwrap();
        let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
        assert_eq!(training.optimal.v, solved.solution.v);
        assert_eq!(training.optimal.iterations, solved.solution.iterations);
        assert_eq!(
            training.optimal_evaluation.expected_return,
            solved.evaluation.expected_return
        );
        // V(S) = 0.9^2: the goal's reward two steps after the first move.
        assert!(
            (solved.solution.v[0] - 0.81).abs() < 1e-9,
            "{:?}",
            solved.solution.v
        );
    }

    #[test]
    fn options_change_the_discount_and_the_sweeps() {
        let loaded = corridor(Limits::default());
        let options = SolveOptions {
            discount: Some(0.5),
            iterations: Some(1),
            ..SolveOptions::default()
        };
        let solved = loaded.solve(&options).unwrap();
        assert_eq!(solved.solution.iterations, 1);
        // After one sweep only the cell next to the goal has a value: its reward.
        assert_eq!(solved.solution.v[..3], [0.0, 0.0, 1.0]);
        let options = SolveOptions {
            discount: Some(0.5),
            iterations: None,
            ..SolveOptions::default()
        };
        let v = loaded.solve(&options).unwrap().solution.v;
        assert!((v[0] - 0.25).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn options_outside_the_limits_are_errors_not_panics() {
        let loaded = corridor(Limits::default());
        for discount in [1.5, -0.1, f64::NAN] {
            let options = SolveOptions {
                discount: Some(discount),
                iterations: None,
                ..SolveOptions::default()
            };
            let e = loaded.solve(&options).unwrap_err();
            assert!(matches!(e, SolveError::Discount(d) if d.to_bits() == discount.to_bits()));
        }
        for tolerance in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let options = SolveOptions {
                tolerance: Some(tolerance),
                ..SolveOptions::default()
            };
            let e = loaded.solve(&options).unwrap_err();
            assert!(matches!(e, SolveError::Tolerance(t) if t.to_bits() == tolerance.to_bits()));
        }
        let loaded = corridor(Limits {
            max_sweeps: 10,
            ..Limits::default()
        });
        let options = SolveOptions {
            discount: None,
            iterations: Some(11),
            ..SolveOptions::default()
        };
        assert_eq!(
            loaded.solve(&options).unwrap_err().to_string(),
            "`--iterations 11` is more than the limit of 10 sweeps on 4 states; raise it with `--max-sweeps`"
        );
        // In-place counts single updates: the cap is 10 sweeps of 4 states and the idle slot.
        let in_place = |k| SolveOptions {
            iterations: Some(k),
            method: Method::InPlace,
            ..SolveOptions::default()
        };
        assert_eq!(loaded.solve(&in_place(50)).unwrap().solution.iterations, 50);
        assert_eq!(
            loaded.solve(&in_place(51)).unwrap_err().to_string(),
            "`--iterations 51` is more than the limit of 50 updates on 4 states; raise it with `--max-sweeps`"
        );
    }
}
