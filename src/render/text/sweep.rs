//! The sweep tables of the run report: a row per swept value, for each learner its interim
//! and asymptotic mean return per episode (`report::SweepTable`). The points themselves get
//! no section of their own; their full detail is in the JSON.

use crate::render::describe::plural;
use crate::render::number::{fixed, literal};
use crate::report::{INTERIM_EPISODES, SweepLine, SweepTable};

/// `first 100 episodes` when every point averages as many, else what the rule is: the
/// window declared (or the default), cut to the episodes a point ran.
pub(crate) fn episodes(
    table: &SweepTable,
    of: impl Fn(&SweepLine) -> &Vec<usize>,
    end: &str,
) -> String {
    let mut all = table.lines.iter().flat_map(|l| of(l).iter().copied());
    let first = all.next().unwrap_or(0);
    if all.all(|n| n == first) {
        return format!("{end} {}", plural(first, "episode"));
    }
    let declared = if end == "first" {
        Some(table.windows.first.unwrap_or(INTERIM_EPISODES))
    } else {
        table.windows.last
    };
    match declared {
        Some(k) => format!("{end} {} (or all)", plural(k, "episode")),
        None => String::from("the last half of the episodes"),
    }
}

/// The lines of one table.
pub(super) fn lines(table: &SweepTable, runs: &[u32]) -> Vec<String> {
    let runs = match runs {
        [] => String::new(),
        [first, rest @ ..] if rest.iter().all(|r| r == first) => {
            format!(", {} {}", first, if *first == 1 { "run" } else { "runs" })
        }
        _ => String::from(", runs as declared"),
    };
    let mut out = vec![
        format!("sweep of {}: mean return per episode{runs}", table.setting),
        format!(
            "  interim: {}; asymptotic: {}",
            episodes(table, |l| &l.interim_episodes, "first"),
            episodes(table, |l| &l.asymptotic_episodes, "last")
        ),
    ];
    let cell = |x: Option<f64>| x.map_or_else(|| String::from("-"), |x| fixed(x, 2));
    let values: Vec<String> = table.values.iter().map(|&v| literal(v)).collect();
    let vw = values
        .iter()
        .map(String::len)
        .chain([table.setting.len()])
        .max()
        .unwrap_or(0);
    // Per learner: its figures, and the widths of its two columns under its name.
    let blocks: Vec<(Vec<String>, Vec<String>, usize, usize)> = table
        .lines
        .iter()
        .map(|l| {
            let interim: Vec<String> = l.interim.iter().map(|&x| cell(x)).collect();
            let asymptotic: Vec<String> = l.asymptotic.iter().map(|&x| cell(x)).collect();
            let widest = |xs: &[String], head: &str| {
                xs.iter()
                    .map(String::len)
                    .chain([head.len()])
                    .max()
                    .unwrap_or(0)
            };
            let iw = widest(&interim, "interim");
            let aw =
                widest(&asymptotic, "asymptotic").max(l.of.chars().count().saturating_sub(iw + 2));
            (interim, asymptotic, iw, aw)
        })
        .collect();
    let mut names = format!("  {:<vw$}", table.setting);
    let mut heads = format!("  {:<vw$}", "");
    for (l, (_, _, iw, aw)) in table.lines.iter().zip(&blocks) {
        names.push_str(&format!("    {:<w$}", l.of, w = iw + 2 + aw));
        heads.push_str(&format!("    {:>iw$}  {:>aw$}", "interim", "asymptotic"));
    }
    out.push(names.trim_end().to_owned());
    out.push(heads.trim_end().to_owned());
    for (k, value) in values.iter().enumerate() {
        let mut line = format!("  {value:<vw$}");
        for (interim, asymptotic, iw, aw) in &blocks {
            line.push_str(&format!("    {:>iw$}  {:>aw$}", interim[k], asymptotic[k]));
        }
        out.push(line);
    }
    out
}
