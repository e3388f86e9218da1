//! Cycles in a directed graph (inheritance, slots that feed each other), found without recursion.

/// One cycle: its nodes in order, each one's edge leading to the next; the last node's edge
/// `closing` (an index into its edge list) leads back to the first.
pub struct Cycle {
    pub nodes: Vec<usize>,
    pub closing: usize,
}

/// The back edges of a depth-first search over `edges` from each of `starts` in turn: each
/// closes one cycle, and removing them all leaves the graph without cycles.
pub fn cycles(edges: &[Vec<usize>], starts: impl IntoIterator<Item = usize>) -> Vec<Cycle> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    let mut mark = vec![Mark::New; edges.len()];
    let mut found = Vec::new();
    for start in starts {
        if mark[start] != Mark::New {
            continue;
        }
        // (node, index of the next edge to follow)
        let mut stack = vec![(start, 0usize)];
        mark[start] = Mark::Open;
        while let Some(&mut (n, ref mut next)) = stack.last_mut() {
            if *next >= edges[n].len() {
                mark[n] = Mark::Done;
                stack.pop();
                continue;
            }
            let i = *next;
            *next += 1;
            let m = edges[n][i];
            match mark[m] {
                Mark::New => {
                    mark[m] = Mark::Open;
                    stack.push((m, 0));
                }
                Mark::Open => {
                    let from = stack.iter().position(|(g, _)| *g == m).unwrap_or(0);
                    found.push(Cycle { nodes: stack[from..].iter().map(|(g, _)| *g).collect(), closing: i });
                }
                Mark::Done => {}
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_each_cycle_once() {
        // 0 -> 1 -> 2 -> 0, 2 -> 3, 3 -> 3
        let edges = vec![vec![1], vec![2], vec![0, 3], vec![3]];
        let cycles = super::cycles(&edges, 0..4);
        let found: Vec<(Vec<usize>, usize)> = cycles.into_iter().map(|c| (c.nodes, c.closing)).collect();
        assert_eq!(found, vec![(vec![0, 1, 2], 0), (vec![3], 0)]);
        assert!(super::cycles(&[vec![1], vec![]], 0..2).is_empty());
    }
}
