//! rlscript's performance benchmarks: `cargo bench` (a plain harness, no criterion).
//!
//! 1. Q-learning and SARSA steps per second on FrozenLake 8x8 (slippery) and cliff
//!    walking, ε-greedy 0.1 with random tie-breaking, one thread;
//! 2. the same workloads in the hand-written loop of [`handwritten`], checked to compute
//!    the same Q table bit for bit, and the ratio rlscript / hand-written, by wall time and
//!    by instruction count (callgrind, when `valgrind` is installed);
//! 3. cliff walking, 100 runs x 500 episodes of each learner, one thread and all cores;
//! 4. value iteration to 1e-6 on a 1000 x 1000 grid (noise 0.2, γ 0.99): seconds, peak
//!    memory and model bytes per state-action pair;
//! 5. parse + check + compile of that grid;
//! 6. `rlscript run scenarios/cliff_walking.rlgrid` as a process;
//! 7. `rlscript solve` end to end on the slippery lake of [`sweep`] at 300 x 300, side
//!    by side with the hand-written value iteration of [`sweep`] doing the same sweeps;
//! 8. the same solve at 100², 200², 400², 800² and 1000² (time, sweeps, peak memory, time
//!    per state and sweep), and on the 1000 x 1000 open grid of 4, its in-place solve
//!    beside the hand-written in-place loop of [`sweep`] doing the same passes;
//! 9. Q-learning `runs 8` of 2000 episodes on that lake at 300 x 300, one thread and all
//!    cores, side by side with the hand-written loop running the same eight replicates
//!    one after another, checked to take the same episodes; and the hand-written loop
//!    stepping the eight in lockstep (issue #16's stretch target), checked bit for bit.
//!
//! Times are medians of several repetitions. Peak memory is the `VmHWM` line of
//! `/proc/self/status` read in a child process running just that measurement (Linux
//! only; elsewhere it is reported as unknown).
//!
//! Options (after `cargo bench --bench perf --`): `--quick` (fewer repetitions, no
//! benchmark 8), `--no-callgrind`, `--only WORKLOAD` (run one workload once, for
//! profilers; `--only solve`, `--only solve-scaling` and `--only lake-runs` run benchmarks
//! 7, 8 and 9).

mod handwritten;
mod sweep;

use std::hint::black_box;
use std::process::{Command, Stdio};
use std::time::Instant;

use handwritten::{BigLake, Cliff, FrozenLake, Trained};
use rlscript::internal::learn::{self, Parallelism, TrainResult};
use rlscript::internal::plan::{self, Sweeps};
use rlscript::{Limits, Loaded};

const MANIFEST: &str = env!("CARGO_MANIFEST_DIR");
const LAKE_SOURCE: &str = include_str!("../../scenarios/frozen_lake_8x8.rlgrid");
const CLIFF_SOURCE: &str = include_str!("../../scenarios/cliff_walking.rlgrid");
/// Episodes of one run in the steps-per-second workloads.
const EPISODES: usize = 20_000;
const SEED: u64 = 1;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Map {
    Lake,
    Cliff,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Algo {
    QLearning,
    Sarsa,
}

#[derive(Clone, Copy)]
struct Workload {
    map: Map,
    algo: Algo,
}

impl Workload {
    const ALL: [Workload; 4] = [
        Workload::new(Map::Lake, Algo::QLearning),
        Workload::new(Map::Lake, Algo::Sarsa),
        Workload::new(Map::Cliff, Algo::QLearning),
        Workload::new(Map::Cliff, Algo::Sarsa),
    ];

    const fn new(map: Map, algo: Algo) -> Workload {
        Workload { map, algo }
    }

    fn name(self) -> String {
        let map = match self.map {
            Map::Lake => "frozen-lake-8x8",
            Map::Cliff => "cliff",
        };
        let algo = match self.algo {
            Algo::QLearning => "q-learning",
            Algo::Sarsa => "sarsa",
        };
        format!("{map}/{algo}")
    }

    fn alpha(self) -> f64 {
        match self.map {
            Map::Lake => 0.1,
            Map::Cliff => 0.5,
        }
    }

    /// The shipped scenario's world with one learner of this workload.
    fn loaded(self, episodes: usize, runs: u32) -> Loaded {
        let source = match self.map {
            Map::Lake => LAKE_SOURCE,
            Map::Cliff => CLIFF_SOURCE,
        };
        let algo = match self.algo {
            Algo::QLearning => "q-learning",
            Algo::Sarsa => "sarsa",
        };
        let text = format!(
            "{}\n{}",
            world_of(source),
            learner_block(algo, algo, self.alpha(), episodes, runs)
        );
        load(&text)
    }

    fn rlscript(self, loaded: &Loaded) -> TrainResult {
        learn::train_with(
            &loaded.mdp,
            &loaded.scenario.learners[0],
            Parallelism::Serial,
        )
    }

    fn hand(self, episodes: usize) -> Trained {
        let (alpha, eps) = (self.alpha(), 0.1);
        match (self.map, self.algo) {
            (Map::Lake, Algo::QLearning) => {
                handwritten::train::<_, false>(&FrozenLake::new(), episodes, alpha, eps, SEED)
            }
            (Map::Lake, Algo::Sarsa) => {
                handwritten::train::<_, true>(&FrozenLake::new(), episodes, alpha, eps, SEED)
            }
            (Map::Cliff, Algo::QLearning) => {
                handwritten::train::<_, false>(&Cliff::new(), episodes, alpha, eps, SEED)
            }
            (Map::Cliff, Algo::Sarsa) => {
                handwritten::train::<_, true>(&Cliff::new(), episodes, alpha, eps, SEED)
            }
        }
    }
}

/// A scenario file without its learners and expectations.
fn world_of(source: &str) -> String {
    source
        .lines()
        .take_while(|l| !l.starts_with("learner "))
        .collect::<Vec<_>>()
        .join("\n")
}

fn learner_block(name: &str, algo: &str, alpha: f64, episodes: usize, runs: u32) -> String {
    format!(
        "learner {name} {{\n  algorithm {algo}\n  exploration epsilon-greedy 0.1\n  \
         step size {alpha}\n  initial values 0\n  episodes {episodes}\n  runs {runs}\n  \
         seed {SEED}\n}}\n"
    )
}

fn load(text: &str) -> Loaded {
    match rlscript::load_str(text, "bench.rlgrid", Limits::default()) {
        Ok(l) => l,
        Err(e) => panic!("benchmark scenario does not load: {e}"),
    }
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Kept out of line so callgrind can count just this (`--toggle-collect=*measured*`).
#[inline(never)]
fn measured<T>(f: impl FnOnce() -> T) -> T {
    f()
}

fn rate(steps: u64, seconds: f64) -> String {
    #[allow(clippy::cast_precision_loss)]
    let r = steps as f64 / seconds;
    format!("{:.1} M steps/s", r / 1e6)
}

struct Options {
    reps: usize,
    callgrind: bool,
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let value_of = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    if let Some(file) = value_of("--solve") {
        let method = value_of("--method").unwrap_or_else(|| "synchronous".to_owned());
        solve_in_process(&file, &method);
        return;
    }
    if let Some(what) = value_of("--child") {
        child(&what);
        return;
    }
    if let Some(name) = value_of("--only") {
        only(&name);
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let options = Options {
        reps: if quick { 3 } else { 9 },
        callgrind: !args.iter().any(|a| a == "--no-callgrind") && have_valgrind(),
    };
    describe_machine();
    steps_per_second(&options);
    cliff_runs(&options);
    large_grid();
    end_to_end(&options);
    solve_side_by_side(&options);
    if !quick {
        solve_scaling();
    }
    lake_runs(&options);
}

/// The lake of benchmark 9: its side, the runs and the episodes of each.
const BIG_LAKE: usize = 300;
const LAKE_RUNS: u32 = 8;
const LAKE_EPISODES: usize = 2000;

/// Benchmark 9: Q-learning `runs 8` on the 300 x 300 lake, rlscript on one thread and on
/// all cores against the hand-written loop's eight replicates in turn, and the
/// hand-written loop's eight in lockstep against the same in turn.
fn lake_runs(options: &Options) {
    let text = format!(
        "{}{}",
        sweep::lake_text(BIG_LAKE),
        learner_block("q", "q-learning", 0.1, LAKE_EPISODES, LAKE_RUNS)
    );
    let loaded = load(&text);
    let learner = &loaded.scenario.learners[0];
    let world = BigLake::new(BIG_LAKE);
    let ours = |p: Parallelism| learn::train_with(&loaded.mdp, learner, p);
    let hand = || -> Vec<Trained> {
        (0..LAKE_RUNS)
            .map(|i| {
                let params = (0.1, 0.1);
                handwritten::train_replicate::<_, false>(&world, LAKE_EPISODES, params, SEED, i)
            })
            .collect()
    };
    let serial = ours(Parallelism::Serial);
    let threads = ours(Parallelism::Auto);
    assert_eq!(
        serial.runs, threads.runs,
        "one thread and all cores disagree"
    );
    let by_hand = hand();
    for (run, h) in serial.runs.iter().zip(&by_hand) {
        let same = run.steps == h.steps
            && run.episodes.len() == h.returns.len()
            && run
                .episodes
                .iter()
                .zip(&h.returns)
                .all(|(e, r)| e.ret.to_bits() == r.to_bits());
        assert!(
            same,
            "lake runs: the hand-written loop and rlscript disagree"
        );
    }
    let lockstep =
        || handwritten::train_lockstep(&world, LAKE_EPISODES, (0.1, 0.1), SEED, 0..LAKE_RUNS);
    let in_lockstep = lockstep();
    let same_runs = in_lockstep.len() == by_hand.len()
        && in_lockstep.iter().zip(&by_hand).all(|(l, h)| {
            l.steps == h.steps
                && l.returns.len() == h.returns.len()
                && l.returns
                    .iter()
                    .zip(&h.returns)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
                && l.q
                    .iter()
                    .zip(&h.q)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        });
    assert!(
        same_runs,
        "lake runs: lockstep and one run at a time disagree"
    );
    let (mut t_serial, mut t_threads, mut t_hand) = (Vec::new(), Vec::new(), Vec::new());
    let mut t_lockstep = Vec::new();
    for _ in 0..options.reps.min(5) {
        let start = Instant::now();
        black_box(ours(Parallelism::Serial));
        t_serial.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(ours(Parallelism::Auto));
        t_threads.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(hand());
        t_hand.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(lockstep());
        t_lockstep.push(start.elapsed().as_secs_f64());
    }
    let (t_serial, t_threads, t_hand) = (median(t_serial), median(t_threads), median(t_hand));
    let t_lockstep = median(t_lockstep);
    let steps = serial.total_steps;
    println!(
        "9. q-learning runs {LAKE_RUNS} x {LAKE_EPISODES} episodes on the {BIG_LAKE} x {BIG_LAKE} lake, \
         {steps} steps (same episodes as the hand-written loop: yes; one thread = all cores: yes):"
    );
    println!(
        "  rlscript one thread {}  all cores {}  hand-written {}  ratio {:.2} (one thread), {:.2} (all cores)",
        rate(steps, t_serial),
        rate(steps, t_threads),
        rate(steps, t_hand),
        t_hand / t_serial,
        t_hand / t_threads
    );
    println!(
        "  hand-written, the {LAKE_RUNS} runs in lockstep (same runs bit for bit: yes) {}  ratio to one run at a time {:.2}",
        rate(steps, t_lockstep),
        t_hand / t_lockstep
    );
    println!();
}

fn describe_machine() {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown".to_owned());
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "machine: {cores} cores, {cpu}; load average {}",
        load.trim()
    );
    println!();
}

/// Benchmarks 1 and 2.
fn steps_per_second(options: &Options) {
    println!(
        "1-2. one run of {EPISODES} episodes, ε-greedy 0.1, one thread (median of {}):",
        options.reps
    );
    for w in Workload::ALL {
        let loaded = w.loaded(EPISODES, 1);
        let ours = w.rlscript(&loaded);
        let hand = w.hand(EPISODES);
        // One run: the mean table is that run's table.
        let same = ours
            .mean_q
            .iter()
            .zip(&hand.q)
            .all(|(x, y)| x.to_bits() == y.to_bits())
            && ours.total_steps == hand.steps;
        let returns_same = ours.runs[0]
            .episodes
            .iter()
            .zip(&hand.returns)
            .all(|(e, r)| e.ret.to_bits() == r.to_bits());
        assert!(
            same && returns_same,
            "{}: the hand-written loop and rlscript disagree",
            w.name()
        );
        let (mut t_ours, mut t_hand) = (Vec::new(), Vec::new());
        for _ in 0..options.reps {
            let start = Instant::now();
            black_box(w.rlscript(black_box(&loaded)));
            t_ours.push(start.elapsed().as_secs_f64());
            let start = Instant::now();
            black_box(w.hand(black_box(EPISODES)));
            t_hand.push(start.elapsed().as_secs_f64());
        }
        let (t_ours, t_hand) = (median(t_ours), median(t_hand));
        print!(
            "  {:<26} {:>9} steps  rlscript {:>16}  hand-written {:>16}  ratio {:.2}",
            w.name(),
            ours.total_steps,
            rate(ours.total_steps, t_ours),
            rate(hand.steps, t_hand),
            t_hand / t_ours
        );
        if options.callgrind {
            let ours_ir = instructions(&format!("rlscript:{}", w.name()));
            let hand_ir = instructions(&format!("hand:{}", w.name()));
            if let (Some(o), Some(h)) = (ours_ir, hand_ir) {
                #[allow(clippy::cast_precision_loss)]
                let (o, h, n) = (o as f64, h as f64, ours.total_steps as f64);
                print!(
                    "  instructions/step {:.1} vs {:.1}, ratio {:.2}",
                    o / n,
                    h / n,
                    h / o
                );
            }
        }
        println!("  (same Q table: yes)");
    }
    println!();
}

/// One workload once, for callgrind or perf: `rlscript:NAME` or `hand:NAME`, or
/// benchmark 7 (`solve`) or 8 (`solve-scaling`).
fn only(spec: &str) {
    let once = Options {
        reps: 1,
        callgrind: false,
    };
    match spec {
        "solve" => return solve_side_by_side(&once),
        "solve-scaling" => return solve_scaling(),
        "lake-runs" => return lake_runs(&once),
        _ => {}
    }
    let (who, name) = spec.split_once(':').unwrap_or(("rlscript", spec));
    let Some(w) = Workload::ALL.into_iter().find(|w| w.name() == name) else {
        panic!("unknown workload `{name}`");
    };
    if who == "hand" {
        black_box(measured(|| w.hand(black_box(EPISODES))));
    } else {
        let loaded = w.loaded(EPISODES, 1);
        black_box(measured(|| w.rlscript(black_box(&loaded))));
    }
}

fn have_valgrind() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Instructions executed inside `measured` by `--only spec`, counted by callgrind.
fn instructions(spec: &str) -> Option<u64> {
    let exe = std::env::current_exe().ok()?;
    let out = Command::new("valgrind")
        .args([
            "--tool=callgrind",
            "--callgrind-out-file=/dev/null",
            "--collect-atstart=no",
            "--toggle-collect=*measured*",
        ])
        .arg(exe)
        .args(["--only", spec])
        .output()
        .ok()?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    stderr
        .lines()
        .find_map(|l| {
            l.split_once("Collected :")
                .map(|(_, n)| n.trim().to_owned())
        })
        .and_then(|n| n.parse().ok())
}

/// Benchmark 3: the cliff's experiment at 100 runs.
fn cliff_runs(options: &Options) {
    let text = format!(
        "{}\n{}{}",
        world_of(CLIFF_SOURCE),
        learner_block("q-learning", "q-learning", 0.5, 500, 100),
        learner_block("sarsa", "sarsa", 0.5, 500, 100)
    );
    let loaded = load(&text);
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let train_all = |p: Parallelism| {
        loaded
            .scenario
            .learners
            .iter()
            .map(|l| learn::train_with(&loaded.mdp, l, p))
            .collect::<Vec<_>>()
    };
    let serial = train_all(Parallelism::Serial);
    let parallel = train_all(Parallelism::Auto);
    let same = serial
        .iter()
        .zip(&parallel)
        .all(|(a, b)| a.runs == b.runs && a.mean_q == b.mean_q && a.curves == b.curves);
    assert!(same, "parallel training differs from serial training");
    let steps: u64 = serial.iter().map(|r| r.total_steps).sum();
    let time = |p: Parallelism| {
        median(
            (0..options.reps)
                .map(|_| {
                    let start = Instant::now();
                    black_box(train_all(p));
                    start.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    let (one, all) = (time(Parallelism::Serial), time(Parallelism::Auto));
    println!(
        "3. cliff walking, 100 runs x 500 episodes of q-learning and of sarsa ({steps} steps):"
    );
    println!(
        "  one thread {:.1} ms, {cores} threads {:.1} ms, speed-up {:.2} (results identical)",
        one * 1e3,
        all * 1e3,
        one / all
    );
    println!();
}

/// A `size` x `size` open field, start top left, goal bottom right, noise 0.2.
fn big_grid(size: usize) -> String {
    let mut text = String::with_capacity(size * (size + 3) + 200);
    text.push_str("scenario \"large\"\ngrid {\n");
    for r in 0..size {
        text.push_str("  ");
        for c in 0..size {
            text.push(match (r, c) {
                (0, 0) => 'S',
                _ if r == size - 1 && c == size - 1 => 'G',
                _ => '.',
            });
        }
        text.push('\n');
    }
    text.push_str(
        "}\ntiles {\n  . floor\n  S start\n  G goal\n}\nstep reward -1\n\
         actions up right down left\ndynamics noise 0.2\ndiscount 0.99\n",
    );
    text
}

const GRID: usize = 1000;

/// Benchmarks 4 and 5, each in a child process so its peak memory is its own.
fn large_grid() {
    println!("4-5. a {GRID} x {GRID} grid, noise 0.2 (each in its own process):");
    for what in ["phases", "compile", "solve"] {
        let exe = std::env::current_exe().expect("the benchmark's own path");
        match Command::new(exe).args(["--child", what]).output() {
            Ok(out) if out.status.success() => print!("{}", String::from_utf8_lossy(&out.stdout)),
            Ok(out) => println!("  {what} failed: {}", String::from_utf8_lossy(&out.stderr)),
            Err(e) => println!("  {what} could not start: {e}"),
        }
    }
    println!();
}

/// User plus system CPU time of this process so far, all threads (Linux only: the
/// `utime` and `stime` fields of `/proc/self/stat`, in the usual 100 ticks a second;
/// NaN elsewhere).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name, which is in parentheses and may hold spaces.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map_or(Vec::new(), |(_, rest)| rest.split_whitespace().collect());
    let tick = |i: usize| fields.get(i).and_then(|t| t.parse::<f64>().ok());
    match (tick(11), tick(12)) {
        (Some(user), Some(system)) => (user + system) / 100.0,
        _ => f64::NAN,
    }
}

/// `VmHWM` of this process in MiB (Linux only).
fn peak_mib() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or_else(
            || "unknown (not Linux)".to_owned(),
            |kb| format!("{:.0} MiB", kb / 1024.0),
        )
}

fn child(what: &str) {
    let size = std::env::var("RLSCRIPT_BENCH_GRID")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(GRID);
    let text = big_grid(size);
    if what == "phases" {
        let start = Instant::now();
        let (file, _) = rlscript::internal::syntax::parse(&text);
        let parse = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let (scenario, _) =
            rlscript::internal::check::check(&file, &text, "large", Limits::default());
        let check = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let again =
            rlscript::internal::model::compile(scenario.as_ref().expect("the large grid checks"));
        let model = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let warnings = rlscript::internal::lint::lint(scenario.as_ref().expect("checked"), &again);
        let lint = start.elapsed().as_secs_f64();
        drop((file, again, warnings));
        println!(
            "  phases: parse {parse:.2} s, check {check:.2} s, compile the model {model:.2} s, lint {lint:.2} s"
        );
        return;
    }
    let start = Instant::now();
    let loaded = load(&text);
    let compile = start.elapsed().as_secs_f64();
    let mdp = &loaded.mdp;
    if what == "compile" {
        let pairs = mdp.n_states * mdp.n_actions;
        let outcome = rlscript::internal::model::Outcomes::PACKED_BYTES;
        let bytes = mdp.outcomes.bytes()
            + (mdp.offsets.len() + mdp.intended.len()) * 4
            + mdp.n_states * (2 + 1 + 1);
        #[allow(clippy::cast_precision_loss)]
        let (per_pair, mib) = (bytes as f64 / pairs as f64, bytes as f64 / 1_048_576.0);
        println!(
            "  parse + check + compile: {compile:.2} s, peak memory {}; model {mib:.0} MiB, {per_pair:.1} bytes per state-action pair ({} outcomes of {outcome} bytes)",
            peak_mib(),
            mdp.outcomes.len()
        );
        return;
    }
    let start = Instant::now();
    let sweeps = Sweeps {
        tolerance: 1e-6,
        ..Sweeps::default()
    };
    let solution = plan::value_iteration(mdp, 0.99, sweeps);
    let solve = start.elapsed().as_secs_f64();
    #[allow(clippy::cast_precision_loss)]
    let per_sweep = solve * 1e3 / solution.iterations as f64;
    println!(
        "  value iteration to 1e-6, γ 0.99: {solve:.1} s for {} sweeps ({per_sweep:.1} ms a sweep, converged: {}), peak memory {} (model included)",
        solution.iterations,
        solution.converged,
        peak_mib()
    );
}

/// Benchmark 6: the binary end to end.
fn end_to_end(options: &Options) {
    let exe = env!("CARGO_BIN_EXE_rlscript");
    let file = format!("{MANIFEST}/scenarios/cliff_walking.rlgrid");
    let times: Vec<f64> = (0..options.reps)
        .map(|_| {
            let start = Instant::now();
            let status = Command::new(exe)
                .args(["run", &file])
                .stdout(Stdio::null())
                .status();
            assert!(status.is_ok_and(|s| s.success()), "rlscript run failed");
            start.elapsed().as_secs_f64()
        })
        .collect();
    println!(
        "6. `rlscript run scenarios/cliff_walking.rlgrid` as a process: {:.1} ms",
        median(times) * 1e3
    );
}

/// `rlscript solve FILE` through the command line's own entry point, in this process
/// (the parent times it and reads the sweeps from its report); the peak memory on stderr.
fn solve_in_process(file: &str, method: &str) {
    let code = rlscript::internal::cli::main(["rlscript", "solve", file, "--method", method]);
    eprintln!("peak: {}", peak_mib());
    eprintln!("cpu: {}", cpu_seconds());
    assert!(code == std::process::ExitCode::SUCCESS, "solve failed");
}

/// One end-to-end solve of `text` in a child process.
struct Solved {
    seconds: f64,
    /// User and system time of the child, all threads.
    cpu: f64,
    sweeps: u64,
    peak: String,
    report: String,
}

fn solve_child(text: &str) -> Solved {
    solve_child_by(text, "synchronous")
}

/// As [`solve_child`], with `solve --method METHOD`.
fn solve_child_by(text: &str, method: &str) -> Solved {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let file = dir.path().join("lake.rlgrid");
    std::fs::write(&file, text).expect("the scenario file is written");
    let exe = std::env::current_exe().expect("the benchmark's own path");
    let start = Instant::now();
    let out = Command::new(exe)
        .arg("--solve")
        .arg(&file)
        .args(["--method", method])
        .output()
        .expect("the solve child starts");
    let seconds = start.elapsed().as_secs_f64();
    let report = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "solve failed: {stderr}");
    let sweeps = report
        .split_once("value iteration: ")
        .and_then(|(_, rest)| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .expect("the report gives the sweeps");
    let peak = stderr
        .lines()
        .find_map(|l| l.strip_prefix("peak: "))
        .unwrap_or("unknown")
        .to_owned();
    let cpu = stderr
        .lines()
        .find_map(|l| l.strip_prefix("cpu: "))
        .and_then(|c| c.parse().ok())
        .unwrap_or(f64::NAN);
    Solved {
        seconds,
        cpu,
        sweeps,
        peak,
        report,
    }
}

const LAKE: usize = 300;

/// Benchmark 7: `rlscript solve` against the hand-written loop, interleaved.
fn solve_side_by_side(options: &Options) {
    let text = sweep::lake_text(LAKE);
    let lake = sweep::Lake::new(LAKE);
    let (v_hand, own_sweeps) = sweep::value_iteration(&lake, 0.99, 1e-10, 1_000_000);
    let reps = options.reps.min(3);
    let (mut ours, mut hand) = (Vec::new(), Vec::new());
    let (mut ours_cpu, mut hand_cpu) = (Vec::new(), Vec::new());
    let mut sweeps = 0;
    let mut report = String::new();
    for _ in 0..reps {
        let solved = solve_child(&text);
        sweeps = solved.sweeps;
        report = solved.report;
        ours.push(solved.seconds);
        ours_cpu.push(solved.cpu);
        let (start, cpu) = (Instant::now(), cpu_seconds());
        black_box(sweep::value_iteration(black_box(&lake), 0.99, 0.0, sweeps));
        hand.push(start.elapsed().as_secs_f64());
        hand_cpu.push(cpu_seconds() - cpu);
    }
    let (ours, hand) = (median(ours), median(hand));
    let (ours_cpu, hand_cpu) = (median(ours_cpu), median(hand_cpu));
    let figures = report
        .lines()
        .find(|l| l.contains("success probability"))
        .unwrap_or("")
        .trim();
    println!("7. `rlscript solve` on the {LAKE} x {LAKE} slippery lake, γ 0.99, tolerance 1e-10:");
    println!(
        "  rlscript end to end {ours:.2} s ({sweeps} sweeps; {figures}); hand-written Jacobi loop \
         {hand:.2} s for the same sweeps (alone it stops after {own_sweeps}, V(start) {:.6e}); \
         ratio {:.2}; CPU time {ours_cpu:.2} s against {hand_cpu:.2} s, ratio {:.2}",
        v_hand[0],
        ours / hand,
        ours_cpu / hand_cpu
    );
    println!();
}

/// The hand-written in-place loop on the open grid, for the passes `solved` made: what
/// the passes alone cost on one thread, without the library.
fn in_place_side_by_side(solved: &Solved) {
    let field = sweep::Field::new(GRID);
    let (v, own) = sweep::in_place(&field, 0.99, 1e-10, 100_000);
    let (start, cpu) = (Instant::now(), cpu_seconds());
    black_box(sweep::in_place(black_box(&field), 0.99, 0.0, solved.sweeps));
    let (seconds, cpu) = (start.elapsed().as_secs_f64(), cpu_seconds() - cpu);
    let expected = solved
        .report
        .split_once("expected return ")
        .and_then(|(_, rest)| rest.split(',').next())
        .unwrap_or("unknown");
    println!(
        "    hand-written in-place loop, the same {} passes: {seconds:.2} s (CPU {cpu:.2} s); \
         alone it settles after {own} passes with V(start) {:.4} (the solve's expected return {expected})",
        solved.sweeps, v[0]
    );
}

/// Benchmark 8: the solve at growing sizes, and on the open 1000 x 1000 grid.
fn solve_scaling() {
    println!("8. `rlscript solve` end to end at scale (one run each):");
    let mut first = None;
    for size in [100, 200, 400, 800, 1000] {
        let solved = solve_child(&sweep::lake_text(size));
        #[allow(clippy::cast_precision_loss)]
        let per = solved.seconds * 1e9 / ((size * size) as f64 * solved.sweeps as f64);
        let base = *first.get_or_insert(per);
        let success = solved
            .report
            .split_once("success probability ")
            .and_then(|(_, rest)| rest.split(',').next())
            .unwrap_or("unknown");
        println!(
            "  lake {size:>4}²: {:>7.2} s (CPU {:.2} s), {:>5} sweeps, {per:>5.1} ns per state and sweep ({:.2}x the smallest), peak memory {}, success probability {success}",
            solved.seconds,
            solved.cpu,
            solved.sweeps,
            per / base,
            solved.peak
        );
    }
    for method in ["synchronous", "in-place"] {
        let solved = solve_child_by(&big_grid(GRID), method);
        println!(
            "  open {GRID}², noise 0.2, {method}: {:.2} s (CPU {:.2} s), {} sweeps, peak memory {}",
            solved.seconds, solved.cpu, solved.sweeps, solved.peak
        );
        if method == "in-place" {
            in_place_side_by_side(&solved);
        }
    }
    let solved = solve_child_by(&sweep::lake_text(1000), "in-place");
    println!(
        "  lake 1000², in-place: {:.2} s (CPU {:.2} s), {} sweeps, peak memory {}",
        solved.seconds, solved.cpu, solved.sweeps, solved.peak
    );
}
