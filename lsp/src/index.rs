//! Every name in a file, resolved to what it names: the one walk of the syntax tree that
//! definitions, references, rename, hover and document symbols read. Names are resolved
//! against the checked knowledge base, which holds the frames and slots even when rules have
//! errors, so a half-finished file still navigates.

use framescript::kb::{FrameId, KnowledgeBase, Range as SlotRange};
use framescript::span::Span;
use framescript::syntax::ast::{
    Chain, Cond, FacetKind, InSet, InstanceKind, Item, Operand, Program, RangeSpec, Rule, SlotDecl, Term,
};
use std::collections::{HashMap, HashSet};

/// What a name names. A slot is known by the frame that declares it; a value by its text, as
/// one atom is the same value in every range that admits it.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Symbol {
    Frame(String),
    Slot { frame: String, slot: String },
    Value(String),
    Instance(String),
    Case(String),
}

impl Symbol {
    pub fn name(&self) -> &str {
        match self {
            Symbol::Frame(n) | Symbol::Value(n) | Symbol::Instance(n) | Symbol::Case(n) => n,
            Symbol::Slot { slot, .. } => slot,
        }
    }
}

/// One name in the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occurrence {
    pub symbol: Symbol,
    pub span: Span,
    /// A declaration rather than a use: a frame's or slot's head, a value in a `range`, an
    /// instance's or case's id.
    pub declares: bool,
}

/// Where a rule sits: the slot whose `if_needed` holds it and its index among the slot's
/// rules, in source order, as explanations number them from 1.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RuleSite {
    pub frame: String,
    pub slot: String,
    pub index: usize,
    pub span: Span,
}

#[derive(Debug, Default)]
pub struct Index {
    /// In source order.
    pub occurrences: Vec<Occurrence>,
    pub rules: Vec<RuleSite>,
}

impl Index {
    pub fn build(program: &Program, kb: &KnowledgeBase) -> Index {
        let values = kb
            .frames
            .iter()
            .flat_map(|f| &f.slots)
            .filter_map(|s| match &s.range {
                SlotRange::Enum(vs) => Some(vs.iter().cloned()),
                _ => None,
            })
            .flatten()
            .collect();
        let mut walk = Walk { kb, values, index: Index::default(), frame: None, slot: None, vars: HashMap::new() };
        for item in &program.items {
            match item {
                Item::Frame(f) => {
                    walk.frame = kb.frame(&f.name.text);
                    walk.add(Symbol::Frame(f.name.text.clone()), f.name.span, true);
                    for p in &f.parents {
                        walk.add(Symbol::Frame(p.text.clone()), p.span, false);
                    }
                    for slot in &f.slots {
                        walk.slot_decl(&f.name.text, slot);
                    }
                }
                Item::Instance(i) => {
                    let symbol = match i.kind {
                        InstanceKind::Frame => Symbol::Instance(i.id.text.clone()),
                        InstanceKind::Case => Symbol::Case(i.id.text.clone()),
                    };
                    walk.add(symbol, i.id.span, true);
                    let frames: Vec<FrameId> = i.parents.iter().filter_map(|p| kb.frame(&p.text)).collect();
                    for p in &i.parents {
                        walk.add(Symbol::Frame(p.text.clone()), p.span, false);
                    }
                    for (key, value) in &i.values {
                        if let Some(declared) = frames.iter().find_map(|&f| kb.slot(f, &key.text)).map(|(f, _)| f) {
                            walk.add_slot(declared, &key.text, key.span);
                        }
                        walk.term(value);
                    }
                }
            }
        }
        let mut index = walk.index;
        index.occurrences.sort_by_key(|o| (o.span.start, o.span.end));
        index
    }

    /// The name under a byte offset (the end of a name counts, so a cursor just after it
    /// finds it).
    pub fn at(&self, offset: usize) -> Option<&Occurrence> {
        self.occurrences.iter().find(|o| o.span.start <= offset && offset <= o.span.end)
    }

    pub fn of<'a>(&'a self, symbol: &'a Symbol) -> impl Iterator<Item = &'a Occurrence> + 'a {
        self.occurrences.iter().filter(move |o| &o.symbol == symbol)
    }

    /// The innermost rule whose text holds the offset.
    pub fn rule_at(&self, offset: usize) -> Option<&RuleSite> {
        self.rules
            .iter()
            .filter(|r| r.span.start <= offset && offset <= r.span.end)
            .min_by_key(|r| r.span.end - r.span.start)
    }
}

struct Walk<'kb> {
    kb: &'kb KnowledgeBase,
    /// Every value of every enumerated range.
    values: HashSet<String>,
    index: Index,
    /// The frame whose declaration is being walked.
    frame: Option<FrameId>,
    /// The slot whose facets are being walked, and the count of its rules so far.
    slot: Option<(String, usize)>,
    /// The frame each variable of the current slot's rules stands for.
    vars: HashMap<String, FrameId>,
}

impl Walk<'_> {
    fn add(&mut self, symbol: Symbol, span: Span, declares: bool) {
        if span.end > span.start {
            self.index.occurrences.push(Occurrence { symbol, span, declares });
        }
    }

    fn add_slot(&mut self, declared: FrameId, slot: &str, span: Span) {
        let frame = self.kb.frames[declared].name.clone();
        self.add(Symbol::Slot { frame, slot: slot.to_string() }, span, false);
    }

    fn slot_decl(&mut self, frame: &str, slot: &SlotDecl) {
        self.add(Symbol::Slot { frame: frame.to_string(), slot: slot.name.text.clone() }, slot.name.span, true);
        self.slot = Some((slot.name.text.clone(), 0));
        self.vars.clear();
        for p in &slot.params {
            self.add(Symbol::Frame(p.frame.text.clone()), p.frame.span, false);
            if let Some(f) = self.kb.frame(&p.frame.text) {
                self.vars.insert(p.var.text.clone(), f);
            }
        }
        for facet in &slot.facets {
            match &facet.kind {
                FacetKind::Range(RangeSpec::Enum(values, _)) => {
                    for v in values {
                        self.add(Symbol::Value(v.text.clone()), v.span, true);
                    }
                }
                FacetKind::Range(RangeSpec::Frame(f)) => self.add(Symbol::Frame(f.text.clone()), f.span, false),
                FacetKind::Default(t) => self.term(t),
                FacetKind::IfNeeded(chain) => self.chain(chain),
                FacetKind::Daemon(_, action) => self.daemon(action),
                _ => {}
            }
        }
        self.slot = None;
    }

    /// `rdr_frame([s1, s2])` names slots of the frame; other actions hold terms.
    fn daemon(&mut self, action: &Term) {
        if let Term::Compound { functor, args, .. } = action {
            if functor.text == "rdr_frame" {
                for a in args {
                    if let Term::List(items, _) = a {
                        for item in items {
                            if let (Term::Atom(n), Some(frame)) = (item, self.frame) {
                                if let Some((declared, _)) = self.kb.slot(frame, &n.text) {
                                    self.add_slot(declared, &n.text, n.span);
                                }
                            }
                        }
                    }
                }
                return;
            }
        }
        self.term(action);
    }

    fn chain(&mut self, chain: &Chain) {
        for rule in &chain.rules {
            self.rule(rule);
        }
    }

    fn rule(&mut self, rule: &Rule) {
        if let (Some((slot, count)), Some(frame)) = (&mut self.slot, self.frame) {
            let site = RuleSite {
                frame: self.kb.frames[frame].name.clone(),
                slot: slot.clone(),
                index: *count,
                span: rule.span,
            };
            *count += 1;
            self.index.rules.push(site);
        }
        self.cond(&rule.cond);
        self.term(&rule.concl);
        match &rule.because {
            Some(Term::Atom(case)) => self.add(Symbol::Case(case.text.clone()), case.span, false),
            Some(other) => self.term(other),
            None => {}
        }
        if let Some(except) = &rule.except {
            self.chain(except);
        }
    }

    fn cond(&mut self, cond: &Cond) {
        match cond {
            Cond::True(_) | Cond::False(_) => {}
            Cond::And(cs) | Cond::Or(cs) => cs.iter().for_each(|c| self.cond(c)),
            Cond::Not(c, _) => self.cond(c),
            Cond::Cmp { lhs, rhs, .. } => {
                self.operand(lhs);
                self.operand(rhs);
            }
            Cond::In { operand, set, .. } => {
                self.operand(operand);
                if let InSet::List(terms) = set {
                    terms.iter().for_each(|t| self.term(t));
                }
            }
            Cond::Exists { frame, var, body, .. } => {
                self.add(Symbol::Frame(frame.text.clone()), frame.span, false);
                if let Some(f) = self.kb.frame(&frame.text) {
                    self.vars.insert(var.text.clone(), f);
                }
                if let Some(b) = body {
                    self.cond(b);
                }
            }
            Cond::Test { functor, .. } => {
                if let Some(symbol) = self.atom(&functor.text) {
                    self.add(symbol, functor.span, false);
                }
            }
        }
    }

    /// The frame whose instances an operand refers to, when its slot's range says.
    fn operand(&mut self, operand: &Operand) -> Option<FrameId> {
        match operand {
            Operand::This(name, _) => {
                let frame = self.frame?;
                self.slot_use(frame, &name.text, name.span)
            }
            Operand::Of(name, inner, _) => {
                let of = self.operand(inner);
                match of {
                    Some(f) => self.slot_use(f, &name.text, name.span),
                    None => self.slot_by_name(&name.text, name.span),
                }
            }
            Operand::SlotOf(name, var, _) => match self.vars.get(&var.text).copied() {
                Some(f) => self.slot_use(f, &name.text, name.span),
                None => self.slot_by_name(&name.text, name.span),
            },
            Operand::Atom(n) => {
                if let Some(symbol) = self.atom(&n.text) {
                    self.add(symbol, n.span, false);
                }
                None
            }
            Operand::Var(v) => self.vars.get(&v.text).copied(),
            Operand::Number(..) => None,
        }
    }

    /// A slot read from an instance of `frame`; gives the frame its range refers to.
    fn slot_use(&mut self, frame: FrameId, name: &str, span: Span) -> Option<FrameId> {
        let (declared, slot) = self.kb.slot(frame, name)?;
        let target = match slot.range {
            SlotRange::Frame(f) => Some(f),
            _ => None,
        };
        self.add_slot(declared, name, span);
        target
    }

    /// A slot read from something whose frame is not known: the slot of that name, when only
    /// one frame declares it.
    fn slot_by_name(&mut self, name: &str, span: Span) -> Option<FrameId> {
        let mut declaring = self.kb.frames.iter().enumerate().filter(|(_, f)| f.slots.iter().any(|s| s.name == name));
        let (first, _) = declaring.next()?;
        if declaring.next().is_some() {
            return None;
        }
        self.slot_use(first, name, span)
    }

    fn term(&mut self, term: &Term) {
        match term {
            Term::Atom(n) => {
                if let Some(symbol) = self.atom(&n.text) {
                    self.add(symbol, n.span, false);
                }
            }
            Term::Compound { args, .. } => args.iter().for_each(|a| self.term(a)),
            Term::List(items, _) => items.iter().for_each(|a| self.term(a)),
            Term::Var(_) | Term::Number(..) | Term::Str(..) => {}
        }
    }

    /// What an atom in a condition or a term names: a value of some range, else a frame, an
    /// instance or a case.
    fn atom(&self, text: &str) -> Option<Symbol> {
        if self.values.contains(text) {
            Some(Symbol::Value(text.to_string()))
        } else if self.kb.frame(text).is_some() {
            Some(Symbol::Frame(text.to_string()))
        } else if self.kb.instance(text).is_some() {
            Some(Symbol::Instance(text.to_string()))
        } else if self.kb.case(text).is_some() {
            Some(Symbol::Case(text.to_string()))
        } else {
            None
        }
    }
}
