//! Grounding by relaxed reachability: the atoms reachable from the initial state when deletes
//! are ignored, and every action instance whose positive preconditions are among them. It is
//! semi-naive: each atom, when first reached, is joined with the action schemas that have a
//! precondition on its predicate, the other preconditions looked up among the atoms reached so
//! far through an index by predicate, argument position and object. Static predicates (in no
//! action's effects) are evaluated here and left out of the task; so are negative preconditions
//! on atoms that are never reached, which always hold.
//!
//! [`ground_shared`] grounds once for variants of a problem that differ only in their initial
//! states (a planner asked for several agents, each from where it stands): it grounds from the
//! union of their initial states, and keeps as facts the atoms of static predicates that some
//! variant has and the problem does not, so that each variant's task is the shared operators
//! with its own initial state and goal ([`Shared::task`]). An operator that no variant can apply
//! costs only memory; a variant's search never reaches it.
//!
//! A shared grounding also serves the problem it was made for with other objects and atoms
//! added, and some of its facts left out ([`Shared::extend_with`]), in place of those added
//! and left out before; and the problem itself may grow ([`Shared::add_to_problem`]). What is
//! new is reached and the fixpoint goes on from where it stopped, so a planner called again
//! and again on a slowly changing world (the centre, every step) grounds its unchanging part
//! once and then only what is new. The static atoms added before must still be there; the
//! predicates named when it was made ([`ground_shared_keeping`]) are kept as facts instead, so
//! that their atoms may come and go.
//!
//! The domain and problem must have passed [`crate::check`]: names here are looked up without
//! diagnostics, and a name that is missing makes grounding fail with [`GroundError`].

mod grounder;
mod outcome;

use crate::ast::{Atom, Domain, Literal, Problem, Typed};
use crate::task::{FactId, Task};
use grounder::{Grounder, Key};
pub use outcome::{GroundError, GroundStats};
use rustc_hash::FxHashSet as HashSet;

/// Grounds a checked domain and problem.
pub fn ground(domain: &Domain, problem: &Problem) -> Result<(Task, GroundStats), GroundError> {
    let (mut shared, stats) = ground_shared(domain, problem, &[])?;
    shared.task(&[], &problem.goal)?;
    Ok((shared.task, stats))
}

/// Grounds a checked domain and problem for every variant of it whose initial state adds the
/// atoms of one of `variants` to the problem's (see the module docs). The atoms are of the
/// problem's objects.
pub fn ground_shared(
    domain: &Domain,
    problem: &Problem,
    variants: &[&[Atom]],
) -> Result<(Shared, GroundStats), GroundError> {
    ground_shared_keeping(domain, problem, variants, &[])
}

/// [`ground_shared`], keeping the atoms of the static predicates named in `as_facts` as facts
/// of the task, so that later additions may lack some of them ([`Shared::extend_with`]). It
/// costs a state one bit for each.
pub fn ground_shared_keeping(
    domain: &Domain,
    problem: &Problem,
    variants: &[&[Atom]],
    as_facts: &[&str],
) -> Result<(Shared, GroundStats), GroundError> {
    let mut shared = Shared {
        grounder: Grounder::new(domain, problem, as_facts)?,
        task: Task {
            facts: Vec::new(),
            operators: Vec::new(),
            init: Vec::new(),
            goal: Vec::new(),
            goal_false: Vec::new(),
        },
        base: HashSet::default(),
        added: HashSet::default(),
        added_static: Vec::new(),
        left_out: HashSet::default(),
        base_init: Vec::new(),
        common_init: Vec::new(),
        never: None,
    };
    let g = &mut shared.grounder;
    let mut plan = g.plan(domain, problem.all_objects(domain), &problem.init, variants, true)?;
    g.apply_plan(domain, &mut plan);
    let stats = g.reach_all(&plan, &mut shared.task);
    shared.base_init = plan.common.iter().filter_map(|k| g.fact_id(k)).collect();
    shared.base_init.sort_unstable();
    shared.base_init.dedup();
    shared.base = plan.common;
    shared.set_init();
    Ok((shared, stats))
}

/// A grounding shared by variants of a problem (see the module docs).
#[derive(Debug, Clone)]
pub struct Shared {
    grounder: Grounder,
    task: Task,
    /// The problem's own initial atoms.
    base: HashSet<Key>,
    /// The atoms added to them ([`Shared::extend_with`]), and those of them that the operators
    /// were grounded on, which later additions must keep.
    added: HashSet<Key>,
    added_static: Vec<Key>,
    /// The problem's facts left out of the initial state for now.
    left_out: HashSet<FactId>,
    /// The initial facts of the problem, sorted (a large map's are many, and merged with the
    /// few added each time), and of both.
    base_init: Vec<FactId>,
    common_init: Vec<FactId>,
    /// The fact no operator adds, for a goal that cannot hold.
    never: Option<FactId>,
}

impl Shared {
    /// The task of the variant whose initial state adds `variant` to the problem's, with `goal`
    /// as its goal. The operators are the same for every variant; the task is reused.
    pub fn task(&mut self, variant: &[Atom], goal: &[Literal]) -> Result<&Task, GroundError> {
        self.task_leaving_out(variant, &[], goal)
    }

    /// As [`Shared::task`], with the atoms `left_out` taken out of this variant's initial
    /// state: the same problem with fewer means (a road that may not be left, a refuge that
    /// is not one), for a plan that does without them. They must be facts of the task (kept
    /// as facts, or of predicates that actions change); a static atom grounded away cannot be
    /// left out. One that was never reached is not there to take out.
    pub fn task_leaving_out(
        &mut self,
        variant: &[Atom],
        left_out: &[Atom],
        goal: &[Literal],
    ) -> Result<&Task, GroundError> {
        let g = &self.grounder;
        let mut removed = Vec::with_capacity(left_out.len());
        for a in left_out {
            let key = g.key(a)?;
            if !g.is_fact(&key) {
                return Err(GroundError::NotLeftOut(a.to_string()));
            }
            removed.extend(g.fact_id(&key));
        }
        let mut own: HashSet<Key> = HashSet::with_capacity_and_hasher(variant.len(), Default::default());
        let mut facts = Vec::with_capacity(variant.len());
        for a in variant {
            let key = g.key(a)?;
            if g.is_fact(&key) {
                match g.fact_id(&key) {
                    Some(f) => facts.push(f),
                    None => return Err(GroundError::NotGrounded(a.to_string())),
                }
            } else if !self.is_common(&key) {
                return Err(GroundError::NotGrounded(a.to_string()));
            }
            own.insert(key);
        }
        facts.sort_unstable();
        facts.dedup();
        // The problem's facts are many and sorted, the variant's few: merged, not sorted again.
        let mut init = merge(&self.common_init, &facts);
        if !removed.is_empty() {
            init.retain(|f| !removed.contains(f));
        }
        let (mut positive, mut negative) = (Vec::new(), Vec::new());
        let mut impossible = false;
        for l in goal {
            match l {
                Literal::Holds(a) | Literal::NotHolds(a) => {
                    let holds = matches!(l, Literal::Holds(_));
                    let Ok(key) = g.key(a) else {
                        impossible |= holds;
                        continue;
                    };
                    if g.is_fact(&key) {
                        match (g.fact_id(&key), holds) {
                            (Some(f), true) => positive.push(f),
                            (Some(f), false) => negative.push(f),
                            // Never reached: it never holds.
                            (None, true) => impossible = true,
                            (None, false) => {}
                        }
                    } else {
                        let initially = self.is_common(&key) || own.contains(&key);
                        impossible |= initially != holds;
                    }
                }
                Literal::Equal(x, y) => impossible |= x.name().text != y.name().text,
                Literal::NotEqual(x, y) => impossible |= x.name().text == y.name().text,
            }
        }
        if impossible {
            let task = &mut self.task;
            let never = *self.never.get_or_insert_with(|| {
                task.facts.push("(the goal cannot hold)".to_string());
                FactId(task.facts.len() as u32 - 1)
            });
            positive.push(never);
        }
        positive.sort_unstable();
        positive.dedup();
        negative.sort_unstable();
        negative.dedup();
        self.task.init = init;
        self.task.goal = positive;
        self.task.goal_false = negative;
        Ok(&self.task)
    }

    /// The task as last set by [`Shared::task`].
    pub fn current(&self) -> &Task {
        &self.task
    }

    /// Adds `objects` and `init` to the problem this grounding was made for, for good, and
    /// reaches what is new; `domain` is the domain it was made with. As with
    /// [`Shared::extend_with`], new objects may not be taken by a parameter that no positive
    /// precondition binds, and a new static atom may not be on a predicate that some action's
    /// precondition negates; otherwise it is [`GroundError::NotExtensible`], and the grounding
    /// is as it was.
    pub fn add_to_problem(
        &mut self,
        domain: &Domain,
        objects: &[Typed],
        init: &[Atom],
    ) -> Result<GroundStats, GroundError> {
        let g = &mut self.grounder;
        let mut plan = g.plan(domain, objects.iter(), init, &[], false)?;
        g.apply_plan(domain, &mut plan);
        let stats = g.reach_all(&plan, &mut self.task);
        let mut fresh: Vec<FactId> =
            plan.common_keys.iter().filter(|k| !self.base.contains(*k)).filter_map(|k| g.fact_id(k)).collect();
        fresh.sort_unstable();
        fresh.dedup();
        self.base_init = merge(&self.base_init, &fresh);
        self.base.extend(plan.common);
        self.set_init();
        Ok(stats)
    }

    /// Makes this the grounding of the problem it was made for with `objects` and `init` added
    /// and the atoms `without` left out (in place of what was added and left out before), and
    /// of `variants` of that; `domain` is the domain it was made with. Only what is new is
    /// reached. The additions must keep:
    /// - every object they had, of the same type; new objects only where no action has a
    ///   parameter that no positive precondition binds, which would range over them;
    /// - every static atom they had, but those of the predicates kept as facts
    ///   ([`ground_shared_keeping`]);
    /// - no static atom the grounding has not reached on a predicate that some action's
    ///   precondition negates.
    ///
    /// The atoms left out must be the problem's, and facts (kept as facts, or of predicates
    /// that actions change); one also added is left out. Otherwise it is [`GroundError::NotExtensible`], and the grounding
    /// is as it was. The task keeps its facts and operators, in order, and may gain more; those
    /// that only the earlier additions could reach cost only memory. Its variants' tasks are as
    /// if grounded afresh, but for those. A search prepared for the task before must be
    /// prepared again if it gained facts or operators.
    pub fn extend_with(
        &mut self,
        domain: &Domain,
        objects: &[Typed],
        init: &[Atom],
        without: &[Atom],
        variants: &[&[Atom]],
    ) -> Result<GroundStats, GroundError> {
        let g = &mut self.grounder;
        let mut left_out = HashSet::with_capacity_and_hasher(without.len(), Default::default());
        for a in without {
            let key = g.key(a)?;
            match g.fact_id(&key) {
                Some(f) if self.base.contains(&key) => {
                    left_out.insert(f);
                }
                _ => {
                    let why = format!("the atom {a} left out is not a fact of the problem");
                    return Err(GroundError::NotExtensible(why));
                }
            }
        }
        let mut plan = g.plan(domain, objects.iter(), init, variants, false)?;
        if let Some(k) = self.added_static.iter().find(|k| !plan.common.contains(*k) && !self.base.contains(*k)) {
            return Err(GroundError::NotExtensible(format!("the static atom {} no longer holds", g.atom_name(k))));
        }
        g.apply_plan(domain, &mut plan);
        let stats = g.reach_all(&plan, &mut self.task);
        self.added_static =
            plan.common_keys.iter().filter(|k| g.is_kept_static(k) && !self.base.contains(*k)).cloned().collect();
        self.added = plan.common;
        self.left_out = left_out;
        self.set_init();
        Ok(stats)
    }

    /// Whether an atom is of the problem or its additions.
    fn is_common(&self, key: &[u32]) -> bool {
        self.base.contains(key) || self.added.contains(key)
    }

    /// The task's initial state and goal as the problem's and its additions', no goal.
    fn set_init(&mut self) {
        let g = &self.grounder;
        let mut added: Vec<FactId> = self.added.iter().filter_map(|k| g.fact_id(k)).collect();
        added.sort_unstable();
        added.dedup();
        self.common_init = merge(&self.base_init, &added);
        // An atom both added and left out is left out, as the validator has it.
        if !self.left_out.is_empty() {
            self.common_init.retain(|f| !self.left_out.contains(f));
        }
        self.task.init = self.common_init.clone();
        self.task.goal.clear();
        self.task.goal_false.clear();
    }
}

/// Two sorted lists of facts as one, sorted, without repeats.
fn merge(a: &[FactId], b: &[FactId]) -> Vec<FactId> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                out.push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}
