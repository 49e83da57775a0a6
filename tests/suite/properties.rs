//! Property tests (proptest) on random valid scenarios written as `.rlgrid` text.
//!
//! - The model: every outcome list is a distribution over cells of the grid that are
//!   not walls; the start distribution sums to 1.
//! - Planning: value iteration's result satisfies the Bellman equation within its
//!   tolerance; exact policy evaluation agrees with the mean return of sampled episodes
//!   within a confidence bound.
//! - Training: the same seed gives the same result on 1 thread, on 3 and on rayon's
//!   global pool (`Parallelism::Auto`).
//! - Expectations on learners of several runs: a claim that holds `in at least 100% of
//!   runs` holds without the suffix too (metric claims at the runs' own extremes, where
//!   rounding of the mean would show; policy, path and action claims).
//! - `--update`: on files with comments, odd blanks and CRLF line ends, only the snapshot
//!   bodies change, and the result loads and holds (how the file is written: `files`).
//!
//! Case counts are set so that the file runs in seconds in a debug build (CI runs it
//! with the other tests); failures are not persisted, proptest prints the minimal case.

use std::fmt::Write as _;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rlscript::internal::learn::Parallelism;
use rlscript::internal::model::Mdp;
use rlscript::internal::plan::{self, Policy, Sweeps};
use rlscript::{Limits, Loaded};

/// A random grid as text: `rows` lines of `.`, `#`, `H`, `G`, with one `S` and one `G`
/// that are never overwritten.
fn grid_text() -> impl Strategy<Value = Vec<String>> {
    (2usize..6, 2usize..6).prop_flat_map(|(rows, cols)| {
        let cell = prop_oneof![6 => Just('.'), 2 => Just('#'), 1 => Just('H'), 1 => Just('G')];
        (
            proptest::collection::vec(proptest::collection::vec(cell, cols), rows),
            0..rows * cols,
        )
            .prop_map(move |(mut cells, start)| {
                let (sr, sc) = (start / cols, start % cols);
                cells[sr][sc] = 'S';
                // A goal somewhere else, so that some episodes end.
                let goal = (start + 1) % (rows * cols);
                cells[goal / cols][goal % cols] = 'G';
                cells.into_iter().map(|r| r.into_iter().collect()).collect()
            })
    })
}

/// A `dynamics` statement (and maybe a `stay probability`), all valid.
fn dynamics_text() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::from("dynamics deterministic")),
        (0u32..=10).prop_map(|p| format!("dynamics noise {}", f64::from(p) / 10.0)),
        Just(String::from("dynamics slippery")),
        (1u32..=10).prop_map(|p| format!("dynamics slippery success rate {}", f64::from(p) / 10.0)),
        (0u32..=4, 0u32..=4, 0u32..=2).prop_map(|(l, r, b)| {
            let f = 10 - l - r - b;
            format!(
                "dynamics forward {} left {} right {} back {}",
                f64::from(f) / 10.0,
                f64::from(l) / 10.0,
                f64::from(r) / 10.0,
                f64::from(b) / 10.0
            )
        }),
        (0u32..=5).prop_map(|p| format!(
            "dynamics noise 0.2\nstay probability {}",
            f64::from(p) / 10.0
        )),
    ]
}

/// A random valid scenario with discount `discount`.
fn scenario_text(discount: &'static str) -> impl Strategy<Value = String> {
    (grid_text(), dynamics_text(), -3i32..=0, any::<bool>()).prop_map(
        move |(rows, dynamics, step, kings)| {
            let mut s = String::from("grid {\n");
            for r in &rows {
                let _ = writeln!(s, "  {r}");
            }
            s.push_str(
                "}\ntiles {\n  . floor\n  \"#\" wall\n  S start\n  H hole\n  G goal reward 10\n}\n",
            );
            let _ = writeln!(s, "step reward {step}");
            if kings {
                s.push_str("actions king\n");
            }
            let _ = writeln!(s, "{dynamics}\ndiscount {discount}");
            s
        },
    )
}

fn load(source: &str) -> Loaded {
    rlscript::load_str(source, "random.rlgrid", Limits::default())
        .unwrap_or_else(|e| panic!("a generated file should load:\n{source}\n{e}"))
}

fn check_distributions(mdp: &Mdp) -> Result<(), TestCaseError> {
    for s in 0..mdp.n_states {
        for a in 0..mdp.n_actions {
            let outcomes = mdp.outcomes(s, a);
            if !mdp.is_allowed(s, a) {
                prop_assert!(outcomes.is_empty());
                continue;
            }
            let total: f64 = outcomes.iter().map(|o| o.prob).sum();
            prop_assert!((total - 1.0).abs() <= 1e-12, "{s}/{a} sums to {total}");
            for o in outcomes {
                let next = o.next as usize;
                prop_assert!(next < mdp.rows * mdp.cols, "{s}/{a} leaves the grid");
                prop_assert!(!mdp.wall[next], "{s}/{a} enters a wall");
                prop_assert!(o.prob > 0.0 && o.reward.is_finite());
            }
        }
    }
    let start: f64 = mdp.initial.iter().map(|&(_, p)| p).sum();
    prop_assert!((start - 1.0).abs() <= 1e-12);
    Ok(())
}

/// One sampled episode's discounted return under `policy`, cut at `cap` steps.
fn sample_return(
    mdp: &Mdp,
    policy: &[Option<usize>],
    discount: f64,
    cap: usize,
    rng: &mut impl Rng,
) -> f64 {
    let pick = |rng: &mut dyn FnMut() -> f64, items: &mut dyn Iterator<Item = (f64, usize)>| {
        let u = rng();
        let mut last = 0;
        let mut acc = 0.0;
        for (p, i) in items {
            acc += p;
            last = i;
            if u < acc {
                return i;
            }
        }
        last
    };
    let mut draw = || rng.random::<f64>();
    let mut s = pick(&mut draw, &mut mdp.initial.iter().map(|&(s, p)| (p, s)));
    let (mut total, mut weight) = (0.0, 1.0);
    for _ in 0..cap {
        let Some(a) = policy[s] else { break };
        let outcomes = mdp.outcomes(s, a);
        let i = pick(
            &mut draw,
            &mut outcomes.iter().enumerate().map(|(i, o)| (o.prob, i)),
        );
        let o = outcomes.get(i).unwrap();
        total += weight * o.reward;
        weight *= discount;
        if o.terminated {
            break;
        }
        s = o.next as usize;
    }
    total
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn outcomes_are_distributions_over_open_cells(source in scenario_text("0.9")) {
        let loaded = load(&source);
        check_distributions(&loaded.mdp)?;
    }

    #[test]
    fn value_iteration_satisfies_the_bellman_equation(source in scenario_text("0.9")) {
        let mdp = load(&source).mdp;
        let solution = plan::value_iteration(&mdp, 0.9, Sweeps::default());
        prop_assert!(solution.converged);
        for s in 0..mdp.n_states {
            let backed_up = (0..mdp.n_actions)
                .filter(|&a| mdp.is_allowed(s, a))
                .map(|a| {
                    mdp.outcomes(s, a)
                        .iter()
                        .map(|o| {
                            let future = if o.terminated { 0.0 } else { 0.9 * solution.v[o.next as usize] };
                            o.prob * (o.reward + future)
                        })
                        .sum::<f64>()
                })
                .fold(None, |best: Option<f64>, q| Some(best.map_or(q, |b| b.max(q))));
            let expected = backed_up.unwrap_or(0.0);
            // A sweep change below 1e-10 bounds the residual by 1e-10 / (1 - 0.9) and more.
            prop_assert!(
                (solution.v[s] - expected).abs() <= 1e-8,
                "state {s}: V = {}, backed up {expected}", solution.v[s]
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn exact_evaluation_agrees_with_sampled_episodes(source in scenario_text("0.9"), seed in any::<u64>()) {
        let mdp = load(&source).mdp;
        let solution = plan::value_iteration(&mdp, 0.9, Sweeps::default());
        let exact = plan::evaluate(&mdp, 0.9, Policy::Deterministic(&solution.policy));
        let expected = exact.expected_return.expect("discounted returns are finite");
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let n = 2000;
        // 0.9^400 is below 1e-18: the cut changes nothing measurable.
        let samples: Vec<f64> = (0..n)
            .map(|_| sample_return(&mdp, &solution.policy, 0.9, 400, &mut rng))
            .collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let sd = (samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        // Five standard errors: a false alarm about once in 3.5 million cases.
        let bound = 5.0 * sd / (n as f64).sqrt() + 1e-9;
        prop_assert!(
            (mean - expected).abs() <= bound,
            "exact {expected}, sampled {mean} ± {bound}"
        );
    }

    #[test]
    fn one_thread_and_three_give_the_same_result(source in scenario_text("0.9"), seed in 0u64..1000, algorithm in 0usize..4) {
        let algorithm = ["q-learning", "sarsa", "expected-sarsa", "monte-carlo"][algorithm];
        let source = format!(
            "{source}episode limit 50 steps\nlearner l {{\n  algorithm {algorithm}\n  exploration epsilon-greedy 0.2\n  episodes 30\n  runs 4\n  seed {seed}\n}}\n"
        );
        let loaded = load(&source);
        let learner = &loaded.scenario.learners[0];
        let serial = rlscript::internal::learn::train_with(&loaded.mdp, learner, Parallelism::Serial);
        // `Auto` is rayon's global pool, and what a build without `parallel` runs serially.
        for parallelism in [Parallelism::Threads(3), Parallelism::Auto] {
            let threads = rlscript::internal::learn::train_with(&loaded.mdp, learner, parallelism);
            prop_assert_eq!(serial.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), threads.mean_q.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(&serial.majority, &threads.majority);
            prop_assert_eq!(&serial.runs, &threads.runs);
            prop_assert_eq!(serial.mean_v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), threads.mean_v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(&serial.curves, &threads.curves);
            prop_assert_eq!(serial.total_steps, threads.total_steps);
        }
    }
}

/// Metric claims on learner `l` at the extremes of its runs' figures (`>= min`, `<= max`,
/// `== x` when every run has `x`), and policy, path and action claims.
fn claims_about_runs(
    loaded: &Loaded,
    report: &rlscript::internal::report::RunReport,
) -> Vec<String> {
    let lr = &report.training.learners[0];
    let start = loaded.scenario.start.0[0].0;
    let s = loaded.scenario.state_of(start);
    let window = |run: &rlscript::internal::learn::RunResult,
                  f: fn(&rlscript::internal::learn::Episode) -> f64| {
        let last = &run.episodes[run.episodes.len().saturating_sub(5)..];
        let n = last.len() as f64;
        Some(last.iter().map(f).sum::<f64>() / n)
    };
    let figures: Vec<(String, Vec<Option<f64>>)> = vec![
        (
            String::from("success probability"),
            lr.runs
                .iter()
                .map(|r| Some(r.evaluation.success_in_episode()))
                .collect(),
        ),
        (
            String::from("expected return"),
            lr.runs
                .iter()
                .map(|r| r.evaluation.return_in_episode())
                .collect(),
        ),
        (
            String::from("gap to optimum"),
            lr.runs.iter().map(|r| r.gap).collect(),
        ),
        (
            format!("value at ({}, {})", start.row, start.col),
            lr.result.runs.iter().map(|r| Some(r.v[s])).collect(),
        ),
        (
            String::from("mean return over last 5 episodes"),
            lr.result
                .runs
                .iter()
                .map(|r| window(r, |e| e.ret))
                .collect(),
        ),
        (
            String::from("mean length over last 5 episodes"),
            lr.result
                .runs
                .iter()
                .map(|r| window(r, |e| e.length as f64))
                .collect(),
        ),
    ];
    let mut claims = Vec::new();
    for (quantity, values) in figures {
        let Some(values) = values.into_iter().collect::<Option<Vec<f64>>>() else {
            continue;
        };
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        claims.push(format!("{quantity} >= {min}"));
        claims.push(format!("{quantity} <= {max}"));
        claims.push(format!("{quantity} > {}", min - 1.0));
        if min == max {
            claims.push(format!("{quantity} == {min}"));
        }
    }
    claims.extend(
        [
            "path reaches goal",
            "path length <= 6",
            "path avoids hole",
            "policy is optimal",
            "success probability >= optimal success probability",
        ]
        .map(String::from),
    );
    claims.push(format!("action at ({}, {}) is up", start.row, start.col));
    claims
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_claim_true_in_every_run_is_true_unquantified(
        source in scenario_text("0.9"),
        seed in 0u64..1000,
        algorithm in 0usize..4,
        runs in 2u32..5,
    ) {
        let algorithm = ["q-learning", "sarsa", "expected-sarsa", "monte-carlo"][algorithm];
        let source = format!(
            "{source}episode limit 30 steps\nlearner l {{\n  algorithm {algorithm}\n  exploration epsilon-greedy 0.2\n  episodes 40\n  runs {runs}\n  seed {seed}\n}}\n"
        );
        let first = load(&source);
        let report = first.run(&rlscript::internal::report::TrainOptions::new(Parallelism::Auto));
        let claims = claims_about_runs(&first, &report);
        let mut with = source.clone();
        for claim in &claims {
            let _ = writeln!(with, "expect l {claim} in at least 100% of runs\nexpect l {claim}");
        }
        let loaded = load(&with);
        let results = loaded.run(&rlscript::internal::report::TrainOptions::new(Parallelism::Auto)).expectations;
        prop_assert_eq!(results.len(), 2 * claims.len());
        let mut held = 0;
        for (claim, pair) in claims.iter().zip(results.chunks(2)) {
            if pair[0].passed {
                held += 1;
                prop_assert!(pair[1].passed, "`{}` holds in every run, not unquantified: {:?}", claim, pair[1].observed);
            }
        }
        // The `>= min` and `<= max` claims hold in every run by construction.
        prop_assert!(held >= 4, "only {} claims held in every run", held);
    }
}

/// Blanks, comments and line ends to put between statements.
fn decoration() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just(String::from("   ")),
        Just(String::from("\t")),
        Just(String::from("  # a comment, é ü 雪")),
        Just(String::from(" #")),
    ]
}

/// Blanks to put before a statement.
fn lead() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        Just(String::from("   ")),
        Just(String::from("\t ")),
    ]
}

/// A scenario whose statements carry random decoration, with one or two empty
/// `policy snapshot` bodies (one of them maybe `{ }` on one line), and its line ending.
fn snapshot_file() -> impl Strategy<Value = String> {
    (
        proptest::collection::vec(decoration(), 12),
        proptest::collection::vec(lead(), 3),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(d, l, crlf, one_line, two)| {
            let lines = [
                format!("scenario \"snap\"{}", d[0]),
                format!("{}grid {{{}", l[0], d[2]),
                String::from("  S..#"),
                String::from("  .#.G"),
                String::from("}"),
                format!("tiles {{{}", d[3]),
                format!("  . floor{}", d[4]),
                String::from("  \"#\" wall"),
                String::from("  S start"),
                format!("  G goal{}", d[5]),
                String::from("}"),
                d[6].clone(),
                format!("{}step reward -1{}", l[1], d[8]),
                format!("dynamics noise 0.2{}", d[9]),
                if one_line {
                    format!("{}expect optimal policy snapshot {{ }}{}", l[2], d[11])
                } else {
                    format!(
                        "{}expect optimal policy snapshot {{{}\n{}}}",
                        l[2], d[11], l[2]
                    )
                },
                if two {
                    String::from("expect optimal policy snapshot {\n}")
                } else {
                    String::new()
                },
                String::from("# the end"),
            ];
            let text = lines.join("\n") + "\n";
            if crlf {
                text.replace('\n', "\r\n")
            } else {
                text
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn update_changes_only_the_snapshot_bodies(source in snapshot_file()) {
        let loaded = load(&source);
        let report = loaded.run(&rlscript::internal::report::TrainOptions::new(Parallelism::Serial));
        let rewrites = rlscript::internal::update::plan(&source, &loaded, &report, &report.expectations);
        prop_assert!(!rewrites.is_empty(), "an empty snapshot never holds");
        let new = rlscript::internal::update::apply(&source, &rewrites);
        // Every byte outside the rewritten ranges is kept, in order.
        let mut sorted = rewrites.clone();
        sorted.sort_by_key(|r| r.range.start);
        let (mut old_at, mut new_at) = (0, 0);
        for r in &sorted {
            let kept = &source[old_at..r.range.start];
            prop_assert_eq!(&new[new_at..new_at + kept.len()], kept);
            new_at += kept.len();
            prop_assert_eq!(&new[new_at..new_at + r.text.len()], r.text.as_str());
            new_at += r.text.len();
            old_at = r.range.end;
            // The range is inside the body: it starts at the `{` line's end or just
            // after a one-line `{`, and ends at the closing `}`.
            let replaced = &source[r.range.clone()];
            prop_assert!(replaced.ends_with('}'), "{replaced:?}");
            let after_brace = source[..r.range.start].ends_with('{');
            prop_assert!(after_brace || replaced.starts_with(['\n', '\r']), "{:?}", replaced);
        }
        prop_assert_eq!(&new[new_at..], &source[old_at..]);
        // One kind of line end in, the same out.
        if source.contains("\r\n") {
            prop_assert_eq!(new.matches('\n').count(), new.matches("\r\n").count());
        } else {
            prop_assert!(!new.contains('\r'));
        }
        // The result loads, its snapshots hold, and a second update changes nothing.
        let again = load(&new);
        let report = again.run(&rlscript::internal::report::TrainOptions::new(Parallelism::Serial));
        prop_assert!(report.passed());
        prop_assert!(rlscript::internal::update::plan(&new, &again, &report, &report.expectations).is_empty());
    }
}
