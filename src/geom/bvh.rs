//! A bounding-volume hierarchy over a mesh's triangles for closest-point queries (garment to
//! body distances, penetration, gap maps); signed distance (`SignedBvh`) takes its sign from
//! the closest feature's pseudonormal, negative inside (`geom::inside`'s ray parity is the
//! independent check).

use super::mesh::TriMesh;
use glam::Vec3;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: Vec3,
    max: Vec3,
    /// Leaf: first triangle in `order` and count; inner: left child index, count 0 (right child
    /// follows its left subtree, at `right`).
    start: u32,
    count: u32,
    right: u32,
}

pub struct Bvh {
    /// Its own copy, so the structure can live beside the mesh it was built for.
    mesh: TriMesh,
    /// The binary tree as built (segment queries walk it) and the same tree searched wide
    /// for closest points (`geom::wide`; a leaf known by its binary node).
    nodes: Vec<Node>,
    wide: Vec<super::wide::Wide>,
    order: Vec<u32>,
}

impl super::wide::Binary for [Node] {
    fn bounds(&self, n: u32) -> ([f32; 3], [f32; 3]) {
        let node = &self[n as usize];
        (node.min.into(), node.max.into())
    }
    fn children(&self, n: u32) -> Option<(u32, u32)> {
        let node = &self[n as usize];
        (node.count == 0).then_some((n + 1, node.right))
    }
    fn leaf_id(&self, n: u32) -> u32 {
        n
    }
}

/// A closest-point search's view of the leaves: each triangle's closest point, the nearest
/// kept (point, triangle, squared distance, feature).
struct Closest<'a> {
    bvh: &'a Bvh,
    p: Vec3,
    best: (Vec3, u32, f32, Feature),
}

impl super::wide::Visit for Closest<'_> {
    #[inline(always)]
    fn bound(&self) -> f32 {
        self.best.2
    }
    #[inline(always)]
    fn leaf(&mut self, n: u32) {
        let node = &self.bvh.nodes[n as usize];
        for &f in &self.bvh.order[node.start as usize..(node.start + node.count) as usize] {
            let [a, b, c] = self.bvh.mesh.corners(f as usize);
            let (q, feature) = closest_feature_on_triangle(self.p, a, b, c);
            let d2 = q.distance_squared(self.p);
            if d2 < self.best.2 {
                self.best = (q, f, d2, feature);
            }
        }
    }
}

const LEAF: usize = 4;

/// Where on a triangle a closest point lies: at a corner, on an edge (corner k to k + 1), or
/// inside the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    Corner(u8),
    Edge(u8),
    Face,
}

/// The closest point to `p` on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    closest_feature_on_triangle(p, a, b, c).0
}

/// As [`closest_on_triangle`], with the feature the point lies on.
pub fn closest_feature_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Feature) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Corner(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Corner(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (a + ab * (d1 / (d1 - d3)), Feature::Edge(0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Corner(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (a + ac * (d2 / (d2 - d6)), Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (
            b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))),
            Feature::Edge(1),
        );
    }
    let denom = 1.0 / (va + vb + vc);
    (a + ab * (vb * denom) + ac * (vc * denom), Feature::Face)
}

/// The nodes still to visit in a depth-first walk, on the call's own stack: a query is made
/// for every garment vertex or edge, too often to allocate for. A median split halves the
/// triangles at each level, so a walk holds at most depth + 1 ≤ 33 nodes for any mesh that fits
/// in memory.
struct NodeStack {
    nodes: [u32; 64],
    len: usize,
}

impl NodeStack {
    fn root() -> NodeStack {
        NodeStack {
            nodes: [0; 64],
            len: 1,
        }
    }
    fn push(&mut self, n: u32) {
        self.nodes[self.len] = n;
        self.len += 1;
    }
    fn pop(&mut self) -> Option<u32> {
        self.len = self.len.checked_sub(1)?;
        Some(self.nodes[self.len])
    }
}

impl Bvh {
    pub fn new(mesh: &TriMesh) -> Bvh {
        let n = mesh.triangles.len();
        let centres: Vec<Vec3> = (0..n)
            .map(|f| {
                let [a, b, c] = mesh.corners(f);
                (a + b + c) / 3.0
            })
            .collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = Vec::with_capacity(2 * n / LEAF + 1);
        build(mesh, &centres, &mut order, 0, &mut nodes);
        let wide = super::wide::widen(nodes.as_slice(), 0);
        Bvh {
            mesh: mesh.clone(),
            nodes,
            wide,
            order,
        }
    }

    /// The closest point of the mesh to `p`: (point, triangle, distance).
    pub fn closest(&self, p: Vec3) -> Option<(Vec3, u32, f32)> {
        self.closest_within(p, f32::INFINITY)
    }

    /// As [`Bvh::closest`], but only nearer than `max` (m): farther parts of the tree are never
    /// opened, so a query far from the mesh with a small bound is cheap.
    pub fn closest_within(&self, p: Vec3, max: f32) -> Option<(Vec3, u32, f32)> {
        self.closest_feature(p, max).map(|(q, f, d, _)| (q, f, d))
    }

    /// As [`Bvh::closest_within`], with the feature of the triangle the point lies on. The
    /// walk is compiled for the widest vectors the processor has (a node's eight box distances
    /// at once); the same answer on each.
    fn closest_feature(&self, p: Vec3, max: f32) -> Option<(Vec3, u32, f32, Feature)> {
        if self.nodes.is_empty() {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx512f")]
            fn avx512(bvh: &Bvh, p: Vec3, max: f32) -> Option<(Vec3, u32, f32, Feature)> {
                bvh.closest_in(p, max)
            }
            #[target_feature(enable = "avx2")]
            fn avx2(bvh: &Bvh, p: Vec3, max: f32) -> Option<(Vec3, u32, f32, Feature)> {
                bvh.closest_in(p, max)
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor has the feature.
                return unsafe { avx512(self, p, max) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: as above.
                return unsafe { avx2(self, p, max) };
            }
        }
        self.closest_in(p, max)
    }

    #[inline(always)]
    fn closest_in(&self, p: Vec3, max: f32) -> Option<(Vec3, u32, f32, Feature)> {
        let mut search = Closest {
            bvh: self,
            p,
            best: (Vec3::ZERO, u32::MAX, max * max, Feature::Face),
        };
        super::wide::walk(&self.wide, p.to_array(), &mut search);
        let best = search.best;
        (best.1 != u32::MAX).then(|| (best.0, best.1, best.2.sqrt(), best.3))
    }
}

fn build(mesh: &TriMesh, centres: &[Vec3], order: &mut [u32], start: usize, nodes: &mut Vec<Node>) {
    let (mut min, mut max) = (Vec3::MAX, Vec3::MIN);
    let (mut cmin, mut cmax) = (Vec3::MAX, Vec3::MIN);
    for &f in order.iter() {
        for p in mesh.corners(f as usize) {
            min = min.min(p);
            max = max.max(p);
        }
        cmin = cmin.min(centres[f as usize]);
        cmax = cmax.max(centres[f as usize]);
    }
    let me = nodes.len();
    nodes.push(Node {
        min,
        max,
        start: start as u32,
        count: order.len() as u32,
        right: 0,
    });
    if order.len() <= LEAF {
        return;
    }
    let ext = cmax - cmin;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        centres[a as usize][axis].total_cmp(&centres[b as usize][axis])
    });
    nodes[me].count = 0;
    let (left, right) = order.split_at_mut(mid);
    build(mesh, centres, left, start, nodes);
    nodes[me].right = nodes.len() as u32;
    build(mesh, centres, right, start + mid, nodes);
}

/// Signed distances from `queries` to a closed `mesh`: negative inside, the sign from the
/// angle-weighted pseudonormal of the closest feature (`SignedBvh`), the queries shared among
/// the cores.
pub fn signed_distances(mesh: &TriMesh, queries: &[Vec3]) -> Vec<f32> {
    SignedBvh::new(mesh).distances(queries)
}

/// Signed distance to a closed, consistently wound mesh by the closest point's pseudonormal
/// (Bærentzen & Aanæs 2005): the face's normal inside a face, the sum of the two faces' normals
/// on an edge, the angle-weighted sum of the faces' normals at a corner; the query is outside
/// where it lies on the pseudonormal's side. Exact for a closed manifold, with no ray cast; on
/// an open or badly wound mesh (a raw scan) prefer `geom::inside`'s ray parity.
pub struct SignedBvh {
    bvh: Bvh,
    /// Per triangle, the pseudonormals of its three edges (corner k to k + 1).
    edge: Vec<[Vec3; 3]>,
    vertex: Vec<Vec3>,
}

impl SignedBvh {
    pub fn new(mesh: &TriMesh) -> SignedBvh {
        let faces: Vec<Vec3> = (0..mesh.triangles.len())
            .map(|f| mesh.face_normal(f))
            .collect();
        let mut vertex = vec![Vec3::ZERO; mesh.positions.len()];
        for (f, t) in mesh.triangles.iter().enumerate() {
            let p = t.map(|v| mesh.positions[v as usize]);
            for k in 0..3 {
                let (e1, e2) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
                let angle = e1.angle_between(e2);
                if angle.is_finite() {
                    vertex[t[k] as usize] += faces[f] * angle;
                }
            }
        }
        // Each edge's sides, found in its lower vertex's bucket.
        let sides = super::mesh::side_buckets(mesh);
        let mut edge = vec![[Vec3::ZERO; 3]; mesh.triangles.len()];
        let mut done: Vec<bool> = Vec::new();
        for v in 0..sides.len() {
            let run = sides.of(v);
            done.clear();
            done.resize(run.len(), false);
            for i in 0..run.len() {
                if done[i] {
                    continue;
                }
                // The edge's sides, summed in side order.
                let hi = run[i].0;
                let n: Vec3 = run[i..]
                    .iter()
                    .filter(|e| e.0 == hi)
                    .map(|&(_, s)| faces[s as usize / 3])
                    .sum();
                for (j, &(h, s)) in run.iter().enumerate().skip(i) {
                    if h == hi {
                        done[j] = true;
                        edge[s as usize / 3][s as usize % 3] = n;
                    }
                }
            }
        }
        SignedBvh {
            bvh: Bvh::new(mesh),
            edge,
            vertex,
        }
    }

    /// The tree underneath, for unsigned queries.
    pub fn tree(&self) -> &Bvh {
        &self.bvh
    }

    /// Signed distances from every query, the queries shared among the cores.
    pub fn distances(&self, queries: &[Vec3]) -> Vec<f32> {
        crate::par::map_chunks(queries, |chunk| {
            chunk
                .iter()
                .map(|&q| self.signed(q).map_or(f32::INFINITY, |c| c.2))
                .collect()
        })
    }

    /// The closest point, its triangle and the signed distance (negative inside).
    pub fn signed(&self, q: Vec3) -> Option<(Vec3, u32, f32)> {
        self.contact_within(q, f32::INFINITY)
            .map(|(c, f, d, _)| (c, f, d))
    }

    /// The closest point within `max` of `q`, its triangle, the signed distance (negative
    /// inside) and the outward direction there: from the surface towards `q` outside, away from
    /// it inside (the distance's gradient), or the closest feature's pseudonormal when `q` lies
    /// on the surface. `None` when nothing lies within `max`.
    pub fn contact_within(&self, q: Vec3, max: f32) -> Option<(Vec3, u32, f32, Vec3)> {
        let (c, f, d, feature) = self.bvh.closest_feature(q, max)?;
        let t = self.bvh.mesh.triangles[f as usize];
        let [a, b, cc] = self.bvh.mesh.corners(f as usize);
        let n = match feature {
            Feature::Face => (b - a).cross(cc - a),
            Feature::Edge(k) => self.edge[f as usize][k as usize],
            Feature::Corner(k) => self.vertex[t[k as usize] as usize],
        };
        let outside = (q - c).dot(n) >= 0.0;
        let away = q - c;
        let out = if away.length_squared() > 1e-12 {
            if outside { away } else { -away }.normalize()
        } else {
            n.normalize_or_zero()
        };
        Some((c, f, if outside { d } else { -d }, out))
    }
}

impl Bvh {
    /// How many triangles the segment from `a` to `b` passes through (ends excluded; through a
    /// shared edge, both triangles): for an open sheet, whether it lies between the two points.
    pub fn segment_crossings(&self, a: Vec3, b: Vec3) -> usize {
        let d = b - a;
        if self.nodes.is_empty() || d.length_squared() == 0.0 {
            return 0;
        }
        // The slab test of the segment against a box, t in [0, 1]; an axis the segment runs
        // parallel to only asks whether it lies between the slab's planes.
        let meets = |n: &Node| {
            let (mut enter, mut leave) = (0.0f32, 1.0f32);
            for i in 0..3 {
                if d[i] == 0.0 {
                    if a[i] < n.min[i] || a[i] > n.max[i] {
                        return false;
                    }
                    continue;
                }
                let (t0, t1) = ((n.min[i] - a[i]) / d[i], (n.max[i] - a[i]) / d[i]);
                enter = enter.max(t0.min(t1));
                leave = leave.min(t0.max(t1));
            }
            enter <= leave
        };
        let mut hits = 0;
        let mut stack = NodeStack::root();
        while let Some(i) = stack.pop() {
            let node = self.nodes[i as usize];
            if !meets(&node) {
                continue;
            }
            if node.count > 0 {
                for &f in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    let [p, q, r] = self.mesh.corners(f as usize);
                    if super::ray::ray_triangle(a, d, p, q, r)
                        .is_some_and(|t| t > 1e-6 && t < 1.0 - 1e-6)
                    {
                        hits += 1;
                    }
                }
            } else {
                stack.push(i + 1);
                stack.push(node.right);
            }
        }
        hits
    }

    /// Unsigned distances from every query to the mesh, the queries shared among the cores.
    pub fn distances(&self, queries: &[Vec3]) -> Vec<f32> {
        crate::par::map_chunks(queries, |chunk| {
            chunk
                .iter()
                .map(|&q| self.closest(q).map_or(f32::INFINITY, |c| c.2))
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    /// Against brute force over every triangle, and the analytic distance to a cylinder.
    #[test]
    fn closest_points_match_brute_force_and_a_cylinder() {
        let c = cylinder(0.1, 1.0, 64, 20);
        let bvh = Bvh::new(&c);
        let mut rng = crate::testing::Xorshift(42u64);
        let mut rnd = || rng.unit();
        for _ in 0..300 {
            let q = Vec3::new(rnd() * 0.6 - 0.3, rnd() * 1.4 - 0.2, rnd() * 0.6 - 0.3);
            let brute = (0..c.triangles.len())
                .map(|f| {
                    let [a, b, d] = c.corners(f);
                    closest_on_triangle(q, a, b, d).distance(q)
                })
                .fold(f32::INFINITY, f32::min);
            let got = bvh.closest(q).unwrap().2;
            assert!((got - brute).abs() < 1e-6, "{got} vs {brute}");
            // The walk as compiled for the baseline processor: the same answer.
            let plain = bvh.closest_in(q, f32::INFINITY).unwrap();
            assert_eq!(plain.2, got);
        }
        // Beside the wall at mid-height: the distance to a 64-gon of radius 0.1 along a face
        // normal is the gap to its apothem.
        let apothem = 0.1 * (std::f32::consts::PI / 64.0).cos();
        let th = std::f32::consts::TAU * 0.5 / 64.0;
        let q = Vec3::new(0.25 * th.cos(), 0.5, -0.25 * th.sin());
        let d = signed_distances(&c, &[q, Vec3::new(0.0, 0.5, 0.0)]);
        assert!((d[0] - (0.25 - apothem)).abs() < 1e-5, "{}", d[0]);
        assert!(
            (d[1] + apothem).abs() < 1e-5,
            "inside is negative: {}",
            d[1]
        );
    }

    /// The pseudonormal's sign agrees with ray parity (an independent inside test) for points
    /// near and far, inside and out, of a closed cylinder: on faces, edges and corners.
    #[test]
    fn pseudonormal_signs_agree_with_ray_parity() {
        use crate::geom::inside::InsideTest;
        let c = cylinder(0.1, 1.0, 24, 6);
        let sdf = SignedBvh::new(&c);
        let parity = InsideTest::new(&c);
        let mut rng = crate::testing::Xorshift(9u64);
        let mut rnd = || rng.unit();
        let mut inside = 0;
        for _ in 0..3000 {
            let q = Vec3::new(rnd() * 0.3 - 0.15, rnd() * 1.2 - 0.1, rnd() * 0.3 - 0.15);
            let (_, _, d) = sdf.signed(q).unwrap();
            let want = parity.is_inside(q);
            assert_eq!(d < 0.0, want, "{q:?}: {d}");
            inside += want as usize;
        }
        assert!(inside > 500, "{inside} inside");
    }

    /// A segment from a cylinder's axis outwards crosses its wall once, one across it twice, one
    /// along the axis never; the same as brute force over every triangle.
    #[test]
    fn segments_cross_a_cylinder_wall_as_geometry_says() {
        let c = cylinder(0.1, 1.0, 64, 20);
        let bvh = Bvh::new(&c);
        let mid = c.bounding_box().center().y;
        let brute = |a: Vec3, b: Vec3| {
            (0..c.triangles.len())
                .filter(|&f| {
                    let [p, q, r] = c.corners(f);
                    crate::geom::ray::ray_triangle(a, b - a, p, q, r)
                        .is_some_and(|t| t > 1e-6 && t < 1.0 - 1e-6)
                })
                .count()
        };
        for k in 0..16 {
            let th = 0.37 + k as f32 * 0.41;
            let dir = Vec3::new(th.cos(), 0.013 * k as f32, th.sin());
            // Off the rings of vertices: a segment through an edge meets both its triangles.
            let centre = Vec3::new(0.0, mid + 0.013, 0.0);
            for (a, b, want) in [
                (centre, centre + dir * 0.3, 1),
                (centre - dir * 0.3, centre + dir * 0.3, 2),
                (centre, centre + dir * 0.05, 0),
            ] {
                assert_eq!(bvh.segment_crossings(a, b), want, "{k}");
                assert_eq!(brute(a, b), want, "{k}");
            }
        }
        let along = bvh.segment_crossings(Vec3::new(0.0, 0.2, 0.0), Vec3::new(0.0, 0.8, 0.0));
        assert_eq!(along, 0);
    }
}
