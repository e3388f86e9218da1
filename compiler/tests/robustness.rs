//! The parser and the formatter never panic, whatever the input: valid files and generated
//! programs, truncated, with bytes flipped (so possibly invalid UTF-8, read lossily), with tokens
//! swapped, deleted or duplicated, and with very deep nesting inserted. Every diagnostic points
//! into the text. And a 100,000-rule else chain goes through parse, format and parse again on a
//! 2 MiB stack, which proves that nothing recurses along `else` chains.
//!
//! Every input is checked on a thread with the default 2 MiB stack, as a test thread has.

use framescript::diagnostic::SourceFile;
use framescript::format::format_program;
use framescript::syntax::ast::{Chain, FacetKind, Item, Program};
use framescript::syntax::erase::erase_spans;
use framescript::syntax::parse;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;
use std::path::PathBuf;
use std::sync::OnceLock;

// ----------------------------------------------------------------------------------------------
// The check applied to every input

/// Parses `src`, formats the (possibly partial) tree, parses and formats that again; none of it
/// may panic, and every diagnostic span must lie within its text, on character boundaries.
/// Also renders a few diagnostics, which must not panic either.
fn check(src: &str) {
    let (program, diagnostics) = parse(src);
    spans_within(src, &diagnostics);
    let text = format_program(&program);
    let (again, diagnostics_again) = parse(&text);
    spans_within(&text, &diagnostics_again);
    let _ = format_program(&again);
    if src.len() <= 20_000 {
        let file = SourceFile::new("input.fs", src);
        for d in diagnostics.iter().take(3) {
            let _ = file.render(d, false);
        }
    }
}

fn spans_within(src: &str, diagnostics: &[framescript::diagnostic::Diagnostic]) {
    for d in diagnostics {
        let spans = std::iter::once(d.span).chain(d.secondary.iter().map(|l| l.span));
        for s in spans {
            assert!(
                s.start <= s.end && s.end <= src.len(),
                "span {s:?} of {:?} lies outside a text of {} bytes",
                d.message,
                src.len()
            );
            assert!(
                src.is_char_boundary(s.start) && src.is_char_boundary(s.end),
                "span {s:?} of {:?} splits a character",
                d.message
            );
        }
    }
}

/// Runs `f` on a fresh thread with the default 2 MiB stack.
fn on_default_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn a thread")
        .join()
        .unwrap_or_else(|e| std::panic::resume_unwind(e))
}

// ----------------------------------------------------------------------------------------------
// Seeds: the golden files

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/golden")
}

/// The valid FrameScript files `tests/golden/*.fs`, read once.
fn golden() -> &'static [(String, String)] {
    static GOLDEN: OnceLock<Vec<(String, String)>> = OnceLock::new();
    GOLDEN.get_or_init(|| {
        let mut files: Vec<(String, String)> = std::fs::read_dir(golden_dir())
            .expect("tests/golden exists")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "fs"))
            .map(|p| {
                let name = p.file_name().unwrap_or_default().to_string_lossy().into_owned();
                (name, std::fs::read_to_string(&p).expect("a readable golden file"))
            })
            .collect();
        files.sort();
        assert!(files.len() >= 5, "golden files: {:?}", files.iter().map(|f| &f.0).collect::<Vec<_>>());
        files
    })
}

#[test]
fn golden_files_are_valid_and_round_trip() {
    for (name, src) in golden() {
        let (mut tree, diagnostics) = parse(src);
        assert!(diagnostics.is_empty(), "{name}: {diagnostics:#?}");
        let text = format_program(&tree);
        let (mut again, diagnostics) = parse(&text);
        assert!(diagnostics.is_empty(), "{name} formatted: {diagnostics:#?}\n{text}");
        assert_eq!(format_program(&again), text, "{name}");
        erase_spans(&mut tree);
        erase_spans(&mut again);
        assert!(tree == again, "{name}: the formatted text reads back differently\n{text}");
    }
}

// ----------------------------------------------------------------------------------------------
// Generated programs, as text: comments and tabs between tokens, alternative spellings of the
// operators, `( ... )` groups after `except` (which makes the text independent of the layout
// rule, so that any white space is valid), trailing commas, optional `;` and `with`.

fn ws() -> impl Strategy<Value = &'static str> {
    prop::sample::select(
        &[" ", " ", " ", "\n", "\t", "\n\t  ", " % a comment\n", " /* block */ ", "\n/* two\n lines */\n"][..],
    )
}

/// `parts` joined by random white space.
fn spaced(parts: Vec<String>) -> impl Strategy<Value = String> {
    let n = parts.len();
    vec(ws(), n).prop_map(move |seps| {
        let mut s = String::new();
        for (p, w) in parts.iter().zip(seps) {
            if !s.is_empty() {
                s.push_str(w);
            }
            s.push_str(p);
        }
        s
    })
}

fn t_atom() -> impl Strategy<Value = String> {
    prop::sample::select(&["a", "b", "human", "goal", "none", "buried", "x_1", "elsewhere", "iff", "of_a"][..])
        .prop_map(str::to_string)
}

fn t_var() -> impl Strategy<Value = String> {
    prop::sample::select(&["X", "P", "GoalA", "_", "_tmp"][..]).prop_map(str::to_string)
}

fn t_number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1000i32..1000).prop_map(|i| i.to_string()),
        (0u32..1000, 0u32..100).prop_map(|(a, b)| format!("{a}.{b}")),
        (0u32..100).prop_map(|a| format!("+{a}")),
        (0u32..100, 0u32..10).prop_map(|(a, b)| format!("-{a}.{b}")),
    ]
}

fn t_string() -> impl Strategy<Value = String> {
    r#"([a-z %/*]|\\"|\\\\|\\n|\\t)*"#.prop_map(|s| format!("\"{s}\""))
}

fn t_term() -> BoxedStrategy<String> {
    let leaf = prop_oneof![t_atom(), t_var(), t_number(), t_string(), Just("true".to_string())];
    leaf.prop_recursive(3, 16, 3, |inner| {
        prop_oneof![
            (t_atom(), vec(inner.clone(), 0..3), any::<bool>()).prop_map(|(f, args, trailing)| {
                let comma = if trailing && !args.is_empty() { "," } else { "" };
                format!("{f}({}{comma})", args.join(", "))
            }),
            vec(inner, 0..3).prop_map(|items| format!("[{}]", items.join(" , "))),
        ]
    })
    .boxed()
}

fn t_operand(lhs: bool) -> BoxedStrategy<String> {
    let base = prop_oneof![
        t_atom().prop_map(|s| format!("this {s}")),
        (t_atom(), t_var()).prop_map(|(s, x)| format!("{s}({x})")),
        t_var(),
        t_atom(),
        t_number(),
    ];
    let base = if lhs { base.boxed() } else { prop_oneof![4 => base, 1 => Just("false".to_string())].boxed() };
    (vec(t_atom(), 0..3), base)
        .prop_map(|(slots, base)| slots.iter().map(|s| format!("{s} of ")).collect::<String>() + &base)
        .boxed()
}

fn t_cond() -> BoxedStrategy<String> {
    let op = prop::sample::select(&["==", "=", "!=", "\\=", "<", "<=", "=<", ">", ">="][..]);
    let leaf = prop_oneof![
        Just("true".to_string()),
        Just("false".to_string()),
        (t_operand(true), op, t_operand(false)).prop_map(|(l, op, r)| format!("{l} {op} {r}")),
        (t_operand(true), vec(t_term(), 0..3)).prop_map(|(o, set)| format!("{o} in [{}]", set.join(", "))),
        (t_operand(true), t_number(), t_number()).prop_map(|(o, lo, hi)| format!("{o} in {lo} .. {hi}")),
        (t_atom(), t_var()).prop_map(|(f, x)| format!("{f}({x})")),
    ];
    leaf.prop_recursive(4, 24, 3, |inner| {
        prop_oneof![
            vec(inner.clone(), 2..4).prop_map(|cs| cs.join(" and ")),
            vec(inner.clone(), 2..4).prop_map(|cs| cs.join(" or ")),
            inner.clone().prop_map(|c| format!("not {c}")),
            inner.clone().prop_map(|c| format!("( {c} )")),
            (t_atom(), t_var(), prop::option::of(inner)).prop_map(|(f, x, body)| match body {
                Some(b) => format!("exists {f}({x}) and {b}"),
                None => format!("exists {f}({x})"),
            }),
        ]
    })
    .boxed()
}

/// A chain whose except chains are always grouped: `except ( CHAIN )`.
fn t_chain(depth: u32) -> BoxedStrategy<String> {
    let except = if depth == 0 {
        Just(None).boxed()
    } else {
        prop_oneof![2 => Just(None), 1 => t_chain(depth - 1).prop_map(Some)].boxed()
    };
    let rule = (t_cond(), t_term(), prop::option::of(t_term()), except).prop_flat_map(|(c, concl, because, except)| {
        let mut parts = vec!["if".to_string(), c, "then".to_string(), concl];
        if let Some(b) = because {
            parts.push("because".into());
            parts.push(b);
        }
        if let Some(e) = except {
            parts.push("except".into());
            parts.push(format!("({e})"));
        }
        spaced(parts)
    });
    let short = (t_term(), prop::option::of(t_term())).prop_map(|(concl, because)| match because {
        Some(b) => format!("{concl} because {b}"),
        None => concl,
    });
    let tail = prop_oneof![2 => rule.clone(), 1 => short];
    (rule, vec(tail, 0..4))
        .prop_flat_map(|(first, rest)| {
            let mut parts = vec![first];
            for r in rest {
                parts.push("else".into());
                parts.push(r);
            }
            spaced(parts)
        })
        .boxed()
}

fn t_facet() -> BoxedStrategy<String> {
    let range = prop_oneof![
        vec(prop_oneof![t_atom(), Just("true".to_string())], 0..4).prop_map(|v| format!("[{}]", v.join(", "))),
        Just("number".to_string()),
        Just("integer".to_string()),
        (t_number(), t_number()).prop_map(|(lo, hi)| format!("{lo}..{hi}")),
        t_atom(),
    ];
    let daemon = prop::sample::select(&["if_new", "if_added", "if_replaced", "if_removed"][..]);
    prop_oneof![
        1 => range.prop_map(|r| format!("range {r}")),
        1 => t_term().prop_map(|t| format!("default {t}")),
        3 => (0u32..3).prop_flat_map(t_chain).prop_map(|c| format!("if_needed {c}")),
        1 => (0u32..3).prop_flat_map(t_chain).prop_map(|c| format!("if_needed ( {c} )")),
        1 => any::<bool>().prop_map(|b| format!("cache {b}")),
        1 => any::<bool>().prop_map(|b| format!("multivalued {b}")),
        1 => (daemon, t_term()).prop_map(|(d, t)| format!("{d} {t}")),
        1 => t_string().prop_map(|s| format!("help {s}")),
    ]
    .boxed()
}

fn t_slot() -> BoxedStrategy<String> {
    let params = vec((t_var(), t_atom()).prop_map(|(v, f)| format!("{v}: {f}")), 0..3).prop_map(|ps| {
        if ps.is_empty() {
            String::new()
        } else {
            format!("({})", ps.join(", "))
        }
    });
    (t_atom(), params, vec(t_facet(), 0..4), any::<bool>())
        .prop_flat_map(|(name, params, facets, semi)| {
            let mut parts = vec![format!("{name}{params}:")];
            parts.extend(facets);
            if semi {
                parts.push(";".into());
            }
            spaced(parts)
        })
        .boxed()
}

fn t_item() -> BoxedStrategy<String> {
    let parents = (vec(t_atom(), 1..3), any::<bool>()).prop_map(|(ps, bracketed)| {
        if bracketed {
            format!("[{}]", ps.join(", "))
        } else {
            ps.join(", ")
        }
    });
    let frame =
        (t_atom(), parents, vec(t_slot(), 0..3), any::<bool>()).prop_flat_map(|(name, parents, slots, semi)| {
            let mut parts = vec![name, "ako".into(), parents];
            if !slots.is_empty() {
                parts.push("with".into());
                parts.extend(slots);
            }
            if semi {
                parts.push(";".into());
            }
            spaced(parts)
        });
    let kind = prop::sample::select(&["frame", "case"][..]);
    let value = (prop_oneof![t_atom(), t_var()], t_term()).prop_map(|(k, v)| format!("{k}: {v}"));
    let instance = (kind, t_atom(), vec(t_atom(), 1..3), vec(value, 0..3))
        .prop_map(|(k, id, ps, vs)| format!("{k}({id}, [{}], [{}]);", ps.join(", "), vs.join(", ")));
    prop_oneof![2 => frame, 1 => instance].boxed()
}

fn t_program() -> BoxedStrategy<String> {
    vec(t_item(), 1..4).prop_flat_map(spaced).boxed()
}

/// Every comment of a tree, in the order the formatter prints them.
fn all_comments(p: &Program) -> Vec<String> {
    fn chain(c: &Chain, out: &mut Vec<String>) {
        for r in &c.rules {
            out.extend(r.comments.iter().cloned());
            if let Some(e) = &r.except {
                chain(e, out);
            }
        }
    }
    let mut out = Vec::new();
    for item in &p.items {
        match item {
            Item::Frame(f) => {
                out.extend(f.comments.iter().cloned());
                for slot in &f.slots {
                    out.extend(slot.comments.iter().cloned());
                    for facet in &slot.facets {
                        out.extend(facet.comments.iter().cloned());
                        if let FacetKind::IfNeeded(c) = &facet.kind {
                            chain(c, &mut out);
                        }
                    }
                }
            }
            Item::Instance(i) => out.extend(i.comments.iter().cloned()),
        }
    }
    out.extend(p.trailing_comments.iter().cloned());
    out
}

// ----------------------------------------------------------------------------------------------
// Mutations

/// Deep or long constructs to insert somewhere.
fn snippet(kind: usize) -> String {
    match kind % 14 {
        0 => "(".repeat(10_000),
        1 => "[".repeat(10_000),
        2 => "not ".repeat(10_000),
        3 => "a of ".repeat(10_000),
        4 => "except if true then x ".repeat(2000),
        5 => "\nexcept if true then x".repeat(2000),
        6 => "f(".repeat(200),
        7 => "else x\n".repeat(3000),
        8 => "if true then x\n".repeat(1000),
        // Kept well below the depth at which these overflow a 2 MiB stack today (see the
        // tests at the end of this file).
        9 => "exists f(X) and ".repeat(30),
        10 => {
            let mut c = "true".to_string();
            for _ in 0..6 {
                c = format!("({}{c})", "not ".repeat(64));
            }
            c
        }
        11 => "\"".to_string(),
        12 => "/*".to_string(),
        _ => "ako ".repeat(500),
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    TruncateBytes(Index),
    TruncateChars(Index),
    FlipByte(Index, u8),
    InsertByte(Index, u8),
    DeleteBytes(Index, usize),
    SwapTokens(Index, Index),
    DeleteToken(Index),
    DuplicateToken(Index),
    ReplaceToken(Index, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let word = prop::sample::select(
        &[
            "if",
            "then",
            "else",
            "except",
            "(",
            ")",
            "[",
            "]",
            ",",
            ":",
            ";",
            "..",
            "==",
            "not",
            "and",
            "or",
            "of",
            "this",
            "exists",
            "ako",
            "with",
            "frame(",
            "case(",
            "if_needed",
            "range",
            "\"",
            "%",
            "/*",
            "*/",
            "-",
            ".",
            "\t",
            "\n",
            "é",
            "\u{0}",
            "9999999999999999999999",
            "0.",
            "X",
            "_",
        ][..],
    );
    prop_oneof![
        2 => any::<Index>().prop_map(Mutation::TruncateBytes),
        2 => any::<Index>().prop_map(Mutation::TruncateChars),
        3 => (any::<Index>(), 1u8..=255).prop_map(|(i, m)| Mutation::FlipByte(i, m)),
        2 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Mutation::InsertByte(i, b)),
        1 => (any::<Index>(), 1usize..64).prop_map(|(i, n)| Mutation::DeleteBytes(i, n)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapTokens(a, b)),
        3 => any::<Index>().prop_map(Mutation::DeleteToken),
        3 => any::<Index>().prop_map(Mutation::DuplicateToken),
        3 => (any::<Index>(), word).prop_map(|(i, w)| Mutation::ReplaceToken(i, w)),
    ]
}

/// Byte ranges of rough tokens: runs of word characters, string literals, single other
/// non-space bytes.
fn tokens(bytes: &[u8]) -> Vec<std::ops::Range<usize>> {
    let word = |b: u8| b.is_ascii_alphanumeric() || b == b'_' || b == b'.';
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        let start = i;
        if b.is_ascii_whitespace() {
            i += 1;
            continue;
        } else if word(b) {
            while i < bytes.len() && word(bytes[i]) {
                i += 1;
            }
        } else if b == b'"' {
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' {
                i += 1 + usize::from(bytes[i] == b'\\');
            }
            i = (i + 1).min(bytes.len());
        } else {
            i += 1;
        }
        out.push(start..i);
    }
    out
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let toks = tokens(bytes);
    let at = |i: &Index, len: usize| if len == 0 { 0 } else { i.index(len) };
    match m {
        Mutation::TruncateBytes(i) => {
            let n = at(i, bytes.len() + 1);
            bytes.truncate(n);
        }
        Mutation::TruncateChars(i) => {
            let text = String::from_utf8_lossy(bytes).into_owned();
            let n = at(i, text.chars().count() + 1);
            *bytes = text.chars().take(n).collect::<String>().into_bytes();
        }
        Mutation::FlipByte(i, mask) if !bytes.is_empty() => {
            let n = at(i, bytes.len());
            bytes[n] ^= mask;
        }
        Mutation::FlipByte(..) => {}
        Mutation::InsertByte(i, b) => {
            let n = at(i, bytes.len() + 1);
            bytes.insert(n, *b);
        }
        Mutation::DeleteBytes(i, len) => {
            let n = at(i, bytes.len() + 1);
            let end = (n + len).min(bytes.len());
            bytes.drain(n..end);
        }
        Mutation::SwapTokens(a, b) if toks.len() >= 2 => {
            let (mut x, mut y) = (toks[at(a, toks.len())].clone(), toks[at(b, toks.len())].clone());
            if x.start > y.start {
                std::mem::swap(&mut x, &mut y);
            }
            if x.end <= y.start {
                let mut out = bytes[..x.start].to_vec();
                out.extend_from_slice(&bytes[y.clone()]);
                out.extend_from_slice(&bytes[x.end..y.start]);
                out.extend_from_slice(&bytes[x.clone()]);
                out.extend_from_slice(&bytes[y.end..]);
                *bytes = out;
            }
        }
        Mutation::DeleteToken(i) if !toks.is_empty() => {
            let r = toks[at(i, toks.len())].clone();
            bytes.drain(r);
        }
        Mutation::DuplicateToken(i) if !toks.is_empty() => {
            let r = toks[at(i, toks.len())].clone();
            let copy = bytes[r.clone()].to_vec();
            bytes.splice(r.end..r.end, [b" ".as_slice(), &copy, b" "].concat());
        }
        Mutation::ReplaceToken(i, w) if !toks.is_empty() => {
            let r = toks[at(i, toks.len())].clone();
            bytes.splice(r, w.bytes());
        }
        _ => {}
    }
}

/// Inserts `text` at a token boundary.
fn insert_at_boundary(bytes: &mut Vec<u8>, at: &Index, text: &str) {
    let toks = tokens(bytes);
    let pos = if toks.is_empty() { 0 } else { toks[at.index(toks.len())].start };
    bytes.splice(pos..pos, [b" ", text.as_bytes(), b" "].concat());
}

#[derive(Debug, Clone)]
enum Seed {
    Golden(Index),
    Generated(String),
}

fn seed() -> impl Strategy<Value = Seed> {
    prop_oneof![1 => any::<Index>().prop_map(Seed::Golden), 1 => t_program().prop_map(Seed::Generated)]
}

fn config(cases: u32) -> ProptestConfig {
    // Honour PROPTEST_CASES when it is set, to run longer.
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(cases);
    ProptestConfig { failure_persistence: None, ..ProptestConfig::with_cases(cases) }
}

proptest! {
    #![proptest_config(config(2000))]

    /// The text generator gives valid programs: no diagnostics, formatting is idempotent on them
    /// (with comments, groups and alternative spellings in the input), and keeps every comment.
    #[test]
    fn generated_texts_are_valid(src in t_program()) {
        let (tree, diagnostics) = parse(&src);
        prop_assert!(diagnostics.is_empty(), "{:#?}\n{}", diagnostics, src);
        let text = format_program(&tree);
        let (again, diagnostics) = parse(&text);
        prop_assert!(diagnostics.is_empty(), "{:#?}\nformatted:\n{}", diagnostics, text);
        let twice = format_program(&again);
        prop_assert!(twice == text, "not idempotent; formatted once:\n{}\ntwice:\n{}", text, twice);
        let (before, after) = (all_comments(&tree), all_comments(&again));
        prop_assert!(before == after, "comments lost or moved: {:?} became {:?}\n{}", before, after, text);
    }

    /// Mutated valid inputs: never a panic, spans always within the text.
    #[test]
    fn mutated_inputs_never_panic(seed in seed(), mutations in vec(mutation(), 1..5)) {
        let mut bytes = match &seed {
            Seed::Golden(i) => golden()[i.index(golden().len())].1.clone().into_bytes(),
            Seed::Generated(s) => s.clone().into_bytes(),
        };
        for m in &mutations {
            apply(&mut bytes, m);
        }
        check(&String::from_utf8_lossy(&bytes));
    }
}

proptest! {
    #![proptest_config(config(150))]

    /// Mutated inputs with one deep or long construct inserted at a random token boundary.
    #[test]
    fn deep_nesting_inserted_anywhere_never_panics(
        seed in seed(),
        kind in 0usize..14,
        at in any::<Index>(),
        mutations in vec(mutation(), 0..3),
    ) {
        let mut bytes = match &seed {
            Seed::Golden(i) => golden()[i.index(golden().len())].1.clone().into_bytes(),
            Seed::Generated(s) => s.clone().into_bytes(),
        };
        insert_at_boundary(&mut bytes, &at, &snippet(kind));
        for m in &mutations {
            apply(&mut bytes, m);
        }
        let src = String::from_utf8_lossy(&bytes).into_owned();
        on_default_stack(move || check(&src));
    }
}

/// Every deep construct in the places where the grammar lets it go deepest.
#[test]
fn deep_nesting_in_every_position_never_panics() {
    let contexts = [
        "h ako o with s: if_needed if {} true then x\n",
        "h ako o with s: if_needed if {} this s == a then x\n",
        "h ako o with s: if_needed if true then x {}\n",
        "h ako o with s: default {}\n",
        "frame(i, [h], [s: {}]);\n",
    ];
    for kind in 0..14 {
        for context in contexts {
            let src = context.replace("{}", &snippet(kind));
            on_default_stack(move || check(&src));
        }
    }
}

/// The limits hold without a diagnostic up to the limit, and with one beyond it.
#[test]
fn nesting_limits_are_reported_not_crashed_on() {
    let cases = [
        (format!("h ako o with s: if_needed if {}true then x", "not ".repeat(64)), false),
        (format!("h ako o with s: if_needed if {}true then x", "not ".repeat(10_000)), true),
        (format!("h ako o with s: if_needed if {}this s == a then x", "a of ".repeat(64)), false),
        (format!("h ako o with s: if_needed if {}this s == a then x", "a of ".repeat(10_000)), true),
        (format!("h ako o with s: if_needed if {}true{} then x", "(".repeat(64), ")".repeat(64)), false),
        (format!("h ako o with s: if_needed if {}true then x", "(".repeat(10_000)), true),
        (format!("h ako o with s: if_needed if true then x {}", "except if true then x ".repeat(2000)), true),
        // 64 and then 60 `not` in brackets: 125 levels, within the limit of 128, no diagnostic;
        // the formatter must keep it valid (a run of 124 `not` would be refused).
        (format!("h ako o with s: if_needed if ({}({}true)) then x", "not ".repeat(64), "not ".repeat(60)), false),
        // 6 levels of 64 `not` each: deeper than any condition may be.
        (
            {
                let mut c = "true".to_string();
                for _ in 0..6 {
                    c = format!("({}{c})", "not ".repeat(64));
                }
                format!("h ako o with s: if_needed if {c} then x")
            },
            true,
        ),
    ];
    for (src, refused) in cases {
        on_default_stack(move || {
            let (tree, diagnostics) = parse(&src);
            assert_eq!(!diagnostics.is_empty(), refused, "{:?}", diagnostics.first());
            check(&src);
            if !refused {
                let text = format_program(&tree);
                let (again, diagnostics) = parse(&text);
                assert!(diagnostics.is_empty(), "{:?}", diagnostics.first());
                assert_eq!(format_program(&again), text);
            }
        });
    }
}

// ----------------------------------------------------------------------------------------------
// A 100,000-rule else chain

#[test]
fn hundred_thousand_rule_else_chain_on_a_default_stack() {
    on_default_stack(|| {
        const N: usize = 100_000;
        let mut src = String::from("h ako object with\n    x:\n        if_needed\n");
        for i in 0..N {
            if i > 0 {
                src.push_str("            else\n");
            }
            src.push_str(&format!("            if this x == v{i} then c because k{i}\n"));
        }
        let (mut tree, diagnostics) = parse(&src);
        assert!(diagnostics.is_empty(), "{:?}", &diagnostics[..diagnostics.len().min(3)]);
        let rules = match &tree.items[..] {
            [Item::Frame(f)] => match &f.slots[0].facets[0].kind {
                FacetKind::IfNeeded(chain) => chain.rules.len(),
                other => panic!("{other:?}"),
            },
            _ => panic!("one frame expected"),
        };
        assert_eq!(rules, N);
        let text = format_program(&tree);
        // The text is in the canonical layout already.
        assert!(text == src, "formatting changed the text");
        let (mut again, diagnostics) = parse(&text);
        assert!(diagnostics.is_empty());
        erase_spans(&mut tree);
        erase_spans(&mut again);
        assert!(tree == again, "the formatted chain reads back differently");
        // Dropped here, on the small stack, too.
        drop::<Program>(tree);
    });
}

// ----------------------------------------------------------------------------------------------
// Inputs that once overflowed the stack: conditions deeper than brackets alone allow. They are
// refused with a diagnostic, on a default 2 MiB stack.

fn refused_as_too_deep(src: String) {
    on_default_stack(move || {
        let (_, diagnostics) = parse(&src);
        assert!(
            diagnostics.iter().any(|d| d.message.starts_with("condition nested too deeply")),
            "{:?}",
            diagnostics.first()
        );
        check(&src);
    });
}

/// `exists F(X) and BODY` nests without brackets.
#[test]
fn long_exists_chains_are_refused() {
    refused_as_too_deep(format!("h ako o with s: if_needed if {}true then x\n", "exists f(X) and ".repeat(3000)));
}

/// `exists` and parentheses together, up to the bracket limit: deep, but within the limits, so
/// it parses without a syntax error (the checker then objects to the rebound variable).
#[test]
fn exists_with_parentheses_up_to_the_bracket_limit_parses() {
    let src = format!("h ako o with s: if_needed if {}true{} then x\n", "exists f(X) and (".repeat(63), ")".repeat(63));
    on_default_stack(move || {
        let (_, diagnostics) = parse(&src);
        assert!(diagnostics.is_empty(), "{:?}", diagnostics.first());
        check(&src);
    });
}

/// 25 bracketed levels of 64 `not` each: 1600 levels, though no single run is too long.
#[test]
fn nested_runs_of_not_are_refused_when_too_deep() {
    let mut c = "true".to_string();
    for _ in 0..25 {
        c = format!("({}{c})", "not ".repeat(64));
    }
    refused_as_too_deep(format!("h ako o with s: if_needed if {c} then x\n"));
}
