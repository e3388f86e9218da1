//! The grounded task a search works on: facts and operators numbered densely, a state as a bit
//! set of the facts that hold. Semantics are STRIPS with negative preconditions and costs: an
//! operator applies when its `pre` facts hold and its `pre_false` facts do not; its successor
//! drops `del` and then adds `add` (an atom both deleted and added holds after, as PDDL has
//! it); the goal holds when its `goal` facts hold and its `goal_false` facts do not.

use std::fmt;

/// A grounded atom, by number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FactId(pub u32);

/// A grounded action, by number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct OpId(pub u32);

impl FactId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl OpId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A grounded action.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Operator {
    /// As a plan prints it: `(name arg1 arg2)`, in lower case.
    pub name: String,
    /// Sorted, without repeats, as are the other lists.
    pub pre: Vec<FactId>,
    pub pre_false: Vec<FactId>,
    pub add: Vec<FactId>,
    pub del: Vec<FactId>,
    /// 1 for every action of a domain without action costs.
    pub cost: u64,
}

/// A grounded planning task.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Task {
    /// Each fact as an atom prints: `(at truck1 depot)`.
    pub facts: Vec<String>,
    pub operators: Vec<Operator>,
    /// The facts true at the start, sorted.
    pub init: Vec<FactId>,
    pub goal: Vec<FactId>,
    pub goal_false: Vec<FactId>,
}

/// The facts that hold, one bit each.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct State {
    words: Box<[u64]>,
}

impl State {
    /// No fact holds, of `facts` facts.
    pub fn empty(facts: usize) -> State {
        State { words: vec![0; facts.div_ceil(64)].into_boxed_slice() }
    }

    pub fn holds(&self, f: FactId) -> bool {
        self.words[f.index() / 64] >> (f.index() % 64) & 1 == 1
    }

    pub fn set(&mut self, f: FactId, on: bool) {
        let (w, b) = (f.index() / 64, f.index() % 64);
        if on {
            self.words[w] |= 1 << b;
        } else {
            self.words[w] &= !(1 << b);
        }
    }

    /// The facts as bits: fact `f` is bit `f % 64` of word `f / 64`.
    pub fn words(&self) -> &[u64] {
        &self.words
    }

    /// The facts that hold and whose bits are set in `mask` (words as [`State::words`]), in
    /// order: a few among many without looking at every one.
    pub fn facts_among<'a>(&'a self, mask: &'a [u64]) -> impl Iterator<Item = FactId> + 'a {
        self.words.iter().zip(mask).enumerate().flat_map(|(w, (&word, &m))| {
            let mut bits = word & m;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    FactId((w * 64 + b) as u32)
                })
            })
        })
    }

    /// The facts that hold, in order.
    pub fn facts(&self) -> impl Iterator<Item = FactId> + '_ {
        self.words.iter().enumerate().flat_map(|(w, &word)| {
            (0..64).filter(move |b| word >> b & 1 == 1).map(move |b| FactId((w * 64 + b) as u32))
        })
    }
}

impl Task {
    pub fn initial_state(&self) -> State {
        let mut s = State::empty(self.facts.len());
        for &f in &self.init {
            s.set(f, true);
        }
        s
    }

    pub fn operator(&self, op: OpId) -> &Operator {
        &self.operators[op.index()]
    }

    pub fn applicable(&self, state: &State, op: OpId) -> bool {
        let o = self.operator(op);
        o.pre.iter().all(|&f| state.holds(f)) && !o.pre_false.iter().any(|&f| state.holds(f))
    }

    /// The state after `op`, which must be applicable.
    pub fn apply(&self, state: &State, op: OpId) -> State {
        let o = self.operator(op);
        let mut next = state.clone();
        for &f in &o.del {
            next.set(f, false);
        }
        for &f in &o.add {
            next.set(f, true);
        }
        next
    }

    pub fn is_goal(&self, state: &State) -> bool {
        self.goal.iter().all(|&f| state.holds(f)) && !self.goal_false.iter().any(|&f| state.holds(f))
    }

    /// The cost of a sequence of operators.
    pub fn cost(&self, plan: &[OpId]) -> u64 {
        plan.iter().map(|&op| self.operator(op).cost).sum()
    }
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} facts, {} operators", self.facts.len(), self.operators.len())
    }
}
