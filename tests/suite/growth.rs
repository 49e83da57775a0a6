//! Growth, not speed: the time of `check`, `run` and `test` grows at most linearly with the
//! size of the file.
//!
//! Each shape of file is timed at n and at 8n lines (the least of a few alternating
//! repetitions, so that a busy machine slows both alike), and the ratio must stay under
//! 8 x 4 = 32: a linear algorithm gives about 8, a quadratic one 64 and more. Sizes are small
//! enough for the debug build, and large enough that the quadratic paths fixed with this
//! test (parser recovery on unclosed blocks, duplicate lookups in the checker, line numbers
//! and snippets of `run` and `test`) gave ratios of 40 to 70 before the fix. A shape fails
//! only when it is over the limit on each of a few attempts, so that one stall of a loaded
//! machine does not fail it and a superlinear path still does.

use std::process::Command;
use std::time::{Duration, Instant};

use insta_cmd::get_cargo_bin;
use rlscript::Limits;
use rlscript::internal::diagnostic::Style;

/// A file of the given number of lines (or entries) of one shape.
type Make = dyn Fn(usize) -> String;

/// How much slower 8 times the input may be: linear with a generous constant.
const MAX_RATIO: f64 = 32.0;
const REPETITIONS: usize = 5;

/// The least time of `work` on the file of size `n` and of size `8n`.
fn times(make: &Make, n: usize, work: &dyn Fn(&str)) -> (Duration, Duration) {
    let (small, large) = (make(n), make(8 * n));
    least_times(|| work(&small), || work(&large))
}

/// The least time of each of two jobs over a few repetitions, alternating.
fn least_times(small: impl Fn(), large: impl Fn()) -> (Duration, Duration) {
    let time = |job: &dyn Fn()| {
        let start = Instant::now();
        job();
        start.elapsed()
    };
    let mut best = (Duration::MAX, Duration::MAX);
    for _ in 0..REPETITIONS {
        best.0 = best.0.min(time(&small));
        best.1 = best.1.min(time(&large));
    }
    best
}

/// How many times a shape is measured before a ratio over the limit fails the test. A
/// loaded machine (other builds on both cores) can stall one measurement by tens of
/// milliseconds; a superlinear path is over the limit on every attempt.
const ATTEMPTS: usize = 3;

/// The ratio of the two times, or an error that says what was measured.
fn ratio(what: &str, n: usize, (small, large): (Duration, Duration)) -> Result<f64, String> {
    // Below a millisecond the clock and the allocator are all there is to measure.
    let ratio = large.as_secs_f64() / small.as_secs_f64().max(1e-3);
    if ratio < MAX_RATIO {
        Ok(ratio)
    } else {
        Err(format!(
            "{what}: {n} took {small:?}, {} took {large:?}: {ratio:.1} times as long",
            8 * n
        ))
    }
}

/// Linear growth on at least one of [`ATTEMPTS`] measurements.
fn assert_linear_within_attempts(measure: impl Fn() -> Result<f64, String>) {
    let mut failures = Vec::new();
    for _ in 0..ATTEMPTS {
        match measure() {
            Ok(_) => return,
            Err(message) => failures.push(message),
        }
    }
    panic!("over the limit on every attempt:\n{}", failures.join("\n"));
}

fn assert_linear(shape: &str, make: &Make, n: usize, work: &dyn Fn(&str)) {
    assert_linear_within_attempts(|| ratio(shape, n, times(make, n, work)));
}

/// What `rlscript check` does with a file: load it, and render its diagnostics.
fn check(text: &str) {
    match rlscript::load_str(text, "growth.rlgrid", Limits::default()) {
        Ok(loaded) => drop(loaded.warnings.render(Style::Plain)),
        Err(rlscript::LoadError::Invalid(d)) => drop(d.render(Style::Plain)),
        Err(e) => panic!("{e}"),
    }
}

const HEAD: &str = "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n";
const LEARNER: &str = "learner q {\n  algorithm q-learning\n  episodes 5\n  seed 1\n}\n";

fn repeat(head: &str, n: usize, line: impl FnMut(usize) -> String) -> String {
    let mut text = String::from(head);
    text.extend((0..n).map(line));
    text
}

/// Random lines of every kind, from a fixed seed: valid and broken statements, blocks
/// opened and never closed, stray `}`, lines of blocks outside them.
fn random_file(seed: u64, n: usize) -> String {
    const LINES: [&str; 12] = [
        "tiles {\n",
        "learner q {\n",
        "start {\n",
        "grid {\n",
        "expect q policy {\n",
        "}\n",
        "  S start\n",
        "  algorithm q-learning\n",
        "step reward -1\n",
        "discount high\n",
        "bogus line\n",
        "expect q path reaches goal\n",
    ];
    let mut state = seed;
    repeat("", n, |_| {
        // A 64-bit linear congruential generator (Knuth's MMIX constants).
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let pick = usize::try_from(state >> 33).unwrap() % LINES.len();
        LINES[pick].to_owned()
    })
}

#[test]
fn check_grows_linearly() {
    let shapes: [(&str, Box<Make>, usize); 9] = [
        ("unclosed tiles", Box::new(|n| "tiles {\n".repeat(n)), 64),
        (
            "unclosed learners",
            Box::new(|n| repeat("", n, |i| format!("learner q{i} {{\n"))),
            64,
        ),
        (
            "tile entries",
            Box::new(|n| {
                format!(
                    "{}}}\n",
                    repeat(HEAD.trim_end_matches("}\n"), n, |i| format!(
                        "  t{i} floor\n"
                    ))
                )
            }),
            1000,
        ),
        (
            "expectations",
            Box::new(|n| {
                repeat(&format!("{HEAD}{LEARNER}"), n, |_| {
                    "expect q path reaches goal\n".into()
                })
            }),
            250,
        ),
        (
            "bad lines",
            Box::new(|n| repeat(HEAD, n, |_| "bogus line here\n".into())),
            256,
        ),
        (
            "learners",
            Box::new(|n| {
                repeat(HEAD, n, |i| {
                    format!("learner q{i} {{\n  algorithm q-learning\n}}\n")
                })
            }),
            256,
        ),
        ("random lines, seed 1", Box::new(|n| random_file(1, n)), 64),
        ("random lines, seed 2", Box::new(|n| random_file(2, n)), 64),
        ("random lines, seed 3", Box::new(|n| random_file(3, n)), 64),
    ];
    for (shape, make, n) in &shapes {
        assert_linear(shape, make, *n, &check);
    }
}

/// The checker alone on many tile entries, parsed beforehand: in the debug build parsing
/// would hide what checking them costs.
#[test]
fn checking_tile_entries_grows_linearly() {
    let make = |n: usize| {
        let entries = repeat("", n, |i| format!("  t{i} floor\n"));
        format!("grid {{\n  S.G\n}}\ntiles {{\n  S start\n  . floor\n  G goal\n{entries}}}\n")
    };
    let n = 2000;
    let (small, large) = (make(n), make(8 * n));
    let (small_ast, large_ast) = (
        rlscript::internal::syntax::parse(&small).0,
        rlscript::internal::syntax::parse(&large).0,
    );
    let check = |text: &str, ast: &rlscript::internal::ast::File| {
        let (scenario, _) =
            rlscript::internal::check::check(ast, text, "growth", Limits::default());
        assert!(scenario.is_some());
    };
    assert_linear_within_attempts(|| {
        let times = least_times(|| check(&small, &small_ast), || check(&large, &large_ast));
        ratio("checking tile entries", n, times)
    });
}

/// `rlscript COMMAND` on a file of failing expectations: the path with the most output.
fn command(name: &'static str) -> impl Fn(&str) {
    move |text: &str| {
        let path = std::env::temp_dir().join(format!(
            "rlscript-growth-{}-{name}-{}.rlgrid",
            std::process::id(),
            text.len()
        ));
        std::fs::write(&path, text).unwrap();
        let out = Command::new(get_cargo_bin("rlscript"))
            .args([name, path.to_str().unwrap()])
            .env("NO_COLOR", "1")
            .output()
            .unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(out.status.code(), Some(1), "{name}: {out:?}");
    }
}

#[test]
fn run_and_test_grow_linearly_in_expectations() {
    let failing = |n: usize| {
        repeat(&format!("{HEAD}{LEARNER}"), n, |_| {
            "expect q mean return over last 5 episodes > 100\n".into()
        })
    };
    assert_linear("run, failing expectations", &failing, 500, &command("run"));
    assert_linear(
        "test, failing expectations",
        &failing,
        250,
        &command("test"),
    );
}

/// A `states` chain of `n` states: each goes on with its own random reward, or back.
fn states_chain(n: usize, next: &dyn Fn(usize) -> String) -> String {
    let mut text = String::from("states {\n  s0 start\n");
    for i in 0..n {
        text.push_str(&format!("  s{i} go -> {} reward normal({i}, 1)\n", next(i)));
        text.push_str(&format!("  s{i} back -> s0 reward -1\n"));
    }
    // Discounted: at discount 1 the loops back pay forever, and the lint that finds such a
    // loop is what the time would measure.
    text.push_str(&format!("  s{n} terminal\n}}\ndiscount 0.9\n"));
    text
}

#[test]
fn states_files_grow_linearly() {
    let shapes: [(&str, Box<Make>, usize); 3] = [
        (
            "states and distinct rewards",
            Box::new(|n| states_chain(n, &|i| format!("s{}", i + 1))),
            500,
        ),
        (
            "outcomes to unknown states",
            Box::new(|n| states_chain(n, &|i| format!("x{i}"))),
            500,
        ),
        (
            "expectations naming states",
            Box::new(|n| {
                let mut text = states_chain(n, &|i| format!("s{}", i + 1));
                for i in 0..n {
                    text.push_str(&format!("expect optimal value at s{i} > -1000\n"));
                    text.push_str(&format!("expect optimal value at y{i} > -1000\n"));
                }
                text
            }),
            250,
        ),
    ];
    for (shape, make, n) in &shapes {
        assert_linear(shape, make, *n, &check);
    }
}
