//! The `frames!` procedural macro: FrameScript inside Rust source, parsed and checked by the
//! compiler's own front end when the crate builds, and turned into Rust types and decision
//! functions (see `framescript::rust`). Nothing is parsed at run time.
//!
//! ```ignore
//! framescript_macros::frames! {
//!     building ako object with
//!         fieryness:
//!             range [unburnt, burning]
//!         goal:
//!             range [none, douse]
//!             if_needed
//!                 if true then none because building0
//!                     except
//!                     if this fieryness == burning then douse because b1
//! }
//! framescript_macros::frames!(file = "rules/roads.fs");
//! ```
//!
//! Inline text goes through Rust's tokenizer first, which cannot carry two FrameScript
//! spellings: write `!=` for `\=`, and Rust comments (`//`, `/* */`) for `%` comments. Layout
//! is kept (the `else` rule reads columns), but a tab counts as one column there: indent with
//! spaces, or use `file = "..."`. The generated code derives serde's traits, so the calling
//! crate depends on `serde` with its `derive` feature.

use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use quote::{quote, quote_spanned};

#[proc_macro]
pub fn frames(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let input = TokenStream::from(input);
    match file_argument(&input) {
        Some(Ok((path, span))) => from_file(&path, span),
        Some(Err(e)) => e.to_compile_error(),
        None => inline(input),
    }
    .into()
}

/// `file = "path"`, when that is the whole input.
fn file_argument(input: &TokenStream) -> Option<syn::Result<(String, Span)>> {
    let tokens: Vec<TokenTree> = input.clone().into_iter().collect();
    match tokens.as_slice() {
        [TokenTree::Ident(i), TokenTree::Punct(p), TokenTree::Literal(_)] if i == "file" && p.as_char() == '=' => {
            Some(syn::parse2::<FileArgument>(input.clone()).map(|a| (a.path.value(), a.path.span())))
        }
        _ => None,
    }
}

struct FileArgument {
    path: syn::LitStr,
}

impl syn::parse::Parse for FileArgument {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<Self> {
        let _: syn::Ident = input.parse()?;
        let _: syn::Token![=] = input.parse()?;
        Ok(FileArgument { path: input.parse()? })
    }
}

/// The knowledge base in a file relative to the calling crate; errors quote the file, line and
/// column. The file is included as a constant so that cargo rebuilds when it changes.
fn from_file(path: &str, span: Span) -> TokenStream {
    let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let full = std::path::Path::new(&root).join(path);
    let text = match std::fs::read_to_string(&full) {
        Ok(t) => t,
        Err(e) => {
            let message = format!("cannot read `{}`: {e}", full.display());
            return quote_spanned!(span=> ::core::compile_error!(#message););
        }
    };
    let (_, checked) = framescript::check::check_source(&text);
    let lines = framescript::span::LineIndex::new(&text);
    let errors: Vec<TokenStream> = checked
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| {
            let (line, column) = lines.line_col(&text, d.span.start);
            let message = format!("{path}:{line}:{column}: {}", message(d));
            quote_spanned!(span=> ::core::compile_error!(#message);)
        })
        .collect();
    if !errors.is_empty() {
        return quote!(#(#errors)*);
    }
    let full = full.display().to_string();
    let tracked = quote!(
        const _: &str = ::core::include_str!(#full);
    );
    let place = |at: Option<framescript::span::Span>| match at {
        Some(at) => {
            let (line, column) = lines.line_col(&text, at.start);
            (span, format!("{path}:{line}:{column}: "))
        }
        None => (span, String::new()),
    };
    match generate(&checked.kb, place) {
        Ok(code) => quote!(#tracked #code),
        Err(e) => e,
    }
}

/// The message of a diagnostic with its help, for `compile_error!`.
fn message(d: &framescript::diagnostic::Diagnostic) -> String {
    let mut m = format!("[{}] {}", d.code, d.message);
    if let Some(h) = &d.help {
        m.push_str("\nhelp: ");
        m.push_str(h);
    }
    m
}

/// The generated code; where a rule has no Rust form yet, `place` says where it is.
fn generate(
    kb: &framescript::kb::KnowledgeBase,
    place: impl Fn(Option<framescript::span::Span>) -> (Span, String),
) -> Result<TokenStream, TokenStream> {
    let span = place(None).0;
    let code = framescript::rust::emit(kb).map_err(|e| {
        let (span, prefix) = place(e.1);
        let message = format!("{prefix}{e}");
        quote_spanned!(span=> ::core::compile_error!(#message);)
    })?;
    code.parse::<TokenStream>().map_err(|e| {
        let message = format!("internal error: the generated code does not tokenize: {e}");
        quote_spanned!(span=> ::core::compile_error!(#message);)
    })
}

/// Inline FrameScript: the tokens are laid out again at their lines and columns, so that the
/// text the compiler reads has the layout the author wrote; each diagnostic is reported at
/// the token it points into.
fn inline(input: TokenStream) -> TokenStream {
    let mut text = Text::default();
    text.stream(input);
    let (_, checked) = framescript::check::check_source(&text.out);
    let errors: Vec<TokenStream> = checked
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| {
            let span = text.span_at(d.span.start);
            let message = message(d);
            quote_spanned!(span=> ::core::compile_error!(#message);)
        })
        .collect();
    if !errors.is_empty() {
        return quote!(#(#errors)*);
    }
    let place = |at: Option<framescript::span::Span>| {
        (at.map_or_else(Span::call_site, |at| text.span_at(at.start)), String::new())
    };
    generate(&checked.kb, place).unwrap_or_else(|e| e)
}

/// The text rebuilt from tokens, with where each token went.
#[derive(Default)]
struct Text {
    out: String,
    line: usize,
    column: usize,
    /// (byte offset where a token starts in `out`, its span), in order.
    tokens: Vec<(usize, Span)>,
    first_line: Option<usize>,
}

impl Text {
    fn stream(&mut self, stream: TokenStream) {
        for tree in stream {
            match tree {
                TokenTree::Group(g) => {
                    let (open, close) = match g.delimiter() {
                        Delimiter::Parenthesis => ("(", ")"),
                        Delimiter::Bracket => ("[", "]"),
                        Delimiter::Brace => ("{", "}"),
                        Delimiter::None => ("", ""),
                    };
                    self.token(open, g.span_open());
                    self.stream(g.stream());
                    self.token(close, g.span_close());
                }
                TokenTree::Ident(i) => self.token(&i.to_string(), i.span()),
                TokenTree::Punct(p) => self.token(&p.as_char().to_string(), p.span()),
                TokenTree::Literal(l) => self.token(&l.to_string(), l.span()),
            }
        }
    }

    /// Places a token at its line and column (never before the text already written).
    fn token(&mut self, s: &str, span: Span) {
        if s.is_empty() {
            return;
        }
        let start = span.start();
        let first = *self.first_line.get_or_insert(start.line);
        let line = start.line.saturating_sub(first);
        if line > self.line {
            for _ in self.line..line {
                self.out.push('\n');
            }
            self.line = line;
            self.column = 0;
        }
        if start.column > self.column {
            self.out.extend(std::iter::repeat_n(' ', start.column - self.column));
            self.column = start.column;
        } else if self.column > 0 && !self.out.ends_with(|c: char| c.is_whitespace()) && start.column < self.column {
            // Positions are unknown (another macro made these tokens): keep tokens apart.
            self.out.push(' ');
            self.column += 1;
        }
        self.tokens.push((self.out.len(), span));
        self.out.push_str(s);
        self.column += s.chars().count();
        self.line += s.matches('\n').count();
    }

    /// The span of the token at (or the nearest before) a byte offset.
    fn span_at(&self, offset: usize) -> Span {
        let i = self.tokens.partition_point(|(start, _)| *start <= offset);
        self.tokens.get(i.saturating_sub(1)).map_or_else(Span::call_site, |(_, s)| *s)
    }
}
