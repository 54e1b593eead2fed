//! The garment's outline: traced from its mask, resampled, stood upright, its corners found by turning, and the front's and back's corners paired.

use super::*;

/// The mask's outer outline as a closed polygon through the pixel corners where the mask meets
/// the outside (counter-clockwise with y up), one point per pixel edge.
pub(super) fn trace(mask: &[bool], w: usize, h: usize) -> Vec<DVec2> {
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
pub(super) fn resample(poly: &[DVec2], step: f64) -> Vec<DVec2> {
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
pub(super) fn upright(poly: &[DVec2], length: f64) -> Vec<DVec2> {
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
pub(super) fn turning(poly: &[DVec2], step: f64) -> Vec<f64> {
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
pub(super) fn corners(turn: &[f64], step: f64) -> Vec<usize> {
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
pub(super) fn match_corners(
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
pub(super) fn section(poly: &[DVec2], a: usize, b: usize) -> Vec<DVec2> {
    let n = poly.len();
    let len = (b + n - a) % n;
    (0..=len).map(|k| poly[(a + k) % n]).collect()
}

/// Which of the outline's pieces (front, back) are borders: the neck and the hem (they cross
/// the middle: a sewn piece never does, the sides and sleeves lie off it) and on each side the
/// cuff (of the pieces off the middle, the one lying farthest out: greatest mean |x|).
pub(super) fn borders(pieces: &[(Vec<DVec2>, Vec<DVec2>)]) -> Vec<bool> {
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
