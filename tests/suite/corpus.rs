//! The corpus: small `.rlgrid` files under `tests/corpus/`, one per language feature
//! (`ok_*`), per diagnostic (`err_*`) and per lint (`warn_*`).
//!
//! Each file's outcome is asserted from its prefix before it is snapshotted, so accepting
//! a snapshot cannot turn an expected failure into a success: `ok_` loads without
//! warnings, `warn_` loads with warnings, `err_` fails with errors. The snapshot of an
//! `ok_` file is a stable text summary of the checked scenario (numbers rounded to six
//! decimals, never `f64` Debug); of a `warn_` or `err_` file, the rendered diagnostics
//! (`Style::Plain`: no colour, fixed width).
//!
//! Also here: the outcome tables of every shipped scenario and every `ok_` file are
//! distributions over cells of the grid, and a 1000 x 1000 grid loads.

use std::fmt::Write as _;
use std::path::Path;

use rlscript::internal::diagnostic::Style;
use rlscript::internal::model::Mdp;
use rlscript::internal::render::terminal::visible;
use rlscript::internal::scenario::{
    Algorithm, EntryReward, Exploration, InitialValues, PredictMethod, Reward, Schedule, StepSize,
    StopRule, TargetPolicy, TileKind, Visit,
};
use rlscript::{Limits, LoadError, Loaded, Scenario};

/// Load a corpus file by its path relative to the crate, which is also the name the
/// diagnostics carry (never an absolute path).
fn load(path: &Path) -> (String, Result<Loaded, LoadError>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let relative = path.strip_prefix(root).unwrap_or(path).to_path_buf();
    let name = relative.display().to_string().replace('\\', "/");
    // `load_path` and not `load_str`: one file of the corpus is not valid UTF-8.
    let result =
        rlscript::load_path(&root.join(&relative), Limits::default()).map_err(|e| match e {
            LoadError::Invalid(mut d) => {
                d.file_name.clone_from(&name);
                LoadError::Invalid(d)
            }
            other => other,
        });
    (name, result)
}

#[test]
fn corpus() {
    insta::glob!("../corpus", "*.rlgrid", |path| {
        let (name, result) = load(path);
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let snapshot = if stem.starts_with("ok_") {
            let loaded = result.unwrap_or_else(|e| panic!("{name} should load:\n{e}"));
            assert!(
                loaded.warnings.items.is_empty(),
                "{name} should load without warnings:\n{}",
                loaded.warnings.render(Style::Plain)
            );
            check_outcomes(&name, &loaded.mdp);
            summary(&loaded.scenario, &loaded.mdp)
        } else if stem.starts_with("warn_") {
            let mut loaded = result.unwrap_or_else(|e| panic!("{name} should load:\n{e}"));
            assert!(
                !loaded.warnings.items.is_empty() && !loaded.warnings.has_errors(),
                "{name} should load with warnings"
            );
            loaded.warnings.file_name.clone_from(&name);
            loaded.warnings.render(Style::Plain)
        } else if stem.starts_with("err_") {
            match result {
                Ok(_) => panic!("{name} should fail to load"),
                Err(LoadError::Invalid(d)) => {
                    assert!(d.has_errors(), "{name} should have errors");
                    d.render(Style::Plain)
                }
                Err(e) => panic!("{name}: {e}"),
            }
        } else {
            panic!("{name}: a corpus file is named ok_*, warn_* or err_*");
        };
        insta::assert_snapshot!(snapshot);
    });
}

/// Every outcome list is a distribution (sums to 1 within 1e-12, cumulative ends at 1)
/// over cells inside the grid that are not walls; walls and terminals have none.
fn check_outcomes(name: &str, mdp: &Mdp) {
    assert_eq!(
        mdp.n_states,
        mdp.rows * mdp.cols,
        "{name}: one state per cell"
    );
    for s in 0..mdp.n_states {
        for a in 0..mdp.n_actions {
            let outcomes = mdp.outcomes(s, a);
            if !mdp.is_allowed(s, a) {
                assert!(
                    outcomes.is_empty(),
                    "{name}: {s}/{a} not allowed but has outcomes"
                );
                continue;
            }
            assert!(!mdp.wall[s] && !mdp.terminal[s], "{name}: acting in {s}");
            let total: f64 = outcomes.iter().map(|o| o.prob).sum();
            assert!(
                (total - 1.0).abs() <= 1e-12,
                "{name}: {s}/{a} sums to {total}"
            );
            assert!(
                outcomes.last().is_some_and(|o| o.cum == 1.0),
                "{name}: {s}/{a} cum"
            );
            for o in outcomes {
                let next = o.next as usize;
                assert!(next < mdp.n_states, "{name}: {s}/{a} leaves the grid");
                assert!(!mdp.wall[next], "{name}: {s}/{a} enters the wall {next}");
                assert!(o.prob > 0.0 && o.reward.is_finite(), "{name}: {s}/{a}");
            }
        }
    }
    let start: f64 = mdp.initial.iter().map(|&(_, p)| p).sum();
    assert!(
        (start - 1.0).abs() <= 1e-12,
        "{name}: start sums to {start}"
    );
}

#[test]
fn shipped_scenarios_are_distributions() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rlgrid"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "the shipped scenarios are missing");
    for path in files {
        let (name, result) = load(&path);
        let loaded = result.unwrap_or_else(|e| panic!("{name} should load:\n{e}"));
        check_outcomes(&name, &loaded.mdp);
    }
}

#[test]
fn a_million_cells_load() {
    let n = 1000;
    let mut source = String::from("grid {\n");
    for r in 0..n {
        let mut row = vec!['.'; n];
        if r == 0 {
            row[0] = 'S';
        }
        if r == n - 1 {
            row[n - 1] = 'G';
        }
        source.extend(row);
        source.push('\n');
    }
    source.push_str("}\ntiles {\n  . floor\n  S start\n  G goal\n}\nstep reward -1\n");
    let loaded = rlscript::load_str(&source, "big.rlgrid", Limits::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((loaded.scenario.rows, loaded.scenario.cols), (n, n));
    assert_eq!(loaded.mdp.n_states, n * n);
    assert!(loaded.warnings.items.is_empty());
    // Spot checks: the corner moves and the goal.
    let up = 0;
    assert_eq!(loaded.mdp.outcomes(0, up).get(0).unwrap().next, 0);
    assert!(loaded.mdp.terminal[n * n - 1]);
}

// ---------------------------------------------------------------------------------------
// The summary of a checked scenario.

/// A number rounded to six decimals, trailing zeros dropped.
fn num(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn reward(r: &Reward) -> String {
    match r {
        Reward::Constant(v) => num(*v),
        Reward::Normal { mean, sd } => format!("normal({}, {})", num(*mean), num(*sd)),
        Reward::Choice(items) => format!(
            "choice({})",
            items
                .iter()
                .map(|(v, p)| format!("{} with {}", num(*v), num(*p)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn kind(k: &TileKind) -> String {
    match k {
        TileKind::Floor => "floor".into(),
        TileKind::Start => "start".into(),
        TileKind::Wall => "wall".into(),
        TileKind::Goal => "goal".into(),
        TileKind::Hole => "hole".into(),
        TileKind::Cliff => "cliff".into(),
        TileKind::Teleport { to, reward: r } => {
            format!("teleport to ({}, {}) paying {}", to.row, to.col, reward(r))
        }
        TileKind::Exit { reward: r, success } => {
            format!(
                "exit paying {}{}",
                reward(r),
                if *success { " (success)" } else { "" }
            )
        }
    }
}

fn schedule(s: &Schedule) -> String {
    match s {
        Schedule::Constant(v) => num(*v),
        Schedule::Linear { from, to, episodes } => {
            format!(
                "linear {} to {} over {episodes} episodes",
                num(*from),
                num(*to)
            )
        }
        Schedule::Exponential { from, rate, floor } => format!(
            "exponential {} decay {} floor {}",
            num(*from),
            num(*rate),
            if *floor > 0.0 && *floor < 1e-300 {
                "min-positive".to_owned()
            } else {
                num(*floor)
            }
        ),
    }
}

fn algorithm(a: &Algorithm) -> String {
    match a {
        Algorithm::MonteCarlo {
            visit: Visit::First,
        } => "monte-carlo first-visit".into(),
        Algorithm::MonteCarlo {
            visit: Visit::Every,
        } => "monte-carlo every-visit".into(),
        Algorithm::Reinforce { baseline: true } => "reinforce with baseline".into(),
        Algorithm::NStepSarsa { steps } | Algorithm::NStepExpectedSarsa { steps } => {
            format!("{}, steps {steps}", a.name())
        }
        Algorithm::SarsaLambda { lambda, traces } | Algorithm::WatkinsQ { lambda, traces } => {
            format!("{}, lambda {}, traces {traces:?}", a.name(), num(*lambda))
        }
        Algorithm::DynaQ { planning } => format!("dyna-q, planning steps {planning}"),
        Algorithm::DynaQPlus { planning, kappa } => {
            format!(
                "dyna-q-plus, planning steps {planning}, kappa {}",
                num(*kappa)
            )
        }
        Algorithm::PrioritizedSweeping { planning, theta } => format!(
            "prioritized-sweeping, planning steps {planning}, theta {}",
            num(*theta)
        ),
        other => other.name().into(),
    }
}

fn summary(sc: &Scenario, mdp: &Mdp) -> String {
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, "scenario: {}", visible(&sc.name));
    if let Some(d) = &sc.description {
        let _ = writeln!(w, "description: {}", visible(d));
    }
    let _ = writeln!(w, "grid: {} x {}", sc.rows, sc.cols);
    for r in 0..sc.rows.min(12) {
        let row: Vec<&str> = (0..sc.cols.min(16))
            .map(|c| sc.tiles[sc.cells[r * sc.cols + c]].symbol.as_str())
            .map(|s| if s == " " { "␣" } else { s })
            .collect();
        let _ = writeln!(w, "  {}", row.join(" "));
    }
    let _ = writeln!(w, "tiles:");
    for t in &sc.tiles {
        let entry = match &t.entry {
            EntryReward::Step => String::new(),
            EntryReward::Instead(r) => format!(", landing pays {}", reward(r)),
            EntryReward::PlusStep(r) => format!(", landing pays step + {}", reward(r)),
        };
        let _ = writeln!(w, "  {:?} {}{entry}", t.symbol, kind(&t.kind));
    }
    let start: Vec<String> = sc
        .start
        .0
        .iter()
        .map(|(c, p)| format!("({}, {}) {}", c.row, c.col, num(*p)))
        .collect();
    let _ = writeln!(w, "start: {}", start.join(", "));
    let actions: Vec<&str> = sc.actions.iter().map(|a| a.name()).collect();
    let _ = writeln!(w, "actions: {}", actions.join(" "));
    let _ = writeln!(w, "step reward: {}", reward(&sc.step_reward));
    if let Some(b) = &sc.bump_reward {
        let _ = writeln!(w, "bump reward: {}", reward(b));
    }
    let d = &sc.dynamics;
    let slips: Vec<String> = d
        .slips
        .iter()
        .map(|(s, p)| format!("{} {}", format!("{s:?}").to_lowercase(), num(*p)))
        .collect();
    let _ = writeln!(
        w,
        "dynamics: {} [{}]",
        rlscript::internal::render::show::declared(d),
        slips.join(", ")
    );
    if d.stay_probability > 0.0 {
        let _ = writeln!(w, "stay probability: {}", num(d.stay_probability));
    }
    if let Some(wind) = &d.wind {
        for (what, per) in [("column", &wind.per_column), ("row", &wind.per_row)] {
            if let Some((dir, strengths)) = per {
                let s: Vec<String> = strengths.iter().map(ToString::to_string).collect();
                let _ = writeln!(w, "wind {} per {what}: {}", dir.name(), s.join(" "));
            }
        }
        if wind.stochastic {
            let _ = writeln!(w, "wind is stochastic");
        }
    }
    let _ = writeln!(w, "discount: {}", num(sc.discount));
    if let Some(limit) = sc.episode_limit {
        let _ = writeln!(w, "episode limit: {limit} steps");
    }
    // Only when declared, so that the summaries of the other files stay as they were.
    let windows = sc.sweep_windows;
    if windows.declared() {
        let k = |k: Option<usize>, default: &str| {
            k.map_or_else(|| default.to_owned(), |k| k.to_string())
        };
        let _ = writeln!(
            w,
            "sweep windows: first {}, last {}",
            k(windows.first, "(default)"),
            k(windows.last, "(default: half)")
        );
    }
    for l in &sc.learners {
        let _ = writeln!(w, "learner {}:", l.name);
        let _ = writeln!(w, "  algorithm: {}", algorithm(&l.algorithm));
        let exploration = match &l.exploration {
            Exploration::Greedy => "greedy".to_owned(),
            Exploration::Uniform => "uniform".to_owned(),
            Exploration::EpsilonGreedy(s) => format!("epsilon-greedy {}", schedule(s)),
            Exploration::Softmax(s) => format!("softmax temperature {}", schedule(s)),
            Exploration::Ucb(s) => format!("ucb {}", schedule(s)),
            Exploration::Optimistic { reward, tries } => {
                format!("optimistic {} until {tries} tries", num(*reward))
            }
        };
        match &l.prediction {
            Some(p) => {
                let method = match p.method {
                    PredictMethod::Td { steps } => format!("{steps}-step td"),
                    PredictMethod::TdLambda { lambda, traces } => {
                        format!("td(λ {}, {traces:?} traces)", num(lambda))
                    }
                    PredictMethod::MonteCarlo { visit } => format!("monte-carlo {visit:?}"),
                };
                let target = match &p.target {
                    TargetPolicy::Random => "random".to_owned(),
                    TargetPolicy::Optimal => "optimal".to_owned(),
                    // Per state, the index of its drawn action (`-` for any or no choice).
                    TargetPolicy::Declared { name, actions } => {
                        let cells: Vec<String> = actions
                            .iter()
                            .map(|a| a.map_or_else(|| "-".to_owned(), |a| a.to_string()))
                            .collect();
                        format!("`{name}` [{}]", cells.join(" "))
                    }
                };
                let soft = num(p.epsilon_soft);
                let _ = writeln!(w, "  predicts: {target}, epsilon-soft {soft}, by {method}");
            }
            None => {
                let _ = writeln!(w, "  exploration: {exploration}");
            }
        }
        let step = match &l.step_size {
            StepSize::SampleAverage => "1/N".to_owned(),
            StepSize::Count { a, b } => format!("{}/({} + N)", num(*a), num(*b)),
            StepSize::Power(omega) => format!("1/N^{}", num(*omega)),
            StepSize::Schedule(s) => schedule(s),
        };
        let _ = writeln!(w, "  step size: {step}");
        if matches!(
            l.algorithm,
            Algorithm::Reinforce { .. } | Algorithm::ActorCritic
        ) {
            let _ = writeln!(w, "  policy step size: {}", schedule(&l.policy_step_size));
        }
        if let Some(g) = l.own_discount {
            let _ = writeln!(w, "  discount: {}", num(g));
        }
        let initial = match l.initial {
            InitialValues::Constant(v) => num(v),
            InitialValues::Uniform { low, high } => format!("uniform {} {}", num(low), num(high)),
        };
        let _ = writeln!(w, "  initial values: {initial}");
        let stop = match &l.stop {
            StopRule::Episodes => "after the episodes".to_owned(),
            StopRule::Steps(n) => format!("after {n} steps"),
            StopRule::Converged {
                tolerance,
                episodes,
            } => {
                format!(
                    "converged within {} for {episodes} episodes",
                    num(*tolerance)
                )
            }
            StopRule::GoodEnough { level, every } => {
                format!(
                    "success probability {} (checked every {every} episodes)",
                    num(*level)
                )
            }
        };
        let _ = writeln!(
            w,
            "  episodes: {}, runs: {}, seed: {}, stop: {stop}",
            l.max_episodes, l.runs, l.seed
        );
    }
    let _ = writeln!(w, "expectations: {}", sc.expectations.len());
    for e in &sc.expectations {
        let _ = writeln!(
            w,
            "  {}",
            e.text.lines().next().unwrap_or_default().trim_end()
        );
    }
    let _ = writeln!(
        w,
        "model: {} states, {} actions, {} outcomes, {} stochastic rewards",
        mdp.n_states,
        mdp.n_actions,
        mdp.outcomes.len(),
        mdp.reward_dists.len()
    );
    out
}

/// The optimum of a report: the scenario's discount, to tolerance.
fn optimum(loaded: &Loaded) -> rlscript::internal::report::Solved {
    let options = rlscript::internal::report::SolveOptions::default();
    loaded.solve(&options).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn an_undiscounted_loop_that_pays_is_reported_unbounded_not_swept_forever() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/warn_unbounded_return.rlgrid");
    let (_, result) = load(&path);
    let loaded = result.unwrap_or_else(|e| panic!("{e}"));
    assert!(
        loaded
            .warnings
            .items
            .iter()
            .any(|d| d.code == "rlgrid::lint::unbounded_return")
    );
    let solution = optimum(&loaded).solution;
    assert!(solution.diverged && solution.converged);
    assert_eq!(&solution.v[..2], &[f64::INFINITY; 2]);
    assert_eq!(
        solution.iterations, 1,
        "the unbounded states are found before sweeping"
    );
    // A loop that pays only on average (+3 then -1) is found from the structure too.
    let source =
        "grid {\n  SA\n}\ntiles {\n  S start\n  A floor reward 3\n}\nstep reward -1\ndiscount 1\n";
    let loaded = rlscript::load_str(source, "average.rlgrid", Limits::default()).unwrap();
    let solution = optimum(&loaded).solution;
    assert!(solution.diverged);
    assert_eq!(solution.v, vec![f64::INFINITY; 2]);
}

/// The AIMA and CS188 worlds with a living reward that pays at discount 1: their
/// expectations hold (the optimum keeps away from the exits), and the optimum's
/// report shows `+inf`, never 0.
#[test]
fn paying_living_rewards_keep_away_from_the_exits() {
    for name in [
        "warn_unbounded_aima_living_reward",
        "warn_unbounded_cs188_living_reward",
    ] {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/corpus/{name}.rlgrid"));
        let (file, result) = load(&path);
        let loaded = result.unwrap_or_else(|e| panic!("{e}"));
        let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
            rlscript::internal::learn::Parallelism::Auto,
        ));
        assert!(report.passed(), "{name}: {:?}", report.expectations);
        let optimum = optimum(&loaded);
        let source = std::fs::read_to_string(&path).unwrap();
        let text = rlscript::internal::render::text::solve_report(
            &loaded.scenario,
            &loaded.mdp,
            &file,
            &optimum.solution,
            &optimum.evaluation,
        );
        assert!(text.contains("+inf") && !text.contains(" 0.00 "), "{text}");
        insta::assert_snapshot!(name, text);
        // Values, returns and gaps of an unbounded optimum have no value: the claims fail.
        let failing = format!(
            "{source}expect optimal value at (2, 0) > -1e9\nexpect optimal expected return > 0\n\
             learner q {{\n  algorithm q-learning\n  episodes 5\n  runs 1\n}}\n\
             expect q gap to optimum < 1e9\n"
        );
        let loaded = rlscript::load_str(&failing, &file, Limits::default()).unwrap();
        let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
            rlscript::internal::learn::Parallelism::Auto,
        ));
        let last = &report.expectations[report.expectations.len() - 3..];
        for r in last {
            assert!(!r.passed);
            assert!(
                matches!(r.observed, rlscript::internal::expect::Observed::Undefined(why) if why.contains("unbounded")),
                "{:?}",
                r.observed
            );
        }
    }
}
