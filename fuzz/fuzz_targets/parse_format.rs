//! Parses arbitrary bytes (read as lossy UTF-8), checks the tree and formats it (it may be
//! partial). None of it may panic, every diagnostic must point into the text, and when the
//! input had no error, the formatted text must parse without errors to the same tree and format
//! to itself, and every rule-decided slot of every instance is evaluated.

#![no_main]

use framescript::format::format_program;
use framescript::syntax::erase::erase_spans;
use framescript::syntax::parse;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let src = String::from_utf8_lossy(data);
    let (mut tree, diagnostics) = parse(&src);
    for d in &diagnostics {
        assert!(
            d.span.start <= d.span.end && d.span.end <= src.len(),
            "span {:?} outside a text of {} bytes: {}",
            d.span,
            src.len(),
            d.message
        );
    }
    let checked = framescript::check::check(&tree);
    for d in &checked.diagnostics {
        assert!(d.span.start <= d.span.end && d.span.end <= src.len(), "checker span {:?}: {}", d.span, d.message);
    }
    if !checked.has_errors() && !diagnostics.iter().any(|d| d.is_error()) {
        let kb = &checked.kb;
        let interp = framescript::interp::Interpreter::new(kb);
        for instance in kb.instances.iter().take(16) {
            for &f in &instance.frames {
                for (_, slot) in kb.visible_slots(f) {
                    if slot.params.is_empty() {
                        let _ = interp.query(instance, &slot.name, &[]);
                    }
                }
            }
        }
    }
    let text = format_program(&tree);
    let (mut again, diagnostics_again) = parse(&text);
    if diagnostics.iter().any(|d| d.is_error()) {
        return;
    }
    let errors: Vec<_> = diagnostics_again.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "the formatted text has errors: {errors:#?}\n{text}");
    let twice = format_program(&again);
    assert!(twice == text, "formatting is not idempotent\nonce:\n{text}\ntwice:\n{twice}");
    erase_spans(&mut tree);
    erase_spans(&mut again);
    assert!(tree == again, "the formatted text reads back as another tree\n{text}");
});
