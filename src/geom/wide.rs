//! Wide trees for nearest-first searches (the kd-tree's points, the BVH's triangles): a binary
//! tree built by median splits is searched as nodes of eight children, three of its levels
//! collapsed into one, with the children's boxes stored by coordinate, so that a node's eight
//! box distances are one or two vector operations and a query walks a third as many nodes.
//! The walk enters children nearest box first, from an explicit stack, while their boxes are
//! nearer than the searcher's bound; what a leaf holds is the searcher's business.

/// Children per node.
pub const WIDE: usize = 8;

/// Marks a child that is a leaf (its id in the low bits), not a wide node.
pub const LEAF_BIT: u32 = 1 << 31;

/// A node: its children's tight boxes by coordinate (empty slots an empty box, never nearer
/// than any bound) and what each child is.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub struct Wide {
    min: [[f32; WIDE]; 3],
    max: [[f32; WIDE]; 3],
    /// A wide node's index, or `LEAF_BIT | leaf id`.
    child: [u32; WIDE],
}

impl Wide {
    /// Squared distances from `q` to the eight boxes (0 inside), each summed as
    /// (x² + y²) + z².
    #[inline(always)]
    fn dist2(&self, q: [f32; 3]) -> [f32; WIDE] {
        let mut d2 = [0.0f32; WIDE];
        for (a, &qa) in q.iter().enumerate() {
            for k in 0..WIDE {
                let d = (self.min[a][k] - qa).max(qa - self.max[a][k]).max(0.0);
                d2[k] += d * d;
            }
        }
        d2
    }
}

/// The binary tree a wide one is made from.
pub trait Binary {
    /// Node `n`'s box (min, max).
    fn bounds(&self, n: u32) -> ([f32; 3], [f32; 3]);
    /// Node `n`'s two children, or `None` for a leaf.
    fn children(&self, n: u32) -> Option<(u32, u32)>;
    /// The id a leaf is known by in the wide tree (below `LEAF_BIT`).
    fn leaf_id(&self, n: u32) -> u32;
}

/// The wide tree of the binary tree under `root` (wide node 0 its root).
pub fn widen(tree: &(impl Binary + ?Sized), root: u32) -> Vec<Wide> {
    let mut wide = Vec::new();
    widen_node(tree, root, &mut wide);
    wide
}

/// The wide node for binary node `n`: its descendants three levels down (or leaves sooner),
/// each a leaf or a wide node of its own; returns the wide node's index.
fn widen_node(tree: &(impl Binary + ?Sized), n: u32, wide: &mut Vec<Wide>) -> u32 {
    let me = wide.len() as u32;
    wide.push(Wide {
        min: [[f32::INFINITY; WIDE]; 3],
        max: [[f32::NEG_INFINITY; WIDE]; 3],
        child: [0; WIDE],
    });
    // Inner nodes expanded breadth-first while the children fit.
    let (mut kids, mut len) = ([n; WIDE], 1);
    loop {
        let inner = kids[..len]
            .iter()
            .filter(|&&k| tree.children(k).is_some())
            .count();
        if inner == 0 || len + inner > WIDE {
            break;
        }
        let mut next = [0u32; WIDE];
        let mut m = 0;
        for &k in &kids[..len] {
            match tree.children(k) {
                Some((a, b)) => {
                    next[m] = a;
                    next[m + 1] = b;
                    m += 2;
                }
                None => {
                    next[m] = k;
                    m += 1;
                }
            }
        }
        (kids, len) = (next, m);
    }
    for (slot, &k) in kids[..len].iter().enumerate() {
        let child = match tree.children(k) {
            None => {
                let id = tree.leaf_id(k);
                assert!(id < LEAF_BIT, "too many leaves for a wide tree");
                LEAF_BIT | id
            }
            Some(_) => widen_node(tree, k, wide),
        };
        let (lo, hi) = tree.bounds(k);
        let w = &mut wide[me as usize];
        for a in 0..3 {
            w.min[a][slot] = lo[a];
            w.max[a][slot] = hi[a];
        }
        w.child[slot] = child;
    }
    me
}

/// What a walk asks of its searcher.
pub trait Visit {
    /// The squared distance beyond which nothing is wanted now (it may only shrink).
    fn bound(&self) -> f32;
    /// Looks at a leaf whose box is nearer than the bound.
    fn leaf(&mut self, id: u32);
}

/// Walks the wide tree from its root for the point `q`, nearest boxes first (the caller has
/// found the root's own box nearer than the bound, or lets the walk find out).
#[inline(always)]
pub fn walk(wide: &[Wide], q: [f32; 3], visit: &mut impl Visit) {
    if wide.is_empty() {
        return;
    }
    // Children still to look at with their box distances, the nearest on top: at most seven a
    // level, of a tree of at most 2³¹ leaves (eleven levels).
    let mut stack = [(0u32, 0.0f32); 96];
    // The root wide node.
    stack[0] = (0, 0.0);
    let mut top = 1;
    loop {
        // The next child still nearer than the bound.
        let c = loop {
            if top == 0 {
                return;
            }
            top -= 1;
            let (c, d) = stack[top];
            if d < visit.bound() {
                break c;
            }
        };
        if c & LEAF_BIT != 0 {
            visit.leaf(c & !LEAF_BIT);
            continue;
        }
        let node = &wide[c as usize];
        let d2 = node.dist2(q);
        let bound = visit.bound();
        let mut hits = 0u32;
        for (k, &d) in d2.iter().enumerate() {
            hits |= ((d < bound) as u32) << k;
        }
        // The hits pushed farthest first, so the nearest is looked at next.
        let base = top;
        while hits != 0 {
            let k = hits.trailing_zeros() as usize;
            hits &= hits - 1;
            let e = (node.child[k], d2[k]);
            let mut i = top;
            while i > base && stack[i - 1].1 < e.1 {
                stack[i] = stack[i - 1];
                i -= 1;
            }
            stack[i] = e;
            top += 1;
        }
    }
}
