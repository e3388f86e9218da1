//! Diagnostics of every phase, and the one place that renders them: as rustc-style text through
//! ariadne, or as JSON objects for tools.

use crate::span::{LineIndex, Span};
use ariadne::{Config, IndexType, Label as AriadneLabel, Report, ReportKind, Source};
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    Error,
    Warning,
}

/// A secondary location that helps explain a diagnostic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// A mechanical fix: the edits that make the text what the diagnostic's help says, each a span
/// to replace and its new text. Editors offer it as a quick fix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fix {
    pub title: String,
    pub edits: Vec<(Span, String)>,
}

/// One finding about a source text: where, what, and how to fix it when that is known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// A stable code such as `E0201`, listed in the language reference.
    pub code: &'static str,
    pub message: String,
    /// The primary location of the cause.
    pub span: Span,
    /// Text shown at the primary location.
    pub label: Option<String>,
    pub secondary: Vec<Label>,
    pub help: Option<String>,
    pub notes: Vec<String>,
    pub fixes: Vec<Fix>,
}

impl Diagnostic {
    pub fn error(code: &'static str, message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: None,
            secondary: Vec::new(),
            help: None,
            notes: Vec::new(),
            fixes: Vec::new(),
        }
    }

    pub fn warning(code: &'static str, message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(code, message, span) }
    }

    /// Something stated twice: `word` is "declared" or "given", and the first statement is
    /// pointed at too.
    pub fn twice(code: &'static str, message: String, again: Span, first: Span, word: &str, help: &str) -> Diagnostic {
        Diagnostic::error(code, message, again)
            .with_label(format!("{word} again here"))
            .with_secondary(first, format!("first {word} here"))
            .with_help(help)
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = Some(label.into());
        self
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.secondary.push(Label { span, message: message.into() });
        self
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    pub fn with_help_opt(mut self, help: Option<String>) -> Diagnostic {
        if help.is_some() {
            self.help = help;
        }
        self
    }

    /// A help line with the fix that does what it says, when there is one; else the
    /// diagnostic as it is.
    pub fn with_suggestion(mut self, suggestion: Option<(String, Fix)>) -> Diagnostic {
        if let Some((help, fix)) = suggestion {
            self.help = Some(help);
            self.fixes.push(fix);
        }
        self
    }

    pub fn with_fix(mut self, fix: Fix) -> Diagnostic {
        self.fixes.push(fix);
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// A named source text that diagnostics point into.
pub struct SourceFile {
    pub name: String,
    pub text: String,
    lines: LineIndex,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> SourceFile {
        let text = text.into();
        let lines = LineIndex::new(&text);
        SourceFile { name: name.into(), text, lines }
    }

    pub fn lines(&self) -> &LineIndex {
        &self.lines
    }

    /// Renders one diagnostic as rustc-style text.
    pub fn render(&self, diagnostic: &Diagnostic, color: bool) -> String {
        let len = self.text.len();
        let clamp = |s: Span| {
            let start = s.start.min(len);
            start..s.end.clamp(start, len)
        };
        let name = self.name.as_str();
        let kind = match diagnostic.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let config =
            Config::default().with_index_type(IndexType::Byte).with_color(color).with_tab_width(crate::span::TAB_WIDTH);
        let mut report = Report::build(kind, (name, clamp(diagnostic.span)))
            .with_config(config)
            .with_code(diagnostic.code)
            .with_message(&diagnostic.message);
        let mut primary = AriadneLabel::new((name, clamp(diagnostic.span))).with_order(0);
        if let Some(label) = &diagnostic.label {
            primary = primary.with_message(label);
        }
        report = report.with_label(primary);
        for (i, l) in diagnostic.secondary.iter().enumerate() {
            report = report
                .with_label(AriadneLabel::new((name, clamp(l.span))).with_message(&l.message).with_order(i as i32 + 1));
        }
        if let Some(help) = &diagnostic.help {
            report = report.with_help(help);
        }
        for note in &diagnostic.notes {
            report = report.with_note(note);
        }
        let mut out = Vec::new();
        report
            .finish()
            .write((name, Source::from(self.text.as_str())), &mut out)
            .expect("writing a report to memory cannot fail");
        String::from_utf8_lossy(&out).into_owned()
    }

    /// Renders every diagnostic, one after the other.
    pub fn render_all(&self, diagnostics: &[Diagnostic], color: bool) -> String {
        diagnostics.iter().map(|d| self.render(d, color)).collect()
    }

    /// The machine-readable form of one diagnostic (`fsc check --message-format json`).
    pub fn to_json(&self, diagnostic: &Diagnostic) -> JsonDiagnostic {
        let (line, column) = self.lines.line_col(&self.text, diagnostic.span.start);
        let (end_line, end_column) = self.lines.line_col(&self.text, diagnostic.span.end);
        JsonDiagnostic {
            severity: diagnostic.severity,
            code: diagnostic.code,
            message: diagnostic.message.clone(),
            file: self.name.clone(),
            line,
            column,
            end_line,
            end_column,
            span: [diagnostic.span.start, diagnostic.span.end],
            label: diagnostic.label.clone(),
            help: diagnostic.help.clone(),
            notes: diagnostic.notes.clone(),
        }
    }
}

/// One diagnostic as a JSON object; `line` and `column` are 1-based, `column` in characters,
/// `span` a byte range.
#[derive(Debug, Clone, Serialize)]
pub struct JsonDiagnostic {
    pub severity: Severity,
    pub code: &'static str,
    pub message: String,
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub end_line: usize,
    pub end_column: usize,
    pub span: [usize; 2],
    pub label: Option<String>,
    pub help: Option<String>,
    pub notes: Vec<String>,
}
