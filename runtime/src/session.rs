//! Training sessions as text: a line per instance (`frame(...)`, as in the language) and a line
//! per correction, replayed without a terminal by `fsc train --script`, and read line by line
//! by the interactive trainer.
//!
//! ```text
//! % a comment
//! frame(b1, [building], [scouted: no, fieryness: unburnt]);
//! correct b1 goal = scout pick scouted == no because building1
//! correct before(g1, g2) = true pick GoalA == rescueGoal and GoalB == scoutGoal
//! ```
//!
//! A correction names the instance (or the relation slot with its arguments), the slot, the
//! right value, and the picked differences; `because ID` names the new cornerstone case
//! (a fresh `case_FRAME_N` otherwise), and a final `accept` accepts changes to stored cases.

use crate::acquire::{AcquireError, Proposal, Target};
use crate::edit::Edit;
use crate::knowledge::Knowledge;
use framescript::diagnostic::{Diagnostic, SourceFile};
use framescript::interp::{Interpreter, QueryError};
use framescript::kb::{Instance, Value};
use framescript::span::Span;
use framescript::syntax::ast::{InstanceDecl, InstanceKind, Item};

/// What a correction is about.
#[derive(Debug, Clone, PartialEq)]
pub enum Subject {
    /// A slot of a live instance.
    Instance(String),
    /// A relation slot, with its arguments (instances or frames).
    Relation(Vec<String>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Correction {
    pub subject: Subject,
    pub slot: String,
    pub value: Value,
    /// The picked differences as written; `None` when the line has no `pick` (the interactive
    /// trainer then asks).
    pub picks: Option<Vec<String>>,
    pub because: Option<String>,
    pub accept: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Line {
    Nothing,
    Instance(InstanceDecl),
    Correct(Correction),
}

/// A session line that cannot be read or carried out, with its place.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}", .diagnostic.message)]
pub struct SessionError {
    pub diagnostic: Box<Diagnostic>,
}

impl SessionError {
    fn new(code: &'static str, message: impl Into<String>, span: Span) -> SessionError {
        SessionError { diagnostic: Box::new(Diagnostic::error(code, message, span)) }
    }

    pub fn render(&self, name: &str, text: &str) -> String {
        SourceFile::new(name, text).render(&self.diagnostic, false)
    }
}

/// Why a correction has no target, or no proposal to pick from.
#[derive(Debug, Clone, thiserror::Error)]
pub enum CorrectionError {
    #[error("no instance `{0}`")]
    NoInstance(String),
    #[error("no relation slot `{slot}` with {params} parameters")]
    NoRelation { slot: String, params: usize },
    /// An argument of the relation names neither an instance nor a frame.
    #[error(transparent)]
    Argument(QueryError),
    #[error(transparent)]
    Acquire(AcquireError),
}

/// A scripted correction not carried out: the code of its diagnostic, and the message.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{message}")]
pub(crate) struct Failure {
    pub code: &'static str,
    pub message: String,
}

impl Failure {
    fn new(code: &'static str, message: impl ToString) -> Failure {
        Failure { code, message: message.to_string() }
    }
}

/// Reads one line; `start` is its byte offset in the session, for spans.
pub fn parse_line(line: &str, start: usize) -> Result<Line, SessionError> {
    let trimmed = line.trim_end();
    let content = trimmed.trim_start();
    let lead = trimmed.len() - content.len();
    let span = Span::new(start + lead, start + trimmed.len());
    if content.is_empty() || content.starts_with('%') {
        return Ok(Line::Nothing);
    }
    if content.starts_with("frame(") {
        let (program, diagnostics) = framescript::syntax::parse(content);
        if let Some(d) = diagnostics.into_iter().find(Diagnostic::is_error) {
            let at = Span::new(start + lead + d.span.start, start + lead + d.span.end);
            return Err(SessionError::new("E0800", d.message, at));
        }
        return match program.items.as_slice() {
            [Item::Instance(decl)] if decl.kind == InstanceKind::Frame => Ok(Line::Instance(decl.clone())),
            _ => Err(SessionError::new("E0800", "expected one `frame(...)` instance", span)),
        };
    }
    let Some(rest) = content.strip_prefix("correct ") else {
        return Err(SessionError::new(
            "E0800",
            "expected `frame(...)` or `correct INSTANCE SLOT = VALUE pick COND [and COND ...]`",
            span,
        ));
    };
    parse_correction(rest.trim(), span).map(Line::Correct)
}

fn parse_correction(text: &str, span: Span) -> Result<Correction, SessionError> {
    let bad = |message: String| SessionError::new("E0800", message, span);
    let missing = |message: &str| bad(message.to_string());
    let (head, tail) = text.split_once('=').ok_or_else(|| missing("a correction needs `= VALUE`"))?;
    let tail = tail.strip_prefix('=').unwrap_or(tail).trim();
    let head = head.trim();
    let (subject, slot) = if let Some((slot, args)) = head.split_once('(') {
        let args = args
            .strip_suffix(')')
            .ok_or_else(|| missing("a relation needs its arguments in brackets: `before(g1, g2)`"))?;
        let args: Vec<String> = args.split(',').map(|a| a.trim().to_string()).collect();
        if args.iter().any(String::is_empty) {
            return Err(missing("an argument of the relation is empty"));
        }
        (Subject::Relation(args), slot.trim().to_string())
    } else {
        match head.split_whitespace().collect::<Vec<_>>().as_slice() {
            [instance, slot] => (Subject::Instance(instance.to_string()), slot.to_string()),
            _ => return Err(missing("expected `correct INSTANCE SLOT = VALUE`")),
        }
    };
    let mut words: Vec<&str> = tail.split_whitespace().collect();
    let value = words.first().copied().ok_or_else(|| missing("a correction needs the right value after `=`"))?;
    words.remove(0);
    let value = match value.parse::<f64>() {
        Ok(n) => Value::Number(n),
        Err(_) => Value::Atom(value.to_string()),
    };
    let accept = words.last() == Some(&"accept");
    if accept {
        words.pop();
    }
    let because = match words.iter().rposition(|w| *w == "because") {
        Some(i) => {
            let id = words.get(i + 1).ok_or_else(|| missing("`because` needs the name of the new case"))?.to_string();
            if words.len() > i + 2 {
                return Err(bad(format!("unexpected `{}` after the case name", words[i + 2])));
            }
            words.truncate(i);
            Some(id)
        }
        None => None,
    };
    let picks = match words.split_first() {
        None => None,
        Some((&"pick", conds)) => {
            let text = conds.join(" ");
            let picks: Vec<String> = text.split(" and ").map(|c| c.trim().to_string()).collect();
            if picks.iter().any(String::is_empty) {
                return Err(missing("`pick` needs one or more conditions joined by `and`"));
            }
            Some(picks)
        }
        Some((w, _)) => return Err(bad(format!("expected `pick` after the value, found `{w}`"))),
    };
    Ok(Correction { subject, slot, value, picks, because, accept })
}

/// Reads a `frame(...)` line on its own.
pub fn parse_instance(text: &str) -> InstanceDecl {
    match parse_line(text, 0) {
        Ok(Line::Instance(d)) => d,
        _ => panic!("not an instance: {text}"),
    }
}

impl Knowledge {
    /// The world with this instance added (or replacing the instance of the same name).
    pub fn with_instance(&self, decl: InstanceDecl) -> Result<Knowledge, crate::knowledge::Rejected> {
        let mut program = (*self.program()).clone();
        program.items.retain(|i| !matches!(i, Item::Instance(d) if d.id.text == decl.id.text));
        program.items.push(Item::Instance(decl));
        Knowledge::from_program("the session's world", program)
    }

    /// The target a correction names.
    pub fn target(&self, c: &Correction) -> Result<Target, CorrectionError> {
        let kb = self.kb();
        match &c.subject {
            Subject::Instance(name) => {
                let instance = kb.instance(name).ok_or_else(|| CorrectionError::NoInstance(name.clone()))?.clone();
                Ok(Target { instance, slot: c.slot.clone(), args: Vec::new() })
            }
            Subject::Relation(args) => {
                let frame = kb
                    .frames
                    .iter()
                    .position(|f| f.slots.iter().any(|s| s.name == c.slot && s.params.len() == args.len()))
                    .ok_or_else(|| CorrectionError::NoRelation { slot: c.slot.clone(), params: args.len() })?;
                let this =
                    kb.instances.iter().find(|i| kb.instance_is_a(i, frame)).cloned().unwrap_or_else(|| Instance {
                        name: kb.frames[frame].name.clone(),
                        frames: vec![frame],
                        values: Vec::new(),
                        span: Span::default(),
                    });
                let interp = Interpreter::new(kb);
                let args = args
                    .iter()
                    .map(|a| interp.argument(a).map_err(CorrectionError::Argument))
                    .collect::<Result<_, _>>()?;
                Ok(Target { instance: this, slot: c.slot.clone(), args })
            }
        }
    }

    /// The first half of a correction: the proposal the trainer picks from.
    pub fn propose_correction(&self, c: &Correction) -> Result<Proposal, CorrectionError> {
        let target = self.target(c)?;
        self.propose(target, c.value.clone()).map_err(CorrectionError::Acquire)
    }
}

/// What a replay did: the knowledge after the last line that succeeded, the edits made, and
/// the error that stopped it, if one did.
pub struct Replay {
    pub knowledge: Knowledge,
    pub edits: Vec<Edit>,
    pub error: Option<SessionError>,
}

impl Replay {
    /// The knowledge and edits of a replay that went to the end.
    pub fn finished(self) -> Result<(Knowledge, Vec<Edit>), SessionError> {
        match self.error {
            None => Ok((self.knowledge, self.edits)),
            Some(e) => Err(e),
        }
    }
}

/// Replays a whole session on a knowledge base. Stops at the first line that fails: the
/// knowledge is then as it was before that line, and the error says where.
pub fn replay(mut knowledge: Knowledge, text: &str) -> Replay {
    let mut edits = Vec::new();
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let here = start;
        start += line.len();
        if let Err(error) = replay_line(&mut knowledge, &mut edits, line, here) {
            return Replay { knowledge, edits, error: Some(error) };
        }
    }
    Replay { knowledge, edits, error: None }
}

/// Carries out one line starting at byte `here`; on an error nothing changes.
pub fn replay_line(
    knowledge: &mut Knowledge,
    edits: &mut Vec<Edit>,
    line: &str,
    here: usize,
) -> Result<(), SessionError> {
    let lead = line.len() - line.trim_start().len();
    let span = Span::new(here + lead, here + lead + line.trim().len());
    match parse_line(line, here)? {
        Line::Nothing => {}
        Line::Instance(decl) => {
            *knowledge = knowledge.with_instance(decl).map_err(|r| {
                let d = r.diagnostics.into_iter().find(Diagnostic::is_error);
                let message = d.as_ref().map_or_else(|| "the instance does not check".into(), |d| d.message.clone());
                let diagnostic = Diagnostic::error("E0801", message, span).with_help_opt(d.and_then(|d| d.help));
                SessionError { diagnostic: Box::new(diagnostic) }
            })?;
        }
        Line::Correct(c) => {
            let (k, edit) = correct(knowledge, &c).map_err(|Failure { code, message }| {
                let m = if code == "E0804" { message + "\n(end the line with `accept` to accept)" } else { message };
                SessionError::new(code, m, span)
            })?;
            *knowledge = k;
            edits.push(edit);
        }
    }
    Ok(())
}

/// Carries out one scripted correction: the knowledge with it and its edit.
pub(crate) fn correct(knowledge: &Knowledge, c: &Correction) -> Result<(Knowledge, Edit), Failure> {
    let proposal = knowledge.propose_correction(c).map_err(|e| Failure::new("E0802", e))?;
    let written = c
        .picks
        .as_ref()
        .ok_or_else(|| Failure::new("E0802", "a scripted correction needs `pick COND [and COND ...]`"))?;
    let picks = written
        .iter()
        .map(|p| proposal.find(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::new("E0803", e))?;
    let update = proposal.apply(knowledge, &picks, c.because.as_deref()).map_err(|e| Failure::new("E0802", e))?;
    if !update.changes.is_empty() && !c.accept {
        return Err(Failure::new("E0804", AcquireError::Refused(update.changes)));
    }
    Ok((update.knowledge, update.edit))
}
