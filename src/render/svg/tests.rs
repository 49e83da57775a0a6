//! The pictures of a tiny scenario: the same bytes from any number of threads, and the
//! elements and texts a reader expects.

use super::*;
use crate::learn::Parallelism;
use crate::report::RunReport;
use crate::{Limits, Loaded};

/// Start, wall, hole, goal and three floor cells; two learners of a few episodes.
const TINY: &str = r#"scenario "tiny"
grid {
  S.H
  W.G
}
tiles {
  . floor
  S start
  W wall
  H hole reward -10
  G goal
}
step reward -1
actions up right down left
dynamics deterministic
discount 1
learner q {
  algorithm q-learning
  exploration epsilon-greedy 0.1
  step size 0.5
  episodes 30
  runs 3
  seed 7
}
learner s {
  algorithm sarsa
  exploration epsilon-greedy 0.1
  step size 0.5
  episodes 30
  runs 3
  seed 7
}
"#;

fn tiny(parallelism: Parallelism) -> (Loaded, RunReport) {
    let loaded = crate::load_str(TINY, "tiny.rlgrid", Limits::default()).unwrap();
    let report = loaded.run(&crate::report::TrainOptions::new(parallelism));
    (loaded, report)
}

fn count(svg: &str, element: &str) -> usize {
    svg.matches(&format!("<{element} ")).count()
}

/// The contents of the `<text>` elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_owned())
        })
        .collect()
}

fn assert_texts(svg: &str, expected: &[&str]) {
    let texts = texts(svg);
    for e in expected {
        assert!(texts.iter().any(|t| t == e), "no `{e}` in {texts:?}");
    }
}

#[test]
fn pictures_are_the_same_bytes_whatever_the_threads() {
    let (l1, r1) = tiny(Parallelism::Serial);
    let (l2, r2) = tiny(Parallelism::Threads(3));
    assert_eq!(
        curves_svg(&r1, &l1.scenario).unwrap(),
        curves_svg(&r2, &l2.scenario).unwrap()
    );
    for (a, b) in r1.training.learners.iter().zip(&r2.training.learners) {
        assert_eq!(
            learner_svg(&l1.scenario, &l1.mdp, a).unwrap(),
            learner_svg(&l2.scenario, &l2.mdp, b).unwrap()
        );
    }
}

#[test]
fn the_grid_picture_has_a_mark_for_every_cell() {
    let (loaded, report) = tiny(Parallelism::Serial);
    let svg = optimal_svg(&loaded.scenario, &loaded.mdp, &report).unwrap();
    assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<svg").count(), 1);
    // The background, a fill and an outline per cell, the goal's frame, the colour
    // bar's 64 steps and its outline.
    assert_eq!(count(&svg, "rect"), 1 + 2 * 6 + 1 + 64 + 1);
    // Three floor cells with an arrow each: a shaft and a head; the hole's cross; the
    // greedy path from the one start, with a dot where it ends.
    assert_eq!(count(&svg, "polygon"), 3);
    assert_eq!(count(&svg, "polyline"), 3 + 2 + 1);
    assert_eq!(count(&svg, "circle"), 1);
    assert_texts(
        &svg,
        &[
            "tiny — optimal (value iteration): greedy policy and state values",
            "G",
            "S",
            "V(s)",
            "-1.00",
            "-3.00",
        ],
    );
    // No ids, no timestamps: nothing that would differ between two runs.
    assert!(!svg.contains(" id="));
}

#[test]
fn the_curves_chart_has_a_line_a_band_and_a_legend_entry_per_learner() {
    let (loaded, report) = tiny(Parallelism::Serial);
    let svg = curves_svg(&report, &loaded.scenario).unwrap();
    assert!(svg.starts_with("<svg "));
    assert_texts(
        &svg,
        &[
            "tiny — learning curves",
            "Episodes",
            "Sum of rewards during episode",
            "q (q-learning)",
            "s (sarsa)",
            "optimal policy (-3.00)",
        ],
    );
    // One band per learner (the legend's box is a rect).
    assert_eq!(count(&svg, "polygon"), 2);
    assert!(count(&svg, "polyline") >= 2 + 2);
}

#[test]
fn the_value_map_draws_the_greedy_path_from_each_start() {
    // Two starts, and a cliff that sends the agent back: the optimum walks from each
    // start along the top row to the goal.
    let source = "grid {\n  ...G\n  SccS\n}\ntiles {\n  . floor\n  S start\n  G goal\n  \
                  c cliff reward -100 then back to start\n}\nstep reward -1\n\
                  actions up right down left\ndiscount 1\n";
    let loaded = crate::load_str(source, "two.rlgrid", Limits::default()).unwrap();
    let report = loaded.run(&crate::report::TrainOptions::new(Parallelism::Serial));
    let svg = optimal_svg(&loaded.scenario, &loaded.mdp, &report).unwrap();
    // One line with its end dot per start, in the paths' colour (and nothing else in it).
    let colour = "#E6288C";
    assert_eq!(svg.matches(colour).count(), 4, "{svg}");
    let lines: Vec<&str> = svg
        .split("<polyline ")
        .skip(1)
        .filter(|p| p.split("/>").next().is_some_and(|p| p.contains(colour)))
        .collect();
    assert_eq!(lines.len(), 2);
    // The left start's path: up, then right along the top row to the goal's cell, four
    // cell centres from (1, 0) to (0, 3).
    let points = |line: &str| {
        let attr = line
            .split("points=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        attr.split_whitespace().count()
    };
    assert_eq!(points(lines[0]), 5);
    assert_eq!(points(lines[1]), 2);
}
