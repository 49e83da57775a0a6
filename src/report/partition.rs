//! `--partition K/N`: a deterministic share, as nextest's `--partition count:K/N`, so that a
//! CI matrix or a job array spreads the work over machines: of the sorted files for
//! `rlscript test`, of the learners in file order (every point of a sweep) for `run`.

use std::str::FromStr;

/// Partition `index` (1-based) of `count`: item `i` of the list (0-based) belongs to
/// partition `i mod count + 1`, so the partitions are disjoint and together hold every item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition {
    index: usize,
    count: usize,
}

impl Partition {
    /// Partition `index` of `count`; `None` unless `1 <= index <= count`.
    #[must_use]
    pub fn new(index: usize, count: usize) -> Option<Partition> {
        (1..=count)
            .contains(&index)
            .then_some(Partition { index, count })
    }

    /// K, from 1.
    #[must_use]
    pub fn index(self) -> usize {
        self.index
    }

    /// N.
    #[must_use]
    pub fn count(self) -> usize {
        self.count
    }

    /// Whether the item at `position` of the list belongs to this partition.
    #[must_use]
    pub fn holds(self, position: usize) -> bool {
        position % self.count + 1 == self.index
    }

    /// The first partition also reports the paths that name no file (unreadable, or
    /// without a `*.rlgrid`), so that they are reported once over all partitions.
    #[must_use]
    pub fn is_first(self) -> bool {
        self.index == 1
    }
}

impl std::fmt::Display for Partition {
    /// `K/N`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Partition {
    type Err = String;

    /// `K/N` or `count:K/N`, with 1 <= K <= N.
    fn from_str(text: &str) -> Result<Partition, String> {
        // `K/N`, and nextest's spelling of the same.
        let bad = || {
            format!(
                "`{text}` is not a partition: write `K/N` (or `count:K/N`) with 1 <= K <= N, such as `2/3`"
            )
        };
        let share = text.strip_prefix("count:").unwrap_or(text);
        let (k, n) = share.split_once('/').ok_or_else(bad)?;
        let index: usize = k.parse().map_err(|_| bad())?;
        let count: usize = n.parse().map_err(|_| bad())?;
        Partition::new(index, count).ok_or_else(bad)
    }
}

#[cfg(test)]
mod tests {
    use super::Partition;

    #[test]
    fn reads_both_spellings_and_refuses_the_rest() {
        let p: Partition = "2/3".parse().expect("valid");
        assert_eq!(p, "count:2/3".parse().expect("valid"));
        for bad in [
            "0/3", "4/3", "1/0", "3", "a/b", "count:", "1/3/4", "-1/3", "hash:1/3",
        ] {
            assert!(bad.parse::<Partition>().is_err(), "{bad}");
        }
    }

    #[test]
    fn every_position_is_in_exactly_one_partition() {
        for count in 1..6 {
            let parts: Vec<Partition> = (1..=count)
                .map(|k| format!("{k}/{count}").parse().expect("valid"))
                .collect();
            for position in 0..20 {
                let holders = parts.iter().filter(|p| p.holds(position)).count();
                assert_eq!(holders, 1, "position {position} of {count}");
            }
        }
    }
}
