//! Each patch unrolled flat (its pattern piece), with how far its edges stretch.

use super::*;

/// A patch as cut, not unrolled.
pub(super) fn unflattened(name: PatchName, mesh: TriMesh) -> Patch {
    Patch {
        name,
        mesh,
        flat: Vec::new(),
        edge_deviation: 0.0,
        edges: 0,
        cut_pairs: Vec::new(),
    }
}

/// The cut patches as `Patch`es, flattened when asked (each given as its pieces; otherwise as
/// one mesh): independently, so shared among the cores, largest first.
pub(super) fn unroll(
    patches: Vec<(PatchName, Vec<TriMesh>)>,
    flatten: bool,
) -> (Vec<Patch>, Vec<Vec<Vec<u32>>>) {
    if flatten {
        crate::par::map_by_cost(
            &patches,
            |(_, pieces)| pieces.iter().map(|p| p.triangles.len()).sum::<usize>() as f64,
            |(name, pieces)| flatten_patch(*name, pieces),
        )
        .into_iter()
        .unzip()
    } else {
        patches
            .into_iter()
            .map(|(name, mut meshes)| {
                // Unflattened, a patch comes as one mesh (`cut_patches`).
                debug_assert_eq!(meshes.len(), 1, "{name}");
                let mesh = meshes.swap_remove(0);
                let rims = mesh.boundary_loops();
                (unflattened(name, mesh), rims)
            })
            .unzip()
    }
}

/// Flattens each piece of a patch, stands it upright (the garment's up along +v) and lays the
/// pieces side by side; the patch's texture chart is that layout scaled into the unit square.
/// Returns the patch and its mesh's boundary loops.
pub(super) fn flatten_patch(name: PatchName, pieces: &[TriMesh]) -> (Patch, Vec<Vec<u32>>) {
    use crate::geom::flatten::flatten_connected;
    use glam::Vec2;
    let mut out = TriMesh::default();
    let mut flat: Vec<Vec2> = Vec::new();
    let mut cut_pairs = Vec::new();
    let mut rims: Vec<Vec<u32>> = Vec::new();
    let (mut dev_sum, mut edges) = (0.0, 0usize);
    let mut x_at = 0.0f32;
    for piece in pieces {
        let base = out.positions.len() as u32;
        let (pm, mut uv, pairs, dev, n_edges, piece_rims) = match flatten_connected(piece) {
            Ok(f) => (
                f.mesh,
                f.uv,
                f.cut_pairs,
                f.mean_abs_edge_deviation,
                f.edges,
                f.rims,
            ),
            // A closed scrap: keep it, projected (it counts with its distortion).
            Err(_) => {
                let uv: Vec<Vec2> = piece
                    .positions
                    .iter()
                    .map(|p| Vec2::new(p.x, p.y))
                    .collect();
                let (d, e) = crate::geom::flatten::edge_deviation_and_count(piece, &uv);
                let rims = piece.boundary_loops();
                (piece.clone(), uv, Vec::new(), d, e, rims)
            }
        };
        // Upright: the garment's y increases along +v (area-weighted gradient of y).
        let mut g = Vec2::ZERO;
        for (f, t) in pm.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|v| uv[v as usize]);
            let [ya, yb, yc] = t.map(|v| pm.positions[v as usize].y);
            let (e1, e2) = (b - a, c - a);
            let det = e1.perp_dot(e2);
            if det.abs() < 1e-12 {
                continue;
            }
            // ∇y in the plane: solve [e1 e2]^T ∇ = (yb − ya, yc − ya).
            let grad = Vec2::new(
                (e2.y * (yb - ya) - e1.y * (yc - ya)) / det,
                (-e2.x * (yb - ya) + e1.x * (yc - ya)) / det,
            );
            g += grad * pm.face_area(f);
        }
        let angle = if g.length() > 1e-9 {
            std::f32::consts::FRAC_PI_2 - g.y.atan2(g.x)
        } else {
            0.0
        };
        let rot = Vec2::from_angle(angle);
        for p in uv.iter_mut() {
            *p = rot.rotate(*p);
        }
        let (lo, hi) = uv
            .iter()
            .fold((Vec2::MAX, Vec2::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
        for p in uv.iter_mut() {
            *p = *p - lo + Vec2::new(x_at, 0.0);
        }
        x_at += (hi - lo).x + 0.02;
        dev_sum += dev * n_edges as f64;
        edges += n_edges;
        cut_pairs.extend(pairs.iter().map(|&(a, b)| (a + base, b + base)));
        // The appended mesh's loops are the pieces' in turn, offset (as its own would come).
        rims.extend(
            piece_rims
                .into_iter()
                .map(|l| l.into_iter().map(|v| v + base).collect()),
        );
        let mut pm = pm;
        pm.uvs = None;
        out.append(&pm);
        flat.extend(uv);
    }
    let (lo, hi) = flat
        .iter()
        .fold((Vec2::MAX, Vec2::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
    let span = (hi - lo).max_element().max(1e-9);
    out.uvs = Some(flat.iter().map(|p| (*p - lo) / span).collect());
    let patch = Patch {
        name,
        mesh: out,
        flat,
        edge_deviation: dev_sum / edges.max(1) as f64,
        edges,
        cut_pairs,
    };
    (patch, rims)
}
