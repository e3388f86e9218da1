//! From s-expressions to a [`Domain`] or a [`Problem`]: the structure of each section, with a
//! diagnostic for every part that is malformed or outside the fragment this planner reads
//! (`ast`). Names are checked against each other afterwards, in `check`.

use crate::ast::{Action, Assignment, Atom, Cost, Domain, Literal, Name, Problem, Signature, Term, Typed, OBJECT};
use crate::sexp::{self, Sexp, SexpKind};
use diagnostics::{Diagnostic, Span};

/// The requirements this planner reads; others draw a warning, and the constructs they bring
/// an error where they are used.
pub const REQUIREMENTS: [&str; 5] = [":strips", ":typing", ":negative-preconditions", ":equality", ":action-costs"];

/// A domain from its text, or every diagnostic found (warnings included either way: see
/// [`Parsed`]).
pub fn domain(src: &str) -> Parsed<Domain> {
    parse(src, "domain", Reader::domain)
}

pub fn problem(src: &str) -> Parsed<Problem> {
    parse(src, "problem", Reader::problem)
}

/// What was read (`None` when there were errors) and the diagnostics, warnings included.
#[derive(Debug, Clone)]
pub struct Parsed<T> {
    pub value: Option<T>,
    pub diagnostics: Vec<Diagnostic>,
}

fn parse<T>(src: &str, what: &str, read: impl FnOnce(&mut Reader, &[Sexp], Span) -> Option<T>) -> Parsed<T> {
    let trees = match sexp::read(src) {
        Ok(t) => t,
        Err(diagnostics) => return Parsed { value: None, diagnostics },
    };
    let mut r = Reader::default();
    let value = match trees.as_slice() {
        [define] => match (define.head(), define.list()) {
            (Some("define"), Some(items)) => read(&mut r, &items[1..], define.span),
            _ => {
                r.error(define.span, format!("expected `(define ({what} NAME) ...)`"), "here");
                None
            }
        },
        [] => {
            r.error(Span::new(0, src.len()), format!("no {what}: the text holds no `(define ...)`"), "empty");
            None
        }
        [_, extra, ..] => {
            r.error(extra.span, format!("a {what} file holds one `(define ...)`"), "more here");
            None
        }
    };
    let failed = r.diagnostics.iter().any(Diagnostic::is_error);
    Parsed { value: if failed { None } else { value }, diagnostics: r.diagnostics }
}

#[derive(Default)]
struct Reader {
    diagnostics: Vec<Diagnostic>,
}

impl Reader {
    fn error(&mut self, span: Span, message: impl Into<String>, label: &str) {
        self.diagnostics.push(Diagnostic::error("P0100", message, span).with_label(label));
    }

    fn unsupported(&mut self, span: Span, what: &str) {
        let d = Diagnostic::error("P0101", format!("{what} is outside what this planner reads"), span)
            .with_label("not supported")
            .with_note("it reads STRIPS with typing, negative preconditions, equality, constants and action costs");
        self.diagnostics.push(d);
    }

    fn symbol(&mut self, s: &Sexp, what: &str) -> Option<Name> {
        match &s.kind {
            SexpKind::Symbol(t) => Some(Name::new(t.clone(), s.span)),
            SexpKind::List(_) => {
                self.error(s.span, format!("expected {what}, found a list"), "a list");
                None
            }
        }
    }

    fn list<'a>(&mut self, s: &'a Sexp, what: &str) -> Option<&'a [Sexp]> {
        match &s.kind {
            SexpKind::List(items) => Some(items),
            SexpKind::Symbol(t) => {
                self.error(s.span, format!("expected {what}, found `{t}`"), "not a list");
                None
            }
        }
    }

    /// `(domain NAME)` or `(problem NAME)`.
    fn header(&mut self, items: &[Sexp], keyword: &str, at: Span) -> Option<Name> {
        let Some(first) = items.first() else {
            self.error(at, format!("expected `({keyword} NAME)` after `define`"), "here");
            return None;
        };
        match self.list(first, &format!("`({keyword} NAME)`"))? {
            [k, name] if k.symbol() == Some(keyword) => self.symbol(name, "a name"),
            _ => {
                self.error(first.span, format!("expected `({keyword} NAME)`"), "here");
                None
            }
        }
    }

    fn domain(&mut self, items: &[Sexp], at: Span) -> Option<Domain> {
        let name = self.header(items, "domain", at)?;
        let mut d = Domain {
            name,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
        };
        for section in &items[1..] {
            let Some(body) = self.list(section, "a section such as `(:predicates ...)`") else { continue };
            let rest = body.get(1..).unwrap_or_default();
            match section.head() {
                Some(":requirements") => self.requirements(rest, &mut d.requirements),
                Some(":types") => d.types.extend(self.typed_list(rest)),
                Some(":constants") => d.constants.extend(self.typed_list(rest)),
                Some(":predicates") => d.predicates.extend(self.signatures(rest, false)),
                Some(":functions") => d.functions.extend(self.signatures(rest, true)),
                Some(":action") => d.actions.extend(self.action(rest, section.span)),
                Some(other @ (":derived" | ":durative-action" | ":constraints" | ":process" | ":event")) => {
                    self.unsupported(section.span, &format!("`{other}`"))
                }
                _ => self.error(section.span, "expected a domain section", "not a domain section"),
            }
        }
        Some(d)
    }

    fn requirements(&mut self, items: &[Sexp], out: &mut Vec<Name>) {
        for s in items {
            let Some(r) = self.symbol(s, "a requirement") else { continue };
            if !REQUIREMENTS.contains(&r.text.as_str()) {
                let d = Diagnostic::warning("P0102", format!("the requirement `{}` is not supported", r.text), r.span)
                    .with_label("unsupported requirement")
                    .with_note("what it brings is refused where it is used");
                self.diagnostics.push(d);
            }
            out.push(r);
        }
    }

    /// `a b - t c` : a and b of type t, c of type object.
    fn typed_list(&mut self, items: &[Sexp]) -> Vec<Typed> {
        let mut out = Vec::new();
        let mut pending: Vec<Name> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let s = &items[i];
            if s.symbol() == Some("-") {
                let ty = match items.get(i + 1) {
                    Some(t) if t.head() == Some("either") => {
                        self.unsupported(t.span, "an `either` type");
                        None
                    }
                    Some(t) => self.symbol(t, "a type after `-`"),
                    None => {
                        self.error(s.span, "a `-` with no type after it", "here");
                        None
                    }
                };
                if pending.is_empty() {
                    self.error(s.span, "a type with no names before it", "here");
                }
                if let Some(ty) = ty {
                    out.extend(pending.drain(..).map(|name| Typed { name, ty: ty.clone() }));
                }
                pending.clear();
                i += 2;
                continue;
            }
            if let Some(n) = self.symbol(s, "a name") {
                pending.push(n);
            }
            i += 1;
        }
        out.extend(pending.into_iter().map(|name| Typed { ty: Name::new(OBJECT, name.span), name }));
        out
    }

    /// Declarations `(p ?x - t)`; functions may be followed by `- number`.
    fn signatures(&mut self, items: &[Sexp], functions: bool) -> Vec<Signature> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let s = &items[i];
            if functions && s.symbol() == Some("-") {
                match items.get(i + 1).and_then(Sexp::symbol) {
                    Some("number") => {}
                    _ => self.unsupported(s.span, "a function of a type other than `number`"),
                }
                i += 2;
                continue;
            }
            i += 1;
            let Some(body) = self.list(s, "a declaration such as `(at ?x ?y)`") else { continue };
            let Some((head, params)) = body.split_first() else {
                self.error(s.span, "an empty declaration", "empty");
                continue;
            };
            let Some(name) = self.symbol(head, "a name") else { continue };
            let params = self.typed_list(params);
            for p in &params {
                if !p.name.text.starts_with('?') {
                    self.error(p.name.span, "a parameter is written `?name`", "not a parameter");
                }
            }
            out.push(Signature { name, params });
        }
        out
    }

    fn action(&mut self, items: &[Sexp], at: Span) -> Option<Action> {
        let (first, rest) = items.split_first().or_else(|| {
            self.error(at, "an action without a name", "here");
            None
        })?;
        let name = self.symbol(first, "the action's name")?;
        let mut action =
            Action { name, params: Vec::new(), precondition: Vec::new(), add: Vec::new(), del: Vec::new(), cost: None };
        let mut i = 0;
        while i < rest.len() {
            let key = &rest[i];
            let value = rest.get(i + 1);
            i += 2;
            let Some(value) = value else {
                self.error(key.span, "a key with no value after it", "here");
                break;
            };
            match key.symbol() {
                Some(":parameters") => {
                    if let Some(items) = self.list(value, "the parameters in parentheses") {
                        action.params = self.typed_list(items);
                        for p in &action.params {
                            if !p.name.text.starts_with('?') {
                                self.error(p.name.span, "a parameter is written `?name`", "not a parameter");
                            }
                        }
                    }
                }
                Some(":precondition") => self.condition(value, false, &mut action.precondition),
                Some(":effect") => self.effect(value, &mut action),
                _ => self.error(key.span, "expected `:parameters`, `:precondition` or `:effect`", "unknown key"),
            }
        }
        Some(action)
    }

    fn term(&mut self, s: &Sexp, ground: bool) -> Option<Term> {
        let name = self.symbol(s, "a parameter or an object")?;
        if name.text.starts_with('?') {
            if ground {
                self.error(name.span, "a parameter where only objects may stand", "a parameter");
                return None;
            }
            return Some(Term::Var(name));
        }
        Some(Term::Object(name))
    }

    fn atom(&mut self, s: &Sexp, ground: bool) -> Option<Atom> {
        let items = self.list(s, "an atom such as `(at ?x ?y)`")?;
        let Some((head, args)) = items.split_first() else {
            self.error(s.span, "an empty atom", "empty");
            return None;
        };
        let predicate = self.symbol(head, "a predicate")?;
        let args = args.iter().map(|a| self.term(a, ground)).collect::<Option<Vec<_>>>()?;
        Some(Atom { predicate, args, span: s.span })
    }

    /// A conjunction of literals, flattened into `out`.
    fn condition(&mut self, s: &Sexp, ground: bool, out: &mut Vec<Literal>) {
        let Some(items) = self.list(s, "a condition in parentheses") else { return };
        match s.head() {
            None if items.is_empty() => {}
            Some("and") => {
                for c in &items[1..] {
                    self.condition(c, ground, out);
                }
            }
            Some("not") => {
                let [_, inner] = items else {
                    self.error(s.span, "`not` takes one atom", "here");
                    return;
                };
                match inner.head() {
                    Some("=") => {
                        if let Some((a, b)) = self.equality(inner, ground) {
                            out.push(Literal::NotEqual(a, b));
                        }
                    }
                    Some(k @ ("and" | "or" | "not" | "imply" | "exists" | "forall")) => {
                        self.unsupported(inner.span, &format!("`{k}` under `not`"))
                    }
                    _ => out.extend(self.atom(inner, ground).map(Literal::NotHolds)),
                }
            }
            Some("=") => {
                if let Some((a, b)) = self.equality(s, ground) {
                    out.push(Literal::Equal(a, b));
                }
            }
            Some(k @ ("or" | "imply" | "exists" | "forall" | "when" | "preference")) => {
                self.unsupported(s.span, &format!("`{k}` in a condition"))
            }
            _ => out.extend(self.atom(s, ground).map(Literal::Holds)),
        }
    }

    fn equality(&mut self, s: &Sexp, ground: bool) -> Option<(Term, Term)> {
        match s.list()? {
            [_, a, b] => Some((self.term(a, ground)?, self.term(b, ground)?)),
            _ => {
                self.error(s.span, "`=` takes two terms", "here");
                None
            }
        }
    }

    fn effect(&mut self, s: &Sexp, action: &mut Action) {
        let Some(items) = self.list(s, "an effect in parentheses") else { return };
        match s.head() {
            None if items.is_empty() => {}
            Some("and") => {
                for e in &items[1..] {
                    self.effect(e, action);
                }
            }
            Some("not") => match items {
                [_, inner] => action.del.extend(self.atom(inner, false)),
                _ => self.error(s.span, "`not` takes one atom", "here"),
            },
            Some("increase") => {
                let cost = self.increase(s, items);
                if let Some(cost) = cost {
                    if action.cost.is_some() {
                        self.error(s.span, "an action increases `total-cost` once", "a second time");
                    }
                    action.cost = Some(cost);
                }
            }
            Some(k @ ("when" | "forall" | "decrease" | "assign" | "scale-up" | "scale-down")) => {
                self.unsupported(s.span, &format!("`{k}` in an effect"))
            }
            _ => action.add.extend(self.atom(s, false)),
        }
    }

    /// `(increase (total-cost) N)` or `(increase (total-cost) (f ?x))`.
    fn increase(&mut self, s: &Sexp, items: &[Sexp]) -> Option<Cost> {
        let [_, target, amount] = items else {
            self.error(s.span, "`increase` takes `(total-cost)` and an amount", "here");
            return None;
        };
        if target.list().map(|l| l.len()) != Some(1) || target.head() != Some("total-cost") {
            self.unsupported(target.span, "increasing anything but `(total-cost)`");
            return None;
        }
        match &amount.kind {
            SexpKind::Symbol(n) => match n.parse::<u64>() {
                Ok(v) => Some(Cost::Number(v, amount.span)),
                Err(_) => {
                    self.error(amount.span, "a cost is a whole number of 0 or more", "not such a number");
                    None
                }
            },
            SexpKind::List(_) => self.atom(amount, false).map(Cost::Function),
        }
    }

    fn problem(&mut self, items: &[Sexp], at: Span) -> Option<Problem> {
        let name = self.header(items, "problem", at)?;
        let mut p = Problem {
            name,
            domain: Name::new("", at),
            objects: Vec::new(),
            init: Vec::new(),
            assignments: Vec::new(),
            goal: Vec::new(),
            minimize_cost: false,
        };
        let mut domain = None;
        let mut goal = None;
        for section in &items[1..] {
            let Some(body) = self.list(section, "a section such as `(:init ...)`") else { continue };
            let rest = body.get(1..).unwrap_or_default();
            match section.head() {
                Some(":domain") => match rest {
                    [n] => domain = self.symbol(n, "the domain's name"),
                    _ => self.error(section.span, "expected `(:domain NAME)`", "here"),
                },
                Some(":requirements") => self.requirements(rest, &mut Vec::new()),
                Some(":objects") => p.objects.extend(self.typed_list(rest)),
                Some(":init") => {
                    for f in rest {
                        self.init_fact(f, &mut p);
                    }
                }
                Some(":goal") => match rest {
                    [g] => {
                        self.condition(g, true, &mut p.goal);
                        goal = Some(());
                    }
                    _ => self.error(section.span, "expected `(:goal CONDITION)`", "here"),
                },
                Some(":metric") => match rest {
                    [dir, f] if dir.symbol() == Some("minimize") && f.head() == Some("total-cost") => {
                        p.minimize_cost = true
                    }
                    _ => self.unsupported(section.span, "a metric other than `(:metric minimize (total-cost))`"),
                },
                Some(k @ (":constraints" | ":length")) => self.unsupported(section.span, &format!("`{k}`")),
                _ => self.error(section.span, "expected a problem section", "not a problem section"),
            }
        }
        match domain {
            Some(d) => p.domain = d,
            None => self.error(p.name.span, "the problem names no domain: `(:domain NAME)`", "this problem"),
        }
        if goal.is_none() {
            self.error(p.name.span, "the problem has no goal: `(:goal CONDITION)`", "this problem");
        }
        Some(p)
    }

    fn init_fact(&mut self, f: &Sexp, p: &mut Problem) {
        match f.head() {
            Some("=") => {
                let Some([_, function, value]) = f.list() else {
                    self.error(f.span, "expected `(= (FUNCTION ARGS) NUMBER)`", "here");
                    return;
                };
                let Some(function) = self.atom(function, true) else { return };
                match value.symbol().map(str::parse::<u64>) {
                    Some(Ok(value)) => p.assignments.push(Assignment { function, value }),
                    _ => self.error(value.span, "a function's value is a whole number of 0 or more", "here"),
                }
            }
            Some("not") => {}
            _ => p.init.extend(self.atom(f, true)),
        }
    }
}
