//! CS188 project 3's autograder cases for q4 (`solve --method in-place`) and q5
//! (`--method prioritized`): for each case of `cs188_async.txt`, the scenario made from
//! its grid, noise, discount and living reward is solved with `--iterations k` for every
//! `k` the case prints, and the values must read as the staff solution's, digit for digit
//! at its 4 decimals; after the last `k`, so must the policy (CS188's exact argmax).

use rlscript::internal::plan::Method;
use rlscript::{Limits, SolveOptions};

struct Case {
    name: String,
    method: Method,
    source: String,
    /// `(k, values row by row)`; `None` is a wall.
    values: Vec<(u64, Vec<Vec<Option<String>>>)>,
    policy: Vec<Vec<Option<String>>>,
}

/// Rows separated by `|`, cells by spaces, `#` a wall.
fn grid(text: &str) -> Vec<Vec<Option<String>>> {
    text.split('|')
        .map(|row| {
            row.split_whitespace()
                .map(|t| (t != "#").then(|| t.to_owned()))
                .collect()
        })
        .collect()
}

fn cases() -> Vec<Case> {
    let text = include_str!("cs188_async.txt");
    let mut cases: Vec<Case> = Vec::new();
    let (mut rows, mut settings) = (Vec::new(), String::new());
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (key, rest) = line.split_once(' ').expect("a key and a value");
        match key {
            "case" => {
                let (name, method) = rest.split_once(' ').expect("a name and a method");
                cases.push(Case {
                    name: name.to_owned(),
                    method: Method::from_name(method).expect("a method"),
                    source: String::new(),
                    values: Vec::new(),
                    policy: Vec::new(),
                });
                rows.clear();
                settings.clear();
            }
            "grid" => rows.push(rest.to_owned()),
            "discount" => settings.push_str(&format!("discount {rest}\n")),
            "noise" => settings.push_str(&format!("dynamics noise {rest}\n")),
            "living" => settings.push_str(&format!("step reward {rest}\n")),
            "k" => {
                let case = cases.last_mut().expect("a case first");
                if case.source.is_empty() {
                    case.source = format!(
                        "scenario \"{}\"\ngrid {{\n  {}\n}}\nlegend cs188\n\
                         actions up right down left exit\n{settings}",
                        case.name,
                        rows.join(",\n  ")
                    );
                }
                let (k, values) = rest.split_once(": ").expect("k: values");
                case.values.push((k.parse().expect("k"), grid(values)));
            }
            "policy" => cases.last_mut().expect("a case first").policy = grid(rest),
            _ => panic!("unknown line {line}"),
        }
    }
    cases
}

/// CS188's name of an action.
fn cs188_name(action: &str) -> &str {
    match action {
        "up" => "north",
        "down" => "south",
        "left" => "west",
        "right" => "east",
        other => other,
    }
}

#[test]
fn in_place_and_prioritized_match_cs188_q4_and_q5() {
    let cases = cases();
    assert_eq!(cases.len(), 8);
    for case in &cases {
        let loaded = rlscript::load_str(&case.source, "case.rlgrid", Limits::default())
            .unwrap_or_else(|e| panic!("{}: {e}\n{}", case.name, case.source));
        let mdp = &loaded.mdp;
        let mut last = None;
        for (k, want) in &case.values {
            let mut options = SolveOptions::default();
            options.method = case.method;
            options.iterations = Some(*k);
            let solved = loaded.solve(&options).expect("within the limits");
            // Prioritized sweeping stops early once its queue is empty, as CS188's does.
            let done = solved.solution.iterations;
            assert!(done == *k || (case.method == Method::Prioritized && done < *k));
            for (r, row) in want.iter().enumerate() {
                for (c, cell) in row.iter().enumerate() {
                    let s = r * mdp.cols + c;
                    let got = format!("{:.4}", solved.solution.v[s]).replace("-0.0000", "0.0000");
                    assert_eq!(
                        cell.as_deref(),
                        (!mdp.wall[s]).then_some(got.as_str()),
                        "{} after {k}: row {r}, column {c}",
                        case.name
                    );
                }
            }
            last = Some(solved);
        }
        let policy = last.expect("some k").solution.policy;
        for (r, row) in case.policy.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let s = r * mdp.cols + c;
                let got = policy[s].map(|a| cs188_name(mdp.actions[a].name()));
                assert_eq!(
                    cell.as_deref(),
                    got,
                    "{}: policy at row {r}, column {c}",
                    case.name
                );
            }
        }
    }
}
