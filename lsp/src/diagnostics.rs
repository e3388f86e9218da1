//! The compiler's diagnostics as the protocol carries them: code, message, primary span,
//! the secondary spans as related information, and the help and notes after the message, as
//! `fsc check` prints them.

use crate::document::Document;
use crate::position::Encoding;
use framescript::diagnostic::{Diagnostic, Severity};
use lsp_types::{
    Diagnostic as LspDiagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri,
};

pub fn to_lsp(uri: &Uri, doc: &Document, d: &Diagnostic, encoding: Encoding) -> LspDiagnostic {
    let mut message = d.message.clone();
    if let Some(label) = &d.label {
        message.push_str(&format!("\n{label}"));
    }
    if let Some(help) = &d.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    for note in &d.notes {
        message.push_str(&format!("\nnote: {note}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .map(|l| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), doc.range(l.span, encoding)),
            message: l.message.clone(),
        })
        .collect();
    LspDiagnostic {
        range: doc.range(d.span, encoding),
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.to_string())),
        source: Some("fsc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..LspDiagnostic::default()
    }
}

pub fn all(uri: &Uri, doc: &Document, encoding: Encoding) -> Vec<LspDiagnostic> {
    doc.checked.diagnostics.iter().map(|d| to_lsp(uri, doc, d, encoding)).collect()
}
