//! The lexer: source text to tokens with byte spans, comments kept aside so the formatter can
//! put them back.

use super::token::{Op, Token, FACET_WORDS, KEYWORDS};
use crate::diagnostic::Diagnostic;
use crate::span::Span;
use chumsky::prelude::*;

/// Brackets may nest this deep. Deeper input is refused with a diagnostic, so that no input can
/// exhaust the stack of the recursive phases after the lexer.
pub const MAX_NESTING: usize = 64;

pub type Spanned<T> = (T, SimpleSpan);

/// What the lexer found: tokens, comments (text and span), and errors.
pub struct Lexed<'src> {
    pub tokens: Vec<Spanned<Token<'src>>>,
    pub comments: Vec<(String, Span)>,
    pub errors: Vec<Diagnostic>,
}

#[derive(Debug, Clone, PartialEq)]
enum Lexeme<'src> {
    Token(Token<'src>),
    Comment(&'src str),
}

fn word(s: &str) -> Token<'_> {
    if let Some((_, k)) = KEYWORDS.iter().find(|(w, _)| *w == s) {
        return Token::Kw(*k);
    }
    if let Some((_, f)) = FACET_WORDS.iter().find(|(w, _)| *w == s) {
        return Token::Facet(*f);
    }
    if s.starts_with(|c: char| c.is_ascii_lowercase()) {
        Token::Atom(s)
    } else {
        Token::Var(s)
    }
}

fn lexer<'src>() -> impl Parser<'src, &'src str, Vec<Spanned<Lexeme<'src>>>, extra::Err<Rich<'src, char>>> {
    let number = one_of("+-")
        .or_not()
        .then(text::digits(10))
        .then(just('.').then(text::digits(10)).or_not())
        .to_slice()
        .map(|s: &str| Token::Num(s.parse().unwrap_or(f64::NAN)));

    let escape = just('\\').then(any());
    let string = just('"')
        .ignore_then(escape.ignored().or(none_of("\\\"").ignored()).repeated().to_slice())
        .then_ignore(just('"').labelled("closing `\"`"))
        .map(Token::Str);

    let op = choice((
        just("==").to(Op::Eq),
        just("=<").to(Op::Le),
        just("=").to(Op::Eq),
        just("!=").to(Op::Ne),
        just("\\=").to(Op::Ne),
        just("<=").to(Op::Le),
        just("<").to(Op::Lt),
        just(">=").to(Op::Ge),
        just(">").to(Op::Gt),
        just("..").to(Op::DotDot),
    ))
    .map(Token::Op);

    let ctrl = one_of("()[],;:").map(Token::Ctrl);
    let ident = text::ascii::ident().map(word);

    let line_comment = just('%').then(none_of('\n').repeated()).to_slice();
    let block_comment =
        just("/*").then(any().and_is(just("*/").not()).repeated()).then(just("*/").labelled("closing `*/`")).to_slice();

    // The most frequent lexemes first: every alternative that fails costs an error record.
    let lexeme = choice((
        ident.map(Lexeme::Token),
        ctrl.map(Lexeme::Token),
        op.map(Lexeme::Token),
        number.map(Lexeme::Token),
        line_comment.map(Lexeme::Comment),
        block_comment.map(Lexeme::Comment),
        string.map(Lexeme::Token),
    ));

    lexeme
        .map_with(|l, e| (l, e.span()))
        .padded()
        .recover_with(skip_then_retry_until(any().ignored(), end()))
        .repeated()
        .collect()
        .padded()
        .then_ignore(end())
}

/// Splits a text into tokens. Never panics; every problem becomes a diagnostic.
pub fn lex(src: &str) -> Lexed<'_> {
    let (out, errs) = lexer().parse(src).into_output_errors();
    let mut errors: Vec<Diagnostic> = errs.into_iter().map(|e| lex_error(src, &e)).collect();
    let mut tokens = Vec::new();
    let mut comments = Vec::new();
    for (lexeme, span) in out.unwrap_or_default() {
        match lexeme {
            Lexeme::Token(t) => tokens.push((t, span)),
            Lexeme::Comment(c) => comments.push((c.to_string(), Span::from(span))),
        }
    }
    if let Some(e) = check_nesting(&tokens) {
        errors.push(e);
        tokens.clear();
    }
    Lexed { tokens, comments, errors }
}

fn lex_error(src: &str, e: &Rich<'_, char>) -> Diagnostic {
    let span = Span::from(*e.span());
    let text = &src[span.start.min(src.len())..span.end.min(src.len())];
    if text.starts_with('"') || e.expected().any(|p| p.to_string().contains("closing `\"`")) {
        return Diagnostic::error("E0002", "unterminated string", span)
            .with_label("this string has no closing `\"`")
            .with_help("add a `\"` where the string should end");
    }
    if text.starts_with("/*") {
        return Diagnostic::error("E0003", "unterminated block comment", span)
            .with_label("this comment is never closed")
            .with_help("close it with `*/`");
    }
    match e.found() {
        Some(c) => Diagnostic::error("E0001", format!("unexpected character `{}`", c.escape_debug()), span)
            .with_label("not part of any FrameScript token")
            .with_help_opt(char_help(*c)),
        None => Diagnostic::error("E0001", "unexpected end of file", span),
    }
}

fn char_help(c: char) -> Option<String> {
    match c {
        '.' => Some("FrameScript declarations end with `;` (or nothing), not `.`".into()),
        '{' | '}' => Some("frames list their slots after `with`; chains can be grouped with `(` and `)`".into()),
        '!' => Some("write `!=` or `not`".into()),
        '&' => Some("write `and`".into()),
        '|' => Some("write `or`".into()),
        '\'' => Some("strings use double quotes: \"...\"".into()),
        c if !c.is_ascii() && c.is_alphanumeric() => {
            Some(format!("names are ASCII; this is U+{:04X}, which may look like an ASCII letter", c as u32))
        }
        _ => None,
    }
}

fn check_nesting(tokens: &[Spanned<Token<'_>>]) -> Option<Diagnostic> {
    let mut depth = 0usize;
    for (t, span) in tokens {
        match t {
            Token::Ctrl('(' | '[') => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(
                        Diagnostic::error("E0004", "brackets nested too deeply", Span::from(*span))
                            .with_label(format!("this bracket is more than {MAX_NESTING} levels deep"))
                            .with_help("split the condition or term into simpler parts"),
                    );
                }
            }
            Token::Ctrl(')' | ']') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::token::Keyword;

    fn kinds(src: &str) -> Vec<Token<'_>> {
        lex(src).tokens.into_iter().map(|(t, _)| t).collect()
    }

    #[test]
    fn operators_and_their_alternative_spellings() {
        use Op::*;
        let ops: Vec<_> = kinds("== = != \\= < <= =< > >= ..")
            .into_iter()
            .map(|t| match t {
                Token::Op(o) => o,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(ops, vec![Eq, Eq, Ne, Ne, Lt, Le, Le, Gt, Ge, DotDot]);
    }

    #[test]
    fn numbers_ranges_and_signs() {
        assert_eq!(
            kinds("0 .. 1000 -2 0.5 +3"),
            vec![
                Token::Num(0.0),
                Token::Op(Op::DotDot),
                Token::Num(1000.0),
                Token::Num(-2.0),
                Token::Num(0.5),
                Token::Num(3.0)
            ]
        );
        assert_eq!(kinds("0..10"), vec![Token::Num(0.0), Token::Op(Op::DotDot), Token::Num(10.0)]);
    }

    #[test]
    fn words_comments_and_strings() {
        let lexed = lex("human ako object % a comment\n /* block */ GoalA \"a \\\"q\\\"\" if_needed");
        let toks: Vec<_> = lexed.tokens.into_iter().map(|(t, _)| t).collect();
        assert_eq!(
            toks,
            vec![
                Token::Atom("human"),
                Token::Kw(Keyword::Ako),
                Token::Atom("object"),
                Token::Var("GoalA"),
                Token::Str("a \\\"q\\\""),
                Token::Facet(super::super::token::FacetWord::IfNeeded)
            ]
        );
        assert_eq!(lexed.comments.len(), 2);
        assert!(lexed.errors.is_empty());
    }

    #[test]
    fn bad_characters_are_reported_and_skipped() {
        let lexed = lex("a # b");
        assert_eq!(lexed.errors.len(), 1);
        assert_eq!(lexed.tokens.len(), 2);
    }
}
