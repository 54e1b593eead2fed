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

mod cut;
mod flat;
mod landmarks;
mod scraps;
mod seams;
mod trousers;
use cut::*;
use flat::*;
use landmarks::*;
use scraps::*;
use seams::*;
use trousers::*;

crate::keys::named_keys! {
    /// A patch of a garment (the pattern piece it flattens to).
    pub enum PatchName {
        Back = "back",
        BackLeft = "back_left",
        BackRight = "back_right",
        Collar = "collar",
        FrontLeft = "front_left",
        FrontRight = "front_right",
        SleeveLeft = "sleeve_left",
        SleeveRight = "sleeve_right",
    }
}

/// The patches of trousers: each leg's front and back with its half of the seat.
pub const TROUSER_PATCHES: [PatchName; 4] = [
    PatchName::FrontLeft,
    PatchName::FrontRight,
    PatchName::BackLeft,
    PatchName::BackRight,
];

/// The patches of a top, in this order.
pub const PATCH_NAMES: [PatchName; 6] = [
    PatchName::FrontLeft,
    PatchName::FrontRight,
    PatchName::Back,
    PatchName::SleeveLeft,
    PatchName::SleeveRight,
    PatchName::Collar,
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
    pub name: PatchName,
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
    pub a: PatchName,
    pub b: PatchName,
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
    pub fn patch(&self, name: PatchName) -> Option<&Patch> {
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
    let t0 = crate::clock::Stopwatch::start();
    let Pieces {
        top,
        x0,
        mut collar_faces,
        trim_faces,
        cloth,
        other_faces,
    } = sort_pieces(garment)?;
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
    let mut landmarks = BTreeMap::new();
    for (s, (armpit, shoulder)) in [
        ("armpit_left", "shoulder_left"),
        ("armpit_right", "shoulder_right"),
    ]
    .into_iter()
    .enumerate()
    {
        landmarks.insert(armpit, sleeves[s].armpit);
        landmarks.insert(shoulder, sleeves[s].shoulder);
    }
    // A collar of the body's own cloth (a scan's), where no separate one was found.
    let neckline = if collar_faces.is_empty() {
        crate::garment::neckline::find_neckline(&work, x0 as f32)
    } else {
        None
    };
    let landmarks_ms = t0.ms();
    let t1 = crate::clock::Stopwatch::start();
    let (cut, part, comps) = cut_body(cloth, &sleeves, neckline.as_ref(), &mids, x0, flatten)?;
    // (A separate collar is not in the cut: its patch is added below.)
    let mut patches = cut_patches(&cut, &part, comps, &PATCH_NAMES, flatten);
    if !collar_faces.is_empty() {
        collar_faces.sort_unstable();
        let collar = keep_faces(garment, &collar_faces);
        patches.push((
            PatchName::Collar,
            if flatten {
                pieces_of(&collar)
            } else {
                vec![collar]
            },
        ));
    }
    let cut_ms = t1.ms();
    let timed = (landmarks_ms, cut_ms);
    let pieces = (trim_faces, other_faces);
    Ok(assemble(
        garment, patches, flatten, true, pieces, landmarks, timed,
    ))
}

/// The patches unrolled (when `flatten`), their seams found (with the seams where a patch was
/// cut open to lie flat, for a top: `cut_open`), and the decomposition with its trims, other
/// garments, landmarks and timings (`timed`: landmarks and cut, ms).
fn assemble(
    garment: &TriMesh,
    patches: Vec<(PatchName, Vec<TriMesh>)>,
    flatten: bool,
    cut_open: bool,
    (mut trim_faces, mut other_faces): (Vec<u32>, Vec<u32>),
    landmarks: BTreeMap<&'static str, Vec3>,
    (landmarks_ms, cut_ms): (f64, f64),
) -> Decomposition {
    let t3 = crate::clock::Stopwatch::start();
    let (mut patches, rims) = unroll(patches, flatten);
    let flatten_ms = t3.ms();
    let t2 = crate::clock::Stopwatch::start();
    let mut seams = find_seams(&mut patches, rims);
    if cut_open {
        seams.extend(cut_open_seams(&patches));
    }
    let seams_ms = t2.ms();
    trim_faces.sort_unstable();
    other_faces.sort_unstable();
    Decomposition {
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
    }
}

/// The file's pieces told apart: the top (the largest piece reaching highest), a separate
/// collar round its top, closed trims (buttons), other garments, and the cloth (the top with
/// any loose scraps of it).
struct Pieces {
    top: TriMesh,
    /// The top's middle (x).
    x0: f64,
    collar_faces: Vec<u32>,
    trim_faces: Vec<u32>,
    cloth: TriMesh,
    other_faces: Vec<u32>,
}

fn sort_pieces(garment: &TriMesh) -> Result<Pieces, DecomposeError> {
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
    Ok(Pieces {
        top,
        x0,
        collar_faces,
        trim_faces,
        cloth,
        other_faces,
    })
}

/// The cuts: each sleeve at its armhole, the collar at its `neckline` (a collar of the body's
/// own cloth), then front from back where the body's depth is halved (`mids`), then the front
/// at its centre `x0`; the scraps placed. The cut mesh, each face's part, its connected pieces.
fn cut_body(
    cloth: TriMesh,
    sleeves: &[Sleeve; 2],
    neckline: Option<&crate::garment::neckline::Neckline>,
    mids: &Knots,
    x0: f64,
    flatten: bool,
) -> Result<(TriMesh, Vec<u8>, Vec<Vec<u32>>), DecomposeError> {
    let z_mid = |y: f32| mids.at(y);
    let (mut cut, mut part) = cut_sleeves(cloth, sleeves, None)?;
    if let Some(nl) = neckline {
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
    if let (Some(nl), true) = (neckline, flatten) {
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
    Ok((cut, part, comps))
}

/// The seams where patches were cut open to lie flat (a sleeve along its underarm): each such
/// patch's seam with itself.
fn cut_open_seams(patches: &[Patch]) -> Vec<Seam> {
    let mut seams = Vec::new();
    for p in patches {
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
    seams
}

#[cfg(test)]
mod tests;
