//! Slots decided by rules may feed other rules; a cycle of such slots is an error.

use super::checker::Checker;
use crate::diagnostic::Diagnostic;
use crate::kb::FrameId;

impl Checker<'_> {
    pub(crate) fn check_dependencies(&mut self) {
        // Nodes: slots with an `if_needed`, as (declaring frame, slot index).
        let mut nodes: Vec<(FrameId, usize)> = Vec::new();
        for (f, frame) in self.kb.frames.iter().enumerate() {
            for (i, s) in frame.slots.iter().enumerate() {
                if s.rule.is_some() {
                    nodes.push((f, i));
                }
            }
        }
        let index = |f: FrameId, name: &str, kb: &crate::kb::KnowledgeBase| {
            nodes.iter().position(|&(nf, i)| nf == f && kb.frames[nf].slots[i].name == name)
        };
        let edges: Vec<Vec<usize>> = nodes
            .iter()
            .map(|&(f, i)| {
                let rule = self.kb.frames[f].slots[i].rule.as_ref().expect("nodes have rules");
                rule.reads.iter().filter_map(|r| index(r.frame, &r.slot, &self.kb)).collect()
            })
            .collect();
        let found = super::graph::cycles(&edges, 0..nodes.len());
        for cycle in found.into_iter().map(|c| c.nodes) {
            let name = |n: usize| {
                let (f, i) = nodes[n];
                format!("{}.{}", self.kb.frames[f].name, self.kb.frames[f].slots[i].name)
            };
            let mut path: Vec<String> = cycle.iter().map(|&n| name(n)).collect();
            path.push(name(cycle[0]));
            let (f, i) = nodes[cycle[0]];
            let span = self.kb.frames[f].slots[i].span;
            let mut d = Diagnostic::error(
                "E0240",
                format!("slots decided by rules depend on each other in a cycle: {}", path.join(" -> ")),
                span,
            )
            .with_label("deciding this slot needs its own value")
            .with_help("break the cycle: one of these slots must not read the next one in its `if_needed` rules");
            for &n in &cycle[1..] {
                let (g, j) = nodes[n];
                d = d.with_secondary(self.kb.frames[g].slots[j].span, "part of the cycle");
            }
            self.report(d);
        }
    }
}
