//! Trousers: the four parts (front and back, left and right) from the leg loops.

use super::*;

/// The middle of the garment's depth at each level: of the body loop, or (for trousers,
/// `legs`) of the two leg loops where there is no body loop.
pub(super) fn depth_middles(levels: &[Level], legs: bool) -> Vec<(f32, f32)> {
    let mid = |c: &Chain| (0.5 * (c.z_range.0 + c.z_range.1)) as f32;
    levels
        .iter()
        .filter_map(|lv| match (lv.torso, lv.sleeves) {
            (Some(i), _) => Some((lv.y, mid(&lv.chains[i]))),
            (None, [Some(a), Some(b)]) if legs => {
                Some((lv.y, 0.5 * (mid(&lv.chains[a]) + mid(&lv.chains[b]))))
            }
            _ => None,
        })
        .collect()
}

/// Linear interpolation in sorted (x, y) knots, constant beyond the ends. The knots are the
/// levels' (nearly evenly spaced), so the pair round x is found as slicing finds its planes
/// (`Spacing`), not by a binary search per vertex (which cost more than the cut it served).
pub(super) struct Knots {
    pub(super) xs: Vec<f32>,
    pub(super) ys: Vec<f32>,
    pub(super) spacing: crate::geom::slice::Spacing,
}

impl Knots {
    pub(super) fn new(knots: Vec<(f32, f32)>) -> Knots {
        let (xs, ys): (Vec<f32>, Vec<f32>) = knots.into_iter().unzip();
        Knots {
            spacing: crate::geom::slice::Spacing::of(&xs),
            xs,
            ys,
        }
    }

    pub(super) fn at(&self, x: f32) -> f32 {
        let (xs, ys) = (&self.xs, &self.ys);
        match self.spacing.count_below(xs, x) {
            0 => ys.first().copied().unwrap_or(0.0),
            i if i >= xs.len() => ys.last().copied().unwrap_or(0.0),
            i => {
                let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]).max(1e-9);
                ys[i - 1] + (ys[i] - ys[i - 1]) * t
            }
        }
    }
}

/// Trousers: in the lower third two leg loops side by side and no body loop, at the top one
/// loop round the middle and nothing beside it.
pub(super) fn is_trousers(levels: &[Level]) -> bool {
    let n = levels.len();
    let legs = (n / 10..n / 3)
        .filter(|&k| levels[k].torso.is_none() && levels[k].sleeves.iter().all(Option::is_some))
        .count();
    let waist = (n * 17 / 20..n * 19 / 20)
        .filter(|&k| levels[k].torso.is_some() && levels[k].sleeves.iter().all(Option::is_none))
        .count();
    legs > (n / 3 - n / 10) / 2 && waist > (n / 10) / 2
}

/// Trousers in four patches (seed 001 Fig. 13): the crotch is the lowest level where the leg
/// loops have become one; each leg's front and back parted where the garment is as far forward
/// as back, left from right at the crotch point's side-to-side position.
pub(super) fn decompose_trousers(
    garment: &TriMesh,
    cloth: &TriMesh,
    levels: &[Level],
    x0: f64,
    trim_faces: Vec<u32>,
    other_faces: Vec<u32>,
    t0: crate::clock::Stopwatch,
    flatten: bool,
) -> Result<Decomposition, DecomposeError> {
    let n = levels.len();
    let crotch_k = (n / 4..n)
        .find(|&k| levels[k].torso.is_some())
        .ok_or(DecomposeError::NoCrotch)?;
    let lv = &levels[crotch_k];
    let c = &lv.chains[lv.torso.expect("found")];
    // The crotch point: the loop's lowest-middle point, between the legs.
    let crotch = Vec3::new(
        c.centroid.x as f32,
        lv.y,
        (0.5 * (c.z_range.0 + c.z_range.1)) as f32,
    );
    let x_c = crotch.x;
    let _ = x0;
    let mids = Knots::new(depth_middles(levels, true));
    let z_mid = |y: f32| mids.at(y);
    let mut landmarks = BTreeMap::new();
    landmarks.insert("crotch", crotch);
    let landmarks_ms = t0.ms();
    let t1 = crate::clock::Stopwatch::start();
    let all = vec![true; cloth.positions.len()];
    let (cut, _, _) = split_along_masked(cloth, |p| p.z - z_mid(p.y), &all, 0.0);
    let all = vec![true; cut.positions.len()];
    let (mut cut, _, _) = split_along_masked(&cut, |p| p.x - x_c, &all, 0.0);
    let mut part: Vec<u8> = (0..cut.triangles.len())
        .map(|f| {
            let [a, b, d] = cut.corners(f);
            let m = (a + b + d) / 3.0;
            match (m.z >= z_mid(m.y), m.x >= x_c) {
                (true, true) => 0,
                (true, false) => 1,
                (false, true) => 2,
                (false, false) => 3,
            }
        })
        .collect();
    let comps = place_scraps(&mut cut, &mut part);
    let patches = cut_patches(&cut, &part, comps, &TROUSER_PATCHES, flatten);
    let cut_ms = t1.ms();
    let timed = (landmarks_ms, cut_ms);
    let pieces = (trim_faces, other_faces);
    Ok(assemble(
        garment, patches, flatten, false, pieces, landmarks, timed,
    ))
}
