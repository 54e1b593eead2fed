//! A garment from two photos, front and back (seed 003, Huang & Gao): each photo's garment cut
//! from its plain background, its outline traced and turned upright by its 2D oriented bounding
//! box, scaled to the garment's length; key points where the outline turns sharply, matched
//! front to back by the seed's Eq. 2 (curvature change and neighbouring edge lengths, λ1 = λ2 =
//! 0.5, plus distance); the outline's edges between key points classed as **borders** (where the
//! body passes through: the neck, the hem, the cuffs) or **silhouettes** (sewn: shoulders, sleeve
//! tops, underarms, sides); the two panels triangulated (`spade`), sewn along the silhouettes
//! and given depth; the sleeves lowered to the mannequin's A-pose; the colour taken from the
//! photos.
//!
//! Where this differs from the seed, on purpose: it has no cloth simulator (the product keeps
//! the scanned or modelled drape and never simulates cloth), so the panels are given depth by
//! distance from the sewn silhouettes (a quarter-circle profile up to `PhotoParams::depth`: a
//! sleeve comes out round, a body panel a rounded slab), and the dressing that follows
//! (`fit::redress`) fits it to a body. Key points are found by a rule (turning over ±3 cm of
//! outline at least `CORNER_DEGREES`), not by the seed's trained classifier, which needs its
//! annotated garments. Sleeves are turned down about the underarm points, the turn growing over
//! `SLEEVE_BLEND` m so no edge stretches beyond the seed's (1 + r), r = 0.4.

use crate::geom::mesh::{FaceGroup, TriMesh};
use crate::geom::slice::{convex_hull, point_in_polygon, resample_polyline};
use glam::{DVec2, Vec3};

mod image;
mod outline;
mod panels;
use image::*;
use outline::*;
pub use panels::UPRIGHT_DEGREES;
use panels::*;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PhotoError {
    #[error("the {0} photo is not a readable PNG: {1}")]
    Decode(&'static str, String),
    #[error(
        "no garment stands out from the background in the {0} photo: lay it on a plain background of another colour"
    )]
    NoGarment(&'static str),
    #[error(
        "the garment in the {0} photo touches the picture's edge: photograph it whole, with background all round"
    )]
    Cropped(&'static str),
    #[error(
        "the {0} photo's garment outline has only {1} corners; a top needs its hem, underarm and cuff corners to be seen"
    )]
    FewCorners(&'static str, usize),
    #[error(
        "the front and back outlines do not match: {0} of their corners pair up; are both photos of the same garment, the same way up?"
    )]
    Unmatched(usize),
    #[error("{0} must be between {1} and {2}")]
    Param(&'static str, f32, f32),
    #[error(
        "the {0} photo's garment outline crosses itself, so it cannot be cut as one panel: photograph the garment laid flat with nothing folded over its edge"
    )]
    Tangled(&'static str),
}

/// What to make of the photos.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotoParams {
    /// The garment's length, top of the shoulder to the hem (m): the photos' scale.
    pub length: f32,
    /// The most depth a panel is given, from its silhouettes inwards (m).
    pub depth: f32,
    /// Mesh spacing (m).
    pub spacing: f32,
    /// How far the sleeves are turned down from where they lay in the photo (degrees).
    pub sleeve_drop: f32,
}

impl Default for PhotoParams {
    /// A long-sleeved upper garment of the seed's Table 1 (length 54–63 cm: 58.5), laid flat
    /// with its sleeves out level, lowered 40° to the mannequin's A-pose.
    fn default() -> Self {
        PhotoParams {
            length: 0.585,
            depth: 0.07,
            spacing: 0.015,
            sleeve_drop: 40.0,
        }
    }
}

/// Turning (degrees, over ±`TURN_SPAN` m of outline) from which an outline point is a corner.
pub const CORNER_DEGREES: f64 = 35.0;
const TURN_SPAN: f64 = 0.03;
/// Over how far beyond the underarm (m) the sleeves' turn grows from none to all of it.
pub const SLEEVE_BLEND: f32 = 0.4;

/// An outline's piece between two key points, and what it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    /// Sewn to the other panel (true) or open (a border: neck, hem or cuff).
    pub sewn: bool,
    pub length_m: f64,
}

/// What was found, for the curator.
#[derive(Clone, Debug)]
pub struct PhotoReport {
    /// Key points found on each outline, and how many paired up.
    pub corners_front: usize,
    pub corners_back: usize,
    pub matched: usize,
    /// The outline's pieces between matched key points, in order round the front.
    pub edges: Vec<Edge>,
    /// Width across the sleeves and length of the front panel as laid flat (m).
    pub flat_width: f64,
    pub flat_length: f64,
    /// The garment's colour, the median of its pixels in both photos (sRGB, 0–255).
    pub colour: [u8; 3],
    /// Area of the 3D garment against the two flat panels' (a cloth's area is its pattern's).
    pub area_ratio: f64,
}

impl PhotoReport {
    /// `colour` as a linear RGBA base colour (sRGB's transfer undone), for a material.
    pub fn linear_colour(&self) -> [f32; 4] {
        let lin = |c: u8| {
            let c = c as f32 / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let [r, g, b] = self.colour.map(lin);
        [r, g, b, 1.0]
    }
}

#[derive(Clone, Debug)]
pub struct PhotoGarment {
    /// Groups `front` and `back`, metres, Y up, facing +Z, the hem at y = 0.
    pub mesh: TriMesh,
    pub report: PhotoReport,
}

/// Makes the garment from its front and back photos (PNG bytes).
pub fn garment_from_photos(
    front: &[u8],
    back: &[u8],
    p: &PhotoParams,
) -> Result<PhotoGarment, PhotoError> {
    for (name, v, lo, hi) in [
        ("the length", p.length, 0.2, 2.0),
        ("the depth", p.depth, 0.0, 0.3),
        ("the spacing", p.spacing, 0.003, 0.1),
        ("the sleeve drop", p.sleeve_drop, 0.0, 80.0),
    ] {
        if !(lo..=hi).contains(&v) || !v.is_finite() {
            return Err(PhotoError::Param(name, lo, hi));
        }
    }
    let (fp, bp) = (decode(front, "front")?, decode(back, "back")?);
    let (f, fmask) = panel(&fp, "front", p, false)?;
    // The back is photographed from behind: mirrored, its left is on the front's left.
    let (b, bmask) = panel(&bp, "back", p, true)?;
    let step = p.spacing as f64;
    let pairs = match_corners(
        &f.outline, &f.corners, &f.turn, &b.outline, &b.corners, &b.turn,
    );
    if pairs.len() < 6 {
        return Err(PhotoError::Unmatched(pairs.len()));
    }
    // The outline's pieces between matched key points; silhouettes are made one line for both
    // panels (the mean of the two, resampled to one count), borders stay each panel's own.
    let pieces: Vec<(Vec<DVec2>, Vec<DVec2>)> = (0..pairs.len())
        .map(|k| {
            let ((fa, ba), (fb, bb)) = (pairs[k], pairs[(k + 1) % pairs.len()]);
            (section(&f.outline, fa, fb), section(&b.outline, ba, bb))
        })
        .collect();
    let borders = borders(&pieces);
    let key = |fi: usize, bi: usize| 0.5 * (f.outline[fi] + b.outline[bi]);
    let mut front_rim: Vec<DVec2> = Vec::new();
    let mut back_rim: Vec<DVec2> = Vec::new();
    let mut seam_lines: Vec<[DVec2; 2]> = Vec::new();
    let mut edges = Vec::new();
    for k in 0..pairs.len() {
        let (fa, ba) = pairs[k];
        let (fb, bb) = pairs[(k + 1) % pairs.len()];
        let (mut fs, mut bs) = pieces[k].clone();
        let border = borders[k];
        let length: f64 = fs.windows(2).map(|w| w[0].distance(w[1])).sum();
        edges.push(Edge {
            sewn: !border,
            length_m: length,
        });
        if border {
            // The ends are the key points both panels share.
            let (ka, kb) = (key(fa, ba), key(fb, bb));
            for s in [&mut fs, &mut bs] {
                s[0] = ka;
                let last = s.len() - 1;
                s[last] = kb;
            }
            front_rim.extend_from_slice(&fs[..fs.len() - 1]);
            back_rim.extend_from_slice(&bs[..bs.len() - 1]);
        } else {
            let m = fs.len().max(bs.len()).max(2);
            let at = |s: &[DVec2], t: f64| {
                let x = t * (s.len() - 1) as f64;
                let i = (x.floor() as usize).min(s.len() - 2);
                s[i].lerp(s[i + 1], x - i as f64)
            };
            let shared: Vec<DVec2> = (0..m)
                .map(|i| {
                    let t = i as f64 / (m - 1) as f64;
                    0.5 * (at(&fs, t) + at(&bs, t))
                })
                .collect();
            for w in shared.windows(2) {
                seam_lines.push([w[0], w[1]]);
            }
            front_rim.extend_from_slice(&shared[..m - 1]);
            back_rim.extend_from_slice(&shared[..m - 1]);
        }
    }
    // The two panels meshed, given depth from their silhouettes, the back behind.
    let depth = p.depth as f64;
    let lift = |q: DVec2| {
        let s = distance_to(&seam_lines, q).min(depth);
        (depth * depth - (depth - s) * (depth - s)).max(0.0).sqrt()
    };
    let mut mesh = TriMesh::default();
    let mut flat_area = 0.0;
    for (rim, side) in [(&front_rim, 1.0f64), (&back_rim, -1.0)] {
        let which = if side > 0.0 { "front" } else { "back" };
        let (pts, mut tris) = mesh_panel(rim, step).ok_or(PhotoError::Tangled(which))?;
        if side < 0.0 {
            // The back faces −Z: its triangles turned over.
            for t in tris.iter_mut() {
                t.swap(1, 2);
            }
        }
        let panel = TriMesh::new(
            pts.iter()
                .map(|q| {
                    // On a silhouette both panels' points are one: +0 for both (not −0).
                    let z = (side * lift(*q)) as f32;
                    Vec3::new(q.x as f32, q.y as f32, if z == 0.0 { 0.0 } else { z })
                })
                .collect(),
            tris,
        );
        flat_area += TriMesh::new(
            pts.iter()
                .map(|q| Vec3::new(q.x as f32, q.y as f32, 0.0))
                .collect(),
            panel.triangles.clone(),
        )
        .area();
        let first = mesh.triangles.len() as u32;
        let count = panel.triangles.len() as u32;
        mesh.append(&panel);
        mesh.groups.push(FaceGroup {
            name: which.to_string(),
            faces: (first..first + count).collect(),
        });
    }
    let mut mesh = weld_exact(mesh);
    lower_sleeves(&mut mesh, &f, p);
    let mut colours = colours_of(&fp, &fmask);
    colours.extend(colours_of(&bp, &bmask));
    let median = |k: usize| {
        let mut v: Vec<u8> = colours.iter().map(|c| c[k]).collect();
        v.sort_unstable();
        v.get(v.len() / 2).copied().unwrap_or(0)
    };
    let (lo, hi) = f.outline.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), q| (lo.min(*q), hi.max(*q)),
    );
    let area_ratio = mesh.area() / flat_area.max(1e-12);
    Ok(PhotoGarment {
        mesh,
        report: PhotoReport {
            corners_front: f.corners.len(),
            corners_back: b.corners.len(),
            matched: pairs.len(),
            edges,
            flat_width: hi.x - lo.x,
            flat_length: hi.y - lo.y,
            colour: [median(0), median(1), median(2)],
            area_ratio,
        },
    })
}

#[cfg(test)]
mod tests;
