//! Changing environments: one [`Mdp`] per map (`grid after N steps`), on the same states.
//!
//! Every map has the first grid's size, so state `row * cols + col` is the same cell in
//! each; a cell that is a wall in one map and floor in another is a state of every map
//! (a wall state has no outcomes and allows nothing, as in any model). The scenario's
//! `cells` is the final map, compiled as the model itself; the maps before it are
//! compiled the same way into [`Mdp::earlier`], in order. Planners read the model itself
//! (the final map); training steps in each map in turn (`learn::run`).

use super::{Mdp, TooLarge, compile_map};
use crate::scenario::Scenario;
use std::borrow::Cow;

/// A map of a changing environment before the final one.
#[derive(Debug, Clone, PartialEq)]
pub struct EarlierMdp {
    /// Its model (with no earlier maps of its own).
    pub mdp: Mdp,
    /// The run's step count at which the next map takes effect.
    pub until: u64,
}

/// The models of `scenario.earlier`, within what is left of `max_outcomes` once the final
/// map has `used` outcomes.
pub(super) fn compile_earlier(
    scenario: &Scenario,
    max_outcomes: u64,
    mut used: u64,
) -> Result<Vec<EarlierMdp>, TooLarge> {
    if scenario.earlier.is_empty() {
        return Ok(Vec::new());
    }
    let mut map = Scenario {
        learners: Vec::new(),
        expectations: Vec::new(),
        earlier: Vec::new(),
        ..scenario.clone()
    };
    let mut out = Vec::with_capacity(scenario.earlier.len());
    for earlier in &scenario.earlier {
        map.cells.clone_from(&earlier.cells);
        let mdp = compile_map(&map, max_outcomes.saturating_sub(used)).map_err(|e| TooLarge {
            outcomes: e.outcomes.saturating_add(used),
            states: e.states,
        })?;
        used = used.saturating_add(mdp.outcomes.len() as u64);
        out.push(EarlierMdp {
            mdp,
            until: earlier.until,
        });
    }
    Ok(out)
}

impl Mdp {
    /// The model as a learner's tables see it: in a changing environment, each state
    /// allows the actions some map allows there (a map allows either none or the same
    /// ones: the checker keeps exits as they are), so a table has a row for every cell
    /// the agent can stand on in some map. Otherwise the model itself.
    #[must_use]
    pub fn learner_view(&self) -> Cow<'_, Mdp> {
        if self.earlier.is_empty() {
            return Cow::Borrowed(self);
        }
        let mut view = self.clone();
        for earlier in &self.earlier {
            for (mask, m) in view.allowed.iter_mut().zip(&earlier.mdp.allowed) {
                *mask |= m;
            }
        }
        Cow::Owned(view)
    }

    /// The map a run steps in after `steps` steps: the first earlier map whose `until`
    /// is later, or the final one.
    #[must_use]
    pub fn map_at(&self, steps: u64) -> &Mdp {
        self.earlier
            .iter()
            .find(|e| steps < e.until)
            .map_or(self, |e| &e.mdp)
    }
}
