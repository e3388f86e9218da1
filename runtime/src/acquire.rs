//! Knowledge acquisition (`docs/language.md`, "Knowledge acquisition"): a trainer says a decided value should be another; the
//! system shows the cornerstone case of the rule that answered beside the current case, offers
//! the differences, and turns the trainer's pick into a new rule placed under the rule evaluated
//! last, checked against every stored cornerstone case first.

use crate::edit::{rule_at, Edit, Placement};
use crate::knowledge::Knowledge;
use framescript::format;
use framescript::interp::{Interpreter, Step};
use framescript::kb::{FrameId, Instance, KnowledgeBase, Range, Slot, Value};
use framescript::span::Span;
use framescript::syntax::ast::{self, CmpOp, InstanceDecl, InstanceKind, Name, Operand, Term};
use serde::Serialize;
use std::borrow::Cow;
use std::fmt;

/// What is being corrected: a slot of an instance, with arguments for a relation slot.
#[derive(Debug, Clone)]
pub struct Target {
    pub instance: Instance,
    pub slot: String,
    pub args: Vec<Value>,
}

/// One candidate condition for the new rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    /// The condition as a rule writes it (`this buriedness == buried`).
    pub text: String,
    #[serde(skip)]
    pub cond: ast::Cond,
}

/// The values shown side by side: each offered slot (or parameter) in the current case and in
/// the cornerstone case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub slot: String,
    pub current: Option<Value>,
    pub cornerstone: Option<Value>,
}

/// The first half of an acquisition: what the trainer is shown before picking.
#[derive(Debug, Clone, Serialize)]
pub struct Proposal {
    #[serde(skip)]
    pub target: Target,
    /// The generic frame that declares the slot.
    pub frame: String,
    pub slot: String,
    pub old: Option<Value>,
    pub new: Value,
    /// The last rule evaluated (numbered from 1) and whether its condition held.
    pub last: usize,
    pub last_held: bool,
    pub last_rule: String,
    /// The rule that gave the current answer, and its cornerstone case (`None` when no rule
    /// fired; an empty case when the `because` names no stored case).
    pub fired: Option<usize>,
    pub cornerstone: Option<String>,
    pub comparison: Vec<Comparison>,
    pub differences: Vec<Difference>,
    #[serde(skip)]
    relation: Option<Vec<String>>,
}

/// A stored cornerstone case whose answer the new rule would change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseChange {
    pub case: String,
    pub before: Option<Value>,
    pub after: Option<Value>,
}

impl fmt::Display for CaseChange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let show = |v: &Option<Value>| v.as_ref().map_or("no value".to_string(), Value::to_string);
        write!(f, "case `{}` would give {} instead of {}", self.case, show(&self.after), show(&self.before))
    }
}

/// The second half: the new knowledge, not yet kept.
#[derive(Debug, Clone)]
pub struct Update {
    pub edit: Edit,
    pub knowledge: Knowledge,
    /// The rule as the formatter prints it.
    pub rule_text: String,
    pub changes: Vec<CaseChange>,
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum AcquireError {
    #[error("{0}")]
    UnknownSlot(String),
    #[error("slot `{slot}` has no `if_needed` rules to correct")]
    NoRules { slot: String },
    #[error("`{value}` is outside the range of `{slot}`: {range}{}", help_line(.help))]
    OutOfRange { slot: String, value: String, range: String, help: Option<String> },
    #[error("`{slot}` is already decided `{value}`: there is nothing to correct")]
    AlreadyDecided { slot: String, value: String },
    #[error("no difference picked: the new rule needs at least one condition")]
    NothingPicked,
    /// The name given for the new case is no atom, or names something already.
    #[error("{0}")]
    BadCaseName(String),
    #[error("`{pick}` is not one of the offered differences:{}", numbered(.offered))]
    NotOffered { pick: String, offered: Vec<String> },
    #[error(transparent)]
    Edit(crate::edit::EditError),
    /// The update would change stored cases and was not accepted.
    #[error("refused: the new rule would change the answers of stored cases:{}", lines(.0))]
    Refused(Vec<CaseChange>),
}

/// A help on a line of its own after a refusal, or nothing.
pub(crate) fn help_line(help: &Option<String>) -> String {
    help.as_ref().map_or(String::new(), |h| format!("\nhelp: {h}"))
}

/// Each offered difference on a line of its own, numbered from 1.
fn numbered(offered: &[String]) -> String {
    offered.iter().enumerate().map(|(i, o)| format!("\n  {}. {o}", i + 1)).collect()
}

/// Each changed case on a line of its own.
fn lines(changes: &[CaseChange]) -> String {
    changes.iter().map(|c| format!("\n  {c}")).collect()
}

fn name(text: &str) -> Name {
    Name::new(text, Span::default())
}

fn value_term(v: &Value) -> Option<Term> {
    Some(match v {
        Value::Atom(a) | Value::Frame(a) => Term::Atom(name(a)),
        Value::Number(n) => Term::Number(*n, Span::default()),
        Value::Str(s) => Term::Str(s.clone(), Span::default()),
        Value::List(items) => Term::List(items.iter().map(value_term).collect::<Option<_>>()?, Span::default()),
        Value::Term(f, args) => Term::Compound {
            functor: name(f),
            args: args.iter().map(value_term).collect::<Option<_>>()?,
            span: Span::default(),
        },
        // A cornerstone case never refers to live instances, so it loads into any world.
        Value::Ref(_) => return None,
    })
}

fn compare(lhs: Operand, op: CmpOp, value: &Value) -> Option<ast::Cond> {
    let rhs = match value {
        Value::Atom(a) | Value::Frame(a) => Operand::Atom(name(a)),
        Value::Number(n) => Operand::Number(*n, Span::default()),
        _ => return None,
    };
    Some(ast::Cond::Cmp { lhs, op, rhs, span: Span::default() })
}

impl Knowledge {
    /// The slot's declaration as seen from an instance.
    fn declaration(&self, instance: &Instance, slot: &str) -> Result<(FrameId, &Slot), AcquireError> {
        self.kb().instance_slot(instance, slot).ok_or_else(|| {
            let frames: Vec<&str> = instance.frames.iter().map(|&f| self.kb().frames[f].name.as_str()).collect();
            AcquireError::UnknownSlot(format!("`{}` ({}) has no slot `{slot}`", instance.name, frames.join(", ")))
        })
    }

    /// Evaluates the slot's rules on the target and lists the differences (steps 1 and 2).
    pub fn propose(&self, target: Target, new: Value) -> Result<Proposal, AcquireError> {
        let kb = self.kb();
        let (frame, decl) = self.declaration(&target.instance, &target.slot)?;
        let rules = decl.rule.as_ref().ok_or_else(|| AcquireError::NoRules { slot: target.slot.clone() })?;
        if !decl.range.admits(kb, &new) {
            return Err(AcquireError::OutOfRange {
                slot: target.slot.clone(),
                value: new.to_string(),
                range: decl.range.text(kb),
                help: decl.help.clone(),
            });
        }
        let interp = Interpreter::new(kb);
        let (old, trace) = interp.decide(rules, &target.instance, &target.args);
        let old = old.or_else(|| decl.default.clone());
        if old.as_ref() == Some(&new) {
            return Err(AcquireError::AlreadyDecided { slot: target.slot.clone(), value: new.to_string() });
        }
        let Step { rule: last, held } = trace.last().expect("a rule set has at least one rule");
        let chain = self.chain_of(frame, &target.slot).expect("the checked slot has rules");
        let fired_because = trace.fired.and_then(|r| rule_at(chain, r + 1)).and_then(|r| r.because.clone());
        let relation: Option<Vec<String>> =
            (!decl.params.is_empty()).then(|| decl.params.iter().map(|(p, _)| p.clone()).collect());
        let (comparison, cornerstone): (Vec<Comparison>, Option<String>) = match &relation {
            Some(params) => {
                let current = target.args.iter().map(|a| self.frame_of(a)).collect::<Vec<_>>();
                // A relation rule's `because` is the pair it was made for: `before(a, b)`.
                let stored: Vec<Option<Value>> = match &fired_because {
                    Some(Term::Compound { args, .. }) if args.len() == params.len() => args
                        .iter()
                        .map(|t| match t {
                            Term::Atom(n) => Some(Value::Frame(n.text.clone())),
                            _ => None,
                        })
                        .collect(),
                    _ => vec![None; params.len()],
                };
                let comparison = params
                    .iter()
                    .zip(current.into_iter().zip(stored))
                    .map(|(p, (current, cornerstone))| Comparison { slot: p.clone(), current, cornerstone })
                    .collect();
                (comparison, fired_because.as_ref().map(format::term))
            }
            None => {
                let name = trace.cornerstone.clone();
                let stored = name.as_deref().and_then(|n| kb.case(n)).cloned().unwrap_or_else(|| Instance {
                    name: name.clone().unwrap_or_default(),
                    frames: target.instance.frames.clone(),
                    values: Vec::new(),
                    span: Span::default(),
                });
                let comparison = self
                    .offered_slots(&target.instance, decl)
                    .into_iter()
                    .map(|slot| Comparison {
                        current: interp.value(&target.instance, &slot),
                        cornerstone: interp.value(&stored, &slot),
                        slot,
                    })
                    .collect();
                (comparison, name)
            }
        };
        let differences = comparison
            .iter()
            .flat_map(|c| {
                let lhs = || match &relation {
                    Some(_) => Operand::Var(name(&c.slot)),
                    None => Operand::This(name(&c.slot), Span::default()),
                };
                differences(lhs, c)
            })
            .map(|cond| Difference { text: format::condition(&cond), cond })
            .collect();
        Ok(Proposal {
            frame: kb.frames[frame].name.clone(),
            slot: target.slot.clone(),
            old,
            new,
            last: last + 1,
            last_held: held,
            last_rule: rules.rules[last].text.clone(),
            fired: trace.fired.map(|r| r + 1),
            cornerstone,
            comparison,
            differences,
            relation,
            target,
        })
    }

    fn chain_of(&self, frame: FrameId, slot: &str) -> Option<&ast::Chain> {
        let name = &self.kb().frames[frame].name;
        self.program().items.iter().find_map(|item| match item {
            ast::Item::Frame(f) if &f.name.text == name => f.slots.iter().find(|s| s.name.text == slot).and_then(|s| {
                s.facets.iter().find_map(|facet| match &facet.kind {
                    ast::FacetKind::IfNeeded(c) => Some(c),
                    _ => None,
                })
            }),
            _ => None,
        })
    }

    /// The most specific frame of a relation argument.
    fn frame_of(&self, v: &Value) -> Option<Value> {
        match v {
            Value::Frame(f) => Some(Value::Frame(f.clone())),
            Value::Ref(i) => {
                let i = self.kb().instance(i)?;
                Some(Value::Frame(self.kb().frames[*i.frames.first()?].name.clone()))
            }
            _ => None,
        }
    }

    /// The slots `rdr_frame` offers (every enumerated and numeric slot when it names none),
    /// never the corrected slot itself.
    fn offered_slots(&self, instance: &Instance, decl: &Slot) -> Vec<String> {
        let kb = self.kb();
        let mut out: Vec<String> = Vec::new();
        for &f in &instance.frames {
            for (_, s) in kb.visible_slots(f) {
                let listed = decl.rdr_slots.as_ref().is_none_or(|l| l.contains(&s.name));
                let comparable = matches!(s.range, Range::Enum(_)) || s.range.is_numeric();
                if listed && comparable && s.params.is_empty() && s.name != decl.name && !out.contains(&s.name) {
                    out.push(s.name.clone());
                }
            }
        }
        out
    }
}

/// The differences of one slot, which the trainer picks the new rule's conditions from.
fn differences(lhs: impl Fn() -> Operand, c: &Comparison) -> Vec<ast::Cond> {
    match (&c.current, &c.cornerstone) {
        (Some(a), Some(b)) if a == b => Vec::new(),
        (Some(Value::Number(a)), Some(Value::Number(b))) => {
            let m = Value::Number((a + b) / 2.0);
            compare(lhs(), if a > b { CmpOp::Gt } else { CmpOp::Lt }, &m).into_iter().collect()
        }
        (Some(a), Some(b)) => {
            [compare(lhs(), CmpOp::Eq, a), compare(lhs(), CmpOp::Ne, b)].into_iter().flatten().collect()
        }
        (Some(a), None) => compare(lhs(), CmpOp::Eq, a).into_iter().collect(),
        (None, Some(b)) => compare(lhs(), CmpOp::Ne, b).into_iter().collect(),
        (None, None) => Vec::new(),
    }
}

/// A pick as a trainer writes it, reduced to compare with an offered difference: `this` may be
/// left out, `=` and `\=` are `==` and `!=`, spaces do not matter.
pub fn normalize(text: &str) -> String {
    let t = text.trim();
    let t = t.strip_prefix("this ").unwrap_or(t);
    let mut out = String::new();
    for word in t.split_whitespace() {
        let word = match word {
            "=" => "==",
            "\\=" => "!=",
            "=<" => "<=",
            w => w,
        };
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(word);
    }
    out
}

impl Proposal {
    /// The index of the offered difference a written pick names.
    pub fn find(&self, pick: &str) -> Result<usize, AcquireError> {
        let wanted = normalize(pick);
        self.differences.iter().position(|d| normalize(&d.text) == wanted).ok_or_else(|| AcquireError::NotOffered {
            pick: pick.trim().to_string(),
            offered: self.differences.iter().map(|d| d.text.clone()).collect(),
        })
    }

    /// Builds the new rule from the picked differences and checks it against every stored
    /// cornerstone case (steps 3 to 5). `case_id` names the new case (a fresh readable name
    /// when `None`). Nothing is kept until the caller keeps [`Update::knowledge`].
    pub fn apply(&self, knowledge: &Knowledge, picks: &[usize], case_id: Option<&str>) -> Result<Update, AcquireError> {
        if picks.is_empty() {
            return Err(AcquireError::NothingPicked);
        }
        let mut conds = Vec::new();
        for &p in picks {
            let d = self.differences.get(p).ok_or_else(|| AcquireError::NotOffered {
                pick: format!("{}", p + 1),
                offered: self.differences.iter().map(|d| d.text.clone()).collect(),
            })?;
            if !conds.contains(&d.cond) {
                conds.push(d.cond.clone());
            }
        }
        let cond = if conds.len() == 1 { conds.pop().expect("one") } else { ast::Cond::And(conds) };
        let kb = knowledge.kb();
        let (because, case) = match &self.relation {
            // The case of a relation slot is the pair itself.
            Some(_) => {
                let args: Option<Vec<Term>> =
                    self.target.args.iter().map(|a| knowledge.frame_of(a).and_then(|f| value_term(&f))).collect();
                let because =
                    args.map(|args| Term::Compound { functor: name(&self.slot), args, span: Span::default() });
                (because, None)
            }
            None => {
                let id = match case_id {
                    Some(id) => checked_case_id(kb, id)?,
                    None => fresh_case_id(kb, &self.target.instance),
                };
                let case = InstanceDecl {
                    comments: Vec::new(),
                    kind: InstanceKind::Case,
                    id: name(&id),
                    parents: self.target.instance.frames.iter().map(|&f| name(&kb.frames[f].name)).collect(),
                    values: self
                        .target
                        .instance
                        .values
                        .iter()
                        .filter(|(s, _)| s != &self.slot)
                        .filter_map(|(s, v)| Some((name(s), value_term(v)?)))
                        .collect(),
                    span: Span::default(),
                };
                (Some(Term::Atom(name(&id))), Some(case))
            }
        };
        let rule = ast::Rule {
            comments: Vec::new(),
            cond,
            concl: value_term(&self.new).expect("a range value is never a reference"),
            because,
            except: None,
            span: Span::default(),
            broken: false,
        };
        let placement = if self.last_held { Placement::ExceptOf(self.last) } else { Placement::ElseOf(self.last) };
        let edit = Edit { frame: self.frame.clone(), slot: self.slot.clone(), placement, rule, case };
        let updated = knowledge.apply(&edit).map_err(AcquireError::Edit)?;
        let rule_text = edit.rule_text();
        // Stored cases are judged in the world the correction was made in.
        let judged = updated.in_world_of(knowledge);
        let changes = self.changes(knowledge, &judged, edit.case.as_ref().map(|c| c.id.text.as_str()));
        Ok(Update { edit, knowledge: updated, rule_text, changes })
    }

    /// Stored cornerstone cases whose answer differs between the two knowledge bases.
    fn changes(&self, before: &Knowledge, after: &Knowledge, new_case: Option<&str>) -> Vec<CaseChange> {
        let (old, new) = (Interpreter::new(before.kb()), Interpreter::new(after.kb()));
        let mut out = Vec::new();
        match &self.relation {
            None => {
                for case in before.kb().cases.iter() {
                    if Some(case.name.as_str()) == new_case || before.kb().instance_slot(case, &self.slot).is_none() {
                        continue;
                    }
                    let after_case = after.kb().case(&case.name).expect("cases are kept");
                    let (b, a) = (old.query_value(case, &self.slot, &[]), new.query_value(after_case, &self.slot, &[]));
                    if let (Ok(b), Ok(a)) = (b, a) {
                        if b != a {
                            let (before, after) = (b.map(Cow::into_owned), a.map(Cow::into_owned));
                            out.push(CaseChange { case: case.name.clone(), before, after });
                        }
                    }
                }
            }
            Some(_) => {
                // The cases of a relation slot are the pairs its rules were made for.
                let this = &self.target.instance;
                let chain =
                    before.kb().instance_slot(this, &self.slot).and_then(|(f, _)| before.chain_of(f, &self.slot));
                for pair in chain.map(pairs).unwrap_or_default() {
                    let text = format!("{}({})", self.slot, pair.join(", "));
                    let args: Vec<Value> = pair.into_iter().map(Value::Frame).collect();
                    let (b, a) = (old.query_value(this, &self.slot, &args), new.query_value(this, &self.slot, &args));
                    if let (Ok(b), Ok(a)) = (b, a) {
                        if b != a {
                            out.push(CaseChange {
                                case: text,
                                before: b.map(Cow::into_owned),
                                after: a.map(Cow::into_owned),
                            });
                        }
                    }
                }
            }
        }
        out
    }
}

/// The frame pairs named by the `because` terms of a relation slot's rules.
fn pairs(chain: &ast::Chain) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut work = vec![chain];
    while let Some(c) = work.pop() {
        for rule in &c.rules {
            if let Some(Term::Compound { args, .. }) = &rule.because {
                let names: Option<Vec<String>> = args
                    .iter()
                    .map(|a| match a {
                        Term::Atom(n) => Some(n.text.clone()),
                        _ => None,
                    })
                    .collect();
                out.extend(names);
            }
            work.extend(&rule.except);
        }
    }
    out
}

/// A case name given by the trainer: an atom that names nothing yet.
fn checked_case_id(kb: &KnowledgeBase, id: &str) -> Result<String, AcquireError> {
    let atom =
        id.starts_with(|c: char| c.is_ascii_lowercase()) && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let keyword = framescript::syntax::token::KEYWORDS.iter().any(|(w, _)| *w == id);
    if !atom || keyword {
        return Err(AcquireError::BadCaseName(format!(
            "`{id}` cannot name a case: a case name is an atom such as `case_building_1`"
        )));
    }
    if kb.case(id).is_some() || kb.instance(id).is_some() || kb.frame(id).is_some() {
        return Err(AcquireError::BadCaseName(format!("`{id}` already names a case, an instance or a frame")));
    }
    Ok(id.to_string())
}

/// `case_<frame>_<n>` with the smallest n not yet a name of the knowledge base.
fn fresh_case_id(kb: &KnowledgeBase, instance: &Instance) -> String {
    let frame = instance.frames.first().map_or("object", |&f| kb.frames[f].name.as_str());
    (1..)
        .map(|n| format!("case_{frame}_{n}"))
        .find(|id| kb.case(id).is_none() && kb.instance(id).is_none() && kb.frame(id).is_none())
        .expect("some number is free")
}
