//! The procedural Hakka cardigan (客家大襟衫), after seed 000 §3.1: an oversized jacket with a
//! stand-up, flat or no collar, the slanted right placket (大襟) from the neck across the chest to
//! under the right arm and down the right side, six pairs of disc buttons (盘扣) along it, wide
//! sleeves cut in one with the body, short (just covering the buttocks) or mid length, in Hakka
//! blue, black or grey, optionally with contrast edging (the younger style).
//!
//! Construction: the garment is the zero set of a loose shell around the body — an A-line loft
//! (the body's sections plus ease, flaring to the hem, with seeded drape folds below the waist)
//! smoothly joined to wide round-cone sleeves, and also containing the body inflated by a minimum
//! clearance, so no point of the shell can lie inside the body. The shell is polygonised, then
//! clipped open at the hem, the cuffs and the neck hole and cut open along the placket (a 5 mm
//! slit). The collar is a separate band grown from the neckline (1 mm above it, as a sewn-on
//! piece); buttons are closed discs standing just off the cloth.
//!
//! Face groups (the answer key of garment decomposition): `front_left` (the wearer's left front,
//! +X), `front_right` (the wearer's right front, −X, which carries the placket), `back`,
//! `sleeve_left`, `sleeve_right`, `collar` (when there is one) and `buttons`, in that order. A
//! sleeve is cut from the body across the arm at its underarm point, square to the upper arm
//! (the seam where a sleeve extension is joined to a flat-cut jacket).

use crate::body::parametric::{BodyShape, relax_on_surface};
use crate::geom::clip::{clip, largest_component};
use crate::geom::cut::split_along;
use crate::geom::marching::{Grid, marching_cubes};
use crate::geom::mesh::{FaceGroup, TriMesh};
use crate::geom::sdf::{Loft, Pchip, RoundCone, gradient, project_to_surface, smin};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

mod trims;
use trims::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Length {
    /// Just covering the buttocks (the everyday short cardigan).
    Short,
    /// To mid-thigh (worn by middle-aged and elderly women).
    Mid,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Collar {
    /// A stand-up collar (立领), `COLLAR_HEIGHT` high.
    Stand,
    Flat,
    None,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Colour {
    Blue,
    Black,
    Grey,
}

impl Colour {
    /// Linear RGBA of the dyed cloth: Hakka indigo blue, black, grey.
    pub fn rgba(self) -> [f32; 4] {
        match self {
            Colour::Blue => [0.035, 0.085, 0.24, 1.0],
            Colour::Black => [0.018, 0.018, 0.022, 1.0],
            Colour::Grey => [0.22, 0.22, 0.235, 1.0],
        }
    }
    /// The contrast edging colour of the younger style.
    pub fn edging_rgba(self) -> [f32; 4] {
        match self {
            Colour::Blue | Colour::Grey => [0.012, 0.012, 0.015, 1.0],
            Colour::Black => [0.55, 0.65, 0.8, 1.0],
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CardiganStyle {
    pub length: Length,
    pub collar: Collar,
    pub colour: Colour,
    /// Contrast edging on collar, placket and cuffs.
    pub edging: bool,
    /// Seeds the drape folds; the same style and seed give the same mesh.
    pub seed: u64,
}

impl Default for CardiganStyle {
    fn default() -> Self {
        CardiganStyle {
            length: Length::Short,
            collar: Collar::Stand,
            colour: Colour::Blue,
            edging: false,
            seed: 1,
        }
    }
}

/// Radial ease at the chest (m): a girth some 25 cm larger than the body's, the loose Hakka cut.
pub const CHEST_EASE: f32 = 0.04;
/// Extra flare of the half-width at the hem (m).
pub const HEM_FLARE: f32 = 0.03;
/// Ease over the shoulders, where the cloth rests (m).
pub const SHOULDER_EASE: f32 = 0.018;
/// The shell contains the body inflated by this much everywhere (m).
pub const MIN_CLEARANCE: f32 = 0.012;
/// Stand collar height (m); seed 000 gives 1–3 cm.
pub const COLLAR_HEIGHT: f32 = 0.025;
/// Width of a flat collar (m).
pub const FLAT_COLLAR_WIDTH: f32 = 0.04;
/// Width of the placket opening (m).
const PLACKET_GAP: f32 = 0.005;
/// Sleeve radii (m) at the shoulder, elbow and cuff: wide sleeves.
const SLEEVE_RADII: [f32; 3] = [0.10, 0.088, 0.082];
/// Spacing (m) of the grid the cardigan's surface is sampled on.
pub const GRID_STEP: f32 = 0.0125;

#[derive(Debug, thiserror::Error)]
pub enum CardiganError {
    #[error(
        "the cardigan came out with {0} triangles; the body is too small or too large for the pattern"
    )]
    BadSize(usize),
}

/// The loose shell and the cut lines, for one body.
struct Shell<'a> {
    body: &'a BodyShape,
    loft: Loft,
    sleeves: [[RoundCone; 2]; 2],
    /// Cuff planes: wrist point and forearm direction.
    cuffs: [(Vec3, Vec3); 2],
    hem: f32,
    folds: [(f32, f32); 3],
    neck_centre: Vec2,
    neck_radii: Vec2,
    neck_floor: f32,
    top: f32,
    /// The placket path in (s = θ·R, y), θ from the front centre towards the wearer's right.
    placket: Vec<Vec2>,
    placket_r: f32,
    clearance: f32,
    /// The sleeve seams: the underarm point of each sleeve and the upper arm's direction, the
    /// normal of the seam plane across the sleeve there.
    seams: [(Vec3, Vec3); 2],
}

/// A small deterministic generator (SplitMix64) so folds depend only on the seed.
fn splitmix(state: &mut u64) -> f32 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

impl<'a> Shell<'a> {
    fn new(body: &'a BodyShape, style: &CardiganStyle, extra_ease: f32) -> Shell<'a> {
        let l = body.levels;
        let t = &body.torso;
        let hem = match style.length {
            Length::Short => l.crotch - 0.03,
            Length::Mid => l.crotch - 0.22,
        };
        let ease = CHEST_EASE + extra_ease;
        let (ca, cb, czc) = t.section(l.chest);
        let (ha, hb, hzc) = t.section(l.hip);
        let wide_a = ca.max(ha) + ease;
        let wide_b = cb.max(hb) + ease;
        let flare =
            |y: f32| HEM_FLARE * ((l.chest - y) / (l.chest - hem)).clamp(0.0, 1.0).powf(1.5);
        let upper = |y: f32, e: f32| {
            let (a, b, zc) = t.section(y);
            (y, a + e, b + e, zc)
        };
        let mut knots = vec![
            (
                hem - 0.06,
                wide_a + flare(hem) + 0.004,
                wide_b + flare(hem) + 0.004,
                hzc,
            ),
            (hem, wide_a + flare(hem), wide_b + flare(hem), hzc),
            (l.hip, wide_a + flare(l.hip), wide_b + flare(l.hip), hzc),
            (
                l.waist,
                wide_a + flare(l.waist),
                wide_b + flare(l.waist),
                0.5 * (hzc + czc),
            ),
            (l.chest, ca + ease, cb + ease, czc),
            upper(l.armpit, ease * 0.9),
            upper(l.shoulder - 0.025, SHOULDER_EASE + extra_ease + 0.012),
            upper(l.shoulder + 0.008, SHOULDER_EASE + extra_ease),
            upper(l.neck - 0.01, SHOULDER_EASE + extra_ease),
        ];
        knots.sort_by(|a, b| a.0.total_cmp(&b.0));
        knots.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-4);
        let spline = |f: fn(&(f32, f32, f32, f32)) -> f32| {
            Pchip::new(&knots.iter().map(|k| (k.0, f(k))).collect::<Vec<_>>())
        };
        let loft = Loft {
            half_width: spline(|k| k.1),
            half_depth: spline(|k| k.2),
            centre_z: spline(|k| k.3),
            exponent: 2.2,
            y0: hem - 0.06,
            y1: l.neck - 0.01,
        };
        let mut sleeves = [[RoundCone {
            a: Vec3::ZERO,
            b: Vec3::ZERO,
            ra: 0.0,
            rb: 0.0,
        }; 2]; 2];
        let mut cuffs = [(Vec3::ZERO, Vec3::ZERO); 2];
        for i in 0..2 {
            let [up, fore] = body.arms[i];
            let [r0, r1, r2] = SLEEVE_RADII.map(|r| r + extra_ease);
            sleeves[i] = [
                RoundCone {
                    a: up.a,
                    b: up.b,
                    ra: r0,
                    rb: r1,
                },
                RoundCone {
                    a: fore.a,
                    b: fore.b + (fore.b - fore.a).normalize() * 0.03,
                    ra: r1,
                    rb: r2,
                },
            ];
            let dir = (fore.b - fore.a).normalize();
            cuffs[i] = (fore.b - dir * 0.015, dir);
        }
        let mut rng = style.seed ^ 0x48_414B_4B41;
        let folds = [0; 3].map(|_| {
            (
                splitmix(&mut rng) * std::f32::consts::TAU,
                0.6 + 0.8 * splitmix(&mut rng),
            )
        });
        let (na, nb, nzc) = t.section(l.neck);
        let neck_floor = l.shoulder - 0.06;
        let placket_r = ca + ease;
        let y_front = l.neck - 0.035;
        let placket = vec![
            Vec2::new(0.0, y_front + 0.08),
            Vec2::new(0.0, y_front),
            Vec2::new(0.45 * placket_r, l.chest + 0.07),
            Vec2::new(1.15 * placket_r, l.armpit + 0.0),
            Vec2::new(1.5 * placket_r, l.armpit - 0.05),
            Vec2::new(std::f32::consts::FRAC_PI_2 * placket_r, l.armpit - 0.10),
            Vec2::new(std::f32::consts::FRAC_PI_2 * placket_r, hem - 0.2),
        ];
        Shell {
            body,
            loft,
            sleeves,
            cuffs,
            hem,
            folds,
            neck_centre: Vec2::new(0.0, nzc + 0.012),
            neck_radii: Vec2::new(na + 0.03, nb + 0.036),
            neck_floor,
            top: l.neck,
            placket,
            placket_r,
            clearance: MIN_CLEARANCE + extra_ease * 0.5,
            seams: [(Vec3::ZERO, Vec3::X); 2],
        }
        .with_seams()
    }

    /// Places the sleeve seams. The underarm point is the apex of the gap between body and
    /// sleeve in the vertical plane of the upper arm: going out along the upper arm, the highest
    /// point where a line dropped from the arm's axis leaves the cloth.
    fn with_seams(mut self) -> Self {
        for i in 0..2 {
            let up = self.sleeves[i][0];
            let dir = (up.b - up.a).normalize();
            let mut apex: Option<Vec3> = None;
            for k in 0..=120 {
                let c = up.a.lerp(up.b, k as f32 / 120.0);
                let Some(j) =
                    (1..=200).find(|&j| self.value(c - Vec3::Y * (0.004 * j as f32)) > 0.0)
                else {
                    continue;
                };
                let (mut lo, mut hi) = (0.004 * (j - 1) as f32, 0.004 * j as f32);
                for _ in 0..12 {
                    let mid = 0.5 * (lo + hi);
                    if self.value(c - Vec3::Y * mid) > 0.0 {
                        hi = mid
                    } else {
                        lo = mid
                    }
                }
                let p = c - Vec3::Y * hi;
                if apex.is_none_or(|a| p.y > a.y) {
                    apex = Some(p);
                }
            }
            self.seams[i] = (apex.unwrap_or(up.b), dir);
        }
        self
    }

    /// Whether `p` lies on sleeve `i` as cut: beyond the seam across the sleeve at the underarm
    /// point, outside it, and near the sleeve's own surface.
    fn on_sleeve(&self, i: usize, p: Vec3) -> bool {
        let (apex, dir) = self.seams[i];
        (p - apex).dot(dir) > 0.0
            && (p.x - apex.x) * dir.x.signum() > 0.0
            && self.sleeve_value(i, p) < 0.05
    }

    fn torso_value(&self, p: Vec3) -> f32 {
        let l = self.body.levels;
        let mut v = self.loft.distance(p);
        // Drape folds below the waist, deepening to 6 mm at the hem.
        if p.y < l.waist {
            let depth = 0.006 * ((l.waist - p.y) / (l.waist - self.hem)).clamp(0.0, 1.0);
            let th = p.x.atan2(p.z);
            let w: f32 = self
                .folds
                .iter()
                .enumerate()
                .map(|(i, (ph, amp))| amp * ((5 + 2 * i) as f32 * th + ph).sin())
                .sum::<f32>()
                / 3.0;
            v -= depth * w;
        }
        v
    }

    fn sleeve_value(&self, i: usize, p: Vec3) -> f32 {
        let [u, f] = &self.sleeves[i];
        smin(u.distance(p), f.distance(p), 0.03)
    }

    fn value(&self, p: Vec3) -> f32 {
        let mut v = self.torso_value(p);
        for i in 0..2 {
            // A wide blend: the sleeves are cut in one with the body (a flat cross-shaped cut).
            v = smin(v, self.sleeve_value(i, p), 0.07);
        }
        smin(v, self.body.value(p) - self.clearance, 0.02)
    }

    /// Angle around the torso from the front centre, positive towards the wearer's right (−X).
    fn theta(&self, p: Vec3) -> f32 {
        let zc = self.loft.centre_z.eval(p.y);
        (-p.x).atan2(p.z - zc)
    }

    fn is_sleeve(&self, i: usize, p: Vec3) -> bool {
        self.sleeve_value(i, p) < self.torso_value(p).min(self.sleeve_value(1 - i, p))
    }

    /// Negative where the cloth is kept.
    fn cut(&self, p: Vec3) -> f32 {
        let mut g = (self.hem - p.y).max(p.y - self.top);
        let d = Vec2::new(p.x, p.z - self.neck_centre.y) / self.neck_radii;
        let hole = (1.0 - d.length()) * self.neck_radii.x;
        g = g.max(hole.min(p.y - self.neck_floor));
        for (i, (w, dir)) in self.cuffs.iter().enumerate() {
            if (p - *w).length() < 0.25 && self.sleeve_value(i, p) < 0.05 {
                g = g.max((p - *w).dot(*dir));
            }
        }
        g
    }

    /// Signed distance (in the (s, y) chart) to the placket line, and where the cut may run.
    fn placket_side(&self, p: Vec3) -> f32 {
        crate::geom::cut::signed_distance_to_polyline(
            &self.placket,
            Vec2::new(self.theta(p) * self.placket_r, p.y),
        )
    }
    fn placket_region(&self, p: Vec3) -> bool {
        let th = self.theta(p);
        (-0.3..2.0).contains(&th)
            && self.placket_side(p).abs() < 0.05
            && !self.is_sleeve(0, p)
            && !self.is_sleeve(1, p)
    }

    /// Where the ray from the torso axis at height `y`, angle `th`, first leaves the shell
    /// (marched out in 5 mm steps, then bisected: farther out, the ray may pass through a
    /// sleeve too).
    fn surface_point(&self, th: f32, y: f32) -> Vec3 {
        let zc = self.loft.centre_z.eval(y);
        let dir = Vec3::new(-th.sin(), 0.0, th.cos());
        let at = |r: f32| Vec3::new(0.0, y, zc) + dir * r;
        let mut hi = 0.005f32;
        while hi < 0.6 && self.value(at(hi)) < 0.0 {
            hi += 0.005;
        }
        let (mut lo, mut hi) = (hi - 0.005, hi);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if self.value(at(mid)) < 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        at(hi)
    }
}

/// A generated cardigan and what shaped it.
pub struct GeneratedCardigan {
    pub mesh: TriMesh,
    pub style: CardiganStyle,
    /// Garment measurements (m): chest girth, length from the back neck, sleeve opening girth.
    pub chest_girth: f32,
    pub length: f32,
    pub cuff_girth: f32,
}

pub const GROUP_ORDER: [&str; 7] = [
    "front_left",
    "front_right",
    "back",
    "sleeve_left",
    "sleeve_right",
    "collar",
    "buttons",
];

/// Makes the cardigan for `body` in `style` (deterministic). `extra_ease` (m) loosens the cut,
/// for bodies read from files that differ from the mannequin the shell was built on.
pub fn generate_cardigan(
    body: &BodyShape,
    style: &CardiganStyle,
    extra_ease: f32,
) -> Result<GeneratedCardigan, CardiganError> {
    generate_cardigan_at(body, style, extra_ease, GRID_STEP)
}

/// As [`generate_cardigan`], the surface sampled every `grid_step` (m) instead of every
/// `GRID_STEP`: coarser for a lighter mesh (16 mm gives about 15k triangles for the M mannequin).
pub fn generate_cardigan_at(
    body: &BodyShape,
    style: &CardiganStyle,
    extra_ease: f32,
    grid_step: f32,
) -> Result<GeneratedCardigan, CardiganError> {
    let shell = Shell::new(body, style, extra_ease);
    let f = |p: Vec3| shell.value(p);
    let l = body.levels;
    let reach = body
        .arms
        .iter()
        .map(|a| a[1].b.x.abs() + 0.15)
        .fold(0.0, f32::max);
    let depth = shell.loft.half_depth.eval(shell.hem) + 0.12;
    let min = Vec3::new(-reach, shell.hem - 0.03, -depth);
    let max = Vec3::new(reach, l.neck + 0.03, depth);
    let grid = Grid::sample(min, max, grid_step, f);
    let mut raw = marching_cubes(&grid, |p| project_to_surface(&f, p, 4));
    relax_on_surface(&mut raw, &f, 2);
    let opened = split_along(
        &raw,
        |p| shell.placket_side(p),
        |p| shell.placket_region(p),
        PLACKET_GAP,
    );
    let cloth = largest_component(&clip(&opened, |p| shell.cut(p)));
    let mut out = assign_groups(&shell, &cloth);
    out.uvs = Some(cloth_uvs(&shell, &out));
    if style.collar != Collar::None {
        let collar = make_collar(&shell, &out, style.collar);
        out.append(&collar);
    }
    out.append(&make_buttons(&shell));
    let out = order_by_group(&out).with_vertex_normals();
    if !(8_000..=40_000).contains(&out.triangles.len()) {
        return Err(CardiganError::BadSize(out.triangles.len()));
    }
    let chest_girth = crate::geom::sdf::superellipse_perimeter(
        shell.loft.half_width.eval(l.chest) as f64,
        shell.loft.half_depth.eval(l.chest) as f64,
        2.2,
    ) as f32;
    let cuff_girth = std::f32::consts::TAU * SLEEVE_RADII[2];
    Ok(GeneratedCardigan {
        mesh: out,
        style: *style,
        chest_girth,
        length: l.neck - 0.02 - shell.hem,
        cuff_girth,
    })
}

fn assign_groups(shell: &Shell, cloth: &TriMesh) -> TriMesh {
    let mut groups: Vec<FaceGroup> = GROUP_ORDER[..5]
        .iter()
        .map(|n| FaceGroup {
            name: n.to_string(),
            faces: Vec::new(),
        })
        .collect();
    for (f, _) in cloth.triangles.iter().enumerate() {
        let [a, b, c] = cloth.corners(f);
        let m = (a + b + c) / 3.0;
        let g = if shell.on_sleeve(0, m) {
            3
        } else if shell.on_sleeve(1, m) {
            4
        } else {
            let th = shell.theta(m);
            if th.abs() > std::f32::consts::FRAC_PI_2 {
                2
            } else if th > 0.0 {
                1
            } else {
                0
            }
        };
        groups[g].faces.push(f as u32);
    }
    let mut out = cloth.clone();
    out.groups = groups;
    out
}

fn cloth_uvs(shell: &Shell, mesh: &TriMesh) -> Vec<Vec2> {
    let group_of = mesh.face_group_index();
    let mut sleeve_of = vec![None; mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if let Some(g) = group_of[f].filter(|&g| g >= 3) {
            for &v in t {
                sleeve_of[v as usize] = Some(g - 3);
            }
        }
    }
    let span = shell.top - shell.hem;
    mesh.positions
        .iter()
        .zip(&sleeve_of)
        .map(|(&p, s)| match s {
            Some(i) => {
                let up = shell.sleeves[*i][0];
                let axis = (shell.cuffs[*i].0 - up.a).normalize();
                let t = (p - up.a).dot(axis);
                let radial = (p - up.a) - axis * t;
                let ang = radial.z.atan2(radial.y);
                Vec2::new(0.5 + ang / std::f32::consts::TAU, t)
            }
            None => Vec2::new(
                0.5 - shell.theta(p) / std::f32::consts::TAU,
                (p.y - shell.hem) / span,
            ),
        })
        .collect()
}

/// Triangles reordered group by group in `GROUP_ORDER`.
fn order_by_group(mesh: &TriMesh) -> TriMesh {
    let mut out = mesh.clone();
    out.triangles.clear();
    out.groups.clear();
    for name in GROUP_ORDER {
        if let Some(g) = mesh.group(name) {
            let start = out.triangles.len() as u32;
            out.triangles
                .extend(g.faces.iter().map(|&f| mesh.triangles[f as usize]));
            out.groups.push(FaceGroup {
                name: name.to_string(),
                faces: (start..out.triangles.len() as u32).collect(),
            });
        }
    }
    out
}
