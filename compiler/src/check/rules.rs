//! `if_needed` rules: every name in conditions and conclusions resolved, comparisons typed
//! against slot ranges, variables scoped, conclusions checked against the slot's range.

use super::checker::Checker;
use super::suggest::did_you_mean;
use crate::diagnostic::{Diagnostic, Fix};
use crate::format;
use crate::kb::{self, Concl, FrameId, Operand, Range, RuleInfo, RuleSet, Value};
use crate::span::Span;
use crate::syntax::ast::{self, CmpOp, FacetKind, InSet, Item, Term};

/// What an operand denotes, for type checking.
#[derive(Debug, Clone)]
enum Ty {
    /// A slot with this range.
    Slot {
        name: String,
        range: Range,
    },
    /// A variable bound to an instance (or frame) of this frame.
    Var(FrameId),
    Atom(String),
    Number,
}

struct SlotType {
    name: String,
    range: Range,
}

/// A variable in scope: its name, its id and the frame of the instance it is bound to.
struct BoundVar {
    name: String,
    id: kb::VarId,
    frame: FrameId,
}

struct Scope {
    /// Visible variables, the innermost last.
    vars: Vec<BoundVar>,
    next: kb::VarId,
    frame: FrameId,
    /// Slots read, as (declaring frame, slot name).
    reads: Vec<kb::DeclaredSlot>,
}

impl Scope {
    fn lookup(&self, name: &str) -> Option<(kb::VarId, FrameId)> {
        self.vars.iter().rev().find(|v| v.name == name).map(|v| (v.id, v.frame))
    }
}

struct Typed {
    op: Operand,
    ty: Ty,
    span: Span,
}

impl Checker<'_> {
    pub(crate) fn resolve_rules(&mut self) {
        let program = self.program;
        for item in &program.items {
            let Item::Frame(f) = item else { continue };
            let Some(&frame) = self.kb.frame_ids.get(&f.name.text) else {
                continue;
            };
            if self.kb.frames[frame].span != f.name.span {
                continue;
            }
            for decl in &f.slots {
                let Some(index) = self.kb.frames[frame].slots.iter().position(|s| s.span == decl.name.span) else {
                    continue;
                };
                let Some(chain) = decl.facets.iter().find_map(|fc| match &fc.kind {
                    FacetKind::IfNeeded(c) => Some(c),
                    _ => None,
                }) else {
                    continue;
                };
                let slot = self.kb.frames[frame].slots[index].clone();
                let mut scope = Scope { vars: Vec::new(), next: 0, frame, reads: Vec::new() };
                for (name, pf) in &slot.params {
                    let id = scope.next;
                    scope.next += 1;
                    scope.vars.push(BoundVar { name: name.clone(), id, frame: *pf });
                }
                let mut infos = Vec::new();
                let resolved = self.chain(chain, &slot, &mut scope, &mut infos);
                let mut reads = scope.reads;
                reads.sort();
                reads.dedup();
                std::sync::Arc::make_mut(&mut self.kb.frames)[frame].slots[index].rule =
                    Some(RuleSet { chain: resolved, vars: scope.next, rules: infos, reads });
            }
        }
    }

    fn chain(
        &mut self,
        chain: &ast::Chain,
        slot: &kb::Slot,
        scope: &mut Scope,
        infos: &mut Vec<RuleInfo>,
    ) -> kb::Chain {
        let mut rules = Vec::with_capacity(chain.rules.len());
        for rule in &chain.rules {
            let id = infos.len();
            infos.push(RuleInfo {
                number: id + 1,
                text: rule_text(rule),
                span: rule.span,
                cornerstone: match &rule.because {
                    Some(Term::Atom(n)) => Some(n.text.clone()),
                    _ => None,
                },
            });
            if rule.broken {
                rules.push(kb::Rule {
                    id,
                    cond: kb::Cond::False,
                    concl: Concl::Value(Value::Atom("?".into())),
                    except: None,
                });
                continue;
            }
            let depth = scope.vars.len();
            let cond = self.cond(&rule.cond, scope, true).unwrap_or(kb::Cond::False);
            let concl = self.conclusion(&rule.concl, slot, scope).unwrap_or(Concl::Value(Value::Atom("?".into())));
            if let Some(b) = &rule.because {
                self.check_vars_bound(b, scope);
            }
            scope.vars.truncate(depth);
            let except = rule.except.as_ref().map(|c| self.chain(c, slot, scope, infos));
            rules.push(kb::Rule { id, cond, concl, except });
        }
        kb::Chain { rules }
    }

    fn check_vars_bound(&mut self, t: &Term, scope: &Scope) {
        match t {
            Term::Var(v) if scope.lookup(&v.text).is_none() => self.unknown_var(v, scope),
            Term::Compound { args, .. } | Term::List(args, _) => {
                for a in args {
                    self.check_vars_bound(a, scope);
                }
            }
            _ => {}
        }
    }

    fn unknown_var(&mut self, v: &ast::Name, scope: &Scope) {
        let suggestion = did_you_mean(&v.text, v.span, scope.vars.iter().map(|v| v.name.as_str()));
        self.report(
            Diagnostic::error("E0230", format!("unknown variable `{}`", v.text), v.span)
                .with_label("not bound here")
                .with_help(format!(
                    "bind it with `exists FRAME({}) and ...`, or declare it as a parameter of the slot",
                    v.text
                ))
                .with_suggestion(suggestion),
        );
    }

    /// `top`: the condition is on the path to the conclusion, so variables that `exists` binds
    /// stay visible for the conclusion.
    fn cond(&mut self, c: &ast::Cond, scope: &mut Scope, top: bool) -> Option<kb::Cond> {
        Some(match c {
            ast::Cond::True(_) => kb::Cond::True,
            ast::Cond::False(_) => kb::Cond::False,
            ast::Cond::And(cs) => self.conjunction(cs, scope, top)?,
            ast::Cond::Or(cs) => {
                let out: Vec<Option<kb::Cond>> = cs.iter().map(|c| self.scoped(c, scope)).collect();
                kb::Cond::Or(out.into_iter().collect::<Option<Vec<_>>>()?)
            }
            ast::Cond::Not(inner, _) => kb::Cond::Not(Box::new(self.scoped(inner, scope)?)),
            ast::Cond::Cmp { lhs, op, rhs, span } => {
                let l = self.operand(lhs, scope);
                let r = self.operand(rhs, scope);
                self.comparison(l?, *op, r?, *span)?
            }
            ast::Cond::In { operand, set, span } => {
                let o = self.operand(operand, scope)?;
                match set {
                    InSet::List(items) => self.in_list(o, items, *span)?,
                    InSet::Interval { lo, hi } => self.in_interval(o, *lo, *hi)?,
                }
            }
            ast::Cond::Exists { frame, var, body, .. } => self.exists(frame, var, body.as_deref(), scope, top)?,
            ast::Cond::Test { functor, arg, span } => self.functor_test(functor, arg, *span, scope)?,
        })
    }

    /// Every part checked, so that each reports its own errors.
    fn conjunction(&mut self, cs: &[ast::Cond], scope: &mut Scope, top: bool) -> Option<kb::Cond> {
        let mut out = Vec::new();
        let mut ok = true;
        for c in cs {
            match self.cond(c, scope, top) {
                Some(c) => out.push(c),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        Some(kb::Cond::And(out))
    }

    /// `OPERAND in [A, B, ...]`: each item typed as `OPERAND == ITEM` would be.
    fn in_list(&mut self, o: Typed, items: &[Term], span: Span) -> Option<kb::Cond> {
        let mut values = Vec::new();
        for item in items {
            let rhs = self.const_operand(item)?;
            if let kb::Cond::Cmp(_, _, Operand::Const(v)) =
                self.comparison(Typed { op: o.op.clone(), ty: o.ty.clone(), span: o.span }, CmpOp::Eq, rhs, span)?
            {
                values.push(v);
            }
        }
        Some(kb::Cond::InList(o.op, values))
    }

    /// `OPERAND in LO .. HI`, for numeric operands only.
    fn in_interval(&mut self, o: Typed, lo: f64, hi: f64) -> Option<kb::Cond> {
        if !self.numeric(&o.ty) {
            self.report(
                Diagnostic::error(
                    "E0221",
                    format!("`in {lo} .. {hi}` needs a number, but {} is not numeric", what(&o.ty)),
                    o.span,
                )
                .with_label("not a number")
                .with_help("an interval test needs a slot whose range is `number`, `integer` or `LO .. HI`"),
            );
            return None;
        }
        Some(kb::Cond::InInterval(o.op, lo, hi))
    }

    /// `exists FRAME(VAR) [and BODY]`: the variable is bound in the body, and for the
    /// conclusion too on the path to it (`top`).
    fn exists(
        &mut self,
        frame: &ast::Name,
        var: &ast::Name,
        body: Option<&ast::Cond>,
        scope: &mut Scope,
        top: bool,
    ) -> Option<kb::Cond> {
        let f = self.resolve_frame(frame, "`exists` ranges over its instances")?;
        if scope.lookup(&var.text).is_some() {
            self.report(
                Diagnostic::error("E0234", format!("variable `{}` is already bound", var.text), var.span)
                    .with_label("bound again here")
                    .with_help("use a new variable name"),
            );
            return None;
        }
        let id = scope.next;
        scope.next += 1;
        let depth = scope.vars.len();
        scope.vars.push(BoundVar { name: var.text.clone(), id, frame: f });
        let body = match body {
            Some(b) => Some(Box::new(self.cond(b, scope, top)?)),
            None => None,
        };
        if !top {
            scope.vars.truncate(depth);
        }
        Some(kb::Cond::Exists(f, id, body))
    }

    /// `NAME(VAR)`: a frame test, or short for `SLOT of VAR == NAME` where exactly one slot of
    /// the variable's frame has `NAME` in its range.
    fn functor_test(
        &mut self,
        functor: &ast::Name,
        arg: &ast::Name,
        span: Span,
        scope: &mut Scope,
    ) -> Option<kb::Cond> {
        let Some((var, vf)) = scope.lookup(&arg.text) else {
            self.unknown_var(arg, scope);
            return None;
        };
        if let Some(f) = self.kb.frame(&functor.text) {
            return Some(kb::Cond::IsA(var, f));
        }
        let holders: Vec<kb::DeclaredSlot> = self
            .kb
            .visible_slots(vf)
            .into_iter()
            .filter(|(_, s)| matches!(&s.range, Range::Enum(vs) if vs.contains(&functor.text)))
            .map(|(frame, s)| kb::DeclaredSlot { frame, slot: s.name.clone() })
            .collect();
        match holders.len() {
            1 => {
                let held = holders.into_iter().next().expect("one");
                let slot = held.slot.clone();
                scope.reads.push(held);
                Some(kb::Cond::Cmp(
                    Operand::SlotOf(Box::new(Operand::Var(var)), slot),
                    CmpOp::Eq,
                    Operand::Const(Value::Atom(functor.text.clone())),
                ))
            }
            0 => {
                let mut candidates: Vec<String> = self.kb.frames.iter().map(|f| f.name.clone()).collect();
                for (_, s) in self.kb.visible_slots(vf) {
                    if let Range::Enum(vs) = &s.range {
                        candidates.extend(vs.iter().cloned());
                    }
                }
                let suggestion = did_you_mean(&functor.text, functor.span, candidates.iter().map(String::as_str));
                self.report(
                    Diagnostic::error(
                        "E0231",
                        format!(
                            "`{}({})` is neither a frame test nor a slot value of `{}`",
                            functor.text, arg.text, self.kb.frames[vf].name
                        ),
                        span,
                    )
                    .with_label(format!(
                        "`{}` is no frame and in no range of `{}`'s slots",
                        functor.text, self.kb.frames[vf].name
                    ))
                    .with_suggestion(suggestion),
                );
                None
            }
            _ => {
                let names: Vec<String> = holders.iter().map(|h| format!("`{}`", h.slot)).collect();
                self.report(
                    Diagnostic::error(
                        "E0232",
                        format!(
                            "`{}` is in the range of several slots of `{}`: {}",
                            functor.text,
                            self.kb.frames[vf].name,
                            names.join(", ")
                        ),
                        functor.span,
                    )
                    .with_label("ambiguous")
                    .with_help(format!(
                        "say which slot you mean: `{} of {} == {}`",
                        holders[0].slot, arg.text, functor.text
                    )),
                );
                None
            }
        }
    }

    /// A condition whose bindings do not reach the conclusion (under `or` and `not`).
    fn scoped(&mut self, c: &ast::Cond, scope: &mut Scope) -> Option<kb::Cond> {
        let depth = scope.vars.len();
        let out = self.cond(c, scope, false);
        scope.vars.truncate(depth);
        out
    }

    /// The name and range of a slot visible from a frame (recorded as read).
    fn slot_of_frame(&mut self, frame: FrameId, name: &ast::Name, scope: &mut Scope) -> Option<SlotType> {
        match self.kb.slot(frame, &name.text) {
            Some((decl, slot)) => {
                scope.reads.push(kb::DeclaredSlot { frame: decl, slot: slot.name.clone() });
                Some(SlotType { name: slot.name.clone(), range: slot.range.clone() })
            }
            None => {
                let names: Vec<String> = self.kb.visible_slots(frame).iter().map(|(_, s)| s.name.clone()).collect();
                let suggestion = did_you_mean(&name.text, name.span, names.iter().map(String::as_str));
                let help = (!names.is_empty())
                    .then(|| format!("the slots of `{}` are {}", self.kb.frames[frame].name, names.join(", ")));
                self.report(
                    Diagnostic::error(
                        "E0210",
                        format!("frame `{}` has no slot `{}`", self.kb.frames[frame].name, name.text),
                        name.span,
                    )
                    .with_label("unknown slot")
                    .with_help_opt(help)
                    .with_suggestion(suggestion),
                );
                None
            }
        }
    }

    fn operand(&mut self, o: &ast::Operand, scope: &mut Scope) -> Option<Typed> {
        let span = o.span();
        Some(match o {
            ast::Operand::This(slot, _) => {
                let s = self.slot_of_frame(scope.frame, slot, scope)?;
                Typed { op: Operand::This(s.name.clone()), ty: Ty::Slot { name: s.name, range: s.range }, span }
            }
            ast::Operand::SlotOf(slot, var, _) => {
                let Some((id, f)) = scope.lookup(&var.text) else {
                    self.unknown_var(var, scope);
                    return None;
                };
                let s = self.slot_of_frame(f, slot, scope)?;
                Typed {
                    op: Operand::SlotOf(Box::new(Operand::Var(id)), s.name.clone()),
                    ty: Ty::Slot { name: s.name, range: s.range },
                    span,
                }
            }
            ast::Operand::Of(slot, inner, _) => {
                let inner = self.operand(inner, scope)?;
                let frame = match &inner.ty {
                    Ty::Var(f) => *f,
                    Ty::Slot { range: Range::Frame(f), .. } => *f,
                    other => {
                        self.report(
                            Diagnostic::error("E0216", format!("`{} of ...` needs an instance, but {} is not one", slot.text, what(other)), inner.span)
                                .with_label("not an instance")
                                .with_help("`SLOT of X` reads a slot of the instance X; X must be a variable or a slot whose range is a frame"),
                        );
                        return None;
                    }
                };
                let s = self.slot_of_frame(frame, slot, scope)?;
                Typed {
                    op: Operand::SlotOf(Box::new(inner.op), s.name.clone()),
                    ty: Ty::Slot { name: s.name, range: s.range },
                    span,
                }
            }
            ast::Operand::Var(v) => {
                let Some((id, f)) = scope.lookup(&v.text) else {
                    self.unknown_var(v, scope);
                    return None;
                };
                Typed { op: Operand::Var(id), ty: Ty::Var(f), span }
            }
            ast::Operand::Atom(a) => {
                Typed { op: Operand::Const(Value::Atom(a.text.clone())), ty: Ty::Atom(a.text.clone()), span }
            }
            ast::Operand::Number(n, _) => Typed { op: Operand::Const(Value::Number(*n)), ty: Ty::Number, span },
        })
    }

    fn const_operand(&mut self, t: &Term) -> Option<Typed> {
        match t {
            Term::Atom(a) => Some(Typed {
                op: Operand::Const(Value::Atom(a.text.clone())),
                ty: Ty::Atom(a.text.clone()),
                span: a.span,
            }),
            Term::Number(n, s) => Some(Typed { op: Operand::Const(Value::Number(*n)), ty: Ty::Number, span: *s }),
            other => {
                self.report(
                    Diagnostic::error("E0217", "`in [...]` lists names or numbers", other.span())
                        .with_label(format!("{} cannot be compared", super::frames::describe(other)))
                        .with_help("write the values the slot may hold"),
                );
                None
            }
        }
    }

    fn numeric(&self, ty: &Ty) -> bool {
        matches!(
            ty,
            Ty::Number | Ty::Slot { range: Range::Number | Range::Integer | Range::Interval(..) | Range::Any, .. }
        )
    }

    /// Types a comparison, and resolves what it means (a value test, an instance test).
    fn comparison(&mut self, l: Typed, op: CmpOp, r: Typed, span: Span) -> Option<kb::Cond> {
        if !self.ordered_sides_are_numbers(&l, op, &r) {
            return None;
        }
        // Put the more informative side on the left; the meaning is symmetric for == and !=.
        let swap = matches!((&l.ty, &r.ty), (Ty::Atom(_) | Ty::Number, Ty::Slot { .. } | Ty::Var(_)));
        let (l, r, op) = if swap { (r, l, op.flipped()) } else { (l, r, op) };
        if self.sides_mismatch(&l, &r, span) {
            return None;
        }
        if let (Ty::Var(_) | Ty::Slot { range: Range::Frame(_), .. }, Ty::Atom(a)) = (&l.ty, &r.ty) {
            let a = a.clone();
            return self.compare_with_name(l, op, a, &r);
        }
        Some(kb::Cond::Cmp(l.op, op, r.op))
    }

    /// An ordering (`<`, `>=`, ...) needs numbers on both sides; reports the side that is not.
    fn ordered_sides_are_numbers(&mut self, l: &Typed, op: CmpOp, r: &Typed) -> bool {
        if op.is_ordering() && !(self.numeric(&l.ty) && self.numeric(&r.ty)) {
            let bad = if self.numeric(&l.ty) { r } else { l };
            self.report(
                Diagnostic::error(
                    "E0221",
                    format!("`{}` compares numbers, but {} is not numeric", op.symbol(), what(&bad.ty)),
                    bad.span,
                )
                .with_label("not a number")
                .with_help(match &bad.ty {
                    Ty::Slot { range: Range::Enum(_), .. } => {
                        "an enumerated slot can only be compared with `==`, `!=` or `in`".to_string()
                    }
                    _ => "ordering comparisons need numeric slots or numbers".to_string(),
                }),
            );
            return false;
        }
        true
    }

    /// Reports sides that cannot be compared: a name outside an enumerated range, names
    /// against numbers, slots of different ranges.
    fn sides_mismatch(&mut self, l: &Typed, r: &Typed, span: Span) -> bool {
        match (&l.ty, &r.ty) {
            (Ty::Slot { name, range: Range::Enum(values) }, Ty::Atom(a)) if !values.contains(a) => {
                let suggestion = did_you_mean(a, r.span, values.iter().map(String::as_str));
                self.report(
                    Diagnostic::error("E0211", format!("`{a}` is not in the range of slot `{name}`"), r.span)
                        .with_label(format!("`{name}` is one of [{}]", values.join(", ")))
                        .with_help(format!("compare with one of [{}]", values.join(", ")))
                        .with_suggestion(suggestion),
                );
                return true;
            }
            (Ty::Slot { name, range: Range::Enum(a) }, Ty::Slot { name: other, range: Range::Enum(b) }) => {
                let same = a.len() == b.len() && a.iter().all(|v| b.contains(v));
                if !same {
                    self.report(
                        Diagnostic::error("E0222", format!("slots `{name}` and `{other}` have different ranges"), span)
                            .with_label(format!("[{}] against [{}]", a.join(", "), b.join(", ")))
                            .with_help(
                                "an enumerated slot compares only with atoms of its range or a slot of the same range",
                            ),
                    );
                    return true;
                }
            }
            (Ty::Slot { name, range: Range::Enum(values) }, Ty::Number) => {
                self.report(
                    Diagnostic::error("E0223", format!("slot `{name}` holds names, not numbers"), r.span)
                        .with_label(format!("`{name}` is one of [{}]", values.join(", ")))
                        .with_help("compare it with one of the names of its range"),
                );
                return true;
            }
            (Ty::Slot { name, range: Range::Number | Range::Integer | Range::Interval(..) }, Ty::Atom(a)) => {
                self.report(
                    Diagnostic::error("E0223", format!("slot `{name}` holds numbers, not names like `{a}`"), r.span)
                        .with_label("a name, not a number")
                        .with_help("compare it with a number"),
                );
                return true;
            }
            (Ty::Slot { name, range: Range::Enum(_) }, Ty::Slot { name: other, range })
            | (Ty::Slot { name: other, range }, Ty::Slot { name, range: Range::Enum(_) })
                if range.is_numeric() =>
            {
                self.report(
                    Diagnostic::error("E0222", format!("slots `{name}` and `{other}` have different ranges"), span)
                        .with_label("names against numbers")
                        .with_help(
                            "an enumerated slot compares only with atoms of its range or a slot of the same range",
                        ),
                );
                return true;
            }
            _ => {}
        }
        false
    }

    /// An instance, or a frame, compared by name: `X == station1`, or `GoalA == rescueGoal`
    /// (GoalA is a rescueGoal).
    fn compare_with_name(&mut self, l: Typed, op: CmpOp, a: String, r: &Typed) -> Option<kb::Cond> {
        let frame_of = |ty: &Ty| match ty {
            Ty::Var(f) | Ty::Slot { range: Range::Frame(f), .. } => *f,
            _ => 0,
        };
        if let (Operand::Var(v), Some(f)) = (&l.op, self.kb.frame(&a)) {
            // `GoalA == rescueGoal`: GoalA is a rescueGoal.
            if !matches!(op, CmpOp::Eq | CmpOp::Ne) {
                return None;
            }
            let isa = kb::Cond::IsA(*v, f);
            return Some(if op == CmpOp::Eq { isa } else { kb::Cond::Not(Box::new(isa)) });
        }
        if self.kb.instance(&a).is_some() {
            return Some(kb::Cond::Cmp(l.op, op, Operand::Const(Value::Ref(a))));
        }
        let frame = frame_of(&l.ty);
        let mut names: Vec<String> = self.kb.instance_ids.keys().cloned().collect();
        names.extend(
            self.kb
                .frames
                .iter()
                .filter(|g| self.kb.is_a(self.kb.frame(&g.name).unwrap_or(0), frame))
                .map(|g| g.name.clone()),
        );
        let suggestion = did_you_mean(&a, r.span, names.iter().map(String::as_str));
        self.report(
            Diagnostic::error("E0218", format!("`{a}` is neither an instance nor a frame"), r.span)
                .with_label(format!("{} refers to a `{}`", what(&l.ty), self.kb.frames[frame].name))
                .with_help("compare with an instance name, or with a frame to test what the variable is")
                .with_suggestion(suggestion),
        );
        None
    }

    /// The span of the `[...]` of a slot's enumerated range, as written.
    fn enum_range_span(&self, slot: &kb::Slot) -> Option<Span> {
        self.program.items.iter().find_map(|item| match item {
            ast::Item::Frame(f) => f.slots.iter().find(|s| s.name.span == slot.span).and_then(|s| {
                s.facets.iter().find_map(|facet| match &facet.kind {
                    ast::FacetKind::Range(ast::RangeSpec::Enum(_, span)) => Some(*span),
                    _ => None,
                })
            }),
            _ => None,
        })
    }

    fn conclusion(&mut self, t: &Term, slot: &kb::Slot, scope: &Scope) -> Option<Concl> {
        let range_text = slot.range.phrase(&self.kb);
        let bad_with = |this: &mut Self, message: String, help: Option<String>, fixes: Vec<Fix>| {
            let mut d = Diagnostic::error("E0220", message, t.span())
                .with_label(format!("`{}` is {range_text}", slot.name))
                .with_help_opt(help);
            d.fixes = fixes;
            this.report(d);
            None
        };
        let bad = |this: &mut Self, message: String, help: Option<String>| bad_with(this, message, help, Vec::new());
        match (&slot.range, t) {
            (Range::Enum(values), Term::Atom(a) | Term::Compound { functor: a, .. }) => {
                if !values.contains(&a.text) {
                    let nearest = did_you_mean(&a.text, a.span, values.iter().map(String::as_str));
                    let mut fixes = Vec::new();
                    if let Some(span) = self.enum_range_span(slot) {
                        // Before the closing bracket.
                        let at = Span::new(span.end - 1, span.end - 1);
                        let text = if values.is_empty() { a.text.clone() } else { format!(", {}", a.text) };
                        fixes.push(Fix {
                            title: format!("add `{}` to the range of slot `{}`", a.text, slot.name),
                            edits: vec![(at, text)],
                        });
                    }
                    let help = match nearest {
                        Some((help, fix)) => {
                            fixes.insert(0, fix);
                            help
                        }
                        None => format!("add `{}` to the range, or conclude one of [{}]", a.text, values.join(", ")),
                    };
                    return bad_with(
                        self,
                        format!("conclusion `{}` is not in the range of slot `{}`", a.text, slot.name),
                        Some(help),
                        fixes,
                    );
                }
                if let Term::Compound { args, .. } = t {
                    let args: Option<Vec<Concl>> = args.iter().map(|a| self.concl_arg(a, scope)).collect();
                    return Some(Concl::Term(a.text.clone(), args?));
                }
                Some(Concl::Value(Value::Atom(a.text.clone())))
            }
            (Range::Number | Range::Integer | Range::Interval(..), Term::Number(n, _)) => {
                if !slot.range.admits(&self.kb, &Value::Number(*n)) {
                    return bad(self, format!("conclusion {n} is not in the range of slot `{}`", slot.name), None);
                }
                Some(Concl::Value(Value::Number(*n)))
            }
            (Range::Frame(f), Term::Var(v)) => {
                let Some((id, vf)) = scope.lookup(&v.text) else {
                    self.unknown_var(v, scope);
                    return None;
                };
                if !self.kb.is_a(vf, *f) {
                    return bad(
                        self,
                        format!("`{}` is a `{}`, not a `{}`", v.text, self.kb.frames[vf].name, self.kb.frames[*f].name),
                        None,
                    );
                }
                Some(Concl::Var(id))
            }
            (Range::Frame(f), Term::Atom(a)) => match self.kb.instance(&a.text) {
                Some(i) if self.kb.instance_is_a(i, *f) => Some(Concl::Value(Value::Ref(a.text.clone()))),
                _ => bad(self, format!("`{}` is not an instance of `{}`", a.text, self.kb.frames[*f].name), None),
            },
            (Range::Any, t) => self.concl_arg(t, scope),
            (_, other) => bad(
                self,
                format!("conclusion {} does not fit slot `{}`", super::frames::describe(other), slot.name),
                None,
            ),
        }
    }

    fn concl_arg(&mut self, t: &Term, scope: &Scope) -> Option<Concl> {
        match t {
            Term::Var(v) => match scope.lookup(&v.text) {
                Some((id, _)) => Some(Concl::Var(id)),
                None => {
                    self.report(
                        Diagnostic::error(
                            "E0233",
                            format!("variable `{}` is not bound where the conclusion is drawn", v.text),
                            v.span,
                        )
                        .with_label("unbound in the conclusion")
                        .with_help(format!(
                            "bind it in the rule's condition: `exists FRAME({}) and ...` (not under `or` or `not`)",
                            v.text
                        )),
                    );
                    None
                }
            },
            Term::Compound { functor, args, .. } => {
                let args: Option<Vec<Concl>> = args.iter().map(|a| self.concl_arg(a, scope)).collect();
                Some(Concl::Term(functor.text.clone(), args?))
            }
            other => Some(Concl::Value(super::frames::term_value(other))),
        }
    }
}

fn what(ty: &Ty) -> String {
    match ty {
        Ty::Slot { name, .. } => format!("slot `{name}`"),
        Ty::Var(_) => "a variable".to_string(),
        Ty::Atom(a) => format!("`{a}`"),
        Ty::Number => "a number".to_string(),
    }
}

/// A rule as one line: `if COND then CONCL because TERM`.
pub(crate) fn rule_text(rule: &ast::Rule) -> String {
    let mut s = format!("if {} then {}", format::condition(&rule.cond), format::term(&rule.concl));
    if let Some(b) = &rule.because {
        s.push_str(" because ");
        s.push_str(&format::term(b));
    }
    s
}
