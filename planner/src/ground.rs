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
//! The domain and problem must have passed [`crate::check`]: names here are looked up without
//! diagnostics, and a name that is missing makes grounding fail with [`GroundError`].

use crate::ast::{Atom, Cost, Domain, Literal, Problem, Term};
use crate::task::{FactId, Operator, Task};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// Why a checked domain and problem could not be grounded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GroundError {
    #[error("`{0}` is not declared (check the domain and problem first)")]
    Undeclared(String),
    /// A variant's atom that was not among those grounded for: operators it enables may be
    /// missing.
    #[error("the atom {0} was not among the initial atoms grounded for")]
    NotGrounded(String),
}

type Obj = u32;
type Pred = u32;
/// A ground atom: its predicate, then its arguments.
type Key = Box<[u32]>;

/// A term of a schema: a parameter by position, or an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Param(usize),
    Object(Obj),
}

#[derive(Debug, Clone)]
struct SchemaAtom {
    pred: Pred,
    args: Vec<Slot>,
}

#[derive(Debug, Clone)]
struct Schema {
    name: String,
    /// Per parameter, which objects it may take.
    allowed: Vec<Vec<bool>>,
    /// Objects of each parameter's type, in order, for parameters no precondition binds.
    candidates: Vec<Vec<Obj>>,
    positive: Vec<SchemaAtom>,
    negative: Vec<SchemaAtom>,
    equal: Vec<(Slot, Slot)>,
    not_equal: Vec<(Slot, Slot)>,
    add: Vec<SchemaAtom>,
    del: Vec<SchemaAtom>,
    cost: Option<Result<u64, SchemaAtom>>,
}

/// The grounding's own counts, for statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GroundStats {
    /// Atoms reached in the relaxation, static ones included.
    pub reached: usize,
    /// Action instances whose positive preconditions were reached.
    pub instances: usize,
}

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
    Grounder::new(domain, problem)?.run(variants)
}

/// A grounding shared by variants of a problem (see the module docs).
#[derive(Debug, Clone)]
pub struct Shared {
    task: Task,
    predicate_ids: HashMap<String, Pred>,
    object_ids: HashMap<String, Obj>,
    fluent: Vec<bool>,
    /// Atoms of static predicates that some variant has and the problem does not: facts here.
    varying: HashSet<Key>,
    /// The problem's own initial atoms.
    common: HashSet<Key>,
    /// Its initial facts.
    common_init: Vec<FactId>,
    reached: HashSet<Key>,
    ids: HashMap<Key, FactId>,
    /// The fact no operator adds, for a goal that cannot hold.
    never: Option<FactId>,
}

impl Shared {
    /// The task of the variant whose initial state adds `variant` to the problem's, with `goal`
    /// as its goal. The operators are the same for every variant; the task is reused.
    pub fn task(&mut self, variant: &[Atom], goal: &[Literal]) -> Result<&Task, GroundError> {
        let mut own: HashSet<Key> = HashSet::with_capacity_and_hasher(variant.len(), Default::default());
        let mut init = self.common_init.clone();
        for a in variant {
            let key = self.key(a)?;
            if self.fluent[key[0] as usize] || self.varying.contains(&key) {
                match self.ids.get(&key) {
                    Some(&f) => init.push(f),
                    None => return Err(GroundError::NotGrounded(a.to_string())),
                }
            } else if !self.common.contains(&key) {
                return Err(GroundError::NotGrounded(a.to_string()));
            }
            own.insert(key);
        }
        init.sort_unstable();
        init.dedup();
        let (mut positive, mut negative) = (Vec::new(), Vec::new());
        let mut impossible = false;
        for l in goal {
            match l {
                Literal::Holds(a) | Literal::NotHolds(a) => {
                    let holds = matches!(l, Literal::Holds(_));
                    let Ok(key) = self.key(a) else {
                        impossible |= holds;
                        continue;
                    };
                    if self.fluent[key[0] as usize] {
                        match (self.ids.get(&key), holds) {
                            (Some(&f), true) => positive.push(f),
                            (Some(&f), false) if self.reached.contains(&key) => negative.push(f),
                            // Never reached: it never holds.
                            (None, true) => impossible = true,
                            _ => {}
                        }
                    } else {
                        let initially = self.common.contains(&key) || own.contains(&key);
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

    fn key(&self, a: &Atom) -> Result<Key, GroundError> {
        let pred = *self.predicate_ids.get(&a.predicate.text).ok_or_else(|| undeclared(&a.predicate.text))?;
        let mut key = vec![pred];
        for t in &a.args {
            key.push(*self.object_ids.get(&t.name().text).ok_or_else(|| undeclared(&t.name().text))?);
        }
        Ok(key.into_boxed_slice())
    }
}

struct Grounder<'a> {
    problem: &'a Problem,
    objects: Vec<String>,
    object_ids: HashMap<String, Obj>,
    predicates: Vec<String>,
    predicate_ids: HashMap<String, Pred>,
    fluent: Vec<bool>,
    functions: HashMap<String, u32>,
    schemas: Vec<Schema>,
    /// Per predicate, the schema preconditions on it: (schema, index in `positive`).
    triggers: Vec<Vec<(usize, usize)>>,
    reached: HashSet<Key>,
    /// Per predicate, the argument tuples reached, in order.
    extent: Vec<Vec<Box<[Obj]>>>,
    /// (predicate, position, object) → indices into `extent`.
    index: HashMap<(Pred, u32, Obj), Vec<u32>>,
    queue: Vec<Key>,
    instances: Vec<(usize, Box<[Obj]>)>,
    seen_instances: HashSet<(usize, Box<[Obj]>)>,
    values: HashMap<Key, u64>,
    /// See [`Shared::varying`].
    varying: HashSet<Key>,
}

impl<'a> Grounder<'a> {
    fn new(domain: &'a Domain, problem: &'a Problem) -> Result<Grounder<'a>, GroundError> {
        let all: Vec<_> = problem.all_objects(domain).collect();
        let objects: Vec<String> = all.iter().map(|o| o.name.text.clone()).collect();
        let object_ids: HashMap<String, Obj> = objects.iter().enumerate().map(|(i, n)| (n.clone(), i as Obj)).collect();
        let predicates: Vec<String> = domain.predicates.iter().map(|p| p.name.text.clone()).collect();
        let predicate_ids: HashMap<String, Pred> =
            predicates.iter().enumerate().map(|(i, n)| (n.clone(), i as Pred)).collect();
        let functions: HashMap<String, u32> =
            domain.functions.iter().enumerate().map(|(i, f)| (f.name.text.clone(), i as u32)).collect();
        let mut fluent = vec![false; predicates.len()];
        for a in &domain.actions {
            for atom in a.add.iter().chain(&a.del) {
                let p = *predicate_ids.get(&atom.predicate.text).ok_or_else(|| undeclared(&atom.predicate.text))?;
                fluent[p as usize] = true;
            }
        }
        // Each type's objects, found once: objects are many, types few.
        let mut by_type: HashMap<String, Vec<Obj>> = HashMap::default();
        let mut of_type = |ty: &str| -> Vec<Obj> {
            if let Some(list) = by_type.get(ty) {
                return list.clone();
            }
            let mut is: HashMap<&str, bool> = HashMap::default();
            let list: Vec<Obj> = all
                .iter()
                .enumerate()
                .filter(|(_, o)| *is.entry(o.ty.text.as_str()).or_insert_with(|| domain.is_a(&o.ty.text, ty)))
                .map(|(i, _)| i as Obj)
                .collect();
            by_type.insert(ty.to_string(), list.clone());
            list
        };
        let mut g = Grounder {
            problem,
            objects,
            object_ids,
            predicates,
            predicate_ids,
            fluent,
            functions,
            schemas: Vec::new(),
            triggers: Vec::new(),
            reached: HashSet::default(),
            extent: Vec::new(),
            index: HashMap::default(),
            queue: Vec::new(),
            instances: Vec::new(),
            seen_instances: HashSet::default(),
            values: HashMap::default(),
            varying: HashSet::default(),
        };
        g.triggers = vec![Vec::new(); g.predicates.len()];
        g.extent = vec![Vec::new(); g.predicates.len()];
        for a in &domain.actions {
            let params: HashMap<&str, usize> =
                a.params.iter().enumerate().map(|(i, p)| (p.name.text.as_str(), i)).collect();
            let candidates: Vec<Vec<Obj>> = a.params.iter().map(|p| of_type(&p.ty.text)).collect();
            let mut allowed = vec![vec![false; g.objects.len()]; a.params.len()];
            for (i, c) in candidates.iter().enumerate() {
                for &o in c {
                    allowed[i][o as usize] = true;
                }
            }
            let mut s = Schema {
                name: a.name.text.clone(),
                allowed,
                candidates,
                positive: Vec::new(),
                negative: Vec::new(),
                equal: Vec::new(),
                not_equal: Vec::new(),
                add: Vec::new(),
                del: Vec::new(),
                cost: None,
            };
            for l in &a.precondition {
                match l {
                    Literal::Holds(atom) => s.positive.push(g.schema_atom(&params, atom)?),
                    Literal::NotHolds(atom) => s.negative.push(g.schema_atom(&params, atom)?),
                    Literal::Equal(x, y) => s.equal.push((g.slot(&params, x)?, g.slot(&params, y)?)),
                    Literal::NotEqual(x, y) => s.not_equal.push((g.slot(&params, x)?, g.slot(&params, y)?)),
                }
            }
            for atom in &a.add {
                s.add.push(g.schema_atom(&params, atom)?);
            }
            for atom in &a.del {
                s.del.push(g.schema_atom(&params, atom)?);
            }
            s.cost = match &a.cost {
                None => None,
                Some(Cost::Number(n, _)) => Some(Ok(*n)),
                Some(Cost::Function(f)) => Some(Err(g.function_atom(&params, f)?)),
            };
            let id = g.schemas.len();
            for (k, atom) in s.positive.iter().enumerate() {
                g.triggers[atom.pred as usize].push((id, k));
            }
            g.schemas.push(s);
        }
        for a in &problem.assignments {
            let f =
                *g.functions.get(&a.function.predicate.text).ok_or_else(|| undeclared(&a.function.predicate.text))?;
            let mut key = vec![f];
            for t in &a.function.args {
                key.push(g.object(t.name().text.as_str())?);
            }
            g.values.insert(key.into_boxed_slice(), a.value);
        }
        Ok(g)
    }

    fn object(&self, name: &str) -> Result<Obj, GroundError> {
        self.object_ids.get(name).copied().ok_or_else(|| undeclared(name))
    }

    fn slot(&self, params: &HashMap<&str, usize>, t: &Term) -> Result<Slot, GroundError> {
        match t {
            Term::Var(n) => params.get(n.text.as_str()).map(|&i| Slot::Param(i)).ok_or_else(|| undeclared(&n.text)),
            Term::Object(n) => Ok(Slot::Object(self.object(&n.text)?)),
        }
    }

    fn schema_atom(&self, params: &HashMap<&str, usize>, atom: &Atom) -> Result<SchemaAtom, GroundError> {
        let pred = *self.predicate_ids.get(&atom.predicate.text).ok_or_else(|| undeclared(&atom.predicate.text))?;
        let args = atom.args.iter().map(|t| self.slot(params, t)).collect::<Result<_, _>>()?;
        Ok(SchemaAtom { pred, args })
    }

    fn function_atom(&self, params: &HashMap<&str, usize>, atom: &Atom) -> Result<SchemaAtom, GroundError> {
        let pred = *self.functions.get(&atom.predicate.text).ok_or_else(|| undeclared(&atom.predicate.text))?;
        let args = atom.args.iter().map(|t| self.slot(params, t)).collect::<Result<_, _>>()?;
        Ok(SchemaAtom { pred, args })
    }

    fn reach(&mut self, key: Key) {
        if self.reached.contains(&key) {
            return;
        }
        let pred = key[0];
        let args: Box<[Obj]> = key[1..].into();
        let at = self.extent[pred as usize].len() as u32;
        for (pos, &o) in args.iter().enumerate() {
            self.index.entry((pred, pos as u32, o)).or_default().push(at);
        }
        self.extent[pred as usize].push(args);
        self.reached.insert(key.clone());
        self.queue.push(key);
    }

    fn run(mut self, variants: &[&[Atom]]) -> Result<(Shared, GroundStats), GroundError> {
        for atom in &self.problem.init {
            let key = self.ground_atom(atom)?;
            self.reach(key);
        }
        let common: HashSet<Key> = self.reached.clone();
        let mut varying = HashSet::default();
        for atom in variants.iter().flat_map(|v| v.iter()) {
            let key = self.ground_atom(atom)?;
            if !self.fluent[key[0] as usize] && !common.contains(&key) {
                varying.insert(key.clone());
            }
            self.reach(key);
        }
        self.varying = varying;
        let init: HashSet<Key> = self.reached.clone();
        // Schemas without positive preconditions hold from the start.
        for s in 0..self.schemas.len() {
            if self.schemas[s].positive.is_empty() {
                let binding = vec![None; self.schemas[s].allowed.len()];
                self.extend(s, binding, &[], &init);
            }
        }
        // Per schema and trigger, the other positive preconditions, to join in this order.
        let rests: Vec<Vec<Vec<usize>>> = self
            .schemas
            .iter()
            .map(|s| (0..s.positive.len()).map(|k| (0..s.positive.len()).filter(|&i| i != k).collect()).collect())
            .collect();
        let mut next = 0;
        while next < self.queue.len() {
            let key = self.queue[next].clone();
            next += 1;
            for t in 0..self.triggers[key[0] as usize].len() {
                let (s, k) = self.triggers[key[0] as usize][t];
                let mut binding = vec![None; self.schemas[s].allowed.len()];
                if !bind(&self.schemas[s], &self.schemas[s].positive[k], &key[1..], &mut binding) {
                    continue;
                }
                self.extend(s, binding, &rests[s][k], &init);
            }
        }
        Ok(self.shared(common))
    }

    /// Every completion of `binding` over the positive preconditions `rest` (reached atoms),
    /// then the parameters still free (objects of their type), kept when the static
    /// conditions hold; each new instance's adds are reached.
    fn extend(&mut self, s: usize, binding: Vec<Option<Obj>>, rest: &[usize], init: &HashSet<Key>) {
        let mut found = Vec::new();
        self.join(s, binding, rest, &mut found);
        for args in found {
            let schema = &self.schemas[s];
            if !self.static_conditions(schema, &args, init) {
                continue;
            }
            let instance = (s, args.clone().into_boxed_slice());
            if !self.seen_instances.insert(instance.clone()) {
                continue;
            }
            let adds: Vec<Key> = schema.add.iter().map(|a| ground_key(a, &args)).collect();
            self.instances.push(instance);
            for key in adds {
                self.reach(key);
            }
        }
    }

    fn join(&self, s: usize, binding: Vec<Option<Obj>>, rest: &[usize], found: &mut Vec<Vec<Obj>>) {
        let mut binding = binding;
        self.join_into(s, &mut binding, rest, found);
    }

    /// [`Grounder::join`] on one binding, each tuple's bindings undone after it.
    fn join_into(&self, s: usize, binding: &mut Vec<Option<Obj>>, rest: &[usize], found: &mut Vec<Vec<Obj>>) {
        let schema = &self.schemas[s];
        let Some((&k, tail)) = rest.split_first() else {
            self.free(schema, binding.clone(), 0, found);
            return;
        };
        let atom = &schema.positive[k];
        let value = |slot: &Slot, b: &[Option<Obj>]| match *slot {
            Slot::Object(o) => Some(o),
            Slot::Param(i) => b[i],
        };
        // The atom's first bound argument narrows the candidates through the index.
        let bound = atom.args.iter().enumerate().find_map(|(pos, sl)| value(sl, binding).map(|o| (pos as u32, o)));
        let extent = &self.extent[atom.pred as usize];
        let try_tuple = |tuple: &[Obj], binding: &mut Vec<Option<Obj>>, found: &mut Vec<Vec<Obj>>| {
            if binding.len() > 64 {
                // Too many parameters for the mask: bind a copy.
                let mut b = binding.clone();
                if bind(schema, atom, tuple, &mut b) {
                    self.join_into(s, &mut b, tail, found);
                }
                return;
            }
            // The parameters this atom binds now, to unbind after.
            let unbound: u64 = atom.args.iter().fold(0, |m, sl| match *sl {
                Slot::Param(i) if binding[i].is_none() => m | 1 << i,
                _ => m,
            });
            if bind(schema, atom, tuple, binding) {
                self.join_into(s, binding, tail, found);
            }
            for (i, b) in binding.iter_mut().enumerate() {
                if unbound >> i & 1 == 1 {
                    *b = None;
                }
            }
        };
        match bound {
            Some((pos, o)) => {
                if let Some(list) = self.index.get(&(atom.pred, pos, o)) {
                    for &i in list {
                        try_tuple(&extent[i as usize], binding, found);
                    }
                }
            }
            None => {
                for tuple in extent {
                    try_tuple(tuple, binding, found);
                }
            }
        }
    }

    /// Binds the parameters no precondition bound, over the objects of their types.
    fn free(&self, schema: &Schema, mut binding: Vec<Option<Obj>>, from: usize, found: &mut Vec<Vec<Obj>>) {
        match (from..binding.len()).find(|&i| binding[i].is_none()) {
            None => found.push(binding.into_iter().map(|b| b.unwrap_or_default()).collect()),
            Some(i) => {
                for &o in &schema.candidates[i] {
                    binding[i] = Some(o);
                    self.free(schema, binding.clone(), i + 1, found);
                }
            }
        }
    }

    fn static_conditions(&self, schema: &Schema, args: &[Obj], init: &HashSet<Key>) -> bool {
        let v = |s: &Slot| match *s {
            Slot::Object(o) => o,
            Slot::Param(i) => args[i],
        };
        schema.equal.iter().all(|(a, b)| v(a) == v(b))
            && schema.not_equal.iter().all(|(a, b)| v(a) != v(b))
            && schema
                .negative
                .iter()
                .filter(|a| !self.fluent[a.pred as usize])
                .map(|a| ground_key(a, args))
                .all(|k| self.varying.contains(&k) || !init.contains(&k))
    }

    /// Whether an atom is a fact of the task: of a fluent predicate, or varying.
    fn is_fact(&self, key: &[u32]) -> bool {
        self.fluent[key[0] as usize] || self.varying.contains(key)
    }

    /// The shared grounding: the reached facts and the instances found, the problem's own
    /// initial state as the task's until a variant is asked for.
    fn shared(self, common: HashSet<Key>) -> (Shared, GroundStats) {
        let stats = GroundStats { reached: self.reached.len(), instances: self.instances.len() };
        let mut facts: Vec<String> = Vec::new();
        let mut ids: HashMap<Key, FactId> = HashMap::default();
        let mut fact = |key: &[u32], facts: &mut Vec<String>| -> FactId {
            if let Some(&f) = ids.get(key) {
                return f;
            }
            facts.push(self.atom_name(key));
            let f = FactId(facts.len() as u32 - 1);
            ids.insert(key.into(), f);
            f
        };
        // Facts numbered in the order they were reached.
        for key in self.queue.iter().filter(|k| self.is_fact(k)) {
            fact(key, &mut facts);
        }
        let mut operators = Vec::with_capacity(self.instances.len());
        // One key at a time, looked up without allocating.
        let mut key: Vec<u32> = Vec::new();
        for (s, args) in &self.instances {
            let schema = &self.schemas[*s];
            let cost = match (&schema.cost, self.problem.minimize_cost) {
                (_, false) => 1,
                (None, true) => 0,
                (Some(Ok(n)), true) => *n,
                (Some(Err(f)), true) => match self.values.get(&ground_key(f, args)) {
                    Some(&v) => v,
                    // An action whose cost is undefined cannot be taken.
                    None => continue,
                },
            };
            let mut list = |atoms: &[SchemaAtom], keep: &dyn Fn(&[u32]) -> bool, facts: &mut Vec<String>| {
                let mut out = Vec::with_capacity(atoms.len());
                for a in atoms {
                    fill_key(&mut key, a, args);
                    if keep(&key) {
                        out.push(fact(&key, facts));
                    }
                }
                out.sort_unstable();
                out.dedup();
                out
            };
            let pre = list(&schema.positive, &|k| self.is_fact(k), &mut facts);
            let pre_false = list(&schema.negative, &|k| self.reached.contains(k) && self.is_fact(k), &mut facts);
            let add = list(&schema.add, &|_| true, &mut facts);
            let del = list(&schema.del, &|k| self.reached.contains(k), &mut facts);
            let mut name = String::with_capacity(schema.name.len() + 12 * args.len() + 2);
            name.push('(');
            name.push_str(&schema.name);
            for &o in args.iter() {
                name.push(' ');
                name.push_str(&self.objects[o as usize]);
            }
            name.push(')');
            operators.push(Operator { name, pre, pre_false, add, del, cost });
        }
        let mut common_init: Vec<FactId> =
            common.iter().filter(|k| self.fluent[k[0] as usize]).map(|k| fact(k, &mut facts)).collect();
        common_init.sort_unstable();
        let task = Task { facts, operators, init: common_init.clone(), goal: Vec::new(), goal_false: Vec::new() };
        let shared = Shared {
            task,
            predicate_ids: self.predicate_ids,
            object_ids: self.object_ids,
            fluent: self.fluent,
            varying: self.varying,
            common,
            common_init,
            reached: self.reached,
            ids,
            never: None,
        };
        (shared, stats)
    }

    fn ground_atom(&self, a: &Atom) -> Result<Key, GroundError> {
        let pred = *self.predicate_ids.get(&a.predicate.text).ok_or_else(|| undeclared(&a.predicate.text))?;
        let mut key = vec![pred];
        for t in &a.args {
            key.push(self.object(&t.name().text)?);
        }
        Ok(key.into_boxed_slice())
    }

    fn atom_name(&self, key: &[u32]) -> String {
        let mut s = format!("({}", self.predicates[key[0] as usize]);
        for &o in &key[1..] {
            s.push(' ');
            s.push_str(&self.objects[o as usize]);
        }
        s.push(')');
        s
    }
}

fn undeclared(name: &str) -> GroundError {
    GroundError::Undeclared(name.to_string())
}

/// Binds `atom`'s parameters to `tuple`, consistently with `binding` and the parameters' types.
fn bind(schema: &Schema, atom: &SchemaAtom, tuple: &[Obj], binding: &mut [Option<Obj>]) -> bool {
    if tuple.len() != atom.args.len() {
        return false;
    }
    for (slot, &o) in atom.args.iter().zip(tuple) {
        match *slot {
            Slot::Object(c) if c != o => return false,
            Slot::Object(_) => {}
            Slot::Param(i) => match binding[i] {
                Some(b) if b != o => return false,
                Some(_) => {}
                None if schema.allowed[i][o as usize] => binding[i] = Some(o),
                None => return false,
            },
        }
    }
    true
}

/// [`ground_key`] into a buffer.
fn fill_key(key: &mut Vec<u32>, atom: &SchemaAtom, args: &[Obj]) {
    key.clear();
    key.push(atom.pred);
    key.extend(atom.args.iter().map(|s| match *s {
        Slot::Object(o) => o,
        Slot::Param(i) => args[i],
    }));
}

fn ground_key(atom: &SchemaAtom, args: &[Obj]) -> Key {
    let mut key = Vec::with_capacity(atom.args.len() + 1);
    key.push(atom.pred);
    for s in &atom.args {
        key.push(match *s {
            Slot::Object(o) => o,
            Slot::Param(i) => args[i],
        });
    }
    key.into_boxed_slice()
}
