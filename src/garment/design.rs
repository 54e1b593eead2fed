//! Garment design by sketching on the body (seed 004, Geng et al.): style lines drawn over a
//! body seen from the front, the back or a side are put onto its surface, joined into closed
//! loops, smoothed, and the body's surface between the loops, eased out from the skin, becomes a
//! garment piece.
//!
//! Choices the seed leaves open, made here: each stroke is resampled every `DesignParams::sample`
//! (the seed's 10 px) and each sample cast onto the body along the view (a ray; the seed's
//! octree distance field and adaptive point search serve the same end); a sample drawn past the
//! body's outline takes the body's point nearest its line of sight, so a stroke may run off the
//! silhouette and meet the one drawn from the other side. Strokes whose ends lie within
//! `DesignParams::join` chain into loops, each smoothed by a uniform cubic B-spline (the
//! samples as control points, evaluated at the knots: each point to (p₋ + 4p + p₊) / 6, twice)
//! and put back on the surface; the body is cut along every loop
//! (`geom::cut::cut_along_polyline`) and the piece is the part holding the point the designer
//! picks, each vertex moved out along the skin's normal by the ease (the seed's offset).

use crate::geom::bvh::Bvh;
use crate::geom::mesh::TriMesh;
use glam::{Vec2, Vec3};

/// Where a stroke was drawn from: the view along which its points are cast onto the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From +z (the body faces +z): a stroke's (u, v) is (x, y).
    Front,
    /// From −z: (u, v) is (−x, y), as seen from behind.
    Back,
    /// From +x, the body's left side: (u, v) is (−z, y).
    Left,
    /// From −x: (u, v) is (z, y).
    Right,
}

impl View {
    pub fn parse(s: &str) -> Option<View> {
        match s {
            "front" => Some(View::Front),
            "back" => Some(View::Back),
            "left" => Some(View::Left),
            "right" => Some(View::Right),
            _ => None,
        }
    }

    /// The point (u, v) of the view plane at depth `d` towards the viewer, and the way the view
    /// looks (into the body).
    fn ray(self, q: Vec2, d: f32) -> (Vec3, Vec3) {
        match self {
            View::Front => (Vec3::new(q.x, q.y, d), Vec3::NEG_Z),
            View::Back => (Vec3::new(-q.x, q.y, -d), Vec3::Z),
            View::Left => (Vec3::new(d, q.y, -q.x), Vec3::NEG_X),
            View::Right => (Vec3::new(-d, q.y, q.x), Vec3::X),
        }
    }
}

/// One stroke as drawn: view-plane points (m).
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    pub view: View,
    pub points: Vec<Vec2>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignParams {
    /// How far the piece stands off the skin (m).
    pub ease: f32,
    /// Stroke resampling (m).
    pub sample: f32,
    /// Stroke ends this near each other (m) are joined.
    pub join: f32,
}

impl Default for DesignParams {
    fn default() -> Self {
        DesignParams {
            ease: 0.015,
            sample: 0.01,
            join: 0.04,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DesignError {
    #[error("stroke {0} has {1} points; a style line needs at least two")]
    Short(usize, usize),
    #[error("stroke {0}'s point {1} is not a number")]
    NotFinite(usize, usize),
    #[error(
        "stroke {0} is {1:.0} m long; style lines are drawn on a body, in metres (at most {MAX_STROKE_M} m)"
    )]
    TooLong(usize, f32),
    #[error(
        "the style lines do not close: an end of stroke {0} is {1:.0} mm from any other; draw each loop round the body until it meets itself"
    )]
    Open(usize, f32),
    #[error("the body could not be cut along loop {0}: {1}")]
    Cut(usize, String),
    #[error(
        "the loops leave no piece round the point chosen ({0:.0} mm from the body); choose a point on the body between the lines"
    )]
    Region(f32),
    #[error("the body has no faces")]
    Empty,
}

/// The longest style line (m): a line round a body several times over, where a longer one is
/// a file's mistake (a line of kilometres would be sampled every centimetre).
pub const MAX_STROKE_M: f32 = 50.0;

/// Strokes from JSON: `[{"view": "front", "points": [[u, v], …]}, …]` (metres; the view's
/// axes as [`View`] says). What is wrong is said in words, naming the stroke.
pub fn strokes_from_json(text: &str) -> Result<Vec<Stroke>, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    let list = v.as_array().ok_or("expected a list of strokes")?;
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            let view = s["view"].as_str().and_then(View::parse).ok_or_else(|| {
                format!("stroke {i}: \"view\" must be front, back, left or right")
            })?;
            let points = s["points"]
                .as_array()
                .ok_or_else(|| format!("stroke {i}: \"points\" must be a list of [u, v]"))?
                .iter()
                .map(|p| match (p[0].as_f64(), p[1].as_f64()) {
                    (Some(u), Some(v)) if (u as f32).is_finite() && (v as f32).is_finite() => {
                        Ok(Vec2::new(u as f32, v as f32))
                    }
                    _ => Err(format!("stroke {i}: every point is [u, v] in metres")),
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Stroke { view, points })
        })
        .collect()
}

/// A designed piece: the loops it was cut along and the piece itself (eased off the skin).
#[derive(Clone, Debug)]
pub struct Designed {
    pub loops: Vec<Vec<Vec3>>,
    pub piece: TriMesh,
}

/// A polyline resampled every `step` or a little less (ends kept).
fn resample(points: &[Vec2], step: f32) -> Vec<Vec2> {
    let line: Vec<glam::DVec2> = points.iter().map(|p| p.as_dvec2()).collect();
    let total: f64 = line.windows(2).map(|w| w[0].distance(w[1])).sum();
    let n = ((total / step as f64).ceil() as usize).max(1);
    crate::geom::slice::resample_polyline(&line, n)
        .into_iter()
        .map(|p| p.as_vec2())
        .collect()
}

/// The stroke's samples on the body: each cast along the view; past the outline, the body's
/// point nearest the line of sight (approximated by its point nearest the sight line's point at
/// the body's middle depth).
fn cast(body: &TriMesh, bvh: &Bvh, s: &Stroke, step: f32) -> Vec<Vec3> {
    let bb = body.bounding_box();
    let reach = bb.size().length() + 1.0;
    let centre = bb.center();
    resample(&s.points, step)
        .into_iter()
        .map(|q| {
            let (origin, dir) = s.view.ray(q, reach);
            match crate::geom::ray::first_hit(body, origin, dir) {
                Some((_, _, p)) => p,
                None => {
                    // The sight line's point level with the body's centre.
                    let t = (centre - origin).dot(dir);
                    let on_line = origin + dir * t;
                    bvh.closest(on_line).map_or(on_line, |c| c.0)
                }
            }
        })
        .collect()
}

/// A closed loop's B-spline smoothing (twice, all round), each point then put back on the body.
fn smooth(bvh: &Bvh, ring: &[Vec3]) -> Vec<Vec3> {
    let n = ring.len();
    let mut p = ring.to_vec();
    for _ in 0..2 {
        let q = p.clone();
        for i in 0..n {
            p[i] = (q[(i + n - 1) % n] + 4.0 * q[i] + q[(i + 1) % n]) / 6.0;
        }
    }
    p.into_iter()
        .map(|x| bvh.closest(x).map_or(x, |c| c.0))
        .collect()
}

/// Chains lines whose ends meet (within `join`) into closed loops: each loop follows one line to
/// its end, then the line whose nearer end is there (reversed when that is its end), until it
/// comes back to where it started.
fn loops(mut lines: Vec<Vec<Vec3>>, join: f32) -> Result<Vec<Vec<Vec3>>, DesignError> {
    let mut out = Vec::new();
    let mut index: Vec<usize> = (0..lines.len()).collect();
    while !lines.is_empty() {
        let first = lines.remove(0);
        let first_index = index.remove(0);
        let start = first[0];
        let mut ring = first;
        loop {
            let end = *ring.last().expect("lines have points");
            if ring.len() > 2 && end.distance(start) < join {
                break;
            }
            // The line with an end nearest this one.
            let best = lines
                .iter()
                .enumerate()
                .map(|(k, l)| {
                    let (d0, d1) = (l[0].distance(end), l[l.len() - 1].distance(end));
                    (d0.min(d1), k, d1 < d0)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match best {
                Some((d, k, reverse)) if d < join => {
                    let mut next = lines.remove(k);
                    index.remove(k);
                    if reverse {
                        next.reverse();
                    }
                    ring.extend(next);
                }
                _ => {
                    // How far the nearest end (another line's, or this loop's start) lies.
                    let gap = best.map_or(f32::INFINITY, |b| b.0).min(end.distance(start));
                    return Err(DesignError::Open(first_index, gap * 1000.0));
                }
            }
        }
        // Points where two lines meet, and the loop's end on its start, kept once.
        ring.dedup_by(|b, a| a.distance(*b) < 1e-3);
        if ring.len() > 1 && ring[ring.len() - 1].distance(ring[0]) < join {
            ring.pop();
        }
        out.push(ring);
    }
    Ok(out)
}

/// Designs a piece on `body` from `strokes`: the loops they close, the body cut along each, the
/// part holding the body's point nearest `inside` eased out by `DesignParams::ease`.
pub fn design(
    body: &TriMesh,
    strokes: &[Stroke],
    inside: Vec3,
    p: &DesignParams,
) -> Result<Designed, DesignError> {
    if body.triangles.is_empty() {
        return Err(DesignError::Empty);
    }
    for (i, s) in strokes.iter().enumerate() {
        if s.points.len() < 2 {
            return Err(DesignError::Short(i, s.points.len()));
        }
        if let Some(k) = s.points.iter().position(|q| !q.is_finite()) {
            return Err(DesignError::NotFinite(i, k));
        }
        let length: f32 = s.points.windows(2).map(|w| w[0].distance(w[1])).sum();
        if !length.is_finite() || length > MAX_STROKE_M {
            return Err(DesignError::TooLong(i, length));
        }
    }
    let bvh = Bvh::new(body);
    let lines: Vec<Vec<Vec3>> = strokes
        .iter()
        .map(|s| cast(body, &bvh, s, p.sample))
        .collect();
    let rings: Vec<Vec<Vec3>> = loops(lines, p.join)?
        .into_iter()
        .map(|l| smooth(&bvh, &l))
        .collect();
    // Cut along every loop, one after the other; then the piece round the chosen point.
    let mut cut = body.clone();
    for (i, ring) in rings.iter().enumerate() {
        let (m, _) = crate::geom::cut::cut_along_polyline(&cut, ring, true, 0.0)
            .map_err(|e| DesignError::Cut(i, e.to_string()))?;
        cut = m;
    }
    let pick = Bvh::new(&cut);
    let Some((_, face, d)) = pick.closest(inside) else {
        return Err(DesignError::Empty);
    };
    let component = cut
        .connected_components()
        .into_iter()
        .find(|c| c.contains(&face))
        .ok_or(DesignError::Region(d * 1000.0))?;
    let mut piece = cut.submesh(&component);
    // A piece that is the whole body (the loops did not part it) is no piece.
    if piece.triangles.len() == cut.triangles.len() {
        return Err(DesignError::Region(d * 1000.0));
    }
    let normals = piece.compute_vertex_normals();
    for (q, n) in piece.positions.iter_mut().zip(normals) {
        *q += n * p.ease;
    }
    piece.normals = None;
    piece.groups.clear();
    Ok(Designed {
        loops: rings,
        piece,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strokes_end_to_end_close_into_one_loop_either_way_round() {
        let a = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        // Drawn the other way: from the first line's start to its end.
        let b = vec![Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
        let l = loops(vec![a, b], 0.01).unwrap();
        assert_eq!(l.len(), 1);
        // (0, X, (1, 1), Y): the meeting points once each.
        assert_eq!(l[0].len(), 4);
        let far = vec![Vec3::new(5.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 0.0)];
        match loops(vec![far], 0.01) {
            Err(DesignError::Open(0, _)) => {}
            r => panic!("{r:?}"),
        }
    }
}
