//! Geometric nested dissection of the particle graph: the fill-reducing
//! ordering of the quasi-static solver.
//!
//! The lattice is a plane graph with known coordinates, so its separators
//! can be read off the geometry (George 1973): split the particles at the
//! median of the longer side of their bounding box, take as separator the
//! particles of one half that touch the other, order the two halves
//! recursively and the separator after them. On a regular 2D lattice this
//! gives the O(n log n) fill and O(n^1.5) work of nested dissection, which
//! AMD's greedy choice does not reach at these sizes.

/// Regions this small are numbered as they come (their fill is local).
const LEAF: usize = 8;

/// A nested-dissection ordering.
#[derive(Clone, Debug, PartialEq)]
pub struct Dissection {
    /// The nodes, first eliminated first.
    pub order: Vec<usize>,
    /// Node counts of the two halves of the first cut: `order` is the first
    /// half, then the second, then the separator between them (None when
    /// the graph was too small to cut).
    pub halves: Option<[usize; 2]>,
}

/// Elimination order of the nodes of a graph with coordinates `x`, `y` and
/// symmetric adjacency `(ptr, adj)` (compressed rows, no self loops).
pub fn nested_dissection(x: &[f64], y: &[f64], ptr: &[usize], adj: &[usize]) -> Dissection {
    let n = x.len();
    let mut halves = None;
    let mut order = Vec::with_capacity(n);
    // Region label of each node: nodes compare labels to find the cut.
    let mut label = vec![0u32; n];
    let mut next_label = 1u32;
    // Explicit stack of regions (no deep recursion on large lattices):
    // `Split` regions are dissected, `Emit` ones appended to the order.
    enum Task {
        Split(Vec<usize>),
        Emit(Vec<usize>),
    }
    let mut stack = vec![Task::Split((0..n).collect())];
    while let Some(task) = stack.pop() {
        let mut nodes = match task {
            Task::Emit(nodes) => {
                order.extend_from_slice(&nodes);
                continue;
            }
            Task::Split(nodes) if nodes.len() <= LEAF => {
                order.extend_from_slice(&nodes);
                continue;
            }
            Task::Split(nodes) => nodes,
        };
        let extent = |c: &[f64]| {
            nodes
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(c[v]), hi.max(c[v]))
                })
        };
        let (xlo, xhi) = extent(x);
        let (ylo, yhi) = extent(y);
        let coord = if xhi - xlo >= yhi - ylo { x } else { y };
        let mid = nodes.len() / 2;
        nodes.select_nth_unstable_by(mid, |&a, &b| coord[a].total_cmp(&coord[b]).then(a.cmp(&b)));
        let (low, high) = nodes.split_at(mid);
        let (low_label, high_label) = (next_label, next_label + 1);
        next_label += 2;
        for &v in low {
            label[v] = low_label;
        }
        for &v in high {
            label[v] = high_label;
        }
        // Separator: the high side's nodes with a neighbour on the low side.
        let (separator, rest): (Vec<usize>, Vec<usize>) = high.iter().partition(|&&v| {
            adj[ptr[v]..ptr[v + 1]]
                .iter()
                .any(|&w| label[w] == low_label)
        });
        let mut low = low.to_vec();
        let mut rest = rest;
        // Deterministic numbering inside each part.
        low.sort_unstable();
        rest.sort_unstable();
        let mut separator = separator;
        separator.sort_unstable();
        if halves.is_none() {
            halves = Some([low.len(), rest.len()]);
        }
        // Popped in reverse: low, then rest, then the separator.
        stack.push(Task::Emit(separator));
        stack.push(Task::Split(rest));
        stack.push(Task::Split(low));
    }
    Dissection { order, halves }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path 0-1-2-...-(n-1) along x.
    fn path(n: usize) -> (Vec<f64>, Vec<f64>, Vec<usize>, Vec<usize>) {
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let y = vec![0.0; n];
        let mut ptr = vec![0];
        let mut adj = Vec::new();
        for i in 0..n {
            if i > 0 {
                adj.push(i - 1);
            }
            if i + 1 < n {
                adj.push(i + 1);
            }
            ptr.push(adj.len());
        }
        (x, y, ptr, adj)
    }

    #[test]
    fn every_node_is_ordered_once() {
        let (x, y, ptr, adj) = path(1000);
        let mut order = nested_dissection(&x, &y, &ptr, &adj).order;
        order.sort_unstable();
        assert_eq!(order, (0..1000).collect::<Vec<_>>());
    }

    #[test]
    fn a_path_is_cut_at_its_middle_node_and_that_node_comes_last() {
        // 100 nodes: the low half is 0..50, the separator the high half's
        // node touching it, 50.
        let (x, y, ptr, adj) = path(100);
        let dissection = nested_dissection(&x, &y, &ptr, &adj);
        assert_eq!(dissection.halves, Some([50, 49]));
        let order = dissection.order;
        assert_eq!(*order.last().unwrap(), 50);
        // The two halves are eliminated before it, each contiguous.
        let position = |v: usize| order.iter().position(|&w| w == v).unwrap();
        assert!((0..50).all(|v| position(v) < 50));
        assert!((51..100).all(|v| (50..99).contains(&position(v))));
    }
}
