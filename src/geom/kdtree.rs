//! A static 3D kd-tree over points for nearest-neighbour queries (ICP correspondences, closest
//! vertex lookups): built once by median splits, points copied into tree order so a leaf's
//! bucket is one contiguous run, queried without allocation. Every node keeps the tight box of
//! its points: points on a surface fill only a thin slab of a split cell, so a query off the
//! surface (a sleeve 2 cm from an arm) skips the cells whose points all lie beyond its best. A
//! query may start from a hint (a point known to be near, such as last iteration's partner),
//! which bounds the search from the first node on.

use glam::{Vec3, Vec3A};

/// Points per leaf.
const LEAF: usize = 16;

#[derive(Clone, Copy)]
struct Node {
    /// The tight box of the node's points (four-lane vectors: a box distance is a few
    /// vector operations).
    min: Vec3A,
    max: Vec3A,
    /// Leaf (`leaf`): the bucket `lo..hi` of the tree-ordered points. Inner: children `lo`
    /// and `hi`.
    lo: u32,
    hi: u32,
    /// Leaf: its block in `blocks`.
    block: u32,
    leaf: bool,
}

/// A leaf's points by coordinate, padded with points at infinity (never nearer than any bound),
/// so that its sixteen distances are a few vector operations.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Block {
    x: [f32; LEAF],
    y: [f32; LEAF],
    z: [f32; LEAF],
}

pub struct KdTree {
    /// The searched tree (node 0 the root, when there are points) and the box of all points.
    wide: Vec<super::wide::Wide>,
    root_min: Vec3A,
    root_max: Vec3A,
    /// Each leaf block's first point in tree order (its ids follow).
    block_lo: Vec<u32>,
    /// The leaves' points, a block each, and the original indices of the points in tree order.
    blocks: Vec<Block>,
    ids: Vec<u32>,
    /// Points in the caller's order.
    points: Vec<Vec3>,
}

/// What a search gathers: the bound it may prune by, and each point nearer than that bound.
trait Gather {
    fn bound(&self) -> f32;
    fn offer(&mut self, id: u32, d2: f32);
}

/// The nearest point so far (index, squared distance).
impl Gather for (u32, f32) {
    fn bound(&self) -> f32 {
        self.1
    }
    fn offer(&mut self, id: u32, d2: f32) {
        *self = (id, d2);
    }
}

/// The `k` nearest so far, ascending, in the first `len` slots of a buffer of `k`; `bound` the
/// k-th distance once there are `k`.
struct Nearest<'a> {
    len: usize,
    buf: &'a mut [(u32, f32)],
    bound: f32,
}

impl Gather for Nearest<'_> {
    fn bound(&self) -> f32 {
        self.bound
    }
    fn offer(&mut self, id: u32, d2: f32) {
        // Insertion into the short sorted list, shifting the farther ones up (a full list
        // drops its farthest, which this one is nearer than).
        let k = self.buf.len();
        let mut i = if self.len == k {
            k - 1
        } else {
            self.len += 1;
            self.len - 1
        };
        while i > 0 && self.buf[i - 1].1 > d2 {
            self.buf[i] = self.buf[i - 1];
            i -= 1;
        }
        self.buf[i] = (id, d2);
        if self.len == k {
            self.bound = self.buf[k - 1].1;
        }
    }
}

impl KdTree {
    pub fn new(points: &[Vec3]) -> KdTree {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(4 * points.len() / LEAF + 1);
        if !points.is_empty() {
            build(points, &mut order, 0, &mut nodes);
        }
        let mut blocks = Vec::new();
        let mut block_lo = Vec::new();
        for node in nodes.iter_mut().filter(|n| n.leaf) {
            let mut b = Block {
                x: [f32::INFINITY; LEAF],
                y: [f32::INFINITY; LEAF],
                z: [f32::INFINITY; LEAF],
            };
            for (k, &i) in order[node.lo as usize..node.hi as usize].iter().enumerate() {
                let p = points[i as usize];
                (b.x[k], b.y[k], b.z[k]) = (p.x, p.y, p.z);
            }
            node.block = blocks.len() as u32;
            block_lo.push(node.lo);
            blocks.push(b);
        }
        let wide = if nodes.is_empty() {
            Vec::new()
        } else {
            super::wide::widen(&Binary(&nodes), 0)
        };
        let (root_min, root_max) = nodes
            .first()
            .map_or((Vec3A::ZERO, Vec3A::ZERO), |n| (n.min, n.max));
        KdTree {
            wide,
            root_min,
            root_max,
            block_lo,
            blocks,
            ids: order,
            points: points.to_vec(),
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    pub fn point(&self, i: u32) -> Vec3 {
        self.points[i as usize]
    }

    /// The nearest point to `q` within `max_dist` (index, squared distance).
    pub fn nearest(&self, q: Vec3, max_dist: f32) -> Option<(u32, f32)> {
        self.nearest_from(q, max_dist, None)
    }

    /// As [`KdTree::nearest`], the search bounded from the start by the distance to `hint` (an
    /// index of a point thought to be near). The answer is the same with or without it, up to
    /// which of two equally near points is returned.
    pub fn nearest_from(&self, q: Vec3, max_dist: f32, hint: Option<u32>) -> Option<(u32, f32)> {
        if self.wide.is_empty() {
            return None;
        }
        let mut best = (u32::MAX, max_dist * max_dist);
        if let Some(h) = hint {
            let d2 = self.points[h as usize].distance_squared(q);
            if d2 < best.1 {
                best = (h, d2);
            }
        }
        let q = Vec3A::from(q);
        if self.root_dist2(q) < best.1 {
            self.search(q, &mut best);
        }
        (best.0 != u32::MAX).then_some(best)
    }

    /// The `k` nearest points to `q` (index, squared distance), nearest first, into `out`.
    /// Every point nearer than the last one returned is among them.
    pub fn nearest_k(&self, q: Vec3, k: usize, out: &mut Vec<(u32, f32)>) {
        self.nearest_k_within(q, k, f32::INFINITY, out);
    }

    /// As [`KdTree::nearest_k`], among the points nearer than `bound2` (squared): with a bound
    /// known to hold `k` points (the distance to the farthest of `k` points thought to be
    /// near, nudged up), the same answer as without, found sooner.
    pub fn nearest_k_within(&self, q: Vec3, k: usize, bound2: f32, out: &mut Vec<(u32, f32)>) {
        out.clear();
        let q = Vec3A::from(q);
        if self.wide.is_empty() || k == 0 || self.root_dist2(q) >= bound2 {
            return;
        }
        // A few on the stack (ICP asks for eight), more on the heap.
        let mut small = [(0u32, 0.0f32); 16];
        let mut large = Vec::new();
        let buf = if k <= small.len() {
            &mut small[..k]
        } else {
            large.resize(k, (0, 0.0));
            &mut large[..]
        };
        let mut gather = Nearest {
            len: 0,
            buf,
            bound: bound2,
        };
        self.search(q, &mut gather);
        let len = gather.len;
        out.extend_from_slice(&gather.buf[..len]);
    }

    /// Squared distance from `q` to the box of all points.
    fn root_dist2(&self, q: Vec3A) -> f32 {
        (self.root_min - q)
            .max(q - self.root_max)
            .max(Vec3A::ZERO)
            .length_squared()
    }

    /// Depth-first, each node's children nearest box first; a box is entered only while it
    /// is nearer than the bound (the caller has checked the root's). The one loop is compiled
    /// for the widest vectors the processor has (a node's eight box distances and a leaf's
    /// sixteen point distances are then one or two vector operations each); the answers are
    /// the same bits on each.
    fn search(&self, q: Vec3A, gather: &mut impl Gather) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor has the feature.
                return unsafe { self.search_avx512(q, gather) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: as above.
                return unsafe { self.search_avx2(q, gather) };
            }
        }
        self.search_in(q, gather)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn search_avx512(&self, q: Vec3A, gather: &mut impl Gather) {
        self.search_in(q, gather)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn search_avx2(&self, q: Vec3A, gather: &mut impl Gather) {
        self.search_in(q, gather)
    }

    #[inline(always)]
    fn search_in(&self, q: Vec3A, gather: &mut impl Gather) {
        super::wide::walk(
            &self.wide,
            [q.x, q.y, q.z],
            &mut Leaves {
                tree: self,
                q,
                gather,
            },
        );
    }
}

/// The binary tree as built, for `wide::widen`.
struct Binary<'a>(&'a [Node]);

impl super::wide::Binary for Binary<'_> {
    fn bounds(&self, n: u32) -> ([f32; 3], [f32; 3]) {
        let node = &self.0[n as usize];
        (node.min.into(), node.max.into())
    }
    fn children(&self, n: u32) -> Option<(u32, u32)> {
        let node = &self.0[n as usize];
        (!node.leaf).then_some((node.lo, node.hi))
    }
    fn leaf_id(&self, n: u32) -> u32 {
        self.0[n as usize].block
    }
}

/// A search's view of the leaves: each block's sixteen distances at once, the points nearer
/// than the bound offered in order.
struct Leaves<'a, G> {
    tree: &'a KdTree,
    q: Vec3A,
    gather: &'a mut G,
}

impl<G: Gather> super::wide::Visit for Leaves<'_, G> {
    #[inline(always)]
    fn bound(&self) -> f32 {
        self.gather.bound()
    }
    #[inline(always)]
    fn leaf(&mut self, block: u32) {
        let (b, q) = (&self.tree.blocks[block as usize], self.q);
        let mut d2 = [0.0f32; LEAF];
        for k in 0..LEAF {
            let (dx, dy, dz) = (b.x[k] - q.x, b.y[k] - q.y, b.z[k] - q.z);
            d2[k] = dx * dx + dy * dy + dz * dz;
        }
        let bound = self.gather.bound();
        let mut hits = 0u32;
        for (k, &d) in d2.iter().enumerate() {
            hits |= ((d < bound) as u32) << k;
        }
        // In order, each against the bound as the ones before have left it.
        let lo = self.tree.block_lo[block as usize] as usize;
        while hits != 0 {
            let k = hits.trailing_zeros() as usize;
            hits &= hits - 1;
            if d2[k] < self.gather.bound() {
                self.gather.offer(self.tree.ids[lo + k], d2[k]);
            }
        }
    }
}

/// Builds the subtree over `order` (whose first point is `start` in tree order); returns its
/// node index.
fn build(points: &[Vec3], order: &mut [u32], start: usize, nodes: &mut Vec<Node>) -> u32 {
    let me = nodes.len() as u32;
    let (lo, hi) = order.iter().fold((Vec3::MAX, Vec3::MIN), |(a, b), &i| {
        let p = points[i as usize];
        (a.min(p), b.max(p))
    });
    nodes.push(Node {
        min: lo.into(),
        max: hi.into(),
        lo: start as u32,
        hi: (start + order.len()) as u32,
        block: 0,
        leaf: true,
    });
    if order.len() <= LEAF {
        return me;
    }
    // Split at the median of the box's widest axis.
    let ext = hi - lo;
    let a = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&i, &j| {
        points[i as usize][a].total_cmp(&points[j as usize][a])
    });
    let (left, right) = order.split_at_mut(mid);
    let l = build(points, left, start, nodes);
    let r = build(points, right, start + mid, nodes);
    let node = &mut nodes[me as usize];
    node.lo = l;
    node.hi = r;
    node.leaf = false;
    me
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against brute force on a random cloud, with and without a distance limit.
    #[test]
    fn nearest_matches_brute_force() {
        let mut rng = crate::testing::Xorshift(12345u64);
        let mut rnd = || rng.unit();
        let pts: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        let tree = KdTree::new(&pts);
        for _ in 0..500 {
            let q = Vec3::new(rnd(), rnd(), rnd()) * 1.2 - 0.1;
            let brute = (0..pts.len())
                .map(|i| (i as u32, pts[i].distance_squared(q)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert_eq!(tree.nearest(q, 10.0).unwrap().0, brute.0);
            // The loop as compiled for the baseline processor (the search above runs the
            // widest this one has): the same answer.
            let mut plain = (u32::MAX, 100.0f32);
            tree.search_in(q.into(), &mut plain);
            assert_eq!(plain, tree.nearest(q, 10.0).unwrap());
            let limited = tree.nearest(q, 0.02);
            assert_eq!(limited.is_some(), brute.1 < 0.02 * 0.02);
            // Any hint, near or far or beyond the limit, gives the same distance.
            for hint in [0u32, 777, brute.0] {
                let h = tree.nearest_from(q, 10.0, Some(hint)).unwrap();
                assert_eq!(h.1, brute.1);
                let hl = tree.nearest_from(q, 0.02, Some(hint));
                assert_eq!(hl.map(|h| h.1), limited.map(|l| l.1));
            }
        }
        // k nearest against brute force.
        let mut out = Vec::new();
        for _ in 0..100 {
            let q = Vec3::new(rnd(), rnd(), rnd());
            tree.nearest_k(q, 10, &mut out);
            let mut all: Vec<f32> = pts.iter().map(|p| p.distance_squared(q)).collect();
            all.sort_by(f32::total_cmp);
            let got: Vec<f32> = out.iter().map(|e| e.1).collect();
            assert_eq!(got, all[..10].to_vec());
            // Bounded by the farthest of any ten points: the same ten.
            let mut within = Vec::new();
            let bound = (0..10)
                .map(|j| pts[j * 97].distance_squared(q))
                .fold(0.0f32, f32::max)
                .next_up();
            tree.nearest_k_within(q, 10, bound, &mut within);
            assert_eq!(within, out);
            // A bound holding fewer than ten: exactly those inside it.
            tree.nearest_k_within(q, 10, all[4], &mut within);
            assert_eq!(within.len(), 4);
        }
        // Duplicates and a cloud smaller than a leaf.
        let dup = vec![Vec3::ONE; 40];
        assert_eq!(KdTree::new(&dup).nearest(Vec3::ZERO, 10.0).unwrap().1, 3.0);
        let few = KdTree::new(&pts[..3]);
        assert!(few.nearest(pts[2], 1e-6).is_some());
        assert!(KdTree::new(&[]).nearest(Vec3::ZERO, 1.0).is_none());
    }
}
