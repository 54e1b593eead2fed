//! Cloth against cloth: every cloth vertex kept `gap` away from the layers of cloth above or
//! under it, on the side it was on (the 大襟's right front over the left, a lowered sleeve
//! against the trunk, a collar against its neckline).
//!
//! A vertex–triangle contact with a remembered side (Bridson, Fedkiw & Anderson 2002, "Robust
//! treatment of collisions, contact and friction for cloth animation", their proximity test
//! and repulsion; as a position-based inequality constraint, Müller, Heidelberger, Hennix &
//! Ratcliff 2007, "Position based dynamics", §4.4): once a frame each candidate pair is given
//! the triangle's plane and the vertex's foot on it, and the side of that plane the vertex is
//! on; every substep the vertex is kept `gap` on that side, the triangle's corners moved the
//! other way by their share (their barycentric weights and masses), so momentum is kept.
//!
//! The candidates are searched for in a spatial hash (Teschner, Heidelberger, Müller,
//! Pomeranets & Gross 2003, "Optimized spatial hashing for collision detection of deformable
//! objects") of the triangles' boxes swept through the frame's motion (each vertex moves its
//! speed times the frame), out to [`REACH`] beyond the gap, so a pair closing fast is caught
//! before it crosses. The search is made again only round the vertices that have moved a
//! quarter of the reach since they were last searched round (all of them when a third have):
//! any other pair was looked at with both its sides within half the reach of where they are,
//! so cloth at rest costs almost nothing. A triangle is never in contact with a vertex within
//! [`RINGS`] edges of its corners (the cloth's own edges and hinges hold those), and a vertex
//! only with a triangle it lies over or under (its foot inside the triangle, not beside it in
//! the same sheet).
//!
//! Not handled: edge against edge (two edges crossing with every vertex clear of the other's
//! triangles); with the cloth's edges a few times the gap, this is rare, and the drape's
//! report counts the crossing triangle pairs before and after. The reach was measured: 6 mm
//! was a sixth quicker than 9 mm and left 17 new crossings on a loose cardigan, 9 mm none.

use glam::DVec3;

/// A triangle is not in contact with a vertex this many edges or fewer from a corner of it
/// (the cloth's own edges and hinges hold those apart; a sharp bend in one sheet would
/// otherwise count as two layers).
const RINGS: usize = 2;
/// How far beyond the gap the search looks (m).
pub(super) const REACH: f64 = 0.009;
/// A foot this far outside a triangle (in barycentric weight) still counts as over it, so a
/// vertex over the edge between two triangles is held by both.
const OVER: f64 = 0.05;

/// A vertex and a triangle it lies over or under, and the side it is to stay on (`up`: the side
/// the triangle's normal points to), remembered from when the pair was first found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Pair {
    v: u32,
    t: u32,
    up: bool,
}

/// The side `old` (sorted) remembers for vertex `v` over triangle `t`.
fn remembered(old: &[Pair], v: u32, t: u32) -> Option<bool> {
    old.binary_search_by(|p| (p.v, p.t).cmp(&(v, t)))
        .ok()
        .map(|i| old[i].up)
}

/// A vertex held on its side of a triangle for a frame: `n · (x_v − Σ bᵢ xᵢ) ≥ gap`, `n` the
/// triangle's unit normal turned to the vertex's side.
struct Held {
    v: u32,
    t: [u32; 3],
    b: [f64; 3],
    n: DVec3,
    /// The vertex's share of a correction, and each corner's (mass and weight folded in).
    cv: f64,
    ct: [f64; 3],
}

pub(super) struct SelfContact {
    gap: f64,
    /// For each vertex, the sorted vertices within [`RINGS`] edges of it (compressed rows).
    near_start: Vec<u32>,
    near: Vec<u32>,
    /// The vertices on cloth triangles.
    simulated: Vec<u32>,
    /// Pairs (vertex, triangle) within the reach at the last search, and where the vertices
    /// were then.
    candidates: Vec<Pair>,
    searched_at: Vec<DVec3>,
    held: Vec<Held>,
    /// How far each vertex moves this frame at its speed (m).
    motion: Vec<f64>,
}

impl SelfContact {
    /// For the cloth's `triangles` over vertices `x`.
    pub(super) fn new(x: &[glam::Vec3], triangles: &[[u32; 3]], gap: f64) -> SelfContact {
        let next = super::ties::edge_graph(x, triangles);
        let (mut near_start, mut near) = (vec![0u32], Vec::new());
        let mut these = Vec::new();
        for v in 0..x.len() {
            these.clear();
            these.push(v as u32);
            let mut from = 0;
            for _ in 0..RINGS {
                let to = these.len();
                for k in from..to {
                    let u = these[k] as usize;
                    these.extend(next[u].iter().map(|&(w, _)| w));
                }
                from = to;
            }
            these.sort_unstable();
            these.dedup();
            near.extend_from_slice(&these);
            near_start.push(near.len() as u32);
        }
        let mut on = vec![false; x.len()];
        for t in triangles {
            for &v in t {
                on[v as usize] = true;
            }
        }
        SelfContact {
            gap,
            near_start,
            near,
            simulated: (0..x.len() as u32).filter(|&v| on[v as usize]).collect(),
            candidates: Vec::new(),
            searched_at: Vec::new(),
            held: Vec::new(),
            motion: Vec::new(),
        }
    }

    /// A corner of `t` is `v` or within [`RINGS`] edges of it.
    fn near_in_cloth(&self, v: u32, t: &[u32; 3]) -> bool {
        let near = &self.near
            [self.near_start[v as usize] as usize..self.near_start[v as usize + 1] as usize];
        t.iter().any(|c| near.binary_search(c).is_ok())
    }

    /// The frame's contacts: the candidates searched for again round every vertex that may
    /// have moved past them by the end of this frame of `dt` s (velocities `vel`), then each
    /// one's plane and side.
    pub(super) fn refresh(
        &mut self,
        x: &[DVec3],
        tris: &[[u32; 3]],
        vel: &[DVec3],
        inv_mass: &[f64],
        dt: f64,
    ) {
        self.motion.clear();
        self.motion.extend(vel.iter().map(|v| v.length() * dt));
        if self.searched_at.is_empty() {
            self.search(x, tris, vel, dt);
        } else {
            // A vertex farther than a quarter of the reach from where it was last searched
            // round by the frame's end: the pairs it is in are searched for again. Any other
            // pair's two sides each moved less than half the reach since both were last
            // looked at together, so it cannot have come from beyond the reach into the gap.
            let moved: Vec<u32> = self
                .simulated
                .iter()
                .copied()
                .filter(|&v| {
                    let i = v as usize;
                    x[i].distance(self.searched_at[i]) + self.motion[i] >= REACH / 4.0
                })
                .collect();
            if moved.len() * 3 > self.simulated.len() {
                self.search(x, tris, vel, dt);
            } else if !moved.is_empty() {
                self.search_round(x, tris, &moved);
            }
        }
        self.held.clear();
        let look = self.gap + REACH;
        for p in &self.candidates {
            let tri = tris[p.t as usize];
            if let Some(h) = held(x, inv_mass, p, tri, look) {
                self.held.push(h);
            }
        }
    }

    /// The most a corner of triangle `t` moves this frame (m).
    fn triangle_motion(&self, t: &[u32; 3]) -> f64 {
        t.iter()
            .map(|&c| self.motion[c as usize])
            .fold(0.0, f64::max)
    }

    /// Vertex `v` and triangle `t` are a pair: not neighbours in the cloth, and `v` over or
    /// under `t` within the look and the frame's motion of the two. The pair keeps the side
    /// `old` remembers for it, else the side `v` is on now.
    fn pair(&self, x: &[DVec3], tris: &[[u32; 3]], v: u32, t: u32, old: &[Pair]) -> Option<Pair> {
        let tri = tris[t as usize];
        if self.near_in_cloth(v, &tri) {
            return None;
        }
        let look = self.gap + REACH + self.motion[v as usize] + self.triangle_motion(&tri);
        let (_, _, d) = over(x[v as usize], tri.map(|i| x[i as usize]))?;
        (d.abs() < look).then(|| Pair {
            v,
            t,
            up: remembered(old, v, t).unwrap_or(d > 0.0),
        })
    }

    /// Every pair: the triangles entered in a spatial hash in every cell their box (swept
    /// through the frame's motion and grown by the look) meets, then each vertex looks in the
    /// cells of its place now and at the frame's end.
    fn search(&mut self, x: &[DVec3], tris: &[[u32; 3]], vel: &[DVec3], dt: f64) {
        self.searched_at = x.to_vec();
        let look = self.gap + REACH;
        let end = |v: u32| x[v as usize] + vel[v as usize] * dt;
        let boxes: Vec<(DVec3, DVec3)> = tris
            .iter()
            .map(|t| {
                let (lo, hi) = grown(x, t, look);
                let (a, b, c) = (end(t[0]), end(t[1]), end(t[2]));
                (
                    lo.min(a.min(b).min(c) - look),
                    hi.max(a.max(b).max(c) + look),
                )
            })
            .collect();
        let grid = Grid::of_boxes(&boxes, 3.0 * look);
        let old = std::mem::take(&mut self.candidates);
        let mut found = Vec::new();
        for &v in &self.simulated {
            let (p, q) = (x[v as usize], end(v));
            let (plo, phi) = (p.min(q), p.max(q));
            let (sp, sq) = (grid.slot(grid.key(p)), grid.slot(grid.key(q)));
            for s in [sp, sq] {
                for &t in grid.in_slot(s) {
                    let (lo, hi) = boxes[t as usize];
                    if phi.cmpge(lo).all() && plo.cmple(hi).all() {
                        found.extend(self.pair(x, tris, v, t, &old));
                    }
                }
                if sq == sp {
                    break;
                }
            }
        }
        // A triangle entered twice in one slot (two of its cells hashed alike) once.
        found.sort_unstable();
        found.dedup_by_key(|p| (p.v, p.t));
        self.candidates = found;
    }

    /// The pairs of the vertices in `moved` and of the triangles they are corners of, searched
    /// for again; the others kept.
    fn search_round(&mut self, x: &[DVec3], tris: &[[u32; 3]], moved: &[u32]) {
        let look = self.gap + REACH;
        let fastest = self
            .simulated
            .iter()
            .map(|&v| self.motion[v as usize])
            .fold(0.0, f64::max);
        let mut is_moved = vec![false; x.len()];
        for &v in moved {
            is_moved[v as usize] = true;
            self.searched_at[v as usize] = x[v as usize];
        }
        let tri_moved = |t: &[u32; 3]| t.iter().any(|&c| is_moved[c as usize]);
        // The pairs searched for again are those with a moved side: their sides are
        // remembered from them (in order, as the candidates are).
        let (old, kept): (Vec<Pair>, Vec<Pair>) = std::mem::take(&mut self.candidates)
            .into_iter()
            .partition(|p| is_moved[p.v as usize] || tri_moved(&tris[p.t as usize]));
        self.candidates = kept;
        let mut found = Vec::new();
        // The moved vertices against every triangle: the triangles by their centres, in
        // cells of the look, the frame's motion and the reach of their corners from their
        // centres, so those within the look of a point are in the 27 cells round it; the 95
        // in 100 of shortest reach in one hash, the rest in a hash of cells of theirs.
        let centres: Vec<(DVec3, f64)> = tris
            .iter()
            .map(|t| {
                let c = t.map(|v| x[v as usize]);
                let m = (c[0] + c[1] + c[2]) / 3.0;
                (m, c.iter().map(|p| p.distance(m)).fold(0.0f64, f64::max))
            })
            .collect();
        let mut reach: Vec<f64> = centres.iter().map(|c| c.1).collect();
        let (r95, rmax) = if reach.is_empty() {
            (0.0, 0.0)
        } else {
            let rmax = reach.iter().copied().fold(0.0, f64::max);
            let k = (reach.len() * 95 / 100).min(reach.len() - 1);
            (*reach.select_nth_unstable_by(k, f64::total_cmp).1, rmax)
        };
        let (mut short, mut long) = (Vec::new(), Vec::new());
        for (t, c) in centres.iter().enumerate() {
            if c.1 <= r95 {
                short.push(t as u32)
            } else {
                long.push(t as u32)
            }
        }
        let at: Vec<DVec3> = centres.iter().map(|c| c.0).collect();
        let tiers = [
            Grid::of_points(&short, &at, look + r95 + 2.0 * fastest),
            Grid::of_points(&long, &at, look + rmax + 2.0 * fastest),
        ];
        for &v in moved {
            let p = x[v as usize];
            let mut check = |t: u32| {
                let tri = &tris[t as usize];
                let reach = look
                    + centres[t as usize].1
                    + self.motion[v as usize]
                    + self.triangle_motion(tri);
                if at[t as usize].distance(p) <= reach {
                    found.extend(self.pair(x, tris, v, t, &old));
                }
            };
            for tier in &tiers {
                tier.around(p, &mut check);
            }
        }
        // The triangles with a moved corner against every vertex.
        let vertices = Grid::of_points(&self.simulated, x, 2.0 * look);
        for (t, tri) in tris.iter().enumerate() {
            if !tri_moved(tri) {
                continue;
            }
            let (lo, hi) = grown(x, tri, look + self.triangle_motion(tri));
            vertices.within(
                lo - DVec3::splat(fastest),
                hi + DVec3::splat(fastest),
                |v| {
                    let m = DVec3::splat(self.motion[v as usize]);
                    if inside(x[v as usize], lo - m, hi + m) {
                        found.extend(self.pair(x, tris, v, t as u32, &old));
                    }
                },
            );
        }
        self.candidates.extend(found);
        self.candidates.sort_unstable();
        self.candidates.dedup_by_key(|p| (p.v, p.t));
    }

    /// One pass over the frame's contacts: each vertex back to `gap` on its side.
    #[inline(always)]
    pub(super) fn solve(&self, x: &mut [DVec3]) {
        for h in &self.held {
            let [i, j, k] = h.t.map(|v| v as usize);
            let v = h.v as usize;
            let foot = x[i] * h.b[0] + x[j] * h.b[1] + x[k] * h.b[2];
            let c = h.n.dot(x[v] - foot) - self.gap;
            if c >= 0.0 {
                continue;
            }
            let push = h.n * c;
            x[v] -= push * h.cv;
            x[i] += push * h.ct[0];
            x[j] += push * h.ct[1];
            x[k] += push * h.ct[2];
        }
    }

    /// How many contacts this frame holds.
    pub(super) fn held_count(&self) -> usize {
        self.held.len()
    }
}

/// Triangle `t`'s box grown by `by`.
fn grown(x: &[DVec3], t: &[u32; 3], by: f64) -> (DVec3, DVec3) {
    let [a, b, c] = t.map(|v| x[v as usize]);
    (
        a.min(b).min(c) - DVec3::splat(by),
        a.max(b).max(c) + DVec3::splat(by),
    )
}

fn inside(p: DVec3, lo: DVec3, hi: DVec3) -> bool {
    !(p.cmplt(lo).any() || p.cmpgt(hi).any())
}

/// A spatial hash (Teschner et al. 2003): items by the cells of `cell` metres they are in,
/// the cells hashed into a power-of-two table, counting-sorted into one array.
struct Grid {
    cell: f64,
    bits: u32,
    start: Vec<u32>,
    entries: Vec<u32>,
}

impl Grid {
    fn key(&self, p: DVec3) -> glam::IVec3 {
        (p / self.cell).floor().as_ivec3()
    }

    fn slot(&self, k: glam::IVec3) -> usize {
        let h = (k.x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (k.y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (k.z as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        (h >> (64 - self.bits)) as usize
    }

    /// `items` entries, entry `i` in the cells `cells(i)` names.
    fn build(
        items: usize,
        entries_hint: usize,
        cell: f64,
        cells: impl Fn(&Grid, usize, &mut dyn FnMut(usize)),
    ) -> Grid {
        let bits = entries_hint.max(2).next_power_of_two().trailing_zeros();
        let size = 1usize << bits;
        let mut grid = Grid {
            cell,
            bits,
            start: vec![0; size + 1],
            entries: Vec::new(),
        };
        let mut count = vec![0u32; size + 1];
        for i in 0..items {
            cells(&grid, i, &mut |s| count[s + 1] += 1);
        }
        for i in 0..size {
            count[i + 1] += count[i];
        }
        grid.start = count.clone();
        let mut entries = vec![0u32; count[size] as usize];
        for i in 0..items {
            cells(&grid, i, &mut |s| {
                entries[count[s] as usize] = i as u32;
                count[s] += 1;
            });
        }
        grid.entries = entries;
        grid
    }

    /// Boxes, each in every cell it meets; entries are box indices.
    fn of_boxes(boxes: &[(DVec3, DVec3)], cell: f64) -> Grid {
        Grid::build(boxes.len(), 4 * boxes.len(), cell, |g, i, f| {
            let (lo, hi) = (g.key(boxes[i].0), g.key(boxes[i].1));
            for kx in lo.x..=hi.x {
                for ky in lo.y..=hi.y {
                    for kz in lo.z..=hi.z {
                        f(g.slot(glam::IVec3::new(kx, ky, kz)));
                    }
                }
            }
        })
    }

    /// The vertices `ids` at their places in `x`; entries are the vertex ids.
    fn of_points(ids: &[u32], x: &[DVec3], cell: f64) -> Grid {
        let mut g = Grid::build(ids.len(), 2 * ids.len(), cell, |g, i, f| {
            f(g.slot(g.key(x[ids[i] as usize])))
        });
        for e in &mut g.entries {
            *e = ids[*e as usize];
        }
        g
    }

    /// The entries of slot `s` (the cells hashed to it).
    fn in_slot(&self, s: usize) -> &[u32] {
        &self.entries[self.start[s] as usize..self.start[s + 1] as usize]
    }

    /// The entries of the 27 cells round the one `p` is in.
    fn around(&self, p: DVec3, mut f: impl FnMut(u32)) {
        let k = self.key(p);
        self.within_keys(k - glam::IVec3::ONE, k + glam::IVec3::ONE, &mut f);
    }

    /// The entries of every cell the box meets.
    fn within(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(u32)) {
        self.within_keys(self.key(lo), self.key(hi), &mut f);
    }

    fn within_keys(&self, lo: glam::IVec3, hi: glam::IVec3, f: &mut impl FnMut(u32)) {
        for kx in lo.x..=hi.x {
            for ky in lo.y..=hi.y {
                for kz in lo.z..=hi.z {
                    let s = self.slot(glam::IVec3::new(kx, ky, kz));
                    for &e in &self.entries[self.start[s] as usize..self.start[s + 1] as usize] {
                        f(e);
                    }
                }
            }
        }
    }
}

/// The foot of `p` on the plane of triangle `t` if it lies over the triangle: its barycentric
/// weights, the triangle's unit normal and `p`'s signed distance along it.
pub(super) fn over(p: DVec3, t: [DVec3; 3]) -> Option<([f64; 3], DVec3, f64)> {
    let [a, b, c] = t;
    let (e1, e2) = (b - a, c - a);
    let cross = e1.cross(e2);
    let area2 = cross.length();
    if area2 < 1e-14 {
        return None;
    }
    let n = cross / area2;
    let r = p - a;
    let d = n.dot(r);
    let foot = r - n * d;
    // Barycentric weights of the foot: its areas against the others' over the whole.
    let wb = foot.cross(e2).dot(n) / area2;
    let wc = e1.cross(foot).dot(n) / area2;
    let w = [1.0 - wb - wc, wb, wc];
    if w.iter().any(|&w| w < -OVER) {
        return None;
    }
    Some((w, n, d))
}

/// The contact of pair `p` (its triangle's corners `t`) for a frame, if its vertex lies over
/// or under the triangle, on its side or crossed to the other by less than `look`.
fn held(x: &[DVec3], inv_mass: &[f64], p: &Pair, t: [u32; 3], look: f64) -> Option<Held> {
    let v = p.v;
    let corners = t.map(|i| x[i as usize]);
    let (w, n, d) = over(x[v as usize], corners)?;
    let n = if p.up { n } else { -n };
    if (if p.up { d } else { -d }) < -look {
        return None;
    }
    // Weights of a foot a little outside, clamped onto the triangle.
    let mut b = w.map(|w| w.max(0.0));
    let sum: f64 = b.iter().sum();
    b = b.map(|w| w / sum);
    let wv = inv_mass[v as usize];
    let wt = t.map(|i| inv_mass[i as usize]);
    let denom = wv + (0..3).map(|i| b[i] * b[i] * wt[i]).sum::<f64>();
    if denom <= 0.0 {
        return None;
    }
    Some(Held {
        v,
        t,
        b,
        n,
        cv: wv / denom,
        ct: std::array::from_fn(|i| b[i] * wt[i] / denom),
    })
}
