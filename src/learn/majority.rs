//! The runs' greedy policies summed up: per state the [`Majority`] action and how many
//! runs agree with it, and which runs follow the same policy.
//!
//! On a large model this reads every run's policy (16 bytes a state) once, into one byte
//! a state and run ([`compact`]), and works on those: comparing policies entry by entry
//! read them again for every comparison, several times the memory traffic of the
//! counting. A policy with an action that does not fit a byte (none that training
//! gives: masks have 16 bits) is read as it is, with the same result.

use super::RunResult;

/// The runs' greedy policies summed up per state.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Majority {
    /// Per state, the action most runs' greedy policies take (the first in declared
    /// order among equally common ones); `None` where no run has a choice.
    pub policy: Vec<Option<usize>>,
    /// Per state, how many runs take that action.
    pub agreeing: Vec<u32>,
    /// How many runs there are.
    pub runs: u32,
    /// Per run, which of the distinct greedy policies it follows, numbered from 0 in
    /// order of first appearance: runs with equal numbers have equal policies.
    pub class: Vec<u32>,
}

impl Majority {
    /// The majority of `runs`' greedy policies.
    #[must_use]
    pub fn of(runs: &[RunResult]) -> Majority {
        let n_states = runs.first().map_or(0, |r| r.policy.len());
        let ((policy, agreeing), class) = if let Some(codes) = compact(runs) {
            let counted = majorities(n_states, runs.len(), |r, s| decode(codes[r][s]));
            (counted, classes(&codes))
        } else {
            let counted = majorities(n_states, runs.len(), |r, s| runs[r].policy[s]);
            (
                counted,
                classes(&runs.iter().map(|r| &r.policy).collect::<Vec<_>>()),
            )
        };
        // runs are counted in u32
        Majority {
            policy,
            agreeing,
            runs: runs.len() as u32,
            class,
        }
    }

    /// How many distinct greedy policies the runs follow.
    #[must_use]
    pub fn distinct(&self) -> usize {
        self.class.iter().max().map_or(0, |&c| c as usize + 1)
    }

    /// Whether every run takes the majority action in `s` (true where there is no choice).
    #[must_use]
    pub fn unanimous(&self, s: usize) -> bool {
        self.policy[s].is_none() || self.agreeing[s] == self.runs
    }

    /// Whether more than half of the runs take the majority action in `s` (true where
    /// there is no choice).
    #[must_use]
    pub fn has_majority(&self, s: usize) -> bool {
        self.policy[s].is_none() || 2 * u64::from(self.agreeing[s]) > u64::from(self.runs)
    }
}

/// Each run's policy a byte a state: 0 for `None`, `a + 1` for `Some(a)`. `None` when an
/// action does not fit (254 and above).
fn compact(runs: &[RunResult]) -> Option<Vec<Vec<u8>>> {
    // A plain map, which the compiler vectorises (a flag set in it, or an early exit, made
    // it several times slower); 255 marks what does not fit, found afterwards in the bytes.
    let codes: Vec<Vec<u8>> = runs
        .iter()
        .map(|r| {
            r.policy
                .iter()
                .map(|&a| match a {
                    None => 0,
                    // At most 254 + 1: the cast does not truncate.
                    Some(a) => a.min(254) as u8 + 1,
                })
                .collect()
        })
        .collect();
    codes.iter().all(|c| !c.contains(&u8::MAX)).then_some(codes)
}

/// The choice a byte of [`compact`] stands for.
fn decode(code: u8) -> Option<usize> {
    code.checked_sub(1).map(usize::from)
}

/// Per state, the action most of the `n_runs` runs take by `choice(run, state)` (the
/// first in declared order among equally common ones; `None` when no run has a choice)
/// and how many take it.
fn majorities(
    n_states: usize,
    n_runs: usize,
    choice: impl Fn(usize, usize) -> Option<usize>,
) -> (Vec<Option<usize>>, Vec<u32>) {
    let mut policy = Vec::with_capacity(n_states);
    let mut agreeing = Vec::with_capacity(n_states);
    for s in 0..n_states {
        let (a, n) = majority_at(n_runs, |r| choice(r, s));
        policy.push(a);
        agreeing.push(n);
    }
    (policy, agreeing)
}

/// The majority of one state: [`majorities`].
#[inline]
fn majority_at(n_runs: usize, choice: impl Fn(usize) -> Option<usize>) -> (Option<usize>, u32) {
    if n_runs == 0 {
        return (None, 0);
    }
    // Most states of a large model are ones where every run takes the same action (the
    // first, on rows no run ever updated): no counting.
    let first = choice(0);
    if (1..n_runs).all(|r| choice(r) == first) {
        // runs are counted in u32
        return (first.map(|a| a.min(15)), first.map_or(0, |_| n_runs as u32));
    }
    let mut counts = [0u32; 16];
    for a in (0..n_runs).filter_map(&choice) {
        counts[a.min(15)] += 1;
    }
    // `max_by_key` keeps the last of equals; reversing keeps the first.
    let (a, &n) = counts
        .iter()
        .enumerate()
        .rev()
        .max_by_key(|&(_, n)| *n)
        .unwrap_or((0, &0));
    ((n > 0).then_some(a), n)
}

/// Each run's policy class, numbered in order of first appearance.
fn classes<P: AsRef<[T]>, T: Ord>(policies: &[P]) -> Vec<u32> {
    let policy = |r: usize| policies[r].as_ref();
    let mut order: Vec<usize> = (0..policies.len()).collect();
    order.sort_by(|&a, &b| policy(a).cmp(policy(b)).then(a.cmp(&b)));
    // The first run of each group of equal policies names the group.
    let mut leader = vec![0usize; policies.len()];
    for (i, &r) in order.iter().enumerate() {
        leader[r] = if i > 0 && policy(order[i - 1]) == policy(r) {
            leader[order[i - 1]]
        } else {
            r
        };
    }
    let mut number = vec![u32::MAX; policies.len()];
    let mut next = 0;
    leader
        .iter()
        .map(|&l| {
            if number[l] == u32::MAX {
                number[l] = next;
                next += 1;
            }
            number[l]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::StopReason;

    fn run(policy: &[Option<usize>]) -> RunResult {
        RunResult {
            v: vec![0.0; policy.len()],
            policy: policy.to_vec(),
            best: vec![0; policy.len()],
            episodes: Vec::new(),
            steps: 0,
            stop: StopReason::Episodes,
            cumulative: Vec::new(),
            optimal: Vec::new(),
        }
    }

    #[test]
    fn the_majority_counts_each_state_and_numbers_the_policies() {
        let policies: [&[Option<usize>]; 4] = [
            &[Some(1), Some(0), None, Some(4)],
            &[Some(2), Some(0), None, Some(4)],
            &[Some(1), Some(0), None, Some(4)],
            &[Some(2), Some(3), None, Some(4)],
        ];
        let runs = policies.map(run);
        let m = Majority::of(&runs);
        // State 0: two runs each for actions 1 and 2; the first in order wins.
        assert_eq!(m.policy, vec![Some(1), Some(0), None, Some(4)]);
        assert_eq!(m.agreeing, vec![2, 3, 0, 4]);
        assert_eq!(m.class, vec![0, 1, 0, 2]);
        assert_eq!(m.distinct(), 3);
        assert!(!m.unanimous(0) && !m.unanimous(1) && m.unanimous(2) && m.unanimous(3));
        assert!(compact(&runs).is_some());
        // An action too large for a byte: the policies are read as they are, the same way.
        let mut large = runs.clone();
        for r in &mut large {
            r.policy.push(Some(300));
        }
        assert!(compact(&large).is_none());
        let m2 = Majority::of(&large);
        assert_eq!(m2.policy[..4], m.policy[..]);
        assert_eq!(m2.agreeing[..4], m.agreeing[..]);
        assert_eq!((m2.policy[4], m2.agreeing[4]), (Some(15), 4));
        assert_eq!(m2.class, m.class);
    }

    #[test]
    fn a_byte_stands_for_one_choice() {
        for a in [None, Some(0), Some(15), Some(253)] {
            let runs = [run(&[a])];
            let codes = compact(&runs).expect("fits a byte");
            assert_eq!(decode(codes[0][0]), a);
        }
        assert!(compact(&[run(&[Some(254)])]).is_none());
        assert!(compact(&[run(&[Some(0)]), run(&[Some(usize::MAX)])]).is_none());
    }

    #[test]
    fn no_runs_have_no_majority() {
        let m = Majority::of(&[]);
        assert!(m.policy.is_empty() && m.class.is_empty());
        assert_eq!(m.distinct(), 0);
    }
}
