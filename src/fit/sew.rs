//! Virtual sewing (seed 001 "Virtual sewing", Fig. 21): the decomposition's seam pairs as pairs
//! of garment vertices, the two sides of each seam brought to their midpoint (one to many
//! included), and a ring neighbourhood following by harmonic deformation so the patches' shape
//! away from the seam is kept. [`spread`] is that following, shared with penetration recovery.

use crate::garment::decompose::Decomposition;
use crate::geom::laplacian::Harmonic;
use crate::geom::mesh::TriMesh;
use glam::Vec3;

/// The decomposition's sewing pairs as pairs of distinct garment vertices: where a seam joins
/// pieces that are separate in the garment's mesh (a collar band on its neckline). Seams that
/// decomposition cut through one piece are closed by construction (both sides are one vertex
/// of the garment) and need no sewing.
pub fn sewing_pairs(g: &TriMesh, d: &Decomposition) -> Vec<(u32, u32)> {
    let tree = crate::geom::kdtree::KdTree::new(&g.positions);
    let find = |p: Vec3| tree.nearest(p, 1e-5).map(|(i, _)| i);
    let patch = |name| d.patches.iter().find(|p| p.name == name);
    let mut out = Vec::new();
    for s in &d.seams {
        let (Some(pa), Some(pb)) = (patch(s.a), patch(s.b)) else {
            continue;
        };
        for &(i, j) in &s.pairs {
            let (Some(a), Some(b)) = (
                find(pa.mesh.positions[i as usize]),
                find(pb.mesh.positions[j as usize]),
            ) else {
                continue;
            };
            if a != b {
                out.push((a.min(b), a.max(b)));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// Sews `garment` along `pairs`: the two sides of every seam meet at their midpoint, a ring
/// neighbourhood of `rings` edges on each side following; then every vertex sewn to others
/// (one to many included) is set exactly at their centre, so the seam is closed.
pub fn sew(garment: &mut TriMesh, pairs: &[(u32, u32)], rings: usize) {
    let n = garment.positions.len();
    let mut target: Vec<Option<Vec3>> = vec![None; n];
    for &(a, b) in pairs {
        let (pa, pb) = (garment.positions[a as usize], garment.positions[b as usize]);
        if pa.distance(pb) < 1e-6 {
            continue;
        }
        let mid = (pa + pb) * 0.5;
        target[a as usize] = Some(mid - pa);
        target[b as usize] = Some(mid - pb);
    }
    if target.iter().all(Option::is_none) {
        return;
    }
    let moves = spread(garment, &target, rings);
    for (p, d) in garment.positions.iter_mut().zip(moves) {
        *p += d;
    }
    let mut sets = crate::geom::mesh::UnionFind::new(n);
    for &(a, b) in pairs {
        sets.union(a as usize, b as usize);
    }
    // Ascending, so the centres (float sums) do not depend on any map's order.
    let mut members: Vec<u32> = pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
    members.sort_unstable();
    members.dedup();
    let mut groups: std::collections::BTreeMap<usize, Vec<u32>> = Default::default();
    for v in members {
        groups.entry(sets.find(v as usize)).or_default().push(v);
    }
    for g in groups.values() {
        let c = g
            .iter()
            .map(|&v| garment.positions[v as usize])
            .fold(Vec3::ZERO, |a, b| a + b)
            / g.len() as f32;
        for &v in g {
            garment.positions[v as usize] = c;
        }
    }
}

/// The widest gap left between the two sides of a seam (mm).
pub fn max_seam_gap_mm(garment: &TriMesh, pairs: &[(u32, u32)]) -> f64 {
    pairs
        .iter()
        .map(|&(a, b)| {
            garment.positions[a as usize].distance(garment.positions[b as usize]) as f64 * 1000.0
        })
        .fold(0.0, f64::max)
}

/// Displacements for every vertex: the given ones as they are, a ring neighbourhood of
/// `rings` edges round them following by harmonic deformation, the rest still.
pub fn spread(g: &TriMesh, given: &[Option<Vec3>], rings: usize) -> Vec<Vec3> {
    let n = g.positions.len();
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &g.triangles {
        for k in 0..3 {
            nbrs[t[k] as usize].push(t[(k + 1) % 3]);
            nbrs[t[(k + 1) % 3] as usize].push(t[k]);
        }
    }
    let mut ring = vec![usize::MAX; n];
    let mut frontier: Vec<u32> = (0..n as u32)
        .filter(|&v| given[v as usize].is_some())
        .collect();
    for &v in &frontier {
        ring[v as usize] = 0;
    }
    for r in 1..=rings {
        let mut next = Vec::new();
        for &v in &frontier {
            for &w in &nbrs[v as usize] {
                if ring[w as usize] == usize::MAX {
                    ring[w as usize] = r;
                    next.push(w);
                }
            }
        }
        frontier = next;
    }
    let fixed: Vec<u32> = (0..n as u32)
        .filter(|&v| ring[v as usize] == 0 || ring[v as usize] == usize::MAX)
        .collect();
    match Harmonic::new(g, &fixed) {
        Ok(h) => h.solve(|v| given[v as usize].unwrap_or(Vec3::ZERO)),
        // A piece with no still vertex (a small trim wholly moved): move what was given.
        Err(_) => given.iter().map(|p| p.unwrap_or(Vec3::ZERO)).collect(),
    }
}
