//! Finding the operators that apply in a state without looking at every operator: each
//! operator is indexed under one of its preconditions, so only those indexed under facts that
//! hold (and those without preconditions) need checking.

use crate::task::{FactId, OpId, State, Task};

/// The operators of a task, indexed under one precondition each.
#[derive(Debug, Clone)]
pub struct SuccessorGenerator {
    /// `by_fact[starts[f]..starts[f + 1]]` are the operators indexed under fact `f`.
    starts: Vec<usize>,
    by_fact: Vec<OpId>,
    /// The operators with no positive precondition, which are candidates in every state.
    unconditioned: Vec<OpId>,
    /// The facts some operator is indexed under, as a state's words.
    indexing: Vec<u64>,
    /// Each operator's key: the precondition it is indexed under.
    keys: Vec<Option<FactId>>,
    /// How many operators have each fact as a precondition, and whether some operator adds or
    /// deletes it: what the keys of operators added later are chosen by.
    uses: Vec<u32>,
    changed: Vec<bool>,
}

impl SuccessorGenerator {
    /// Indexes each operator under the precondition fewest operators have: a fact specific to
    /// few operators (a ball's position rather than a free gripper) tends to rule out the most.
    /// A fact that some operator adds or deletes comes before one none does, whatever their
    /// uses: one no operator changes (a door kept as a fact) holds in every state of the
    /// search or in none, and rules out nothing in a state where it holds.
    pub fn new(task: &Task) -> SuccessorGenerator {
        let mut g = SuccessorGenerator {
            starts: Vec::new(),
            by_fact: Vec::new(),
            unconditioned: Vec::new(),
            indexing: Vec::new(),
            keys: Vec::new(),
            uses: Vec::new(),
            changed: Vec::new(),
        };
        g.grow(task);
        g
    }

    /// Takes in the facts and operators `task` has beyond those this was built for. `task`
    /// must have those first, unchanged, as a shared grounding's task keeps them when it is
    /// extended. The operators found in a state are those a generator built afresh finds;
    /// only the keys of the earlier operators may differ from that one's.
    pub fn grow(&mut self, task: &Task) {
        let facts = task.facts.len();
        let old = self.keys.len();
        self.uses.resize(facts, 0);
        self.changed.resize(facts, false);
        for o in &task.operators[old..] {
            for f in &o.pre {
                self.uses[f.index()] += 1;
            }
            for f in o.add.iter().chain(&o.del) {
                self.changed[f.index()] = true;
            }
        }
        let (uses, changed) = (&self.uses, &self.changed);
        let key = |pre: &[FactId]| pre.iter().copied().min_by_key(|f| (!changed[f.index()], uses[f.index()], *f));
        self.keys.extend(task.operators[old..].iter().map(|o| key(&o.pre)));
        self.index(facts);
    }

    /// The index from the operators' keys.
    fn index(&mut self, facts: usize) {
        let mut starts = vec![0usize; facts + 1];
        self.unconditioned.clear();
        for (i, k) in self.keys.iter().enumerate() {
            match k {
                Some(f) => starts[f.index() + 1] += 1,
                None => self.unconditioned.push(OpId(i as u32)),
            }
        }
        for f in 0..facts {
            starts[f + 1] += starts[f];
        }
        let mut filled = starts.clone();
        let mut by_fact = vec![OpId(0); starts[facts]];
        for (i, k) in self.keys.iter().enumerate() {
            if let Some(f) = k {
                by_fact[filled[f.index()]] = OpId(i as u32);
                filled[f.index()] += 1;
            }
        }
        let mut indexing = vec![0u64; facts.div_ceil(64)];
        for f in 0..facts {
            if starts[f + 1] > starts[f] {
                indexing[f / 64] |= 1 << (f % 64);
            }
        }
        self.starts = starts;
        self.by_fact = by_fact;
        self.indexing = indexing;
    }

    /// Puts into `out` the operators that apply in `state`, by increasing id.
    pub fn applicable(&self, task: &Task, state: &State, out: &mut Vec<OpId>) {
        out.clear();
        out.extend_from_slice(&self.unconditioned);
        for f in state.facts_among(&self.indexing) {
            out.extend_from_slice(&self.by_fact[self.starts[f.index()]..self.starts[f.index() + 1]]);
        }
        out.sort_unstable();
        out.retain(|&op| task.applicable(state, op));
    }
}
