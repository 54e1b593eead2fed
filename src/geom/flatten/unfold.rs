//! The start: each face's own frame, and the faces unfolded one by one across their shared edges.

use super::*;

/// Each triangle in its own plane: 2D corner coordinates (first corner at the origin).
pub(super) fn local_frames(mesh: &TriMesh) -> Vec<[DVec2; 3]> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
            let e1 = (b - a).normalize_or_zero();
            let n = (b - a).cross(c - a);
            let e2 = n.cross(b - a).normalize_or_zero();
            let q = |p: DVec3| DVec2::new((p - a).dot(e1), (p - a).dot(e2));
            [DVec2::ZERO, q(b), q(c)]
        })
        .collect()
}

/// A rotation per face (as cos, sin) that lays each face's own frame consistently beside its
/// neighbours: faces unfolded one by one across their edges, breadth first from a middle face,
/// each turned so the edge it shares with the face it was reached from points the same way in
/// both. Exact for a developable patch; on a curved one the mismatch where the unfolding meets
/// itself is the curvature enclosed, which the global step spreads and ARAP removes.
pub(super) fn unfold_rotations(
    mesh: &TriMesh,
    frames: &[[DVec2; 3]],
    nb: &[[u32; 3]],
) -> Vec<DVec2> {
    let nf = mesh.triangles.len();
    // Start from the face farthest from the boundary (by face steps), so the unfolding's paths
    // are short.
    let mut depth = vec![u32::MAX; nf];
    let mut queue: Vec<u32> = Vec::with_capacity(nf);
    queue.extend((0..nf as u32).filter(|&f| nb[f as usize].contains(&u32::MAX)));
    for &f in &queue {
        depth[f as usize] = 0;
    }
    let mut head = 0;
    while head < queue.len() {
        let f = queue[head] as usize;
        head += 1;
        for &g in &nb[f] {
            if g != u32::MAX && depth[g as usize] == u32::MAX {
                depth[g as usize] = depth[f] + 1;
                queue.push(g);
            }
        }
    }
    let seed = queue.last().copied().unwrap_or(0);
    let mut rot = vec![DVec2::ZERO; nf];
    let mut order = Vec::with_capacity(nf);
    // Unreached faces (other pieces, faces behind non-manifold edges) keep no rotation: each
    // becomes a seed of its own.
    for start in std::iter::once(seed).chain(0..nf as u32) {
        if rot[start as usize] != DVec2::ZERO {
            continue;
        }
        rot[start as usize] = DVec2::X;
        order.clear();
        order.push(start);
        let mut head = 0;
        while head < order.len() {
            let f = order[head] as usize;
            head += 1;
            let t = mesh.triangles[f];
            for k in 0..3 {
                let g = nb[f][k];
                if g == u32::MAX || rot[g as usize] != DVec2::ZERO {
                    continue;
                }
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let ef = frames[f][(k + 1) % 3] - frames[f][k];
                let u = mesh.triangles[g as usize];
                let (Some(ia), Some(ib)) = (
                    u.iter().position(|&v| v == a),
                    u.iter().position(|&v| v == b),
                ) else {
                    continue;
                };
                let eg = frames[g as usize][ib] - frames[g as usize][ia];
                if ef.length_squared() < 1e-24 || eg.length_squared() < 1e-24 {
                    continue;
                }
                // rot_g = rot_f · (ef / |ef|) · conj(eg / |eg|), as complex numbers: the
                // product unnormalised, then made a unit.
                let r = rot[f].rotate(ef).rotate(DVec2::new(eg.x, -eg.y));
                rot[g as usize] = r.normalize_or(DVec2::X);
                order.push(g);
            }
        }
    }
    rot
}
