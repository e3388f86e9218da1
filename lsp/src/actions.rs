//! Quick fixes: the compiler's own fixes of the diagnostics under the cursor ("did you mean"
//! names put in, a missing value added to a range), as code actions.

use crate::diagnostics::to_lsp;
use crate::document::Document;
use crate::position::Encoding;
use lsp_types::{CodeAction, CodeActionKind, CodeActionOrCommand, Range, TextEdit, Uri, WorkspaceEdit};
use std::collections::HashMap;

pub fn quick_fixes(uri: &Uri, doc: &Document, range: Range, encoding: Encoding) -> Vec<CodeActionOrCommand> {
    let (from, to) = (doc.offset(range.start, encoding), doc.offset(range.end, encoding));
    let mut out = Vec::new();
    for d in doc.checked.diagnostics.iter().filter(|d| d.span.start <= to && from <= d.span.end) {
        for fix in &d.fixes {
            let edits: Vec<TextEdit> =
                fix.edits.iter().map(|(span, text)| TextEdit::new(doc.range(*span, encoding), text.clone())).collect();
            // `WorkspaceEdit` keys its changes by `Uri`, whose cache clippy sees as mutable; the
            // key is never changed while in the map.
            #[allow(clippy::mutable_key_type)]
            let changes = HashMap::from([(uri.clone(), edits)]);
            out.push(CodeActionOrCommand::CodeAction(CodeAction {
                title: fix.title.clone(),
                kind: Some(CodeActionKind::QUICKFIX),
                diagnostics: Some(vec![to_lsp(uri, doc, d, encoding)]),
                edit: Some(WorkspaceEdit { changes: Some(changes), ..WorkspaceEdit::default() }),
                is_preferred: Some(d.fixes.len() == 1),
                ..CodeAction::default()
            }));
        }
    }
    out
}
