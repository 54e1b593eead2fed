//! Filtering depth frames. The bilateral filter (seed 002 §3: σ_r = σ_t = 4) smooths depth
//! noise without blurring across silhouettes: each pixel becomes the average of its neighbours
//! in a disc of radius `radius`, weighted by exp(−r²/2σ_s²)·exp(−Δz²/2σ_d²). Pixels without a
//! measurement (0) stay empty and lend no weight, so holes do not drag depth towards zero.
//! The image's interior is filtered sixteen or eight pixels at a time where the processor has
//! AVX-512 or AVX2 (its private `vector` module), with the same bits as the pixel-by-pixel loop.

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
    bilateral_with(frame, p, vector::Kernel::detect())
}

/// [`bilateral`] with the given kernel for the image's interior (each gives the same bits).
fn bilateral_with(frame: &DepthFrame, p: &Bilateral, kernel: vector::Kernel) -> Vec<f32> {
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
    let pixel = |x: i32, y: i32| -> f32 {
        let at = (y * w + x) as usize;
        let c = src[at];
        if c == 0 {
            return 0.0;
        }
        let (mut sum, mut norm) = (0.0f32, 0.0f32);
        let interior = x >= r && y >= r && x < w - r && y < h - r;
        if interior && c as u32 > last {
            // A difference past the table weighs nothing; an empty neighbour (0) differs from
            // this depth by more than that.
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
        sum / norm
    };
    let rows: Vec<i32> = (0..h).collect();
    // Rows are independent: shared among the cores (a thread for every 32 rows or more: a
    // row is some thirty thousand taps), joined in order.
    crate::par::map_chunks_of(&rows, 32, |chunk| {
        let mut out = vec![0.0f32; chunk.len() * w as usize];
        for (k, &y) in chunk.iter().enumerate() {
            let line = &mut out[k * w as usize..(k + 1) * w as usize];
            // The interior of an interior row several pixels at a time where the processor
            // can (the same sums in the same order), the rest pixel by pixel.
            let (mut x0, mut x1) = (0, 0);
            if y >= r && y < h - r && w > 2 * r {
                let n = kernel.span(
                    src,
                    (y * w + r) as usize,
                    &runs,
                    &range,
                    &mut line[r as usize..(w - r) as usize],
                );
                (x0, x1) = (r, r + n as i32);
            }
            for x in (0..x0).chain(x1..w) {
                line[x as usize] = pixel(x, y);
            }
        }
        out
    })
}

/// The filter's interior several pixels at a time (AVX2: eight, AVX-512: sixteen), chosen at
/// run time by what the processor has. Each lane sums its taps in the scalar loop's order with
/// separate multiplies and adds, so the result is the scalar one bit for bit.
mod vector {
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Kernel {
        Scalar,
        #[cfg(target_arch = "x86_64")]
        Avx2,
        #[cfg(target_arch = "x86_64")]
        Avx512,
    }

    impl Kernel {
        /// The widest kernel this processor runs.
        pub fn detect() -> Kernel {
            Kernel::available().pop().unwrap_or(Kernel::Scalar)
        }

        /// Every kernel this processor runs, narrowest first.
        pub fn available() -> Vec<Kernel> {
            #[allow(unused_mut)]
            let mut k = vec![Kernel::Scalar];
            #[cfg(target_arch = "x86_64")]
            {
                if is_x86_feature_detected!("avx2") {
                    k.push(Kernel::Avx2);
                }
                if is_x86_feature_detected!("avx512f") {
                    k.push(Kernel::Avx512);
                }
            }
            k
        }

        /// Filters `out.len()` interior pixels from `src[at]` on, as many as whole vectors
        /// cover; returns how many it did (the caller does the rest). `range` ends in 0 and
        /// every larger difference takes that last entry.
        #[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
        pub fn span(
            self,
            src: &[u16],
            at: usize,
            runs: &[(isize, Vec<f32>)],
            range: &[f32],
            out: &mut [f32],
        ) -> usize {
            match self {
                Kernel::Scalar => 0,
                // SAFETY: the processor has the features (`available`).
                #[cfg(target_arch = "x86_64")]
                Kernel::Avx2 => unsafe { x86::span_avx2(src, at, runs, range, out) },
                #[cfg(target_arch = "x86_64")]
                Kernel::Avx512 => unsafe { x86::span_avx512(src, at, runs, range, out) },
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    mod x86 {
        use std::arch::x86_64::*;

        /// The starts (within `out`) of the vectors of `lanes` pixels that have a measurement;
        /// the others are written empty here. Most of a frame is often empty (beyond the
        /// camera's range, or cut away by segmentation).
        fn occupied(src: &[u16], at: usize, lanes: usize, out: &mut [f32]) -> Vec<usize> {
            let n = out.len() / lanes * lanes;
            let mut groups = Vec::with_capacity(n / lanes);
            for g in (0..n).step_by(lanes) {
                if src[at + g..at + g + lanes].iter().any(|&c| c != 0) {
                    groups.push(g);
                } else {
                    out[g..g + lanes].fill(0.0);
                }
            }
            groups
        }

        /// Vectors filtered together: each sum's additions wait on the one before, so four
        /// independent pixels' vectors keep the adders busy (each lane's order unchanged).
        const K: usize = 4;

        /// Loads are taken through bounds-checked slices; the only unsafety is the features.
        #[target_feature(enable = "avx2")]
        pub fn span_avx2(
            src: &[u16],
            at: usize,
            runs: &[(isize, Vec<f32>)],
            range: &[f32],
            out: &mut [f32],
        ) -> usize {
            const L: usize = 8;
            let last = _mm256_set1_epi32(range.len() as i32 - 1);
            let zero = _mm256_setzero_si256();
            let load = |i: usize| -> __m256i {
                let s: &[u16; L] = src[i..i + L].try_into().expect("eight depths");
                _mm256_cvtepu16_epi32(unsafe { _mm_loadu_si128(s.as_ptr().cast()) })
            };
            let groups = occupied(src, at, L, out);
            for quad in groups.chunks(K) {
                let g: [usize; K] = std::array::from_fn(|q| quad[q.min(quad.len() - 1)]);
                let c: [__m256i; K] = std::array::from_fn(|q| load(at + g[q]));
                let mut sum = [_mm256_setzero_ps(); K];
                let mut norm = [_mm256_setzero_ps(); K];
                for (off, ws) in runs {
                    let start = (at as isize + off) as usize;
                    for (j, &wsp) in ws.iter().enumerate() {
                        let wsp = _mm256_set1_ps(wsp);
                        for q in 0..K {
                            let nv = load(start + g[q] + j);
                            let d = _mm256_min_epu32(
                                _mm256_abs_epi32(_mm256_sub_epi32(nv, c[q])),
                                last,
                            );
                            // Gathered: as fast here as permuting a table of 32 from
                            // four registers, and a table of any length.
                            // SAFETY: every index is at most range.len() − 1.
                            let rw = unsafe { _mm256_i32gather_ps::<4>(range.as_ptr(), d) };
                            // An empty neighbour lends nothing.
                            let empty = _mm256_castsi256_ps(_mm256_cmpeq_epi32(nv, zero));
                            let wgt = _mm256_andnot_ps(empty, _mm256_mul_ps(wsp, rw));
                            sum[q] =
                                _mm256_add_ps(sum[q], _mm256_mul_ps(wgt, _mm256_cvtepi32_ps(nv)));
                            norm[q] = _mm256_add_ps(norm[q], wgt);
                        }
                    }
                }
                for q in 0..quad.len() {
                    let empty = _mm256_castsi256_ps(_mm256_cmpeq_epi32(c[q], zero));
                    let v = _mm256_andnot_ps(empty, _mm256_div_ps(sum[q], norm[q]));
                    let o: &mut [f32; L] = (&mut out[g[q]..g[q] + L])
                        .try_into()
                        .expect("eight outputs");
                    unsafe { _mm256_storeu_ps(o.as_mut_ptr(), v) };
                }
            }
            out.len() / L * L
        }

        #[target_feature(enable = "avx512f")]
        pub fn span_avx512(
            src: &[u16],
            at: usize,
            runs: &[(isize, Vec<f32>)],
            range: &[f32],
            out: &mut [f32],
        ) -> usize {
            const L: usize = 16;
            let last = _mm512_set1_epi32(range.len() as i32 - 1);
            // A table of up to 32 weights is looked up from two registers by one permute; a
            // longer one is gathered.
            let small = range.len() <= 32;
            let mut t = [0.0f32; 32];
            t[..range.len().min(32)].copy_from_slice(&range[..range.len().min(32)]);
            let (tlo, thi) = unsafe {
                (
                    _mm512_loadu_ps(t.as_ptr()),
                    _mm512_loadu_ps(t[16..].as_ptr()),
                )
            };
            let load = |i: usize| -> __m512i {
                let s: &[u16; L] = src[i..i + L].try_into().expect("sixteen depths");
                _mm512_cvtepu16_epi32(unsafe { _mm256_loadu_si256(s.as_ptr().cast()) })
            };
            let groups = occupied(src, at, L, out);
            for quad in groups.chunks(K) {
                let g: [usize; K] = std::array::from_fn(|q| quad[q.min(quad.len() - 1)]);
                let c: [__m512i; K] = std::array::from_fn(|q| load(at + g[q]));
                let mut sum = [_mm512_setzero_ps(); K];
                let mut norm = [_mm512_setzero_ps(); K];
                for (off, ws) in runs {
                    let start = (at as isize + off) as usize;
                    for (j, &wsp) in ws.iter().enumerate() {
                        let wsp = _mm512_set1_ps(wsp);
                        for q in 0..K {
                            let nv = load(start + g[q] + j);
                            let d = _mm512_min_epu32(
                                _mm512_abs_epi32(_mm512_sub_epi32(nv, c[q])),
                                last,
                            );
                            // An empty neighbour lends nothing.
                            let full = _mm512_test_epi32_mask(nv, nv);
                            let rw = if small {
                                _mm512_maskz_permutex2var_ps(full, tlo, d, thi)
                            } else {
                                // SAFETY: every index is at most range.len() − 1.
                                unsafe {
                                    _mm512_mask_i32gather_ps::<4>(
                                        _mm512_setzero_ps(),
                                        full,
                                        d,
                                        range.as_ptr(),
                                    )
                                }
                            };
                            let wgt = _mm512_mul_ps(wsp, rw);
                            sum[q] =
                                _mm512_add_ps(sum[q], _mm512_mul_ps(wgt, _mm512_cvtepi32_ps(nv)));
                            norm[q] = _mm512_add_ps(norm[q], wgt);
                        }
                    }
                }
                for q in 0..quad.len() {
                    let v =
                        _mm512_maskz_div_ps(_mm512_test_epi32_mask(c[q], c[q]), sum[q], norm[q]);
                    let o: &mut [f32; L] = (&mut out[g[q]..g[q] + L])
                        .try_into()
                        .expect("sixteen outputs");
                    unsafe { _mm512_storeu_ps(o.as_mut_ptr(), v) };
                }
            }
            out.len() / L * L
        }
    }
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
        let mut rng = crate::testing::Xorshift(7);
        let d: Vec<u16> = (0..w * h)
            .map(|_| 1500 + (rng.next_u64() % 5) as u16 - 2)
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

    /// Every kernel this processor has gives the scalar loop's bits: a frame with holes, steps,
    /// depths below the table's reach and a width no vector divides, at a small σ (the table
    /// permuted) and a wide one (gathered).
    #[test]
    fn vector_kernels_give_the_scalar_bits() {
        let (w, h) = (101u32, 37u32);
        let mut rng = crate::testing::Xorshift(11u64);
        let mut rnd = || rng.next_u64();
        let d: Vec<u16> = (0..w * h)
            .map(|i| {
                let v = rnd();
                match v % 23 {
                    0 => 0,
                    1 => (v % 30) as u16,
                    _ => (if i % w < 50 { 1500 } else { 1580 }) + (v % 40) as u16,
                }
            })
            .collect();
        let kernels = vector::Kernel::available();
        eprintln!("kernels here: {kernels:?}");
        let same = |f: &DepthFrame, sigma: f64, what: &str| {
            let p = Bilateral {
                sigma_depth: sigma,
                ..Bilateral::default()
            };
            let want = bilateral_with(f, &p, vector::Kernel::Scalar);
            for &k in &kernels {
                let got = bilateral_with(f, &p, k);
                for (i, (a, b)) in want.iter().zip(&got).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "{what} {k:?} σ {sigma} pixel {i}: {a} vs {b}"
                    );
                }
            }
        };
        let f = frame(d, w, h);
        same(&f, 4.0, "made-up");
        same(&f, 20.0, "made-up");
        // A real Kinect frame (TUM layout: 5000 per metre, so σ = 4 mm is 20 raw units).
        let png = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/depth/open3d_testdata/RGBD/other_formats/TUM_depth.png");
        let bytes = std::fs::read(&png).unwrap_or_else(|e| {
            panic!(
                "REAL DATA MISSING: {} ({e}); it is part of the repository (tests/data)",
                png.display()
            )
        });
        let real = DepthFrame::from_png(&bytes, 5000.0, Intrinsics::PRIMESENSE).unwrap();
        same(&real, 20.0, "TUM frame");
        same(&real, 4.0, "TUM frame");
    }
}
