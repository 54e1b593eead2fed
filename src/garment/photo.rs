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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rectangles_outline_runs_round_its_pixels() {
        let (w, h) = (12usize, 9usize);
        let mask: Vec<bool> = (0..w * h)
            .map(|i| (3..9).contains(&(i % w)) && (2..6).contains(&(i / w)))
            .collect();
        let poly = trace(&mask, w, h);
        // 6 × 4 pixels: 20 pixel edges, enclosing 24 (y down: clockwise, negative area).
        assert_eq!(poly.len(), 20);
        assert!((crate::geom::slice::polygon_area(&poly).abs() - 24.0).abs() < 1e-9);
        let up = upright(&poly, 0.4);
        let (lo, hi) = up.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), q| (lo.min(*q), hi.max(*q)),
        );
        assert!((hi.y - lo.y - 0.4).abs() < 1e-9 && lo.y.abs() < 1e-9);
        assert!((hi.x - lo.x - 0.6).abs() < 1e-9 && (hi.x + lo.x).abs() < 1e-9);
        assert!(crate::geom::slice::polygon_area(&up) > 0.0);
    }

    #[test]
    fn the_photos_colour_becomes_linear_as_a_material_takes_it() {
        let r = |colour| PhotoReport {
            corners_front: 0,
            corners_back: 0,
            matched: 0,
            edges: Vec::new(),
            flat_width: 0.0,
            flat_length: 0.0,
            colour,
            area_ratio: 1.0,
        };
        assert_eq!(r([0, 255, 10]).linear_colour()[..2], [0.0, 1.0]);
        // sRGB 128 is 21.6 % linear; 10 is on the straight foot, 10 / 255 / 12.92.
        let c = r([128, 10, 0]).linear_colour();
        assert!((c[0] - 0.2158605).abs() < 1e-6 && (c[1] - 10.0 / 255.0 / 12.92).abs() < 1e-7);
    }

    /// An L of pixels: its concave corner turns right, its five others left.
    #[test]
    fn corners_are_where_the_outline_turns() {
        let (w, h) = (60usize, 60usize);
        let mask: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                (10..50).contains(&x) && (10..50).contains(&y) && !(x >= 30 && y < 30)
            })
            .collect();
        let up = upright(&trace(&mask, w, h), 0.4);
        let step = 0.005;
        let outline = resample(&up, step);
        let t = turning(&outline, step);
        let c = corners(&t, step);
        assert_eq!(c.len(), 6, "{c:?}");
        assert_eq!(c.iter().filter(|&&i| t[i] < 0.0).count(), 1);
    }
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

/// The most pixels a photo may have (a 4000 × 3000 camera picture).
const MAX_PIXELS: usize = 12_000_000;

/// An 8-bit RGB picture.
struct Picture {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

fn decode(bytes: &[u8], which: &'static str) -> Result<Picture, PhotoError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| PhotoError::Decode(which, e.to_string()))?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    if w * h > MAX_PIXELS {
        return Err(PhotoError::Decode(
            which,
            format!("{w}×{h} pixels is more than needed: scale it to 12 megapixels or fewer"),
        ));
    }
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| PhotoError::Decode(which, e.to_string()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    if w < 16 || h < 16 {
        return Err(PhotoError::Decode(
            which,
            format!("{w}×{h} pixels is too small"),
        ));
    }
    let rgb = (0..w * h)
        .map(|i| {
            let p = &buf[i * channels..(i + 1) * channels];
            match channels {
                1 | 2 => [p[0]; 3],
                _ => [p[0], p[1], p[2]],
            }
        })
        .collect();
    Ok(Picture {
        width: w,
        height: h,
        rgb,
    })
}

/// The garment's pixels: those far in colour from the background (the median of the picture's
/// border), the largest 4-connected piece of them, its holes filled.
fn garment_mask(pic: &Picture, which: &'static str) -> Result<Vec<bool>, PhotoError> {
    let (w, h) = (pic.width, pic.height);
    let mut border: Vec<[u8; 3]> = Vec::new();
    for x in 0..w {
        border.push(pic.rgb[x]);
        border.push(pic.rgb[(h - 1) * w + x]);
    }
    for y in 0..h {
        border.push(pic.rgb[y * w]);
        border.push(pic.rgb[y * w + w - 1]);
    }
    let median = |k: usize| {
        let mut v: Vec<u8> = border.iter().map(|c| c[k]).collect();
        v.sort_unstable();
        v[v.len() / 2] as f64
    };
    let bg = [median(0), median(1), median(2)];
    let dist = |c: &[u8; 3]| {
        ((c[0] as f64 - bg[0]).powi(2)
            + (c[1] as f64 - bg[1]).powi(2)
            + (c[2] as f64 - bg[2]).powi(2))
        .sqrt()
    };
    // The threshold: well above the background's own spread (its median, so garment pixels on
    // the border, refused below, cannot raise it).
    let mut spread: Vec<f64> = border.iter().map(dist).collect();
    spread.sort_by(f64::total_cmp);
    let threshold = (4.0 * spread[spread.len() / 2]).max(40.0);
    let fg: Vec<bool> = pic.rgb.iter().map(|c| dist(c) > threshold).collect();
    // The largest piece.
    let mut label = vec![u32::MAX; w * h];
    let (mut best, mut best_size) = (u32::MAX, 0usize);
    let mut stack = Vec::new();
    let mut next = 0u32;
    for start in 0..w * h {
        if !fg[start] || label[start] != u32::MAX {
            continue;
        }
        let mut size = 0;
        label[start] = next;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if fg[j] && label[j] == u32::MAX {
                    label[j] = next;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        if size > best_size {
            (best, best_size) = (next, size);
        }
        next += 1;
    }
    if best_size < (w * h) / 100 {
        return Err(PhotoError::NoGarment(which));
    }
    let piece: Vec<bool> = label.iter().map(|&l| l == best).collect();
    // Holes: what the background does not reach from the border.
    let mut outside = vec![false; w * h];
    let mut stack: Vec<usize> = Vec::new();
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        if (x == 0 || y == 0 || x + 1 == w || y + 1 == h) && !piece[i] {
            outside[i] = true;
            stack.push(i);
        }
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i % w, i / w);
        for (ok, j) in [
            (x > 0, i.wrapping_sub(1)),
            (x + 1 < w, i + 1),
            (y > 0, i.wrapping_sub(w)),
            (y + 1 < h, i + w),
        ] {
            if ok && !piece[j] && !outside[j] {
                outside[j] = true;
                stack.push(j);
            }
        }
    }
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        if piece[i] && (x == 0 || y == 0 || x + 1 == w || y + 1 == h) {
            return Err(PhotoError::Cropped(which));
        }
    }
    Ok(outside.iter().map(|&o| !o).collect())
}

/// The mask's outer outline as a closed polygon through the pixel corners where the mask meets
/// the outside (counter-clockwise with y up), one point per pixel edge.
fn trace(mask: &[bool], w: usize, h: usize) -> Vec<DVec2> {
    let at = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && (x as usize) < w
            && (y as usize) < h
            && mask[y as usize * w + x as usize]
    };
    // Start: the top-left pixel of the mask; walk its outline with the mask on the left, over
    // pixel corners (x, y) in picture coordinates (y down).
    let first = mask.iter().position(|&m| m).unwrap_or(0);
    let (sx, sy) = ((first % w) as i64, (first / w) as i64);
    // Directions: 0 right, 1 down, 2 left, 3 up (picture coordinates).
    let step = [(1i64, 0i64), (0, 1), (-1, 0), (0, -1)];
    let (mut x, mut y, mut d) = (sx, sy, 0usize);
    let mut out = Vec::new();
    // Walking along the top edge of the first pixel, rightwards: the mask is below (on the
    // right of the direction in picture coordinates).
    loop {
        out.push(DVec2::new(x as f64, y as f64));
        let (dx, dy) = step[d];
        x += dx;
        y += dy;
        // At corner (x, y): the pixels ahead-left and ahead-right of the direction d.
        let ahead = |d: usize| -> (bool, bool) {
            // For a direction, the two pixels in front of corner (x, y).
            match d {
                0 => (at(x, y - 1), at(x, y)),
                1 => (at(x, y), at(x - 1, y)),
                2 => (at(x - 1, y), at(x - 1, y - 1)),
                _ => (at(x - 1, y - 1), at(x, y - 1)),
            }
        };
        let (left, right) = ahead(d);
        d = if left {
            (d + 3) % 4
        } else if right {
            d
        } else {
            (d + 1) % 4
        };
        if (x, y) == (sx, sy) && d == 0 {
            break;
        }
        if out.len() > 4 * (w + 1) * (h + 1) {
            break;
        }
    }
    out
}

/// `poly` resampled closed every `step` of its length (at least 8 points).
fn resample(poly: &[DVec2], step: f64) -> Vec<DVec2> {
    let mut ring = poly.to_vec();
    ring.extend(poly.first());
    let total: f64 = ring.windows(2).map(|w| w[0].distance(w[1])).sum();
    let m = ((total / step).round() as usize).max(8);
    let mut out = resample_polyline(&ring, m);
    out.pop();
    out
}

/// The outline turned upright (by its hull's minimum-area box among turns under
/// `UPRIGHT_DEGREES`), flipped to
/// y up, scaled so it is `length` tall, its hem at y = 0 and centred on x = 0; counter-clockwise.
fn upright(poly: &[DVec2], length: f64) -> Vec<DVec2> {
    let hull = convex_hull(poly);
    // The hull's edge directions within `UPRIGHT_DEGREES` of the picture's axes: the one whose
    // box is smallest gives the turn (a photo taken roughly upright, as the seed asks; a
    // garment's own slants, a sleeve held at 45°, are not taken for a turned photo).
    let q = std::f64::consts::FRAC_PI_2;
    let mut best = (f64::INFINITY, 0.0f64);
    for i in 0..hull.len() {
        let e = hull[(i + 1) % hull.len()] - hull[i];
        let mut a = e.y.atan2(e.x) % q;
        if a > q / 2.0 {
            a -= q;
        } else if a <= -q / 2.0 {
            a += q;
        }
        if a.abs() > UPRIGHT_DEGREES.to_radians() {
            continue;
        }
        let (c, s) = (a.cos(), a.sin());
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in &hull {
            let q = DVec2::new(c * p.x + s * p.y, -s * p.x + c * p.y);
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let area = (hi - lo).x * (hi - lo).y;
        if area < best.0 {
            best = (area, a);
        }
    }
    let a = best.1;
    let (c, s) = (a.cos(), a.sin());
    // Picture y is down: flip it.
    let pts: Vec<DVec2> = poly
        .iter()
        .map(|p| DVec2::new(c * p.x + s * p.y, -(-s * p.x + c * p.y)))
        .collect();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in &pts {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let k = length / (hi.y - lo.y).max(1e-9);
    let mid = 0.5 * (lo.x + hi.x);
    let mut out: Vec<DVec2> = pts
        .iter()
        .map(|p| DVec2::new((p.x - mid) * k, (p.y - lo.y) * k))
        .collect();
    if crate::geom::slice::polygon_area(&out) < 0.0 {
        out.reverse();
    }
    out
}

/// Each point's turning (radians, signed: left positive) over ±`TURN_SPAN` of outline.
fn turning(poly: &[DVec2], step: f64) -> Vec<f64> {
    let n = poly.len();
    let k = ((TURN_SPAN / step).round() as usize).clamp(1, n / 4);
    (0..n)
        .map(|i| {
            let (a, b, c) = (poly[(i + n - k) % n], poly[i], poly[(i + k) % n]);
            let (u, v) = (b - a, c - b);
            u.perp_dot(v).atan2(u.dot(v))
        })
        .collect()
}

/// Key points: local extremes of |turning| over `CORNER_DEGREES`, one per ±`TURN_SPAN`.
fn corners(turn: &[f64], step: f64) -> Vec<usize> {
    let n = turn.len();
    let k = ((TURN_SPAN / step).round() as usize).clamp(1, n / 4);
    let limit = CORNER_DEGREES.to_radians();
    (0..n)
        .filter(|&i| {
            let t = turn[i].abs();
            t >= limit
                && (1..=k).all(|j| {
                    let (a, b) = (turn[(i + j) % n].abs(), turn[(i + n - j) % n].abs());
                    t > a && t >= b
                })
        })
        .collect()
}

/// Front and back key points paired by the seed's Eq. 2: λ1 |ΔC| + λ2 |Δl| + D, where C is the
/// turning, l the lengths to the previous and next key point and D the distance, both outlines in
/// one frame (the back's mirrored to be seen from the front); mutual best pairs within 8 cm,
/// kept in the same cyclic order.
fn match_corners(
    front: &[DVec2],
    fc: &[usize],
    ft: &[f64],
    back: &[DVec2],
    bc: &[usize],
    bt: &[f64],
) -> Vec<(usize, usize)> {
    // Outline lengths from each key point to the one before and the one after.
    let arc = |o: &[DVec2], c: &[usize], i: usize| {
        let m = c.len();
        let len = |a: usize, b: usize| -> f64 {
            section(o, a, b)
                .windows(2)
                .map(|w| w[0].distance(w[1]))
                .sum()
        };
        (len(c[(i + m - 1) % m], c[i]), len(c[i], c[(i + 1) % m]))
    };
    let cost = |i: usize, j: usize| {
        let (fp, fnx) = arc(front, fc, i);
        let (bp, bnx) = arc(back, bc, j);
        0.5 * (ft[i] - bt[j]).abs()
            + 0.5 * ((fp - bp).abs() + (fnx - bnx).abs())
            + front[fc[i]].distance(back[bc[j]])
    };
    let best_back = |i: usize| (0..bc.len()).min_by(|&a, &b| cost(i, a).total_cmp(&cost(i, b)));
    let best_front = |j: usize| (0..fc.len()).min_by(|&a, &b| cost(a, j).total_cmp(&cost(b, j)));
    let mut pairs: Vec<(usize, usize)> = (0..fc.len())
        .filter_map(|i| {
            let j = best_back(i)?;
            (best_front(j)? == i && front[fc[i]].distance(back[bc[j]]) < 0.08).then_some((i, j))
        })
        .collect();
    // Keep the pairs whose back key points run in the front's order (drop those that cross):
    // the most that do, counting from each pair in turn.
    pairs.sort_unstable();
    let m = bc.len();
    let kept = |start: usize| -> Vec<(usize, usize)> {
        let first = pairs[start].1;
        let mut last = 0usize;
        let mut out = Vec::new();
        for k in 0..pairs.len() {
            let (i, j) = pairs[(start + k) % pairs.len()];
            let at = (j + m - first) % m;
            if out.is_empty() || at > last {
                last = at;
                out.push((i, j));
            }
        }
        out.sort_unstable();
        out
    };
    let pairs = (0..pairs.len())
        .map(kept)
        .max_by_key(|p| p.len())
        .unwrap_or_default();
    pairs.into_iter().map(|(i, j)| (fc[i], bc[j])).collect()
}

/// The outline's points from key point `a` to `b` (cyclic, both included).
fn section(poly: &[DVec2], a: usize, b: usize) -> Vec<DVec2> {
    let n = poly.len();
    let len = (b + n - a) % n;
    (0..=len).map(|k| poly[(a + k) % n]).collect()
}

/// Which of the outline's pieces (front, back) are borders: the neck and the hem (they cross
/// the middle: a sewn piece never does, the sides and sleeves lie off it) and on each side the
/// cuff (of the pieces off the middle, the one lying farthest out: greatest mean |x|).
fn borders(pieces: &[(Vec<DVec2>, Vec<DVec2>)]) -> Vec<bool> {
    let crosses = |p: &[DVec2]| p.windows(2).any(|w| (w[0].x <= 0.0) != (w[1].x <= 0.0));
    let mut out: Vec<bool> = pieces
        .iter()
        .map(|(f, b)| crosses(f) || crosses(b))
        .collect();
    let mean_x = |(f, b): &(Vec<DVec2>, Vec<DVec2>)| {
        (f.iter().chain(b).map(|q| q.x).sum::<f64>()) / (f.len() + b.len()) as f64
    };
    for side in [1.0f64, -1.0] {
        let far = (0..pieces.len())
            .filter(|&k| !out[k])
            .max_by(|&a, &b| (mean_x(&pieces[a]) * side).total_cmp(&(mean_x(&pieces[b]) * side)));
        if let Some(k) = far {
            out[k] = true;
        }
    }
    out
}

/// A closed polygon's points `boundary` (in order) and points inside on a grid of `spacing`,
/// triangulated with the outline kept (constrained Delaunay), faces outside dropped.
fn mesh_panel(boundary: &[DVec2], spacing: f64) -> (Vec<DVec2>, Vec<[u32; 3]>) {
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
    let Ok(cdt) = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(vertices, edges)
    else {
        return (pts, Vec::new());
    };
    let mut tris = Vec::new();
    for f in cdt.inner_faces() {
        let v = f.vertices().map(|v| v.fix().index() as u32);
        let c = v.iter().fold(DVec2::ZERO, |s, &i| s + pts[i as usize]) / 3.0;
        if point_in_polygon(boundary, c) {
            tris.push(v);
        }
    }
    (pts, tris)
}

/// The distance from `q` to the nearest of the segments `lines`.
fn distance_to(lines: &[[DVec2; 2]], q: DVec2) -> f64 {
    lines
        .iter()
        .map(|[a, b]| {
            let d = *b - *a;
            let t = ((q - *a).dot(d) / d.length_squared().max(1e-18)).clamp(0.0, 1.0);
            q.distance(*a + d * t)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The garment's median colour in a picture, over its mask.
fn colours_of(pic: &Picture, mask: &[bool]) -> Vec<[u8; 3]> {
    pic.rgb
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(c, _)| *c)
        .step_by(7)
        .collect()
}

/// One photo's panel outline: traced, upright, resampled every `spacing` between its key points
/// (found on a 5 mm resampling, so they are points of the outline), with each key point's
/// place in it and turning.
struct Panel {
    outline: Vec<DVec2>,
    corners: Vec<usize>,
    turn: Vec<f64>,
}

/// How far from upright (degrees) a photo may be turned and still be set upright.
pub const UPRIGHT_DEGREES: f64 = 10.0;

/// The resampling on which key points are found (m).
const FINE: f64 = 0.005;

fn panel(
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
        let (pts, mut tris) = mesh_panel(rim, step);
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
            name: if side > 0.0 { "front" } else { "back" }.to_string(),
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

/// Vertices at exactly the same place made one (the two panels' shared silhouette points).
fn weld_exact(mesh: TriMesh) -> TriMesh {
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
fn lower_sleeves(mesh: &mut TriMesh, panel: &Panel, p: &PhotoParams) {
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
