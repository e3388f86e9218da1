//! Reads arbitrary bytes (as lossy UTF-8) as a PDDL domain and, split at a byte the input
//! chooses, as a problem, and grounds the two when both read without errors. None of it may
//! panic, and every diagnostic must point into the text it is of.

#![no_main]

use libfuzzer_sys::fuzz_target;
use pddl_planner::File;

fuzz_target!(|data: &[u8]| {
    // The first byte picks where the rest splits into a domain and a problem, so that the
    // fuzzer can grow either one; the whole input is tried as the domain as well.
    let Some((&split, rest)) = data.split_first() else { return };
    let at = if rest.is_empty() { 0 } else { split as usize * rest.len() / 255 };
    let (domain, problem) = rest.split_at(at.min(rest.len()));
    let whole = String::from_utf8_lossy(data);
    let domain = String::from_utf8_lossy(domain);
    let problem = String::from_utf8_lossy(problem);
    for (d, p) in [(&whole, &problem), (&domain, &problem)] {
        let read = pddl_planner::read(d, p);
        for (file, diagnostic) in &read.diagnostics {
            let len = match file {
                File::Domain => d.len(),
                File::Problem => p.len(),
            };
            for span in std::iter::once(diagnostic.span).chain(diagnostic.secondary.iter().map(|l| l.span)) {
                assert!(
                    span.start <= span.end && span.end <= len,
                    "{file:?} span {span:?} outside a text of {len} bytes: {}",
                    diagnostic.message
                );
            }
        }
        if let (Some(domain), Some(problem)) = (&read.domain, &read.problem) {
            // Grounding a checked domain and problem may fail with an error, never panic.
            let _ = pddl_planner::ground::ground(domain, problem);
        }
    }
});
