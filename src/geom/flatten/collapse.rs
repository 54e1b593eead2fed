//! Edges too short to flatten well collapsed before flattening (folded pairs dropped, rim ends kept).

use super::*;

/// Merges the ends of edges shorter than `min_len` (the slivers a cut leaves where it passes
/// close to a vertex): an interior end goes to a boundary end, so rims (and the seams on them)
/// stay exactly as they are; each vertex moves at most once. Faces left degenerate are dropped,
/// groups kept.
pub fn collapse_short_edges(mesh: &TriMesh, min_len: f32) -> TriMesh {
    collapsed(mesh, min_len).unwrap_or_else(|| mesh.clone())
}

/// `collapse_short_edges`, or `None` when no edge is that short (nothing to copy).
pub(super) fn collapsed(mesh: &TriMesh, min_len: f32) -> Option<TriMesh> {
    let short = short_edges(mesh, min_len);
    if short.is_empty() {
        return None;
    }
    let n = mesh.positions.len();
    let boundary = rim_ends(mesh, &short);
    let mut to: Vec<u32> = (0..n as u32).collect();
    let mut moved = vec![false; n];
    let mut pos = mesh.positions.clone();
    // In face order; an edge whose ends have not moved is as short as it was.
    for &(a, b) in &short {
        let (a, b) = (a as usize, b as usize);
        if moved[a] || moved[b] || to[a] != a as u32 || to[b] != b as u32 {
            continue;
        }
        let (keep, go) = match (boundary[a], boundary[b]) {
            (true, true) => continue,
            (true, false) => (a, b),
            (false, true) => (b, a),
            (false, false) => {
                pos[a] = 0.5 * (pos[a] + pos[b]);
                (a, b)
            }
        };
        to[go] = keep as u32;
        moved[go] = true;
        moved[keep] = true;
    }
    if !moved.iter().any(|&m| m) {
        return None;
    }
    let mut out = TriMesh {
        positions: pos,
        triangles: mesh.triangles.clone(),
        uvs: mesh.uvs.clone(),
        normals: None,
        groups: mesh.groups.clone(),
    };
    let mut keep_faces = Vec::with_capacity(mesh.triangles.len());
    for (f, t) in out.triangles.iter_mut().enumerate() {
        *t = t.map(|v| to[v as usize]);
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            keep_faces.push(f as u32);
        }
    }
    // Only faces round a merged vertex can have come to lie on another.
    drop_folded_pairs(&out.triangles, &mut keep_faces, |t| {
        t.iter().any(|&v| moved[v as usize])
    });
    Some(crate::geom::clip::keep_faces(&out, &keep_faces))
}

/// Drops from `faces` (indices into `triangles`, increasing) the faces a merge laid onto each
/// other: where an edge's ends shared a neighbour that was not a corner of the edge's own faces,
/// the faces between them come out as a pair on the same three corners, facing opposite ways (a
/// fin of no area, its two edges each of three faces). Both go; of faces on the same corners
/// facing the same way, one stays. Only the faces `touched` takes are looked at.
pub(super) fn drop_folded_pairs(
    triangles: &[[u32; 3]],
    faces: &mut Vec<u32>,
    touched: impl Fn(&[u32; 3]) -> bool,
) {
    let mut keyed: Vec<([u32; 3], bool, u32)> = faces
        .iter()
        .filter(|&&f| touched(&triangles[f as usize]))
        .map(|&f| {
            let t = triangles[f as usize];
            let mut k = t;
            k.sort_unstable();
            // Whether the corners run in the sorted order's cyclic direction.
            let i = t.iter().position(|&v| v == k[0]).unwrap_or(0);
            (k, t[(i + 1) % 3] == k[1], f)
        })
        .collect();
    keyed.sort_unstable();
    if keyed.windows(2).all(|w| w[0].0 != w[1].0) {
        return;
    }
    let mut gone: Vec<u32> = Vec::new();
    for run in keyed.chunk_by(|x, y| x.0 == y.0) {
        if run.len() < 2 {
            continue;
        }
        let (up, down): (Vec<u32>, Vec<u32>) = (
            run.iter().filter(|e| e.1).map(|e| e.2).collect(),
            run.iter().filter(|e| !e.1).map(|e| e.2).collect(),
        );
        let pairs = up.len().min(down.len());
        gone.extend(&up[..pairs]);
        gone.extend(&down[..pairs]);
        // What is left faces one way: one stays.
        let rest = if up.len() > pairs {
            &up[pairs..]
        } else {
            &down[pairs..]
        };
        gone.extend(rest.iter().skip(1));
    }
    gone.sort_unstable();
    faces.retain(|f| gone.binary_search(f).is_err());
}

/// The face edges (a, b) shorter than `min_len`, in face order (an edge of two faces twice).
pub(super) fn short_edges(mesh: &TriMesh, min_len: f32) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if mesh.positions[a as usize].distance(mesh.positions[b as usize]) < min_len {
                out.push((a, b));
            }
        }
    }
    out
}

/// Per vertex, whether it lies on a boundary edge (an edge of exactly one face), answered for
/// the ends of the `short` edges (the only ones `collapsed` asks about; others may read false):
/// from the edges at those vertices alone, not the whole mesh's.
pub(super) fn rim_ends(mesh: &TriMesh, short: &[(u32, u32)]) -> Vec<bool> {
    let n = mesh.positions.len();
    let mut asked = vec![false; n];
    for &(a, b) in short {
        asked[a as usize] = true;
        asked[b as usize] = true;
    }
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b && (asked[a as usize] || asked[b as usize]) {
                edges.push(crate::geom::mesh::edge_key(a, b));
            }
        }
    }
    edges.sort_unstable();
    let mut on = vec![false; n];
    for run in edges.chunk_by(|x, y| x == y) {
        if run.len() == 1 {
            let (a, b) = run[0];
            on[a as usize] = true;
            on[b as usize] = true;
        }
    }
    on
}
