//! The names of a domain and a problem against each other: every type, predicate, function,
//! parameter, constant and object used is declared, once, with the arity and types it is used
//! with. Each finding is a diagnostic at the use, pointing at the declaration where one helps.

use crate::ast::{Action, Atom, Cost, Domain, Literal, Name, Problem, Signature, Term, Typed, OBJECT};
use diagnostics::{Diagnostic, Span};
use std::collections::HashMap;

/// What is wrong with a domain on its own.
pub fn domain(d: &Domain) -> Vec<Diagnostic> {
    let mut c = Checker::default();
    c.unique(d.types.iter().map(|t| &t.name), "type");
    for t in &d.types {
        c.ty(d, &t.ty);
    }
    c.unique(d.predicates.iter().map(|p| &p.name), "predicate");
    c.unique(d.functions.iter().map(|p| &p.name), "function");
    c.unique(d.actions.iter().map(|a| &a.name), "action");
    c.unique(d.constants.iter().map(|o| &o.name), "constant");
    for o in &d.constants {
        c.ty(d, &o.ty);
    }
    for sig in d.predicates.iter().chain(&d.functions) {
        c.unique(sig.params.iter().map(|p| &p.name), "parameter");
        for p in &sig.params {
            c.ty(d, &p.ty);
        }
    }
    let constants: HashMap<&str, &Typed> = d.constants.iter().map(|o| (o.name.text.as_str(), o)).collect();
    for a in &d.actions {
        c.action(d, &constants, a);
    }
    c.diagnostics
}

/// What is wrong with a problem of a (well-formed) domain.
pub fn problem(d: &Domain, p: &Problem) -> Vec<Diagnostic> {
    let mut c = Checker { in_problem: true, ..Checker::default() };
    if p.domain.text != d.name.text {
        let message = format!("the problem is of the domain `{}`, not `{}`", p.domain.text, d.name.text);
        c.diagnostics.push(Diagnostic::warning("P0209", message, p.domain.span).with_label("another domain's name"));
    }
    c.unique(p.objects.iter().map(|o| &o.name), "object");
    for o in &p.objects {
        if d.constants.iter().any(|k| k.name.text == o.name.text) {
            let message = format!("the object `{}` is declared twice", o.name.text);
            c.diagnostics.push(
                Diagnostic::error("P0201", message, o.name.span)
                    .with_label("declared again here")
                    .with_note("it is first declared a constant of the domain")
                    .with_help("rename one"),
            );
        }
    }
    for o in &p.objects {
        c.ty(d, &o.ty);
    }
    let objects: HashMap<&str, &Typed> = p.all_objects(d).map(|o| (o.name.text.as_str(), o)).collect();
    let no_params = HashMap::new();
    for atom in &p.init {
        c.atom(d, &objects, &no_params, atom, Kind::Predicate);
    }
    for a in &p.assignments {
        c.atom(d, &objects, &no_params, &a.function, Kind::Function);
    }
    for l in &p.goal {
        c.literal(d, &objects, &no_params, l);
    }
    c.diagnostics
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Predicate,
    Function,
}

#[derive(Default)]
struct Checker {
    diagnostics: Vec<Diagnostic>,
    /// The diagnostics are of the problem, so they cannot point at the domain's declarations:
    /// a span is read as a place in the text of the diagnostic's own file.
    in_problem: bool,
}

impl Checker {
    /// `d` pointing at a declaration of the domain, or saying where it is when that is in
    /// another text.
    fn declared_at(&self, d: Diagnostic, span: Span, label: String, note: String) -> Diagnostic {
        if self.in_problem {
            d.with_note(note)
        } else {
            d.with_secondary(span, label)
        }
    }

    fn unique<'a>(&mut self, names: impl Iterator<Item = &'a Name>, what: &str) {
        let mut seen: HashMap<&str, &Name> = HashMap::new();
        for n in names {
            if let Some(first) = seen.get(n.text.as_str()) {
                let message = format!("the {what} `{}` is declared twice", n.text);
                self.diagnostics.push(Diagnostic::twice(
                    "P0201",
                    message,
                    n.span,
                    first.span,
                    "declared",
                    "rename one",
                ));
            } else {
                seen.insert(&n.text, n);
            }
        }
    }

    fn ty(&mut self, d: &Domain, ty: &Name) {
        if !d.has_type(&ty.text) {
            let message = format!("the type `{}` is not declared", ty.text);
            self.diagnostics.push(
                Diagnostic::error("P0202", message, ty.span)
                    .with_label("unknown type")
                    .with_help("declare it in `(:types ...)`"),
            );
        }
    }

    fn action(&mut self, d: &Domain, constants: &HashMap<&str, &Typed>, a: &Action) {
        self.unique(a.params.iter().map(|p| &p.name), "parameter");
        for p in &a.params {
            self.ty(d, &p.ty);
        }
        let params: HashMap<&str, &Typed> = a.params.iter().map(|p| (p.name.text.as_str(), p)).collect();
        for l in &a.precondition {
            self.literal(d, constants, &params, l);
        }
        for atom in a.add.iter().chain(&a.del) {
            self.atom(d, constants, &params, atom, Kind::Predicate);
        }
        match &a.cost {
            Some(Cost::Function(f)) => self.atom(d, constants, &params, f, Kind::Function),
            Some(Cost::Number(..)) | None => {}
        }
    }

    fn literal(&mut self, d: &Domain, objects: &HashMap<&str, &Typed>, params: &HashMap<&str, &Typed>, l: &Literal) {
        match l {
            Literal::Holds(a) | Literal::NotHolds(a) => self.atom(d, objects, params, a, Kind::Predicate),
            Literal::Equal(x, y) | Literal::NotEqual(x, y) => {
                self.term(objects, params, x);
                self.term(objects, params, y);
            }
        }
    }

    /// The type of a term, if it names something declared.
    fn term<'a>(
        &mut self,
        objects: &HashMap<&str, &'a Typed>,
        params: &HashMap<&str, &'a Typed>,
        t: &Term,
    ) -> Option<&'a Typed> {
        let (found, what) = match t {
            Term::Var(n) => (params.get(n.text.as_str()), "parameter"),
            Term::Object(n) => (objects.get(n.text.as_str()), "object"),
        };
        if found.is_none() {
            let n = t.name();
            let message = format!("the {what} `{}` is not declared", n.text);
            let help = match t {
                Term::Var(_) => "declare it in the action's `:parameters`",
                Term::Object(_) => "declare it in `(:objects ...)` or the domain's `(:constants ...)`",
            };
            self.diagnostics.push(
                Diagnostic::error("P0203", message, n.span).with_label(format!("unknown {what}")).with_help(help),
            );
        }
        found.copied()
    }

    fn atom(
        &mut self,
        d: &Domain,
        objects: &HashMap<&str, &Typed>,
        params: &HashMap<&str, &Typed>,
        atom: &Atom,
        kind: Kind,
    ) {
        let (sig, what): (Option<&Signature>, &str) = match kind {
            Kind::Predicate => (d.predicate(&atom.predicate.text), "predicate"),
            Kind::Function => (d.function(&atom.predicate.text), "function"),
        };
        let types: Vec<Option<&Typed>> = atom.args.iter().map(|t| self.term(objects, params, t)).collect();
        let Some(sig) = sig else {
            let message = format!("the {what} `{}` is not declared", atom.predicate.text);
            let section = if kind == Kind::Predicate { ":predicates" } else { ":functions" };
            self.diagnostics.push(
                Diagnostic::error("P0204", message, atom.predicate.span)
                    .with_label(format!("unknown {what}"))
                    .with_help(format!("declare it in `({section} ...)`")),
            );
            return;
        };
        if sig.params.len() != atom.args.len() {
            let message = format!(
                "`{}` takes {} argument{}, not {}",
                sig.name.text,
                sig.params.len(),
                if sig.params.len() == 1 { "" } else { "s" },
                atom.args.len()
            );
            let d = Diagnostic::error("P0205", message, atom.span).with_label("wrong number of arguments");
            let note = format!("`{}` is declared in the domain", sig.name.text);
            let d = self.declared_at(d, sig.name.span, "declared here".into(), note);
            self.diagnostics.push(d);
            return;
        }
        for ((arg, declared), param) in atom.args.iter().zip(types).zip(&sig.params) {
            let Some(declared) = declared else { continue };
            // A parameter of a supertype may still be bound to an object that fits; only
            // types that can never meet are refused.
            let (ty, want) = (declared.ty.text.as_str(), param.ty.text.as_str());
            // An undeclared type is reported once, where it is declared.
            if !d.has_type(ty) || !d.has_type(want) {
                continue;
            }
            let fits = d.is_a(ty, want) || (matches!(arg, Term::Var(_)) && d.is_a(want, ty)) || want == OBJECT;
            if !fits {
                let n = arg.name();
                let message = format!("`{}` is a {ty}, and `{}` wants a {want} here", n.text, sig.name.text);
                let d = Diagnostic::error("P0206", message, n.span).with_label(format!("a {ty}"));
                let note = format!("the domain declares `{}` with a {want} there", sig.name.text);
                let d = self.declared_at(d, param.ty.span, format!("a {want} here"), note);
                self.diagnostics.push(d);
            }
        }
    }
}
