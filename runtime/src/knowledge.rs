//! The knowledge a trainer builds: generic frames with their rules, and the cornerstone cases.
//! It is held as the syntax tree it is saved as, together with the checked knowledge base, and
//! every change goes through the canonical text and the checker again, so that what is held is
//! always exactly what a save writes and a load reads back.

use framescript::check::{check_source, check_source_with, check_with, Lints};
use framescript::diagnostic::{Diagnostic, SourceFile};
use framescript::format::format_program;
use framescript::kb::KnowledgeBase;
use framescript::syntax::ast::{InstanceKind, Item, Program};
use framescript::syntax::erase::erase_spans;
use std::fmt;

/// A checked program: its tree and its knowledge base. The tree's spans point into its
/// canonical text as last parsed; nodes added by edits since have none.
#[derive(Clone)]
pub struct Knowledge {
    /// Shared: the same knowledge seen in another world copies neither part.
    program: std::sync::Arc<Program>,
    kb: KnowledgeBase,
}

/// A text or tree that does not check, with its diagnostics rendered against the text.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", self.render())]
pub struct Rejected {
    pub name: String,
    pub text: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl Rejected {
    /// The errors rendered against the text, as the error prints.
    fn render(&self) -> String {
        let errors: Vec<Diagnostic> = self.diagnostics.iter().filter(|d| d.is_error()).cloned().collect();
        SourceFile::new(self.name.clone(), self.text.clone()).render_all(&errors, false)
    }
}

impl Knowledge {
    /// Checks a text. Diagnostics point into the text as given; what is kept is its canonical
    /// form: frames first, then instances, then cases.
    pub fn parse(name: &str, text: &str) -> Result<Knowledge, Rejected> {
        let (program, checked) = check_source(text);
        if checked.has_errors() {
            return Err(Rejected { name: name.into(), text: text.into(), diagnostics: checked.diagnostics });
        }
        Knowledge::from_program(name, program)
    }

    /// Checks a tree (edited, or read from JSON) through its canonical text, for errors only:
    /// the trees it is given come from checked knowledge and one edit.
    pub fn from_program(name: &str, mut program: Program) -> Result<Knowledge, Rejected> {
        program.items.sort_by_key(item_order);
        let text = format_program(&program);
        let (program, checked) = check_source_with(&text, Lints::None);
        if checked.has_errors() {
            return Err(Rejected { name: name.into(), text, diagnostics: checked.diagnostics });
        }
        Ok(Knowledge { program: std::sync::Arc::new(program), kb: checked.kb })
    }

    /// Checks a tree made by editing checked knowledge. The tree is checked as it is, without
    /// printing and parsing it again: the nodes it kept have their spans, which is what the
    /// checker matches declarations by. Only when it does not check is it printed and parsed,
    /// so that the diagnostics point into a text.
    pub fn from_edit(name: &str, program: Program) -> Result<Knowledge, Rejected> {
        let checked = check_with(&program, Lints::None);
        if checked.has_errors() {
            return Knowledge::from_program(name, program);
        }
        Ok(Knowledge { program: std::sync::Arc::new(program), kb: checked.kb })
    }

    /// The canonical text of everything held, instances included.
    pub fn text(&self) -> String {
        format_program(&self.program)
    }

    pub fn kb(&self) -> &KnowledgeBase {
        &self.kb
    }

    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The saved form (`docs/language.md`, "Saving, journal and sessions"): generic frames with their rules, then the cornerstone
    /// cases, in the canonical layout. Instances are the world the knowledge was used in, not
    /// knowledge, and are not saved.
    pub fn save_text(&self) -> String {
        format_program(&self.knowledge_only())
    }

    /// The same content as JSON: the tree without spans.
    pub fn save_json(&self) -> String {
        serde_json::to_string_pretty(&self.knowledge_only()).expect("a syntax tree always serialises")
    }

    pub fn load_json(name: &str, json: &str) -> Result<Knowledge, JsonError> {
        let program: Program = serde_json::from_str(json).map_err(|e| JsonError(format!("{name}: {e}")))?;
        Knowledge::from_program(name, program).map_err(|r| JsonError(r.to_string()))
    }

    /// The same knowledge seen in another world: these instances instead of the file's.
    pub fn with_instances(&self, instances: Vec<framescript::kb::Instance>) -> Knowledge {
        let mut k = self.clone();
        k.kb.instance_ids =
            std::sync::Arc::new(instances.iter().enumerate().map(|(i, x)| (x.name.clone(), i)).collect());
        k.kb.instances = std::sync::Arc::new(instances);
        k
    }

    /// The same knowledge in the world of another (sharing its instances).
    pub fn in_world_of(&self, other: &Knowledge) -> Knowledge {
        let mut k = self.clone();
        k.kb.instances = other.kb.instances.clone();
        k.kb.instance_ids = other.kb.instance_ids.clone();
        k
    }

    /// The frames and cases, without spans: what equality of knowledge means.
    fn knowledge_only(&self) -> Program {
        let mut program = (*self.program).clone();
        program.items.retain(|i| !matches!(i, Item::Instance(d) if d.kind == InstanceKind::Frame));
        program
    }

    fn comparable(&self) -> Program {
        let mut program = self.knowledge_only();
        erase_spans(&mut program);
        program
    }
}

impl PartialEq for Knowledge {
    fn eq(&self, other: &Knowledge) -> bool {
        self.comparable() == other.comparable()
    }
}

impl fmt::Debug for Knowledge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.save_text())
    }
}

/// JSON that is no program, or a program that does not check; the message says which.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct JsonError(pub String);

/// Frames, then instances, then cases; the sort is stable, so each keeps its order.
fn item_order(item: &Item) -> u8 {
    match item {
        Item::Frame(_) => 0,
        Item::Instance(d) if d.kind == InstanceKind::Frame => 1,
        Item::Instance(_) => 2,
    }
}
