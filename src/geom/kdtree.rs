//! A static 3D kd-tree over points for nearest-neighbour queries (ICP correspondences, closest
//! vertex lookups): built once by median splits, points copied into tree order so a leaf's
//! bucket is one contiguous run, queried without allocation. A query may start from a hint (a
//! point known to be near, such as last iteration's partner), which bounds the search from the
//! first node on.

use glam::Vec3;

/// Points per leaf: a bucket scanned straight through beats descending to single points.
const LEAF: usize = 32;

#[derive(Clone, Copy)]
struct Node {
    /// Leaf: the bucket `lo..hi` of the tree-ordered points. Inner: children `lo` and `hi`.
    lo: u32,
    hi: u32,
    /// Split axis; 3 marks a leaf.
    axis: u8,
    split: f32,
}

pub struct KdTree {
    nodes: Vec<Node>,
    /// Points in tree order and their original indices.
    sorted: Vec<Vec3>,
    ids: Vec<u32>,
    /// Points in the caller's order.
    points: Vec<Vec3>,
}

impl KdTree {
    pub fn new(points: &[Vec3]) -> KdTree {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * points.len() / LEAF + 1);
        if !points.is_empty() {
            build(points, &mut order, 0, &mut nodes);
        }
        KdTree {
            nodes,
            sorted: order.iter().map(|&i| points[i as usize]).collect(),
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
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (u32::MAX, max_dist * max_dist);
        if let Some(h) = hint {
            let d2 = self.points[h as usize].distance_squared(q);
            if d2 < best.1 {
                best = (h, d2);
            }
        }
        // Depth-first, nearer child first; a far child is entered only when its cell (the
        // per-axis offsets to the splits crossed so far) is nearer than the best point.
        self.search(0, q, &mut [0.0; 3], 0.0, &mut best);
        (best.0 != u32::MAX).then_some(best)
    }

    /// The `k` nearest points to `q` (index, squared distance), nearest first, into `out`.
    /// Every point nearer than the last one returned is among them.
    pub fn nearest_k(&self, q: Vec3, k: usize, out: &mut Vec<(u32, f32)>) {
        out.clear();
        if self.nodes.is_empty() || k == 0 {
            return;
        }
        self.search_k(0, q, &mut [0.0; 3], 0.0, k, out);
    }

    fn search_k(
        &self,
        n: u32,
        q: Vec3,
        off: &mut [f32; 3],
        cell2: f32,
        k: usize,
        out: &mut Vec<(u32, f32)>,
    ) {
        let node = self.nodes[n as usize];
        let bound = |out: &Vec<(u32, f32)>| {
            if out.len() < k {
                f32::INFINITY
            } else {
                out[k - 1].1
            }
        };
        if node.axis == 3 {
            let (lo, hi) = (node.lo as usize, node.hi as usize);
            for (i, p) in self.sorted[lo..hi].iter().enumerate() {
                let d2 = p.distance_squared(q);
                if d2 < bound(out) {
                    // Insertion into the short sorted list.
                    let at = out.partition_point(|e| e.1 <= d2);
                    out.insert(at, (self.ids[lo + i], d2));
                    out.truncate(k);
                }
            }
            return;
        }
        let a = node.axis as usize;
        let diff = q[a] - node.split;
        let (near, far) = if diff < 0.0 {
            (node.lo, node.hi)
        } else {
            (node.hi, node.lo)
        };
        self.search_k(near, q, off, cell2, k, out);
        let old = off[a];
        let far2 = cell2 - old * old + diff * diff;
        if far2 < bound(out) {
            off[a] = diff;
            self.search_k(far, q, off, far2, k, out);
            off[a] = old;
        }
    }

    fn search(&self, n: u32, q: Vec3, off: &mut [f32; 3], cell2: f32, best: &mut (u32, f32)) {
        let node = self.nodes[n as usize];
        if node.axis == 3 {
            let (lo, hi) = (node.lo as usize, node.hi as usize);
            for (k, p) in self.sorted[lo..hi].iter().enumerate() {
                let d2 = p.distance_squared(q);
                if d2 < best.1 {
                    *best = (self.ids[lo + k], d2);
                }
            }
            return;
        }
        let a = node.axis as usize;
        let diff = q[a] - node.split;
        let (near, far) = if diff < 0.0 {
            (node.lo, node.hi)
        } else {
            (node.hi, node.lo)
        };
        self.search(near, q, off, cell2, best);
        let old = off[a];
        let far2 = cell2 - old * old + diff * diff;
        if far2 < best.1 {
            off[a] = diff;
            self.search(far, q, off, far2, best);
            off[a] = old;
        }
    }
}

/// Builds the subtree over `order` (whose first point is `start` in tree order); returns its
/// node index.
fn build(points: &[Vec3], order: &mut [u32], start: usize, nodes: &mut Vec<Node>) -> u32 {
    let me = nodes.len() as u32;
    if order.len() <= LEAF {
        nodes.push(Node {
            lo: start as u32,
            hi: (start + order.len()) as u32,
            axis: 3,
            split: 0.0,
        });
        return me;
    }
    // Split on the widest axis of this cell.
    let (lo, hi) = order.iter().fold((Vec3::MAX, Vec3::MIN), |(a, b), &i| {
        let p = points[i as usize];
        (a.min(p), b.max(p))
    });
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
    let split = points[order[mid] as usize][a];
    nodes.push(Node {
        lo: 0,
        hi: 0,
        axis: a as u8,
        split,
    });
    let (left, right) = order.split_at_mut(mid);
    let l = build(points, left, start, nodes);
    let r = build(points, right, start + mid, nodes);
    nodes[me as usize].lo = l;
    nodes[me as usize].hi = r;
    me
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against brute force on a random cloud, with and without a distance limit.
    #[test]
    fn nearest_matches_brute_force() {
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let pts: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rnd(), rnd(), rnd())).collect();
        let tree = KdTree::new(&pts);
        for _ in 0..500 {
            let q = Vec3::new(rnd(), rnd(), rnd()) * 1.2 - 0.1;
            let brute = (0..pts.len())
                .map(|i| (i as u32, pts[i].distance_squared(q)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            assert_eq!(tree.nearest(q, 10.0).unwrap().0, brute.0);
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
        }
        // Duplicates and a cloud smaller than a leaf.
        let dup = vec![Vec3::ONE; 40];
        assert_eq!(KdTree::new(&dup).nearest(Vec3::ZERO, 10.0).unwrap().1, 3.0);
        let few = KdTree::new(&pts[..3]);
        assert!(few.nearest(pts[2], 1e-6).is_some());
        assert!(KdTree::new(&[]).nearest(Vec3::ZERO, 1.0).is_none());
    }
}
