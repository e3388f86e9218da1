//! An edit made on another text, carried out again through knowledge acquisition: how the
//! corrections of an orphaned journal ([`crate::store::Orphan`]) reach a knowledge base that
//! was changed by hand since they were made. The edit's cornerstone case (for a relation slot,
//! its pair) is asked again of the rules as they are now; the new rule's conditions must be
//! among the differences offered for it, and no stored case may change. An edit that no longer
//! applies is refused with the reason; one that does is placed where acquisition places it
//! now, which need not be where it was placed on the old text.

use crate::edit::{Edit, EditError};
use crate::knowledge::Knowledge;
use crate::session::{self, Correction, Subject};
use framescript::format;
use framescript::kb::Value;
use framescript::syntax::ast::{Cond, InstanceKind, Name, Term};

/// Why an edit no longer applies.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ReacquireError {
    /// Its conclusion, as printed, is no value.
    #[error("its conclusion `{0}` is not a value a trainer gives")]
    NotAValue(String),
    /// Its case no longer checks against the frames; the first error found.
    #[error("its case `{case}` no longer fits the frames: {first}")]
    CaseMisfits { case: String, first: String },
    #[error("it names no cornerstone case to ask again")]
    NoCase,
    /// Asked again, the correction is not carried out; the message says why.
    #[error("{0}")]
    Correction(String),
    #[error(transparent)]
    Apply(EditError),
}

/// Carries `edit` out again on `knowledge`: the knowledge with the new rule, and the edit as
/// made now (to journal). An error says why the edit no longer applies; nothing changes then.
pub fn reacquire(knowledge: &Knowledge, edit: &Edit) -> Result<(Knowledge, Edit), ReacquireError> {
    let value = match &edit.rule.concl {
        Term::Atom(n) => Value::Atom(n.text.clone()),
        Term::Number(x, _) => Value::Number(*x),
        other => return Err(ReacquireError::NotAValue(format::term(other))),
    };
    let picks: Vec<String> = match &edit.rule.cond {
        Cond::And(conds) => conds.iter().map(format::condition).collect(),
        cond => vec![format::condition(cond)],
    };
    let (world, subject, because) = match (&edit.case, &edit.rule.because) {
        // The case is asked again as an instance of the world, under a name nothing has.
        (Some(case), _) => {
            let kb = knowledge.kb();
            let mut id = "replayed_case".to_string();
            let mut n = 1;
            while kb.instance(&id).is_some() || kb.case(&id).is_some() {
                n += 1;
                id = format!("replayed_case_{n}");
            }
            let mut decl = case.clone();
            decl.kind = InstanceKind::Frame;
            decl.id = Name { text: id.clone(), ..decl.id };
            let world = knowledge.with_instance(decl).map_err(|r| {
                let first = r.diagnostics.iter().find(|d| d.is_error()).map_or(String::new(), |d| d.message.clone());
                ReacquireError::CaseMisfits { case: case.id.text.clone(), first }
            })?;
            (world, Subject::Instance(id), Some(case.id.text.clone()))
        }
        (None, Some(Term::Compound { functor, args, .. })) if functor.text == edit.slot => {
            (knowledge.clone(), Subject::Relation(args.iter().map(format::term).collect()), None)
        }
        (None, _) => return Err(ReacquireError::NoCase),
    };
    let correction = Correction { subject, slot: edit.slot.clone(), value, picks: Some(picks), because, accept: false };
    let (_, made) = session::correct(&world, &correction).map_err(|f| ReacquireError::Correction(f.message))?;
    // Applied to the knowledge itself, so that the instance asked stays out of it.
    let kept = knowledge.apply(&made).map_err(ReacquireError::Apply)?;
    Ok((kept, made))
}
