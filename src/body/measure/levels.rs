//! The body cut into its levels: the axis, the torso loop followed through them, and the crotch, armpit, neck, chest, hip and waist levels found first.

use super::*;

impl Levels {
    /// Cuts the body into `PLANES` levels, finds its axis, and follows the torso loop up and
    /// down from mid-height.
    pub(super) fn cut(mesh: &TriMesh) -> Result<Levels, MeasureError> {
        let bb = mesh.bounding_box();
        let stature = bb.size().y;
        if !(1.0..=2.5).contains(&stature) {
            return Err(MeasureError::Height(stature));
        }
        let (y0, s) = (bb.min.y, stature);
        let heights: Vec<f32> = (0..PLANES)
            .map(|k| y0 + (k as f32 + 0.5) * s / PLANES as f32)
            .collect();
        let sliced = slice_horizontal(&mesh.positions, &mesh.triangles, &heights);
        // The axis: the centre of the loop around the bounding box's middle at 60 % of stature.
        let mid = (0.6 * PLANES as f32) as usize;
        let centre = DVec2::new(bb.center().x as f64, bb.center().z as f64);
        // The largest closed loop centred near the middle of the bounding box (the box's own
        // centre can fall outside the torso: the feet reach forward).
        let axis_loop = sliced[mid]
            .iter()
            .filter(|l| l.closed && (l.centroid().x as f64 - centre.x).abs() < 0.1)
            .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
            .ok_or(MeasureError::NoTorso)?;
        let c = axis_loop.centroid();
        let axis = DVec2::new(c.x as f64, c.z as f64);
        let levels: Vec<Level> = sliced
            .into_iter()
            .zip(&heights)
            .map(|(loops, &y)| Level {
                y,
                loops: loops
                    .into_iter()
                    .filter(|l| l.closed && l.points.len() >= 3)
                    .collect(),
                torso: None,
            })
            .collect();
        let mut lv = Levels {
            levels,
            axis,
            floor_y: y0,
            stature: s,
        };
        lv.follow_torso(mid);
        Ok(lv)
    }

    /// Follows the torso up and down from level `mid`: at each level the loop enclosing the
    /// centre of the torso loop next to it (the body's axis bends: the neck sits forward of the
    /// waist).
    pub(super) fn follow_torso(&mut self, mid: usize) {
        let axis = self.axis;
        for range in [
            (mid..PLANES).collect::<Vec<_>>(),
            (0..mid).rev().collect::<Vec<_>>(),
        ] {
            let mut centre_here = axis;
            for k in range {
                let plane = Plane::horizontal(self.levels[k].y);
                // The outermost loop around the centre (inner loops: mouth, nostrils, ear
                // canals).
                let found = self.levels[k]
                    .loops
                    .iter()
                    .enumerate()
                    // Centred on the axis: where the thighs nearly touch, a leg loop can cross
                    // the axis by a millimetre, and following it would track the leg down.
                    .filter(|(_, l)| {
                        (l.centroid().x as f64 - axis.x).abs() < TORSO_OFFSET_X
                            && l.contains_2d(&plane, centre_here)
                    })
                    .max_by(|a, b| a.1.perimeter().total_cmp(&b.1.perimeter()))
                    .map(|(i, _)| i);
                self.levels[k].torso = found;
                match found {
                    Some(i) => {
                        let c = self.levels[k].loops[i].centroid();
                        centre_here = DVec2::new(c.x as f64, c.z as f64);
                    }
                    None => centre_here = axis,
                }
            }
        }
    }

    /// The level at fraction `f` of stature.
    pub(super) fn frac(&self, f: f32) -> usize {
        ((f * PLANES as f32) as usize).min(PLANES - 1)
    }

    /// Whether the torso loop at `k` is the torso alone: one reaching further than 14 % of
    /// stature from the axis has the hands joined to it.
    pub(super) fn alone(&self, k: usize) -> bool {
        self.levels[k].torso.is_some_and(|i| {
            self.levels[k].loops[i]
                .positions()
                .all(|p| ((p.x as f64 - self.axis.x).abs() as f32) < 0.14 * self.stature)
        })
    }

    /// The torso's tape girth at `k`, where it is the torso alone.
    pub(super) fn torso_girth(&self, k: usize) -> Option<f64> {
        self.levels[k]
            .torso
            .filter(|_| self.alone(k))
            .map(|i| tape(&self.levels[k].loops[i], self.levels[k].y))
    }

    /// The level in `range` of the largest (or smallest) torso girth, and the girth.
    pub(super) fn arg(
        &self,
        range: std::ops::Range<usize>,
        want_max: bool,
    ) -> Option<(usize, f64)> {
        range
            .filter_map(|k| self.torso_girth(k).map(|g| (k, g)))
            .reduce(|a, b| {
                if (b.1 > a.1) == want_max && b.1 != a.1 {
                    b
                } else {
                    a
                }
            })
    }

    pub(super) fn torso_loop(&self, k: usize) -> &SliceLoop {
        &self.levels[k].loops[self.levels[k].torso.expect("a torso level")]
    }

    /// A free arm loop at `k` on the `sign` side of the axis (over `MIN_ARM_LOOP` round).
    pub(super) fn side_loop(&self, k: usize, sign: f64) -> Option<usize> {
        let lv = &self.levels[k];
        lv.loops.iter().enumerate().position(|(i, l)| {
            let cen = l.centroid();
            Some(i) != lv.torso
                && (cen.x as f64 - self.axis.x) * sign > 0.08
                && l.perimeter() > MIN_ARM_LOOP
        })
    }

    /// Whether the torso at `k` is narrower than 35 % of stature: a wider one still carries its
    /// arms (a T-pose: what hangs free at that level are the hands), so that level is no armpit.
    pub(super) fn narrow_torso(&self, k: usize) -> bool {
        self.levels[k].torso.is_some_and(|i| {
            let xs = self.levels[k].loops[i].positions().map(|p| p.x);
            let (lo, hi) = xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo < 0.35 * self.stature
        })
    }

    /// The crotch (the lowest level, from 30 % of stature up, whose loop encloses the axis), the
    /// armpit (from the head down, the first level with a free arm loop on each side), and the
    /// neck, chest, hip and waist girths' levels.
    pub(super) fn key_levels(&self) -> Result<KeyLevels, MeasureError> {
        let frac = |f| self.frac(f);
        let crotch = (frac(0.30)..frac(0.65))
            .find(|&k| self.levels[k].torso.is_some())
            .ok_or(MeasureError::NoCrotch)?;
        let armpit = (frac(0.55)..frac(0.80))
            .rev()
            .find(|&k| {
                self.narrow_torso(k)
                    && self.side_loop(k, 1.0).is_some()
                    && self.side_loop(k, -1.0).is_some()
            })
            .ok_or(MeasureError::NoArmpits)?;
        let neck = self
            .arg(armpit + frac(0.06)..frac(0.88), false)
            .ok_or(MeasureError::NoLevel("neck"))?;
        let chest = self
            .arg(armpit.saturating_sub(frac(0.12))..armpit, true)
            .ok_or(MeasureError::NoLevel("chest"))?;
        let hip = self
            .arg(crotch + 1..crotch + frac(0.12), true)
            .ok_or(MeasureError::NoLevel("hip"))?;
        let waist = self
            .arg(hip.0 + 1..chest.0, false)
            .ok_or(MeasureError::NoLevel("waist"))?;
        Ok(KeyLevels {
            crotch,
            armpit,
            neck,
            chest,
            hip,
            waist,
        })
    }
}
