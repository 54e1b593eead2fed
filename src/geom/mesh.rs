//! `TriMesh`: the one mesh type of the core, with its topology queries (edges, boundary loops,
//! components) and measures (area, normals, bounding box, volume).
//!
//! Conventions (ARCHITECTURE.md): metres, Y up, counter-clockwise triangles seen from outside.

use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// A named run of faces: `faces` indexes `TriMesh::triangles`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FaceGroup {
    pub name: String,
    pub faces: Vec<u32>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions in metres.
    pub positions: Vec<Vec3>,
    /// Counter-clockwise (seen from outside) vertex index triples.
    pub triangles: Vec<[u32; 3]>,
    /// Optional per-vertex texture coordinates (same length as `positions`).
    pub uvs: Option<Vec<Vec2>>,
    /// Optional per-vertex unit normals (same length as `positions`).
    pub normals: Option<Vec<Vec3>>,
    /// Named face groups; a face may be in none.
    pub groups: Vec<FaceGroup>,
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.grow(*p))
    }
    pub fn grow(self, p: Vec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }
    pub fn size(&self) -> Vec3 {
        (self.max - self.min).max(Vec3::ZERO)
    }
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x
    }
}

/// An undirected edge as (smaller index, larger index).
pub type EdgeKey = (u32, u32);

/// The key of the undirected edge between `a` and `b`: (smaller index, larger index).
pub fn edge_key(a: u32, b: u32) -> EdgeKey {
    if a < b { (a, b) } else { (b, a) }
}

/// Area-weighted vertex normals of `positions` joined by `triangles` (no mesh need be made:
/// a mesh moving every frame has its positions and triangles apart).
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let w = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += w;
        }
    }
    n.iter().map(|v| v.normalize_or(Vec3::Y)).collect()
}

/// For every undirected edge, the faces that use it (in face order).
pub struct EdgeAdjacency {
    pub faces_of_edge: HashMap<EdgeKey, Vec<u32>>,
}

impl EdgeAdjacency {
    pub fn boundary_edges(&self) -> impl Iterator<Item = EdgeKey> + '_ {
        self.faces_of_edge
            .iter()
            .filter(|(_, f)| f.len() == 1)
            .map(|(e, _)| *e)
    }
    pub fn non_manifold_edges(&self) -> impl Iterator<Item = EdgeKey> + '_ {
        self.faces_of_edge
            .iter()
            .filter(|(_, f)| f.len() > 2)
            .map(|(e, _)| *e)
    }
}

impl TriMesh {
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> TriMesh {
        TriMesh {
            positions,
            triangles,
            ..Default::default()
        }
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    pub fn corners(&self, f: usize) -> [Vec3; 3] {
        let t = self.triangles[f];
        [
            self.positions[t[0] as usize],
            self.positions[t[1] as usize],
            self.positions[t[2] as usize],
        ]
    }

    /// Area of face `f` in m².
    pub fn face_area(&self, f: usize) -> f32 {
        let [a, b, c] = self.corners(f);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area in m² (summed in f64).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|f| self.face_area(f) as f64)
            .sum()
    }

    /// Signed enclosed volume in m³ (positive for a closed, outward-wound mesh).
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|f| {
                let [a, b, c] = self.corners(f);
                a.as_dvec3().dot(b.as_dvec3().cross(c.as_dvec3())) / 6.0
            })
            .sum()
    }

    /// Unit normal of face `f` (zero for a degenerate face).
    pub fn face_normal(&self, f: usize) -> Vec3 {
        let [a, b, c] = self.corners(f);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// Area-weighted vertex normals.
    pub fn compute_vertex_normals(&self) -> Vec<Vec3> {
        vertex_normals(&self.positions, &self.triangles)
    }

    /// Fills `normals` with area-weighted vertex normals.
    pub fn with_vertex_normals(mut self) -> TriMesh {
        self.normals = Some(self.compute_vertex_normals());
        self
    }

    pub fn bounding_box(&self) -> Aabb {
        Aabb::from_points(&self.positions)
    }

    pub fn edge_adjacency(&self) -> EdgeAdjacency {
        let mut faces_of_edge: HashMap<EdgeKey, Vec<u32>> =
            HashMap::with_capacity(self.triangles.len() * 3 / 2);
        for (f, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a != b {
                    faces_of_edge
                        .entry(edge_key(a, b))
                        .or_default()
                        .push(f as u32);
                }
            }
        }
        EdgeAdjacency { faces_of_edge }
    }

    /// The boundary sides (of edges used by exactly one face, not degenerate), each as
    /// (3 f + k, its start vertex): see `walk_sides` (no map, no sort: this is asked many times
    /// while a garment is cut and flattened).
    fn rim_sides(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        self.walk_sides(None, Some(&mut out));
        out
    }

    /// The start and end vertex of side `h` = 3 f + k (corner k to corner k + 1 of face f).
    fn side_start(&self, h: u32) -> u32 {
        self.triangles[h as usize / 3][h as usize % 3]
    }
    fn side_end(&self, h: u32) -> u32 {
        self.triangles[h as usize / 3][(h as usize % 3 + 1) % 3]
    }

    /// For each face and each of its edges (corner k to corner k + 1), the face across that
    /// edge, or `u32::MAX` on a boundary (or where more than two faces share the edge).
    /// Half-edges bucketed by their lower vertex, as for the boundary.
    pub fn face_neighbours(&self) -> Vec<[u32; 3]> {
        self.neighbours_noting_rims(None)
    }

    /// `face_neighbours`, listing into `rim` each boundary half-edge (of an edge of exactly one
    /// face, not degenerate) as (3 f + k, its start vertex).
    fn neighbours_noting_rims(&self, rim: Option<&mut Vec<(u32, u32)>>) -> Vec<[u32; 3]> {
        let mut out = vec![[u32::MAX; 3]; self.triangles.len()];
        self.walk_sides(Some(&mut out), rim);
        out
    }

    /// One walk of the side buckets for the faces across edges (into `neighbours`, all
    /// `u32::MAX` to begin with) and the boundary sides (into `rim`): within a bucket, how often
    /// each upper vertex comes and the first side to it (counted, read, then cleared); a side
    /// whose edge comes once is a boundary side, and a pair of sides of one edge are twins.
    fn walk_sides(
        &self,
        mut neighbours: Option<&mut [[u32; 3]]>,
        mut rim: Option<&mut Vec<(u32, u32)>>,
    ) {
        let sides = side_buckets(self);
        let n = sides.len();
        let mut times = vec![0u8; n];
        let mut first = vec![0u32; if neighbours.is_some() { n } else { 0 }];
        for v in 0..n {
            let run = sides.of(v);
            for &(hi, h) in run {
                let c = &mut times[hi as usize];
                if *c == 0 && neighbours.is_some() {
                    first[hi as usize] = h;
                }
                *c = c.saturating_add(1);
            }
            for &(hi, h) in run {
                match times[hi as usize] {
                    1 if hi != v as u32 => {
                        if let Some(rim) = rim.as_deref_mut() {
                            rim.push((h, self.side_start(h)));
                        }
                    }
                    2 => {
                        if let Some(out) = neighbours.as_deref_mut() {
                            let f = first[hi as usize];
                            if f != h {
                                // The later of the two: each names the other.
                                out[h as usize / 3][h as usize % 3] = f / 3;
                                out[f as usize / 3][f as usize % 3] = h / 3;
                            }
                        }
                    }
                    _ => {}
                }
            }
            for &(hi, _) in run {
                times[hi as usize] = 0;
            }
        }
    }

    /// Whether no edge is used by exactly one face (a closed surface, or no faces).
    pub fn is_closed(&self) -> bool {
        self.rim_sides().is_empty()
    }

    /// Per vertex, whether it lies on a boundary edge (an edge of exactly one face).
    pub fn boundary_vertices(&self) -> Vec<bool> {
        let mut on = vec![false; self.positions.len()];
        for (h, a) in self.rim_sides() {
            for v in [a, self.side_end(h)] {
                if let Some(x) = on.get_mut(v as usize) {
                    *x = true;
                }
            }
        }
        on
    }

    /// Closed loops of boundary edges, each as vertex indices in order (following the faces'
    /// winding). Boundary edges that do not close into a loop (at non-manifold vertices) are
    /// returned as the open chains they form.
    pub fn boundary_loops(&self) -> Vec<Vec<u32>> {
        chain_rims(self.rim_sides(), |h| self.side_end(h))
    }

    /// `face_neighbours` and `boundary_loops` together, from one bucketing of the half-edges.
    pub fn face_neighbours_and_rims(&self) -> (Vec<[u32; 3]>, Vec<Vec<u32>>) {
        let mut rim = Vec::new();
        let nb = self.neighbours_noting_rims(Some(&mut rim));
        (nb, chain_rims(rim, |h| self.side_end(h)))
    }

    /// Connected components of faces (sharing a vertex), each as a list of face indices.
    pub fn connected_components(&self) -> Vec<Vec<u32>> {
        let n = self.positions.len();
        let mut uf = UnionFind::new(n);
        for t in &self.triangles {
            let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
            if a < n && b < n && c < n {
                uf.union(a, b);
                uf.union(b, c);
            }
        }
        let mut slot = vec![u32::MAX; n];
        let mut comps: Vec<Vec<u32>> = Vec::new();
        for (f, t) in self.triangles.iter().enumerate() {
            if (t[0] as usize) < n {
                let r = uf.find(t[0] as usize);
                if slot[r] == u32::MAX {
                    slot[r] = comps.len() as u32;
                    comps.push(Vec::new());
                }
                comps[slot[r] as usize].push(f as u32);
            }
        }
        comps.sort_by_key(|c| std::cmp::Reverse(c.len()));
        comps
    }

    /// The faces of the named group, if it exists.
    pub fn group(&self, name: &str) -> Option<&FaceGroup> {
        self.groups.iter().find(|g| g.name == name)
    }

    /// A new mesh of the given faces only, with unused vertices dropped (UVs and normals kept).
    pub fn submesh(&self, faces: &[u32]) -> TriMesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = TriMesh::default();
        out.triangles.reserve(faces.len());
        // About half as many vertices as faces on a surface; more grow once.
        out.positions.reserve(faces.len() / 2 + 16);
        let mut uvs = self.uvs.as_ref().map(|_| Vec::new());
        let mut normals = self.normals.as_ref().map(|_| Vec::new());
        for &f in faces {
            let t = self.triangles[f as usize];
            let mut nt = [0u32; 3];
            for k in 0..3 {
                let v = t[k] as usize;
                if remap[v] == u32::MAX {
                    remap[v] = out.positions.len() as u32;
                    out.positions.push(self.positions[v]);
                    if let (Some(dst), Some(src)) = (uvs.as_mut(), self.uvs.as_ref()) {
                        dst.push(src[v]);
                    }
                    if let (Some(dst), Some(src)) = (normals.as_mut(), self.normals.as_ref()) {
                        dst.push(src[v]);
                    }
                }
                nt[k] = remap[v];
            }
            out.triangles.push(nt);
        }
        out.uvs = uvs;
        out.normals = normals;
        out
    }

    /// Appends `other`, offsetting its indices; its groups are appended too.
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.positions.len() as u32;
        let fbase = self.triangles.len() as u32;
        let had_uvs = self.uvs.is_some() || self.positions.is_empty();
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        match (&mut self.uvs, &other.uvs) {
            (Some(a), Some(b)) => a.extend_from_slice(b),
            (Some(a), None) => a.extend(std::iter::repeat_n(Vec2::ZERO, other.positions.len())),
            (None, Some(b)) if had_uvs => self.uvs = Some(b.clone()),
            _ => {}
        }
        match (&mut self.normals, &other.normals) {
            (Some(a), Some(b)) => a.extend_from_slice(b),
            _ => self.normals = None,
        }
        for g in &other.groups {
            let faces = g.faces.iter().map(|f| f + fbase);
            match self.groups.iter_mut().find(|h| h.name == g.name) {
                Some(h) => h.faces.extend(faces),
                None => self.groups.push(FaceGroup {
                    name: g.name.clone(),
                    faces: faces.collect(),
                }),
            }
        }
    }

    /// Multiplies every position by `s` (unit conversion).
    pub fn scale(&mut self, s: f32) {
        for p in &mut self.positions {
            *p *= s;
        }
    }

    /// Reverses every triangle's winding (and normals).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
        if let Some(n) = &mut self.normals {
            for v in n {
                *v = -*v;
            }
        }
    }

    /// For each face, the index of its group in `groups` (None where it has no group).
    pub fn face_group_index(&self) -> Vec<Option<usize>> {
        let mut out = vec![None; self.triangles.len()];
        for (gi, g) in self.groups.iter().enumerate() {
            for &f in &g.faces {
                if let Some(slot) = out.get_mut(f as usize) {
                    *slot = Some(gi);
                }
            }
        }
        out
    }
}

/// Disjoint sets over `0..n` with path halving.
pub struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
        }
    }
    pub fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    pub fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.parent[ra.max(rb)] = ra.min(rb);
        }
    }
}

/// Items bucketed by a key below `n` in one array, each bucket in the order its items came: the
/// layout of a list per vertex, without a `Vec` per vertex.
pub(crate) struct Buckets<T> {
    at: Vec<u32>,
    items: Vec<T>,
}

/// Where `Buckets::new`'s items go: counted on the first pass, placed on the second.
pub(crate) struct Sink<'a, T> {
    at: &'a mut [u32],
    items: Option<&'a mut [T]>,
}

impl<T> Sink<'_, T> {
    /// Item `x` under key `k`.
    #[inline(always)]
    pub(crate) fn put(&mut self, k: u32, x: T) {
        match &mut self.items {
            None => self.at[k as usize + 1] += 1,
            Some(items) => {
                let slot = &mut self.at[k as usize];
                items[*slot as usize] = x;
                *slot += 1;
            }
        }
    }
}

impl<T: Copy + Default> Buckets<T> {
    /// The items `each` puts, every key below `n`; `each` is called twice (to count, then to
    /// place) and must put the same items both times.
    pub(crate) fn new(n: usize, each: impl Fn(&mut Sink<T>)) -> Buckets<T> {
        let mut at = vec![0u32; n + 1];
        each(&mut Sink {
            at: &mut at,
            items: None,
        });
        for v in 0..n {
            at[v + 1] += at[v];
        }
        let mut fill = at[..n].to_vec();
        let mut placed = vec![T::default(); at[n] as usize];
        each(&mut Sink {
            at: &mut fill,
            items: Some(&mut placed),
        });
        Buckets { at, items: placed }
    }

    /// How many buckets (`n`).
    pub(crate) fn len(&self) -> usize {
        self.at.len() - 1
    }

    /// The items of key `k`, in the order they came.
    pub(crate) fn of(&self, k: usize) -> &[T] {
        &self.items[self.at[k] as usize..self.at[k + 1] as usize]
    }
}

/// Each of `n` vertices' neighbours along the edges of `triangles`: for every face in order and
/// each of its sides (corner k to k + 1), the far end put under each end (a neighbour is listed
/// once per face side it shares).
pub(crate) fn vertex_neighbours(n: usize, triangles: &[[u32; 3]]) -> Buckets<u32> {
    Buckets::new(n, |sink| {
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                sink.put(a, b);
                sink.put(b, a);
            }
        }
    })
}

/// Every face side (side 3 f + k runs from corner k to corner k + 1 of face f) bucketed by its
/// edge's lower vertex, in side order: the bucket of vertex v holds (the edge's upper vertex,
/// the side) for each side of an edge whose lower vertex is v, so an edge's sides are found in
/// a short bucket with no map and no sort. One bucket per vertex, sized for every index a face
/// names, even past the positions.
pub(crate) fn side_buckets(mesh: &TriMesh) -> Buckets<(u32, u32)> {
    let n = mesh
        .triangles
        .iter()
        .flatten()
        .map(|&v| v as usize + 1)
        .max()
        .unwrap_or(0)
        .max(mesh.positions.len());
    Buckets::new(n, |sink| {
        for (f, t) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                sink.put(a.min(b), (a.max(b), (3 * f + k) as u32));
            }
        }
    })
}

/// Boundary half-edges, each as (an index `end` turns into its end vertex, its start vertex),
/// chained into loops: see `TriMesh::boundary_loops`.
fn chain_rims(mut out: Vec<(u32, u32)>, end: impl Fn(u32) -> u32) -> Vec<Vec<u32>> {
    // By start vertex (then face order): each vertex's outgoing boundary half-edges, taken
    // from the last, as a stack.
    out.sort_unstable_by_key(|&(i, a)| (a, i));
    let n = out.last().map_or(0, |e| e.1 as usize + 1);
    let mut start = vec![(0usize, 0usize); n];
    let mut k = 0;
    while k < out.len() {
        let a = out[k].1;
        let mut e = k + 1;
        while e < out.len() && out[e].1 == a {
            e += 1;
        }
        start[a as usize] = (k, e);
        k = e;
    }
    let mut pop = |v: u32| -> Option<u32> {
        let r = start.get_mut(v as usize)?;
        if r.1 == r.0 {
            return None;
        }
        r.1 -= 1;
        Some(end(out[r.1].0))
    };
    let mut starts: Vec<u32> = out.iter().map(|e| e.1).collect();
    starts.dedup();
    let mut loops = Vec::new();
    for s in starts {
        while let Some(first) = pop(s) {
            let mut chain = vec![s];
            let mut cur = first;
            while cur != s {
                chain.push(cur);
                match pop(cur) {
                    Some(n) => cur = n,
                    None => break,
                }
            }
            loops.push(chain);
        }
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube, closed and outward-wound.
    pub fn cube() -> TriMesh {
        let p = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let t = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        TriMesh::new(p, t)
    }

    /// Buckets hold what a list per key holds, in the order the items came: keys out of
    /// order, repeated, and keys with no items.
    #[test]
    fn buckets_are_lists_per_key_in_one_array() {
        let pairs: Vec<(u32, u32)> = (0..200u32).map(|i| ((i * 7919) % 13, i)).collect();
        let b = Buckets::new(17, |sink| {
            for &(k, x) in &pairs {
                sink.put(k, x);
            }
        });
        let mut lists = vec![Vec::new(); 17];
        for &(k, x) in &pairs {
            lists[k as usize].push(x);
        }
        assert_eq!(b.len(), 17);
        for (k, list) in lists.iter().enumerate() {
            assert_eq!(b.of(k), &list[..], "key {k}");
        }
        assert!(b.of(16).is_empty());
    }

    #[test]
    fn cube_measures() {
        let c = cube();
        assert!((c.area() - 6.0).abs() < 1e-9);
        assert!((c.signed_volume() - 1.0).abs() < 1e-9);
        assert!(c.boundary_loops().is_empty());
        assert!(c.is_closed());
        assert!(c.boundary_vertices().iter().all(|&b| !b));
        assert_eq!(c.connected_components().len(), 1);
        assert_eq!(c.edge_adjacency().faces_of_edge.len(), 18);
    }

    #[test]
    fn open_cube_has_one_square_boundary() {
        let mut c = cube();
        c.triangles.truncate(10); // drop the x = 1 side
        let loops = c.boundary_loops();
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
        assert!(!c.is_closed());
        // Faces across edges: each pair of twins names the other; the rim's edges none.
        let nb = c.face_neighbours();
        let mut rim = 0;
        for (f, t) in c.triangles.iter().enumerate() {
            for k in 0..3 {
                match nb[f][k] {
                    u32::MAX => rim += 1,
                    g => {
                        let u = c.triangles[g as usize];
                        let back = (0..3).find(|&j| nb[g as usize][j] == f as u32).unwrap();
                        assert_eq!((u[back], u[(back + 1) % 3]), (t[(k + 1) % 3], t[k]));
                    }
                }
            }
        }
        assert_eq!(rim, 4);
        let on: Vec<u32> = (0..8)
            .filter(|&v| c.boundary_vertices()[v as usize])
            .collect();
        let mut rim = loops[0].clone();
        rim.sort_unstable();
        assert_eq!(on, rim);
    }

    /// The loops as the edge map gives them (the definition, kept here as the reference): the
    /// same loops, from the same starts, in the same order, on a grid with two holes, a rim
    /// pinched at a vertex (two triangles meeting at a corner only) and a degenerate face.
    #[test]
    fn boundary_loops_are_those_of_the_edge_map() {
        fn by_map(m: &TriMesh) -> Vec<Vec<u32>> {
            let adj = m.edge_adjacency();
            let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
            for t in &m.triangles {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    if a != b && adj.faces_of_edge[&edge_key(a, b)].len() == 1 {
                        next.entry(a).or_default().push(b);
                    }
                }
            }
            let mut starts: Vec<u32> = next.keys().copied().collect();
            starts.sort_unstable();
            let mut loops = Vec::new();
            for s in starts {
                while let Some(first) = next.get_mut(&s).and_then(|v| v.pop()) {
                    let mut chain = vec![s];
                    let mut cur = first;
                    while cur != s {
                        chain.push(cur);
                        match next.get_mut(&cur).and_then(|v| v.pop()) {
                            Some(n) => cur = n,
                            None => break,
                        }
                    }
                    loops.push(chain);
                }
            }
            loops
        }
        let n = 9u32;
        let mut m = TriMesh::default();
        for y in 0..n {
            for x in 0..n {
                m.positions.push(Vec3::new(x as f32, y as f32, 0.0));
            }
        }
        for y in 0..n - 1 {
            for x in 0..n - 1 {
                // Two holes: squares left out.
                if (x, y) == (2, 2) || (x, y) == (5, 5) || (x, y) == (5, 6) {
                    continue;
                }
                let v = y * n + x;
                m.triangles.push([v, v + 1, v + n + 1]);
                m.triangles.push([v, v + n + 1, v + n]);
            }
        }
        // Pinched: a triangle hanging off the grid's corner by one vertex, and a degenerate one.
        let c = m.positions.len() as u32;
        m.positions.push(Vec3::new(-1.0, -1.0, 0.0));
        m.positions.push(Vec3::new(-1.0, 0.0, 0.0));
        m.triangles.push([0, c + 1, c]);
        m.triangles.push([3, 3, 4]);
        let want = by_map(&m);
        assert!(want.len() >= 4, "{want:?}");
        assert_eq!(m.boundary_loops(), want);
        assert_eq!(cube().boundary_loops(), by_map(&cube()));
        // Neighbours and rims from one bucketing: the same as each on its own.
        let mut open = cube();
        open.triangles.truncate(10);
        // The neighbours by the edge map: across an edge of exactly two faces, the other one.
        let nb_by_map = |m: &TriMesh| -> Vec<[u32; 3]> {
            let adj = m.edge_adjacency();
            m.triangles
                .iter()
                .enumerate()
                .map(|(f, t)| {
                    std::array::from_fn(|k| {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        match adj.faces_of_edge.get(&edge_key(a, b)).map(|v| v.as_slice()) {
                            Some(&[g, h]) if a != b => {
                                if g == f as u32 {
                                    h
                                } else {
                                    g
                                }
                            }
                            _ => u32::MAX,
                        }
                    })
                })
                .collect()
        };
        for mesh in [&m, &cube(), &open] {
            let (nb, rims) = mesh.face_neighbours_and_rims();
            assert_eq!(nb, mesh.face_neighbours());
            assert_eq!(nb, nb_by_map(mesh));
            assert_eq!(rims, by_map(mesh));
        }
    }
}
