//! The panels: each outline meshed flat, the front and back sewn where their silhouettes meet, and the sleeves lowered.

use super::*;

/// A closed polygon's points `boundary` (in order) and points inside on a grid of `spacing`,
/// triangulated with the outline kept (constrained Delaunay), faces outside dropped. `None`
/// when the outline crosses itself (its edges cannot all be kept).
pub(super) fn mesh_panel(boundary: &[DVec2], spacing: f64) -> Option<(Vec<DVec2>, Vec<[u32; 3]>)> {
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
    let mut pts: Vec<DVec2> = boundary.to_vec();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in boundary {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let near_rim = |q: DVec2| {
        let n = boundary.len();
        (0..n).any(|i| {
            let (a, b) = (boundary[i], boundary[(i + 1) % n]);
            let d = b - a;
            let t = ((q - a).dot(d) / d.length_squared().max(1e-18)).clamp(0.0, 1.0);
            q.distance(a + d * t) < 0.6 * spacing
        })
    };
    let (nx, ny) = (
        ((hi.x - lo.x) / spacing).ceil() as usize,
        ((hi.y - lo.y) / spacing).ceil() as usize,
    );
    for j in 0..=ny {
        for i in 0..=nx {
            // Rows staggered by half a step: near-equilateral triangles.
            let q = lo
                + DVec2::new(
                    (i as f64 + 0.5 * (j % 2) as f64) * spacing,
                    j as f64 * spacing * 0.866,
                );
            if q.y > hi.y {
                continue;
            }
            if point_in_polygon(boundary, q) && !near_rim(q) {
                pts.push(q);
            }
        }
    }
    let n = boundary.len();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let vertices: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p.x, p.y)).collect();
    // Crossing outline edges are reported, not panicked on (`bulk_load_cdt` panics).
    let mut crossed = 0;
    let cdt =
        ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(vertices, edges, |_| {
            crossed += 1
        });
    let Ok(cdt) = cdt else {
        return Some((pts, Vec::new()));
    };
    if crossed > 0 {
        return None;
    }
    let mut tris = Vec::new();
    for f in cdt.inner_faces() {
        let v = f.vertices().map(|v| v.fix().index() as u32);
        let c = v.iter().fold(DVec2::ZERO, |s, &i| s + pts[i as usize]) / 3.0;
        if point_in_polygon(boundary, c) {
            tris.push(v);
        }
    }
    Some((pts, tris))
}

/// The distance from `q` to the nearest of the segments `lines`.
pub(super) fn distance_to(lines: &[[DVec2; 2]], q: DVec2) -> f64 {
    lines
        .iter()
        .map(|[a, b]| {
            let d = *b - *a;
            let t = ((q - *a).dot(d) / d.length_squared().max(1e-18)).clamp(0.0, 1.0);
            q.distance(*a + d * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// One photo's panel outline: traced, upright, resampled every `spacing` between its key points
/// (found on a 5 mm resampling, so they are points of the outline), with each key point's
/// place in it and turning.
pub(super) struct Panel {
    pub(super) outline: Vec<DVec2>,
    pub(super) corners: Vec<usize>,
    pub(super) turn: Vec<f64>,
}

/// How far from upright (degrees) a photo may be turned and still be set upright.
pub const UPRIGHT_DEGREES: f64 = 10.0;

/// The resampling on which key points are found (m).
pub(super) const FINE: f64 = 0.005;

pub(super) fn panel(
    pic: &Picture,
    which: &'static str,
    p: &PhotoParams,
    mirror: bool,
) -> Result<(Panel, Vec<bool>), PhotoError> {
    let mask = garment_mask(pic, which)?;
    let traced = trace(&mask, pic.width, pic.height);
    let mut up = upright(&traced, p.length as f64);
    if mirror {
        for q in up.iter_mut() {
            q.x = -q.x;
        }
        up.reverse();
    }
    let fine = resample(&up, FINE);
    let fine_turn = turning(&fine, FINE);
    let fine_corners = corners(&fine_turn, FINE);
    if fine_corners.len() < 6 {
        return Err(PhotoError::FewCorners(which, fine_corners.len()));
    }
    // Between key points, every `spacing`.
    let step = p.spacing as f64;
    let mut outline = Vec::new();
    let mut at = Vec::new();
    for k in 0..fine_corners.len() {
        let piece = section(
            &fine,
            fine_corners[k],
            fine_corners[(k + 1) % fine_corners.len()],
        );
        let length: f64 = piece.windows(2).map(|w| w[0].distance(w[1])).sum();
        let m = ((length / step).round() as usize).max(1);
        at.push(outline.len());
        outline.extend_from_slice(&resample_polyline(&piece, m)[..m]);
    }
    let turn = fine_corners.iter().map(|&c| fine_turn[c]).collect();
    Ok((
        Panel {
            outline,
            corners: at,
            turn,
        },
        mask,
    ))
}

/// Vertices at exactly the same place made one (the two panels' shared silhouette points).
pub(super) fn weld_exact(mesh: TriMesh) -> TriMesh {
    let mut index: std::collections::HashMap<[u32; 3], u32> = Default::default();
    let mut positions = Vec::new();
    let remap: Vec<u32> = mesh
        .positions
        .iter()
        .map(|p| {
            *index
                .entry(p.to_array().map(f32::to_bits))
                .or_insert_with(|| {
                    positions.push(*p);
                    positions.len() as u32 - 1
                })
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|v| remap[v as usize]))
        .collect();
    TriMesh {
        positions,
        triangles,
        uvs: None,
        normals: None,
        groups: mesh.groups,
    }
}

/// Turns each sleeve down by `sleeve_drop` about the middle of its root (halfway from the
/// underarm, the sharpest concave key point on its side, to the outline above it), the turn
/// growing from none at the underarm's x to all of it `SLEEVE_BLEND` beyond.
pub(super) fn lower_sleeves(mesh: &mut TriMesh, panel: &Panel, p: &PhotoParams) {
    let (outline, turn) = (&panel.outline, &panel.turn);
    for side in [1.0f64, -1.0] {
        // The underarm: a concave key point (turning right on a counter-clockwise outline) on
        // this side, the sharpest.
        let Some(k) = (0..panel.corners.len())
            .filter(|&k| turn[k] < 0.0 && outline[panel.corners[k]].x * side > 0.0)
            .max_by(|&a, &b| (-turn[a]).total_cmp(&-turn[b]))
        else {
            continue;
        };
        let u = panel.corners[k];
        // The pivot: halfway up the sleeve's root, between the underarm and the outline's top
        // above it, so the sleeve's top stretches and its underside gathers alike.
        let under = outline[u];
        let top = outline
            .iter()
            .filter(|q| (q.x - under.x).abs() < 0.02)
            .map(|q| q.y)
            .fold(under.y, f64::max);
        let pivot = DVec2::new(under.x, 0.5 * (under.y + top));
        let angle = -side * (p.sleeve_drop as f64).to_radians();
        for q in mesh.positions.iter_mut() {
            let x = q.x as f64 * side;
            let s = ((x - pivot.x * side) / SLEEVE_BLEND as f64).clamp(0.0, 1.0);
            if s <= 0.0 {
                continue;
            }
            let w = s * s * (3.0 - 2.0 * s);
            let (c, sn) = ((angle * w).cos(), (angle * w).sin());
            let d = DVec2::new(q.x as f64, q.y as f64) - pivot;
            let r = pivot + DVec2::new(c * d.x - sn * d.y, sn * d.x + c * d.y);
            q.x = r.x as f32;
            q.y = r.y as f32;
        }
    }
}
