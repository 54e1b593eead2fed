//! Garment decomposition (seed 001 "3D garment decomposition" and "Seam line generation",
//! seed 000 §4.2): a top, from its mesh alone (upright, Y up, facing +Z, metres), cut into named
//! patches — `sleeve_left`, `sleeve_right`, `back`, `front_left`, `front_right` and `collar` when
//! there is one — with the twin seam lines where two patches were one cloth.
//!
//! Rules. The file's pieces are told apart first: the top is the largest piece reaching highest
//! (trousers in the same file are left out), a collar is a separate band round the top of it, small
//! closed pieces are trims (buttons). On the top, 200 horizontal slice loops find the **armpits**:
//! coming down, the first level where a sleeve loop hangs free of the body loop on each side (for
//! five levels in a row); the armpit point lies midway between the two loops. A cluster of planes
//! through the armpit, each holding the front-back direction and turned in 5° steps, cuts a ring
//! round the sleeve: the shortest ring is the **armhole**, and the sleeve is what lies beyond it.
//! Where the file has no separate collar, a stand collar of the body's own cloth (a scan fuses the
//! sewn-on band to the body) is looked for at the top (`garment::neckline`: where the profiles
//! round the neck turn out from a steep band) and cut off along that neckline, its seams coming
//! from the cut as the sleeves' do; a top with no such band (a neck hole alone, a shirt's folded
//! collar) has none. A scan sees such a collar from outside and, through the neck, from inside, and
//! fuses a false inside wall within it, joined to its outer face over the top edge: for the pattern
//! the collar is parted there too, so its outer face lies flat as a band and the inside beside it
//! (seamed to it along the top edge, as a dart is). The rest is parted into front and back where it
//! is as far forward as back (the middle of each slice loop's depth, the side seams and shoulder
//! line), and the front into left and right at the centre front. Small holes (a scan's) are closed
//! on a copy while the landmarks are found; the cuts then run on the garment as it is. Where two
//! cuts run close they part slivers from a patch, and the centre parting cuts a front's overlap (a
//! shirt's placket, lying over the other front) from its front; each such piece is joined back to
//! the patch it shares most cut vertices with (so a patch is one pattern piece, not a piece and
//! specks or strips); a small scrap that shares none (a torn scan's) goes with the part of the
//! nearest face. The armhole plane also meets the body beside the underarm and cuts a slit there
//! (7–9 cm on a generated cardigan, from the side seam towards the bust and the shoulder blade);
//! the flat front and back open it into a wedge, so it is kept as a dart: its two legs are a seam
//! of the patch with itself, as is any slit a cut leaves. (Cutting along the rings alone, without
//! the darts, measured: the 15k cardigan flattens at 0.93 % instead of 0.84 %, the worst test style
//! at 1.02 %.)

use crate::geom::clip::{keep_faces, keep_faces_many};
use crate::geom::cut::split_along_masked;
use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, SliceLoop, join_chains, slice, slice_horizontal};
use crate::geom::{FastMap, FastSet};
use glam::{DVec2, Vec3};
use serde::Serialize;
use std::collections::BTreeMap;

/// The patches of trousers: each leg's front and back with its half of the seat.
pub const TROUSER_PATCHES: [&str; 4] = ["front_left", "front_right", "back_left", "back_right"];

/// The patches of a top, in this order.
pub const PATCH_NAMES: [&str; 6] = [
    "front_left",
    "front_right",
    "back",
    "sleeve_left",
    "sleeve_right",
    "collar",
];

const LEVELS: usize = 200;
/// How near (m) a neckline point must be to a separate collar to be sewn to it: the collar
/// stands 1 mm above its neckline.
const COLLAR_REACH: f32 = 0.0025;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DecomposeError {
    #[error("the garment has no faces")]
    Empty,
    #[error("the garment is {0:.2} m tall; a top is 0.25–1.6 m (check its unit)")]
    Height(f32),
    #[error(
        "no armpit was found on the wearer's {0}: no sleeve hangs free of the body of the garment below the shoulders (is it a top with sleeves, upright with Y up?)"
    )]
    NoArmpit(&'static str),
    #[error(
        "no armhole was found round the {0} sleeve: every plane through the armpit also cut the body of the garment"
    )]
    NoArmhole(&'static str),
    #[error(
        "the {0} sleeve did not come apart from the body at its armhole (sleeves held out level, as in a T-pose, are not yet handled)"
    )]
    NoSleeve(&'static str),
    #[error("the trousers' legs never join into one loop (no crotch found)")]
    NoCrotch,
}

/// One patch: its mesh (the input's face groups carried through the cuts; a tube is cut open
/// along its shortest line between rims, so it lies flat), its own texture chart (`mesh.uvs`,
/// the flattened piece scaled into the unit square), and the flattened piece itself.
#[derive(Clone, Debug)]
pub struct Patch {
    pub name: &'static str,
    pub mesh: TriMesh,
    /// Plane coordinates (m) per vertex: the pattern piece, upright (the garment's up is +v).
    pub flat: Vec<glam::Vec2>,
    /// Mean |L' − L| / L over the patch's edges, flattened against 3D.
    pub edge_deviation: f64,
    /// Edges counted in `edge_deviation`.
    pub edges: usize,
    /// Vertex pairs (a, b) that were one vertex before the patch was cut open to lie flat.
    pub cut_pairs: Vec<(u32, u32)>,
}

/// Twin seam lines: where patches `a` and `b` were joined (or, for a collar, are to be sewn).
/// A patch's seam with itself is where it was cut open to lie flat (a sleeve along its
/// underarm) or a dart (a slit a cut opened into it, its two legs sewn together).
/// `line_a` and `line_b` are vertex indices into each patch's mesh, in order along the seam;
/// `pairs` match them (one to one, or one to many where one side is denser).
#[derive(Clone, Debug, Serialize)]
pub struct Seam {
    pub a: &'static str,
    pub b: &'static str,
    pub line_a: Vec<u32>,
    pub line_b: Vec<u32>,
    pub pairs: Vec<(u32, u32)>,
    pub one_to_many: bool,
    pub length_a: f64,
    pub length_b: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    pub landmarks: f64,
    pub cut: f64,
    pub seams: f64,
    pub flatten: f64,
}

#[derive(Clone, Debug)]
pub struct Decomposition {
    pub patches: Vec<Patch>,
    pub seams: Vec<Seam>,
    /// Small closed pieces (buttons) and other garments in the file, left as they are.
    pub trims: TriMesh,
    pub others: TriMesh,
    pub landmarks: BTreeMap<&'static str, Vec3>,
    pub timings_ms: Timings,
}

impl Decomposition {
    pub fn patch(&self, name: &str) -> Option<&Patch> {
        self.patches.iter().find(|p| p.name == name)
    }
    /// Mean |L' − L| / L over the edges of every patch.
    pub fn mean_abs_edge_deviation(&self) -> f64 {
        let edges: usize = self.patches.iter().map(|p| p.edges).sum();
        self.patches
            .iter()
            .map(|p| p.edge_deviation * p.edges as f64)
            .sum::<f64>()
            / edges.max(1) as f64
    }
}

fn ms(t: std::time::Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// A slice chain as a polygon in (x, z), open chains closed by their chord.
struct Chain {
    points: Vec<crate::geom::slice::LoopPoint>,
    perimeter: f64,
    x_range: (f64, f64),
    z_range: (f64, f64),
    centroid: DVec2,
}

impl Chain {
    fn new(l: SliceLoop) -> Chain {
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
    fn poly(&self) -> impl Iterator<Item = DVec2> + '_ {
        self.points
            .iter()
            .map(|p| DVec2::new(p.position.x as f64, p.position.z as f64))
    }
    fn spans(&self, x: f64) -> bool {
        self.x_range.0 <= x && x <= self.x_range.1
    }
}

/// The body loop and the free sleeve loops (left, right) of one level.
struct Level {
    y: f32,
    chains: Vec<Chain>,
    torso: Option<usize>,
    sleeves: [Option<usize>; 2],
}

fn levels_of(mesh: &TriMesh, x0: f64) -> Vec<Level> {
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
fn close_small_holes(mesh: TriMesh, max_perimeter: f32) -> TriMesh {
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

struct Sleeve {
    armpit: Vec3,
    shoulder: Vec3,
    normal: Vec3,
    ring_centre: Vec3,
    ring_radius: f32,
}

/// Finds the armpit, the shoulder point above it and the armhole plane of one side.
fn find_sleeve(
    work: &TriMesh,
    levels: &[Level],
    x0: f64,
    side: usize,
) -> Result<Sleeve, DecomposeError> {
    let sign = if side == 0 { 1.0 } else { -1.0 };
    let name = if side == 0 { "left" } else { "right" };
    let n = levels.len();
    // From the top down: the first level where the sleeve hangs free for five levels running.
    let free = |k: usize| levels[k].torso.is_some() && levels[k].sleeves[side].is_some();
    let k_a = (n / 4..(n * 19 / 20))
        .rev()
        .find(|&k| k >= 4 && (k - 4..=k).all(free))
        .ok_or(DecomposeError::NoArmpit(name))?;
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

/// Which piece each face of `mesh` is in, and the pieces' areas.
fn components_of(mesh: &TriMesh) -> Vec<Vec<u32>> {
    mesh.connected_components()
}

fn area_of(mesh: &TriMesh, faces: &[u32]) -> f64 {
    faces
        .iter()
        .map(|&f| mesh.face_area(f as usize) as f64)
        .sum()
}

pub fn decompose(garment: &TriMesh) -> Result<Decomposition, DecomposeError> {
    decompose_with(garment, true)
}

/// As [`decompose`]; with `flatten` false the patches are not unrolled (no pattern pieces, no
/// texture charts: `flat` is empty and the deviation 0), which is all redressing needs.
pub fn decompose_with(garment: &TriMesh, flatten: bool) -> Result<Decomposition, DecomposeError> {
    if garment.triangles.is_empty() {
        return Err(DecomposeError::Empty);
    }
    let t0 = std::time::Instant::now();
    // The file's pieces: the top, a collar, trims, other garments.
    let comps = components_of(garment);
    let areas: Vec<f64> = comps.iter().map(|c| area_of(garment, c)).collect();
    let largest = areas.iter().copied().fold(0.0, f64::max);
    let top_of = |c: &Vec<u32>| {
        c.iter()
            .flat_map(|&f| garment.triangles[f as usize])
            .map(|v| garment.positions[v as usize].y)
            .fold(f32::MIN, f32::max)
    };
    let main = (0..comps.len())
        .filter(|&i| areas[i] >= 0.2 * largest)
        .max_by(|&a, &b| top_of(&comps[a]).total_cmp(&top_of(&comps[b])))
        .ok_or(DecomposeError::Empty)?;
    let main_faces = &comps[main];
    let top = keep_faces(garment, main_faces);
    let bb = top.bounding_box();
    let h = bb.size().y;
    if !(0.25..=1.6).contains(&h) {
        return Err(DecomposeError::Height(h));
    }
    let x0 = bb.center().x as f64;
    let mut collar_faces = Vec::new();
    let mut trim_faces = Vec::new();
    let mut cloth_faces: Vec<u32> = main_faces.clone();
    let mut other_faces = Vec::new();
    for (i, c) in comps.iter().enumerate() {
        if i == main {
            continue;
        }
        let sub = garment.submesh(c);
        let cb = sub.bounding_box();
        let inside_top = cb.min.x >= bb.min.x - 0.05
            && cb.max.x <= bb.max.x + 0.05
            && cb.min.y >= bb.min.y - 0.05
            && cb.max.y <= bb.max.y + 0.15;
        let closed = sub.is_closed();
        if !inside_top {
            other_faces.extend_from_slice(c);
        } else if !closed
            && areas[i] >= 0.003 * areas[main]
            && cb.min.y > bb.min.y + 0.75 * h
            && (cb.min.x as f64) < x0
            && (cb.max.x as f64) > x0
        {
            collar_faces.extend_from_slice(c);
        } else if closed {
            trim_faces.extend_from_slice(c);
        } else {
            // A loose scrap of the cloth itself (a scan's): it joins the patches.
            cloth_faces.extend_from_slice(c);
        }
    }
    // The cloth is the top itself unless loose scraps join it.
    let cloth = if cloth_faces.len() == main_faces.len() {
        top.clone()
    } else {
        cloth_faces.sort_unstable();
        keep_faces(garment, &cloth_faces)
    };
    // Landmarks on a copy with its small holes closed.
    let work = close_small_holes(top, 0.12);
    let levels = levels_of(&work, x0);
    if is_trousers(&levels) {
        return decompose_trousers(
            garment,
            &cloth,
            &levels,
            x0,
            trim_faces,
            other_faces,
            t0,
            flatten,
        );
    }
    let sleeves = [
        find_sleeve(&work, &levels, x0, 0)?,
        find_sleeve(&work, &levels, x0, 1)?,
    ];
    // The middle of the body's depth, level by level (front/back parting).
    let mids = Knots::new(depth_middles(&levels, false));
    let z_mid = |y: f32| mids.at(y);
    let mut landmarks = BTreeMap::new();
    for (s, name) in [(0, "left"), (1, "right")] {
        let key = |what: &str| -> &'static str {
            match (what, name) {
                ("armpit", "left") => "armpit_left",
                ("armpit", _) => "armpit_right",
                ("shoulder", "left") => "shoulder_left",
                _ => "shoulder_right",
            }
        };
        landmarks.insert(key("armpit"), sleeves[s].armpit);
        landmarks.insert(key("shoulder"), sleeves[s].shoulder);
    }
    // A collar of the body's own cloth (a scan's), where no separate one was found.
    let neckline = if collar_faces.is_empty() {
        crate::garment::neckline::find_neckline(&work, x0 as f32)
    } else {
        None
    };
    let landmarks_ms = ms(t0);
    let t1 = std::time::Instant::now();
    // The cuts: each sleeve at its armhole, the collar at its neckline, then front from back,
    // then the front at its centre.
    let (mut cut, mut part) = cut_sleeves(cloth, &sleeves, None)?;
    if let Some(nl) = &neckline {
        let mut mask = vertices_of(&cut, &part, BODY);
        for (m, p) in mask.iter_mut().zip(&cut.positions) {
            *m = *m && nl.near(*p);
        }
        part_along(&mut cut, &mut part, |p| nl.field(p), &mask);
        for (f, p) in part.iter_mut().enumerate() {
            if *p == BODY && nl.on_collar(centre_of(&cut, f)) {
                *p = COLLAR;
            }
        }
    }
    // Front from back, on the body only.
    let mask = vertices_of(&cut, &part, BODY);
    part_along(&mut cut, &mut part, |p| p.z - z_mid(p.y), &mask);
    for (f, p) in part.iter_mut().enumerate() {
        if *p == BODY {
            let c = centre_of(&cut, f);
            *p = if c.z < z_mid(c.y) { 2 } else { FRONT };
        }
    }
    // The front at its centre.
    let mask = vertices_of(&cut, &part, FRONT);
    part_along(&mut cut, &mut part, |p| p.x - x0 as f32, &mask);
    for (f, p) in part.iter_mut().enumerate() {
        if *p == FRONT {
            *p = if centre_of(&cut, f).x as f64 >= x0 {
                0
            } else {
                1
            };
        }
    }
    let mut comps = place_scraps(&mut cut, &mut part);
    // A scan's collar is double-walled: the fusion lays a false inside some 2 cm within its
    // outer face (where the views through the neck meet the views from outside), joined to it
    // over its top edge. For the pattern the two are parted there (after the scraps are placed,
    // which would join them again), so the collar lies flat as a band with its inside beside it.
    if let (Some(nl), true) = (&neckline, flatten) {
        let mut mask = vertices_of(&cut, &part, COLLAR);
        // Only the collar's own vertices: none a face of another patch shares.
        for (t, &q) in cut.triangles.iter().zip(part.iter()) {
            if q != COLLAR {
                for &v in t {
                    mask[v as usize] = false;
                }
            }
        }
        if part_along(&mut cut, &mut part, |p| nl.fold(p), &mask) {
            comps = cut.connected_components();
        }
    }
    // (A separate collar is not in the cut: its patch is added below.)
    let mut patches = cut_patches(&cut, &part, comps, &PATCH_NAMES, flatten);
    if !collar_faces.is_empty() {
        collar_faces.sort_unstable();
        let collar = keep_faces(garment, &collar_faces);
        patches.push((
            "collar",
            if flatten {
                pieces_of(&collar)
            } else {
                vec![collar]
            },
        ));
    }
    let cut_ms = ms(t1);
    let t3 = std::time::Instant::now();
    let (mut patches, rims) = unroll(patches, flatten);
    let flatten_ms = ms(t3);
    let t2 = std::time::Instant::now();
    let mut seams = find_seams(&mut patches, rims);
    for p in &patches {
        if !p.cut_pairs.is_empty() {
            let (line_a, line_b): (Vec<u32>, Vec<u32>) = p.cut_pairs.iter().copied().unzip();
            seams.push(Seam {
                a: p.name,
                b: p.name,
                length_a: polyline_length(&p.mesh, &line_a),
                length_b: polyline_length(&p.mesh, &line_b),
                pairs: p.cut_pairs.clone(),
                line_a,
                line_b,
                one_to_many: false,
            });
        }
    }
    let seams_ms = ms(t2);
    trim_faces.sort_unstable();
    other_faces.sort_unstable();
    Ok(Decomposition {
        patches,
        seams,
        trims: keep_faces(garment, &trim_faces),
        others: keep_faces(garment, &other_faces),
        landmarks,
        timings_ms: Timings {
            landmarks: landmarks_ms,
            cut: cut_ms,
            seams: seams_ms,
            flatten: flatten_ms,
        },
    })
}

/// Faces of the body not yet given to a patch, and of the front before it is parted.
const BODY: u8 = u8::MAX;
const FRONT: u8 = u8::MAX - 1;
/// The collar's part (`PATCH_NAMES[5]`).
const COLLAR: u8 = 5;

/// Cuts `cut` open along the zero set of `h` where `mask` allows (`split_along_masked`), each
/// new face keeping its source face's part; whether anything was cut.
fn part_along(
    cut: &mut TriMesh,
    part: &mut Vec<u8>,
    h: impl Fn(Vec3) -> f32,
    mask: &[bool],
) -> bool {
    let (next, _, src) = split_along_masked(cut, h, mask, 0.0);
    let changed = next.triangles.len() != cut.triangles.len();
    *part = src.iter().map(|&f| part[f as usize]).collect();
    *cut = next;
    changed
}

/// Per vertex of `mesh`, whether a face of part `want` uses it.
fn vertices_of(mesh: &TriMesh, part: &[u8], want: u8) -> Vec<bool> {
    let mut m = vec![false; mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if part[f] == want {
            for &v in t {
                m[v as usize] = true;
            }
        }
    }
    m
}

fn centre_of(mesh: &TriMesh, f: usize) -> Vec3 {
    let [a, b, c] = mesh.corners(f);
    (a + b + c) / 3.0
}

/// Cuts both sleeves off `cloth` at their armholes: the cut mesh and each face's part (3 + side
/// for a sleeve, `BODY` for the rest). `together`: both in one split (`Some(true)`), one after
/// the other (`Some(false)`), or (`None`) together when their neighbourhoods lie apart.
fn cut_sleeves(
    cloth: TriMesh,
    sleeves: &[Sleeve; 2],
    together: Option<bool>,
) -> Result<(TriMesh, Vec<u8>), DecomposeError> {
    let mut cut = cloth;
    let mut part: Vec<u8> = vec![BODY; cut.triangles.len()];
    // Both armholes in one cut when their neighbourhoods lie apart (by more than an edge, so
    // no edge joins them): each vertex near one armhole is cut by that armhole's plane.
    let reach = |sl: &Sleeve| 1.5 * sl.ring_radius + 0.02;
    let apart = together.unwrap_or_else(|| {
        let longest = cut
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| cut.positions[a as usize].distance_squared(cut.positions[b as usize]))
            .fold(0.0f32, f32::max)
            .sqrt();
        sleeves[0].ring_centre.distance(sleeves[1].ring_centre)
            > reach(&sleeves[0]) + reach(&sleeves[1]) + longest
    });
    let rounds: &[&[usize]] = if apart { &[&[0, 1]] } else { &[&[0], &[1]] };
    for &sides in rounds {
        let side_of = |p: Vec3| {
            sides
                .iter()
                .copied()
                .find(|&s| p.distance(sleeves[s].ring_centre) < reach(&sleeves[s]))
        };
        let mut mask = vertices_of(&cut, &part, BODY);
        for (m, p) in mask.iter_mut().zip(&cut.positions) {
            *m &= side_of(*p).is_some();
        }
        let plane = |p: Vec3| {
            let sl = &sleeves[side_of(p).unwrap_or(sides[0])];
            (p - sl.armpit).dot(sl.normal)
        };
        part_along(&mut cut, &mut part, plane, &mask);
        let comps = cut.connected_components();
        for &s in sides {
            let sl = &sleeves[s];
            let sign = if s == 0 { 1.0 } else { -1.0 };
            // The sleeve: the largest body piece beyond the armhole on its side, other than the
            // largest of all (scraps of a torn scan are placed at the end).
            let beyond =
                |c: Vec3| (c - sl.armpit).dot(sl.normal) > 0.0 && (c.x - sl.armpit.x) * sign > 0.0;
            let body_comps: Vec<&Vec<u32>> = comps
                .iter()
                .filter(|c| part[c[0] as usize] == BODY)
                .collect();
            let biggest = body_comps.iter().map(|c| c.len()).max().unwrap_or(0);
            if let Some(sleeve) = body_comps
                .iter()
                .filter(|c| c.len() < biggest)
                .filter(|c| {
                    let centre = c.iter().map(|&f| centre_of(&cut, f as usize)).sum::<Vec3>()
                        / c.len() as f32;
                    beyond(centre)
                })
                .max_by_key(|c| c.len())
            {
                for &f in sleeve.iter() {
                    part[f as usize] = 3 + s as u8;
                }
            } else {
                return Err(DecomposeError::NoSleeve(if s == 0 {
                    "left"
                } else {
                    "right"
                }));
            }
        }
    }
    Ok((cut, part))
}

/// Scraps go with a larger piece: pieces under 1 % of the faces (slivers where two cuts run
/// close, bits of a torn scan) and any piece that is not its part's largest (a front's overlap,
/// which the centre parting gives to the other front by where it lies). A scrap that the cuts
/// parted from larger pieces (a cut leaves two copies of a vertex in one place) takes the part
/// it shares most such vertices with, and is joined back to its pieces of that part along them,
/// so it is flattened with its patch instead of lying apart on the pattern sheet; any other
/// small scrap takes, face by face, the part of the nearest face of a larger piece, and a larger
/// one stays as it is. Returns the mesh's connected pieces (each joined scrap in one with the
/// pieces it joins, their faces in increasing order).
fn place_scraps(mesh: &mut TriMesh, part: &mut [u8]) -> Vec<Vec<u32>> {
    let comps = mesh.connected_components();
    let limit = mesh.triangles.len() / 100;
    const CELL: f32 = 0.03;
    let cell = |p: Vec3| (p / CELL).floor().as_ivec3();
    // Each part's largest piece (by its first face's part); every other piece, and any piece
    // under the limit, is a scrap.
    let mut largest = [usize::MAX; 256];
    for (i, c) in comps.iter().enumerate() {
        let q = part[c[0] as usize] as usize;
        if largest[q] == usize::MAX || comps[largest[q]].len() < c.len() {
            largest[q] = i;
        }
    }
    let is_scrap: Vec<bool> = (0..comps.len())
        .map(|i| comps[i].len() <= limit || largest[part[comps[i][0] as usize] as usize] != i)
        .collect();
    let scraps: Vec<usize> = (0..comps.len()).filter(|&i| is_scrap[i]).collect();
    if scraps.is_empty() {
        return comps;
    }
    let centres: Vec<Vec3> = (0..mesh.triangles.len())
        .map(|f| centre_of(mesh, f))
        .collect();
    // The cells within two of a cell, where a scrap looks.
    let near = |c: glam::IVec3| {
        (-2..=2).flat_map(move |dx| {
            (-2..=2).flat_map(move |dy| (-2..=2).map(move |dz| c + glam::IVec3::new(dx, dy, dz)))
        })
    };
    // Only the cells a scrap searches are filled.
    let homes: FastSet<glam::IVec3> = scraps
        .iter()
        .flat_map(|&i| &comps[i])
        .map(|&f| cell(centres[f as usize]))
        .collect();
    let wanted: FastSet<glam::IVec3> = homes.iter().flat_map(|&c| near(c)).collect();
    // The kept faces in those cells, with their pieces.
    let mut grid: FastMap<glam::IVec3, Vec<(u32, u32)>> = FastMap::default();
    for (i, c) in comps.iter().enumerate() {
        if is_scrap[i] {
            continue;
        }
        for &f in c {
            let at = cell(centres[f as usize]);
            if wanted.contains(&at) {
                grid.entry(at).or_default().push((f, i as u32));
            }
        }
    }
    // Which pieces each joined scrap joins (by index into `comps`).
    let mut joins: Vec<(usize, Vec<u32>)> = Vec::new();
    for &s in &scraps {
        // The vertices of the kept faces round the scrap, by place: where the scrap has a
        // vertex, a piece that was cut from it has the other copy.
        let mut at: FastMap<[u32; 3], Vec<(u32, u32)>> = FastMap::default();
        let cells: FastSet<glam::IVec3> = comps[s]
            .iter()
            .map(|&f| cell(centres[f as usize]))
            .collect();
        let mut seen: FastSet<u32> = FastSet::default();
        for &(g, i) in cells
            .iter()
            .flat_map(|&c| near(c))
            .filter_map(|c| grid.get(&c))
            .flatten()
        {
            for v in mesh.triangles[g as usize] {
                if seen.insert(v) {
                    at.entry(bits(mesh.positions[v as usize]))
                        .or_default()
                        .push((v, i));
                }
            }
        }
        // Each of the scrap's vertices with the kept vertices in its place.
        let mut own: Vec<u32> = comps[s]
            .iter()
            .flat_map(|&f| mesh.triangles[f as usize])
            .collect();
        own.sort_unstable();
        own.dedup();
        let copies: Vec<(u32, &[(u32, u32)])> = own
            .iter()
            .filter_map(|&v| Some((v, at.get(&bits(mesh.positions[v as usize]))?.as_slice())))
            .collect();
        // The part it shares most vertices with, by its pieces' vertices in those places.
        let part_of_piece = |i: u32| part[comps[i as usize][0] as usize];
        let mut shared: Vec<(u8, usize)> = Vec::new();
        for (_, here) in &copies {
            let mut parts: Vec<u8> = here.iter().map(|&(_, i)| part_of_piece(i)).collect();
            parts.sort_unstable();
            parts.dedup();
            for q in parts {
                match shared.iter_mut().find(|(p, _)| *p == q) {
                    Some(e) => e.1 += 1,
                    None => shared.push((q, 1)),
                }
            }
        }
        let best = shared
            .iter()
            .copied()
            .max_by_key(|&(q, n)| (n, std::cmp::Reverse(q)))
            .filter(|&(_, n)| n >= 2);
        if let Some((q, _)) = best {
            // Joined at those vertices, unless a face of the scrap would lose a corner.
            let mut to: FastMap<u32, u32> = FastMap::default();
            let mut pieces: Vec<u32> = Vec::new();
            for &(v, here) in &copies {
                if let Some(&(w, i)) = here.iter().find(|&&(_, i)| part_of_piece(i) == q) {
                    to.insert(v, w);
                    if !pieces.contains(&i) {
                        pieces.push(i);
                    }
                }
            }
            let joined = |t: [u32; 3]| t.map(|v| to.get(&v).copied().unwrap_or(v));
            let degenerate = comps[s].iter().any(|&f| {
                let t = joined(mesh.triangles[f as usize]);
                t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
            });
            if !degenerate {
                for &f in &comps[s] {
                    mesh.triangles[f as usize] = joined(mesh.triangles[f as usize]);
                    part[f as usize] = q;
                }
                joins.push((s, pieces));
                continue;
            }
        }
        // Not cut from a piece here: a small scrap's faces each take the part of the nearest
        // kept face; a larger piece stays as it is.
        if comps[s].len() > limit {
            continue;
        }
        for &f in &comps[s] {
            let p = centres[f as usize];
            let mut best = (f32::MAX, None);
            for &(g, _) in near(cell(p)).filter_map(|c| grid.get(&c)).flatten() {
                let d = centres[g as usize].distance_squared(p);
                if d < best.0 {
                    best = (d, Some(g));
                }
            }
            if let Some(g) = best.1 {
                part[f as usize] = part[g as usize];
            }
        }
    }
    if joins.is_empty() {
        return comps;
    }
    // Each joined scrap and the pieces it joins (it may bridge several) become one piece.
    let mut sets = crate::geom::mesh::UnionFind::new(comps.len());
    for (s, pieces) in &joins {
        for &i in pieces {
            sets.union(*s, i as usize);
        }
    }
    let mut merged: Vec<Vec<u32>> = vec![Vec::new(); comps.len()];
    for (i, faces) in comps.into_iter().enumerate() {
        merged[sets.find(i)].extend(faces);
    }
    let mut out: Vec<Vec<u32>> = merged
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(|mut c| {
            c.sort_unstable();
            c
        })
        .collect();
    out.sort_by_key(|c| std::cmp::Reverse(c.len()));
    out
}

/// The named patches of the cut mesh, part `i` named `names[i]`: each one mesh, or (to be
/// flattened) its connected pieces, largest first, as `pieces_of` would give them from the
/// patch's own mesh. `comps` are the cut mesh's connected pieces, so the pieces come from them
/// without a mesh per patch in between.
fn cut_patches(
    cut: &TriMesh,
    part: &[u8],
    comps: Vec<Vec<u32>>,
    names: &[&'static str],
    flatten: bool,
) -> Vec<(&'static str, Vec<TriMesh>)> {
    let mut out = Vec::new();
    if !flatten {
        for (i, name) in names.iter().enumerate() {
            let faces: Vec<u32> = (0..part.len() as u32)
                .filter(|&f| part[f as usize] == i as u8)
                .collect();
            if !faces.is_empty() {
                out.push((*name, vec![keep_faces(cut, &faces)]));
            }
        }
        return out;
    }
    let mut pieces: Vec<Vec<Vec<u32>>> = vec![Vec::new(); names.len()];
    for c in comps {
        let p = part[c[0] as usize];
        if c.iter().all(|&f| part[f as usize] == p) {
            if let Some(list) = pieces.get_mut(p as usize) {
                list.push(c);
            }
            continue;
        }
        // A piece the cuts did not part: each part's faces of it, in their own pieces.
        for (q, list) in pieces.iter_mut().enumerate() {
            let faces: Vec<u32> = c
                .iter()
                .copied()
                .filter(|&f| part[f as usize] == q as u8)
                .collect();
            if !faces.is_empty() {
                let sub = keep_faces(cut, &faces);
                list.extend(
                    sub.connected_components()
                        .into_iter()
                        .map(|local| local.iter().map(|&f| faces[f as usize]).collect()),
                );
            }
        }
    }
    // As a patch's own mesh orders them: by first face, then largest first; all the pieces'
    // meshes made in one pass.
    let mut counts = Vec::new();
    let mut all = Vec::new();
    for mut list in pieces {
        list.sort_by_key(|c| c[0]);
        list.sort_by_key(|c| std::cmp::Reverse(c.len()));
        counts.push(list.len());
        all.extend(list);
    }
    let mut meshes = keep_faces_many(cut, &all).into_iter();
    for (name, count) in names.iter().zip(counts) {
        if count > 0 {
            out.push((*name, meshes.by_ref().take(count).collect()));
        }
    }
    out
}

/// A mesh's connected pieces, largest first.
fn pieces_of(mesh: &TriMesh) -> Vec<TriMesh> {
    mesh.connected_components()
        .iter()
        .map(|c| keep_faces(mesh, c))
        .collect()
}

fn bits(p: Vec3) -> [u32; 3] {
    p.to_array().map(f32::to_bits)
}

fn polyline_length(mesh: &TriMesh, line: &[u32]) -> f64 {
    line.windows(2)
        .map(|w| mesh.positions[w[0] as usize].distance(mesh.positions[w[1] as usize]) as f64)
        .sum()
}

/// Runs of consecutive loop vertices for which `keep` holds (a loop wholly kept is one run).
fn runs(lp: &[u32], keep: impl Fn(u32) -> bool) -> Vec<Vec<u32>> {
    let n = lp.len();
    let Some(start) = (0..n).find(|&i| !keep(lp[i])) else {
        let mut all = lp.to_vec();
        all.push(lp[0]);
        return vec![all];
    };
    let mut out = Vec::new();
    let mut run: Vec<u32> = Vec::new();
    for k in 1..=n {
        let v = lp[(start + k) % n];
        if keep(v) {
            run.push(v);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Pairs two lines by arc-length fraction: every vertex of the denser line to the nearest
/// vertex of the other (one to one when they have equal counts).
fn pair_by_fraction(ma: &TriMesh, a: &[u32], mb: &TriMesh, b: &[u32]) -> Vec<(u32, u32)> {
    let fractions = |m: &TriMesh, l: &[u32]| -> Vec<f64> {
        let mut acc = vec![0.0];
        for w in l.windows(2) {
            let d = m.positions[w[0] as usize].distance(m.positions[w[1] as usize]) as f64;
            acc.push(acc.last().unwrap() + d);
        }
        let total = acc.last().copied().unwrap_or(0.0).max(1e-12);
        acc.iter().map(|x| x / total).collect()
    };
    let (fa, fb) = (fractions(ma, a), fractions(mb, b));
    let nearest = |f: f64, fs: &[f64]| -> usize {
        let i = fs.partition_point(|&x| x < f).min(fs.len() - 1);
        if i > 0 && (fs[i - 1] - f).abs() < (fs[i] - f).abs() {
            i - 1
        } else {
            i
        }
    };
    if a.len() >= b.len() {
        (0..a.len())
            .map(|i| (a[i], b[nearest(fa[i], &fb)]))
            .collect()
    } else {
        (0..b.len())
            .map(|j| (a[nearest(fb[j], &fa)], b[j]))
            .collect()
    }
}

/// The twin seam lines between every two patches: where a cut parted them, their rims share
/// points exactly (one to one); a separate collar is matched to the neckline within 2.5 mm (one
/// to many where the counts differ). `loops` are the patches' meshes' boundary loops (a collar's
/// are found again once its neckline's ends are put on its rim).
fn find_seams(patches: &mut [Patch], mut loops: Vec<Vec<Vec<u32>>>) -> Vec<Seam> {
    // The rim vertices at each point (by its coordinates' bits), and for each patch's rim
    // vertex the point it is at (an index into `at`), so pairing two patches hashes nothing.
    let mut point: FastMap<[u32; 3], u32> = FastMap::default();
    let mut at: Vec<Vec<(usize, u32)>> = Vec::new();
    let mut point_of: Vec<Vec<u32>> = Vec::with_capacity(patches.len());
    for (i, ls) in loops.iter().enumerate() {
        let mesh = &patches[i].mesh;
        let mut of = vec![u32::MAX; mesh.positions.len()];
        for &v in ls.iter().flatten() {
            let k = *point
                .entry(bits(mesh.positions[v as usize]))
                .or_insert_with(|| {
                    at.push(Vec::new());
                    at.len() as u32 - 1
                });
            at[k as usize].push((i, v));
            of[v as usize] = k;
        }
        point_of.push(of);
    }
    let mut seams = Vec::new();
    for i in 0..patches.len() {
        for j in i + 1..patches.len() {
            let (mi, mj) = (&patches[i].mesh, &patches[j].mesh);
            let of = &point_of[i];
            let twin = |v: u32| -> Option<u32> {
                at.get(*of.get(v as usize)? as usize)?
                    .iter()
                    .find(|(p, _)| *p == j)
                    .map(|&(_, w)| w)
            };
            let mut found = false;
            for l in &loops[i] {
                for run in runs(l, |v| twin(v).is_some()) {
                    if run.len() < 2 {
                        continue;
                    }
                    let line_b: Vec<u32> = run.iter().map(|&v| twin(v).expect("kept")).collect();
                    found = true;
                    seams.push(Seam {
                        a: patches[i].name,
                        b: patches[j].name,
                        pairs: run.iter().copied().zip(line_b.iter().copied()).collect(),
                        length_a: polyline_length(mi, &run),
                        length_b: polyline_length(mj, &line_b),
                        line_a: run,
                        line_b,
                        one_to_many: false,
                    });
                }
            }
            if found || (patches[i].name != "collar" && patches[j].name != "collar") {
                continue;
            }
            // The collar against a body patch's neckline.
            let (ci, bi) = if patches[i].name == "collar" {
                (i, j)
            } else {
                (j, i)
            };
            let neck = {
                let (mc, mb) = (&patches[ci].mesh, &patches[bi].mesh);
                let rim: Vec<Vec3> = loops[ci]
                    .iter()
                    .flatten()
                    .map(|&w| mc.positions[w as usize])
                    .collect();
                let rim = crate::geom::kdtree::KdTree::new(&rim);
                let near_collar = |v: u32| {
                    let p = mb.positions[v as usize];
                    rim.nearest(p, COLLAR_REACH)
                        .is_some_and(|(_, d2)| d2 < COLLAR_REACH * COLLAR_REACH)
                };
                let Some(neck) = loops[bi]
                    .iter()
                    .flat_map(|l| runs(l, near_collar))
                    .max_by_key(|r| r.len())
                    .filter(|r| r.len() >= 2)
                else {
                    continue;
                };
                neck
            };
            // The collar's rim between the points nearest the neckline's ends, put into the
            // collar's rim as vertices so both lines span the same stretch.
            let ends = [neck[0], *neck.last().expect("two or more")]
                .map(|v| patches[bi].mesh.positions[v as usize]);
            let mut end_vertex = [0u32; 2];
            for (k, &q) in ends.iter().enumerate() {
                let p = &mut patches[ci];
                end_vertex[k] = insert_on_boundary(&mut p.mesh, &mut p.flat, &loops[ci], q);
                loops[ci] = p.mesh.boundary_loops();
            }
            let (mc, mb) = (&patches[ci].mesh, &patches[bi].mesh);
            let Some(rim) = loops[ci]
                .iter()
                .find(|l| l.contains(&end_vertex[0]) && l.contains(&end_vertex[1]))
            else {
                continue;
            };
            let n = rim.len();
            let s = rim.iter().position(|&v| v == end_vertex[0]).expect("found");
            let e = rim.iter().position(|&v| v == end_vertex[1]).expect("found");
            let forward: Vec<u32> = (0..=((e + n - s) % n)).map(|k| rim[(s + k) % n]).collect();
            let backward: Vec<u32> = (0..=((s + n - e) % n))
                .map(|k| rim[(s + n - k) % n])
                .collect();
            // The stretch that runs along the neckline (its middle near the neckline's middle).
            let mid = mb.positions[neck[neck.len() / 2] as usize];
            let off = |l: &[u32]| mc.positions[l[l.len() / 2] as usize].distance(mid);
            let line_c = if off(&forward) <= off(&backward) {
                forward
            } else {
                backward
            };
            let (line_a, line_b, ma, mbb) = if ci == i {
                (line_c, neck, mc, mb)
            } else {
                (neck, line_c, mb, mc)
            };
            let pairs = pair_by_fraction(ma, &line_a, mbb, &line_b);
            seams.push(Seam {
                a: patches[i].name,
                b: patches[j].name,
                one_to_many: line_a.len() != line_b.len(),
                length_a: polyline_length(ma, &line_a),
                length_b: polyline_length(mbb, &line_b),
                pairs,
                line_a,
                line_b,
            });
        }
    }
    // Darts: two stretches of one patch's rim in one place (a cut that opened a slit into the
    // patch, as the armhole plane does where it meets the body beside the underarm) are sewn to
    // each other; the flat piece opens them into a wedge. The patch's own cut to a disk is left
    // to its cut pairs.
    for (i, p) in patches.iter().enumerate() {
        let mut opened = vec![false; p.mesh.positions.len()];
        for &(a, b) in &p.cut_pairs {
            opened[a as usize] = true;
            opened[b as usize] = true;
        }
        // A vertex the rim passes twice (where a slit runs through a vertex of the mesh, which
        // is not copied) is its own twin, so the dart runs on through it.
        let mut passes = vec![0u8; p.mesh.positions.len()];
        for &v in loops[i].iter().flatten() {
            passes[v as usize] = passes[v as usize].saturating_add(1);
        }
        let of = &point_of[i];
        let twin = |v: u32| -> Option<u32> {
            if opened[v as usize] {
                return None;
            }
            if passes[v as usize] > 1 {
                return Some(v);
            }
            at.get(*of.get(v as usize)? as usize)?
                .iter()
                .find(|&&(q, w)| q == i && w != v && !opened[w as usize])
                .map(|&(_, w)| w)
        };
        let mut seen: FastSet<Vec<(u32, u32)>> = FastSet::default();
        for l in &loops[i] {
            for run in runs(l, |v| twin(v).is_some()) {
                let line_b: Vec<u32> = run.iter().map(|&v| twin(v).expect("kept")).collect();
                // Each dart's two legs are both runs, the second the first's pairs turned round.
                let mut key: Vec<(u32, u32)> = run
                    .iter()
                    .zip(&line_b)
                    .map(|(&a, &b)| (a.min(b), a.max(b)))
                    .collect();
                key.sort_unstable();
                if run.len() < 2 || run == line_b || !seen.insert(key) {
                    continue;
                }
                seams.push(Seam {
                    a: p.name,
                    b: p.name,
                    pairs: run.iter().copied().zip(line_b.iter().copied()).collect(),
                    length_a: polyline_length(&p.mesh, &run),
                    length_b: polyline_length(&p.mesh, &line_b),
                    line_a: run,
                    line_b,
                    one_to_many: false,
                });
            }
        }
    }
    seams
}

/// The boundary vertex of `mesh` at the point of its boundary (`rims`, its boundary loops)
/// nearest `q`: an existing vertex within 0.1 mm, else a new one splitting the boundary edge
/// there (and its triangle).
fn insert_on_boundary(
    mesh: &mut TriMesh,
    flat: &mut Vec<glam::Vec2>,
    rims: &[Vec<u32>],
    q: Vec3,
) -> u32 {
    let mut best: Option<(f32, (u32, u32), f32)> = None;
    let edges = rims
        .iter()
        .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])));
    for (a, b) in edges {
        if a == b {
            continue;
        }
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let ab = pb - pa;
        let t = ((q - pa).dot(ab) / ab.length_squared().max(1e-20)).clamp(0.0, 1.0);
        let d = (pa + ab * t).distance(q);
        if best.is_none_or(|b| d < b.0) {
            best = Some((d, (a, b), t));
        }
    }
    let Some((_, (a, b), t)) = best else {
        return 0;
    };
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    let len = pa.distance(pb);
    if t * len < 1e-4 {
        return a;
    }
    if (1.0 - t) * len < 1e-4 {
        return b;
    }
    // The face on the rim edge (a rim runs with its face's winding), found before anything is
    // added, so a rim that names no face leaves the mesh as it was.
    let has = |tri: &[u32; 3], k: usize| {
        let (x, y) = (tri[k], tri[(k + 1) % 3]);
        (x == a && y == b) || (x == b && y == a)
    };
    let Some((f, k)) = mesh
        .triangles
        .iter()
        .enumerate()
        .find_map(|(f, tri)| (0..3).find(|&k| has(tri, k)).map(|k| (f, k)))
    else {
        return a;
    };
    let v = mesh.positions.len() as u32;
    mesh.positions.push(pa.lerp(pb, t));
    if let Some(uv) = mesh.uvs.as_mut() {
        let u = uv[a as usize].lerp(uv[b as usize], t);
        uv.push(u);
    }
    if flat.len() == v as usize {
        let u = flat[a as usize].lerp(flat[b as usize], t);
        flat.push(u);
    }
    mesh.normals = None;
    let tri = mesh.triangles[f];
    let (x, y, z) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
    mesh.triangles[f] = [x, v, z];
    mesh.triangles.push([v, y, z]);
    for g in mesh.groups.iter_mut() {
        if g.faces.contains(&(f as u32)) {
            g.faces.push(mesh.triangles.len() as u32 - 1);
        }
    }
    v
}

/// A patch as cut, not unrolled.
fn unflattened(name: &'static str, mesh: TriMesh) -> Patch {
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
fn unroll(
    patches: Vec<(&'static str, Vec<TriMesh>)>,
    flatten: bool,
) -> (Vec<Patch>, Vec<Vec<Vec<u32>>>) {
    if flatten {
        crate::par::map_by_cost(
            &patches,
            |(_, pieces)| pieces.iter().map(|p| p.triangles.len()).sum::<usize>() as f64,
            |(name, pieces)| flatten_patch(name, pieces),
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
fn flatten_patch(name: &'static str, pieces: &[TriMesh]) -> (Patch, Vec<Vec<u32>>) {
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

/// The middle of the garment's depth at each level: of the body loop, or (for trousers,
/// `legs`) of the two leg loops where there is no body loop.
fn depth_middles(levels: &[Level], legs: bool) -> Vec<(f32, f32)> {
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
struct Knots {
    xs: Vec<f32>,
    ys: Vec<f32>,
    spacing: crate::geom::slice::Spacing,
}

impl Knots {
    fn new(knots: Vec<(f32, f32)>) -> Knots {
        let (xs, ys): (Vec<f32>, Vec<f32>) = knots.into_iter().unzip();
        Knots {
            spacing: crate::geom::slice::Spacing::of(&xs),
            xs,
            ys,
        }
    }

    fn at(&self, x: f32) -> f32 {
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
fn is_trousers(levels: &[Level]) -> bool {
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
fn decompose_trousers(
    garment: &TriMesh,
    cloth: &TriMesh,
    levels: &[Level],
    x0: f64,
    mut trim_faces: Vec<u32>,
    mut other_faces: Vec<u32>,
    t0: std::time::Instant,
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
    let landmarks_ms = ms(t0);
    let t1 = std::time::Instant::now();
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
    let cut_ms = ms(t1);
    let t3 = std::time::Instant::now();
    let (mut patches, rims) = unroll(patches, flatten);
    let flatten_ms = ms(t3);
    let t2 = std::time::Instant::now();
    let seams = find_seams(&mut patches, rims);
    let seams_ms = ms(t2);
    trim_faces.sort_unstable();
    other_faces.sort_unstable();
    Ok(Decomposition {
        patches,
        seams,
        trims: keep_faces(garment, &trim_faces),
        others: keep_faces(garment, &other_faces),
        landmarks,
        timings_ms: Timings {
            landmarks: landmarks_ms,
            cut: cut_ms,
            seams: seams_ms,
            flatten: flatten_ms,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{BodyParams, BodyShape, Sex, Size};
    use crate::garment::{CardiganStyle, generate_cardigan_at};
    use crate::geom::primitives::cylinder;

    /// The knots' walk from an even-spacing guess lands where a binary search does: on even,
    /// uneven and repeated knots, between, on and beyond them, and at NaN.
    #[test]
    fn knots_interpolate_as_a_binary_search_finds_them() {
        let reference = |knots: &[(f32, f32)], x: f32| match knots.partition_point(|m| m.0 < x) {
            0 => knots.first().map_or(0.0, |m| m.1),
            i if i >= knots.len() => knots.last().map_or(0.0, |m| m.1),
            i => {
                let (a, b) = (knots[i - 1], knots[i]);
                let t = (x - a.0) / (b.0 - a.0).max(1e-9);
                a.1 + (b.1 - a.1) * t
            }
        };
        let mut rng = crate::testing::Xorshift(7);
        let even: Vec<(f32, f32)> = (0..50).map(|k| (0.1 + 0.02 * k as f32, k as f32)).collect();
        let mut uneven: Vec<(f32, f32)> = Vec::new();
        let mut x = -0.3f32;
        for k in 0..60 {
            // Gaps from nothing (repeated knots) to eight times the mean.
            x += [0.0, 0.001, 0.01, 0.08][k % 4] * rng.unit();
            uneven.push((x, (k as f32).sin()));
        }
        for knots in [
            even,
            uneven,
            vec![(0.5, 2.0)],
            vec![(0.5, 2.0), (0.5, 3.0)],
            vec![],
        ] {
            let table = Knots::new(knots.clone());
            let mut probes: Vec<f32> = knots.iter().map(|m| m.0).collect();
            probes.extend((0..400).map(|_| -0.5 + 2.0 * rng.unit()));
            probes.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
            for x in probes {
                let (got, want) = (table.at(x), reference(&knots, x));
                assert!(
                    got == want || (got.is_nan() && want.is_nan()),
                    "{x}: {got} vs {want}"
                );
            }
        }
    }

    /// Both armholes in one split give what one after the other gives: the same parts, and the
    /// same faces corner for corner (only the new vertices are numbered differently).
    #[test]
    fn armholes_cut_together_as_one_after_the_other() {
        let shape = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
        let garment = generate_cardigan_at(&shape, &CardiganStyle::default(), 0.0, 0.0165)
            .unwrap()
            .mesh;
        // The cardigan's body is its largest piece (the collar and buttons are apart).
        let top = keep_faces(&garment, &garment.connected_components()[0]);
        let x0 = top.bounding_box().center().x as f64;
        let work = close_small_holes(top.clone(), 0.12);
        let levels = levels_of(&work, x0);
        let sleeves = [0, 1].map(|s| find_sleeve(&work, &levels, x0, s).unwrap());
        let (a, part_a) = cut_sleeves(top.clone(), &sleeves, Some(true)).unwrap();
        let (b, part_b) = cut_sleeves(top, &sleeves, Some(false)).unwrap();
        assert!(
            part_a.contains(&3) && part_a.contains(&4),
            "both sleeves found"
        );
        assert_eq!(part_a, part_b);
        assert_eq!(a.triangles.len(), b.triangles.len());
        for f in 0..a.triangles.len() {
            assert_eq!(a.corners(f), b.corners(f), "face {f}");
        }
    }

    /// A sliver the cuts parted from a piece (its vertices' copies left in their places) is
    /// joined back to that piece and takes its part, though the faces nearest it are another
    /// part's; a scrap lying loose (no vertex shared in place) stays apart and takes the nearest
    /// face's part.
    #[test]
    fn a_scrap_cut_from_a_piece_is_joined_back_to_it() {
        // A 1 cm grid, 60 × 30 squares (3,600 faces: scraps are pieces of 36 faces or fewer).
        let (w, h) = (60u32, 30u32);
        let mut mesh = crate::testing::grid_cm(0, w, h, 0.0);
        let mut square: Vec<(u32, u32)> =
            (0..2 * w * h).map(|f| ((f / 2) % w, f / 2 / w)).collect();
        // Part 0 left of x = 30, part 1 right of it, parted there; a sliver of part 0's last
        // column (rows 10 to 15) parted from it, nearer part 1's first column by its centres
        // than part 0's.
        use crate::testing::cut_apart;
        cut_apart(&mut mesh, |f| square[f].0 >= 30, |_| true);
        let sliver = |x: u32, y: u32| x == 29 && (10..16).contains(&y);
        cut_apart(&mut mesh, |f| sliver(square[f].0, square[f].1), |_| true);
        // And a loose scrap (three faces copied, lifted a millimetre) over part 1.
        let base = mesh.positions.len() as u32;
        for &v in &mesh.triangles[2 * (5 * w + 45) as usize] {
            let p = mesh.positions[v as usize];
            mesh.positions.push(p + Vec3::Z * 0.001);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        square.push((45, 5));
        let mut part: Vec<u8> = (0..mesh.triangles.len())
            .map(|f| if square[f].0 >= 30 { 1 } else { 0 })
            .collect();
        // The sliver's faces start as part 1's, as the nearest centres would have it.
        let sliver_faces: Vec<usize> = (0..2 * (w * h) as usize)
            .filter(|&f| sliver(square[f].0, square[f].1))
            .collect();
        for &f in &sliver_faces {
            part[f] = 1;
        }
        assert_eq!(mesh.connected_components().len(), 4);
        let comps = place_scraps(&mut mesh, &mut part);
        assert_eq!(comps.len(), 3, "the sliver joined, the loose scrap apart");
        // The pieces the joined mesh itself has (in any order).
        let by_first = |mut c: Vec<Vec<u32>>| {
            c.sort_by_key(|c| c[0]);
            c
        };
        assert!(
            by_first(comps.clone()) == by_first(mesh.connected_components()),
            "not the mesh's own pieces"
        );
        let left = comps
            .iter()
            .find(|c| c.contains(&0))
            .expect("part 0's piece");
        assert_eq!(left.len(), 30 * 30 * 2, "part 0 whole again");
        for &f in &sliver_faces {
            assert_eq!(part[f], 0);
            assert!(left.contains(&(f as u32)));
        }
        // Joined in place: every edge of part 0's piece has one or two faces, and its only rim
        // is the square's.
        let piece = crate::geom::clip::keep_faces(&mesh, left);
        assert_eq!(piece.boundary_loops().len(), 1);
        assert!((piece.area() - 0.3 * 0.3).abs() < 1e-6);
        let loose = mesh.triangles.len() - 1;
        assert_eq!(part[loose], 1);
        assert!(comps.iter().any(|c| c == &vec![loose as u32]));
    }

    /// Each front's overlap (a strip of its cloth lying over the other front's, 240 faces: more
    /// than the 1 % of a small scrap) that the centre parting cut off and gave to the other front
    /// by where it lies is joined back to its own front; a loose piece that shares no vertex with
    /// another (50 faces, over a front) stays as it is.
    #[test]
    fn a_fronts_overlap_cut_off_by_the_parting_goes_back_to_it() {
        // Front 0's cloth reaches 4 cm past the centre (x = 0.30) over front 1's, which reaches
        // 4 cm past it the other way 3 mm under; a loose piece lies 1 cm over front 1. Each
        // face's column, by the grid's order.
        let mut mesh = TriMesh::default();
        let mut col = Vec::new();
        for (x0, cols, rows, z) in [(0, 34, 30, 0.0), (26, 34, 30, -0.003), (40, 5, 5, 0.01)] {
            mesh.append(&crate::testing::grid_cm(x0, cols, rows, z));
            col.extend((0..2 * cols * rows).map(|f| x0 + (f / 2) % cols));
        }
        let (front_0, front_1) = (2 * 34 * 30, 4 * 34 * 30);
        // The centre parting cuts both fronts' cloth at x = 0.30 (each lap's faces get their own
        // copies of the vertices there) and gives each face the side its centre lies on.
        let lap = |f: usize| {
            if f < front_0 {
                col[f] >= 30
            } else {
                col[f] < 30
            }
        };
        let copy = crate::testing::cut_apart(&mut mesh, |f| f < front_1 && lap(f), |_| true);
        assert_eq!(copy.len(), 62);
        let mut part: Vec<u8> = (0..mesh.triangles.len())
            .map(|f| u8::from(f >= front_1 || col[f] >= 30))
            .collect();
        assert_eq!(mesh.connected_components().len(), 5);
        let comps = place_scraps(&mut mesh, &mut part);
        assert_eq!(comps.len(), 3, "the laps joined, the loose piece apart");
        for (f, &p) in part.iter().enumerate() {
            assert_eq!(p, u8::from(f >= front_0), "face {f}");
        }
        for (i, range) in [(0..front_0), (front_0..front_1)].into_iter().enumerate() {
            let own: Vec<u32> = range.map(|f| f as u32).collect();
            assert!(comps.contains(&own), "front {i} whole again");
            let piece = crate::geom::clip::keep_faces(&mesh, &own);
            assert_eq!(piece.boundary_loops().len(), 1);
            assert!((piece.area() - 0.34 * 0.30).abs() < 1e-6);
        }
        let loose: Vec<u32> = (front_1 as u32..mesh.triangles.len() as u32).collect();
        assert!(comps.contains(&loose), "the loose piece as it was");
    }

    /// A slit cut into a patch from its rim (two copies of each vertex along it but the tip) is
    /// a dart: one seam of the patch with itself, pairing the copies, its two lines equally
    /// long. The patch's own cut to a disk (its cut pairs) is not found again as a dart.
    #[test]
    fn a_slit_into_a_patch_is_sewn_as_a_dart() {
        let n = 10u32;
        let mut mesh = crate::testing::grid_cm(0, n, n, 0.0);
        let id = |x: u32, y: u32| y * (n + 1) + x;
        // The slit along y = 5 from the left rim to x = 4: the faces below it get copies of
        // its vertices at x = 0..3; a second along y = 8 from the right rim to x = 7 stands for
        // the patch's cut to a disk (its copies at x = 8..10 are its cut pairs).
        // The faces of the row below the slit, from its tip on, take the copies.
        let slit = |mesh: &mut TriMesh, y: u32, xs: std::ops::Range<u32>| {
            let (from, to) = (xs.start.saturating_sub(1), xs.end);
            let row: Vec<bool> = (0..mesh.triangles.len())
                .map(|f| {
                    let c = mesh.triangles[f]
                        .iter()
                        .map(|&v| mesh.positions[v as usize])
                        .sum::<Vec3>()
                        / 3.0;
                    let inside = c.y < y as f32 * 0.01 && c.y > (y - 1) as f32 * 0.01;
                    inside && c.x > from as f32 * 0.01 && c.x < to as f32 * 0.01 + 0.01
                })
                .collect();
            let on: Vec<u32> = xs.map(|x| id(x, y)).collect();
            crate::testing::cut_apart(mesh, |f| row[f], |v| on.contains(&v))
        };
        let copy = slit(&mut mesh, 5, 0..4);
        let opened = slit(&mut mesh, 8, 8..11);
        let loops = mesh.boundary_loops();
        assert_eq!(loops.len(), 1);
        let flat = mesh
            .positions
            .iter()
            .map(|p| glam::Vec2::new(p.x, p.y))
            .collect();
        let mut patches = vec![Patch {
            name: "back",
            mesh,
            flat,
            edge_deviation: 0.0,
            edges: 0,
            cut_pairs: opened,
        }];
        let seams = find_seams(&mut patches, vec![loops]);
        assert_eq!(seams.len(), 1, "{seams:?}");
        let s = &seams[0];
        assert_eq!((s.a, s.b), ("back", "back"));
        let mut pairs: Vec<(u32, u32)> =
            s.pairs.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
        pairs.sort_unstable();
        assert_eq!(pairs, copy);
        assert!((s.length_a - 0.03).abs() < 1e-6 && (s.length_b - 0.03).abs() < 1e-6);
    }

    /// The rims a flattened patch hands on are its mesh's own boundary loops: here of a patch in
    /// two pieces, an open tube (cut open on the way) and a cup (a disk already) beside it.
    #[test]
    fn a_flattened_patch_knows_its_rims() {
        let mut mesh = cylinder(0.1, 0.3, 24, 6);
        mesh.triangles.truncate(2 * 24 * 6);
        let mut cup = cylinder(0.05, 0.1, 12, 3);
        let top = cup.positions.len() as u32 - 1;
        cup.triangles.retain(|t| !t.contains(&top));
        for p in cup.positions.iter_mut() {
            p.x += 0.5;
        }
        mesh.append(&cup);
        let (patch, rims) = flatten_patch("sleeve_left", &pieces_of(&mesh));
        assert_eq!(rims.len(), 2, "each piece a disk of one rim");
        assert_eq!(rims, patch.mesh.boundary_loops());
        assert!(!patch.cut_pairs.is_empty(), "the tube was cut open");
    }
}
