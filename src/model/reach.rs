//! Reachability on the compiled model: which states episodes can enter, under any
//! actions or under one policy. The one graph search the lints, the unbounded-return
//! analysis and the `optimal` expectation share.

use super::Mdp;

impl Mdp {
    /// Per state: whether an episode can enter it, starting from the start distribution
    /// and following outcomes of positive probability, of every allowed action or, with
    /// `policy`, only of the policy's action in each state (`None`: the state acts not).
    ///
    /// A state entered by a terminating outcome counts as reached; nothing follows from
    /// it, since such outcomes lead only to terminal states (which have no outcomes) or
    /// back into the exit cell they leave (`model` module docs).
    #[must_use]
    pub fn reachable(&self, policy: Option<&[Option<usize>]>) -> Vec<bool> {
        let mut seen = vec![false; self.n_states];
        let mut stack: Vec<usize> = self.initial.iter().map(|&(s, _)| s).collect();
        while let Some(s) = stack.pop() {
            if std::mem::replace(&mut seen[s], true) {
                continue;
            }
            let mut follow = |a: usize| {
                for o in self.outcomes(s, a) {
                    if o.prob > 0.0 && !seen[o.next as usize] {
                        stack.push(o.next as usize);
                    }
                }
            };
            match policy {
                Some(policy) => policy[s].into_iter().for_each(&mut follow),
                None => self.allowed_actions(s).for_each(follow),
            }
        }
        seen
    }
}

#[cfg(test)]
mod tests {
    use crate::learn::testkit::Grid;
    use crate::scenario::Action;

    fn states(reached: &[bool]) -> Vec<usize> {
        (0..reached.len()).filter(|&s| reached[s]).collect()
    }

    #[test]
    fn any_action_reaches_every_open_cell_and_the_goal_not_behind_walls() {
        // S . #
        // # G #   the right column is cut off by walls.
        // . # .
        let mdp = Grid::new(&["S.#", "#G#", ".#."]).build();
        assert_eq!(states(&mdp.reachable(None)), vec![0, 1, 4]);
    }

    #[test]
    fn a_policy_reaches_only_where_its_actions_lead() {
        let mdp = Grid::new(&["S..G"]).build();
        let right = mdp.actions.iter().position(|&a| a == Action::Right);
        let left = mdp.actions.iter().position(|&a| a == Action::Left);
        // Right from the start, then left: the search stops at the second cell.
        let policy = [right, left, right, None];
        assert_eq!(states(&mdp.reachable(Some(&policy))), vec![0, 1]);
        let policy = [right, right, right, None];
        assert_eq!(states(&mdp.reachable(Some(&policy))), vec![0, 1, 2, 3]);
        assert_eq!(states(&mdp.reachable(None)), vec![0, 1, 2, 3]);
    }
}
