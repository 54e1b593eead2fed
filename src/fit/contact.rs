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
    /// The vertices with a contact plane this frame (the skin is near), in order, each with its
    /// plane: a substep's passes read only these, not every vertex.
    touching: Vec<Touch>,
    /// Per vertex: a lower bound of its distance to the skin, and where it was measured.
    known: Vec<(f32, Vec3)>,
    /// Per vertex: its last contact plane (closest skin point, normal) and where it was asked
    /// from, kept for the frames it moves less than [`PLANE_KEPT`] from there.
    last: Vec<Option<(DVec3, DVec3, Vec3)>>,
    /// The deepest vertex inside the body at the last refresh (m, positive inside), and how
    /// many were inside.
    pub deepest_inside: f32,
    pub inside: usize,
}

/// A vertex near the skin for a frame: its closest skin point `c` and the outward normal `n`
/// there, and how far it was pushed out this substep (m; its outward velocity from the push is
/// taken away: contact is inelastic, so a vertex caught a little inside never leaves at
/// speed), which bounds the friction on it.
struct Touch {
    v: u32,
    c: DVec3,
    n: DVec3,
    pushed: f64,
}

/// How far the distance query looks (m): beyond it a vertex is only known to be farther.
const CONTACT_LOOK: f32 = 0.03;
/// A vertex that has moved less than this (m) since its contact plane was found keeps it: the
/// tangent plane of a point δ away on skin of radius R lies δ²/2R from it (under 5 µm on a
/// forearm of 2.5 cm radius), where a frame's queries are most of the solver's time outside
/// its substeps.
const PLANE_KEPT: f32 = 0.0005;

impl BodyContact {
    pub fn new(body: &TriMesh, vertices: usize) -> BodyContact {
        BodyContact {
            skin: SignedBvh::new(body),
            touching: Vec::new(),
            known: vec![(0.0, Vec3::splat(f32::INFINITY)); vertices],
            last: vec![None; vertices],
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
        self.touching.clear();
        for i in 0..x.len() {
            let reach = (offset + 0.005 + 2.0 * v[i].length() * dt) as f32;
            let xi = x[i].as_vec3();
            let (bound, at) = self.known[i];
            if bound - at.distance(xi) > reach {
                continue;
            }
            let plane = match self.last[i] {
                Some((c, n, from)) if from.distance(xi) < PLANE_KEPT => {
                    Some((c, n, (x[i] - c).dot(n) as f32))
                }
                _ => {
                    let look = reach.max(CONTACT_LOOK);
                    let found = self.skin.contact_within(xi, look);
                    self.known[i] = (found.map_or(look, |f| f.2.max(0.0)), xi);
                    let plane = found.map(|(c, _, d, n)| (c.as_dvec3(), n.as_dvec3(), d));
                    self.last[i] = plane.map(|(c, n, _)| (c, n, xi));
                    plane
                }
            };
            let Some((c, n, d)) = plane else {
                continue;
            };
            if d < 0.0 {
                self.inside += 1;
                self.deepest_inside = self.deepest_inside.max(-d);
            }
            if d < reach {
                self.touching.push(Touch {
                    v: i as u32,
                    c,
                    n,
                    pushed: 0.0,
                });
            }
        }
    }

    /// Takes away the outward velocity of every vertex pushed out since the last call. Where the
    /// next substep's prediction has already moved the vertices on at their velocities plus
    /// `gravity` (gravity's velocity over that substep of `h` s), the outward velocity they had
    /// before gravity is taken, and the motion they made with it; with no prediction made,
    /// `gravity` is zero and `h` 0.
    #[inline(always)]
    pub(super) fn inelastic(&mut self, x: &mut [DVec3], v: &mut [DVec3], gravity: DVec3, h: f64) {
        for t in &mut self.touching {
            if std::mem::take(&mut t.pushed) == 0.0 {
                continue;
            }
            let i = t.v as usize;
            let out = (v[i] - gravity).dot(t.n);
            if out > 0.0 {
                v[i] -= t.n * out;
                x[i] -= t.n * (out * h);
            }
        }
    }

    /// Keeps every vertex with a contact plane `offset` outside it. With `mu` > 0, Coulomb
    /// friction then acts on the substep's whole tangential motion (from `prev`: inertia and the
    /// cloth's own constraints alike), bounded by `mu` times how far the vertex was pushed out
    /// in this substep's passes: static friction holds what the normal push can hold, so cloth
    /// resting on a sphere or a shoulder does not creep.
    #[inline(always)]
    pub(super) fn project(
        &mut self,
        x: &mut [DVec3],
        prev: &[DVec3],
        inv_mass: &[f64],
        offset: f64,
        mu: f64,
    ) {
        for t in &mut self.touching {
            let i = t.v as usize;
            if inv_mass[i] == 0.0 {
                continue;
            }
            let (c, n) = (t.c, t.n);
            let s = (x[i] - c).dot(n) - offset;
            if s < 0.0 {
                x[i] -= n * s;
                t.pushed -= s;
            }
            let depth = t.pushed;
            if mu == 0.0 || depth == 0.0 {
                continue;
            }
            let dx = x[i] - prev[i];
            let tangential = dx - n * dx.dot(n);
            let t2 = tangential.length_squared();
            let hold = mu * depth;
            if t2 < hold * hold {
                x[i] -= tangential;
            } else if t2 > 0.0 {
                x[i] -= tangential * (hold / t2.sqrt());
            }
        }
    }
}
