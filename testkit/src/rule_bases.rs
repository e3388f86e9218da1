//! Generated knowledge bases: rule sets of a given size for benchmarks and tests.

use splitmix::SplitMix64;

/// The source of a knowledge base whose slot `thing.goal` has about `rules` rules: exceptions
/// and alternatives over six enumerated and (with `numeric`) two numeric slots, as a
/// trainer's corrections would grow them.
pub fn generated_rule_base(rules: usize, numeric: bool, seed: u64) -> String {
    let mut rng = SplitMix64::new(seed);
    let mut s = String::from("thing ako object with\n");
    for k in 0..6 {
        s.push_str(&format!("    e{k}:\n        range [v0, v1, v2, v3]\n"));
    }
    s.push_str("    n0:\n        range number\n    n1:\n        range number\n");
    s.push_str("    goal:\n        range [g0, g1, g2, g3, g4, g5, g6, g7]\n        if_needed\n");
    s.push_str("            if true then g0 because c0\n");
    // Open chains as (indent); each new rule goes into a random open chain, or opens one
    // under the previous rule.
    let mut depth = 1usize;
    let mut first = true;
    for i in 1..rules {
        let test = |rng: &mut SplitMix64| {
            if numeric && rng.below_by_modulo(4) == 0 {
                let op = [">", "<=", ">=", "<"][rng.below_by_modulo(4) as usize];
                format!("this n{} {op} {}", rng.below_by_modulo(2), rng.below_by_modulo(20) as i64 - 10)
            } else {
                format!("this e{} == v{}", rng.below_by_modulo(6), rng.below_by_modulo(4))
            }
        };
        let cond = if rng.below_by_modulo(2) == 0 {
            test(&mut rng)
        } else {
            format!("{} and {}", test(&mut rng), test(&mut rng))
        };
        let indent = 12 + 4 * depth;
        if first {
            s.push_str(&format!("{:indent$}except\n", "", indent = indent));
            first = false;
        } else {
            s.push_str(&format!("{:indent$}else\n", "", indent = indent));
        }
        s.push_str(&format!(
            "{:indent$}if {cond} then g{} because c{i}\n",
            "",
            rng.below_by_modulo(8),
            indent = indent
        ));
        match rng.below_by_modulo(10) {
            0 if depth < 12 => {
                depth += 1;
                first = true;
            }
            1 if depth > 1 => depth -= 1,
            _ => {}
        }
    }
    s
}

/// A knowledge base whose slot `x.goal` is one chain of `n` rules.
pub fn long_chain(n: usize) -> String {
    let mut s = String::from(
        "x ako object with\n    v:\n        range number\n    goal:\n        range [none, hit]\n        if_needed\n            if true then none because c0\n                except\n",
    );
    for i in 0..n {
        if i > 0 {
            s.push_str("                else\n");
        }
        s.push_str(&format!("                if this v == {i} then hit because c{}\n", i + 1));
    }
    s
}
