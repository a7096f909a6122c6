//! The search tree's open nodes: a node is a vector of binary bounds with its parent's bound; the open
//! set is a stack (depth first) that can turn into a heap ordered by bound (best first, deeper nodes
//! first among equal bounds).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub(crate) lo: Vec<f64>,
    pub(crate) hi: Vec<f64>,
    pub(crate) bound: f64,
    pub(crate) depth: u32,
    /// The branching that created this node: (slot, up, distance the slot's value was moved).
    pub(crate) branched: Option<(usize, bool, f64)>,
}

pub(crate) struct ByBound(Node);

impl PartialEq for ByBound {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for ByBound {}
impl PartialOrd for ByBound {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for ByBound {
    fn cmp(&self, other: &Self) -> Ordering {
        // max-heap: smaller bound first, then deeper first
        other
            .0
            .bound
            .total_cmp(&self.0.bound)
            .then(self.0.depth.cmp(&other.0.depth))
    }
}

/// The open nodes: a stack (depth first) or a heap (best bound).
pub(crate) struct Open {
    pub(crate) stack: Vec<Node>,
    pub(crate) heap: BinaryHeap<ByBound>,
    pub(crate) best_bound_mode: bool,
}

impl Open {
    pub(crate) fn push(&mut self, n: Node) {
        if self.best_bound_mode {
            self.heap.push(ByBound(n));
        } else {
            self.stack.push(n);
        }
    }
    pub(crate) fn pop(&mut self) -> Option<Node> {
        if self.best_bound_mode {
            self.heap.pop().map(|b| b.0)
        } else {
            self.stack.pop()
        }
    }
    /// The node [`Open::pop`] returns next, if any.
    pub(crate) fn peek(&self) -> Option<&Node> {
        if self.best_bound_mode {
            self.heap.peek().map(|b| &b.0)
        } else {
            self.stack.last()
        }
    }
    pub(crate) fn switch_to_best_bound(&mut self) {
        if !self.best_bound_mode {
            self.best_bound_mode = true;
            for n in self.stack.drain(..) {
                self.heap.push(ByBound(n));
            }
        }
    }
    pub(crate) fn min_bound(&self) -> f64 {
        self.stack
            .iter()
            .map(|n| n.bound)
            .chain(self.heap.iter().map(|b| b.0.bound))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Pushes the two children of `node` on binary slot `k`, whose relaxed value is `value`; the child
/// in the rounding direction is explored first in depth-first mode.
pub(crate) fn branch(open: &mut Open, node: &Node, k: usize, bound: f64, value: f64) {
    let f = value.clamp(0.0, 1.0);
    let mut down = node.clone();
    down.hi[k] = 0.0;
    down.bound = bound;
    down.depth += 1;
    down.branched = Some((k, false, f));
    let mut up = node.clone();
    up.lo[k] = 1.0;
    up.bound = bound;
    up.depth += 1;
    up.branched = Some((k, true, 1.0 - f));
    if f >= 0.5 {
        open.push(down);
        open.push(up);
    } else {
        open.push(up);
        open.push(down);
    }
}

/// Pushes one child of `node` per slot of the cover-row group `group` ([`super::cover`]): child `i`
/// fixes `group[i]` to 1 and `group[..i]` to 0. The first slot's child is explored first in depth-first
/// mode. Only that child records its branching for the pseudocosts: the others' bound gains also come
/// from the slots they fix to 0, so they would overstate the up gain of their slot.
pub(crate) fn branch_cover(open: &mut Open, node: &Node, group: &[usize], bound: f64, bx: &[f64]) {
    let mut children = Vec::with_capacity(group.len());
    for (i, &k) in group.iter().enumerate() {
        let mut c = node.clone();
        for &z in &group[..i] {
            c.hi[z] = 0.0;
        }
        c.lo[k] = 1.0;
        c.bound = bound;
        c.depth += 1;
        c.branched = (i == 0).then(|| (k, true, 1.0 - bx[k].clamp(0.0, 1.0)));
        children.push(c);
    }
    for c in children.into_iter().rev() {
        open.push(c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(bound: f64, depth: u32) -> Node {
        Node {
            lo: vec![0.0],
            hi: vec![1.0],
            bound,
            depth,
            branched: None,
        }
    }

    #[test]
    fn stack_then_heap() {
        let mut open = Open {
            stack: Vec::new(),
            heap: BinaryHeap::new(),
            best_bound_mode: false,
        };
        open.push(node(3.0, 1));
        open.push(node(1.0, 1));
        open.push(node(2.0, 2));
        assert_eq!(open.min_bound(), 1.0);
        assert_eq!(open.pop().unwrap().bound, 2.0); // last in, first out
        open.push(node(1.0, 5));
        open.switch_to_best_bound();
        let first = open.pop().unwrap();
        assert_eq!((first.bound, first.depth), (1.0, 5)); // smallest bound, deeper first
        assert_eq!(open.pop().unwrap().bound, 1.0);
        assert_eq!(open.pop().unwrap().bound, 3.0);
        assert!(open.pop().is_none());
    }

    #[test]
    fn cover_children_are_disjoint_and_complete() {
        let mut open = Open {
            stack: Vec::new(),
            heap: BinaryHeap::new(),
            best_bound_mode: false,
        };
        let parent = Node {
            lo: vec![0.0; 4],
            hi: vec![1.0; 4],
            bound: 0.5,
            depth: 0,
            branched: None,
        };
        branch_cover(&mut open, &parent, &[2, 0, 3], 0.7, &[0.3, 0.0, 0.6, 0.1]);
        let kids: Vec<Node> = std::iter::from_fn(|| open.pop()).collect();
        // explored in the group's order; child i sets group[i] = 1 and the earlier ones 0
        let fixed: Vec<(Vec<f64>, Vec<f64>)> = kids.iter().map(|n| (n.lo.clone(), n.hi.clone())).collect();
        assert_eq!(fixed[0], (vec![0.0, 0.0, 1.0, 0.0], vec![1.0; 4]));
        assert_eq!(fixed[1], (vec![1.0, 0.0, 0.0, 0.0], vec![1.0, 1.0, 0.0, 1.0]));
        assert_eq!(fixed[2], (vec![0.0, 0.0, 0.0, 1.0], vec![0.0, 1.0, 0.0, 1.0]));
        assert!(kids.iter().all(|n| n.bound == 0.7 && n.depth == 1));
        assert_eq!(kids[0].branched, Some((2, true, 0.4)));
        assert!(kids[1..].iter().all(|n| n.branched.is_none()));
        // every 0/1 point with one of slots 0, 2, 3 at 1 is in exactly one child
        for p in 0..16u32 {
            let x: Vec<f64> = (0..4).map(|k| f64::from((p >> k) & 1)).collect();
            let covered = x[0] + x[2] + x[3] >= 1.0;
            let n = kids
                .iter()
                .filter(|c| (0..4).all(|k| c.lo[k] <= x[k] && x[k] <= c.hi[k]))
                .count();
            assert_eq!(n, usize::from(covered), "{x:?}");
        }
    }

    #[test]
    fn children_fix_the_slot() {
        let mut open = Open {
            stack: Vec::new(),
            heap: BinaryHeap::new(),
            best_bound_mode: false,
        };
        branch(&mut open, &node(0.5, 0), 0, 0.7, 0.8);
        let first = open.pop().unwrap(); // rounding direction (up) first
        assert_eq!((first.lo[0], first.hi[0], first.bound), (1.0, 1.0, 0.7));
        let second = open.pop().unwrap();
        assert_eq!((second.lo[0], second.hi[0]), (0.0, 0.0));
        assert_eq!(second.branched.map(|b| b.1), Some(false));
    }
}
