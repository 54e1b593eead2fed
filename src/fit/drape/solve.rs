//! A frame of the solver: substeps of prediction, body contact, the edges', hinges' and ties' constraints (prepared once a frame in an order where no step waits on the one before), friction and damping.

use super::*;

impl Cloth {
    /// Advances one frame (1 / `params.fps` s) against `body` (and its cached contacts).
    pub(super) fn frame(
        &mut self,
        body: Option<&mut BodyContact>,
        params: &DrapeParams,
        frame: usize,
    ) -> Result<(), DrapeError> {
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            #[target_feature(enable = "avx2,fma")]
            fn avx2(
                cloth: &mut Cloth,
                body: Option<&mut BodyContact>,
                params: &DrapeParams,
                frame: usize,
            ) -> Result<(), DrapeError> {
                cloth.frame_any(body, params, frame)
            }
            // SAFETY: `simd` is set only where the processor has the features the function is
            // compiled for.
            return unsafe { avx2(self, body, params, frame) };
        }
        self.frame_any(body, params, frame)
    }

    #[inline(always)]
    fn frame_any(
        &mut self,
        body: Option<&mut BodyContact>,
        params: &DrapeParams,
        frame: usize,
    ) -> Result<(), DrapeError> {
        let dt = 1.0 / params.fps as f64;
        let h = dt / params.substeps as f64;
        let air = params
            .air_damping
            .unwrap_or(0.5 * 1.2 * 1.2 * 0.5 / params.fabric.density_kg_m2())
            as f64;
        let damping = (-air * h).exp();
        let gravity = params.gravity.as_dvec3();
        let mut body = body;
        if let Some(b) = body.as_deref_mut() {
            b.refresh(&self.x, &self.v, dt, params.skin_offset as f64);
        }
        if let Some(l) = &mut self.layers {
            l.refresh(&self.x, &self.triangles, &self.v, &self.inv_mass, dt);
        }
        let inv_h2 = 1.0 / (h * h);
        self.prepare(inv_h2);
        // No vertex moves more than half an edge in a substep: a step far too large for the
        // cloth slows its settling instead of tearing it apart.
        let max = (params.max_speed as f64).min(0.5 * self.mean_edge / h);
        let step = Integrate {
            gravity: gravity * h,
            h,
            keep: damping / h,
            max2: max * max,
        };
        for substep in 0..params.substeps {
            // The last substep's velocities from its motion, then this one's prediction, in
            // one pass.
            if substep == 0 {
                self.predict(&step);
            } else {
                self.velocities_predict(&step, body.as_deref_mut());
            }
            // Contact on the motion the substep predicts, then the cloth's constraints, then
            // contact again so the constraints leave nothing inside, with friction on the
            // substep's whole tangential motion.
            let offset = params.skin_offset as f64;
            if let Some(b) = body.as_deref_mut() {
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, 0.0);
            }
            self.solve_edges();
            // The upper half again: a pass carries the support down one edge at a time, so
            // the solver's lag piles up as stretch where the cloth bears the most, near what
            // holds it (a garment's neck and shoulders; the edges are in order top down).
            self.solve_edge_range(self.edge_steps.len() / 2);
            self.solve_ties();
            // The ties are hard and come last, so the edges round them take up what the ties
            // undo: the two iterated together once more (the top of the placket's slit
            // stretched 62 % with one pass, 27 % with the round).
            for _ in 0..TIE_ROUNDS {
                self.solve_edge_steps(Steps::RoundTies);
                self.solve_ties();
            }
            self.solve_hinges();
            if let Some(l) = &self.layers {
                l.solve(&mut self.x);
            }
            if let Some(b) = body.as_deref_mut() {
                let mu = params.fabric.friction as f64;
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, mu);
            }
        }
        self.step_velocities(&step, body);
        for &(v, r, offset) in &self.followers {
            self.x[v as usize] = self.x[r as usize] + offset;
            self.v[v as usize] = self.v[r as usize];
        }
        for t in &self.trims {
            let shift = self.x[t.anchor as usize] - t.anchor_rest.as_dvec3();
            for (&v, &r) in t.vertices.iter().zip(&t.rest) {
                self.x[v as usize] = r.as_dvec3() + shift;
            }
        }
        if let Some(vertex) = self.x.iter().position(|p| !p.is_finite()) {
            return Err(DrapeError::Unstable { frame, vertex });
        }
        Ok(())
    }

    /// A substep's prediction: gravity, then every free vertex moved on at its velocity.
    #[inline(always)]
    fn predict(&mut self, step: &Integrate) {
        for i in 0..self.x.len() {
            if self.inv_mass[i] == 0.0 {
                continue;
            }
            self.v[i] += step.gravity;
            self.prev[i] = self.x[i];
            self.x[i] += self.v[i] * step.h;
        }
    }

    /// The velocities from the substep's motion: damped, bounded, with the outward velocity of
    /// every vertex the body pushed out taken away (contact is inelastic).
    #[inline(always)]
    fn step_velocities(&mut self, step: &Integrate, body: Option<&mut BodyContact>) {
        for i in 0..self.x.len() {
            if self.inv_mass[i] == 0.0 {
                continue;
            }
            self.v[i] = step.velocity(self.x[i] - self.prev[i]);
        }
        if let Some(b) = body {
            b.inelastic(&mut self.x, &mut self.v, DVec3::ZERO, 0.0);
        }
    }

    /// [`Cloth::step_velocities`] of the substep before and [`Cloth::predict`] of this one, in one
    /// pass over the vertices; the few the body pushed out are put right after it.
    #[inline(always)]
    fn velocities_predict(&mut self, step: &Integrate, body: Option<&mut BodyContact>) {
        for i in 0..self.x.len() {
            if self.inv_mass[i] == 0.0 {
                continue;
            }
            let v = step.velocity(self.x[i] - self.prev[i]) + step.gravity;
            self.v[i] = v;
            self.prev[i] = self.x[i];
            self.x[i] += v * step.h;
        }
        if let Some(b) = body {
            b.inelastic(&mut self.x, &mut self.v, step.gravity, step.h);
        }
    }

    /// Stretch: each edge back towards its rest length, one XPBD step.
    #[inline(always)]
    pub(super) fn solve_edges(&mut self) {
        self.solve_edge_range(self.edge_steps.len());
    }

    /// The first `count` edges' steps (the edges are in order top down).
    #[inline(always)]
    pub(super) fn solve_edge_range(&mut self, count: usize) {
        self.solve_edge_steps(Steps::First(count));
    }

    /// One pass over the edges' steps `which` names.
    #[inline(always)]
    fn solve_edge_steps(&mut self, which: Steps) {
        let steps = match which {
            Steps::First(count) => &self.edge_steps[..count],
            Steps::RoundTies => &self.tie_edge_steps[..],
        };
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            // SAFETY: `simd` is set only where the processor has AVX2 and FMA, and `prepare`
            // made the steps from the edges with their vertices' masses, looked up in
            // `inv_mass`, as long as `x`.
            return unsafe { simd::avx2::edge_pass(&mut self.x, steps) };
        }
        simd::edge_pass(&mut self.x, steps);
    }

    /// Fastened buttons hold their two sides at the dressed distance, with no give.
    #[inline(always)]
    pub(super) fn solve_ties(&mut self) {
        for &([a, b], rest) in &self.ties {
            let (a, b) = (a as usize, b as usize);
            let (wa, wb) = (self.inv_mass[a], self.inv_mass[b]);
            let w = wa + wb;
            let d = self.x[b] - self.x[a];
            let len = d.length();
            if w == 0.0 || len < 1e-9 {
                continue;
            }
            let n = d / len;
            let dl = -(len - rest) / w;
            self.x[a] -= n * (wa * dl);
            self.x[b] += n * (wb * dl);
        }
    }

    /// The frame's constraint steps: each edge's and hinge's XPBD step with the masses (a pin
    /// can change them between frames) and the compliance over h², made again only when those
    /// change; each hinge's rest curvature along its normal now, every frame.
    pub(super) fn prepare(&mut self, inv_h2: f64) {
        // Every step's vertices index `inv_mass` below, so they index `x` too: the passes
        // rely on it.
        assert_eq!(self.inv_mass.len(), self.x.len());
        if self.prepared_for != Some(inv_h2) {
            self.make_steps(inv_h2);
            self.prepared_for = Some(inv_h2);
        }
        if self.hinge_rest.iter().all(|&r| r == 0.0) {
            return;
        }
        // The hinge's normal: the unit sum of its two faces' unit normals.
        self.face_normals.clear();
        self.face_normals.extend(self.triangles.iter().map(|t| {
            let [a, b, c] = t.map(|v| self.x[v as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        }));
        for (step, &k) in self.hinge_steps.iter_mut().zip(&self.hinge_of_step) {
            let rest = self.hinge_rest[k as usize];
            if rest == 0.0 {
                continue;
            }
            let ([f0, f1], flip) = self.hinge_faces[k as usize];
            let n1 = self.face_normals[f1 as usize];
            let n1 = if flip { -n1 } else { n1 };
            step.rest = (self.face_normals[f0 as usize] + n1).normalize_or_zero() * rest;
        }
    }

    /// The steps with the masses as they are and 1 / h² (their rest curvatures zero).
    fn make_steps(&mut self, inv_h2: f64) {
        let w = &self.inv_mass;
        self.edge_steps.clear();
        for (e, &[a, b]) in self.edges.iter().enumerate() {
            let (wa, wb) = (w[a as usize], w[b as usize]);
            if wa + wb == 0.0 {
                continue;
            }
            let denom = wa + wb + self.edge_compliance[e] * inv_h2;
            self.edge_steps.push(EdgeStep {
                a,
                b,
                rest: self.edge_rest[e],
                ca: wa / denom,
                cb: wb / denom,
            });
        }
        // The edges with an end on a tie, in the same order.
        let mut tied = vec![false; self.x.len()];
        for &([a, b], _) in &self.ties {
            tied[a as usize] = true;
            tied[b as usize] = true;
        }
        self.tie_edge_steps.clear();
        self.tie_edge_steps.extend(
            self.edge_steps
                .iter()
                .filter(|e| tied[e.a as usize] || tied[e.b as usize])
                .copied(),
        );
        self.hinge_steps.clear();
        self.hinge_of_step.clear();
        for (k, h) in self.hinges.iter().enumerate() {
            let kw = self.hinge_k[k];
            let wi = h.map(|v| w[v as usize]);
            let denom: f64 = (0..4).map(|i| wi[i] * kw[i] * kw[i]).sum::<f64>()
                + self.hinge_compliance[k] * inv_h2;
            if denom < 1e-20 || wi.iter().all(|&m| m == 0.0) {
                continue;
            }
            self.hinge_steps.push(HingeStep {
                v: *h,
                k: kw,
                c: std::array::from_fn(|i| wi[i] * kw[i] / denom),
                rest: DVec3::ZERO,
            });
            self.hinge_of_step.push(k as u32);
        }
    }

    /// Bending: each hinge's curvature vector Σ Kᵢ xᵢ held to its rest curvature along the
    /// hinge's normal, one XPBD step of a linear constraint (its gradient is Kᵢ, constant).
    #[inline(always)]
    pub(super) fn solve_hinges(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            // SAFETY: as for the edges; a hinge's four vertices are distinct (`constraints`).
            return unsafe { simd::avx2::hinge_pass(&mut self.x, &self.hinge_steps) };
        }
        simd::hinge_pass(&mut self.x, &self.hinge_steps);
    }
}

/// An order of `constraints` (each a set of vertices) close to the given one (no constraint
/// moves more than [`INTERLEAVE_LOOKAHEAD`] places) in which none shares a vertex with the
/// [`INTERLEAVE_GAP`] before it: a Gauss–Seidel pass in that order keeps the top-down sweep
/// but no step waits on the one before it to store its vertices (the pass is bound by that
/// wait in the mesh's own order).
pub(super) fn interleaved<const N: usize>(constraints: &[[u32; N]]) -> Vec<usize> {
    let mut pending: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut out = Vec::with_capacity(constraints.len());
    let mut next = 0;
    while out.len() < constraints.len() {
        while pending.len() < INTERLEAVE_LOOKAHEAD && next < constraints.len() {
            pending.push_back(next);
            next += 1;
        }
        let recent = &out[out.len().saturating_sub(INTERLEAVE_GAP)..];
        let clear = |c: usize| {
            !recent
                .iter()
                .any(|&r: &usize| constraints[r].iter().any(|v| constraints[c].contains(v)))
        };
        let pick = pending.iter().position(|&c| clear(c)).unwrap_or(0);
        out.push(pending.remove(pick).expect("pending is not empty"));
    }
    out
}

pub(super) const INTERLEAVE_LOOKAHEAD: usize = 64;
pub(super) const INTERLEAVE_GAP: usize = 8;

pub(super) fn permuted<T: Copy>(items: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|&i| items[i]).collect()
}

/// Rounds a substep iterates the ties with the edges round them, after the edges' sweeps. (Two
/// took the slit's stretch under 20 %, but made 11 new crossings of the 10k cardigan's layers.)
pub(super) const TIE_ROUNDS: usize = 1;

/// Which of the frame's edge steps a pass takes.
#[derive(Clone, Copy)]
enum Steps {
    /// The first so many (the edges are in order top down).
    First(usize),
    /// Those of the edges with an end on a tie.
    RoundTies,
}

/// An edge's XPBD step for a frame: `x[a] += Δ ca`, `x[b] −= Δ cb` with Δ the edge vector
/// times its strain.
#[derive(Clone, Copy)]
pub(super) struct EdgeStep {
    pub(super) a: u32,
    pub(super) b: u32,
    pub(super) rest: f64,
    pub(super) ca: f64,
    pub(super) cb: f64,
}

/// A hinge's XPBD step for a frame: `x[vᵢ] −= cᵢ (Σ kⱼ x[vⱼ] − rest)`.
pub(super) struct HingeStep {
    pub(super) v: [u32; 4],
    pub(super) k: [f64; 4],
    pub(super) c: [f64; 4],
    pub(super) rest: DVec3,
}

/// The weights of the quadratic bending model (Bergou, Wardetzky, Harmon, Zorin & Grinspun
/// 2006, "A quadratic bending model for inextensible surfaces") for a hinge `[wing0, wing1,
/// edge start, edge end]`, from its intrinsic shape (edge length, each wing's place along and
/// off the edge) unfolded flat: the one combination K with Σ Kᵢ = 0 and Σ Kᵢ xᵢ = 0 for the
/// unfolded hinge, scaled so a wing turned by a small angle δ about the edge moves Σ Kᵢ xᵢ by
/// |e| δ. `None` for a hinge with a wing on its edge's line.
pub(super) fn bending_weights(p: [DVec3; 4]) -> Option<[f64; 4]> {
    let [w0, w1, s, e] = p;
    let edge = e - s;
    let len = edge.length();
    if len < 1e-9 {
        return None;
    }
    let dir = edge / len;
    let place = |w: DVec3| {
        let r = w - s;
        let along = r.dot(dir);
        (along, (r - dir * along).length())
    };
    let ((a0, h0), (a1, h1)) = (place(w0), place(w1));
    if h0 < 1e-6 * len || h1 < 1e-6 * len {
        return None;
    }
    let (k0, k1) = (len / h0, len / h1);
    let ke = -(k0 * a0 + k1 * a1) / len;
    let ks = -(k0 + k1) - ke;
    Some([k0, k1, ks, ke])
}

/// The curvature vector Σ Kᵢ xᵢ of a hinge.
pub(super) fn curvature(p: [DVec3; 4], k: &[f64; 4]) -> DVec3 {
    p[0] * k[0] + p[1] * k[1] + p[2] * k[2] + p[3] * k[3]
}

/// The hinge's normal: the unit sum of its two faces' normals, each face wound as the first
/// face winds the edge (start → end, then wing 0; end → start, then wing 1).
pub(super) fn hinge_normal(p: [DVec3; 4]) -> DVec3 {
    let [w0, w1, s, e] = p;
    let n0 = (e - s).cross(w0 - s).normalize_or_zero();
    let n1 = (s - e).cross(w1 - e).normalize_or_zero();
    (n0 + n1).normalize_or_zero()
}

/// A substep's integration: gravity's velocity over the substep, its length, the factor from
/// a motion to a damped velocity, and the square of the bound on speed.
pub(super) struct Integrate {
    gravity: DVec3,
    h: f64,
    keep: f64,
    max2: f64,
}

impl Integrate {
    /// The damped, bounded velocity of a substep's motion `d`.
    #[inline(always)]
    fn velocity(&self, d: DVec3) -> DVec3 {
        let v = d * self.keep;
        let s2 = v.length_squared();
        if s2 > self.max2 {
            v * (self.max2 / s2).sqrt()
        } else {
            v
        }
    }
}
