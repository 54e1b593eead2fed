//! A static 3D kd-tree over points for nearest-neighbour queries (ICP correspondences, closest
//! vertex lookups): built once by median splits into one array, queried without allocation.

use glam::Vec3;

pub struct KdTree {
    /// Point indices in tree order: node `i` of a subtree over `lo..hi` is at the middle.
    order: Vec<u32>,
    points: Vec<Vec3>,
    /// Split axis of the node at each position of `order`.
    axis: Vec<u8>,
}

impl KdTree {
    pub fn new(points: &[Vec3]) -> KdTree {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut axis = vec![0u8; points.len()];
        build(points, &mut order, &mut axis, 0);
        KdTree {
            order,
            points: points.to_vec(),
            axis,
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
        let mut best = (u32::MAX, max_dist * max_dist);
        self.search(q, 0, self.order.len(), &mut best);
        (best.0 != u32::MAX).then_some(best)
    }

    fn search(&self, q: Vec3, lo: usize, hi: usize, best: &mut (u32, f32)) {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        let i = self.order[mid];
        let p = self.points[i as usize];
        let d2 = p.distance_squared(q);
        if d2 < best.1 {
            *best = (i, d2);
        }
        let a = self.axis[mid] as usize;
        let diff = q[a] - p[a];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(q, near.0, near.1, best);
        if diff * diff < best.1 {
            self.search(q, far.0, far.1, best);
        }
    }
}

fn build(points: &[Vec3], order: &mut [u32], axis: &mut [u8], depth: usize) {
    if order.len() <= 1 {
        if let Some(a) = axis.first_mut() {
            *a = 0;
        }
        return;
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
    axis[mid] = a as u8;
    let (left, right) = order.split_at_mut(mid);
    let (al, ar) = axis.split_at_mut(mid);
    build(points, left, al, depth + 1);
    build(points, &mut right[1..], &mut ar[1..], depth + 1);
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
        }
        assert!(KdTree::new(&[]).nearest(Vec3::ZERO, 1.0).is_none());
    }
}
