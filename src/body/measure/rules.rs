//! The landmark families, each read off the levels: torso girths, the head's top, crotch and armpits, legs, neck and shoulder points, arms, bust and under-bust, back length.

use super::*;

impl Levels {
    /// The neck, chest, waist and hip girths, their raw perimeters and their loops' centres.
    pub(super) fn torso_girths(&self, keys: &KeyLevels, found: &mut Found) {
        for (measure, girth, mark, (k, g), rule) in [
            (
                Measure::NeckGirth,
                Girth::Neck,
                Landmark::Neck,
                keys.neck,
                "smallest torso girth between shoulders and head",
            ),
            (
                Measure::ChestGirth,
                Girth::Chest,
                Landmark::Chest,
                keys.chest,
                "largest torso girth within 12 % of stature below the armpits",
            ),
            (
                Measure::WaistGirth,
                Girth::Waist,
                Landmark::Waist,
                keys.waist,
                "smallest torso girth between hip and chest",
            ),
            (
                Measure::HipGirth,
                Girth::Hip,
                Landmark::Hip,
                keys.hip,
                "largest torso girth within 12 % of stature above the crotch",
            ),
        ] {
            found.m.insert(measure, g);
            found.raw.insert(girth, self.torso_loop(k).perimeter());
            found.mark(mark, self.torso_loop(k).centroid(), rule);
        }
    }

    /// The head's top, the crotch on the axis, and the armpits where the arm loops part from
    /// the torso.
    pub(super) fn extremes(&self, mesh: &TriMesh, keys: &KeyLevels, found: &mut Found) {
        let top = mesh
            .positions
            .iter()
            .copied()
            .fold(Vec3::splat(f32::MIN), |a, p| if p.y > a.y { p } else { a });
        found.mark(Landmark::HeadTop, top, "highest vertex");
        found.mark(
            Landmark::Crotch,
            Vec3::new(
                self.axis.x as f32,
                self.levels[keys.crotch].y,
                self.axis.y as f32,
            ),
            "lowest level where the two leg loops become one",
        );
        for (name, sign) in [(Landmark::ArmpitLeft, 1.0), (Landmark::ArmpitRight, -1.0)] {
            let lv = &self.levels[keys.armpit];
            let arm = &lv.loops[self.side_loop(keys.armpit, sign).expect("found above")];
            // The arm loop's point nearest the axis: where arm and torso part.
            let ax = self.axis.x;
            let p = arm
                .positions()
                .min_by(|a, b| ((a.x as f64 - ax).abs()).total_cmp(&(b.x as f64 - ax).abs()))
                .expect("a loop has points");
            found.mark(
                name,
                p,
                "highest level where the arm loop parts from the torso loop",
            );
        }
    }

    /// The largest leg loop at `k` on the `sign` side of the axis: its tape girth and centre.
    pub(super) fn leg_girth(&self, k: usize, sign: f64) -> Option<(f64, Vec3)> {
        let lv = &self.levels[k];
        lv.loops
            .iter()
            .filter(|l| (l.centroid().x as f64 - self.axis.x) * sign > 0.0)
            .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
            .map(|l| (tape(l, lv.y), l.centroid()))
    }

    /// Knees and ankles (the smallest leg girths in their bands), the thigh (the largest just
    /// below the crotch) and the calf (the largest between ankle and knee); girths of the left
    /// leg.
    pub(super) fn legs(&self, keys: &KeyLevels, found: &mut Found) {
        let frac = |f| self.frac(f);
        for (left, sign) in [(true, 1.0), (false, -1.0)] {
            for (knee, lo, hi) in [(true, 0.20, 0.35), (false, 0.03, 0.12)] {
                let best = (frac(lo)..frac(hi))
                    .filter_map(|k| self.leg_girth(k, sign))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let Some((g, p)) = best else {
                    continue;
                };
                let key = match (knee, left) {
                    (true, true) => Landmark::KneeLeft,
                    (true, false) => Landmark::KneeRight,
                    (false, true) => Landmark::AnkleLeft,
                    (false, false) => Landmark::AnkleRight,
                };
                found.mark(key, p, "smallest leg girth in its band of stature");
                if left {
                    let girth = if knee {
                        Measure::KneeGirth
                    } else {
                        Measure::AnkleGirth
                    };
                    found.m.insert(girth, g);
                }
            }
        }
        let crotch_frac = (self.levels[keys.crotch].y - self.floor_y) / self.stature;
        for (key, lo, hi) in [
            (Measure::ThighGirth, crotch_frac - 0.06, crotch_frac - 0.005),
            (Measure::CalfGirth, 0.12, 0.25),
        ] {
            if let Some((g, _)) = (frac(lo.max(0.0))..frac(hi.max(0.0)))
                .filter_map(|k| self.leg_girth(k, 1.0))
                .max_by(|a, b| a.0.total_cmp(&b.0))
            {
                found.m.insert(key, g);
            }
        }
    }

    /// Neck points on the neck girth loop: front and back (largest and smallest z), sides.
    pub(super) fn neck_points(&self, keys: &KeyLevels, found: &mut Found) {
        let neck_loop = self.torso_loop(keys.neck.0);
        for (name, key) in [
            (Landmark::NeckFront, (|p: Vec3| p.z) as fn(Vec3) -> f32),
            (Landmark::NeckBack, |p: Vec3| -p.z),
            (Landmark::NeckLeft, |p: Vec3| p.x),
            (Landmark::NeckRight, |p: Vec3| -p.x),
        ] {
            found.mark(
                name,
                extreme(neck_loop, key),
                "extreme point of the neck girth loop",
            );
        }
    }

    /// Shoulder points: on the upper outline of the front view, between the neck side and where
    /// the top of the arm comes down to the armpit level, the corner farthest above the chord
    /// joining the two (the shoulder slope turns down into the arm there); and the width
    /// between them.
    pub(super) fn shoulder_points(
        &self,
        mesh: &TriMesh,
        keys: &KeyLevels,
        found: &mut Found,
    ) -> Result<(), MeasureError> {
        let ax = self.axis.x as f32;
        let (armpit_y, neck_y) = (self.levels[keys.armpit].y, self.levels[keys.neck.0].y);
        for (name, sign, neck_side) in [
            (Landmark::ShoulderLeft, 1.0f32, Landmark::NeckLeft),
            (Landmark::ShoulderRight, -1.0, Landmark::NeckRight),
        ] {
            let a = found.at(neck_side);
            let a_off = (a.x - ax) * sign;
            const BIN: f32 = 0.005;
            let mut top: Vec<Option<Vec3>> = Vec::new();
            for &p in &mesh.positions {
                let off = (p.x - ax) * sign;
                if off < a_off || p.y < armpit_y || p.y > neck_y {
                    continue;
                }
                let b = ((off - a_off) / BIN) as usize;
                if b >= top.len() {
                    top.resize(b + 1, None);
                }
                if top[b].is_none_or(|q| p.y > q.y) {
                    top[b] = Some(p);
                }
            }
            let outline: Vec<Vec3> = top.into_iter().flatten().collect();
            let Some(&b) = outline.last() else {
                return Err(MeasureError::NoLevel("shoulder"));
            };
            let a2 = DVec2::new(a_off as f64, a.y as f64);
            let b2 = DVec2::new(((b.x - ax) * sign) as f64, b.y as f64);
            let chord = (b2 - a2).normalize_or_zero();
            let above = |p: Vec3| {
                let q = DVec2::new(((p.x - ax) * sign) as f64, p.y as f64) - a2;
                chord.perp_dot(q)
            };
            let corner = outline
                .iter()
                .copied()
                .max_by(|p, q| above(*p).total_cmp(&above(*q)))
                .expect("not empty");
            found.mark(
                name,
                corner,
                "corner of the front outline between neck side and arm, farthest above their chord",
            );
        }
        let width = found
            .at(Landmark::ShoulderLeft)
            .distance(found.at(Landmark::ShoulderRight));
        found.m.insert(Measure::ShoulderWidth, width as f64);
        Ok(())
    }

    /// The chain of arm-loop centres from the armpit down, each the loop nearest the last.
    pub(super) fn arm_chain(&self, armpit: usize, sign: f64) -> Vec<Vec3> {
        let Some(i0) = self.side_loop(armpit, sign) else {
            return Vec::new();
        };
        let mut prev = self.levels[armpit].loops[i0].centroid();
        let mut out = vec![prev];
        for k in (self.frac(0.2)..armpit).rev() {
            let lv = &self.levels[k];
            let flat = |c: Vec3| (c.x - prev.x).hypot(c.z - prev.z);
            let next = lv
                .loops
                .iter()
                .enumerate()
                .filter(|(i, l)| Some(*i) != lv.torso && l.perimeter() > 0.05)
                .map(|(_, l)| l.centroid())
                .filter(|&c| flat(c) < 0.04)
                .min_by(|a, b| flat(*a).total_cmp(&flat(*b)));
            match next {
                Some(c) => {
                    out.push(c);
                    prev = c;
                }
                None => break,
            }
        }
        out
    }

    /// Wrists and upper arms (across each arm's own axis, `body::arm`), the arm length and the
    /// left arm's girths; returns how far from the axis the arms part from the torso.
    pub(super) fn arms(&self, mesh: &TriMesh, keys: &KeyLevels, found: &mut Found) -> f32 {
        let ax = self.axis.x;
        let armpit_offset_x = (found.at(Landmark::ArmpitLeft).x as f64 - ax)
            .abs()
            .min((found.at(Landmark::ArmpitRight).x as f64 - ax).abs())
            as f32;
        let shoulders = [
            found.at(Landmark::ShoulderLeft),
            found.at(Landmark::ShoulderRight),
        ];
        for sign in [1.0f32, -1.0] {
            let chain = self.arm_chain(keys.armpit, sign as f64);
            let Some(arm) = super::super::arm::measure_arm(
                mesh,
                &chain,
                shoulders[(sign < 0.0) as usize],
                ax as f32,
                armpit_offset_x,
                sign,
            ) else {
                continue;
            };
            let (wrist, upper) = if sign > 0.0 {
                (Landmark::WristLeft, Landmark::UpperArmLeft)
            } else {
                (Landmark::WristRight, Landmark::UpperArmRight)
            };
            found.mark(
                wrist,
                arm.wrist.centre,
                "smallest girth across the arm between 45 % and 90 % of shoulder to hand",
            );
            found.mark(
                upper,
                arm.upper_arm.centre,
                "across the arm at 28 % of the arm length from the shoulder point",
            );
            if sign > 0.0 {
                found.m.insert(Measure::ArmLength, arm.length);
                found.m.insert(Measure::WristGirth, arm.wrist.tape);
                found.m.insert(Measure::UpperArmGirth, arm.upper_arm.tape);
                found.raw.insert(Girth::Wrist, arm.wrist.raw);
                found.raw.insert(Girth::UpperArm, arm.upper_arm.raw);
            }
        }
        armpit_offset_x
    }

    /// The front (or back) profile of the torso at `k`: z of its front- (back-) most point.
    pub(super) fn profile(&self, k: usize, front: bool) -> Option<f32> {
        self.levels[k].torso.map(|i| {
            let zs = self.levels[k].loops[i].positions().map(|p| p.z);
            if front {
                zs.fold(f32::MIN, f32::max)
            } else {
                zs.fold(f32::MAX, f32::min)
            }
        })
    }

    /// The profile smoothed over five levels.
    pub(super) fn smoothed(&self, k: usize, front: bool) -> Option<f32> {
        let vals: Vec<f32> = (k.saturating_sub(2)..=(k + 2).min(PLANES - 1))
            .filter_map(|j| self.profile(j, front))
            .collect();
        (!vals.is_empty()).then(|| vals.iter().sum::<f32>() / vals.len() as f32)
    }

    /// Bust point: the front-most point of the torso between the chest level less 5 % of
    /// stature and the armpit; under-bust: below it (1.5–10 % of stature, above the waist), the
    /// level where the front profile turns most sharply from receding to upright (the fold
    /// under the breasts), or a note that there is none.
    pub(super) fn bust(&self, keys: &KeyLevels, found: &mut Found) -> Result<(), MeasureError> {
        let frac = |f| self.frac(f);
        let bust_k = (keys.chest.0.saturating_sub(frac(0.05))..keys.armpit)
            .filter_map(|k| self.smoothed(k, true).map(|z| (k, z)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
            .ok_or(MeasureError::NoLevel("bust"))?;
        found.mark(
            Landmark::BustPoint,
            extreme(self.torso_loop(bust_k), |p| p.z),
            "front-most point of the torso around the chest level",
        );
        let d = frac(0.01).max(1);
        let under_range = (bust_k.saturating_sub(frac(0.06)).max(keys.waist.0 + d + 1))
            ..bust_k.saturating_sub(frac(0.015));
        let turn = |k: usize| -> Option<f32> {
            Some(
                self.smoothed(k + d, true)? + self.smoothed(k - d, true)?
                    - 2.0 * self.smoothed(k, true)?,
            )
        };
        let fold = under_range
            .filter_map(|k| Some((k, turn(k)?, self.torso_girth(k)?)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match fold {
            Some((under_k, turn, g)) if turn >= MIN_FOLD => {
                found.m.insert(Measure::UnderBustGirth, g);
                found
                    .raw
                    .insert(Girth::UnderBust, self.torso_loop(under_k).perimeter());
                found.mark(
                    Landmark::UnderBust,
                    extreme(self.torso_loop(under_k), |p| p.z),
                    "where the front profile 1.5–6 % of stature below the bust point turns most sharply",
                );
            }
            _ => found.notes.push(format!(
                "no under-bust girth: the front of the torso has no fold under the bust (its profile turns less than {:.0} mm), as on a body without breasts",
                MIN_FOLD * 1000.0
            )),
        }
        Ok(())
    }

    /// Back length: along the back profile from the back neck point down to the waist level.
    pub(super) fn back_length(&self, keys: &KeyLevels, found: &mut Found) {
        let mut back = 0.0f64;
        let mut last: Option<(f32, f32)> = None;
        for k in (keys.waist.0..=keys.neck.0).rev() {
            if let Some(z) = self.smoothed(k, false) {
                if let Some((y0, z0)) = last {
                    back += ((self.levels[k].y - y0) as f64).hypot((z - z0) as f64);
                }
                last = Some((self.levels[k].y, z));
            }
        }
        found.m.insert(Measure::BackLength, back);
    }
}
