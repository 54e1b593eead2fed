//! Plane slicing: cut a mesh with a plane into ordered loops of points, each point carrying the
//! mesh edge it lies on; loop perimeter, area, centroid and convex hull (the tape-measure girth).
//!
//! A vertex exactly on the plane counts as above it, so every crossing lies strictly inside an
//! edge and loops never pass through a vertex twice. Chains that cannot close (open or
//! non-manifold meshes) are returned as open loops, not dropped.

use glam::{DVec2, Vec3};

/// A cutting plane: points `p` with `(p - origin) · normal = 0`.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    pub origin: Vec3,
    pub normal: Vec3,
}

impl Plane {
    /// The horizontal plane y = `height`.
    pub fn horizontal(height: f32) -> Plane {
        Plane {
            origin: Vec3::new(0.0, height, 0.0),
            normal: Vec3::Y,
        }
    }
    pub fn distance(&self, p: Vec3) -> f32 {
        (p - self.origin).dot(self.normal)
    }
    /// An orthonormal basis (u, v) of the plane, for 2D work.
    pub fn basis(&self) -> (Vec3, Vec3) {
        let n = self.normal.normalize();
        if n.y.abs() > 0.99 {
            // Horizontal planes map to (x, z) so that 2D results read in body coordinates.
            let u = Vec3::X;
            (u, n.cross(u).normalize() * -1.0)
        } else {
            let u = Vec3::Y.cross(n).normalize();
            (u, n.cross(u))
        }
    }
}

/// A point of a slice loop: where the plane crosses edge (a, b), at `a + t (b - a)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopPoint {
    pub position: Vec3,
    pub edge: (u32, u32),
    pub t: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SliceLoop {
    pub points: Vec<LoopPoint>,
    pub closed: bool,
}

impl SliceLoop {
    pub fn positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.points.iter().map(|p| p.position)
    }
    /// Length of the polyline, closing segment included when closed (m).
    pub fn perimeter(&self) -> f64 {
        let n = self.points.len();
        if n < 2 {
            return 0.0;
        }
        let segs = if self.closed { n } else { n - 1 };
        (0..segs)
            .map(|i| {
                (self.points[(i + 1) % n].position - self.points[i].position)
                    .as_dvec3()
                    .length()
            })
            .sum()
    }
    pub fn centroid(&self) -> Vec3 {
        let s: glam::DVec3 = self.points.iter().map(|p| p.position.as_dvec3()).sum();
        (s / self.points.len().max(1) as f64).as_vec3()
    }
    /// The loop in the plane's 2D basis.
    pub fn project(&self, plane: &Plane) -> Vec<DVec2> {
        let (u, v) = plane.basis();
        self.points
            .iter()
            .map(|p| {
                let d = (p.position - plane.origin).as_dvec3();
                DVec2::new(d.dot(u.as_dvec3()), d.dot(v.as_dvec3()))
            })
            .collect()
    }
    /// Enclosed area (absolute, m²) of the closed loop in its plane.
    pub fn area(&self, plane: &Plane) -> f64 {
        polygon_area(&self.project(plane)).abs()
    }
    /// Perimeter of the convex hull: the girth a tape measure reads around this loop (m).
    pub fn hull_perimeter(&self, plane: &Plane) -> f64 {
        let hull = convex_hull(&self.project(plane));
        closed_length(&hull)
    }
    /// Whether the 2D point `q` (in the plane basis) lies inside this closed loop.
    pub fn contains_2d(&self, plane: &Plane, q: DVec2) -> bool {
        point_in_polygon(&self.project(plane), q)
    }
}

/// Cuts `mesh` (positions + triangles) with `plane`.
pub fn slice(positions: &[Vec3], triangles: &[[u32; 3]], plane: &Plane) -> Vec<SliceLoop> {
    let d: Vec<f32> = positions.iter().map(|&p| plane.distance(p)).collect();
    slice_with_distances(positions, triangles, &d, 0.0)
}

/// The core of `slice`: `d` is a per-vertex signed height, the cut is at `d = level`.
pub fn slice_with_distances(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    d: &[f32],
    level: f32,
) -> Vec<SliceLoop> {
    let n = positions.len().min(d.len());
    // Each vertex's side once; most triangles have all three corners on one side and are passed
    // over on three byte loads.
    let above: Vec<bool> = d[..n].iter().map(|&x| x >= level).collect();
    let crosses = |t: &[u32; 3]| match t.map(|v| above.get(v as usize)) {
        [Some(a), Some(b), Some(c)] => !(a == b && b == c),
        _ => false,
    };
    let segments: Vec<Segment> = triangles
        .iter()
        .filter(|t| crosses(t))
        .filter_map(|t| segment_of(t, d, level))
        .collect();
    let mut head = vec![NONE; head_size(&segments)];
    chain(&segments, &mut head, |e| {
        crossing_point(positions, d, level, e)
    })
}

/// An edge where the surface goes up through the plane, and the edge where it comes down.
type Segment = ((u32, u32), (u32, u32));

/// No segment.
const NONE: u32 = u32::MAX;

/// The directed segment a triangle leaves on the level `d = level` (a vertex on the level counts
/// as above), so loops wind consistently with the faces.
fn segment_of(t: &[u32; 3], d: &[f32], level: f32) -> Option<Segment> {
    let above = t.map(|v| d[v as usize] >= level);
    if above[0] == above[1] && above[1] == above[2] {
        return None;
    }
    let mut exit = None;
    let mut entry = None;
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let (ua, ub) = (above[k], above[(k + 1) % 3]);
        if ua && !ub {
            exit = Some(crate::geom::mesh::edge_key(a, b));
        } else if !ua && ub {
            entry = Some(crate::geom::mesh::edge_key(a, b));
        }
    }
    Some((entry?, exit?))
}

/// The slots `chain` needs for these segments: one past the highest vertex an entry edge names.
fn head_size(segments: &[Segment]) -> usize {
    segments
        .iter()
        .map(|s| s.0.0 as usize + 1)
        .max()
        .unwrap_or(0)
}

fn crossing_point(positions: &[Vec3], d: &[f32], level: f32, e: (u32, u32)) -> LoopPoint {
    let (da, db) = (d[e.0 as usize] - level, d[e.1 as usize] - level);
    let t = (da / (da - db)).clamp(0.0, 1.0);
    let (pa, pb) = (positions[e.0 as usize], positions[e.1 as usize]);
    LoopPoint {
        position: pa + (pb - pa) * t,
        edge: e,
        t,
    }
}

/// Chains directed segments into loops; chains that cannot close are returned open, from their
/// true start (an edge no segment leads to). Segments are matched through `head`, one slot per
/// vertex (all `NONE`, and left so; at least one past every vertex an edge names): the segments
/// entering through an edge are listed at its lower-numbered vertex, so finding one reads a list
/// of the few crossing edges there (this is the hot loop of a 200-plane slice).
fn chain(
    segments: &[Segment],
    head: &mut [u32],
    point: impl Fn((u32, u32)) -> LoopPoint,
) -> Vec<SliceLoop> {
    let n = segments.len();
    // Listed in reverse so each list runs in segment order: the first segment entering through
    // an edge is the one found.
    let mut link = vec![NONE; n];
    for (i, s) in segments.iter().enumerate().rev() {
        let a = s.0.0 as usize;
        link[i] = head[a];
        head[a] = i as u32;
    }
    let find = |e: (u32, u32)| -> Option<u32> {
        let mut i = *head.get(e.0 as usize)?;
        while i != NONE {
            if segments[i as usize].0 == e {
                return Some(i);
            }
            i = link[i as usize];
        }
        None
    };
    let mut next = vec![NONE; n];
    let mut has_pred = vec![false; n];
    for (i, s) in segments.iter().enumerate() {
        if let Some(j) = find(s.1) {
            next[i] = j;
            has_pred[j as usize] = true;
        }
    }
    for s in segments {
        head[s.0.0 as usize] = NONE;
    }
    let mut used = vec![false; n];
    let mut loops = Vec::new();
    let order = (0..n)
        .filter(|&i| !has_pred[i])
        .chain((0..n).filter(|&i| has_pred[i]));
    // Points gathered in one buffer, each loop's copied out at its size.
    let mut pts = Vec::new();
    for s in order {
        if used[s] {
            continue;
        }
        pts.clear();
        pts.push(point(segments[s].0));
        let mut cur = s;
        let mut closed = false;
        loop {
            used[cur] = true;
            let nx = next[cur];
            if nx == u32::MAX {
                // An open end: the last point is where the surface leaves the plane's reach.
                pts.push(point(segments[cur].1));
                break;
            }
            if nx as usize == s {
                closed = true;
                break;
            }
            if used[nx as usize] {
                break;
            }
            pts.push(point(segments[nx as usize].0));
            cur = nx as usize;
        }
        loops.push(SliceLoop {
            points: pts.clone(),
            closed,
        });
    }
    loops
}

/// The raw triangle/plane segments at many heights (no chaining): for each height, the
/// segments as point pairs. One pass over the triangles; each finds its planes by binary search
/// in the sorted `heights`.
pub fn horizontal_segments(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    heights: &[f32],
) -> Vec<Vec<Segment>> {
    let d: Vec<f32> = positions.iter().map(|p| p.y).collect();
    horizontal_segments_of(&d, triangles, heights)
}

/// The spacing of sorted values (heights, knots), for answering how many of them lie at or below
/// a value, or below it, from a guess at even spacing walked to the exact place: a binary
/// search's unpredictable branches cost more than the rest of slicing a triangle. Values that
/// are not evenly spaced are still answered exactly (after a few steps, by a binary search).
pub(crate) struct Spacing {
    base: f32,
    per_step: f32,
}

impl Spacing {
    pub(crate) fn of(h: &[f32]) -> Spacing {
        let (base, span) = match (h.first(), h.last()) {
            (Some(&a), Some(&b)) => (a, b - a),
            _ => (0.0, 0.0),
        };
        let per_step = if h.len() > 1 && span > 0.0 && span.is_finite() {
            (h.len() - 1) as f32 / span
        } else {
            0.0
        };
        Spacing { base, per_step }
    }

    /// `h.partition_point(|&v| v <= x)` for the `h` this spacing is of.
    #[inline]
    pub(crate) fn count(&self, h: &[f32], x: f32) -> usize {
        self.prefix(h, x, |v| v <= x)
    }

    /// `h.partition_point(|&v| v < x)` for the `h` this spacing is of.
    #[inline]
    pub(crate) fn count_below(&self, h: &[f32], x: f32) -> usize {
        self.prefix(h, x, |v| v < x)
    }

    /// How many of `h` lead with `inside` true (a prefix, `h` being sorted).
    #[inline]
    fn prefix(&self, h: &[f32], x: f32, inside: impl Fn(f32) -> bool) -> usize {
        let n = h.len();
        // None inside (x below the first, or NaN), or all.
        if n == 0 || !inside(h[0]) {
            return 0;
        }
        if inside(h[n - 1]) {
            return n;
        }
        // The answer is in 1..n, and the walk stays there.
        let guess = ((x - self.base) * self.per_step) as usize + 1;
        let mut i = guess.clamp(1, n - 1);
        for _ in 0..4 {
            if !inside(h[i - 1]) {
                i -= 1;
            } else if inside(h[i]) {
                i += 1;
            } else {
                return i;
            }
        }
        if inside(h[i - 1]) && !inside(h[i]) {
            i
        } else {
            h.partition_point(|&v| inside(v))
        }
    }
}

fn horizontal_segments_of(d: &[f32], triangles: &[[u32; 3]], heights: &[f32]) -> Vec<Vec<Segment>> {
    if !heights.windows(2).all(|w| w[0] <= w[1]) {
        // Unsorted heights: slice them in order, hand the results back in the caller's order.
        let mut order: Vec<usize> = (0..heights.len()).collect();
        // NaNs (which no plane can be at) last, whatever their sign bit.
        order.sort_by(|&a, &b| {
            let (x, y) = (heights[a], heights[b]);
            x.is_nan().cmp(&y.is_nan()).then(x.total_cmp(&y))
        });
        let sorted: Vec<f32> = order.iter().map(|&i| heights[i]).collect();
        let mut by_sorted = segments_at_sorted(d, triangles, &sorted).into_iter();
        let mut out = vec![Vec::new(); heights.len()];
        for &i in &order {
            out[i] = by_sorted.next().unwrap_or_default();
        }
        return out;
    }
    segments_at_sorted(d, triangles, heights)
}

/// `horizontal_segments_of` for `heights` in order (NaNs, if any, last).
fn segments_at_sorted(d: &[f32], triangles: &[[u32; 3]], heights: &[f32]) -> Vec<Vec<Segment>> {
    // Each triangle's runs of planes and their segments, then every plane's vector made at its
    // exact size (growing them as segments come costs more than the segments).
    let n = d.len();
    let mut runs: Vec<(u32, u32, Segment)> = Vec::with_capacity(triangles.len() * 2);
    let mut count = vec![0i64; heights.len() + 1];
    let spacing = Spacing::of(heights);
    for t in triangles {
        if t.iter().any(|&v| v as usize >= n) {
            continue;
        }
        let mut ys = t.map(|v| d[v as usize]);
        ys.sort_unstable_by(f32::total_cmp);
        let [lo, mid, hi] = ys;
        // Planes h with lo < h <= hi cross the triangle (a vertex at h counts as above). Those
        // with h <= mid have the two upper corners above, the rest only the top one: the same
        // segment all through each run, found once (at the run's top, which it contains).
        let first = spacing.count(heights, lo);
        let split = spacing.count(heights, mid);
        let last = spacing.count(heights, hi);
        for (run, level) in [(first..split, mid), (split..last, hi)] {
            if run.is_empty() {
                continue;
            }
            if let Some(seg) = segment_of(t, d, level) {
                count[run.start] += 1;
                count[run.end] -= 1;
                runs.push((run.start as u32, run.end as u32, seg));
            }
        }
    }
    let mut per_plane: Vec<Vec<Segment>> = Vec::with_capacity(heights.len());
    let mut open = 0i64;
    for c in &count[..heights.len()] {
        open += c;
        per_plane.push(Vec::with_capacity(open as usize));
    }
    for &(start, end, seg) in &runs {
        for plane in &mut per_plane[start as usize..end as usize] {
            plane.push(seg);
        }
    }
    per_plane
}

/// Slices with every horizontal plane y = `heights[k]` in one sweep; loops per plane.
pub fn slice_horizontal(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    heights: &[f32],
) -> Vec<Vec<SliceLoop>> {
    let d: Vec<f32> = positions.iter().map(|p| p.y).collect();
    let planes = horizontal_segments_of(&d, triangles, heights);
    let mut head = vec![NONE; planes.iter().map(|p| head_size(p)).max().unwrap_or(0)];
    planes
        .into_iter()
        .zip(heights)
        .map(|(segs, &h)| chain(&segs, &mut head, |e| crossing_point(positions, &d, h, e)))
        .collect()
}

pub fn polygon_area(p: &[DVec2]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i].perp_dot(p[(i + 1) % n])).sum::<f64>() * 0.5
}

/// `segments` + 1 points evenly spaced along the open polyline `points` by arc length, its ends
/// kept (a polyline of fewer than two points comes back as its one point, repeated).
pub fn resample_polyline(points: &[DVec2], segments: usize) -> Vec<DVec2> {
    if points.len() < 2 {
        return vec![points.first().copied().unwrap_or_default(); segments + 1];
    }
    let total: f64 = points.windows(2).map(|w| w[0].distance(w[1])).sum();
    let mut out = Vec::with_capacity(segments + 1);
    let (mut i, mut into) = (0usize, 0.0f64);
    for k in 0..=segments {
        let want = total * k as f64 / segments.max(1) as f64;
        while i + 2 < points.len() && into + points[i].distance(points[i + 1]) < want {
            into += points[i].distance(points[i + 1]);
            i += 1;
        }
        let seg = points[i].distance(points[i + 1]).max(1e-12);
        out.push(points[i].lerp(points[i + 1], ((want - into) / seg).clamp(0.0, 1.0)));
    }
    out
}

fn closed_length(p: &[DVec2]) -> f64 {
    let n = p.len();
    if n < 2 {
        return 0.0;
    }
    (0..n).map(|i| (p[(i + 1) % n] - p[i]).length()).sum()
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut p: Vec<DVec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut h: Vec<DVec2> = Vec::with_capacity(p.len() * 2);
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2
                && (h[h.len() - 1] - h[h.len() - 2]).perp_dot(q - h[h.len() - 2]) <= 0.0
            {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

pub fn point_in_polygon(poly: &[DVec2], q: DVec2) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            inside = !inside;
        }
    }
    inside
}

/// Slice chains with fragments joined: open chains whose ends lie within `tol` of each other
/// are chained end to end (a scan's holes and a mesh's unwelded seams break loops); a chain
/// whose two ends then meet within `tol` counts as closed.
pub fn join_chains(loops: Vec<SliceLoop>, tol: f32) -> Vec<SliceLoop> {
    let (mut closed, mut open): (Vec<SliceLoop>, Vec<SliceLoop>) =
        loops.into_iter().partition(|l| l.closed);
    while let Some(mut cur) = open.pop() {
        loop {
            let end = cur.points.last().expect("points").position;
            let start = cur.points[0].position;
            if cur.points.len() > 2 && end.distance(start) < tol {
                cur.closed = true;
                break;
            }
            // The open chain with an end nearest this chain's end.
            let best = open
                .iter()
                .enumerate()
                .flat_map(|(i, l)| {
                    [
                        (i, false, l.points[0].position.distance(end)),
                        (
                            i,
                            true,
                            l.points.last().expect("points").position.distance(end),
                        ),
                    ]
                })
                .filter(|c| c.2 < tol)
                .min_by(|a, b| a.2.total_cmp(&b.2));
            match best {
                Some((i, reversed, _)) => {
                    let mut next = open.swap_remove(i);
                    if reversed {
                        next.points.reverse();
                    }
                    cur.points.extend(next.points);
                }
                None => break,
            }
        }
        closed.push(cur);
    }
    closed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    #[test]
    fn cylinder_slices_into_one_closed_loop_of_its_polygon_perimeter() {
        let (r, n) = (0.15f32, 64usize);
        let c = cylinder(r, 1.0, n, 8);
        let plane = Plane::horizontal(0.43);
        let loops = slice(&c.positions, &c.triangles, &plane);
        assert_eq!(loops.len(), 1);
        assert!(loops[0].closed);
        let exact = 2.0 * n as f64 * r as f64 * (std::f64::consts::PI / n as f64).sin();
        assert!(
            (loops[0].perimeter() - exact).abs() / exact < 1e-6,
            "{} vs {exact}",
            loops[0].perimeter()
        );
        assert!((loops[0].hull_perimeter(&plane) - exact).abs() / exact < 1e-6);
    }

    #[test]
    fn plane_through_vertices_still_closes() {
        let c = cylinder(0.1, 1.0, 32, 4);
        let loops = slice(&c.positions, &c.triangles, &Plane::horizontal(0.5)); // a ring of vertices
        assert_eq!(loops.len(), 1);
        assert!(loops[0].closed);
    }

    #[test]
    fn unsorted_heights_come_back_in_their_order() {
        let c = cylinder(0.1, 1.0, 16, 4);
        let r = slice_horizontal(&c.positions, &c.triangles, &[0.9, 0.1, 2.0, 0.5]);
        assert_eq!(r.iter().map(Vec::len).collect::<Vec<_>>(), vec![1, 1, 0, 1]);
        // A NaN height (of either sign) cuts nothing and spoils no other plane.
        let nan = [0.9, -f32::NAN, 0.1, f32::NAN, 0.5];
        let r = slice_horizontal(&c.positions, &c.triangles, &nan);
        assert_eq!(
            r.iter().map(Vec::len).collect::<Vec<_>>(),
            vec![1, 0, 1, 0, 1]
        );
        let one = slice(&c.positions, &c.triangles, &Plane::horizontal(0.5));
        assert!((r[4][0].perimeter() - one[0].perimeter()).abs() < 1e-9);
    }

    #[test]
    fn counting_heights_at_or_below_and_below_matches_a_binary_search() {
        let even: Vec<f32> = (0..50).map(|k| 0.1 + 0.02 * k as f32).collect();
        let uneven: Vec<f32> = vec![-1.0, -1.0, -0.5, 0.0, 0.0, 0.0, 0.01, 0.3, 2.0, 2.0, 9.0];
        let one = [0.5f32];
        for h in [&even[..], &uneven[..], &one[..], &[]] {
            let s = Spacing::of(h);
            let mut xs: Vec<f32> = h.to_vec();
            xs.extend((0..400).map(|k| -2.0 + 0.03 * k as f32));
            xs.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
            xs.extend(h.iter().map(|v| v.next_up()));
            for x in xs {
                assert_eq!(
                    s.count(h, x),
                    h.partition_point(|&v| v <= x),
                    "{x} in {h:?}"
                );
                assert_eq!(
                    s.count_below(h, x),
                    h.partition_point(|&v| v < x),
                    "{x} in {h:?}"
                );
            }
        }
    }

    #[test]
    fn batch_slicing_equals_one_plane_at_a_time() {
        let c = cylinder(0.12, 1.0, 40, 13);
        let heights: Vec<f32> = (0..37).map(|k| (k as f32 + 0.5) / 37.0).collect();
        let batch = slice_horizontal(&c.positions, &c.triangles, &heights);
        for (k, &h) in heights.iter().enumerate() {
            let one = slice(&c.positions, &c.triangles, &Plane::horizontal(h));
            assert_eq!(batch[k].len(), one.len());
            assert!((batch[k][0].perimeter() - one[0].perimeter()).abs() < 1e-9);
            let exact = 2.0 * 40.0 * 0.12f64 * (std::f64::consts::PI / 40.0).sin();
            assert!((batch[k][0].perimeter() - exact).abs() / exact < 1e-6);
        }
    }

    /// An L of two unequal legs resampled: the points equally spaced along it, the corner where
    /// the arc length says, the ends kept.
    #[test]
    fn a_polyline_resamples_evenly_along_its_length() {
        let l = [DVec2::ZERO, DVec2::new(3.0, 0.0), DVec2::new(3.0, 1.0)];
        let r = resample_polyline(&l, 8);
        assert_eq!(r.len(), 9);
        assert_eq!((r[0], r[8]), (l[0], l[2]));
        assert!(r[6].distance(l[1]) < 1e-12);
        for w in r.windows(2) {
            assert!((w[0].distance(w[1]) - 0.5).abs() < 1e-12);
        }
        assert_eq!(resample_polyline(&[DVec2::X], 2), vec![DVec2::X; 3]);
    }

    #[test]
    fn hull_of_square_with_inner_points() {
        let pts = [
            DVec2::ZERO,
            DVec2::X,
            DVec2::ONE,
            DVec2::Y,
            DVec2::splat(0.5),
            DVec2::new(0.5, 0.0),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!((polygon_area(&h) - 1.0).abs() < 1e-12);
    }
}
