//! The rescue domain the centre plans with: the file that ships with the project
//! (`rescue/centre/domain/rescue.pddl`) or one of the user's, read and checked, with how each of
//! its actions is carried out in the world ([`StepKind`]), found from what the action adds.
//!
//! The centre and a domain meet in the predicates the centre fills a problem with
//! ([`VOCABULARY`]): a domain may leave one out (the centre then fills in none of it), and may
//! declare others of its own, which only its actions change. What an action adds says which of
//! the world's commands carries it out, the first of [`ADDS`] that it adds; an action that adds
//! none of them cannot be carried out, and the domain is refused.

use diagnostics::{Diagnostic, SourceFile, Span};
use pddl_planner::ast::{self, Atom, Name, Term};
use std::collections::HashMap;
use std::path::Path;

/// The domain that ships with the project.
pub const SHIPPED: &str = include_str!("../../domain/rescue.pddl");

/// The name the shipped domain is shown under in diagnostics.
pub const SHIPPED_NAME: &str = "rescue/centre/domain/rescue.pddl";

/// The predicates the centre fills a problem with, each with its parameters' types.
pub const VOCABULARY: [(&str, &[&str]); 23] = [
    ("ambulance", &[]),
    ("brigade", &[]),
    ("police", &[]),
    ("at", &["area"]),
    ("carrying", &["civilian"]),
    ("empty", &[]),
    ("has-water", &[]),
    ("link", &["area", "area"]),
    ("open", &["area"]),
    ("human-at", &["human", "area"]),
    ("buried", &["human"]),
    ("unburied", &["human"]),
    ("delivered", &["civilian"]),
    ("is-refuge", &["building"]),
    ("burning", &["building"]),
    ("extinguished", &["building"]),
    ("in-reach", &["area", "building"]),
    ("water-source", &["area"]),
    ("debris", &["road"]),
    ("cleared", &["road"]),
    ("clear-reach", &["area", "road"]),
    ("in-view", &["area", "area"]),
    ("seen", &["area"]),
];

/// What an action adds, in the order that decides how it is carried out.
pub const ADDS: [&str; 8] = ["delivered", "unburied", "carrying", "extinguished", "cleared", "has-water", "seen", "at"];

/// How a step of an action is carried out in the world; the numbers are the positions of the
/// action's parameters that give its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    Move {
        to: usize,
    },
    Rescue {
        human: usize,
    },
    Load {
        civilian: usize,
    },
    /// `at`: the parameter of its `(at ?x)` precondition, where the civilian is set down.
    Unload {
        civilian: usize,
        at: usize,
    },
    Extinguish {
        building: usize,
    },
    Refill,
    Clear {
        road: usize,
    },
    Look {
        area: usize,
    },
}

/// A rescue domain read, checked, and its actions' kinds found.
#[derive(Debug, Clone)]
pub struct RescueDomain {
    /// Its text, as written to a planner.
    pub text: String,
    pub ast: ast::Domain,
    kinds: HashMap<String, StepKind>,
}

/// Two domains are the same when their texts are.
impl PartialEq for RescueDomain {
    fn eq(&self, other: &RescueDomain) -> bool {
        self.text == other.text
    }
}

/// Why a domain cannot be planned with: its diagnostics, rendered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{rendered}")]
pub struct DomainError {
    pub rendered: String,
}

impl RescueDomain {
    /// The domain that ships with the project.
    pub fn shipped() -> RescueDomain {
        RescueDomain::parse(SHIPPED_NAME, SHIPPED).expect("the shipped rescue domain is read and checked in its tests")
    }

    /// The shipped domain, read once.
    pub fn shipped_ref() -> &'static RescueDomain {
        static SHIPPED_DOMAIN: std::sync::OnceLock<RescueDomain> = std::sync::OnceLock::new();
        SHIPPED_DOMAIN.get_or_init(RescueDomain::shipped)
    }

    /// The domain in a file.
    pub fn read(path: &Path) -> Result<RescueDomain, DomainError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| DomainError { rendered: format!("error: cannot read {}: {e}\n", path.display()) })?;
        RescueDomain::parse(&path.display().to_string(), &text)
    }

    /// The domain in `text`; `name` is what diagnostics call it.
    pub fn parse(name: &str, text: &str) -> Result<RescueDomain, DomainError> {
        let source = SourceFile::new(name, text);
        let render = |ds: &[Diagnostic]| DomainError { rendered: ds.iter().map(|d| source.render(d, false)).collect() };
        let parsed = pddl_planner::parse::domain(text);
        let mut diagnostics = parsed.diagnostics;
        let Some(domain) = parsed.value else { return Err(render(&diagnostics)) };
        diagnostics.extend(pddl_planner::check::domain(&domain));
        diagnostics.extend(vocabulary(&domain));
        let mut kinds = HashMap::new();
        for a in &domain.actions {
            match step_kind(a) {
                Ok(kind) => {
                    kinds.insert(a.name.text.clone(), kind);
                }
                Err(d) => diagnostics.push(*d),
            }
        }
        if diagnostics.iter().any(Diagnostic::is_error) {
            return Err(render(&diagnostics));
        }
        Ok(RescueDomain { text: text.to_string(), ast: domain, kinds })
    }

    /// How a step of `action` is carried out; `None` for an action the domain does not have.
    pub fn kind(&self, action: &str) -> Option<StepKind> {
        self.kinds.get(action).copied()
    }

    /// Whether the domain declares a predicate: the centre fills in only those it does.
    pub fn declares(&self, predicate: &str) -> bool {
        self.ast.predicate(predicate).is_some()
    }

    /// The number of parameters of an action.
    pub fn arity(&self, action: &str) -> Option<usize> {
        self.ast.action(action).map(|a| a.params.len())
    }
}

/// A predicate of the vocabulary declared otherwise than the centre fills it.
fn vocabulary(domain: &ast::Domain) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (name, types) in VOCABULARY {
        let Some(p) = domain.predicate(name) else { continue };
        let declared: Vec<&str> = p.params.iter().map(|t| t.ty.text.as_str()).collect();
        let fits = declared.len() == types.len()
            && declared.iter().zip(types).all(|(d, t)| domain.is_a(t, d) || domain.is_a(d, t));
        if !fits {
            let wanted = types.iter().map(|t| format!("?{t}")).collect::<Vec<_>>().join(" ");
            out.push(
                Diagnostic::error(
                    "R0101",
                    format!(
                        "the centre fills `{name}` as ({name}{}{wanted})",
                        if wanted.is_empty() { "" } else { " " }
                    ),
                    p.name.span,
                )
                .with_label("declared otherwise here")
                .with_help("declare it as the centre fills it, or give your predicate another name"),
            );
        }
    }
    out
}

/// What an action adds decides how it is carried out (see the module docs).
fn step_kind(a: &ast::Action) -> Result<StepKind, Box<Diagnostic>> {
    let param = |t: &Term| a.params.iter().position(|p| p.name.text == t.name().text);
    let added = |predicate: &str| a.add.iter().find(|atom| atom.predicate.text == predicate);
    let first = |predicate: &str| -> Result<Option<usize>, Box<Diagnostic>> {
        let Some(atom) = added(predicate) else { return Ok(None) };
        match atom.args.first() {
            None => Ok(Some(usize::MAX)),
            Some(t) => param(t).map(Some).ok_or_else(|| {
                Box::new(Diagnostic::error(
                    "R0102",
                    format!(
                        "`{}` adds ({predicate} {}) of a constant: the centre carries out steps on a parameter",
                        a.name.text,
                        t.name().text
                    ),
                    atom.span,
                ))
            }),
        }
    };
    let stand = || {
        a.precondition.iter().find_map(|l| match l {
            ast::Literal::Holds(atom) if atom.predicate.text == "at" => atom.args.first().and_then(param),
            _ => None,
        })
    };
    for predicate in ADDS {
        let Some(i) = first(predicate)? else { continue };
        return Ok(match predicate {
            "delivered" => match stand() {
                Some(at) => StepKind::Unload { civilian: i, at },
                None => {
                    return Err(Box::new(Diagnostic::error(
                        "R0103",
                        format!(
                            "`{}` delivers with no (at ?x) precondition: the centre cannot tell where",
                            a.name.text
                        ),
                        a.name.span,
                    )))
                }
            },
            "unburied" => StepKind::Rescue { human: i },
            "carrying" => StepKind::Load { civilian: i },
            "extinguished" => StepKind::Extinguish { building: i },
            "cleared" => StepKind::Clear { road: i },
            "has-water" => StepKind::Refill,
            "seen" => StepKind::Look { area: i },
            _ => StepKind::Move { to: i },
        });
    }
    let adds = ADDS.iter().map(|p| format!("`{p}`")).collect::<Vec<_>>().join(", ");
    let d = Diagnostic::error("R0104", format!("`{}` adds nothing the centre can carry out", a.name.text), a.name.span);
    Err(Box::new(d.with_help(format!("an action must add one of {adds}"))))
}

/// A span nowhere, for the atoms the centre writes.
pub(crate) fn nowhere() -> Span {
    Span::new(0, 0)
}

/// `(predicate args...)`, a ground atom made here, with no place in any source.
pub(crate) fn ground_atom<'a>(predicate: &str, args: impl IntoIterator<Item = &'a str>) -> Atom {
    let name = |t: &str| Name::new(t, nowhere());
    Atom {
        predicate: name(predicate),
        args: args.into_iter().map(|a| Term::Object(name(a))).collect(),
        span: nowhere(),
    }
}
