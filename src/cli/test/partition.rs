//! `rlscript test --partition K/N`: a deterministic share of the files, as nextest's
//! `--partition count:K/N`, so that a CI matrix or a job array spreads a suite over machines.

use std::str::FromStr;

/// Partition `index` (1-based) of `count`: file `i` of the sorted list (0-based) belongs to
/// partition `i mod count + 1`, so the partitions are disjoint and together hold every file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition {
    index: usize,
    count: usize,
}

impl Partition {
    /// Whether the file at `position` of the sorted list belongs to this partition.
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

impl FromStr for Partition {
    type Err = String;

    /// `K/N` or `count:K/N`, with 1 <= K <= N.
    fn from_str(text: &str) -> Result<Partition, String> {
        let bad = || {
            format!(
                "`{text}` is not a partition: write `K/N` (or `count:K/N`) with 1 <= K <= N, such as `2/3`"
            )
        };
        let share = text.strip_prefix("count:").unwrap_or(text);
        let (k, n) = share.split_once('/').ok_or_else(bad)?;
        let index: usize = k.parse().map_err(|_| bad())?;
        let count: usize = n.parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Partition { index, count })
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
