//! The Markov chain a fixed policy induces on an [`Mdp`], and its strongly connected
//! components in the order exact evaluation needs them (successors first).
//!
//! Edges are flat (compressed rows per state). An edge `ends` the episode when its
//! outcome terminates or when it leads to a dead end: a state where the policy has
//! no allowed action (terminal, wall, or no action given). Dead ends have no edges.

use super::Policy;
use crate::model::Mdp;

#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    pub prob: f64,
    pub reward: f64,
    pub next: u32,
    /// The episode ends with this edge (terminated, or next is a dead end).
    pub ends: bool,
    pub success: bool,
}

/// The chain of one policy: `edges[start[s]..start[s + 1]]` leave `s`.
pub(crate) struct Chain {
    pub start: Vec<usize>,
    pub edges: Vec<Edge>,
}

impl Chain {
    #[inline]
    pub fn edges(&self, s: usize) -> &[Edge] {
        &self.edges[self.start[s]..self.start[s + 1]]
    }

    pub fn n_states(&self) -> usize {
        self.start.len() - 1
    }

    pub fn build(mdp: &Mdp, policy: Policy<'_>) -> Chain {
        let n = mdp.n_states;
        let acts = |s: usize, f: &mut dyn FnMut(usize, f64)| {
            if mdp.terminal[s] || mdp.wall[s] {
                return;
            }
            match policy {
                Policy::Deterministic(p) => {
                    if let Some(a) = p[s].filter(|&a| a < mdp.n_actions && mdp.is_allowed(s, a)) {
                        f(a, 1.0);
                    }
                }
                Policy::Stochastic(probs) => {
                    for a in super::mask_actions(mdp.allowed[s]) {
                        let pa = probs[s * mdp.n_actions + a];
                        if pa > 0.0 {
                            f(a, pa);
                        }
                    }
                }
            }
        };
        let mut dead = vec![true; n];
        for (s, d) in dead.iter_mut().enumerate() {
            acts(s, &mut |_, _| *d = false);
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut edges = Vec::with_capacity(n * 2);
        start.push(0);
        for s in 0..n {
            acts(s, &mut |a, pa| {
                for o in mdp.outcomes(s, a) {
                    let prob = pa * o.prob;
                    if prob > 0.0 {
                        edges.push(Edge {
                            prob,
                            reward: o.reward,
                            next: o.next,
                            ends: o.terminated || dead[o.next as usize],
                            success: o.success,
                        });
                    }
                }
            });
            start.push(edges.len());
        }
        Chain { start, edges }
    }
}

/// Strongly connected components of the chain's continuing edges, as a flat list of
/// states and the bounds of each component, in Tarjan's completion order: every
/// component comes after all the components it can reach.
pub(crate) struct Components {
    pub states: Vec<u32>,
    pub bounds: Vec<usize>,
    /// The component number of each state (its position in completion order).
    pub of_state: Vec<u32>,
}

impl Components {
    pub fn iter(&self) -> impl Iterator<Item = &[u32]> {
        self.bounds.windows(2).map(|w| &self.states[w[0]..w[1]])
    }

    /// Per state: the chain may run forever from it (it can reach a closed component).
    pub fn may_run_forever(&self, chain: &Chain) -> Vec<bool> {
        let mut forever = vec![false; chain.n_states()];
        for comp in self.iter() {
            let leaks = comp.iter().any(|&s| {
                chain
                    .edges(s as usize)
                    .iter()
                    .any(|e| !e.ends && forever[e.next as usize])
            });
            if leaks || self.is_closed(chain, comp) {
                for &s in comp {
                    forever[s as usize] = true;
                }
            }
        }
        forever
    }

    /// No edge of the component ends the episode or leaves it, and it has an edge:
    /// once entered, it is never left.
    pub fn is_closed(&self, chain: &Chain, comp: &[u32]) -> bool {
        let id = self.of_state[comp[0] as usize];
        let mut any = false;
        for &s in comp {
            for e in chain.edges(s as usize) {
                any = true;
                if e.ends || self.of_state[e.next as usize] != id {
                    return false;
                }
            }
        }
        any
    }

    /// Iterative Tarjan (no recursion, so a million-state path cannot overflow the stack).
    pub fn of(chain: &Chain) -> Components {
        let n = chain.n_states();
        let mut t = Tarjan {
            index: vec![UNSEEN; n],
            low: vec![0; n],
            on_stack: vec![false; n],
            stack: Vec::new(),
            calls: Vec::new(),
            counter: 0,
        };
        let mut out = Components {
            states: Vec::with_capacity(n),
            bounds: vec![0],
            of_state: vec![0; n],
        };
        for root in 0..n {
            if t.index[root] == UNSEEN {
                t.visit(chain, root);
                t.run(chain, &mut out);
            }
        }
        out
    }
}

const UNSEEN: u32 = u32::MAX;

struct Tarjan {
    index: Vec<u32>,
    low: Vec<u32>,
    on_stack: Vec<bool>,
    stack: Vec<u32>,
    /// The explicit call stack: a state and the position of its next edge.
    calls: Vec<(u32, usize)>,
    counter: u32,
}

// state numbers fit u32, as in `Outcome::next`
impl Tarjan {
    fn visit(&mut self, chain: &Chain, v: usize) {
        self.index[v] = self.counter;
        self.low[v] = self.counter;
        self.counter += 1;
        self.stack.push(v as u32);
        self.on_stack[v] = true;
        self.calls.push((v as u32, chain.start[v]));
    }

    fn run(&mut self, chain: &Chain, out: &mut Components) {
        while let Some(&(v, pos)) = self.calls.last() {
            let v = v as usize;
            if pos < chain.start[v + 1] {
                if let Some(top) = self.calls.last_mut() {
                    top.1 += 1;
                }
                let e = chain.edges[pos];
                if e.ends {
                    continue;
                }
                let w = e.next as usize;
                if self.index[w] == UNSEEN {
                    self.visit(chain, w);
                } else if self.on_stack[w] {
                    self.low[v] = self.low[v].min(self.index[w]);
                }
                continue;
            }
            self.calls.pop();
            if let Some(&(u, _)) = self.calls.last() {
                let u = u as usize;
                self.low[u] = self.low[u].min(self.low[v]);
            }
            if self.low[v] == self.index[v] {
                let id = (out.bounds.len() - 1) as u32;
                while let Some(w) = self.stack.pop() {
                    self.on_stack[w as usize] = false;
                    out.of_state[w as usize] = id;
                    out.states.push(w);
                    if w as usize == v {
                        break;
                    }
                }
                out.bounds.push(out.states.len());
            }
        }
    }
}
