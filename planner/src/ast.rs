//! A PDDL domain and problem as read, every name with its span. The fragment: STRIPS with
//! typing, negative preconditions, equality, constants and action costs (`total-cost`
//! increased by a number or by a static function of the action's parameters). Preconditions
//! and goals are conjunctions of literals; effects are conjunctions of atoms, negated atoms and
//! one cost increase.

use diagnostics::Span;

/// A name where it was written (in lower case).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

impl Name {
    pub fn new(text: impl Into<String>, span: Span) -> Name {
        Name { text: text.into(), span }
    }
}

/// The type every type and object belongs to.
pub const OBJECT: &str = "object";

/// A name with its type: a parameter, an object, a constant, or a type with its parent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Typed {
    pub name: Name,
    /// `object` where none was written (its span then the name's).
    pub ty: Name,
}

/// A predicate or a function, as declared.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signature {
    pub name: Name,
    pub params: Vec<Typed>,
}

/// A parameter (`?x`) or an object or constant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Term {
    Var(Name),
    Object(Name),
}

impl Term {
    pub fn name(&self) -> &Name {
        match self {
            Term::Var(n) | Term::Object(n) => n,
        }
    }
}

/// `(predicate term ...)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Atom {
    pub predicate: Name,
    pub args: Vec<Term>,
    pub span: Span,
}

/// A condition of a precondition or goal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Literal {
    Holds(Atom),
    NotHolds(Atom),
    Equal(Term, Term),
    NotEqual(Term, Term),
}

/// What an action adds to `total-cost`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Cost {
    Number(u64, Span),
    /// A function of the action's parameters, valued in the problem's initial state.
    Function(Atom),
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Action {
    pub name: Name,
    pub params: Vec<Typed>,
    pub precondition: Vec<Literal>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
    pub cost: Option<Cost>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Domain {
    pub name: Name,
    pub requirements: Vec<Name>,
    /// Each declared type with its parent.
    pub types: Vec<Typed>,
    pub constants: Vec<Typed>,
    pub predicates: Vec<Signature>,
    /// Numeric functions: `total-cost` and those that cost actions.
    pub functions: Vec<Signature>,
    pub actions: Vec<Action>,
}

/// A function's value in the initial state: `(= (road-length a b) 5)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Assignment {
    pub function: Atom,
    pub value: u64,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub name: Name,
    pub domain: Name,
    pub objects: Vec<Typed>,
    /// Atoms true at the start, all of objects.
    pub init: Vec<Atom>,
    pub assignments: Vec<Assignment>,
    pub goal: Vec<Literal>,
    /// `(:metric minimize (total-cost))`: actions cost what they add to it; otherwise 1 each.
    pub minimize_cost: bool,
}

impl std::fmt::Display for Atom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}", self.predicate.text)?;
        for t in &self.args {
            write!(f, " {}", t.name().text)?;
        }
        write!(f, ")")
    }
}

impl Domain {
    pub fn action(&self, name: &str) -> Option<&Action> {
        self.actions.iter().find(|a| a.name.text == name)
    }

    pub fn predicate(&self, name: &str) -> Option<&Signature> {
        self.predicates.iter().find(|p| p.name.text == name)
    }

    pub fn function(&self, name: &str) -> Option<&Signature> {
        self.functions.iter().find(|p| p.name.text == name)
    }

    /// The parent of a declared type (`object` for `object` itself and undeclared ones).
    fn parent(&self, ty: &str) -> Option<&str> {
        self.types.iter().find(|t| t.name.text == ty).map(|t| t.ty.text.as_str())
    }

    /// Whether `ty` is `of` or one of its descendants. Cycles end the walk.
    pub fn is_a(&self, ty: &str, of: &str) -> bool {
        if of == OBJECT {
            return true;
        }
        let mut t = ty;
        for _ in 0..=self.types.len() {
            if t == of {
                return true;
            }
            match self.parent(t) {
                Some(p) if p != t => t = p,
                _ => return false,
            }
        }
        false
    }

    pub fn has_type(&self, ty: &str) -> bool {
        ty == OBJECT || self.types.iter().any(|t| t.name.text == ty)
    }
}

impl Problem {
    /// Every object of the problem and constant of the domain, with its type.
    pub fn all_objects<'a>(&'a self, domain: &'a Domain) -> impl Iterator<Item = &'a Typed> {
        domain.constants.iter().chain(&self.objects)
    }
}
