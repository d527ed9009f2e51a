//! Exact, mergeable per-pixel sums: Σx and Σx² of every sample value, formed by pairwise
//! summation over one fixed binary tree of sample indices, so that a render split into any
//! sample ranges and merged gives the same bits as the render done in one go.
//!
//! The tree: a *node* `(level L, index j)` covers the samples `[j·2^L, (j+1)·2^L)`; a leaf
//! (level 0) is one sample, and a node's sum is the sum of its two children's,
//! `v(L, j) = v(L−1, 2j) + v(L−1, 2j+1)`. Floating-point addition is commutative but not
//! associative, so a sum is fixed by its tree, not by the set of samples; every sum here is a
//! node of this one tree. A range of samples `[a, b)` is held as its *decomposition*: the
//! maximal nodes inside it, left to right (at most two per level). Pushing nodes in sample order
//! onto a stack and joining the top two whenever they are siblings (a binary counter) turns the
//! decomposition of `[a, m)` and the next node into the decomposition of the longer range, and
//! the joined values are the tree's by construction. So the per-pixel render loop (pushing one
//! sample at a time), continuing a film, and merging parts rendered elsewhere all build the
//! same nodes with the same bits, and the total of a render of `[0, N)` — the left fold of its
//! decomposition, the nodes of the binary digits of `N` — does not depend on how `[0, N)` was
//! split. The block size is one sample: every split is aligned, none is refused or rounded.
//!
//! Values per sample: linear sRGB of the total and, for a layered film, of the `direct`,
//! `single` and `multiple` layers, each as `(x_R, x_G, x_B, x_R², x_G², x_B²)` — 6 or 24 `f64`.
//! The variance comes from `Σx² − (Σx)²/n` (clamped at 0): it loses relative precision where a
//! pixel's spread is tiny next to its mean (a uniformly lit pixel), harmless for a standard error
//! written as `f32`.

/// Values per pixel sample without layers (Σx and Σx² of R, G, B).
pub const VALUES_TOTAL: usize = 6;
/// Values per pixel sample with the three layers.
pub const VALUES_LAYERED: usize = 24;

/// A node of the summation tree: samples `[index·2^level, (index+1)·2^level)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Node {
    pub level: u32,
    pub index: u64,
}

impl Node {
    /// The leaf of one sample.
    pub fn leaf(sample: u64) -> Node {
        Node {
            level: 0,
            index: sample,
        }
    }

    /// The node covering exactly `[first, end)`, if that range is one (dyadic: its length a
    /// power of two and `first` a multiple of it).
    pub fn covering(first: u64, end: u64) -> Option<Node> {
        let len = end.checked_sub(first)?;
        (len.is_power_of_two() && first.is_multiple_of(len)).then(|| Node {
            level: len.trailing_zeros(),
            index: first / len,
        })
    }

    /// First sample index.
    pub fn first(&self) -> u64 {
        self.index << self.level
    }

    /// One past the last sample index.
    pub fn end(&self) -> u64 {
        (self.index + 1) << self.level
    }

    /// Number of samples.
    pub fn len(&self) -> u64 {
        1 << self.level
    }

    /// Always false: a node holds at least one sample.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether `self` is the right child whose left sibling is `left`.
    fn is_right_sibling_of(&self, left: &Node) -> bool {
        self.level == left.level && self.index % 2 == 1 && left.index + 1 == self.index
    }
}

/// The maximal nodes inside `[first, end)`, left to right (empty for an empty range).
pub fn decomposition(first: u64, end: u64) -> Vec<Node> {
    let mut out = Vec::new();
    let mut p = first;
    while p < end {
        // The largest power of two that divides p (any, for p = 0) and still fits before `end`.
        let mut level = if p == 0 { 63 } else { p.trailing_zeros() };
        while level > 0 && (end - p) >> level == 0 {
            level -= 1;
        }
        out.push(Node {
            level,
            index: p >> level,
        });
        p += 1 << level;
    }
    out
}

/// Pushes `node` onto a decomposition `nodes` (whose last node ends where `node` begins, or
/// which is empty) and joins siblings: the structure-only half of [`SumStack::push`].
pub fn push_node(nodes: &mut Vec<Node>, node: Node) {
    nodes.push(node);
    while let [.., left, right] = nodes.as_slice() {
        if !right.is_right_sibling_of(left) {
            break;
        }
        let parent = Node {
            level: left.level + 1,
            index: left.index / 2,
        };
        nodes.pop();
        *nodes.last_mut().expect("a left sibling") = parent;
    }
}

/// One pixel's decomposition with its values: `k` values per node, node after node.
#[derive(Clone, Debug, Default)]
pub struct SumStack {
    pub nodes: Vec<Node>,
    pub values: Vec<f64>,
    k: usize,
}

impl SumStack {
    /// An empty stack of `k` values per node.
    pub fn new(k: usize) -> Self {
        SumStack {
            nodes: Vec::with_capacity(128),
            values: Vec::with_capacity(128 * k),
            k,
        }
    }

    /// Replaces the contents by `nodes` with their `values` (`k` per node).
    pub fn load(&mut self, nodes: &[Node], values: &[f64]) {
        debug_assert_eq!(values.len(), nodes.len() * self.k);
        self.nodes.clear();
        self.nodes.extend_from_slice(nodes);
        self.values.clear();
        self.values.extend_from_slice(values);
    }

    /// Pushes a node (its `k` values) that starts where the stack ends, and joins siblings:
    /// the parent's values are the left child's plus the right child's.
    #[inline]
    pub fn push(&mut self, node: Node, values: &[f64]) {
        debug_assert_eq!(values.len(), self.k);
        debug_assert!(
            self.nodes.last().is_none_or(|l| l.end() <= node.first()),
            "nodes pushed out of order"
        );
        self.nodes.push(node);
        self.values.extend_from_slice(values);
        while let [.., left, right] = self.nodes.as_slice() {
            if !right.is_right_sibling_of(left) {
                break;
            }
            let parent = Node {
                level: left.level + 1,
                index: left.index / 2,
            };
            let n = self.values.len();
            let (lo, hi) = self.values[n - 2 * self.k..].split_at_mut(self.k);
            for (l, r) in lo.iter_mut().zip(hi.iter()) {
                *l += *r;
            }
            self.values.truncate(n - self.k);
            self.nodes.pop();
            *self.nodes.last_mut().expect("a left sibling") = parent;
        }
    }
}

/// The left fold of a decomposition's values (`k` per node): `((v₀ + v₁) + v₂) + …`, written
/// into `out` (zeros for no node).
pub fn fold(values: &[f64], k: usize, out: &mut [f64]) {
    out[..k].fill(0.0);
    let mut chunks = values.chunks_exact(k);
    if let Some(first) = chunks.next() {
        out[..k].copy_from_slice(first);
    }
    for c in chunks {
        for (o, v) in out.iter_mut().zip(c) {
            *o += *v;
        }
    }
}

/// The sums of a whole image: one decomposition shared by every pixel (each pixel gets every
/// sample), and its values, pixel after pixel (`nodes.len() · k` per pixel).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleSums {
    pub nodes: Vec<Node>,
    pub values: Vec<f64>,
    /// Values per node and pixel ([`VALUES_TOTAL`] or [`VALUES_LAYERED`]).
    pub k: usize,
}

impl SampleSums {
    /// No samples yet, `k` values per sample.
    pub fn new(k: usize) -> Self {
        SampleSums {
            nodes: Vec::new(),
            values: Vec::new(),
            k,
        }
    }

    /// Number of samples per pixel.
    pub fn samples(&self) -> u64 {
        self.nodes.iter().map(Node::len).sum()
    }

    /// The sample ranges covered, joined where contiguous, in order.
    pub fn ranges(&self) -> Vec<(u64, u64)> {
        let mut out: Vec<(u64, u64)> = Vec::new();
        for n in &self.nodes {
            match out.last_mut() {
                Some(last) if last.1 == n.first() => last.1 = n.end(),
                _ => out.push((n.first(), n.end())),
            }
        }
        out
    }

    /// One past the last sample covered (`None` when empty).
    pub fn end(&self) -> Option<u64> {
        self.nodes.last().map(Node::end)
    }

    /// The values of pixel `i`.
    pub fn pixel(&self, i: usize) -> &[f64] {
        let stride = self.nodes.len() * self.k;
        &self.values[i * stride..(i + 1) * stride]
    }

    /// The union of disjoint `parts` of one image (`pixels` pixels, the same `k`): their nodes in
    /// sample order, siblings joined — the same bits as rendering the union in one go. Parts
    /// must not overlap (checked by the caller, which can name the files).
    pub fn union(parts: &[&SampleSums], pixels: usize) -> SampleSums {
        use rayon::prelude::*;
        let k = parts.first().map_or(VALUES_TOTAL, |p| p.k);
        assert!(parts.iter().all(|p| p.k == k), "parts with different values per sample");
        // Every node of every part, in sample order.
        let mut order: Vec<(usize, usize)> = parts
            .iter()
            .enumerate()
            .flat_map(|(p, s)| (0..s.nodes.len()).map(move |n| (p, n)))
            .collect();
        order.sort_by_key(|&(p, n)| parts[p].nodes[n].first());
        let mut nodes = Vec::new();
        for &(p, n) in &order {
            push_node(&mut nodes, parts[p].nodes[n]);
        }
        let stride = nodes.len() * k;
        let mut values = vec![0.0; pixels * stride];
        values.par_chunks_mut(stride.max(1)).enumerate().for_each_init(
            || SumStack::new(k),
            |stack, (i, out)| {
                stack.load(&[], &[]);
                for &(p, n) in &order {
                    let v = &parts[p].pixel(i)[n * k..(n + 1) * k];
                    stack.push(parts[p].nodes[n], v);
                }
                debug_assert_eq!(stack.nodes, nodes);
                out.copy_from_slice(&stack.values);
            },
        );
        SampleSums { nodes, values, k }
    }
}

/// The sample ranges of a render's passes: `[0, 1)`, `[1, 2)`, `[2, 4)`, … doubling up to
/// `g`, the largest power of two ≤ spp/8, then steps of `g` (the last one cut at `spp`). Each
/// pass is one node of the summation tree (aligned, a power of two long), so passes cost
/// nothing in exactness (the render loop runs them), the first images come quickly, and an interrupted render has at most
/// about an eighth of its time to lose.
pub fn pass_ranges(spp: u32) -> Vec<(u32, u32)> {
    let g = 1u32 << (31 - (spp / 8).max(1).leading_zeros());
    let mut out = Vec::new();
    let mut b = 0u32;
    while b < spp {
        let len = if b == 0 { 1 } else { b.min(g) };
        let e = b.saturating_add(len).min(spp);
        out.push((b, e));
        b = e;
    }
    out
}

/// The most tree nodes a pixel holds at once while a render of `spp` samples runs in the passes
/// of [`pass_ranges`]: the film's nodes before a pass and after it are both alive while the
/// pass runs.
pub fn peak_pass_nodes(spp: u32) -> u64 {
    pass_ranges(spp)
        .iter()
        .map(|&(a, b)| (decomposition(0, a as u64).len() + decomposition(0, b as u64).len()) as u64)
        .max()
        .unwrap_or(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample value with bits that make rounding visible: every regrouping of a sum of these
    /// changes its last bits.
    fn value(s: u64) -> f64 {
        let x = (s.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11) as f64 / (1u64 << 53) as f64;
        0.1 + x * x * 1e3
    }

    /// The stack's nodes and values after pushing the samples of `[first, end)` one by one.
    fn stack_of(first: u64, end: u64) -> SumStack {
        let mut s = SumStack::new(1);
        for i in first..end {
            s.push(Node::leaf(i), &[value(i)]);
        }
        s
    }

    fn total(s: &SumStack) -> f64 {
        let mut out = [0.0];
        fold(&s.values, 1, &mut out);
        out[0]
    }

    #[test]
    fn decompositions_are_maximal_and_match_the_stack() {
        for (a, b) in [
            (0, 1),
            (0, 64),
            (0, 1000),
            (1, 8),
            (3, 29),
            (250, 500),
            (736, 1000),
            (5, 5),
        ] {
            let d = decomposition(a, b);
            assert_eq!(d, stack_of(a, b).nodes, "[{a}, {b})");
            assert_eq!(d.iter().map(Node::len).sum::<u64>(), b - a);
            for w in d.windows(2) {
                assert_eq!(w[0].end(), w[1].first());
                // Maximal: no two neighbours are siblings.
                assert!(!w[1].is_right_sibling_of(&w[0]));
            }
            for n in &d {
                assert_eq!(Node::covering(n.first(), n.end()), Some(*n));
            }
        }
        assert_eq!(decomposition(0, 1000).len(), 1000u64.count_ones() as usize);
        assert_eq!(Node::covering(2, 6), None);
        assert_eq!(Node::covering(4, 8), Some(Node { level: 2, index: 1 }));
    }

    /// Any split of `[0, n)` into ranges, merged, gives the one-go bits; a plain left fold of
    /// the parts' totals (what a merge of per-part sums would do) does not, so the check has
    /// power with these values.
    #[test]
    fn any_split_merges_to_the_same_bits() {
        let n = 1000;
        let whole = stack_of(0, n);
        let splits: [&[u64]; 5] = [
            &[500],
            &[7, 64, 65, 999],
            &[1, 2, 3],
            &[250, 500, 750],
            &[333, 334, 900],
        ];
        let mut naive_differs = false;
        for cuts in splits {
            let mut bounds = vec![0];
            bounds.extend_from_slice(cuts);
            bounds.push(n);
            let parts: Vec<SampleSums> = bounds
                .windows(2)
                .map(|w| {
                    let s = stack_of(w[0], w[1]);
                    SampleSums {
                        nodes: s.nodes,
                        values: s.values,
                        k: 1,
                    }
                })
                .collect();
            // Given in any order: reversed here.
            let refs: Vec<&SampleSums> = parts.iter().rev().collect();
            let merged = SampleSums::union(&refs, 1);
            assert_eq!(merged.nodes, whole.nodes, "{cuts:?}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&merged.values), bits(&whole.values), "{cuts:?}");
            let naive = parts.iter().fold(0.0, |acc, p| {
                let mut t = [0.0];
                fold(&p.values, 1, &mut t);
                acc + t[0]
            });
            naive_differs |= naive.to_bits() != total(&whole).to_bits();
        }
        assert!(naive_differs, "the test values do not expose regrouping");
        // And the sequential sum differs from the pairwise one: the tree is what fixes the bits.
        let sequential = (0..n).fold(0.0, |acc, i| acc + value(i));
        assert_ne!(sequential.to_bits(), total(&whole).to_bits());
        assert!((sequential - total(&whole)).abs() < 1e-9 * sequential);
    }

    /// A merged prefix is a render of that prefix: parts `[0, 16)` and `[16, 48)` equal `[0, 48)`.
    #[test]
    fn a_merged_prefix_equals_the_shorter_render() {
        let (a, b) = (stack_of(0, 16), stack_of(16, 48));
        let sums = |s: SumStack| SampleSums {
            nodes: s.nodes,
            values: s.values,
            k: 1,
        };
        let m = SampleSums::union(&[&sums(a), &sums(b)], 1);
        assert_eq!(m.values, stack_of(0, 48).values);
        assert_eq!(m.ranges(), vec![(0, 48)]);
        assert_eq!(m.samples(), 48);
    }

    #[test]
    fn passes_cover_the_samples_in_single_tree_nodes() {
        for spp in [1u32, 2, 3, 7, 8, 9, 64, 100, 256, 1000, 1 << 20, (1 << 24) - 1, 1 << 24] {
            let p = pass_ranges(spp);
            assert_eq!(p[0], (0, 1), "{spp}: the first pass is one sample");
            assert_eq!(p.last().unwrap().1, spp);
            for w in p.windows(2) {
                assert_eq!(w[0].1, w[1].0, "{spp}: passes are contiguous");
            }
            // Every pass but a last cut one is exactly one node; a cut one is few.
            for &(a, b) in &p[..p.len() - 1] {
                assert_eq!(decomposition(a as u64, b as u64).len(), 1, "{spp}: pass {a}..{b}");
            }
            // Doubling to g = 2^⌊log2(spp/8)⌋ (so 8g ≤ spp < 16g), then fewer than 16 steps of g.
            let g = (spp / 8).max(1).ilog2();
            assert!(p.len() as u32 <= g + 1 + 16, "{spp}: {} passes", p.len());
            assert!(peak_pass_nodes(spp) <= 2 * 32, "{spp}");
        }
        // Few nodes at a time: the film's memory estimate counts this.
        // 256 spp: during the pass 192..224, the nodes of 0..192 (2) and of 0..224 (3).
        assert_eq!(peak_pass_nodes(256), 5);
    }
}
