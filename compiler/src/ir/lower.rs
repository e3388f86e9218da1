//! Lowering: a slot's rule set, as the checker resolved it, to a [`Decision`]; and the
//! decisions a slot needs besides its own.

use super::decision::{
    Chain, ColumnKind, Decision, Expr, Input, Rule, Source, TermArg, TermOutput, Test, Witness, MAX_CODES, MISSING,
};
use crate::kb::{self, Concl, FrameId, KnowledgeBase, Operand, Range, RuleInfo, Value};
use crate::syntax::ast::CmpOp;

/// Why a rule set has no native form (yet): the interpreter serves it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Unsupported(pub String);

struct Lowering<'k> {
    kb: &'k KnowledgeBase,
    frame: FrameId,
    inputs: Vec<Input>,
    tests: usize,
    /// The frames of the slot's parameters (variables `0..params.len()`).
    params: Vec<FrameId>,
    /// The slot's range is enumerated: its values are [`Lowering::outputs`].
    enumerated: bool,
    outputs: Vec<String>,
    terms: Vec<TermOutput>,
    witnesses: Vec<Witness>,
}

/// Lowers the rule set of slot `slot` as seen from frame `frame`.
pub fn lower(kb: &KnowledgeBase, frame: FrameId, slot: &str) -> Result<Decision, Unsupported> {
    let (_, decl) = kb.slot(frame, slot).ok_or_else(|| Unsupported(format!("no slot `{slot}`")))?;
    let rules = decl.rule.as_ref().ok_or_else(|| Unsupported(format!("slot `{slot}` has no rules")))?;
    // An enumerated range gives the output codes; any other range's values are conclusions.
    let outputs = match &decl.range {
        Range::Enum(outputs) if outputs.len() > MAX_CODES => {
            return Err(Unsupported(format!("slot `{slot}` has more than {MAX_CODES} values")))
        }
        Range::Enum(outputs) => Some(outputs.to_vec()),
        _ => None,
    };
    let mut lowering = Lowering {
        kb,
        frame,
        inputs: Vec::new(),
        tests: 0,
        params: decl.params.iter().map(|(_, f)| *f).collect(),
        enumerated: outputs.is_some(),
        outputs: outputs.unwrap_or_default(),
        terms: Vec::new(),
        witnesses: Vec::new(),
    };
    let default = match &decl.default {
        Some(v) => lowering.conclusion(v)?,
        None => MISSING,
    };
    let chain = simplify(lowering.chain(&rules.chain)?);
    if lowering.outputs.len() + lowering.terms.len() > MAX_CODES {
        return Err(Unsupported("too many distinct conclusions".into()));
    }
    Ok(Decision {
        frame,
        slot: slot.to_string(),
        inputs: lowering.inputs,
        outputs: lowering.outputs,
        terms: lowering.terms,
        witnesses: lowering.witnesses,
        default,
        chain,
        rules: rules.rules.clone(),
        tests: lowering.tests,
    })
}

/// An equivalent chain that is cheaper to decide. Neighbouring rules without exceptions that
/// conclude the same are one rule whose condition is either's (the first of them that holds
/// answers, and both answer the same); and the tests of one enumerated input that an `or`
/// joins are one set-membership test. Trained rule bases have both shapes often: each case a
/// trainer adds for the same goal is a new rule beside the last (the three `douse` rules of
/// `tests/golden/buildings.fs` are `fieryness in [heating, burning, inferno]`).
pub fn simplify(chain: Chain) -> Chain {
    let mut rules: Vec<Rule> = Vec::with_capacity(chain.rules.len());
    for rule in chain.rules {
        let rule = Rule { cond: simplify_expr(rule.cond), except: rule.except.map(simplify), ..rule };
        match rules.last_mut() {
            Some(last) if last.except.is_none() && rule.except.is_none() && last.concl == rule.concl => {
                let first = std::mem::replace(&mut last.cond, Expr::False);
                last.cond = simplify_expr(Expr::Or(vec![first, rule.cond]));
            }
            _ => rules.push(rule),
        }
    }
    Chain { rules }
}

fn simplify_expr(e: Expr) -> Expr {
    match e {
        Expr::Not(inner) => Expr::Not(Box::new(simplify_expr(*inner))),
        Expr::And(es) => Expr::And(es.into_iter().map(simplify_expr).collect()),
        Expr::Or(es) => {
            let mut out: Vec<Expr> = Vec::with_capacity(es.len());
            let mut flat: Vec<Expr> = Vec::new();
            for e in es.into_iter().map(simplify_expr) {
                match e {
                    Expr::Or(inner) => flat.extend(inner),
                    other => flat.push(other),
                }
            }
            for e in flat {
                let codes = match &e {
                    Expr::Test(Test::Code { input, negated: false, code }) => Some((*input, vec![*code])),
                    Expr::Test(Test::CodeIn { input, codes }) => Some((*input, codes.clone())),
                    _ => None,
                };
                // Joins the set of an earlier test of the same input, where there is one.
                let earlier = codes.as_ref().and_then(|(input, _)| {
                    out.iter_mut().find_map(|o| match o {
                        Expr::Test(Test::CodeIn { input: i, codes }) if i == input => Some(codes),
                        _ => None,
                    })
                });
                match (codes, earlier) {
                    (Some((_, more)), Some(set)) => {
                        set.extend(more);
                        set.sort_unstable();
                        set.dedup();
                    }
                    (Some((input, codes)), None) => out.push(Expr::Test(Test::CodeIn { input, codes })),
                    (None, _) => out.push(e),
                }
            }
            // A set of one code is the plain test again.
            for o in &mut out {
                if let Expr::Test(Test::CodeIn { input, codes }) = o {
                    if let [code] = codes[..] {
                        *o = Expr::Test(Test::Code { input: *input, negated: false, code });
                    }
                }
            }
            match out.len() {
                1 => out.pop().expect("one"),
                _ => Expr::Or(out),
            }
        }
        other => other,
    }
}

/// The test of an `exists` as a decision over the other frame's table: `var`'s slots become
/// `this` slots. `None` when the body reads anything but `var` (the test is correlated).
fn rebase(c: &kb::Cond, var: kb::VarId) -> Option<kb::Cond> {
    let operand = |o: &Operand| -> Option<Operand> {
        match o {
            Operand::SlotOf(inner, slot) if matches!(**inner, Operand::Var(v) if v == var) => {
                Some(Operand::This(slot.clone()))
            }
            Operand::Const(v) => Some(Operand::Const(v.clone())),
            _ => None,
        }
    };
    Some(match c {
        kb::Cond::True => kb::Cond::True,
        kb::Cond::False => kb::Cond::False,
        kb::Cond::Not(c) => kb::Cond::Not(Box::new(rebase(c, var)?)),
        kb::Cond::And(cs) => kb::Cond::And(cs.iter().map(|c| rebase(c, var)).collect::<Option<_>>()?),
        kb::Cond::Or(cs) => kb::Cond::Or(cs.iter().map(|c| rebase(c, var)).collect::<Option<_>>()?),
        kb::Cond::Cmp(l, op, r) => kb::Cond::Cmp(operand(l)?, *op, operand(r)?),
        kb::Cond::InList(o, vs) => kb::Cond::InList(operand(o)?, vs.clone()),
        kb::Cond::InInterval(o, lo, hi) => kb::Cond::InInterval(operand(o)?, *lo, *hi),
        kb::Cond::Exists(..) | kb::Cond::IsA(..) => return None,
    })
}

/// Lowers a rebased `exists` test as a one-rule decision: 1 when it holds, else 0.
fn witness_test(kb: &KnowledgeBase, frame: FrameId, cond: &kb::Cond) -> Result<Decision, Unsupported> {
    let mut lowering = Lowering {
        kb,
        frame,
        inputs: Vec::new(),
        tests: 0,
        params: Vec::new(),
        enumerated: true,
        outputs: vec!["no".into(), "yes".into()],
        terms: Vec::new(),
        witnesses: Vec::new(),
    };
    let cond = lowering.expr(cond)?;
    Ok(Decision {
        frame,
        slot: format!("exists {}", kb.frames[frame].name),
        inputs: lowering.inputs,
        outputs: lowering.outputs,
        terms: Vec::new(),
        witnesses: Vec::new(),
        default: 0,
        chain: Chain { rules: vec![Rule { id: 0, cond, concl: 1, except: None }] },
        rules: vec![RuleInfo { number: 1, text: "exists".into(), span: Default::default(), cornerstone: None }],
        tests: lowering.tests,
    })
}

impl Lowering<'_> {
    /// The output code of a value concluded (or the default).
    fn conclusion(&mut self, v: &Value) -> Result<u8, Unsupported> {
        if !self.enumerated {
            return self.term_output(None, &[Concl::Value(v.clone())]);
        }
        match v {
            Value::Atom(a) => self.outputs.iter().position(|o| o == a).map(|p| p as u8),
            _ => None,
        }
        .ok_or_else(|| Unsupported(format!("conclusion `{v}` outside the range")))
    }

    fn chain(&mut self, chain: &kb::Chain) -> Result<Chain, Unsupported> {
        let mut rules = Vec::with_capacity(chain.rules.len());
        for rule in &chain.rules {
            // The condition first: it binds the variables the conclusion uses.
            let cond = self.expr(&rule.cond)?;
            let concl = match &rule.concl {
                Concl::Value(v) => self.conclusion(v)?,
                Concl::Term(functor, args) => self.term_output(Some(functor), args)?,
                // The instance an `exists` found.
                Concl::Var(_) => self.term_output(None, std::slice::from_ref(&rule.concl))?,
            };
            let except = match &rule.except {
                Some(e) => Some(self.chain(e)?),
                None => None,
            };
            rules.push(Rule { id: rule.id, cond, concl, except });
        }
        Ok(Chain { rules })
    }

    fn term_output(&mut self, functor: Option<&str>, args: &[Concl]) -> Result<u8, Unsupported> {
        let args = args
            .iter()
            .map(|a| match a {
                Concl::Value(v) => Ok(TermArg::Value(v.clone())),
                Concl::Var(v) => self
                    .witnesses
                    .iter()
                    .position(|w| w.var == *v)
                    .map(TermArg::Witness)
                    .ok_or_else(|| Unsupported("a conclusion with a variable no `exists` binds".into())),
                Concl::Term(..) => Err(Unsupported("a nested conclusion term".into())),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let term = TermOutput { functor: functor.map(str::to_string), args };
        let j = match self.terms.iter().position(|t| *t == term) {
            Some(j) => j,
            None => {
                self.terms.push(term);
                self.terms.len() - 1
            }
        };
        u8::try_from(self.outputs.len() + j)
            .ok()
            .filter(|c| *c != MISSING)
            .ok_or_else(|| Unsupported("too many distinct conclusions".into()))
    }

    /// A 0/1 input column from a source other than a slot.
    fn flag(&mut self, description: String, source: Source) -> usize {
        if let Some(i) = self.inputs.iter().position(|c| c.source == source) {
            return i;
        }
        self.inputs.push(Input {
            slot: description,
            source,
            kind: ColumnKind::Code(vec!["no".into(), "yes".into()]),
            decided: false,
            default: None,
        });
        self.inputs.len() - 1
    }

    fn input(&mut self, slot: &str) -> Result<usize, Unsupported> {
        if let Some(i) = self.inputs.iter().position(|c| c.slot == slot && c.source == Source::Slot) {
            return Ok(i);
        }
        let (_, decl) = self.kb.slot(self.frame, slot).ok_or_else(|| Unsupported(format!("no slot `{slot}`")))?;
        if decl.multivalued {
            return Err(Unsupported(format!("slot `{slot}` is multivalued: a column holds one value per instance")));
        }
        let kind = match &decl.range {
            Range::Enum(vs) if vs.len() <= MAX_CODES => ColumnKind::Code(vs.to_vec()),
            r if r.is_numeric() => ColumnKind::Number,
            _ => return Err(Unsupported(format!("slot `{slot}` is neither enumerated nor numeric"))),
        };
        if decl.rule.is_some() && !decl.params.is_empty() {
            return Err(Unsupported(format!("slot `{slot}` is a relation")));
        }
        let decided = decl.rule.is_some();
        let default = if decided { None } else { decl.default.clone() };
        self.inputs.push(Input { slot: slot.to_string(), source: Source::Slot, kind, decided, default });
        Ok(self.inputs.len() - 1)
    }

    fn code(&self, input: usize, v: &Value) -> Option<u8> {
        match (&self.inputs[input].kind, v) {
            (ColumnKind::Code(values), Value::Atom(a)) => values.iter().position(|x| x == a).map(|p| p as u8),
            _ => None,
        }
    }

    fn expr(&mut self, c: &kb::Cond) -> Result<Expr, Unsupported> {
        Ok(match c {
            kb::Cond::True => Expr::True,
            kb::Cond::False => Expr::False,
            kb::Cond::Not(c) => Expr::Not(Box::new(self.expr(c)?)),
            kb::Cond::And(cs) => Expr::And(cs.iter().map(|c| self.expr(c)).collect::<Result<_, _>>()?),
            kb::Cond::Or(cs) => Expr::Or(cs.iter().map(|c| self.expr(c)).collect::<Result<_, _>>()?),
            kb::Cond::Cmp(l, op, r) => self.comparison(l, *op, r)?,
            kb::Cond::InList(o @ (Operand::This(_) | Operand::SlotOf(..)), values) => {
                let input = self.column(o)?;
                self.tests += 1;
                match self.inputs[input].kind {
                    ColumnKind::Code(_) => {
                        let mut codes: Vec<u8> = values.iter().filter_map(|v| self.code(input, v)).collect();
                        codes.sort_unstable();
                        codes.dedup();
                        Expr::Test(Test::CodeIn { input, codes })
                    }
                    ColumnKind::Number => Expr::Or(
                        values
                            .iter()
                            .filter_map(|v| match v {
                                Value::Number(n) => Some(Expr::Test(Test::Number { input, op: CmpOp::Eq, value: *n })),
                                _ => None,
                            })
                            .collect(),
                    ),
                }
            }
            kb::Cond::InInterval(o @ (Operand::This(_) | Operand::SlotOf(..)), lo, hi) => {
                let input = self.column(o)?;
                self.tests += 1;
                Expr::Test(Test::NumberIn { input, lo: *lo, hi: *hi })
            }
            kb::Cond::InList(..) | kb::Cond::InInterval(..) => {
                return Err(Unsupported("a test of another instance".into()))
            }
            kb::Cond::Exists(frame, var, body) => {
                let rebased = match body {
                    Some(b) => {
                        rebase(b, *var).ok_or_else(|| Unsupported("an `exists` whose test reads `this`".into()))?
                    }
                    None => kb::Cond::True,
                };
                let test = witness_test(self.kb, *frame, &rebased)?;
                self.tests += 1;
                let k = self.witnesses.len();
                self.witnesses.push(Witness { frame: *frame, var: *var, test: Box::new(test) });
                let input = self.flag(format!("exists {}", self.kb.frames[*frame].name), Source::Exists(k));
                Expr::Test(Test::Code { input, negated: false, code: 1 })
            }
            kb::Cond::IsA(var, frame) => {
                if *var >= self.params.len() {
                    return Err(Unsupported("a frame test of an `exists` variable".into()));
                }
                self.tests += 1;
                let description = format!("parameter {} is a {}", var + 1, self.kb.frames[*frame].name);
                let input = self.flag(description, Source::IsA { param: *var, frame: *frame });
                Expr::Test(Test::Code { input, negated: false, code: 1 })
            }
        })
    }

    fn comparison(&mut self, l: &Operand, op: CmpOp, r: &Operand) -> Result<Expr, Unsupported> {
        self.tests += 1;
        match (l, r) {
            (Operand::Const(a), Operand::Const(b)) => Ok(if a.compare(op, b) { Expr::True } else { Expr::False }),
            (o, Operand::Const(v)) | (Operand::Const(v), o) => {
                let op = if matches!(l, Operand::Const(_)) { op.flipped() } else { op };
                let input = self.column(o)?;
                self.against_constant(input, op, v)
            }
            (a, b) => {
                let (a, b) = (self.column(a)?, self.column(b)?);
                match (self.inputs[a].kind.clone(), self.inputs[b].kind.clone()) {
                    (ColumnKind::Number, ColumnKind::Number) => Ok(Expr::Test(Test::NumberColumns { a, op, b })),
                    (ColumnKind::Code(va), ColumnKind::Code(vb)) => {
                        // Equal when both hold the same value, whatever its code in each range.
                        let same = Expr::Or(
                            va.iter()
                                .enumerate()
                                .filter_map(|(ca, v)| {
                                    let cb = vb.iter().position(|x| x == v)?;
                                    Some(Expr::And(vec![
                                        Expr::Test(Test::Code { input: a, negated: false, code: ca as u8 }),
                                        Expr::Test(Test::Code { input: b, negated: false, code: cb as u8 }),
                                    ]))
                                })
                                .collect(),
                        );
                        let present = |input| Expr::Test(Test::Present { input });
                        Ok(match op {
                            CmpOp::Eq => same,
                            _ => Expr::And(vec![present(a), present(b), Expr::Not(Box::new(same))]),
                        })
                    }
                    _ => Err(Unsupported("a comparison of a name with a number".into())),
                }
            }
        }
    }

    fn against_constant(&self, input: usize, op: CmpOp, v: &Value) -> Result<Expr, Unsupported> {
        match (&self.inputs[input].kind, v) {
            (ColumnKind::Number, Value::Number(n)) => Ok(Expr::Test(Test::Number { input, op, value: *n })),
            (ColumnKind::Code(_), _) => {
                let Some(code) = self.code(input, v) else {
                    // A constant outside the range never equals the slot.
                    return Ok(match op {
                        CmpOp::Ne => Expr::Test(Test::Present { input }),
                        _ => Expr::False,
                    });
                };
                match op {
                    CmpOp::Eq => Ok(Expr::Test(Test::Code { input, negated: false, code })),
                    CmpOp::Ne => Ok(Expr::Test(Test::Code { input, negated: true, code })),
                    _ => Err(Unsupported("an ordering of names".into())),
                }
            }
            _ => Err(Unsupported("a comparison of a number with a name".into())),
        }
    }

    /// The input column an operand reads: a slot of `this`, or a slot of the instance a chain
    /// of references from `this` reaches.
    fn column(&mut self, o: &Operand) -> Result<usize, Unsupported> {
        match o {
            Operand::This(slot) => self.input(slot),
            Operand::SlotOf(..) => self.input_of(o),
            Operand::Var(_) => Err(Unsupported("a test of an `exists` variable or a parameter".into())),
            Operand::Const(_) => Err(Unsupported("a constant where a slot is read".into())),
        }
    }

    /// The column of `slot of ... of this r`: every reference followed is a stored, single
    /// valued slot whose range is a frame (no rules, no default), and the slot read at its end is one column per
    /// instance of that frame (enumerated or numeric, declared once for it and every frame
    /// below it), decided, if by rules, by rules that read only their own instance and conclude
    /// values of its range, so that the gatherer can decide it first without a cycle.
    fn input_of(&mut self, o: &Operand) -> Result<usize, Unsupported> {
        let mut path = Vec::new();
        let mut at = o;
        let first = loop {
            match at {
                Operand::SlotOf(inner, slot) => {
                    path.push(slot.clone());
                    at = inner;
                }
                Operand::This(r) => break r.clone(),
                _ => return Err(Unsupported("a slot of an instance that `exists` or a parameter names".into())),
            }
        };
        path.push(first);
        path.reverse();
        let slot = path.pop().expect("a slot is read");
        let via = path;
        let source = Source::Of { via: via.clone() };
        if let Some(i) = self.inputs.iter().position(|c| c.slot == slot && c.source == source) {
            return Ok(i);
        }
        let mut frame = self.frame;
        for r in &via {
            let decl = self.declared_once(frame, r)?;
            match decl.range {
                Range::Frame(f)
                    if !decl.multivalued && decl.rule.is_none() && decl.default.is_none() && decl.params.is_empty() =>
                {
                    frame = f
                }
                _ => {
                    return Err(Unsupported(format!(
                        "`{r}` is followed as a reference but is not a stored reference to one instance"
                    )))
                }
            }
        }
        let decl = self.declared_once(frame, &slot)?;
        if decl.multivalued || !decl.params.is_empty() {
            return Err(Unsupported(format!("slot `{slot}` of another instance is multivalued or a relation")));
        }
        let kind = match &decl.range {
            Range::Enum(vs) if vs.len() <= MAX_CODES => ColumnKind::Code(vs.to_vec()),
            r if r.is_numeric() => ColumnKind::Number,
            _ => {
                return Err(Unsupported(format!("slot `{slot}` of another instance is neither enumerated nor numeric")))
            }
        };
        if let Some(rules) = &decl.rule {
            if reads_other_instances(&rules.chain) || !concludes_values(&rules.chain) {
                return Err(Unsupported(format!(
                    "slot `{slot}` of another instance is decided by rules that read other instances or conclude terms"
                )));
            }
        }
        self.inputs.push(Input { slot, source, kind, decided: false, default: None });
        Ok(self.inputs.len() - 1)
    }

    /// The declaration of `slot` for `frame`, which every frame below it inherits unchanged: an
    /// instance reached through a reference to `frame` reads it, whatever its own frame.
    fn declared_once(&self, frame: FrameId, slot: &str) -> Result<&'_ kb::Slot, Unsupported> {
        let (owner, decl) = self
            .kb
            .slot(frame, slot)
            .ok_or_else(|| Unsupported(format!("`{}` has no slot `{slot}`", self.kb.frames[frame].name)))?;
        let redeclared = (0..self.kb.frames.len())
            .any(|g| self.kb.is_a(g, frame) && self.kb.slot(g, slot).is_some_and(|(o, _)| o != owner));
        if redeclared {
            return Err(Unsupported(format!("slot `{slot}` is declared again below `{}`", self.kb.frames[frame].name)));
        }
        Ok(decl)
    }
}

/// Whether a chain's conditions look at instances other than `this` (`exists`, a frame test of
/// a variable, `of`, a variable's value): what any change anywhere may change.
pub fn reads_other_instances(chain: &kb::Chain) -> bool {
    fn operand(o: &Operand) -> bool {
        matches!(o, Operand::SlotOf(..) | Operand::Var(_))
    }
    fn cond(c: &kb::Cond) -> bool {
        match c {
            kb::Cond::Exists(..) | kb::Cond::IsA(..) => true,
            kb::Cond::And(cs) | kb::Cond::Or(cs) => cs.iter().any(cond),
            kb::Cond::Not(c) => cond(c),
            kb::Cond::Cmp(a, _, b) => operand(a) || operand(b),
            kb::Cond::InList(o, _) | kb::Cond::InInterval(o, _, _) => operand(o),
            kb::Cond::True | kb::Cond::False => false,
        }
    }
    any_rule(chain, |r| cond(&r.cond))
}

/// Whether every conclusion of a chain is a plain value (no term, no variable).
fn concludes_values(chain: &kb::Chain) -> bool {
    !any_rule(chain, |r| !matches!(r.concl, Concl::Value(Value::Atom(_) | Value::Number(_))))
}

/// Whether some rule of a chain or of its exceptions passes `test`; a loop, not recursion.
fn any_rule(chain: &kb::Chain, test: impl Fn(&kb::Rule) -> bool) -> bool {
    let mut work = vec![chain];
    while let Some(c) = work.pop() {
        for r in &c.rules {
            if test(r) {
                return true;
            }
            work.extend(&r.except);
        }
    }
    false
}

/// Lowers `slot` and every rule-decided slot it reads, dependencies first.
pub fn lower_with_dependencies(kb: &KnowledgeBase, frame: FrameId, slot: &str) -> Result<Vec<Decision>, Unsupported> {
    let mut done: Vec<Decision> = Vec::new();
    // Iterative post-order: (slot, whether its dependencies are already queued).
    let mut stack = vec![(slot.to_string(), false)];
    while let Some((s, expanded)) = stack.pop() {
        if done.iter().any(|d| d.slot == s) {
            continue;
        }
        let d = lower(kb, frame, &s)?;
        if expanded {
            if s != slot && !d.terms.iter().all(TermOutput::is_constant) {
                return Err(Unsupported(format!("slot `{s}`, read by other rules, concludes terms")));
            }
            done.push(d);
            continue;
        }
        stack.push((s, true));
        for input in d.inputs.iter().filter(|i| i.decided) {
            if !done.iter().any(|x| x.slot == input.slot) {
                stack.push((input.slot.clone(), false));
            }
        }
    }
    Ok(done)
}

/// The name under which a version holds the test of a decision's `exists` number `k`.
pub fn witness_name(slot: &str, k: usize) -> String {
    format!("{slot}#exists{k}")
}

/// A decision followed by the tests of its `exists`, named by [`witness_name`]: what a version
/// compiles for one slot.
pub fn with_witness_tests(d: Decision) -> Vec<Decision> {
    let mut all: Vec<Decision> = d
        .witnesses
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let mut test = (*w.test).clone();
            test.slot = witness_name(&d.slot, k);
            test
        })
        .collect();
    all.push(d);
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_rules_with_one_conclusion_become_one_membership_test() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/golden/buildings.fs"))
            .expect("the golden file");
        let (_, checked) = crate::check::check_source(&text);
        let kb = &checked.kb;
        let d = lower(kb, kb.frame("building").expect("building"), "goal").expect("lowered");
        let except = d.chain.rules[0].except.as_ref().expect("the exceptions of the default rule");
        // scouted == no → scout; fieryness in [heating, burning, inferno] → douse.
        let conds: Vec<(&Expr, u8)> = except.rules.iter().map(|r| (&r.cond, r.concl)).collect();
        assert_eq!(
            conds,
            [
                (&Expr::Test(Test::Code { input: 0, negated: false, code: 1 }), 1),
                (&Expr::Test(Test::CodeIn { input: 1, codes: vec![1, 2, 3] }), 2)
            ]
        );
    }

    #[test]
    fn a_rule_with_exceptions_is_not_joined_with_its_neighbour() {
        let chain = |rules: Vec<Rule>| Chain { rules };
        let test = |code| Expr::Test(Test::Code { input: 0, negated: false, code });
        let rule = |cond, except| Rule { id: 0, cond, concl: 1, except };
        let inner = chain(vec![rule(test(2), None)]);
        let simplified = simplify(chain(vec![rule(test(0), Some(inner.clone())), rule(test(1), None)]));
        assert_eq!(simplified, chain(vec![rule(test(0), Some(inner)), rule(test(1), None)]));
        let joined = simplify(chain(vec![rule(test(0), None), rule(test(1), None), rule(test(0), None)]));
        assert_eq!(joined, chain(vec![rule(Expr::Test(Test::CodeIn { input: 0, codes: vec![0, 1] }), None)]));
    }
}
