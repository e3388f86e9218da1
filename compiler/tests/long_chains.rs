//! A 100,000-rule else chain parses, checks, formats and evaluates on a small stack.

use framescript::check::check_source;
use framescript::interp::Interpreter;

fn chain(n: usize) -> String {
    let mut s = String::from("x ako object with\n    v:\n        range number\n    goal:\n        range [none, hit]\n        if_needed\n            if true then none because c0\n                except\n");
    for i in 0..n {
        if i > 0 {
            s.push_str("                else\n");
        }
        s.push_str(&format!("                if this v == {i} then hit because c{}\n", i + 1));
    }
    s.push_str(&format!("\nframe(last, [x], [v: {}]);\nframe(miss, [x], [v: -1]);\n", n - 1));
    s
}

#[test]
fn hundred_thousand_rules_on_a_small_stack() {
    std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(|| {
            let n = 100_000;
            let src = chain(n);
            let (program, checked) = check_source(&src);
            assert!(checked.diagnostics.is_empty(), "{:?}", &checked.diagnostics[..1]);
            let formatted = framescript::format::format_program(&program);
            assert!(formatted.lines().count() > 2 * n);
            let interp = Interpreter::new(&checked.kb);
            let last = checked.kb.instance("last").unwrap();
            let d = interp.query(last, "goal", &[]).unwrap();
            assert_eq!(d.value.unwrap().to_string(), "hit");
            let trace = d.trace.unwrap();
            assert_eq!(trace.tried.len(), n + 1);
            assert_eq!(trace.cornerstone.as_deref(), Some("c100000"));
            let miss = checked.kb.instance("miss").unwrap();
            let d = interp.query(miss, "goal", &[]).unwrap();
            assert_eq!(d.value.unwrap().to_string(), "none");
            assert_eq!(d.trace.unwrap().last().map(|s| s.held), Some(false));
        })
        .unwrap()
        .join()
        .unwrap();
}
