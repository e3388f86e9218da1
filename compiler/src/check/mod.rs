//! The checker (`docs/language.md`, "Checking"): names, inheritance, ranges, types of conditions and
//! conclusions, dependencies between decided slots, and unreachable rules. It reports every
//! problem it finds and builds the [`KnowledgeBase`] that the back ends read.

mod checker;
mod deps;
mod frames;
mod graph;
mod instances;
mod reach;
mod rules;
pub mod suggest;

use crate::diagnostic::Diagnostic;
use crate::kb::KnowledgeBase;
use crate::syntax::ast::Program;
use checker::Checker;

/// The result of checking: the knowledge base (complete only when there are no errors) and
/// every diagnostic, in source order.
pub struct Checked {
    pub kb: KnowledgeBase,
    pub diagnostics: Vec<Diagnostic>,
    /// The text parsed without errors (always, for a program checked as a tree), so that it
    /// can be formatted.
    pub parsed: bool,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Checks a parsed program.
pub fn check(program: &Program) -> Checked {
    check_program(program, false)
}

/// Checks a program, with or without the lints.
pub fn check_with(program: &Program, lints: Lints) -> Checked {
    check_program(program, lints == Lints::None)
}

/// `skip_lints`: the parser already found errors, so lints would only add noise, or the caller
/// asked for none.
fn check_program(program: &Program, skip_lints: bool) -> Checked {
    let mut checker = Checker { program, kb: KnowledgeBase::default(), diagnostics: Vec::new() };
    checker.declare_frames();
    checker.declare_instances();
    checker.declare_slots();
    checker.resolve_rules();
    checker.check_instances();
    checker.check_dependencies();
    // Unreachable rules are only worth reporting in a program without errors.
    if !skip_lints && !checker.diagnostics.iter().any(Diagnostic::is_error) {
        checker.check_reachability();
    }
    let mut diagnostics = checker.diagnostics;
    diagnostics.sort_by_key(|d| (d.span.start, d.span.end, d.code));
    diagnostics.dedup();
    Checked { kb: checker.kb, diagnostics, parsed: true }
}

/// Parses and checks a text: syntax errors and checker findings together.
pub fn check_source(src: &str) -> (crate::syntax::ast::Program, Checked) {
    check_source_with(src, Lints::All)
}

/// Which warnings beyond the errors to look for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lints {
    All,
    /// Errors only: for programs made by tools that guarantee what the lints look for (a rule
    /// added by knowledge acquisition fires on its own case, so it is never unreachable).
    None,
}

pub fn check_source_with(src: &str, lints: Lints) -> (crate::syntax::ast::Program, Checked) {
    let (program, mut syntax) = crate::syntax::parse(src);
    let skip_lints = lints == Lints::None || syntax.iter().any(Diagnostic::is_error);
    let mut checked = check_program(&program, skip_lints);
    checked.parsed = !syntax.iter().any(Diagnostic::is_error);
    syntax.append(&mut checked.diagnostics);
    syntax.sort_by_key(|d| (d.span.start, d.span.end, d.code));
    checked.diagnostics = syntax;
    (program, checked)
}
