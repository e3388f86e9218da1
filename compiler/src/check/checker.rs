//! The state of one run of the checker, which every checking pass extends: the program, the
//! knowledge base built so far and the diagnostics found.

use crate::diagnostic::Diagnostic;
use crate::kb::KnowledgeBase;
use crate::syntax::ast::Program;

pub(crate) struct Checker<'p> {
    pub program: &'p Program,
    pub kb: KnowledgeBase,
    pub diagnostics: Vec<Diagnostic>,
}

impl Checker<'_> {
    pub fn report(&mut self, d: Diagnostic) {
        self.diagnostics.push(d);
    }
}
