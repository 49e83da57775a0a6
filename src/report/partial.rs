//! A share of a run, for `run --partition K/N`: the learners of partition K of N (in file
//! order, every point of a sweep counting), trained as the whole run would train them, and
//! kept losslessly ([`crate::exact`]) with what a merge must check: the scenario's text by
//! its SHA-256, the options that change results, and each learner's step budget.
//! [`super::merge`] joins the parts into the [`super::Training`] of the whole run.
//!
//! The step budget is shared in file order: each learner gets what the learners before it
//! left. A part cannot know the steps of the learners other parts train, so each of its
//! learners gets what the part's own earlier learners left, which is never less than its
//! budget in the whole run, and the part records it; the merge decides whether the
//! difference could have changed anything.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::sync::atomic::Ordering;

use crate::learn::TrainResult;
use crate::overrides::Overrides;
use crate::{Limits, Loaded};

use super::{Partition, Progress, TrainOptions};

/// What [`PartialReport::format`] says, so that another JSON file is told apart.
pub const PARTIAL_FORMAT: &str = "rlscript-partial-run";
/// The layout's version; a merge refuses any other.
pub const PARTIAL_VERSION: u32 = 1;

/// The options of a run that change its results: the overrides of the command line and
/// the limits. A merge applies them again, and every part must have the same.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunOptions {
    /// `--seed`, `--episodes`, `--runs`, `--set`, `--learner`.
    pub overrides: Overrides,
    /// The `--max-*` flags.
    pub limits: Limits,
}

impl RunOptions {
    /// The command line's flags that give these options, each with a space before it
    /// (`--max-*` only where it is not the default), quoted for a POSIX shell.
    #[must_use]
    pub fn flags(&self) -> String {
        let o = &self.overrides;
        let mut flags: Vec<(&str, String)> = Vec::new();
        for (flag, value) in [
            ("--seed", o.seed),
            ("--episodes", o.episodes),
            ("--runs", o.runs),
        ] {
            if let Some(v) = value {
                flags.push((flag, v.to_string()));
            }
        }
        flags.extend(o.set.iter().map(|s| ("--set", s.clone())));
        flags.extend(o.learners.iter().map(|l| ("--learner", l.clone())));
        let (l, d) = (&self.limits, Limits::default());
        for (flag, value, default) in [
            ("--max-cells", l.max_cells as u64, d.max_cells as u64),
            ("--max-steps", l.max_steps, d.max_steps),
            ("--max-episodes", l.max_episodes, d.max_episodes),
            ("--max-sweeps", l.max_sweeps, d.max_sweeps),
            ("--max-input-bytes", l.max_input_bytes, d.max_input_bytes),
            ("--max-state-sweeps", l.max_state_sweeps, d.max_state_sweeps),
            ("--max-memory", l.max_memory, d.max_memory),
        ] {
            if value != default {
                flags.push((flag, value.to_string()));
            }
        }
        flags
            .into_iter()
            .map(|(flag, value)| format!(" {flag} {}", shell_word(&value)))
            .collect()
    }
}

/// `word` as one word of a POSIX shell: as it is when it is plain, else in single quotes.
fn shell_word(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_.,=/:+@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// One part of a run: the learners of partition `index` of `count`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PartialReport {
    /// [`PARTIAL_FORMAT`].
    pub format: String,
    /// [`PARTIAL_VERSION`].
    pub version: u32,
    /// The scenario file as it was named (never made absolute).
    pub file: String,
    /// The SHA-256 of the scenario's text, in lower-case hex (what `sha256sum` prints).
    pub source_sha256: String,
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
    /// What the results depend on besides the file.
    pub options: RunOptions,
    /// The partition's learners, in file order.
    pub learners: Vec<PartialLearner>,
}

/// One learner of a part.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PartialLearner {
    /// Its index in the scenario's learners (after `--learner`), from 0.
    pub index: usize,
    /// Its name, checked again by the merge.
    pub name: String,
    /// The steps it was given: what the part's own earlier learners left of `--max-steps`.
    pub budget: u64,
    /// Its training, bit for bit.
    pub result: TrainResult,
}

/// The SHA-256 of `source`, in lower-case hex.
#[must_use]
pub fn source_sha256(source: &str) -> String {
    let digest = Sha256::digest(source.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

impl Loaded {
    /// Train the learners of `partition` (learner `i` when `partition` holds `i`), each
    /// within what the partition's earlier learners left of the step budget. `options` is
    /// recorded for the merge: the overrides this scenario was loaded with, its limits.
    #[must_use]
    pub fn train_partition(
        &self,
        partition: Partition,
        train: &TrainOptions,
        overrides: Overrides,
    ) -> PartialReport {
        let unwatched = Progress::default();
        let progress = train.progress.unwrap_or(&unwatched);
        let mut steps_left = self.limits.max_steps;
        let learners = (0..self.scenario.learners.len())
            .filter(|&i| partition.holds(i))
            .map(|index| {
                let budget = steps_left;
                let result = self.train_learner(index, train.parallelism, progress, budget);
                steps_left = steps_left.saturating_sub(result.total_steps);
                progress.learners_done.fetch_add(1, Ordering::Relaxed);
                PartialLearner {
                    index,
                    name: self.scenario.learners[index].name.clone(),
                    budget,
                    result,
                }
            })
            .collect();
        PartialReport {
            format: PARTIAL_FORMAT.to_owned(),
            version: PARTIAL_VERSION,
            file: self.warnings.file_name.clone(),
            source_sha256: source_sha256(&self.warnings.source),
            index: partition.index(),
            count: partition.count(),
            options: RunOptions {
                overrides,
                limits: self.limits,
            },
            learners,
        }
    }
}

impl PartialReport {
    /// Read a part from its JSON; the error says why it is not one.
    ///
    /// # Errors
    /// Text that is not JSON, JSON that is not a partial report (another format, another
    /// version), or a partial report that is malformed.
    pub fn from_json(text: &str) -> Result<PartialReport, String> {
        // The marker first, without building the whole document as a `Value`: a part can
        // be tens of megabytes.
        #[derive(Deserialize)]
        struct Header {
            format: Option<String>,
            version: Option<serde_json::Value>,
        }
        let header: Header = serde_json::from_str(text).map_err(|e| match e.classify() {
            serde_json::error::Category::Data => {
                format!("it is JSON but not the output of `run --partition` ({e})")
            }
            _ => format!("it is not JSON ({e})"),
        })?;
        match header.format.as_deref() {
            Some(PARTIAL_FORMAT) => {}
            Some(other) => return Err(format!("its format is `{other}`, not `{PARTIAL_FORMAT}`")),
            None => {
                return Err(format!(
                    "it has no `format` field: it is not the output of `run --partition` (`{PARTIAL_FORMAT}`)"
                ));
            }
        }
        let version = header.version.as_ref().and_then(serde_json::Value::as_u64);
        if version != Some(u64::from(PARTIAL_VERSION)) {
            let v = header
                .version
                .map_or_else(|| "missing".to_owned(), |v| v.to_string());
            return Err(format!(
                "its version is {v}; this rlscript reads version {PARTIAL_VERSION}"
            ));
        }
        let part: PartialReport =
            serde_json::from_str(text).map_err(|e| format!("it is malformed ({e})"))?;
        if Partition::new(part.index, part.count).is_none() {
            return Err(format!(
                "its partition {}/{} is not one of 1/N to N/N",
                part.index, part.count
            ));
        }
        Ok(part)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_sha256_as_sha256sum_prints_it() {
        // `printf abc | sha256sum`
        assert_eq!(
            source_sha256("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn the_options_are_written_back_as_flags() {
        let mut options = RunOptions {
            overrides: Overrides::default(),
            limits: Limits::default(),
        };
        assert_eq!(options.flags(), "");
        options.overrides = Overrides {
            seed: Some(3),
            episodes: None,
            runs: Some(2),
            set: vec![
                String::from("sarsa.step size=0.3"),
                String::from("q.seed=1"),
            ],
            learners: vec![String::from("it's")],
        };
        options.limits.max_steps = 1000;
        assert_eq!(
            options.flags(),
            " --seed 3 --runs 2 --set 'sarsa.step size=0.3' --set q.seed=1 \
             --learner 'it'\\''s' --max-steps 1000"
        );
    }

    #[test]
    fn other_json_is_told_apart_with_a_reason() {
        let cases = [
            ("not json", "not JSON"),
            ("{\"schema\": 2}", "no `format` field"),
            ("{\"format\": \"other\"}", "its format is `other`"),
            (
                "{\"format\": \"rlscript-partial-run\", \"version\": 9}",
                "version is 9",
            ),
            (
                "{\"format\": \"rlscript-partial-run\", \"version\": 1}",
                "malformed",
            ),
            ("[1, 2]", "not the output of `run --partition`"),
            ("{\"format\": 3}", "not the output of `run --partition`"),
            (
                "{\"format\": \"rlscript-partial-run\"}",
                "version is missing",
            ),
        ];
        for (text, why) in cases {
            let error = PartialReport::from_json(text).expect_err(text);
            assert!(error.contains(why), "{text}: {error}");
        }
    }
}
