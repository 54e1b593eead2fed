//! The neckline of a collar that is one cloth with the body: a scan fuses a sewn-on stand collar
//! (立领) to the garment, so no separate band is there to find, and the collar must be cut off
//! where it stands up from the body. Owns finding that line; the cut itself is the
//! decomposition's.
//!
//! Rules. Seen from above, the neck opening is a hole in the top of the garment (its outline on
//! a 4 mm grid, the empty cells that do not reach the outside); its centre is the neck's axis.
//! Vertical half-planes through the axis, 10° apart, cut profiles of the garment's top: each is
//! walked from its highest point (the collar's top edge) outwards and down. A stand collar goes
//! down steeply (its profile within 30° of the vertical within 15 mm of the top) for at least
//! 8 mm and then turns out onto the shoulders, the back or the chest: the turn (the direction
//! 25° further from the vertical than the collar's median, and staying so) is the neckline
//! there. The neckline's height falls towards the front (a 大襟衫's collar is some 7 cm lower at
//! the throat than at the nape), so no one plane holds it; it is kept as a height per angle
//! round the axis. Where a profile shows no clear turn (the nape, where the back rises almost in
//! line with the collar), or its collar's height (top minus neckline) is more than 1 cm off the
//! median of those that do, the neckline lies the median height below that profile's top. At
//! least half the profiles must turn, and the median height must be 1–8 cm: a neck hole alone
//! (no collar) starts outwards at once, and a shirt's folded collar turns down outside itself,
//! so neither is taken for a stand collar. The collar's outer face lies at the median distance
//! of each profile's steep run; its inside (a scan's lies about 2 cm further in, see `FOLD`)
//! is parted from it 1 cm inside that.

use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, slice};
use glam::{Vec2, Vec3};

/// Profiles round the axis.
const SECTORS: usize = 36;
/// The top of the garment searched for the collar (m).
const DEPTH: f32 = 0.15;
/// The grid of the view from above (m).
const CELL: f32 = 0.004;
/// How far inside the neckline (m) the collar's inside begins.
const INSIDE: f32 = 0.004;
/// How far inside the collar's outer face (m) its inside is parted from it: a scan's inside
/// lies about the fusion's truncation distance (2 cm) in, cloth on the inside of the collar
/// (a lining) within a few millimetres, which stays with the outer face.
const FOLD: f32 = 0.01;
/// Resampling step along a profile (m), and the chord (in steps) its direction is taken over.
const STEP: f32 = 0.002;
const CHORD: usize = 3;

/// Where an attached collar meets the body: a height per angle round the neck's axis.
#[derive(Clone, Debug)]
pub(crate) struct Neckline {
    /// The neck's axis (x, z).
    axis: Vec2,
    /// The neckline's height at `SECTORS` angles round the axis, from +X towards +Z.
    heights: Vec<f32>,
    /// The neckline's distance from the axis at the same angles.
    radii: Vec<f32>,
    /// At the same angles, the distance from the axis inside which the collar's inside lies:
    /// `FOLD` within its outer face (where a scan's double-walled collar folds over from its
    /// outer face to its inside).
    folds: Vec<f32>,
    /// How far from the axis (m) the collar reaches: beyond the neckline everywhere.
    reach: f32,
    /// Below this height nothing is collar.
    floor: f32,
}

impl Neckline {
    fn angle_of(&self, p: Vec3) -> f32 {
        let d = Vec2::new(p.x, p.z) - self.axis;
        d.y.atan2(d.x).rem_euclid(std::f32::consts::TAU)
    }
    /// `values` (one per profile) at `p`'s place round the axis, interpolated between profiles.
    fn at(&self, values: &[f32], p: Vec3) -> f32 {
        let t = self.angle_of(p) / std::f32::consts::TAU * SECTORS as f32;
        let k = (t.floor() as usize) % SECTORS;
        let f = t - t.floor();
        values[k] * (1.0 - f) + values[(k + 1) % SECTORS] * f
    }
    fn radius(&self, p: Vec3) -> f32 {
        (Vec2::new(p.x, p.z) - self.axis).length()
    }
    /// Positive above the neckline.
    pub fn field(&self, p: Vec3) -> f32 {
        p.y - self.at(&self.heights, p)
    }
    /// Inside the collar's outer face (a scan's collar is double-walled: its inside comes down
    /// inside the neckline, below its height at the nape).
    fn inside(&self, p: Vec3) -> bool {
        self.radius(p) < self.at(&self.radii, p) - INSIDE
    }
    /// Positive on the collar's outer face and outside it, negative more than `FOLD` inside it
    /// (the inside a scan fuses within the collar, joined to it over the top edge).
    pub fn fold(&self, p: Vec3) -> f32 {
        self.radius(p) - self.at(&self.folds, p)
    }
    /// Whether `p` is near enough the neck to be cut at the neckline: on the outer face.
    pub fn near(&self, p: Vec3) -> bool {
        p.y > self.floor && self.radius(p) < self.reach && !self.inside(p)
    }
    /// Whether `p` lies on the collar: above the neckline, or inside it.
    pub fn on_collar(&self, p: Vec3) -> bool {
        p.y > self.floor && self.radius(p) < self.reach && (self.inside(p) || self.field(p) > 0.0)
    }
}

/// The neckline of the collar standing on `mesh` (a top, upright), or `None` where the top has
/// no stand collar of its own cloth (see the module doc).
pub(crate) fn find_neckline(mesh: &TriMesh, x0: f32) -> Option<Neckline> {
    let bb = mesh.bounding_box();
    let top = bb.max.y;
    let faces: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            mesh.triangles[f as usize]
                .iter()
                .any(|&v| mesh.positions[v as usize].y > top - DEPTH)
        })
        .collect();
    let near = mesh.submesh(&faces);
    let (axis, radius) = neck_hole(&near, x0)?;
    let mut found: Vec<Option<Turn>> = vec![None; SECTORS];
    let mut tops: Vec<Option<f32>> = vec![None; SECTORS];
    for k in 0..SECTORS / 2 {
        let phi = k as f32 * std::f32::consts::TAU / SECTORS as f32;
        let dir = Vec3::new(phi.cos(), 0.0, phi.sin());
        let plane = Plane {
            origin: Vec3::new(axis.x, top, axis.y),
            normal: Vec3::new(-phi.sin(), 0.0, phi.cos()),
        };
        let chains =
            crate::geom::slice::join_chains(slice(&near.positions, &near.triangles, &plane), 0.01);
        for (sector, sign) in [(k, 1.0f32), (k + SECTORS / 2, -1.0)] {
            let d = dir * sign;
            let r_of = |p: Vec3| (p - plane.origin).dot(d);
            // The profile's chain: the one with the highest point near the neck on this side.
            let best = chains
                .iter()
                .filter_map(|c| {
                    let (i, p) = c
                        .points
                        .iter()
                        .enumerate()
                        .filter(|(_, q)| {
                            let r = r_of(q.position);
                            r > 0.0 && r < radius + 0.08
                        })
                        .max_by(|a, b| a.1.position.y.total_cmp(&b.1.position.y))?;
                    Some((c, i, p.position.y))
                })
                .max_by(|a, b| a.2.total_cmp(&b.2));
            let Some((chain, i_top, y_top)) = best else {
                continue;
            };
            tops[sector] = Some(y_top);
            let pts: Vec<Vec2> = chain
                .points
                .iter()
                .map(|q| Vec2::new(r_of(q.position), q.position.y))
                .collect();
            found[sector] = profile_turn(&pts, i_top, chain.closed);
        }
    }
    // A profile with no chain near the neck (a hole in a scan's collar) takes its neighbours'.
    let tops = fill_round(&tops)?;
    let turned: Vec<f32> = (0..SECTORS)
        .filter_map(|k| found[k].map(|t| tops[k] - t.y))
        .collect();
    // A scan's collar turns clearly in only some of the profiles (its fused inside and the
    // holes the turntable left blur the rest: 16 to 19 of 36 on the generated cardigan's scan);
    // two in five is a collar all round, the heights' median below tells it from a T-shirt's
    // neckband.
    if turned.len() < SECTORS * 2 / 5 {
        return None;
    }
    let mut hs = turned;
    hs.sort_by(f32::total_cmp);
    let median = hs[hs.len() / 2];
    if !(0.01..=0.08).contains(&median) {
        return None;
    }
    // The turns kept: those within 1 cm of the median height below their profile's top.
    let kept: Vec<Option<Turn>> = (0..SECTORS)
        .map(|k| found[k].filter(|t| (tops[k] - t.y - median).abs() <= 0.01))
        .collect();
    let heights: Vec<f32> = (0..SECTORS)
        .map(|k| kept[k].map_or(tops[k] - median, |t| t.y))
        .collect();
    // The neckline's distance from the axis: where it turned, else between the nearest turns
    // either side.
    let radii = fill_round(&kept.iter().map(|t| t.map(|t| t.r)).collect::<Vec<_>>())?;
    let reach = radii.iter().copied().fold(radius, f32::max) + 0.025;
    let folds: Vec<f32> = fill_round(&kept.iter().map(|t| t.map(|t| t.face)).collect::<Vec<_>>())?
        .into_iter()
        .map(|r| r - FOLD)
        .collect();
    let floor = heights.iter().copied().fold(f32::MAX, f32::min) - 0.03;
    Some(Neckline {
        axis,
        heights,
        radii,
        folds,
        reach,
        floor,
    })
}

/// Values round the axis with the missing ones taken linearly between the nearest known ones
/// either side; `None` when none is known.
fn fill_round(values: &[Option<f32>]) -> Option<Vec<f32>> {
    let n = values.len();
    let known: Vec<(usize, f32)> = (0..n).filter_map(|k| Some((k, values[k]?))).collect();
    let (&first, &last) = (known.first()?, known.last()?);
    Some(
        (0..n)
            .map(|k| {
                let (a, ra) = known
                    .iter()
                    .rev()
                    .copied()
                    .find(|e| e.0 <= k)
                    .unwrap_or(last);
                let (b, rb) = known.iter().copied().find(|e| e.0 >= k).unwrap_or(first);
                let span = (b + n - a) % n;
                if span == 0 {
                    ra
                } else {
                    let f = ((k + n - a) % n) as f32 / span as f32;
                    ra * (1.0 - f) + rb * f
                }
            })
            .collect(),
    )
}

/// Where a profile turns out from the collar standing at its top.
#[derive(Clone, Copy, Debug)]
struct Turn {
    /// The turn's height and distance from the axis.
    y: f32,
    r: f32,
    /// The collar's outer face's distance from the axis: the median of its steep run.
    face: f32,
}

/// Where a profile (points (distance from the axis, height) along a slice chain) turns out
/// from a collar standing at its top, walking from point `i_top` outwards (see the module doc).
fn profile_turn(pts: &[Vec2], i_top: usize, closed: bool) -> Option<Turn> {
    // The two ways from the top; outwards is the one that has gone further from the axis 3 cm on.
    let walk = |forward: bool| -> Vec<Vec2> {
        let n = pts.len();
        let mut out = vec![pts[i_top]];
        let mut i = i_top;
        for _ in 1..n {
            let next = if forward {
                if i + 1 == n {
                    if !closed {
                        break;
                    }
                    0
                } else {
                    i + 1
                }
            } else if i == 0 {
                if !closed {
                    break;
                }
                n - 1
            } else {
                i - 1
            };
            i = next;
            out.push(pts[i]);
        }
        resample(&out, STEP, 0.12)
    };
    let (a, b) = (walk(true), walk(false));
    let at = |w: &[Vec2]| w.get(15).or(w.last()).map_or(f32::MIN, |p| p.x);
    let w = if at(&a) >= at(&b) { a } else { b };
    if w.len() < CHORD + 8 {
        return None;
    }
    let alpha: Vec<f32> = (0..w.len() - CHORD)
        .map(|i| {
            let d = w[i + CHORD] - w[i];
            d.x.atan2(-d.y).to_degrees()
        })
        .collect();
    // The collar: going down within 30° of the vertical within 15 mm of the top.
    let s0 = (0..alpha.len().min(8)).find(|&i| alpha[i].abs() < 30.0)?;
    // The directions seen along the collar so far, kept sorted (their median is the collar's).
    let mut seen: Vec<f32> = Vec::new();
    for i in s0..alpha.len() {
        if i >= s0 + 4 {
            let reference = seen[seen.len() / 2];
            let stays = (i..(i + 5).min(alpha.len())).all(|j| alpha[j] > reference + 20.0);
            if alpha[i] > reference + 25.0 && stays {
                // The corner: the sample in the chord where the direction turns most.
                let turn = |j: usize| {
                    if j < CHORD || j + CHORD >= w.len() {
                        return 0.0;
                    }
                    let (u, v) = (w[j] - w[j - CHORD], w[j + CHORD] - w[j]);
                    u.angle_to(v).abs()
                };
                let j = (i..=(i + CHORD).min(w.len() - 1))
                    .max_by(|&x, &y| turn(x).total_cmp(&turn(y)))
                    .unwrap_or(i);
                let mut run: Vec<f32> = w[s0..j.max(s0 + 1)].iter().map(|p| p.x).collect();
                run.sort_by(f32::total_cmp);
                return Some(Turn {
                    y: w[j].y,
                    r: w[j].x,
                    face: run[run.len() / 2],
                });
            }
        }
        let at = seen.partition_point(|&x| x.total_cmp(&alpha[i]).is_lt());
        seen.insert(at, alpha[i]);
    }
    None
}

/// A polyline resampled every `step` along its length, up to `max_len`.
fn resample(pts: &[Vec2], step: f32, max_len: f32) -> Vec<Vec2> {
    let mut out = vec![pts[0]];
    let mut carry = 0.0f32;
    let mut walked = 0.0f32;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = a.distance(b);
        let mut t = step - carry;
        while t <= len {
            out.push(a.lerp(b, t / len));
            walked += step;
            if walked >= max_len {
                return out;
            }
            t += step;
        }
        carry = len - (t - step);
    }
    out
}

/// The neck opening seen from above: its centre (x, z) and the radius of a disc of its area.
fn neck_hole(mesh: &TriMesh, x0: f32) -> Option<(Vec2, f32)> {
    if mesh.triangles.is_empty() {
        return None;
    }
    let bb = mesh.bounding_box();
    let origin = Vec2::new(bb.min.x, bb.min.z) - Vec2::splat(2.0 * CELL);
    let w = ((bb.max.x - bb.min.x) / CELL) as usize + 5;
    let h = ((bb.max.z - bb.min.z) / CELL) as usize + 5;
    if w * h > 4_000_000 {
        return None;
    }
    let mut full = vec![false; w * h];
    let cell_of = |p: Vec2| {
        let c = ((p - origin) / CELL).floor();
        (
            (c.x as isize).clamp(0, w as isize - 1) as usize,
            (c.y as isize).clamp(0, h as isize - 1) as usize,
        )
    };
    for t in &mesh.triangles {
        let q = t.map(|v| {
            let p = mesh.positions[v as usize];
            Vec2::new(p.x, p.z)
        });
        let (lo, hi) = (q[0].min(q[1]).min(q[2]), q[0].max(q[1]).max(q[2]));
        let ((x0c, y0c), (x1c, y1c)) = (cell_of(lo), cell_of(hi));
        let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
        for cy in y0c..=y1c {
            for cx in x0c..=x1c {
                let c = origin + (Vec2::new(cx as f32, cy as f32) + 0.5) * CELL;
                let inside = area.abs() > 1e-12 && {
                    let e = [
                        (q[1] - q[0]).perp_dot(c - q[0]) / area,
                        (q[2] - q[1]).perp_dot(c - q[1]) / area,
                        (q[0] - q[2]).perp_dot(c - q[2]) / area,
                    ];
                    e.iter().all(|&x| x >= 0.0)
                };
                if inside {
                    full[cy * w + cx] = true;
                }
            }
        }
        for p in q {
            let (cx, cy) = cell_of(p);
            full[cy * w + cx] = true;
        }
    }
    // Closed by a cell, so a placket's slit does not join the hole to the outside.
    let mut grown = full.clone();
    for cy in 0..h {
        for cx in 0..w {
            if full[cy * w + cx] {
                for (dx, dy) in [(-1isize, 0isize), (1, 0), (0, -1), (0, 1)] {
                    let (nx, ny) = (cx as isize + dx, cy as isize + dy);
                    if nx >= 0 && ny >= 0 && (nx as usize) < w && (ny as usize) < h {
                        grown[ny as usize * w + nx as usize] = true;
                    }
                }
            }
        }
    }
    // The empty regions, each flooded once; those touching the border are outside.
    let mut seen = vec![false; w * h];
    let mut best: Option<(usize, Vec2)> = None;
    for start in 0..w * h {
        if grown[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let (mut count, mut sum, mut border) = (0usize, Vec2::ZERO, false);
        while let Some(i) = stack.pop() {
            let (cx, cy) = (i % w, i / w);
            count += 1;
            sum += Vec2::new(cx as f32, cy as f32);
            if cx == 0 || cy == 0 || cx + 1 == w || cy + 1 == h {
                border = true;
            }
            let steps = [
                (cx > 0).then(|| i - 1),
                (cx + 1 < w).then(|| i + 1),
                (cy > 0).then(|| i - w),
                (cy + 1 < h).then(|| i + w),
            ];
            for j in steps.into_iter().flatten() {
                if !grown[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        if border {
            continue;
        }
        let centre = origin + (sum / count as f32 + 0.5) * CELL;
        if (centre.x - x0).abs() < 0.05 && best.is_none_or(|b| count > b.0) {
            best = Some((count, centre));
        }
    }
    let (count, centre) = best?;
    // The hole grew by a cell all round when the cloth did.
    let radius = (count as f32 * CELL * CELL / std::f32::consts::PI).sqrt() + CELL;
    (0.03..=0.15).contains(&radius).then_some((centre, radius))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A surface of revolution round the Y axis: at angle θ (from +X towards +Z), the profile
    /// `profile(θ)` (points (distance from the axis, height), top first), 96 round.
    fn revolved(profile: impl Fn(f32) -> Vec<Vec2>) -> TriMesh {
        let sides = 96usize;
        let rows = profile(0.0).len();
        let mut m = TriMesh::default();
        for s in 0..sides {
            let th = std::f32::consts::TAU * s as f32 / sides as f32;
            for q in profile(th) {
                m.positions
                    .push(Vec3::new(q.x * th.cos(), q.y, q.x * th.sin()));
            }
        }
        let id = |s: usize, r: usize| ((s % sides) * rows + r) as u32;
        for s in 0..sides {
            for r in 0..rows - 1 {
                m.triangles.push([id(s, r), id(s + 1, r), id(s + 1, r + 1)]);
                m.triangles.push([id(s, r), id(s + 1, r + 1), id(s, r + 1)]);
            }
        }
        m
    }

    /// The neckline of a known collar: a band standing 6 cm from the axis (leaning in by 4 mm)
    /// on shoulders that fall away at 25° below the horizontal, its foot 3 cm lower at the front
    /// (+Z) than at the back and the band 2 cm high there against 3 at the back (so its height
    /// below the top is not one number). Every profile's neckline is found within 2 mm of the
    /// band's foot; the same shoulders with no band give none.
    #[test]
    fn a_stand_collars_foot_is_found_round_the_neck() {
        let foot = |th: f32| 0.60 - 0.015 * (1.0 + th.sin());
        let band = |th: f32| 0.025 - 0.005 * th.sin();
        let shoulders = |th: f32, from: f32| -> Vec<Vec2> {
            let slope = Vec2::new(25f32.to_radians().cos(), -25f32.to_radians().sin());
            (1..=40)
                .map(|i| Vec2::new(0.06, foot(th)) + slope * (from + 0.004 * i as f32))
                .collect()
        };
        let collared = revolved(|th| {
            let mut p: Vec<Vec2> = (0..=10)
                .map(|i| {
                    let t = i as f32 / 10.0;
                    Vec2::new(0.056 + 0.004 * t, foot(th) + band(th) * (1.0 - t))
                })
                .collect();
            p.extend(shoulders(th, 0.0));
            p
        });
        let nl = find_neckline(&collared, 0.0).expect("the collar was not found");
        assert!(nl.axis.length() < 0.005, "{:?}", nl.axis);
        for k in 0..SECTORS {
            let th = std::f32::consts::TAU * k as f32 / SECTORS as f32;
            let want = foot(th);
            let got = nl.heights[k];
            assert!(
                (got - want).abs() < 0.002,
                "{}°: {got} against {want}",
                k * 10
            );
        }
        // A point on the band is on the collar, one on the shoulders is not.
        let at = |r: f32, y: f32| Vec3::new(0.0, y, r);
        assert!(nl.on_collar(at(0.058, foot(std::f32::consts::FRAC_PI_2) + 0.01)));
        assert!(!nl.on_collar(at(0.07, foot(std::f32::consts::FRAC_PI_2) - 0.005)));
        // The same band with a false inside 2 cm within it (as a scan's fusion makes), joined
        // over its top edge: the foot is found as before, and the fold parts the band (its whole
        // height, outside) from the inside wall.
        let inner = |th: f32| -> Vec<Vec2> {
            let top = foot(th) + band(th);
            vec![
                Vec2::new(0.036, top - 0.012),
                Vec2::new(0.036, top - 0.006),
                Vec2::new(0.040, top - 0.002),
                Vec2::new(0.048, top + 0.0005),
            ]
        };
        let walled = revolved(|th| {
            let mut p = inner(th);
            p.extend((0..=10).map(|i| {
                let t = i as f32 / 10.0;
                Vec2::new(0.056 + 0.004 * t, foot(th) + band(th) * (1.0 - t))
            }));
            p.extend(shoulders(th, 0.0));
            p
        });
        let nl = find_neckline(&walled, 0.0).expect("the double-walled collar was not found");
        for k in 0..SECTORS {
            let th = std::f32::consts::TAU * k as f32 / SECTORS as f32;
            let got = nl.heights[k];
            assert!((got - foot(th)).abs() < 0.002, "{}°: {got}", k * 10);
            let at = |q: Vec2| Vec3::new(q.x * th.cos(), q.y, q.x * th.sin());
            for i in 0..=10 {
                let t = i as f32 / 10.0;
                let q = Vec2::new(0.056 + 0.004 * t, foot(th) + band(th) * (1.0 - t));
                assert!(
                    nl.fold(at(q)) > 0.003,
                    "{}°: the band at {q} is inside",
                    k * 10
                );
            }
            for q in &inner(th)[..3] {
                assert!(
                    nl.fold(at(*q)) < -0.003,
                    "{}°: the inside at {q} is out",
                    k * 10
                );
            }
        }
        // No band: the neck hole's rim turns straight out.
        let bare = revolved(|th| {
            let mut p = vec![Vec2::new(0.06, foot(th))];
            p.extend(shoulders(th, 0.0));
            p
        });
        assert!(find_neckline(&bare, 0.0).is_none());
    }
}
