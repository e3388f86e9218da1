//! The layout rule (`docs/language.md`, "Rules"): which chain an `else` belongs to. An `else` extends the
//! innermost open chain whose first keyword (its `except`, or the facet's first `if`) stands at
//! a column no greater than the `else`'s; an `else` on the line where the previous rule ends
//! extends the innermost chain. An `else` left of every chain extends the outermost one.
//!
//! Works with an explicit stack, so a chain of any length costs no recursion; only `( ... )`
//! groups recurse, and brackets nest at most [`super::lexer::MAX_NESTING`] deep.

use super::ast::{Chain, Cond, Name, Rule, Term};
use crate::diagnostic::Diagnostic;
use crate::span::{LineIndex, Span};

/// What the parser reads, for this pass to place: `if COND then CONCL because TERM`, before its place in a chain is known.
#[derive(Debug, Clone)]
pub(crate) struct RuleHead {
    pub cond: Cond,
    pub concl: Term,
    pub because: Option<Term>,
    pub span: Span,
}

#[derive(Debug, Clone)]
pub(crate) enum ChainItem {
    Rule(RuleHead),
    Except(Span),
    Else(Span, RuleHead),
    /// `( CHAIN )`
    Group(Vec<ChainItem>, Span),
    /// A rule or `else` part that did not parse (already reported).
    Broken(Span),
}

/// Except chains may nest this deep (a rule path of this many rules). Deeper input is refused,
/// so that the recursive phases (checker, formatter, evaluator) have a known bound.
pub const MAX_EXCEPT_DEPTH: usize = 1000;

struct Open {
    column: usize,
    rules: Vec<Rule>,
    /// A `( ... )` group: closed by its parenthesis, never extended by a later `else`.
    closed: bool,
}

struct Layout<'a> {
    src: &'a str,
    lines: &'a LineIndex,
    diagnostics: Vec<Diagnostic>,
}

fn rule_from(head: RuleHead) -> Rule {
    Rule {
        comments: Vec::new(),
        cond: head.cond,
        concl: head.concl,
        because: head.because,
        except: None,
        span: head.span,
        broken: false,
    }
}

fn broken_rule(span: Span) -> Rule {
    Rule {
        comments: Vec::new(),
        cond: Cond::True(span),
        concl: Term::Atom(Name::new("?", span)),
        because: None,
        except: None,
        span,
        broken: true,
    }
}

/// Builds the chain tree from the flat items of one facet.
pub(crate) fn resolve(items: Vec<ChainItem>, src: &str, lines: &LineIndex) -> (Chain, Vec<Diagnostic>) {
    let mut layout = Layout { src, lines, diagnostics: Vec::new() };
    let chain = layout.chain(items);
    (chain, layout.diagnostics)
}

impl Layout<'_> {
    fn column(&self, span: Span) -> usize {
        self.lines.layout_column(self.src, span.start)
    }

    fn line(&self, offset: usize) -> usize {
        self.lines.line(offset)
    }

    /// Closes the innermost chain, making it the except chain of the last rule below it.
    fn pop(stack: &mut Vec<Open>) {
        if stack.len() < 2 {
            return;
        }
        let done = stack.pop().expect("checked above");
        if let Some(owner) = stack.last_mut().and_then(|c| c.rules.last_mut()) {
            owner.except = Some(Chain { rules: done.rules });
        }
    }

    fn chain(&mut self, items: Vec<ChainItem>) -> Chain {
        let first_span = match items.first() {
            Some(ChainItem::Rule(h)) => h.span,
            Some(ChainItem::Group(_, s) | ChainItem::Except(s) | ChainItem::Else(s, _) | ChainItem::Broken(s)) => *s,
            None => return Chain { rules: Vec::new() },
        };
        let mut stack = vec![Open { column: self.column(first_span), rules: Vec::new(), closed: false }];
        // Whether the innermost chain still waits for its first rule.
        let mut expect_rule = true;
        let mut last_end_line = 0;
        let mut open_except = None;
        for item in items {
            match item {
                ChainItem::Rule(head) if expect_rule => {
                    last_end_line = self.line(head.span.end);
                    stack.last_mut().expect("never empty").rules.push(rule_from(head));
                    expect_rule = false;
                }
                ChainItem::Broken(span) if expect_rule => {
                    stack.last_mut().expect("never empty").rules.push(broken_rule(span));
                    last_end_line = self.line(span.end);
                    expect_rule = false;
                }
                ChainItem::Group(inner, span) if expect_rule => {
                    let group = self.chain(inner);
                    let top = stack.last_mut().expect("never empty");
                    top.rules = group.rules;
                    top.closed = true;
                    last_end_line = self.line(span.end);
                    expect_rule = false;
                }
                ChainItem::Rule(head) => {
                    self.diagnostics.push(rules_in_a_row(head.span));
                    let (span, end) = (head.span, head.span.end);
                    self.attach_else(&mut stack, span, rule_from(head), last_end_line);
                    last_end_line = self.line(end);
                }
                ChainItem::Broken(span) => {
                    self.attach_else(&mut stack, span, broken_rule(span), last_end_line);
                    last_end_line = self.line(span.end);
                }
                ChainItem::Group(_, span) => {
                    self.diagnostics.push(group_out_of_place(span));
                }
                ChainItem::Except(span) => {
                    if expect_rule {
                        self.diagnostics.push(self.missing_rule("except", span));
                        continue;
                    }
                    if stack.last().is_some_and(|c| c.closed) {
                        self.diagnostics.push(except_after_group(span));
                        continue;
                    }
                    if stack.len() >= MAX_EXCEPT_DEPTH {
                        self.diagnostics.push(nested_too_deeply(span));
                        break;
                    }
                    stack.push(Open { column: self.column(span), rules: Vec::new(), closed: false });
                    expect_rule = true;
                    open_except = Some(span);
                }
                ChainItem::Else(span, head) => {
                    if expect_rule {
                        self.diagnostics.push(self.missing_rule("else", span));
                        continue;
                    }
                    let end = head.span.end;
                    self.attach_else(&mut stack, span, rule_from(head), last_end_line);
                    last_end_line = self.line(end);
                }
            }
        }
        if expect_rule && stack.len() > 1 {
            stack.pop();
            if let Some(span) = open_except {
                self.diagnostics.push(self.missing_rule("except", span));
            }
        }
        while stack.len() > 1 {
            Self::pop(&mut stack);
        }
        Chain { rules: stack.pop().map(|c| c.rules).unwrap_or_default() }
    }

    fn attach_else(&self, stack: &mut Vec<Open>, else_span: Span, rule: Rule, last_end_line: usize) {
        let same_line = self.line(else_span.start) == last_end_line;
        let column = self.column(else_span);
        while stack.len() > 1 {
            let top = stack.last().expect("never empty");
            if top.closed || (!same_line && top.column > column) {
                Self::pop(stack);
            } else {
                break;
            }
        }
        stack.last_mut().expect("never empty").rules.push(rule);
    }

    fn missing_rule(&self, word: &str, span: Span) -> Diagnostic {
        Diagnostic::error("E0104", format!("`{word}` must be followed by a rule"), span)
            .with_label(format!("a rule should follow this `{word}`"))
            .with_help("write `if CONDITION then CONCLUSION` after it")
    }
}

fn rules_in_a_row(span: Span) -> Diagnostic {
    Diagnostic::error("E0102", "two rules in a row without `else` or `except`", span)
        .with_label("this rule follows the previous one directly")
        .with_help("write `else` before it to try it when the rule above fails, or `except` to refine the rule above")
}

fn group_out_of_place(span: Span) -> Diagnostic {
    Diagnostic::error("E0103", "a parenthesised chain must follow `except` or start the facet", span)
        .with_label("this group has no place in the chain")
        .with_help("write `except` before it")
}

fn except_after_group(span: Span) -> Diagnostic {
    Diagnostic::error("E0103", "`except` after a parenthesised chain", span)
        .with_label("there is no rule here for it to refine")
        .with_help("put the `except` inside the parentheses, after the rule it refines")
}

fn nested_too_deeply(span: Span) -> Diagnostic {
    Diagnostic::error("E0105", "except chains nested too deeply", span)
        .with_label(format!("this chain is more than {MAX_EXCEPT_DEPTH} levels deep"))
        .with_help("a rule path this long cannot be maintained; restructure the rules")
}
