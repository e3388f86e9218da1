//! `fsc build` writes an object file and a header that a C program links against; its answers
//! are the interpreter's.

use framescript::check::check_source;
use framescript::interp::Interpreter;
use framescript::ir::MISSING;
use framescript::jit::Column;
use framescript_testkit::{instances, random_columns, SplitMix64};
use std::fmt::Write;
use std::path::Path;
use std::process::Command;

fn c_array(c: &Column) -> String {
    match c {
        Column::Codes(v) => format!("{{{}}}", v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")),
        Column::Numbers(v) => format!(
            "{{{}}}",
            v.iter()
                .map(|x| if x.is_nan() { "NAN".to_string() } else { format!("{x:?}") })
                .collect::<Vec<_>>()
                .join(",")
        ),
    }
}

fn check_file(name: &str, frame_name: &str, slot: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let source = root.join("tests/golden").join(name);
    let dir = std::env::temp_dir().join(format!("fsc-object-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (object, header) = (dir.join("rules.o"), dir.join("rules.h"));
    let status = Command::new(env!("CARGO_BIN_EXE_fsc"))
        .args(["build", source.to_str().unwrap(), "-o", object.to_str().unwrap(), "--header", header.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());

    let text = std::fs::read_to_string(&source).unwrap();
    let (_, checked) = check_source(&text);
    let kb = &checked.kb;
    let frame = kb.frame(frame_name).unwrap();
    let d = framescript::ir::lower(kb, frame, slot).unwrap();
    let rows = 1000;
    let columns = random_columns(&d, rows, &mut SplitMix64::new(7));
    let interp = Interpreter::new(kb);
    let expected: Vec<u8> = instances(&d, &columns, frame, 0..rows)
        .iter()
        .map(|i| match interp.value(i, slot) {
            Some(v) => d.outputs.iter().position(|o| *o == v.to_string()).unwrap() as u8,
            None => MISSING,
        })
        .collect();

    let (batch, one) = framescript::object::symbols(kb, &d);
    let mut c = String::from("#include <math.h>\n#include <stdio.h>\n#include \"rules.h\"\n");
    for (k, col) in columns.iter().enumerate() {
        let ty = if matches!(col, Column::Codes(_)) { "uint8_t" } else { "double" };
        let _ = writeln!(c, "static const {ty} col{k}[{rows}] = {};", c_array(col));
    }
    let _ = writeln!(c, "static const uint8_t expected[{rows}] = {};", c_array(&Column::Codes(expected)));
    let bases: Vec<String> = (0..columns.len()).map(|k| format!("col{k}")).collect();
    let _ = writeln!(
        c,
        "int main(void) {{
    const void *columns[] = {{{bases}{pad}}};
    static uint8_t out[{rows}];
    {batch}(columns, {rows}, out);
    int bad = 0;
    for (int i = 0; i < {rows}; i++) {{
        if (out[i] != expected[i]) {{ printf(\"batch row %d: %d, expected %d\\n\", i, out[i], expected[i]); bad++; }}
        if ({one}(columns, i) != expected[i]) {{ printf(\"row %d differs\\n\", i); bad++; }}
    }}
    printf(\"checked %d rows, %d wrong\\n\", {rows}, bad);
    return bad != 0;
}}",
        bases = bases.join(", "),
        pad = if bases.is_empty() { "0" } else { "" },
    );
    let program = dir.join("main.c");
    std::fs::write(&program, c).unwrap();
    let exe = dir.join("main");
    let out = Command::new("cc")
        .args([
            program.to_str().unwrap(),
            object.to_str().unwrap(),
            "-I",
            dir.to_str().unwrap(),
            "-o",
            exe.to_str().unwrap(),
            "-lm",
        ])
        .output()
        .expect("a C compiler (cc) is needed for this test");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = Command::new(&exe).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}");
    assert_eq!(stdout.trim(), format!("checked {rows} rows, 0 wrong"));
}

#[test]
fn buildings_link_into_c() {
    check_file("buildings.fs", "building", "goal");
}

#[test]
fn numeric_rules_link_into_c() {
    check_file("cylinder.fs", "cylinder", "size");
}

#[test]
fn roads_link_into_c() {
    check_file("roads.fs", "road", "goal");
}
