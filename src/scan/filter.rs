//! Filtering depth frames. The bilateral filter (seed 002 §3: σ_r = σ_t = 4) smooths depth
//! noise without blurring across silhouettes: each pixel becomes the average of its neighbours
//! in a disc of radius `radius`, weighted by exp(−r²/2σ_s²)·exp(−Δz²/2σ_d²). Pixels without a
//! measurement (0) stay empty and lend no weight, so holes do not drag depth towards zero.

use super::depth::DepthFrame;

#[derive(Clone, Copy, Debug)]
pub struct Bilateral {
    /// Window radius in pixels (OpenCV's d = 2·radius + 1).
    pub radius: i32,
    /// Spatial σ in pixels.
    pub sigma_space: f64,
    /// Depth σ in the frame's raw units (millimetres for a PrimeSense).
    pub sigma_depth: f64,
}

impl Default for Bilateral {
    fn default() -> Self {
        Bilateral {
            radius: 4,
            sigma_space: 4.0,
            sigma_depth: 4.0,
        }
    }
}

/// The filtered depth as floating-point raw units (0 where there was no measurement).
pub fn bilateral(frame: &DepthFrame, p: &Bilateral) -> Vec<f32> {
    let (w, h) = (frame.width as i32, frame.height as i32);
    let r = p.radius.max(0);
    // The disc's offsets with their spatial weights.
    let mut taps: Vec<(i32, i32, f32)> = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            let d2 = (dx * dx + dy * dy) as f64;
            if d2 <= (r * r) as f64 {
                taps.push((
                    dx,
                    dy,
                    (-d2 / (2.0 * p.sigma_space * p.sigma_space)).exp() as f32,
                ));
            }
        }
    }
    // Depth weights by raw difference, tabulated; differences beyond 6σ weigh nothing: every
    // larger difference is clamped to the table's last entry, 0. An empty neighbour (0) differs
    // from any real depth by more than that, so it lends nothing without a test of its own.
    let cut = (6.0 * p.sigma_depth).ceil() as usize;
    let mut range: Vec<f32> = (0..=cut)
        .map(|d| (-((d * d) as f64) / (2.0 * p.sigma_depth * p.sigma_depth)).exp() as f32)
        .collect();
    range.push(0.0);
    let last = cut as u32 + 1;
    let src = &frame.depth;
    // For pixels far enough from the border, the disc as runs along its rows: each run a
    // contiguous slice of the image walked beside its spatial weights.
    let runs: Vec<(isize, Vec<f32>)> = (-r..=r)
        .map(|dy| {
            let row: Vec<&(i32, i32, f32)> = taps.iter().filter(|t| t.1 == dy).collect();
            (
                (dy * w + row[0].0) as isize,
                row.iter().map(|t| t.2).collect(),
            )
        })
        .collect();
    let rows: Vec<i32> = (0..h).collect();
    // Rows are independent: shared among the cores (a thread for every 32 rows or more: a
    // row is some thirty thousand taps), joined in order.
    crate::par::map_chunks_of(&rows, 32, |chunk| {
        let mut out = vec![0.0f32; chunk.len() * w as usize];
        for (k, &y) in chunk.iter().enumerate() {
            for x in 0..w {
                let at = (y * w + x) as usize;
                let c = src[at];
                if c == 0 {
                    continue;
                }
                let (mut sum, mut norm) = (0.0f32, 0.0f32);
                let interior = x >= r && y >= r && x < w - r && y < h - r;
                if interior && c as u32 > last {
                    // A difference past the table weighs nothing; an empty neighbour (0)
                    // differs from this depth by more than that.
                    for (off, ws) in &runs {
                        let start = (at as isize + off) as usize;
                        for (&n, &ws) in src[start..start + ws.len()].iter().zip(ws) {
                            let d = (n as i32 - c as i32).unsigned_abs() as usize;
                            let wgt = ws * range.get(d).copied().unwrap_or(0.0);
                            sum += wgt * n as f32;
                            norm += wgt;
                        }
                    }
                } else {
                    for &(dx, dy, ws) in &taps {
                        let (xx, yy) = (x + dx, y + dy);
                        if xx < 0 || yy < 0 || xx >= w || yy >= h {
                            continue;
                        }
                        let n = src[(yy * w + xx) as usize];
                        if n == 0 {
                            continue;
                        }
                        let d = (n as i32 - c as i32).unsigned_abs().min(last);
                        let wgt = ws * range[d as usize];
                        sum += wgt * n as f32;
                        norm += wgt;
                    }
                }
                out[k * w as usize + x as usize] = sum / norm;
            }
        }
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::depth::Intrinsics;

    fn frame(depth: Vec<u16>, w: u32, h: u32) -> DepthFrame {
        DepthFrame {
            width: w,
            height: h,
            depth,
            scale: 1000.0,
            intrinsics: Intrinsics {
                width: w,
                height: h,
                ..Intrinsics::PRIMESENSE
            },
            timestamp: 0.0,
            table_angle_deg: None,
        }
    }

    /// A step of 100 mm (an object's silhouette against the wall) survives exactly; a flat
    /// field is unchanged; holes stay holes and do not pull neighbours down.
    #[test]
    fn edges_survive_and_holes_stay_holes() {
        let (w, h) = (40u32, 30u32);
        let mut d: Vec<u16> = (0..w * h)
            .map(|i| if i % w < 20 { 1500 } else { 1600 })
            .collect();
        d[(15 * w + 5) as usize] = 0;
        let f = bilateral(&frame(d.clone(), w, h), &Bilateral::default());
        for (i, (&a, &b)) in d.iter().zip(&f).enumerate() {
            if a == 0 {
                assert_eq!(b, 0.0, "a hole at {i} stays empty");
            } else {
                assert!((a as f32 - b).abs() < 1e-3, "pixel {i}: {a} → {b}");
            }
        }
    }

    /// Noise of ±2 mm on a flat surface is smoothed: the spread drops several-fold.
    #[test]
    fn noise_on_a_flat_surface_is_smoothed() {
        let (w, h) = (64u32, 48u32);
        let mut s = 7u64;
        let d: Vec<u16> = (0..w * h)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                1500 + (s % 5) as u16 - 2
            })
            .collect();
        let f = bilateral(&frame(d.clone(), w, h), &Bilateral::default());
        let sd = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
        };
        let before = sd(&d.iter().map(|&x| x as f64).collect::<Vec<_>>());
        let after = sd(&f.iter().map(|&x| x as f64).collect::<Vec<_>>());
        assert!(after < before / 3.0, "{before} → {after}");
    }
}
