//! Contact of cloth with the body for the drape solver (`fit::drape`): the body's signed
//! distance (`geom::bvh::SignedBvh`), asked once a frame for every cloth vertex that could reach
//! the skin within the frame, gives each such vertex a contact plane (its closest skin point and
//! the outward normal there); every substep keeps the vertex the skin offset outside that plane,
//! with Coulomb friction on the substep's tangential motion (Macklin, Müller, Chentanez & Kim
//! 2014, "Unified particle physics for real-time applications", §6).

use crate::geom::bvh::SignedBvh;
use crate::geom::mesh::TriMesh;
use glam::{DVec3, Vec3};

/// The body as the cloth meets it: its signed distance, and each cloth vertex's contact plane
/// (closest skin point and outward normal) for the frame, refreshed once a frame.
pub struct BodyContact {
    skin: SignedBvh,
    /// Per vertex: the contact plane for this frame, if the skin is near.
    planes: Vec<Option<(DVec3, DVec3)>>,
    /// Per vertex: how far it was pushed out this substep (m; its outward velocity from the
    /// push is taken away: contact is inelastic, so a vertex caught a little inside never
    /// leaves at speed), which bounds the friction on it.
    pushed: Vec<f64>,
    /// Per vertex: a lower bound of its distance to the skin, and where it was measured.
    known: Vec<(f32, Vec3)>,
    /// The deepest vertex inside the body at the last refresh (m, positive inside), and how
    /// many were inside.
    pub deepest_inside: f32,
    pub inside: usize,
}

/// How far the distance query looks (m): beyond it a vertex is only known to be farther.
const CONTACT_LOOK: f32 = 0.03;

impl BodyContact {
    pub fn new(body: &TriMesh, vertices: usize) -> BodyContact {
        BodyContact {
            skin: SignedBvh::new(body),
            planes: vec![None; vertices],
            pushed: vec![0.0; vertices],
            known: vec![(0.0, Vec3::splat(f32::INFINITY)); vertices],
            deepest_inside: 0.0,
            inside: 0,
        }
    }

    pub fn skin(&self) -> &SignedBvh {
        &self.skin
    }

    /// The contact planes for a frame of `dt` seconds: every vertex that could reach the skin
    /// offset within the frame at its speed (with a margin) is asked for its closest skin point;
    /// the rest keep their bound (the distance is 1-Lipschitz: a vertex at least D from the skin
    /// that moved δ is at least D − δ from it).
    pub(super) fn refresh(&mut self, x: &[DVec3], v: &[DVec3], dt: f64, offset: f64) {
        self.deepest_inside = 0.0;
        self.inside = 0;
        for i in 0..x.len() {
            let reach = (offset + 0.005 + 2.0 * v[i].length() * dt) as f32;
            let xi = x[i].as_vec3();
            let (bound, at) = self.known[i];
            if bound - at.distance(xi) > reach {
                self.planes[i] = None;
                continue;
            }
            let look = reach.max(CONTACT_LOOK);
            match self.skin.contact_within(xi, look) {
                Some((c, _, d, n)) => {
                    self.known[i] = (d.max(0.0), xi);
                    if d < 0.0 {
                        self.inside += 1;
                        self.deepest_inside = self.deepest_inside.max(-d);
                    }
                    self.planes[i] = (d < reach).then_some((c.as_dvec3(), n.as_dvec3()));
                }
                None => {
                    self.known[i] = (look, xi);
                    self.planes[i] = None;
                }
            }
        }
    }

    /// Takes away the outward velocity of every vertex pushed out since the last call.
    pub(super) fn inelastic(&mut self, v: &mut [DVec3]) {
        for i in 0..v.len() {
            if std::mem::take(&mut self.pushed[i]) == 0.0 {
                continue;
            }
            if let Some((_, n)) = self.planes[i] {
                let out = v[i].dot(n);
                if out > 0.0 {
                    v[i] -= n * out;
                }
            }
        }
    }

    /// Keeps every vertex with a contact plane `offset` outside it. With `mu` > 0, Coulomb
    /// friction then acts on the substep's whole tangential motion (from `prev`: inertia and the
    /// cloth's own constraints alike), bounded by `mu` times how far the vertex was pushed out
    /// in this substep's passes: static friction holds what the normal push can hold, so cloth
    /// resting on a sphere or a shoulder does not creep.
    pub(super) fn project(
        &mut self,
        x: &mut [DVec3],
        prev: &[DVec3],
        inv_mass: &[f64],
        offset: f64,
        mu: f64,
    ) {
        for i in 0..x.len() {
            let Some((c, n)) = self.planes[i] else {
                continue;
            };
            if inv_mass[i] == 0.0 {
                continue;
            }
            let s = (x[i] - c).dot(n) - offset;
            if s < 0.0 {
                x[i] -= n * s;
                self.pushed[i] -= s;
            }
            let depth = self.pushed[i];
            if mu == 0.0 || depth == 0.0 {
                continue;
            }
            let dx = x[i] - prev[i];
            let tangential = dx - n * dx.dot(n);
            let t = tangential.length();
            if t < mu * depth {
                x[i] -= tangential;
            } else if t > 0.0 {
                x[i] -= tangential * (mu * depth / t);
            }
        }
    }
}
