//! Fusion of depth frames into one surface: a truncated signed distance field (TSDF) on voxels
//! allocated in blocks only where a frame saw something (Curless and Levoy's running average,
//! the block layout of Open3D's `VoxelBlockGrid`). Each frame adds, at every voxel within the
//! truncation band in front of or just behind its depth, the clamped distance along the camera
//! axis `min(1, (d − z) / trunc)` with weight 1. The surface is the zero level set, polygonised
//! by marching cubes on the voxels seen at least `min_weight` times (the rest are NaN, so the
//! mesh ends where the scan saw nothing), then cleaned: the largest piece kept, small holes closed.

use super::depth::{DepthFrame, Intrinsics};
use crate::geom::marching::{Grid, marching_cubes};
use crate::geom::mesh::{Buckets, TriMesh, vertex_neighbours};
use glam::{DMat4, IVec3, Vec3};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Voxels along a block's side.
pub const BLOCK: i32 = 8;
const B3: usize = (BLOCK * BLOCK * BLOCK) as usize;
/// Voxels in a block's row.
const ROW: usize = BLOCK as usize;

#[derive(Clone, Copy, Debug)]
pub struct TsdfParams {
    /// Voxel size (m).
    pub voxel: f32,
    /// Truncation distance (m), a few voxels.
    pub trunc: f32,
    /// Depths beyond this (m) are ignored.
    pub depth_trunc: f32,
    /// The running average's weight stops growing here, so late frames still count.
    pub max_weight: f32,
}

impl Default for TsdfParams {
    fn default() -> Self {
        TsdfParams {
            voxel: 0.005,
            trunc: 0.02,
            depth_trunc: 3.0,
            max_weight: 64.0,
        }
    }
}

struct Block {
    tsdf: [f32; B3],
    weight: [f32; B3],
}

/// A small, fast hash for block coordinates (the std SipHash is built for hostile keys).
#[derive(Default)]
struct CoordHasher(u64);
impl Hasher for CoordHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ b as u64).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }
    fn write_i32(&mut self, i: i32) {
        self.0 = (self.0.rotate_left(21) ^ i as u32 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}
type CoordMap<V> = HashMap<IVec3, V, BuildHasherDefault<CoordHasher>>;

pub struct Tsdf {
    pub params: TsdfParams,
    index: CoordMap<u32>,
    keys: Vec<IVec3>,
    blocks: Vec<Block>,
    frames: usize,
}

/// One frame's depth in metres (0 = no measurement), as the fusion reads it.
pub struct DepthMetres<'a> {
    pub intrinsics: Intrinsics,
    pub metres: &'a [f32],
}

impl<'a> DepthMetres<'a> {
    /// The frame's raw depth converted (into `buf`, reused between frames).
    pub fn of(frame: &DepthFrame, buf: &'a mut Vec<f32>) -> DepthMetres<'a> {
        let s = 1.0 / frame.scale as f32;
        buf.clear();
        buf.extend(frame.depth.iter().map(|&d| d as f32 * s));
        DepthMetres {
            intrinsics: frame.intrinsics,
            metres: buf,
        }
    }
}

impl Tsdf {
    pub fn new(params: TsdfParams) -> Tsdf {
        Tsdf {
            params,
            index: CoordMap::default(),
            keys: Vec::new(),
            blocks: Vec::new(),
            frames: 0,
        }
    }

    pub fn block_count(&self) -> usize {
        self.blocks.len()
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Fuses one frame seen from `camera_to_world` (OpenCV camera axes).
    pub fn integrate(&mut self, depth: &DepthMetres, camera_to_world: &DMat4) {
        let k = depth.intrinsics;
        let (w, h) = (k.width as usize, k.height as usize);
        if depth.metres.len() != w * h {
            return;
        }
        let p = self.params;
        let to_world = camera_to_world.as_mat4();
        let block_size = p.voxel * BLOCK as f32;
        // The blocks within the band around every measured point (neighbouring pixels mostly
        // fall in the same blocks: the last range of keys is remembered).
        let mut touched: Vec<u32> = Vec::new();
        let mut seen = vec![false; self.blocks.len()];
        let mut last = (IVec3::MAX, IVec3::MAX);
        let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
        for v in 0..h {
            for u in 0..w {
                let z = depth.metres[v * w + u];
                if z <= 0.0 || z > p.depth_trunc || !z.is_finite() {
                    continue;
                }
                let c = Vec3::new((u as f32 - cx) * z / fx, (v as f32 - cy) * z / fy, z);
                let q = to_world.transform_point3(c);
                let lo = ((q - p.trunc) / block_size).floor().as_ivec3();
                let hi = ((q + p.trunc) / block_size).floor().as_ivec3();
                if (lo, hi) == last {
                    continue;
                }
                last = (lo, hi);
                for bz in lo.z..=hi.z {
                    for by in lo.y..=hi.y {
                        for bx in lo.x..=hi.x {
                            let key = IVec3::new(bx, by, bz);
                            let i = match self.index.get(&key) {
                                Some(&i) => i,
                                None => {
                                    let i = self.blocks.len() as u32;
                                    self.index.insert(key, i);
                                    self.keys.push(key);
                                    self.blocks.push(Block {
                                        tsdf: [0.0; B3],
                                        weight: [0.0; B3],
                                    });
                                    seen.push(false);
                                    i
                                }
                            };
                            if !seen[i as usize] {
                                seen[i as usize] = true;
                                touched.push(i);
                            }
                        }
                    }
                }
            }
        }
        touched.sort_unstable();
        // Each thread updates a run of blocks of its own (split off the block array).
        let to_camera = camera_to_world.inverse().as_mat4();
        // One step along x in the camera's frame: rows of voxels are walked by adding it.
        let step_x = to_camera.x_axis * p.voxel;
        let view = View {
            to_camera,
            step_x,
            depth: depth.metres,
            w,
            h,
            k: (fx, fy, cx, cy),
            p,
        };
        let update = |key: IVec3, b: &mut Block| view.update(key, b);
        let threads = crate::par::threads().min(touched.len() / 64).max(1);
        let keys = &self.keys;
        let per = touched.len().div_ceil(threads).max(1);
        std::thread::scope(|s| {
            let mut rest: &mut [Block] = &mut self.blocks;
            let mut offset = 0usize;
            let mut work = Vec::new();
            for part in touched.chunks(per) {
                let end = *part.last().expect("non-empty chunk") as usize + 1;
                let (mine, tail) = std::mem::take(&mut rest).split_at_mut(end - offset);
                let base = offset;
                offset = end;
                rest = tail;
                work.push((part, mine, base));
            }
            let mut handles = Vec::new();
            let mut first = None;
            for (n, (part, mine, base)) in work.into_iter().enumerate() {
                let job = move || {
                    for &i in part {
                        update(keys[i as usize], &mut mine[i as usize - base]);
                    }
                };
                if n == 0 {
                    first = Some(job);
                } else {
                    handles.push(s.spawn(job));
                }
            }
            if let Some(mut job) = first {
                job();
            }
            for h in handles {
                h.join().expect("a fusion thread panicked");
            }
        });
        self.frames += 1;
    }

    /// The fused surface: marching cubes over the voxels seen at least `min_weight` times.
    pub fn extract(&self, min_weight: f32) -> TriMesh {
        if self.keys.is_empty() {
            return TriMesh::default();
        }
        let (mut lo, mut hi) = (IVec3::MAX, IVec3::MIN);
        for k in &self.keys {
            lo = lo.min(*k);
            hi = hi.max(*k);
        }
        let dims = ((hi - lo + IVec3::ONE) * BLOCK).as_uvec3();
        let mut values = vec![f32::NAN; (dims.x * dims.y * dims.z) as usize];
        for (key, b) in self.keys.iter().zip(&self.blocks) {
            let o = ((*key - lo) * BLOCK).as_uvec3();
            let mut n = 0;
            for lz in 0..BLOCK as u32 {
                for ly in 0..BLOCK as u32 {
                    let row = (((o.z + lz) * dims.y + o.y + ly) * dims.x + o.x) as usize;
                    for lx in 0..BLOCK as usize {
                        if b.weight[n] >= min_weight {
                            // No exact zero: a vertex on a grid point would make slivers.
                            let v = b.tsdf[n] * self.params.trunc;
                            values[row + lx] = if v == 0.0 { 1e-9 } else { v };
                        }
                        n += 1;
                    }
                }
            }
        }
        let grid = Grid {
            origin: (lo * BLOCK).as_vec3() * self.params.voxel,
            step: self.params.voxel,
            dims,
            values,
        };
        marching_cubes(&grid, |p| p)
    }
}

/// A closed loop that passes a vertex more than once (a rim pinched where two holes touch)
/// split there into loops that pass each vertex once, every edge in exactly one of them. A fan
/// over the pinched loop would give the spokes to the pinch vertex twice: edges of four
/// triangles.
fn simple_loops(rim: &[u32]) -> Vec<Vec<u32>> {
    let mut out = Vec::new();
    let mut stack: Vec<u32> = Vec::with_capacity(rim.len());
    let mut at: std::collections::HashMap<u32, usize> = Default::default();
    for &v in rim {
        match at.get(&v) {
            Some(&i) => {
                // The edges from v round to here close a loop of their own.
                let sub: Vec<u32> = stack.drain(i + 1..).collect();
                for u in &sub {
                    at.remove(u);
                }
                let mut l = vec![v];
                l.extend(sub);
                out.push(l);
            }
            None => {
                at.insert(v, stack.len());
                stack.push(v);
            }
        }
    }
    out.push(stack);
    out
}

/// Holes shorter round than this (m) are always closed: no opening of a garment is so small.
const SMALL_HOLE: f32 = 0.15;

/// A hole is the mouth of an opening (a garment's neck or cuff, which stays open) rather than a
/// gap the camera did not see into, in a surface that runs on across it, when its rim's faces
/// stand steeply to the lid a fan would lay (mean |cos| at most `STEEP`) and the surface runs
/// on from the rim without spreading, as a tube does (`widening` under `SPREAD`). Measured on
/// scans of the simulated rig: a cardigan's neck (the collar's inside) |cos| 0.49, widening
/// 1.04; its cuffs 0.16–0.44 and 1.01–1.02; gaps on the shoulder tops and the chest under the
/// placket 0.63–0.91 and 1.10–1.35; a body's crown 0.50–0.60 and 1.13–1.19 (a dome spreads below
/// its rim), its armpits, crotch and soles 0.75–0.94 and 1.2–1.7.
const STEEP: f32 = 0.55;
const SPREAD: f32 = 1.07;

/// How far the surface spreads from the lid's axis (through `c` along `lid`) some 12 mm on from
/// a rim (as many edge hops as `edge` fits into that), as a ratio to the rim's own distance.
fn widening(m: &TriMesh, nbrs: &Buckets<u32>, rim: &[u32], c: Vec3, lid: Vec3, edge: f32) -> f32 {
    let hops = (0.012 / edge.max(1e-4)).round().clamp(1.0, 12.0) as usize;
    let radial = |v: u32| {
        let d = m.positions[v as usize] - c;
        (d - lid * d.dot(lid)).length()
    };
    let mut seen: std::collections::HashSet<u32> = rim.iter().copied().collect();
    let mut front: Vec<u32> = rim.to_vec();
    for _ in 0..hops {
        let mut next = Vec::new();
        for &v in &front {
            for &w in nbrs.of(v as usize) {
                if seen.insert(w) {
                    next.push(w);
                }
            }
        }
        if next.is_empty() {
            break;
        }
        front = next;
    }
    let mean = |vs: &[u32]| vs.iter().map(|&v| radial(v)).sum::<f32>() / vs.len().max(1) as f32;
    mean(&front) / mean(rim).max(1e-6)
}

/// The scan's mesh made ready for use: only the largest connected piece, and every hole whose
/// rim has at most `max_hole_edges` edges closed by a fan around its centre, except the mouths
/// of openings at least `SMALL_HOLE` round (see `STEEP`: a garment's neck and cuffs stay open,
/// as the garment is).
pub fn clean(mesh: &TriMesh, max_hole_edges: usize) -> TriMesh {
    let comps = mesh.connected_components();
    let Some(largest) = comps.first() else {
        return TriMesh::default();
    };
    let mut m = mesh.submesh(largest);
    m.groups.clear();
    // Where marching cubes gave an edge more than two triangles (the two cubes beside an
    // ambiguous face both laying a triangle in it), those triangles go: the hole they leave
    // is small and closed below with the others.
    let adj = m.edge_adjacency();
    let mut drop = vec![false; m.triangles.len()];
    for faces in adj.faces_of_edge.values().filter(|f| f.len() > 2) {
        for &f in faces {
            drop[f as usize] = true;
        }
    }
    let adj = if drop.iter().any(|&d| d) {
        let keep: Vec<u32> = (0..m.triangles.len() as u32)
            .filter(|&f| !drop[f as usize])
            .collect();
        m = m.submesh(&keep);
        m.groups.clear();
        m.edge_adjacency()
    } else {
        adj
    };
    // Directed boundary edges, to tell closed rims from open chains at pinched vertices.
    let mut rim_edges = std::collections::HashSet::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if adj.faces_of_edge[&crate::geom::mesh::edge_key(a, b)].len() == 1 {
                rim_edges.insert((a, b));
            }
        }
    }
    // Each vertex's neighbours on the surface as it came (before any hole is closed), for how
    // it runs on from a rim: made at the first hole that may be a mouth (most holes are small).
    let mut nbrs: Option<Buckets<u32>> = None;
    let (vertices, faces) = (m.positions.len(), m.triangles.len());
    let neighbours = |m: &TriMesh| vertex_neighbours(vertices, &m.triangles[..faces]);
    for rim in m.boundary_loops().iter().flat_map(|rim| simple_loops(rim)) {
        let n = rim.len();
        if n < 3 || n > max_hole_edges {
            continue;
        }
        if !(0..n).all(|i| rim_edges.contains(&(rim[i], rim[(i + 1) % n]))) {
            continue;
        }
        let c = rim
            .iter()
            .map(|&v| m.positions[v as usize])
            .fold(Vec3::ZERO, |a, b| a + b)
            / rim.len() as f32;
        // The lid a fan would lay ([b, a, c] for each rim edge (a, b)), and the rim's faces
        // against it.
        let edge = |i: usize| {
            (
                m.positions[rim[i] as usize],
                m.positions[rim[(i + 1) % n] as usize],
            )
        };
        let lid = (0..n)
            .map(|i| {
                let (a, b) = edge(i);
                (a - b).cross(c - b)
            })
            .sum::<Vec3>()
            .normalize_or_zero();
        let (mut tilt, mut round) = (0.0f32, 0.0f32);
        for i in 0..n {
            let (a, b) = edge(i);
            let e = crate::geom::mesh::edge_key(rim[i], rim[(i + 1) % n]);
            let t = m.triangles[adj.faces_of_edge[&e][0] as usize];
            let [p, q, r] = t.map(|v| m.positions[v as usize]);
            tilt += (q - p).cross(r - p).normalize_or_zero().dot(lid).abs();
            round += a.distance(b);
        }
        if round >= SMALL_HOLE
            && tilt / n as f32 <= STEEP
            && widening(
                &m,
                nbrs.get_or_insert_with(|| neighbours(&m)),
                &rim,
                c,
                lid,
                round / n as f32,
            ) < SPREAD
        {
            continue;
        }
        let ci = m.positions.len() as u32;
        m.positions.push(c);
        // A boundary loop runs with the surface on its left; the patch runs against it.
        for i in 0..rim.len() {
            let (a, b) = (rim[i], rim[(i + 1) % rim.len()]);
            m.triangles.push([b, a, ci]);
        }
    }
    m.normals = None;
    m
}

/// What updating a block from one frame needs.
struct View<'a> {
    to_camera: glam::Mat4,
    /// One voxel along x in the camera's frame.
    step_x: glam::Vec4,
    depth: &'a [f32],
    w: usize,
    h: usize,
    k: (f32, f32, f32, f32),
    p: TsdfParams,
}

impl View<'_> {
    /// Every voxel of the block that sees a measurement within the band takes it into its
    /// running average; with AVX2, a row of eight voxels as one vector (their depths gathered),
    /// the same operations in the same order as voxel by voxel, so the same bits.
    fn update(&self, key: IVec3, b: &mut Block) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has the feature.
            return unsafe { self.update_avx2(key, b) };
        }
        self.update_in(key, b)
    }

    /// Row (ly, lz) of the block at voxel `base`: its voxels in the camera's frame, one step
    /// along x after another (x, y, z), and its running averages and weights.
    #[inline(always)]
    fn row<'b>(
        &self,
        base: IVec3,
        ly: i32,
        lz: i32,
        b: &'b mut Block,
    ) -> (
        [f32; ROW],
        [f32; ROW],
        [f32; ROW],
        &'b mut [f32; ROW],
        &'b mut [f32; ROW],
    ) {
        let g = (base + IVec3::new(0, ly, lz)).as_vec3() * self.p.voxel;
        let mut c = self.to_camera * g.extend(1.0);
        let (mut xs, mut ys, mut zs) = ([0.0f32; ROW], [0.0f32; ROW], [0.0f32; ROW]);
        for k in 0..ROW {
            (xs[k], ys[k], zs[k]) = (c.x, c.y, c.z);
            c += self.step_x;
        }
        let row = ((lz * BLOCK + ly) * BLOCK) as usize;
        let ts = (&mut b.tsdf[row..row + ROW]).try_into().expect("a row");
        let ws = (&mut b.weight[row..row + ROW]).try_into().expect("a row");
        (xs, ys, zs, ts, ws)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn update_avx2(&self, key: IVec3, b: &mut Block) {
        use std::arch::x86_64::*;
        let (fx, fy, cx, cy) = self.k;
        let p = self.p;
        assert!(self.depth.len() == self.w * self.h && self.depth.len() < i32::MAX as usize);
        let splat = _mm256_set1_ps;
        let (vfx, vfy, vcx, vcy, half) = (splat(fx), splat(fy), splat(cx), splat(cy), splat(0.5));
        let (wf, hf, zero, one) = (
            splat(self.w as f32),
            splat(self.h as f32),
            _mm256_setzero_ps(),
            splat(1.0),
        );
        let (trunc, neg_trunc, depth_trunc, max_weight, inf) = (
            splat(p.trunc),
            splat(-p.trunc),
            splat(p.depth_trunc),
            splat(p.max_weight),
            splat(f32::INFINITY),
        );
        let wi = _mm256_set1_epi32(self.w as i32);
        let base = key * BLOCK;
        for lz in 0..BLOCK {
            for ly in 0..BLOCK {
                let (xs, ys, zs, ts, ws) = self.row(base, ly, lz, b);
                // SAFETY (loads and stores): eight floats from arrays of eight.
                let (x, y, z) = unsafe {
                    (
                        _mm256_loadu_ps(xs.as_ptr()),
                        _mm256_loadu_ps(ys.as_ptr()),
                        _mm256_loadu_ps(zs.as_ptr()),
                    )
                };
                let uf = _mm256_add_ps(
                    _mm256_add_ps(_mm256_div_ps(_mm256_mul_ps(vfx, x), z), vcx),
                    half,
                );
                let vf = _mm256_add_ps(
                    _mm256_add_ps(_mm256_div_ps(_mm256_mul_ps(vfy, y), z), vcy),
                    half,
                );
                let seen = _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(z, zero),
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_GE_OQ>(uf, zero),
                            _mm256_cmp_ps::<_CMP_GE_OQ>(vf, zero),
                        ),
                    ),
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_LT_OQ>(uf, wf),
                        _mm256_cmp_ps::<_CMP_LT_OQ>(vf, hf),
                    ),
                );
                let at = _mm256_add_epi32(
                    _mm256_mullo_epi32(_mm256_cvttps_epi32(vf), wi),
                    _mm256_cvttps_epi32(uf),
                );
                let at = _mm256_and_si256(at, _mm256_castps_si256(seen));
                // SAFETY: only seen lanes are read, and a seen voxel's pixel lies in the image
                // (0 ≤ u < w, 0 ≤ v < h: at < w·h, the slice's length, asserted above).
                let d =
                    unsafe { _mm256_mask_i32gather_ps::<4>(zero, self.depth.as_ptr(), at, seen) };
                let sdf = _mm256_sub_ps(d, z);
                let ok = _mm256_and_ps(
                    _mm256_and_ps(seen, _mm256_cmp_ps::<_CMP_GT_OQ>(d, zero)),
                    _mm256_and_ps(
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_LE_OQ>(d, depth_trunc),
                            _mm256_cmp_ps::<_CMP_LT_OQ>(d, inf),
                        ),
                        _mm256_cmp_ps::<_CMP_GE_OQ>(sdf, neg_trunc),
                    ),
                );
                // f32::min: a NaN first operand gives the second, as minps does.
                let t = _mm256_min_ps(_mm256_div_ps(sdf, trunc), one);
                let (tv, wt) =
                    unsafe { (_mm256_loadu_ps(ts.as_ptr()), _mm256_loadu_ps(ws.as_ptr())) };
                let w1 = _mm256_add_ps(wt, one);
                let nt = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(tv, wt), t), w1);
                let nw = _mm256_min_ps(w1, max_weight);
                unsafe {
                    _mm256_storeu_ps(ts.as_mut_ptr(), _mm256_blendv_ps(tv, nt, ok));
                    _mm256_storeu_ps(ws.as_mut_ptr(), _mm256_blendv_ps(wt, nw, ok));
                }
            }
        }
    }

    #[inline(always)]
    fn update_in(&self, key: IVec3, b: &mut Block) {
        let (fx, fy, cx, cy) = self.k;
        let p = self.p;
        let (wf, hf) = (self.w as f32, self.h as f32);
        assert!(self.depth.len() == self.w * self.h && self.depth.len() < i32::MAX as usize);
        let base = key * BLOCK;
        for lz in 0..BLOCK {
            for ly in 0..BLOCK {
                let (xs, ys, zs, ts, ws) = self.row(base, ly, lz, b);
                for k in 0..ROW {
                    let zc = zs[k];
                    // The nearest pixel (rounding half up; negatives are off the image).
                    let uf = fx * xs[k] / zc + cx + 0.5;
                    let vf = fy * ys[k] / zc + cy + 0.5;
                    let seen = zc > 0.0 && uf >= 0.0 && vf >= 0.0 && uf < wf && vf < hf;
                    let at = if seen {
                        (vf as i32 * self.w as i32 + uf as i32) as usize
                    } else {
                        0
                    };
                    // SAFETY: a seen voxel's pixel lies in the image (0 ≤ u < w, 0 ≤ v < h,
                    // so at < w·h, the slice's length, asserted above), and 0 is in it too.
                    let d = unsafe { *self.depth.get_unchecked(at) };
                    let sdf = d - zc;
                    let ok =
                        seen && d > 0.0 && d <= p.depth_trunc && d.is_finite() && sdf >= -p.trunc;
                    let t = (sdf / p.trunc).min(1.0);
                    let wt = ws[k];
                    let nt = (ts[k] * wt + t) / (wt + 1.0);
                    let nw = (wt + 1.0).min(p.max_weight);
                    ts[k] = if ok { nt } else { ts[k] };
                    ws[k] = if ok { nw } else { wt };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A figure-eight rim splits into its two simple loops, each edge kept once.
    #[test]
    fn pinched_rims_split_into_simple_loops() {
        let rim = [0u32, 1, 2, 3, 4, 2, 5, 6];
        let loops = simple_loops(&rim);
        let edges = |l: &[u32]| -> Vec<(u32, u32)> {
            (0..l.len()).map(|i| (l[i], l[(i + 1) % l.len()])).collect()
        };
        let mut got: Vec<(u32, u32)> = loops.iter().flat_map(|l| edges(l)).collect();
        let mut want = edges(&rim);
        got.sort();
        want.sort();
        assert_eq!(got, want);
        for l in &loops {
            let mut seen = l.clone();
            seen.sort();
            seen.dedup();
            assert_eq!(seen.len(), l.len(), "{l:?} passes a vertex twice");
        }
        assert_eq!(loops, vec![vec![2, 3, 4], vec![0, 1, 2, 5, 6]]);
        assert_eq!(simple_loops(&[7, 8, 9]), vec![vec![7, 8, 9]]);
    }

    /// A sphere of radius 5 cm, 96 round and 48 from pole to pole, without the faces whose
    /// centres lie within `open_deg` of the top pole.
    fn sphere_open_at(open_deg: f32) -> TriMesh {
        let mut m = crate::testing::uv_sphere(48, 96);
        for p in &mut m.positions {
            *p *= 0.05;
        }
        let keep: Vec<u32> = (0..m.triangles.len() as u32)
            .filter(|&f| {
                let [a, b, c] = m.corners(f as usize);
                let centre = ((a + b + c) / 3.0).normalize();
                centre.y < open_deg.to_radians().cos()
            })
            .collect();
        let mut out = m.submesh(&keep);
        out.groups.clear();
        out
    }

    /// Gaps in a surface are closed, the mouths of openings are not: an open tube (a sleeve,
    /// 5 cm across) keeps both ends open; a head-sized sphere opened 60° from its pole (a crown
    /// the camera did not see: its rim's faces meet the lid as steeply as a collar's inside, but
    /// the sphere spreads below it, 11 % in 12 mm) and a flat sheet with a round hole (a gap,
    /// 0.31 m round) are closed; a narrow tube (2 cm across, 12.6 cm round) is closed at both ends.
    #[test]
    fn gaps_are_closed_and_openings_kept() {
        let open_tube = |r: f32| {
            let c = crate::geom::primitives::cylinder(r, 0.3, 48, 12);
            // The two caps are the last 96 faces.
            let keep: Vec<u32> = (0..c.triangles.len() as u32 - 96).collect();
            let mut m = c.submesh(&keep);
            m.groups.clear();
            m
        };
        let tube = clean(&open_tube(0.05), 200);
        assert_eq!(
            tube.boundary_loops().len(),
            2,
            "the sleeve's ends were closed"
        );
        let narrow = clean(&open_tube(0.02), 200);
        assert!(narrow.is_closed(), "a 12.6 cm hole stays open");
        let crown = clean(&sphere_open_at(60.0), 200);
        assert!(sphere_open_at(60.0).boundary_loops().len() == 1);
        assert!(crown.is_closed(), "the crown stays open");
        // A 40 × 40 cm sheet with the squares within 5 cm of its centre taken out.
        let sheet = crate::testing::grid_cm(0, 40, 40, 0.0);
        let keep: Vec<u32> = (0..sheet.triangles.len() as u32)
            .filter(|&f| {
                let [a, b, c] = sheet.corners(f as usize);
                ((a + b + c) / 3.0 - Vec3::new(0.2, 0.2, 0.0)).length() > 0.05
            })
            .collect();
        let mut holed = sheet.submesh(&keep);
        holed.groups.clear();
        assert_eq!(holed.boundary_loops().len(), 2);
        // (Its outer rim, 160 edges, is over the limit given.)
        assert_eq!(
            clean(&holed, 100).boundary_loops().len(),
            1,
            "the hole stays open"
        );
    }

    /// The vector update gives the voxel-by-voxel bits: a tilted, noisy plane with holes, NaNs
    /// and depths past the limit, seen from a turned camera, fused over five updates of blocks
    /// in front of, across and behind it.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_vector_update_gives_the_scalar_bits() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: only the scalar update runs");
            return;
        }
        let (w, h) = (64usize, 48usize);
        let mut rng = crate::testing::Xorshift(5u64);
        let mut rnd = || rng.unit();
        let depth: Vec<f32> = (0..w * h)
            .map(|i| match i % 37 {
                0 => 0.0,
                1 => f32::NAN,
                2 => 9.0,
                _ => 0.2 + 0.001 * (i % w) as f32 + 0.002 * rnd(),
            })
            .collect();
        let to_camera = glam::Mat4::from_rotation_y(0.1);
        let p = TsdfParams::default();
        let view = View {
            to_camera,
            step_x: to_camera.x_axis * p.voxel,
            depth: &depth,
            w,
            h,
            k: (50.0, 50.0, 32.0, 24.0),
            p,
        };
        let mut checked = 0;
        for key in [
            IVec3::new(-1, -1, 4),
            IVec3::new(0, 0, 5),
            IVec3::new(-2, 0, 5),
            IVec3::new(0, -1, 6),
        ] {
            let (mut a, mut b) = (
                Block {
                    tsdf: [0.0; B3],
                    weight: [0.0; B3],
                },
                Block {
                    tsdf: [0.0; B3],
                    weight: [0.0; B3],
                },
            );
            for _ in 0..5 {
                view.update_in(key, &mut a);
                // SAFETY: the processor has AVX2 (checked above).
                unsafe { view.update_avx2(key, &mut b) };
            }
            for c in 0..B3 {
                assert_eq!(
                    a.tsdf[c].to_bits(),
                    b.tsdf[c].to_bits(),
                    "block {key} voxel {c}"
                );
                assert_eq!(
                    a.weight[c].to_bits(),
                    b.weight[c].to_bits(),
                    "block {key} voxel {c}"
                );
            }
            checked += a.weight.iter().filter(|&&w| w > 0.0).count();
        }
        assert!(checked > 200, "only {checked} voxels updated");
    }
}
