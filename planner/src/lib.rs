//! A domain-independent classical planner. Its stages, each with the type it produces:
//!
//! | stage | module | input | produces |
//! |---|---|---|---|
//! | read | [`sexp`] | PDDL text | [`sexp::Sexp`] trees with byte spans |
//! | parse | [`parse`] | trees | an [`ast::Domain`] or an [`ast::Problem`], or [`Diagnostic`]s |
//! | check | [`check`] | the two | diagnostics: names undeclared or declared twice, wrong arities, types that never meet |
//! | ground | [`ground`] | the two | a [`task::Task`]: the atoms and actions reachable in the delete relaxation |
//! | search | [`search`] | a task | a plan of [`task::OpId`]s, or a proof there is none, or out of time |
//! | validate | [`validate`] | the domain, problem and a plan as text | the plan's cost, or the first step that fails |
//!
//! Validation works on the parsed domain and problem, not on the grounded task, so that it
//! checks what grounding and search did rather than repeating them. [`read`] runs the first
//! three stages over a domain's and a problem's texts.

pub mod ast;
pub mod check;
pub mod ground;
pub mod parse;
pub mod search;
pub mod sexp;
pub mod task;
pub mod validate;

pub use diagnostics::Diagnostic;

/// Which of the two texts a diagnostic points into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum File {
    Domain,
    Problem,
}

/// A domain and a problem read and checked, with every diagnostic (warnings too); both are
/// `Some` only when there was no error.
#[derive(Debug, Clone)]
pub struct Read {
    pub domain: Option<ast::Domain>,
    pub problem: Option<ast::Problem>,
    pub diagnostics: Vec<(File, Diagnostic)>,
}

/// Parses and checks a domain and a problem.
pub fn read(domain_text: &str, problem_text: &str) -> Read {
    let d = parse::domain(domain_text);
    let p = parse::problem(problem_text);
    let mut diagnostics: Vec<(File, Diagnostic)> = d.diagnostics.into_iter().map(|x| (File::Domain, x)).collect();
    let mut domain = d.value;
    if let Some(dom) = &domain {
        diagnostics.extend(check::domain(dom).into_iter().map(|x| (File::Domain, x)));
    }
    let domain_failed = diagnostics.iter().any(|(_, x)| x.is_error());
    diagnostics.extend(p.diagnostics.into_iter().map(|x| (File::Problem, x)));
    let mut problem = p.value;
    if let (Some(dom), Some(prob), false) = (&domain, &problem, domain_failed) {
        diagnostics.extend(check::problem(dom, prob).into_iter().map(|x| (File::Problem, x)));
    }
    if diagnostics.iter().any(|(_, x)| x.is_error()) {
        domain = None;
        problem = None;
    }
    Read { domain, problem, diagnostics }
}
