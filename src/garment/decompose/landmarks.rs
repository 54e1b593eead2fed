//! The levels of a top (its slice loops), the armpits and the sleeves beyond their armholes: what the cuts are placed by.

use super::*;

/// A slice chain as a polygon in (x, z), open chains closed by their chord.
pub(super) struct Chain {
    pub(super) points: Vec<crate::geom::slice::LoopPoint>,
    pub(super) perimeter: f64,
    pub(super) x_range: (f64, f64),
    pub(super) z_range: (f64, f64),
    pub(super) centroid: DVec2,
}

impl Chain {
    pub(super) fn new(l: SliceLoop) -> Chain {
        let perimeter = l.perimeter();
        let (mut x_range, mut z_range) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
        let mut sum = DVec2::ZERO;
        for p in l.positions() {
            let q = DVec2::new(p.x as f64, p.z as f64);
            x_range = (x_range.0.min(q.x), x_range.1.max(q.x));
            z_range = (z_range.0.min(q.y), z_range.1.max(q.y));
            sum += q;
        }
        Chain {
            perimeter,
            x_range,
            z_range,
            centroid: sum / l.points.len().max(1) as f64,
            points: l.points,
        }
    }
    /// The points in (x, z).
    pub(super) fn poly(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.points
            .iter()
            .map(|p| DVec2::new(p.position.x as f64, p.position.z as f64))
    }
    pub(super) fn spans(&self, x: f64) -> bool {
        self.x_range.0 <= x && x <= self.x_range.1
    }
}

/// The body loop and the free sleeve loops (left, right) of one level.
pub(super) struct Level {
    pub(super) y: f32,
    pub(super) chains: Vec<Chain>,
    pub(super) torso: Option<usize>,
    pub(super) sleeves: [Option<usize>; 2],
}

pub(super) fn levels_of(mesh: &TriMesh, x0: f64) -> Vec<Level> {
    let bb = mesh.bounding_box();
    let heights: Vec<f32> = (0..LEVELS)
        .map(|k| bb.min.y + (k as f32 + 0.5) * bb.size().y / LEVELS as f32)
        .collect();
    slice_horizontal(&mesh.positions, &mesh.triangles, &heights)
        .into_iter()
        .zip(&heights)
        .map(|(loops, &y)| {
            let chains: Vec<Chain> = join_chains(loops, 0.02)
                .into_iter()
                .filter(|l| l.points.len() >= 3)
                .map(Chain::new)
                .collect();
            let torso = chains
                .iter()
                .enumerate()
                .filter(|(_, c)| c.spans(x0))
                .max_by(|a, b| a.1.perimeter.total_cmp(&b.1.perimeter))
                .map(|(i, _)| i);
            let sleeve = |sign: f64| {
                chains
                    .iter()
                    .enumerate()
                    .filter(|(i, c)| {
                        Some(*i) != torso
                            && !c.spans(x0)
                            && (c.centroid.x - x0) * sign > 0.0
                            && c.perimeter > 0.08
                    })
                    .max_by(|a, b| a.1.perimeter.total_cmp(&b.1.perimeter))
                    .map(|(i, _)| i)
            };
            Level {
                y,
                torso,
                sleeves: [sleeve(1.0), sleeve(-1.0)],
                chains,
            }
        })
        .collect()
}

/// Closes boundary loops shorter than `max_perimeter` with a fan round their centre (on a copy,
/// for finding landmarks on a scan with holes).
pub(super) fn close_small_holes(mesh: TriMesh, max_perimeter: f32) -> TriMesh {
    let loops = mesh.boundary_loops();
    let mut out = TriMesh::new(mesh.positions, mesh.triangles);
    for lp in loops {
        let pts: Vec<Vec3> = lp.iter().map(|&v| out.positions[v as usize]).collect();
        let per: f32 = (0..pts.len())
            .map(|i| pts[i].distance(pts[(i + 1) % pts.len()]))
            .sum();
        if per >= max_perimeter || pts.len() < 3 {
            continue;
        }
        let c = out.positions.len() as u32;
        out.positions
            .push(pts.iter().copied().sum::<Vec3>() / pts.len() as f32);
        for i in 0..lp.len() {
            // Boundary loops run with the faces on their left: the fan runs the other way.
            out.triangles.push([lp[(i + 1) % lp.len()], lp[i], c]);
        }
    }
    out
}

pub(super) struct Sleeve {
    pub(super) armpit: Vec3,
    pub(super) shoulder: Vec3,
    pub(super) normal: Vec3,
    pub(super) ring_centre: Vec3,
    pub(super) ring_radius: f32,
}

/// Finds the armpit, the shoulder point above it and the armhole plane of one side.
///
/// The armpit is first looked for at the highest level where the sleeve hangs free for five
/// levels running; where no plane through it rings the sleeve alone (a draped sleeve that has
/// only just come away from the body there, so the gap is a slit and every plane through it
/// also clips the body's cloth in front or behind), one level lower, down the five.
pub(super) fn find_sleeve(
    work: &TriMesh,
    levels: &[Level],
    x0: f64,
    side: usize,
) -> Result<Sleeve, DecomposeError> {
    let name = if side == 0 { "left" } else { "right" };
    let n = levels.len();
    let free = |k: usize| levels[k].torso.is_some() && levels[k].sleeves[side].is_some();
    let k_a = (n / 4..(n * 19 / 20))
        .rev()
        .find(|&k| k >= 4 && (k - 4..=k).all(free))
        .ok_or(DecomposeError::NoArmpit(name))?;
    let mut first_error = None;
    for k in (k_a - 4..=k_a).rev() {
        match sleeve_at(work, levels, x0, side, k) {
            Ok(sleeve) => return Ok(sleeve),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.expect("five levels were tried"))
}

/// The armpit on level `k_a` (where the sleeve hangs free of the body), the shoulder point
/// above it and the armhole through it.
fn sleeve_at(
    work: &TriMesh,
    levels: &[Level],
    x0: f64,
    side: usize,
    k_a: usize,
) -> Result<Sleeve, DecomposeError> {
    let sign = if side == 0 { 1.0 } else { -1.0 };
    let name = if side == 0 { "left" } else { "right" };
    let lv = &levels[k_a];
    let sl = &lv.chains[lv.sleeves[side].expect("free")];
    let to = &lv.chains[lv.torso.expect("free")];
    let inner = sl
        .poly()
        .min_by(|a, b| ((a.x - x0) * sign).total_cmp(&((b.x - x0) * sign)))
        .expect("a chain has points");
    let outer_torso = to
        .poly()
        .filter(|p| (p.x - x0) * sign > 0.0)
        .min_by(|a, b| a.distance(inner).total_cmp(&b.distance(inner)))
        .unwrap_or(inner);
    let mid = (inner + outer_torso) * 0.5;
    let armpit = Vec3::new(mid.x as f32, lv.y, mid.y as f32);
    // The shoulder point: the top of the garment above the armpit.
    let band = |p: &Vec3| ((p.x - armpit.x).abs()) < 0.015;
    let shoulder = work
        .positions
        .iter()
        .filter(|p| band(p))
        .copied()
        .max_by(|a, b| a.y.total_cmp(&b.y))
        .unwrap_or(armpit + Vec3::Y * 0.15);
    // The armhole: the shortest ring round the sleeve cut by a plane through the armpit.
    let reach = 0.45f32;
    let close: Vec<bool> = work
        .positions
        .iter()
        .map(|p| p.distance(armpit) < reach && (p.x - armpit.x) * sign as f32 > -0.08)
        .collect();
    let near_faces: Vec<u32> = (0..work.triangles.len() as u32)
        .filter(|&f| {
            work.triangles[f as usize]
                .iter()
                .all(|&v| close[v as usize])
        })
        .collect();
    // On its own (a fraction of the garment's vertices), as 25 planes slice it.
    let near = work.submesh(&near_faces);
    let mut best: Option<(f64, Vec3, Vec3, f32)> = None;
    for step in 0..=24 {
        let phi = (-75.0f32 + 5.0 * step as f32).to_radians();
        let normal = Vec3::new(sign as f32 * phi.cos(), phi.sin(), 0.0);
        let plane = Plane {
            origin: armpit,
            normal,
        };
        for l in join_chains(slice(&near.positions, &near.triangles, &plane), 0.02) {
            // A ring round a sleeve: closed, and at least as long as a wrist is round.
            if !l.closed || l.points.len() < 6 || l.perimeter() < 0.15 {
                continue;
            }
            // The ring through the armpit, round the sleeve (its centre beyond the armpit).
            let through = l
                .positions()
                .map(|p| p.distance(armpit))
                .fold(f32::MAX, f32::min)
                < 0.03;
            let c = l.centroid();
            if !through || (c.x - armpit.x) * (sign as f32) < 0.0 {
                continue;
            }
            let per = l.perimeter();
            let radius = l.positions().map(|p| p.distance(c)).fold(0.0, f32::max);
            if best.is_none_or(|b| per < b.0) {
                best = Some((per, normal, c, radius));
            }
        }
    }
    let (_, normal, ring_centre, ring_radius) = best.ok_or(DecomposeError::NoArmhole(name))?;
    Ok(Sleeve {
        armpit,
        shoulder,
        normal,
        ring_centre,
        ring_radius,
    })
}
