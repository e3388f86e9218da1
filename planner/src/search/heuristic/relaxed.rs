//! The delete relaxation of a task, laid out for the heuristics' explorations: negative
//! preconditions and delete effects dropped, two artificial facts added, everything in flat
//! arrays so that an exploration walks memory in order.
//!
//! The artificial facts: `always`, which holds in every state and is the precondition of each
//! operator that has none (so that every operator is triggered by some fact), and `goal`, the
//! sole effect of an artificial goal operator of cost 0 whose preconditions are the goal's
//! facts (so that a goal is one fact, and LM-cut's justification graph has one target).
//!
//! The goal operator is last, its preconditions are at the end of the flat list, and each
//! fact's list of the operators it is a precondition of keeps a spare place at its end: so
//! [`RelaxedTask::set_goal`] changes the goal without building the rest again, and tasks that
//! share their operators (a shared grounding's variants) share one relaxation.

use crate::task::{FactId, OpId, State, Task};

/// A fact or operator of the relaxed task, by index.
pub type Index = u32;

/// The delete relaxation of a task.
#[derive(Debug, Clone)]
pub struct RelaxedTask {
    /// The task's facts, then `always`, then `goal`.
    pub facts: usize,
    pub always: Index,
    pub goal: Index,
    /// The operators with effects (the others cannot help in a relaxation), then the goal
    /// operator, last.
    pub ops: Vec<RelaxedOp>,
    /// The operators' costs, apart so that LM-cut can work on a copy.
    pub costs: Vec<u64>,
    /// The task's facts that no operator adds or deletes, as a state's words: each holds in
    /// every state of a search or in none.
    pub constant: Vec<u64>,
    /// The others, as a state's words.
    pub changing: Vec<u64>,
    /// The constant facts of the states searched, taken (see [`RelaxedTask::hold`]).
    pub held: Option<Held>,
    pre: Vec<Index>,
    add: Vec<Index>,
    /// `pre_of[pre_of_starts[f]..][..pre_of_lens[f]]`: the operators with `f` as precondition,
    /// the goal operator last when `f` is one of its preconditions. There is room for it in
    /// every fact's list: `pre_of_starts[f + 1] - pre_of_starts[f]` is one more than the
    /// operators other than the goal's.
    pre_of_starts: Vec<usize>,
    pre_of_lens: Vec<u32>,
    pre_of: Vec<Index>,
    /// Likewise the operators with `f` as effect.
    achievers_starts: Vec<usize>,
    achievers: Vec<Index>,
    /// The task's operators read so far.
    operators: usize,
}

/// A relaxed operator: ranges into the flat lists of its [`RelaxedTask`].
#[derive(Debug, Clone)]
pub struct RelaxedOp {
    pre: (usize, usize),
    add: (usize, usize),
    /// The task's operator, or `None` for the goal operator.
    pub source: Option<OpId>,
}

impl RelaxedTask {
    pub fn new(task: &Task) -> RelaxedTask {
        let mut relaxed = RelaxedTask {
            facts: 2,
            always: 0,
            goal: 1,
            ops: Vec::new(),
            costs: Vec::new(),
            constant: Vec::new(),
            changing: Vec::new(),
            held: None,
            pre: Vec::new(),
            add: Vec::new(),
            pre_of_starts: Vec::new(),
            pre_of_lens: Vec::new(),
            pre_of: Vec::new(),
            achievers_starts: Vec::new(),
            achievers: Vec::new(),
            operators: 0,
        };
        // The goal operator, that a grown relaxation takes off first.
        relaxed.push_op(&[0], &[1], 0, None);
        // An empty relaxation extended with the whole task.
        relaxed.extend(task);
        relaxed
    }

    /// Takes in the facts and operators `task` has beyond those this was built for, and its
    /// goal. `task` must have those first, unchanged, as a shared grounding's task keeps them
    /// when it is extended; the relaxation is then the one built afresh for `task`, but for
    /// the order of each fact's operators. Only the new operators are read from `task`.
    pub fn extend(&mut self, task: &Task) {
        self.grow(task);
        self.set_goal(&task.goal);
    }

    fn grow(&mut self, task: &Task) {
        let (old_facts, old_ops, n) = (self.facts - 2, self.operators, task.facts.len());
        // `always` and `goal` follow the task's facts: numbered again past the new ones.
        let renumber = |i: &mut Index| {
            if *i as usize >= old_facts {
                *i = index(*i as usize - old_facts + n);
            }
        };
        self.pre.iter_mut().for_each(renumber);
        self.add.iter_mut().for_each(renumber);
        self.facts = n + 2;
        self.always = index(n);
        self.goal = index(n + 1);
        // The goal operator comes off the end, to be put back last; its goal is set again.
        let goal_op = self.ops.pop().expect("a relaxation has its goal operator");
        self.costs.pop();
        self.pre.truncate(goal_op.pre.0);
        self.add.truncate(goal_op.add.0);
        self.held = None;
        let (mut pre, mut add) = (Vec::new(), Vec::new());
        for (i, o) in task.operators.iter().enumerate().skip(old_ops) {
            if !o.add.is_empty() {
                set_into(&o.pre, &mut pre);
                set_into(&o.add, &mut add);
                self.push_op(&pre, &add, o.cost, Some(OpId(index(i))));
            }
        }
        self.operators = task.operators.len();
        let (pre_of_starts, pre_of) = invert(self.facts, self.ops.iter().map(|o| &self.pre[o.pre.0..o.pre.1]), 1);
        self.pre_of_lens = pre_of_starts.windows(2).map(|w| (w[1] - w[0] - 1) as u32).collect();
        self.pre_of_starts = pre_of_starts;
        self.pre_of = pre_of;
        // The goal operator, its preconditions set by `set_goal`.
        self.push_op(&[self.always], &[self.goal], 0, None);
        let (achievers_starts, achievers) = invert(self.facts, self.ops.iter().map(|o| &self.add[o.add.0..o.add.1]), 0);
        self.achievers_starts = achievers_starts;
        self.achievers = achievers;
        let always = self.always as usize;
        self.pre_of_lens[always] += 1;
        self.pre_of[self.pre_of_starts[always + 1] - 1] = self.goal_op();
        grow_constant_facts(&mut self.constant, old_facts, old_ops, task);
        self.changing = self.constant.iter().map(|w| !w).collect();
        if let Some(last) = self.changing.last_mut() {
            let used = n % 64;
            if used != 0 {
                *last &= (1u64 << used) - 1;
            }
        }
    }

    /// Makes `goal`, facts of the task, the goal, in time linear in the old goal and the new.
    pub fn set_goal(&mut self, goal: &[FactId]) {
        let op = self.goal_op();
        let (start, end) = self.ops[op as usize].pre;
        for i in start..end {
            let f = self.pre[i] as usize;
            self.pre_of_lens[f] -= 1;
            debug_assert_eq!(self.pre_of[self.pre_of_starts[f] + self.pre_of_lens[f] as usize], op);
        }
        let mut facts = Vec::with_capacity(goal.len());
        set_into(goal, &mut facts);
        self.pre.truncate(start);
        if facts.is_empty() {
            self.pre.push(self.always);
        } else {
            self.pre.extend_from_slice(&facts);
        }
        self.ops[op as usize].pre = (start, self.pre.len());
        for i in start..self.pre.len() {
            let f = self.pre[i] as usize;
            self.pre_of[self.pre_of_starts[f] + self.pre_of_lens[f] as usize] = op;
            self.pre_of_lens[f] += 1;
        }
        if let Some(mut held) = self.held.take() {
            held.count_goal(self);
            self.held = Some(held);
        }
    }

    /// Takes the constant facts of `state` (and so of every state of a search from it) into
    /// the counts the explorations start from, once for the search.
    pub fn hold(&mut self, state: &State) {
        let bits = Held::bits_of(self, state);
        match self.held.take() {
            Some(mut held) => {
                held.change_to(self, bits);
                self.held = Some(held);
            }
            None => self.held = Some(Held::new(self, bits)),
        }
    }

    /// The artificial goal operator: the last.
    pub fn goal_op(&self) -> Index {
        index(self.ops.len() - 1)
    }

    fn push_op(&mut self, pre: &[Index], add: &[Index], cost: u64, source: Option<OpId>) {
        let pre_start = self.pre.len();
        if pre.is_empty() {
            self.pre.push(self.always);
        } else {
            self.pre.extend_from_slice(pre);
        }
        let add_start = self.add.len();
        self.add.extend_from_slice(add);
        self.ops.push(RelaxedOp { pre: (pre_start, self.pre.len()), add: (add_start, self.add.len()), source });
        self.costs.push(cost);
    }

    /// The operator's preconditions: never empty.
    pub fn pre(&self, op: Index) -> &[Index] {
        let (start, end) = self.ops[op as usize].pre;
        &self.pre[start..end]
    }

    pub fn add(&self, op: Index) -> &[Index] {
        let (start, end) = self.ops[op as usize].add;
        &self.add[start..end]
    }

    /// The operators with `fact` as a precondition.
    pub fn pre_of(&self, fact: Index) -> &[Index] {
        let start = self.pre_of_starts[fact as usize];
        &self.pre_of[start..start + self.pre_of_lens[fact as usize] as usize]
    }

    /// The operators with `fact` as an effect.
    pub fn achievers(&self, fact: Index) -> &[Index] {
        &self.achievers[self.achievers_starts[fact as usize]..self.achievers_starts[fact as usize + 1]]
    }
}

/// The constant facts of the states of a search, and what they leave of each operator's
/// preconditions: an exploration from a state with these constant facts starts from here.
/// Equal when they hold the same facts, whatever their histories.
#[derive(Debug, Clone)]
pub struct Held {
    /// The constant facts that hold, as a state's words.
    pub bits: Vec<u64>,
    pub facts: Vec<Index>,
    /// Each operator's preconditions not among them.
    pub unsatisfied: Vec<u32>,
    /// The operators with none left.
    pub ready: Vec<Index>,
    /// Names these contents: no two `Held`, and no two states of one, share it.
    pub generation: u64,
    /// The latest changes, oldest first: the generation each started from, and the facts and
    /// operators it changed. An exploration set up for one of those generations catches up
    /// by setting just these again.
    pub changes: Vec<Change>,
}

/// What one change of a [`Held`] touched.
#[derive(Debug, Clone)]
pub struct Change {
    pub from: u64,
    /// The facts that came or went.
    pub facts: Vec<Index>,
    /// The operators whose count of unsatisfied preconditions changed.
    pub ops: Vec<Index>,
}

impl PartialEq for Held {
    fn eq(&self, other: &Held) -> bool {
        (&self.bits, &self.facts, &self.unsatisfied, &self.ready)
            == (&other.bits, &other.facts, &other.unsatisfied, &other.ready)
    }
}

impl Eq for Held {}

/// How many changes a [`Held`] remembers: a search makes two (its goal, its constant facts).
const CHANGES_KEPT: usize = 8;

/// A generation not given before.
fn next_generation() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Held {
    pub fn bits_of(relaxed: &RelaxedTask, state: &State) -> Vec<u64> {
        state.words().iter().zip(&relaxed.constant).map(|(w, m)| w & m).collect()
    }

    /// Whether these are the constant facts of `state`, compared word by word.
    pub fn holds_in(&self, relaxed: &RelaxedTask, state: &State) -> bool {
        state.words().iter().zip(&relaxed.constant).zip(&self.bits).all(|((w, m), b)| w & m == *b)
    }

    pub fn new(relaxed: &RelaxedTask, bits: Vec<u64>) -> Held {
        let mut unsatisfied: Vec<u32> =
            (0..relaxed.ops.len()).map(|op| relaxed.pre(op as Index).len() as u32).collect();
        let facts = set_bits(&bits);
        for &f in &facts {
            for &op in relaxed.pre_of(f) {
                unsatisfied[op as usize] -= 1;
            }
        }
        let ready = (0..relaxed.ops.len() as Index).filter(|&op| unsatisfied[op as usize] == 0).collect();
        Held { bits, facts, unsatisfied, ready, generation: next_generation(), changes: Vec::new() }
    }

    /// The changes since generation `from`, if it is this one's or one it remembers.
    pub fn changes_since(&self, from: u64) -> Option<&[Change]> {
        if from == self.generation {
            return Some(&[]);
        }
        self.changes.iter().position(|c| c.from == from).map(|i| &self.changes[i..])
    }

    /// Records a change that touched `facts` and `ops`, as a new generation.
    fn changed(&mut self, facts: Vec<Index>, ops: Vec<Index>) {
        if self.changes.len() == CHANGES_KEPT {
            self.changes.remove(0);
        }
        self.changes.push(Change { from: self.generation, facts, ops });
        self.generation = next_generation();
    }

    /// The same for the constant facts `bits`, changing only what the facts that differ
    /// touch: the states of a shared grounding's variants differ in a few.
    fn change_to(&mut self, relaxed: &RelaxedTask, bits: Vec<u64>) {
        let mut touched = Vec::new();
        let mut flipped = Vec::new();
        for (w, (&old, &new)) in self.bits.iter().zip(&bits).enumerate() {
            let mut changed = old ^ new;
            while changed != 0 {
                let b = changed.trailing_zeros() as usize;
                changed &= changed - 1;
                let f = (w * 64 + b) as Index;
                flipped.push(f);
                let on = new >> b & 1 == 1;
                for &op in relaxed.pre_of(f) {
                    let u = &mut self.unsatisfied[op as usize];
                    *u = if on { *u - 1 } else { *u + 1 };
                    touched.push(op);
                }
            }
        }
        if self.bits != bits {
            self.facts = set_bits(&bits);
        }
        self.bits = bits;
        if flipped.is_empty() {
            return;
        }
        if !touched.is_empty() {
            self.ready.retain(|&op| self.unsatisfied[op as usize] == 0);
            touched.sort_unstable();
            touched.dedup();
            for &op in &touched {
                if self.unsatisfied[op as usize] == 0 && !self.ready.contains(&op) {
                    self.ready.push(op);
                }
            }
            self.ready.sort_unstable();
        }
        self.changed(flipped, touched);
    }

    /// Whether constant fact `f` holds.
    pub fn holds(&self, f: Index) -> bool {
        let f = f as usize;
        f < self.bits.len() * 64 && self.bits[f / 64] >> (f % 64) & 1 == 1
    }

    /// Counts the goal operator's preconditions again, after the goal changed.
    fn count_goal(&mut self, relaxed: &RelaxedTask) {
        let op = relaxed.goal_op();
        let left = relaxed.pre(op).iter().filter(|&&f| !self.holds(f)).count() as u32;
        self.unsatisfied[op as usize] = left;
        self.ready.retain(|&o| o != op);
        if left == 0 {
            // The goal operator is the last.
            self.ready.push(op);
        }
        self.changed(Vec::new(), vec![op]);
    }
}

/// The facts whose bits are set, in order.
fn set_bits(bits: &[u64]) -> Vec<Index> {
    let mut facts = Vec::new();
    for (w, &word) in bits.iter().enumerate() {
        let mut word = word;
        while word != 0 {
            facts.push((w * 64 + word.trailing_zeros() as usize) as Index);
            word &= word - 1;
        }
    }
    facts
}

/// The facts no operator of `task` adds or deletes, one bit each, from those of its first
/// `facts` facts and `operators` operators: the facts and operators after those are taken in.
fn grow_constant_facts(words: &mut Vec<u64>, facts: usize, operators: usize, task: &Task) {
    let n = task.facts.len();
    words.resize(n.div_ceil(64), 0);
    for f in facts..n {
        words[f / 64] |= 1 << (f % 64);
    }
    for o in &task.operators[operators..] {
        for f in o.add.iter().chain(&o.del) {
            words[f.index() / 64] &= !(1u64 << (f.index() % 64));
        }
    }
}

/// `i` as an index into the relaxed task.
fn index(i: usize) -> Index {
    Index::try_from(i).expect("a task's facts and operators are numbered by u32")
}

/// The facts as relaxed indices, sorted and without repeats (which the explorations' counts of
/// unsatisfied preconditions rely on), whether or not the task kept its lists so.
fn set_into(facts: &[FactId], set: &mut Vec<Index>) {
    set.clear();
    set.extend(facts.iter().map(|f| f.0));
    set.sort_unstable();
    set.dedup();
}

/// From each operator's list of facts, each fact's list of operators, as start offsets and
/// one flat list, with `spare` unused places at the end of each fact's list.
fn invert<'a>(
    facts: usize,
    lists: impl Iterator<Item = &'a [Index]> + Clone,
    spare: usize,
) -> (Vec<usize>, Vec<Index>) {
    let mut starts = vec![0usize; facts + 1];
    for s in &mut starts[1..] {
        *s = spare;
    }
    for list in lists.clone() {
        for &f in list {
            starts[f as usize + 1] += 1;
        }
    }
    for f in 0..facts {
        starts[f + 1] += starts[f];
    }
    let mut filled = starts.clone();
    let mut flat = vec![0; starts[facts]];
    for (op, list) in lists.enumerate() {
        for &f in list {
            flat[filled[f as usize]] = index(op);
            filled[f as usize] += 1;
        }
    }
    (starts, flat)
}
