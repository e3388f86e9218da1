//! Goal expansion as PDDL: a small typed model of a domain and a problem, printed as PDDL text,
//! the rescue domain, and the problem of one agent and one goal built from what the command
//! centre knows ([`CentreWorld`]), never from the true world.
//!
//! # The domain
//!
//! STRIPS with typing (`:strips :typing`), the fragment every classical planner reads,
//! pyperplan included: positive preconditions only (pyperplan has no negative ones), no
//! numbers, no conditional effects, no disjunctive goals, no constants. Types: `area` with
//! `road` and `building`, and `human` with `civilian` and `agent`, which has `ambulance`,
//! `police` and `brigade`.
//! Objects are named by kind and entity id (`road255`, `building300`, `ambulance1302`,
//! `civilian1200`), as `rescue replay` names them.
//!
//! | action | parameters | what it says | dispatched as |
//! |---|---|---|---|
//! | `move` | agent, from, to | walk one link of the known passable graph | `Move` (runs of moves as one) |
//! | `rescue` | ambulance, human, area | dig a civilian or an agent out | `Rescue`, repeated until buriedness 0 |
//! | `load` | ambulance, civilian, area | take it aboard (not buried, ambulance empty) | `Load` |
//! | `unload` | ambulance, civilian, refuge | set it down in a refuge | `Unload` |
//! | `extinguish` | brigade, stand, building | put a fire out from within reach | `Extinguish`, repeated until out |
//! | `refill` | brigade, water source | fill the tank | `Rest`, repeated until full |
//! | `clear` | police, stand, road | clear a road's debris from it or beside it | `Clear`, repeated until none |
//! | `look` | agent, stand, area | see an area from it or beside it | `Rest`, none if already in view |
//!
//! Simplifications, each because STRIPS has no counters or because it keeps problems small:
//!
//! - **Macro-actions.** `rescue`, `extinguish`, `refill` and `clear` are one PDDL action each,
//!   which the dispatcher repeats until its effect holds in the world (buriedness 0, fire out,
//!   tank full, no debris left): a planner does not count how many steps they take.
//! - **One tank puts a fire out.** `extinguish` keeps `has-water` (any water counts). When the
//!   tank runs dry before the fire is out, the plan stops there and the goal is expanded again:
//!   the new problem has no `has-water`, so its plan refills first. `refill` fills the tank
//!   (10 steps in a refuge, 38 on a hydrant with the default config): a planner does not know
//!   that either, the built-in one does.
//! - **Passable links.** `(link ?x ?y)` for every map link among the problem's areas whose
//!   start `?x` is not known blocked: a road the centre knows to be covered at
//!   `Params::impassable_share` or more, the simulator's own rule. Roads never seen are
//!   assumed passable. A blocked road can be entered (a police force walks up to the debris it
//!   clears) but not walked through, except the agent's own area and, for a rescue, the
//!   human's area: an agent can always leave where it stands, and an ambulance must leave
//!   the place it dug in. A police force does not plan to clear its own way: another `clear`
//!   goal does that.
//! - **Reach.** `in-reach` holds for the areas whose centroid lies within
//!   `fire.extinguish.max-distance` (50 m) of the building's, the simulator's test, if they
//!   are roads or buildings that do not burn (refuges, centres): a fire spreads to the
//!   buildings around it, and standing in one that burns hurts;
//!   `clear-reach` for the road itself and its neighbours (the simulator also allows any spot
//!   within `clear.repair.distance` of the debris, left out); `in-view` for the area itself and
//!   its neighbours, which perception always shows (a farther line of sight is not counted on).
//! - **Delivery.** `unload` is only in a refuge, and says `delivered`: the goal "in any refuge"
//!   needs no disjunction. Only civilians are delivered; an agent dug out acts for itself.
//! - **Where humans are.** `at` places the acting agent, `human-at` a human to dig out or
//!   carry (a buried agent too), so that no plan moves anyone but its agent.
//! - **One agent.** The problem has the agent, its target, the civilian it carries if any, and
//!   the areas around its route; other agents and entities are left out.
//!
//! # Which areas a problem holds
//!
//! A problem holds the corridor that matters: every area of the built-in planner's route (its
//! moves, the areas it acts on, the target's area), and their neighbours. The built-in plan is
//! thus always a plan of the problem (tested), and an external planner can find another or a
//! shorter route within a ring of one area around it, not a route far from it. This keeps
//! problems small: pyperplan grounds `move` and `look` over all pairs of areas, so its time
//! grows with the square of their number (`docs/planning.md` gives the sizes and times
//! measured). When the built-in planner finds no route there is
//! no problem either: the error says which leg has no known passable path.

use super::built_in::built_in;
use super::names::{agent_name, agent_type, area_name, human_name};
use super::situation::{in_reach, Situation, TargetState};
use super::step::{PlanError, PlanStep};
use crate::goal::Goal;
use crate::known::CentreWorld;
use rescue_world::map::AreaIdx;
use rescue_world::sim::{City, HumanKind};
use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

/// A predicate applied to arguments: variables (`?x`) in a domain, objects in a problem.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Atom {
    pub predicate: String,
    pub args: Vec<String>,
}

impl Atom {
    pub fn new(predicate: &str, args: &[&str]) -> Atom {
        Atom { predicate: predicate.into(), args: args.iter().map(|&a| a.into()).collect() }
    }
}

impl fmt::Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "({}", self.predicate)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        write!(f, ")")
    }
}

/// A name with its type: `?x - area` in a domain, `road12 - road` in a problem.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Typed {
    pub name: String,
    pub ty: String,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Predicate {
    pub name: String,
    pub params: Vec<Typed>,
}

/// An action schema: STRIPS, preconditions and effects as lists of atoms.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    pub name: String,
    pub params: Vec<Typed>,
    pub precondition: Vec<Atom>,
    pub add: Vec<Atom>,
    pub delete: Vec<Atom>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Domain {
    pub name: String,
    /// Each type with its parent (`object` at the top), parents first.
    pub types: Vec<Typed>,
    pub predicates: Vec<Predicate>,
    pub actions: Vec<Schema>,
}

impl Domain {
    pub fn action(&self, name: &str) -> Option<&Schema> {
        self.actions.iter().find(|a| a.name == name)
    }

    /// Whether type `ty` is `of` or below it.
    pub fn is_a(&self, ty: &str, of: &str) -> bool {
        let mut t = ty;
        // The hierarchy is a tree given parents first, so a walk up ends within its length.
        for _ in 0..=self.types.len() {
            if t == of {
                return true;
            }
            match self.types.iter().find(|x| x.name == t) {
                Some(x) => t = &x.ty,
                None => return of == "object",
            }
        }
        false
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub name: String,
    pub domain: String,
    /// Printed as `;` lines before the problem: what it is about.
    pub comments: Vec<String>,
    pub objects: Vec<Typed>,
    pub init: Vec<Atom>,
    /// A conjunction.
    pub goal: Vec<Atom>,
}

impl Problem {
    /// The type of an object.
    pub fn object_type(&self, name: &str) -> Option<&str> {
        self.objects.iter().find(|o| o.name == name).map(|o| o.ty.as_str())
    }
}

/// `?a - agent ?x ?y - area`: consecutive names of one type grouped.
fn typed_line(list: &[Typed]) -> String {
    groups(list).iter().map(|(names, ty)| format!("{} - {ty}", names.join(" "))).collect::<Vec<_>>().join(" ")
}

/// Runs of names of one type, in order.
fn groups(list: &[Typed]) -> Vec<(Vec<&str>, &str)> {
    let mut out: Vec<(Vec<&str>, &str)> = Vec::new();
    for t in list {
        match out.last_mut() {
            Some((names, ty)) if *ty == t.ty => names.push(&t.name),
            _ => out.push((vec![&t.name], &t.ty)),
        }
    }
    out
}

fn conjunction(atoms: &[Atom]) -> String {
    format!("(and {})", atoms.iter().map(Atom::to_string).collect::<Vec<_>>().join(" "))
}

impl fmt::Display for Domain {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        writeln!(f, "(define (domain {})", self.name)?;
        writeln!(f, "  (:requirements :strips :typing)")?;
        writeln!(f, "  (:types")?;
        // One line per parent, in the order parents first appear.
        let mut parents: Vec<&str> = Vec::new();
        for t in &self.types {
            if !parents.contains(&t.ty.as_str()) {
                parents.push(&t.ty);
            }
        }
        for (i, p) in parents.iter().enumerate() {
            let names: Vec<&str> = self.types.iter().filter(|t| &t.ty == p).map(|t| t.name.as_str()).collect();
            write!(f, "    {} - {p}", names.join(" "))?;
            writeln!(f, "{}", if i + 1 == parents.len() { ")" } else { "" })?;
        }
        writeln!(f, "  (:predicates")?;
        for (i, p) in self.predicates.iter().enumerate() {
            let close = if i + 1 == self.predicates.len() { ")" } else { "" };
            writeln!(f, "    ({} {}){close}", p.name, typed_line(&p.params))?;
        }
        for (i, a) in self.actions.iter().enumerate() {
            writeln!(f, "  (:action {}", a.name)?;
            writeln!(f, "    :parameters ({})", typed_line(&a.params))?;
            writeln!(f, "    :precondition {}", conjunction(&a.precondition))?;
            let effects: Vec<Atom> = a
                .add
                .iter()
                .cloned()
                .chain(a.delete.iter().map(|d| Atom { predicate: "not".into(), args: vec![d.to_string()] }))
                .collect();
            let close = if i + 1 == self.actions.len() { ")" } else { "" };
            writeln!(f, "    :effect {}){close}", conjunction(&effects))?;
        }
        Ok(())
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        for c in &self.comments {
            writeln!(f, "; {c}")?;
        }
        writeln!(f, "(define (problem {})", self.name)?;
        writeln!(f, "  (:domain {})", self.domain)?;
        writeln!(f, "  (:objects")?;
        // Ten names a line at most, so that a problem reads in a terminal.
        for (names, ty) in groups(&self.objects) {
            for chunk in names.chunks(10) {
                writeln!(f, "    {} - {ty}", chunk.join(" "))?;
            }
        }
        writeln!(f, "  )")?;
        writeln!(f, "  (:init")?;
        for a in &self.init {
            writeln!(f, "    {a}")?;
        }
        writeln!(f, "  )")?;
        writeln!(f, "  (:goal {}))", conjunction(&self.goal))
    }
}

/// `?a - agent ?x - area` as a list.
fn params(text: &str) -> Vec<Typed> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut out = Vec::new();
    let mut pending = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i] == "-" && i + 1 < tokens.len() {
            for n in pending.drain(..) {
                out.push(Typed { name: n, ty: tokens[i + 1].into() });
            }
            i += 2;
        } else {
            pending.push(tokens[i].to_string());
            i += 1;
        }
    }
    out.extend(pending.into_iter().map(|name| Typed { name, ty: "object".into() }));
    out
}

/// `(at ?a ?x) (link ?x ?y)` as a list of atoms.
fn atoms(text: &str) -> Vec<Atom> {
    text.split('(')
        .filter_map(|part| {
            let inner = part.split(')').next()?;
            let mut words = inner.split_whitespace();
            let predicate = words.next()?.to_string();
            Some(Atom { predicate, args: words.map(str::to_string).collect() })
        })
        .collect()
}

fn schema(name: &str, parameters: &str, precondition: &str, add: &str, delete: &str) -> Schema {
    Schema {
        name: name.into(),
        params: params(parameters),
        precondition: atoms(precondition),
        add: atoms(add),
        delete: atoms(delete),
    }
}

/// The rescue domain (see the module docs).
pub fn domain() -> Domain {
    let types =
        params("area human - object road building - area civilian agent - human ambulance police brigade - agent");
    let predicates = [
        ("at", "?a - agent ?x - area"),
        ("link", "?x ?y - area"),
        ("human-at", "?h - human ?x - area"),
        ("buried", "?h - human"),
        ("unburied", "?h - human"),
        ("carrying", "?a - ambulance ?c - civilian"),
        ("empty", "?a - ambulance"),
        ("delivered", "?c - civilian"),
        ("is-refuge", "?x - building"),
        ("burning", "?b - building"),
        ("extinguished", "?b - building"),
        ("in-reach", "?x - area ?b - building"),
        ("has-water", "?a - brigade"),
        ("water-source", "?x - area"),
        ("debris", "?r - road"),
        ("cleared", "?r - road"),
        ("clear-reach", "?x - area ?r - road"),
        ("in-view", "?x ?y - area"),
        ("seen", "?y - area"),
    ]
    .map(|(name, p)| Predicate { name: name.into(), params: params(p) })
    .to_vec();
    let actions = vec![
        schema("move", "?a - agent ?x ?y - area", "(at ?a ?x) (link ?x ?y)", "(at ?a ?y)", "(at ?a ?x)"),
        schema(
            "rescue",
            "?a - ambulance ?h - human ?x - area",
            "(at ?a ?x) (human-at ?h ?x) (buried ?h)",
            "(unburied ?h)",
            "(buried ?h)",
        ),
        schema(
            "load",
            "?a - ambulance ?c - civilian ?x - area",
            "(at ?a ?x) (human-at ?c ?x) (unburied ?c) (empty ?a)",
            "(carrying ?a ?c)",
            "(human-at ?c ?x) (empty ?a)",
        ),
        schema(
            "unload",
            "?a - ambulance ?c - civilian ?x - building",
            "(at ?a ?x) (carrying ?a ?c) (is-refuge ?x)",
            "(human-at ?c ?x) (delivered ?c) (empty ?a)",
            "(carrying ?a ?c)",
        ),
        schema(
            "extinguish",
            "?a - brigade ?x - area ?b - building",
            "(at ?a ?x) (in-reach ?x ?b) (burning ?b) (has-water ?a)",
            "(extinguished ?b)",
            "(burning ?b)",
        ),
        schema("refill", "?a - brigade ?x - area", "(at ?a ?x) (water-source ?x)", "(has-water ?a)", ""),
        schema(
            "clear",
            "?a - police ?x - area ?r - road",
            "(at ?a ?x) (clear-reach ?x ?r) (debris ?r)",
            "(cleared ?r)",
            "(debris ?r)",
        ),
        schema("look", "?a - agent ?x ?y - area", "(at ?a ?x) (in-view ?x ?y)", "(seen ?y)", ""),
    ];
    Domain { name: "rescue".into(), types, predicates, actions }
}

/// The problem of `agent` pursuing `goal`, from what the centre knows.
pub fn problem(city: &City, centre: &CentreWorld, agent: u32, goal: &Goal) -> Result<Problem, PlanError> {
    let (situation, _, areas) = built_in(city, centre, None, agent, goal)?;
    Ok(problem_of(&situation, &areas))
}

/// The problem of a situation over the areas of its route (see the module docs).
pub(crate) fn problem_of(s: &Situation, route: &[AreaIdx]) -> Problem {
    let areas = areas_around(s, route);
    let me = agent_name(s.kind, s.agent);
    let objects = objects(s, &me, &areas);
    let mut init = vec![Atom::new("at", &[&me, &area_name(s.city, s.at)])];
    init.extend(agent_facts(s, &me));
    init.extend(links(s, &areas));
    init.extend(water_sources(s, &areas));
    let (target_facts, goal, about) = target(s, &areas);
    init.extend(target_facts);
    let comments = comments(s, route, &areas, &about);
    Problem {
        name: format!("{}-{}-{}", s.goal.kind(), me, goal[0].args[0]),
        domain: "rescue".into(),
        comments,
        objects,
        init,
        goal,
    }
}

/// The route's areas and their neighbours, by entity id, as a reader looks them up.
fn areas_around(s: &Situation, route: &[AreaIdx]) -> Vec<AreaIdx> {
    let map = &s.city.map;
    let mut set: BTreeSet<AreaIdx> = BTreeSet::new();
    for &a in route {
        set.insert(a);
        set.extend(map.neighbours(a).iter().copied());
    }
    let mut areas: Vec<AreaIdx> = set.into_iter().collect();
    areas.sort_by_key(|&a| map.area(a).id);
    areas
}

/// The agent, the humans it deals with (the target, the civilian aboard), then the roads and
/// the buildings.
fn objects(s: &Situation, me: &str, areas: &[AreaIdx]) -> Vec<Typed> {
    let map = &s.city.map;
    let mut objects = vec![Typed { name: me.to_string(), ty: agent_type(s.kind).into() }];
    let mut humans = Vec::new();
    if let TargetState::Human { id, kind, .. } = s.target {
        humans.push((id, kind));
    }
    if let Some(c) = s.carrying.filter(|&c| !humans.iter().any(|&(h, _)| h == c)) {
        humans.push((c, HumanKind::Civilian));
    }
    for &(id, kind) in &humans {
        objects.push(Typed { name: human_name(kind, id), ty: agent_type(kind).into() });
    }
    for ty in ["road", "building"] {
        for &a in areas {
            if (ty == "building") == map.area(a).is_building() {
                objects.push(Typed { name: area_name(s.city, a), ty: ty.into() });
            }
        }
    }
    objects
}

/// What the agent holds: an ambulance's load, a brigade's water.
fn agent_facts(s: &Situation, me: &str) -> Vec<Atom> {
    let civilian = |id: u32| human_name(HumanKind::Civilian, id);
    let mut facts = Vec::new();
    match s.kind {
        HumanKind::AmbulanceTeam => match s.carrying {
            None => facts.push(Atom::new("empty", &[me])),
            Some(c) => {
                facts.push(Atom::new("carrying", &[me, &civilian(c)]));
                if !matches!(s.target, TargetState::Human { id, .. } if id == c) {
                    facts.push(Atom::new("unburied", &[&civilian(c)]));
                }
            }
        },
        HumanKind::FireBrigade if s.water > 0 => facts.push(Atom::new("has-water", &[me])),
        _ => {}
    }
    facts
}

/// The links between the problem's areas. A blocked area is left only from where the agent
/// stands and where a human is dug out.
fn links(s: &Situation, areas: &[AreaIdx]) -> Vec<Atom> {
    let map = &s.city.map;
    let human_area = match s.target {
        TargetState::Human { area, aboard: false, .. } => Some(area),
        _ => None,
    };
    let mut links = Vec::new();
    for &x in areas {
        if s.blocked[x.index()] && x != s.at && Some(x) != human_area {
            continue;
        }
        for &y in map.neighbours(x) {
            if areas.binary_search_by_key(&map.area(y).id, |&a| map.area(a).id).is_ok() {
                links.push(Atom::new("link", &[&area_name(s.city, x), &area_name(s.city, y)]));
            }
        }
    }
    links
}

/// Refuges, and where a tank is filled: refuges and hydrants.
fn water_sources(s: &Situation, areas: &[AreaIdx]) -> Vec<Atom> {
    let city = s.city;
    let mut facts = Vec::new();
    for &a in areas {
        if city.is_refuge(a) {
            facts.push(Atom::new("is-refuge", &[&area_name(city, a)]));
        }
        if city.is_refuge(a) || city.is_hydrant(a) {
            facts.push(Atom::new("water-source", &[&area_name(city, a)]));
        }
    }
    facts
}

/// The target's facts, the goal, and the goal in words for the problem's comment.
fn target(s: &Situation, areas: &[AreaIdx]) -> (Vec<Atom>, Vec<Atom>, String) {
    let (city, map) = (s.city, &s.city.map);
    let name = |a: AreaIdx| area_name(city, a);
    let near = |target: AreaIdx, x: AreaIdx| x == target || map.neighbours(target).contains(&x);
    let mut facts = Vec::new();
    let (goal, about) = match s.target {
        TargetState::Human { id, kind, area, buried, aboard } => {
            let c = human_name(kind, id);
            if !aboard {
                facts.push(Atom::new("human-at", &[&c, &name(area)]));
            }
            facts.push(Atom::new(if buried { "buried" } else { "unburied" }, &[&c]));
            if !aboard && city.is_refuge(area) {
                facts.push(Atom::new("delivered", &[&c]));
            }
            let deliver = matches!(s.goal, Goal::Rescue { deliver: true, .. });
            let mut goal = vec![Atom::new("unburied", &[&c])];
            if deliver {
                goal.push(Atom::new("delivered", &[&c]));
            }
            let about = format!(
                "{} {id}{}, {}",
                kind.name(),
                if aboard { " (aboard)" } else { "" },
                if deliver { "dig out and deliver to a refuge" } else { "dig out" }
            );
            (goal, about)
        }
        TargetState::Road { road, debris } => {
            let r = name(road);
            facts.push(Atom::new(if debris { "debris" } else { "cleared" }, &[&r]));
            for &x in areas.iter().filter(|&&x| near(road, x)) {
                facts.push(Atom::new("clear-reach", &[&name(x), &r]));
            }
            (vec![Atom::new("cleared", &[&r])], format!("road {}, clear its debris", map.area(road).id))
        }
        TargetState::Building { building, burning } => {
            let b = name(building);
            facts.push(Atom::new(if burning { "burning" } else { "extinguished" }, &[&b]));
            for &x in areas.iter().filter(|&&x| in_reach(city, x, building)) {
                facts.push(Atom::new("in-reach", &[&name(x), &b]));
            }
            (vec![Atom::new("extinguished", &[&b])], format!("building {}, put its fire out", map.area(building).id))
        }
        TargetState::Area(area) => {
            let t = name(area);
            for &x in areas.iter().filter(|&&x| near(area, x)) {
                facts.push(Atom::new("in-view", &[&name(x), &t]));
            }
            (vec![Atom::new("seen", &[&t])], format!("area {}, go and see it", map.area(area).id))
        }
    };
    (facts, goal, about)
}

/// Who pursues what from where, and how the problem's areas were chosen.
fn comments(s: &Situation, route: &[AreaIdx], areas: &[AreaIdx], about: &str) -> Vec<String> {
    vec![
        format!(
            "{} {} at {} (as known at step {}): {} {about}",
            s.kind.name(),
            s.agent,
            s.city.map.area(s.at).id,
            s.time,
            s.goal.kind()
        ),
        format!(
            "{} areas: the built-in route's {} and their neighbours; {} of them known blocked",
            areas.len(),
            route.iter().collect::<BTreeSet<_>>().len(),
            areas.iter().filter(|a| s.blocked[a.index()]).count()
        ),
    ]
}

/// Writes `domain.pddl` and `problem.pddl` of `agent` pursuing `goal` into `dir` (made if
/// missing); gives their paths.
pub fn write_for(
    city: &City,
    centre: &CentreWorld,
    agent: u32,
    goal: &Goal,
    dir: &Path,
) -> Result<(PathBuf, PathBuf), PlanError> {
    let problem = problem(city, centre, agent, goal)?;
    write_files(&problem, dir)
}

/// Writes the rescue domain and `problem` into `dir`.
pub fn write_files(problem: &Problem, dir: &Path) -> Result<(PathBuf, PathBuf), PlanError> {
    let io = |path: &Path, e: std::io::Error| PlanError::Io(format!("{}: {e}", path.display()));
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let (d, p) = (dir.join("domain.pddl"), dir.join("problem.pddl"));
    std::fs::write(&d, domain().to_string()).map_err(|e| io(&d, e))?;
    std::fs::write(&p, problem.to_string()).map_err(|e| io(&p, e))?;
    Ok((d, p))
}

impl PlanStep {
    /// The step as the PDDL ground atom it is: `(move ambulance1302 road255 road256)`.
    pub fn atom(&self) -> Atom {
        Atom { predicate: self.name.clone(), args: self.args.clone() }
    }
}
