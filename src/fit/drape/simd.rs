//! The two passes a substep spends most of its time in (the edges' and the hinges' steps), each
//! constraint's arithmetic on whole positions at once: a position's three coordinates in one
//! 256-bit register (the fourth lane zero), so a hinge's curvature vector is four fused
//! multiply-adds where the scalar pass makes twelve, and an edge's difference, correction and
//! moves one instruction each. Gauss–Seidel as the scalar passes: the steps in their order, each
//! reading what the one before stored; the results are those of [`edge_pass`] and
//! [`hinge_pass`] up to the rounding of fused multiply-adds.
//!
//! Used where the processor has AVX2 and FMA (checked once, when the cloth is built); elsewhere
//! (the browser's module, older processors) the scalar passes run.

use super::solve::{EdgeStep, HingeStep};
use glam::DVec3;

/// Whether this processor runs the passes of [`avx2`].
pub(super) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Stretch: each edge's XPBD step in turn (scalar). The step moves the edge's ends along it by
/// its share of `d (|d| − r) / |d|`, with the strain factor (|d| − r) / |d| taken as
/// (|d|² − r²) / (|d|² + r²): the same to first order in the strain ε (ε − ε²/2 for ε − ε²),
/// zero where the edge is at its rest length, so the cloth comes to the same rest, and with a
/// division where the exact factor needs a square root and a division (the pass's bound on
/// this processor). Its step is at most 1.21 times the exact one, at a strain of 141 %, and
/// smaller for any compression, so it overshoots no edge.
#[inline(always)]
pub(super) fn edge_pass(x: &mut [DVec3], steps: &[EdgeStep]) {
    for e in steps {
        let (a, b) = (e.a as usize, e.b as usize);
        let d = x[b] - x[a];
        let l2 = d.length_squared();
        if l2 < 1e-18 {
            continue;
        }
        let r2 = e.rest * e.rest;
        let corr = d * ((l2 - r2) / (l2 + r2));
        x[a] += corr * e.ca;
        x[b] -= corr * e.cb;
    }
}

/// Bending: each hinge's XPBD step in turn (scalar).
#[inline(always)]
pub(super) fn hinge_pass(x: &mut [DVec3], steps: &[HingeStep]) {
    for h in steps {
        let [a, b, c, d] = h.v.map(|v| v as usize);
        let curv = x[a] * h.k[0] + x[b] * h.k[1] + x[c] * h.k[2] + x[d] * h.k[3] - h.rest;
        x[a] -= curv * h.c[0];
        x[b] -= curv * h.c[1];
        x[c] -= curv * h.c[2];
        x[d] -= curv * h.c[3];
    }
}

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::{EdgeStep, HingeStep};
    use glam::DVec3;
    use std::arch::x86_64::*;

    /// A position's three coordinates, the fourth lane zero (a masked load reads nothing past
    /// the position, so the last one of the slice is read safely).
    #[inline(always)]
    unsafe fn load(p: *const DVec3) -> __m256d {
        unsafe { _mm256_maskload_pd(p as *const f64, _mm256_setr_epi64x(-1, -1, -1, 0)) }
    }

    /// Stores the first three lanes at `p`, and nothing beyond it.
    #[inline(always)]
    unsafe fn store(p: *mut DVec3, v: __m256d) {
        let f = p as *mut f64;
        unsafe {
            _mm_storeu_pd(f, _mm256_castpd256_pd128(v));
            _mm_store_sd(f.add(2), _mm256_extractf128_pd(v, 1));
        }
    }

    /// As [`super::edge_pass`].
    ///
    /// # Safety
    /// The processor has AVX2 and FMA, and every step's vertices are below `x.len()`.
    #[target_feature(enable = "avx2,fma")]
    pub(in super::super) unsafe fn edge_pass(x: &mut [DVec3], steps: &[EdgeStep]) {
        let p = x.as_mut_ptr();
        for e in steps {
            unsafe {
                let (pa, pb) = (p.add(e.a as usize), p.add(e.b as usize));
                let (xa, xb) = (load(pa), load(pb));
                let d = _mm256_sub_pd(xb, xa);
                let sq = _mm256_mul_pd(d, d);
                let s = _mm_add_pd(_mm256_castpd256_pd128(sq), _mm256_extractf128_pd(sq, 1));
                let l2 = _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
                if l2 < 1e-18 {
                    continue;
                }
                let r2 = e.rest * e.rest;
                let corr = _mm256_mul_pd(d, _mm256_set1_pd((l2 - r2) / (l2 + r2)));
                store(pa, _mm256_fmadd_pd(corr, _mm256_set1_pd(e.ca), xa));
                store(pb, _mm256_fnmadd_pd(corr, _mm256_set1_pd(e.cb), xb));
            }
        }
    }

    /// As [`super::hinge_pass`].
    ///
    /// # Safety
    /// As [`edge_pass`], and each hinge's four vertices are distinct.
    #[target_feature(enable = "avx2,fma")]
    pub(in super::super) unsafe fn hinge_pass(x: &mut [DVec3], steps: &[HingeStep]) {
        let p = x.as_mut_ptr();
        for h in steps {
            unsafe {
                let pv = h.v.map(|v| p.add(v as usize));
                let xv = pv.map(|q| load(q));
                let rest = load(&h.rest);
                let mut curv = _mm256_fmsub_pd(xv[0], _mm256_set1_pd(h.k[0]), rest);
                curv = _mm256_fmadd_pd(xv[1], _mm256_set1_pd(h.k[1]), curv);
                curv = _mm256_fmadd_pd(xv[2], _mm256_set1_pd(h.k[2]), curv);
                curv = _mm256_fmadd_pd(xv[3], _mm256_set1_pd(h.k[3]), curv);
                for i in 0..4 {
                    store(pv[i], _mm256_fnmadd_pd(curv, _mm256_set1_pd(h.c[i]), xv[i]));
                }
            }
        }
    }
}
