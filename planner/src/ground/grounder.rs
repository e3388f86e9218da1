//! The grounder's state and its fixpoint, kept between the problems a [`super::Shared`]
//! grounding takes: the objects, the schemas, the atoms reached and their index, the instances
//! found, and how far the fixpoint and the task's facts and operators have got.

use super::outcome::{GroundError, GroundStats};
use crate::ast::{Atom, Cost, Domain, Literal, Problem, Term, Typed};
use crate::task::{FactId, Operator, Task};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

type Obj = u32;
type Pred = u32;
/// A ground atom: its predicate, then its arguments.
pub(super) type Key = Box<[u32]>;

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
    /// Each parameter's type.
    types: Vec<String>,
    /// Per parameter, which objects it may take.
    allowed: Vec<Vec<bool>>,
    /// Objects of each parameter's type, in order, for parameters no precondition binds.
    candidates: Vec<Vec<Obj>>,
    /// Whether a parameter is bound by no positive precondition and ranges over its type.
    has_free: bool,
    positive: Vec<SchemaAtom>,
    negative: Vec<SchemaAtom>,
    equal: Vec<(Slot, Slot)>,
    not_equal: Vec<(Slot, Slot)>,
    add: Vec<SchemaAtom>,
    del: Vec<SchemaAtom>,
    cost: Option<Result<u64, SchemaAtom>>,
}

/// What a problem brings to a grounding, found before anything changes (see
/// [`Grounder::plan`]).
pub(super) struct Plan {
    /// New objects, with their types.
    pub objects: Vec<(String, String)>,
    /// The problem's initial atoms, in its order.
    pub common_keys: Vec<Key>,
    /// The same, as a set.
    pub common: HashSet<Key>,
    /// The variants' atoms.
    pub variant_keys: Vec<Key>,
}

#[derive(Debug, Clone)]
pub(super) struct Grounder {
    objects: Vec<String>,
    object_types: Vec<String>,
    object_ids: HashMap<String, Obj>,
    predicates: Vec<String>,
    predicate_ids: HashMap<String, Pred>,
    /// Per predicate, whether its atoms are facts of the task: it is in some action's effects,
    /// or was asked to be kept as facts.
    fluent: Vec<bool>,
    /// Per predicate, whether some action's precondition negates it.
    negated: Vec<bool>,
    functions: HashMap<String, u32>,
    schemas: Vec<Schema>,
    /// Per predicate, the schema preconditions on it: (schema, index in `positive`).
    triggers: Vec<Vec<(usize, usize)>>,
    /// Per schema and trigger, the other positive preconditions, to join in this order.
    rests: Vec<Vec<Vec<usize>>>,
    reached: HashSet<Key>,
    /// Per predicate, the argument tuples reached, in order.
    extent: Vec<Vec<Box<[Obj]>>>,
    /// (predicate, position, object) → indices into `extent`.
    index: HashMap<(Pred, u32, Obj), Vec<u32>>,
    /// The atoms reached, in order; those before `next` have been joined.
    queue: Vec<Key>,
    next: usize,
    instances: Vec<(usize, Box<[Obj]>)>,
    seen_instances: HashSet<(usize, Box<[Obj]>)>,
    values: HashMap<Key, u64>,
    minimize_cost: bool,
    /// Atoms of static predicates that some variant had and its problem did not: facts here.
    varying: HashSet<Key>,
    /// The task's facts, by atom.
    ids: HashMap<Key, FactId>,
    /// Each instance's operator in the task: `None` for an action whose cost is undefined.
    operator_of: Vec<Option<u32>>,
    /// How many atoms of `queue` have been made facts.
    emitted: usize,
    /// The instances whose operators leave out an atom of their negative preconditions or
    /// deletes because it was not reached yet, by that atom.
    pending: HashMap<Key, Vec<u32>>,
}

impl Grounder {
    /// A grounder for `domain` with no objects yet; `problem` gives the metric and the numeric
    /// values.
    pub fn new(domain: &Domain, problem: &Problem, as_facts: &[&str]) -> Result<Grounder, GroundError> {
        let predicates: Vec<String> = domain.predicates.iter().map(|p| p.name.text.clone()).collect();
        let predicate_ids: HashMap<String, Pred> =
            predicates.iter().enumerate().map(|(i, n)| (n.clone(), i as Pred)).collect();
        let functions: HashMap<String, u32> =
            domain.functions.iter().enumerate().map(|(i, f)| (f.name.text.clone(), i as u32)).collect();
        let lookup = |name: &str| predicate_ids.get(name).copied().ok_or_else(|| undeclared(name));
        let mut fluent = vec![false; predicates.len()];
        let mut negated = vec![false; predicates.len()];
        for a in &domain.actions {
            for atom in a.add.iter().chain(&a.del) {
                fluent[lookup(&atom.predicate.text)? as usize] = true;
            }
            for l in &a.precondition {
                if let Literal::NotHolds(atom) = l {
                    negated[lookup(&atom.predicate.text)? as usize] = true;
                }
            }
        }
        for p in as_facts {
            fluent[lookup(p)? as usize] = true;
        }
        let mut g = Grounder {
            objects: Vec::new(),
            object_types: Vec::new(),
            object_ids: HashMap::default(),
            triggers: vec![Vec::new(); predicates.len()],
            extent: vec![Vec::new(); predicates.len()],
            predicates,
            predicate_ids,
            fluent,
            negated,
            functions,
            schemas: Vec::new(),
            rests: Vec::new(),
            reached: HashSet::default(),
            index: HashMap::default(),
            queue: Vec::new(),
            next: 0,
            instances: Vec::new(),
            seen_instances: HashSet::default(),
            values: HashMap::default(),
            minimize_cost: problem.minimize_cost,
            varying: HashSet::default(),
            ids: HashMap::default(),
            operator_of: Vec::new(),
            emitted: 0,
            pending: HashMap::default(),
        };
        // The domain's constants, which schemas may name.
        for c in &domain.constants {
            if !g.object_ids.contains_key(&c.name.text) {
                g.register(c.name.text.clone(), c.ty.text.clone());
            }
        }
        for a in &domain.actions {
            let params: HashMap<&str, usize> =
                a.params.iter().enumerate().map(|(i, p)| (p.name.text.as_str(), i)).collect();
            let mut s = Schema {
                name: a.name.text.clone(),
                types: a.params.iter().map(|p| p.ty.text.clone()).collect(),
                allowed: vec![Vec::new(); a.params.len()],
                candidates: vec![Vec::new(); a.params.len()],
                has_free: false,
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
            s.has_free =
                (0..a.params.len()).any(|i| !s.positive.iter().any(|atom| atom.args.contains(&Slot::Param(i))));
            let id = g.schemas.len();
            for (k, atom) in s.positive.iter().enumerate() {
                g.triggers[atom.pred as usize].push((id, k));
            }
            g.rests.push((0..s.positive.len()).map(|k| join_order(&s.positive, k)).collect());
            g.schemas.push(s);
        }
        for id in 0..g.objects.len() {
            g.admit(domain, id as Obj);
        }
        g.read_values(problem)?;
        Ok(g)
    }

    /// Makes object `id` a candidate for the schemas' parameters of its type.
    fn admit(&mut self, domain: &Domain, id: Obj) {
        let ty = &self.object_types[id as usize];
        for s in &mut self.schemas {
            for (i, t) in s.types.iter().enumerate() {
                let admits = domain.is_a(ty, t);
                s.allowed[i].push(admits);
                if admits {
                    s.candidates[i].push(id);
                }
            }
        }
    }

    fn register(&mut self, name: String, ty: String) -> Obj {
        let id = self.objects.len() as Obj;
        self.object_ids.insert(name.clone(), id);
        self.objects.push(name);
        self.object_types.push(ty);
        id
    }

    /// What a problem's `objects` and initial atoms (`init`) and its `variants` bring,
    /// checked against the grounding so far when it is to be extended (not `fresh`); nothing
    /// changes yet.
    pub fn plan<'t>(
        &self,
        domain: &Domain,
        objects: impl Iterator<Item = &'t Typed>,
        init: &[Atom],
        variants: &[&[Atom]],
        fresh: bool,
    ) -> Result<Plan, GroundError> {
        let not_extensible = |why: String| Err(GroundError::NotExtensible(why));
        let mut new_objects: Vec<(String, String)> = Vec::new();
        let mut new_ids: HashMap<&str, Obj> = HashMap::default();
        for o in objects {
            let (name, ty) = (o.name.text.as_str(), o.ty.text.as_str());
            match self.object_ids.get(name) {
                Some(&id) if self.object_types[id as usize] != ty => {
                    return not_extensible(format!(
                        "the object {name} is of type {ty}, not {}",
                        self.object_types[id as usize]
                    ))
                }
                Some(_) => {}
                None if new_ids.contains_key(name) => {}
                None => {
                    if !fresh {
                        let free =
                            self.schemas.iter().find(|s| s.has_free && s.types.iter().any(|t| domain.is_a(ty, t)));
                        if let Some(s) = free {
                            return not_extensible(format!(
                                "the new object {name} would be taken by a parameter of {} that no precondition binds",
                                s.name
                            ));
                        }
                    }
                    new_ids.insert(name, (self.objects.len() + new_objects.len()) as Obj);
                    new_objects.push((name.to_string(), ty.to_string()));
                }
            }
        }
        let key = |a: &Atom| -> Result<Key, GroundError> {
            let pred = self.predicate(&a.predicate.text)?;
            let mut key = Vec::with_capacity(a.args.len() + 1);
            key.push(pred);
            for t in &a.args {
                let name = t.name().text.as_str();
                let id = self.object_ids.get(name).or_else(|| new_ids.get(name));
                key.push(*id.ok_or_else(|| undeclared(name))?);
            }
            Ok(key.into_boxed_slice())
        };
        let common_keys: Vec<Key> = init.iter().map(key).collect::<Result<_, _>>()?;
        let common: HashSet<Key> = common_keys.iter().cloned().collect();
        let variant_keys: Vec<Key> = variants.iter().flat_map(|v| v.iter()).map(key).collect::<Result<_, _>>()?;
        if !fresh {
            let is_new_static = |k: &&Key| !self.fluent[k[0] as usize] && !self.reached.contains(*k);
            let negated =
                common.iter().chain(&variant_keys).filter(is_new_static).find(|k| self.negated[k[0] as usize]);
            if let Some(k) = negated {
                return not_extensible(format!(
                    "the new static atom {} is on a predicate an action's precondition negates",
                    self.atom_name_with(k, &new_objects)
                ));
            }
        }
        Ok(Plan { objects: new_objects, common_keys, common, variant_keys })
    }

    /// Whether an atom is of a static predicate and not varying: one that holds for every
    /// variant, and that the operators were grounded on.
    pub fn is_kept_static(&self, key: &[u32]) -> bool {
        !self.fluent[key[0] as usize] && !self.varying.contains(key)
    }

    /// An atom as text.
    pub fn atom_name(&self, key: &[u32]) -> String {
        self.atom_name_with(key, &[])
    }

    /// Adds the new objects of a [`Plan`].
    pub fn apply_plan(&mut self, domain: &Domain, plan: &mut Plan) {
        for (name, ty) in std::mem::take(&mut plan.objects) {
            let id = self.register(name, ty);
            self.admit(domain, id);
        }
    }

    /// Reaches the problem's atoms (`common`) and the variants', runs the fixpoint on from
    /// where it stopped, and brings `task`'s facts and operators up to date.
    pub fn reach_all(&mut self, plan: &Plan, task: &mut Task) -> GroundStats {
        let (common, variant_keys) = (&plan.common, &plan.variant_keys);
        let (first, old_atoms, old_instances) = (self.queue.is_empty(), self.queue.len(), self.instances.len());
        for key in &plan.common_keys {
            self.reach(key.clone());
        }
        for key in variant_keys {
            if !self.fluent[key[0] as usize] && !common.contains(key) {
                self.varying.insert(key.clone());
            }
            self.reach(key.clone());
        }
        if first {
            // Schemas without positive preconditions hold from the start.
            for s in 0..self.schemas.len() {
                if self.schemas[s].positive.is_empty() {
                    let binding = vec![None; self.schemas[s].allowed.len()];
                    self.extend(s, binding, &[]);
                }
            }
        }
        while self.next < self.queue.len() {
            let key = self.queue[self.next].clone();
            self.next += 1;
            for t in 0..self.triggers[key[0] as usize].len() {
                let (s, k) = self.triggers[key[0] as usize][t];
                let mut binding = vec![None; self.schemas[s].allowed.len()];
                if !bind(&self.schemas[s], &self.schemas[s].positive[k], &key[1..], &mut binding) {
                    continue;
                }
                let rest = std::mem::take(&mut self.rests[s][k]);
                self.extend(s, binding, &rest);
                self.rests[s][k] = rest;
            }
        }
        self.emit(task, old_atoms, old_instances);
        GroundStats { reached: self.reached.len(), instances: self.instances.len() }
    }

    /// The task's facts for the atoms reached since, its operators for the instances found
    /// since `old_instances`; and the earlier operators' negative preconditions and deletes
    /// again where they wait on atoms reached since `old_atoms`.
    fn emit(&mut self, task: &mut Task, old_atoms: usize, old_instances: usize) {
        for i in self.emitted..self.queue.len() {
            if self.is_fact(&self.queue[i]) {
                let key = self.queue[i].clone();
                self.fact(&key, task);
            }
        }
        self.emitted = self.queue.len();
        // Only the earlier operators waiting on an atom reached since change.
        let mut waiting: Vec<u32> = Vec::new();
        for k in &self.queue[old_atoms..] {
            if let Some(list) = self.pending.remove(k) {
                waiting.extend(list);
            }
        }
        waiting.sort_unstable();
        waiting.dedup();
        let mut key: Vec<u32> = Vec::new();
        for i in waiting {
            let (s, ref args) = self.instances[i as usize];
            let Some(op) = self.operator_of[i as usize] else { continue };
            let args = args.clone();
            let pre_false = self.list(s, &args, Part::Negative, &mut key, task);
            let del = self.list(s, &args, Part::Del, &mut key, task);
            let o = &mut task.operators[op as usize];
            o.pre_false = pre_false;
            o.del = del;
        }
        for i in old_instances..self.instances.len() {
            let (s, ref args) = self.instances[i];
            let args = args.clone();
            let schema = &self.schemas[s];
            let cost = match (&schema.cost, self.minimize_cost) {
                (_, false) => 1,
                (None, true) => 0,
                (Some(Ok(n)), true) => *n,
                (Some(Err(f)), true) => match self.values.get(&ground_key(f, &args)) {
                    Some(&v) => v,
                    // An action whose cost is undefined cannot be taken.
                    None => {
                        self.operator_of.push(None);
                        continue;
                    }
                },
            };
            let pre = self.list(s, &args, Part::Positive, &mut key, task);
            let pre_false = self.list(s, &args, Part::Negative, &mut key, task);
            let add = self.list(s, &args, Part::Add, &mut key, task);
            let del = self.list(s, &args, Part::Del, &mut key, task);
            self.wait_for_unreached(s, &args, i as u32, &mut key);
            let schema = &self.schemas[s];
            let mut name = String::with_capacity(schema.name.len() + 12 * args.len() + 2);
            name.push('(');
            name.push_str(&schema.name);
            for &o in args.iter() {
                name.push(' ');
                name.push_str(&self.objects[o as usize]);
            }
            name.push(')');
            self.operator_of.push(Some(task.operators.len() as u32));
            task.operators.push(Operator { name, pre, pre_false, add, del, cost });
        }
    }

    /// Notes instance `i` as waiting on each atom of its negative preconditions and deletes
    /// that is not reached yet: when one is, the lists that leave it out
    /// are made again ([`Grounder::emit`]).
    fn wait_for_unreached(&mut self, s: usize, args: &[Obj], i: u32, key: &mut Vec<u32>) {
        let schema = &self.schemas[s];
        for atom in schema.negative.iter().chain(&schema.del) {
            fill_key(key, atom, args);
            if !self.reached.contains(key.as_slice()) {
                self.pending.entry(key.as_slice().into()).or_default().push(i);
            }
        }
    }

    /// One of an instance's lists of facts, sorted, without repeats.
    fn list(&mut self, s: usize, args: &[Obj], part: Part, key: &mut Vec<u32>, task: &mut Task) -> Vec<FactId> {
        fn atoms(g: &Grounder, s: usize, part: Part) -> &[SchemaAtom] {
            let schema = &g.schemas[s];
            match part {
                Part::Positive => &schema.positive,
                Part::Negative => &schema.negative,
                Part::Add => &schema.add,
                Part::Del => &schema.del,
            }
        }
        let mut out = Vec::with_capacity(atoms(self, s, part).len());
        for i in 0..atoms(self, s, part).len() {
            fill_key(key, &atoms(self, s, part)[i], args);
            let keep = match part {
                Part::Positive => self.is_fact(key),
                Part::Negative => self.reached.contains(key.as_slice()) && self.is_fact(key),
                Part::Add => true,
                Part::Del => self.reached.contains(key.as_slice()),
            };
            if keep {
                out.push(self.fact(key, task));
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The fact of an atom, made one of `task`'s if it is not yet.
    fn fact(&mut self, key: &[u32], task: &mut Task) -> FactId {
        if let Some(&f) = self.ids.get(key) {
            return f;
        }
        task.facts.push(self.atom_name(key));
        let f = FactId(task.facts.len() as u32 - 1);
        self.ids.insert(key.into(), f);
        f
    }

    /// The fact of an atom, if it is one of the task's.
    pub fn fact_id(&self, key: &[u32]) -> Option<FactId> {
        self.ids.get(key).copied()
    }

    /// Whether an atom is a fact of the task: of a fluent predicate, or varying.
    pub fn is_fact(&self, key: &[u32]) -> bool {
        self.fluent[key[0] as usize] || self.varying.contains(key)
    }

    /// An atom of the grounding's objects as a key.
    pub fn key(&self, a: &Atom) -> Result<Key, GroundError> {
        let mut key = vec![self.predicate(&a.predicate.text)?];
        for t in &a.args {
            key.push(self.object(&t.name().text)?);
        }
        Ok(key.into_boxed_slice())
    }

    fn predicate(&self, name: &str) -> Result<Pred, GroundError> {
        self.predicate_ids.get(name).copied().ok_or_else(|| undeclared(name))
    }

    fn object(&self, name: &str) -> Result<Obj, GroundError> {
        self.object_ids.get(name).copied().ok_or_else(|| undeclared(name))
    }

    fn slot(&self, params: &HashMap<&str, usize>, t: &Term) -> Result<Slot, GroundError> {
        match t {
            Term::Var(n) => params.get(n.text.as_str()).map(|&i| Slot::Param(i)).ok_or_else(|| undeclared(&n.text)),
            // Constants are the domain's objects, known once the first problem's are.
            Term::Object(n) => Ok(Slot::Object(self.object(&n.text)?)),
        }
    }

    fn schema_atom(&self, params: &HashMap<&str, usize>, atom: &Atom) -> Result<SchemaAtom, GroundError> {
        let pred = self.predicate(&atom.predicate.text)?;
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

    /// Every completion of `binding` over the positive preconditions `rest` (reached atoms),
    /// then the parameters still free (objects of their type), kept when the static
    /// conditions hold; each new instance's adds are reached.
    fn extend(&mut self, s: usize, binding: Vec<Option<Obj>>, rest: &[usize]) {
        let mut found = Vec::new();
        let mut binding = binding;
        let mut rest = rest.to_vec();
        self.join_into(s, &mut binding, &mut rest, &mut found);
        for args in found {
            let schema = &self.schemas[s];
            if !self.static_conditions(schema, &args) {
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

    /// The atoms reached that may match `atom` under `binding`: through the index by its most
    /// selective bound argument, or every atom of its predicate when none is bound. The count,
    /// then the (position, object) of the index list, if any.
    fn candidates(&self, atom: &SchemaAtom, binding: &[Option<Obj>]) -> (usize, Option<(u32, Obj)>) {
        let mut best = (self.extent[atom.pred as usize].len(), None);
        for (pos, slot) in atom.args.iter().enumerate() {
            let o = match *slot {
                Slot::Object(o) => o,
                Slot::Param(i) => match binding[i] {
                    Some(o) => o,
                    None => continue,
                },
            };
            let n = self.index.get(&(atom.pred, pos as u32, o)).map_or(0, Vec::len);
            if best.1.is_none() || n < best.0 {
                best = (n, Some((pos as u32, o)));
            }
        }
        best
    }

    /// Joins `binding` with the reached atoms of the preconditions `rest`, each tuple's
    /// bindings undone after it. The precondition with the fewest candidates under the
    /// binding so far goes first (`rest` is reordered in place and restored): the order
    /// made for the schema ([`join_order`]) breaks ties, but cannot know that, say, few
    /// areas are refuges and every area is one an agent may be at.
    fn join_into(&self, s: usize, binding: &mut Vec<Option<Obj>>, rest: &mut [usize], found: &mut Vec<Vec<Obj>>) {
        let schema = &self.schemas[s];
        if rest.is_empty() {
            self.free(schema, binding.clone(), 0, found);
            return;
        }
        let (mut at, mut best) = (0, self.candidates(&schema.positive[rest[0]], binding));
        for (j, &k) in rest.iter().enumerate().skip(1) {
            let c = self.candidates(&schema.positive[k], binding);
            if c.0 < best.0 {
                (at, best) = (j, c);
            }
        }
        if best.0 == 0 {
            return;
        }
        rest.swap(0, at);
        let k = rest[0];
        let tail = &mut rest[1..];
        let atom = &schema.positive[k];
        let extent = &self.extent[atom.pred as usize];
        let try_tuple =
            |tuple: &[Obj], binding: &mut Vec<Option<Obj>>, found: &mut Vec<Vec<Obj>>, tail: &mut [usize]| {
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
        match best.1 {
            Some((pos, o)) => {
                if let Some(list) = self.index.get(&(atom.pred, pos, o)) {
                    for &i in list {
                        try_tuple(&extent[i as usize], binding, found, tail);
                    }
                }
            }
            None => {
                for tuple in extent {
                    try_tuple(tuple, binding, found, tail);
                }
            }
        }
        rest.swap(0, at);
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

    /// Equalities, and negative preconditions on static atoms: static atoms are reached only
    /// from initial states, so one not reached never holds, and a varying one may.
    fn static_conditions(&self, schema: &Schema, args: &[Obj]) -> bool {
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
                .all(|k| self.varying.contains(&k) || !self.reached.contains(&k))
    }

    /// An atom as text, its objects among the grounder's or, after them, `new`.
    fn atom_name_with(&self, key: &[u32], new: &[(String, String)]) -> String {
        let mut s = format!("({}", self.predicates[key[0] as usize]);
        for &o in &key[1..] {
            s.push(' ');
            let o = o as usize;
            s.push_str(self.objects.get(o).unwrap_or_else(|| &new[o - self.objects.len()].0));
        }
        s.push(')');
        s
    }

    /// Reads the problem's numeric values: only a fresh grounding has them.
    fn read_values(&mut self, problem: &Problem) -> Result<(), GroundError> {
        for a in &problem.assignments {
            let f = *self
                .functions
                .get(&a.function.predicate.text)
                .ok_or_else(|| undeclared(&a.function.predicate.text))?;
            let mut key = vec![f];
            for t in &a.function.args {
                key.push(self.object(t.name().text.as_str())?);
            }
            self.values.insert(key.into_boxed_slice(), a.value);
        }
        Ok(())
    }
}

/// The positive preconditions other than trigger `k`, in the order to join them: each time
/// the one whose parameters are most bound by those before (all bound is a mere lookup, one
/// bound goes through the index), then the one with fewest parameters; so that no
/// precondition whose arguments are all free (a scan of every atom reached of its predicate)
/// comes before one that would have bound them.
fn join_order(positive: &[SchemaAtom], k: usize) -> Vec<usize> {
    let params = |a: &SchemaAtom| -> Vec<usize> {
        a.args.iter().filter_map(|s| if let Slot::Param(i) = *s { Some(i) } else { None }).collect()
    };
    let mut bound: Vec<usize> = params(&positive[k]);
    let mut left: Vec<usize> = (0..positive.len()).filter(|&i| i != k).collect();
    let mut order = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let rank = |&i: &usize| {
            let p = params(&positive[i]);
            let free = p.iter().filter(|v| !bound.contains(v)).count();
            let some_bound = free < p.len() || p.is_empty();
            // All bound first, then some bound, then none; fewer free parameters first.
            (free > 0, !some_bound, free, i)
        };
        let at = (0..left.len()).min_by_key(|&j| rank(&left[j])).expect("not empty");
        let next = left.remove(at);
        bound.extend(params(&positive[next]));
        order.push(next);
    }
    order
}

#[derive(Debug, Clone, Copy)]
enum Part {
    Positive,
    Negative,
    Add,
    Del,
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
