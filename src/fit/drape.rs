//! Cloth that hangs: a drape solver over the garment's triangle mesh, after the geometric
//! dressing (seed 001) has placed, sewn and cleared it, so the cardigan settles under its own
//! weight onto the body.
//!
//! **Method: XPBD with small steps** (Macklin, Müller & Chentanez 2016, "XPBD: position-based
//! simulation of compliant constrained dynamics"; Macklin, Storey, Lu, Terdiman, Chentanez,
//! Jeschke & Müller 2019, "Small steps in physics simulation"): each frame is cut into
//! `substeps` substeps of one constraint pass each. Chosen over projective dynamics and vertex
//! block descent on these grounds: its compliance is physical (a constraint's compliance is the
//! inverse of the fabric's measured stiffness, in SI units), so cotton and silk differ as the
//! data says; contact with friction is a local projection, where projective dynamics needs the
//! contact set in its prefactored system (refactored when it changes) and VBD a Hessian per
//! vertex and contact; a step costs a few passes over edges, hinges and vertices with no linear
//! solve, which fits a frame's budget on one core; and small steps converge stiff, nearly
//! inextensible cloth (the failure of plain PBD with many iterations) while staying stable at any
//! step size, which an exhibit's solver on unknown hardware must be.
//!
//! What is simulated, in SI units:
//! - **gravity** and **air damping** (velocity decays as e^(−c t));
//! - **stretch and shear per edge**: a distance constraint per mesh edge with compliance
//!   L² / (E·A_e) (E the fabric's tensile stiffness, N/m; A_e a third of the two faces' area),
//!   the energy of a membrane of that stiffness. A triangle's three edges hold its shape, so
//!   the mesh's diagonal edges carry shear at the tensile stiffness: cloth here is stiffer in
//!   shear than the fabric's own shear figure says (see `Fabric::shear_n_m`, kept for the day
//!   shear gets a constraint of its own);
//! - **bending per pair of triangles** with a rest angle: the dihedral angle θ of each interior
//!   edge held to θ₀ with compliance (A₁ + A₂) / (3 B |e|²), the discrete-shell bending energy
//!   of rigidity B (Grinspun et al. 2003), its gradient as Bridson et al. 2003 give it;
//! - **seams**: vertices that coincide in the dressed garment (the two sides of a sewn seam
//!   between separate pieces) are tied at zero distance with no compliance, so they stay closed;
//! - **contact with the body**: the body's signed distance (`geom::bvh::SignedBvh`), queried
//!   once a frame per vertex near the body (the distance is 1-Lipschitz, so a vertex far from
//!   the skin is not asked again until it has moved that far), and each substep every such
//!   vertex kept `skin_offset` (3 mm, as the dressing) outside the tangent plane of its closest
//!   skin point, with Coulomb friction on the same step's tangential motion (Macklin et al.
//!   2014, "Unified particle physics", §6), so cloth rests on the shoulders instead of sliding.
//!
//! Not simulated yet: self-contact (cloth against cloth). The report counts the garment's
//! self-intersecting triangle pairs before and after, so a drape that makes new ones is seen.
//!
//! **Rest state.** [`RestShape::AsGiven`]: rest lengths and rest angles from the garment as it
//! comes (a scanned piece keeps its own folds). [`RestShape::Flat`]: rest lengths as given (the
//! pattern's flattening changes them by about 1 %) and every rest angle flat, as a garment sewn
//! from flat pattern pieces, which falls into folds of its own.
//!
//! A frame is one unit of the [`DrapeJob`]; the museum steps it beside its frame, the CLI runs
//! it to the end.

use super::contact::BodyContact;
use super::fabric::Fabric;
use crate::geom::bvh::SignedBvh;
use crate::geom::dihedral::dihedral;
use crate::geom::mesh::TriMesh;
use crate::job::{Budget, Job, Progress, Step};
use glam::{DVec3, Vec3};
use serde::Serialize;

/// Where the cloth's rest shape comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestShape {
    /// Rest lengths and angles from the garment as given (a scanned piece keeps its folds).
    AsGiven,
    /// Rest lengths as given, every rest angle flat (a garment sewn from flat pattern pieces).
    Flat,
}

impl RestShape {
    pub fn parse(s: &str) -> Option<RestShape> {
        match s {
            "as-given" | "scanned" => Some(RestShape::AsGiven),
            "flat" | "pattern" => Some(RestShape::Flat),
            _ => None,
        }
    }
}

/// The solver's settings. Defaults: 60 frames a second of 32 substeps, gravity 9.81 m/s²
/// down, the air's drag on the fabric, the dressing's 3 mm skin offset, cotton, rest shape as given.
#[derive(Clone, Debug)]
pub struct DrapeParams {
    pub fabric: Fabric,
    /// Frames per simulated second (one frame is one unit of the job).
    pub fps: f32,
    /// Substeps per frame, one constraint pass each.
    pub substeps: usize,
    /// m/s².
    pub gravity: Vec3,
    /// Air damping (1/s): velocity decays as e^(−c t). `None`: the drag of still air on the
    /// fabric, ½ ρ_air C_d v / m with ρ_air 1.2 kg/m³, C_d 1.2 (a flat plate across the flow)
    /// linearised at v = 0.5 m/s, m the fabric's areal density: cotton 2.8 s⁻¹, silk 6.0,
    /// wool 1.6 (light cloth stops sooner).
    pub air_damping: Option<f32>,
    /// Clearance (m) the cloth keeps from the skin.
    pub skin_offset: f32,
    pub rest: RestShape,
    /// No vertex moves faster (m/s): a bound on the energy a bad step can put in.
    pub max_speed: f32,
    /// Larger garments are refused before anything is allocated for them.
    pub max_triangles: usize,
}

impl Default for DrapeParams {
    fn default() -> Self {
        DrapeParams {
            fabric: Fabric::cotton(),
            fps: 60.0,
            substeps: 32,
            gravity: Vec3::new(0.0, -9.81, 0.0),
            air_damping: None,
            skin_offset: 0.003,
            rest: RestShape::AsGiven,
            max_speed: 5.0,
            max_triangles: 400_000,
        }
    }
}

impl DrapeParams {
    pub fn with_fabric(mut self, fabric: Fabric) -> Self {
        self.fabric = fabric;
        self
    }
    pub fn with_rest(mut self, rest: RestShape) -> Self {
        self.rest = rest;
        self
    }
    pub fn with_substeps(mut self, substeps: usize) -> Self {
        self.substeps = substeps;
        self
    }
    pub fn with_fps(mut self, fps: f32) -> Self {
        self.fps = fps;
        self
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DrapeError {
    #[error("the garment has no triangles to simulate")]
    Empty,
    #[error(
        "the garment has {triangles} triangles, over the drape's limit of {limit}; decimate it first"
    )]
    TooLarge { triangles: usize, limit: usize },
    #[error("vertex {index} of the garment is not a finite number; the file is corrupt")]
    NonFinite { index: usize },
    #[error("triangle {face} names vertex {vertex}, but the garment has {vertices} vertices")]
    BadIndex {
        face: usize,
        vertex: u32,
        vertices: usize,
    },
    #[error(
        "the simulation became unstable at frame {frame} (vertex {vertex} is no longer a finite number); try more substeps"
    )]
    Unstable { frame: usize, vertex: usize },
    #[error("the settings are not usable: {0}")]
    Params(String),
}

/// The garment as a system of particles and constraints, ready to step.
pub struct Cloth {
    /// Positions, velocities and the positions before the substep, in f64: in f32 the
    /// rounding of positions a metre from the origin, a ten-millionth of an edge each substep,
    /// grows through the substeps' momentum until a free-falling curved sheet crumples.
    x: Vec<DVec3>,
    v: Vec<DVec3>,
    prev: Vec<DVec3>,
    inv_mass: Vec<f64>,
    edges: Vec<[u32; 2]>,
    edge_rest: Vec<f64>,
    /// Compliance (m/N) of each edge.
    edge_compliance: Vec<f64>,
    /// The mean rest length of the edges (m).
    mean_edge: f64,
    /// Wing, wing, edge start, edge end.
    hinges: Vec<[u32; 4]>,
    hinge_rest: Vec<f64>,
    hinge_compliance: Vec<f64>,
    /// Vertices simulated as another (merged): (vertex, the one it follows, its offset).
    followers: Vec<(u32, u32, DVec3)>,
    trims: Vec<Trim>,
    triangles: Vec<[u32; 3]>,
    /// What was left out or mended to make the mesh simulable, in words.
    pub repairs: Vec<String>,
}

impl Cloth {
    /// Builds the cloth of `garment` with `params`'s fabric and rest shape.
    pub fn new(garment: &TriMesh, params: &DrapeParams) -> Result<Cloth, DrapeError> {
        if params.substeps == 0 || params.fps.is_nan() || params.fps <= 0.0 {
            return Err(DrapeError::Params(format!(
                "{} substeps at {} frames a second; both must be positive",
                params.substeps, params.fps
            )));
        }
        let n = garment.positions.len();
        if garment.triangles.is_empty() {
            return Err(DrapeError::Empty);
        }
        if garment.triangles.len() > params.max_triangles {
            return Err(DrapeError::TooLarge {
                triangles: garment.triangles.len(),
                limit: params.max_triangles,
            });
        }
        if let Some(index) = garment.positions.iter().position(|p| !p.is_finite()) {
            return Err(DrapeError::NonFinite { index });
        }
        for (face, t) in garment.triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&v| v as usize >= n) {
                return Err(DrapeError::BadIndex {
                    face,
                    vertex,
                    vertices: n,
                });
            }
        }
        let mut repairs = Vec::new();
        let x = garment.positions.clone();
        // Vertices joined by an edge shorter than `MERGE_EDGE` (slivers a cut leaves: a
        // particle of almost no mass between heavy ones is what XPBD handles worst), and
        // vertices at one place (the two sides of a seam sewn between separate pieces), are
        // simulated as one; the others follow it.
        let rep = merged_vertices(&x, &garment.triangles);
        let followers: Vec<(u32, u32, DVec3)> = (0..n as u32)
            .filter(|&v| rep[v as usize] != v)
            .map(|v| {
                let r = rep[v as usize];
                (v, r, (x[v as usize] - x[r as usize]).as_dvec3())
            })
            .collect();
        // Degenerate triangles (no area, or a repeated corner once merged) carry no cloth.
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| x[v as usize]);
            0.5 * (b - a).cross(c - a).length()
        };
        let triangles: Vec<[u32; 3]> = garment
            .triangles
            .iter()
            .map(|t| t.map(|v| rep[v as usize]))
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && area(t) > 1e-12)
            .collect();
        let dropped = garment.triangles.len() - triangles.len();
        if dropped > 0 {
            repairs.push(format!(
                "{dropped} sliver or degenerate triangle{} (edges under {} mm) closed up",
                if dropped == 1 { "" } else { "s" },
                MERGE_EDGE * 1000.0
            ));
        }
        if triangles.is_empty() {
            return Err(DrapeError::Empty);
        }
        // Small closed pieces (buttons, knots) are not cloth: each is carried by the cloth
        // vertex nearest its centre, as sewn on.
        let (triangles, trims) = split_trims(&x, triangles);
        if !trims.is_empty() {
            repairs.push(format!(
                "{} small closed piece{} (buttons) carried on the cloth, not simulated",
                trims.len(),
                if trims.len() == 1 { "" } else { "s" }
            ));
        }
        if triangles.is_empty() {
            return Err(DrapeError::Empty);
        }
        let density = params.fabric.density_kg_m2();
        let mut mass = vec![0.0f32; n];
        for t in &triangles {
            let m = density * area(t) / 3.0;
            for &v in t {
                mass[v as usize] += m;
            }
        }
        // Vertices on no triangle of cloth do not move of themselves.
        let inv_mass: Vec<f64> = mass
            .iter()
            .map(|&m| if m > 0.0 { 1.0 / m as f64 } else { 0.0 })
            .collect();
        let cloth_vertices: Vec<u32> = (0..n as u32).filter(|&v| mass[v as usize] > 0.0).collect();
        let tree = crate::geom::kdtree::KdTree::new(
            &cloth_vertices
                .iter()
                .map(|&v| x[v as usize])
                .collect::<Vec<_>>(),
        );
        let trims: Vec<Trim> = trims
            .into_iter()
            .filter_map(|vertices| {
                let c =
                    vertices.iter().map(|&v| x[v as usize]).sum::<Vec3>() / vertices.len() as f32;
                let (i, _) = tree.nearest(c, f32::INFINITY)?;
                let anchor = cloth_vertices[i as usize];
                Some(Trim {
                    anchor,
                    anchor_rest: x[anchor as usize],
                    rest: vertices.iter().map(|&v| x[v as usize]).collect(),
                    vertices,
                })
            })
            .collect();

        // Edges with their faces (sorted, so the constraint order is the same every run).
        let mut sides: Vec<([u32; 2], u32, u32)> = Vec::with_capacity(triangles.len() * 3);
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                sides.push(([a.min(b), a.max(b)], f as u32, t[(k + 2) % 3]));
            }
        }
        // Top down: a garment hangs from its shoulders, and a Gauss–Seidel pass that meets the
        // constraints nearest the support first carries the support down the cloth in one pass.
        let top = |e: [u32; 2]| -(x[e[0] as usize].y.max(x[e[1] as usize].y));
        sides.sort_unstable_by(|a, b| {
            top(a.0)
                .total_cmp(&top(b.0))
                .then(a.0.cmp(&b.0))
                .then(a.1.cmp(&b.1))
        });
        let stretch = params.fabric.stretch_n_m;
        let bending = params.fabric.bending_n_m();
        let (mut edges, mut edge_rest, mut edge_compliance) = (Vec::new(), Vec::new(), Vec::new());
        let (mut hinges, mut hinge_rest, mut hinge_compliance) =
            (Vec::new(), Vec::new(), Vec::new());
        let mut fins = 0usize;
        let mut i = 0;
        while i < sides.len() {
            let mut j = i;
            while j < sides.len() && sides[j].0 == sides[i].0 {
                j += 1;
            }
            let [a, b] = sides[i].0;
            let run = &sides[i..j];
            let faces_area: f32 = run.iter().map(|s| area(&triangles[s.1 as usize])).sum();
            let len = x[a as usize].distance(x[b as usize]);
            edges.push([a, b]);
            edge_rest.push(len as f64);
            // E·A_e over L², A_e a third of the faces' area round the edge.
            let k =
                stretch as f64 * (faces_area as f64 / 3.0) / (len as f64 * len as f64).max(1e-12);
            edge_compliance.push(1.0 / k.max(1e-9));
            if run.len() == 2 {
                // Keep the edge's direction as the first face winds it, so θ's sign is the
                // same for every hinge.
                let t0 = triangles[run[0].1 as usize];
                let (s, e) = oriented(&t0, a, b);
                let (w0, w1) = (run[0].2, run[1].2);
                let h = [w0, w1, s, e];
                let theta = dihedral(h.map(|v| x[v as usize].as_dvec3())).0;
                // A sliver pair (area far below |e|²) would make its hinge rigid; its area is
                // taken as at least a quarter of |e|², as a fair pair of triangles has.
                let l2 = (len as f64).powi(2);
                let k = 3.0 * bending as f64 * l2 / (faces_area as f64).max(0.25 * l2).max(1e-12);
                hinges.push(h);
                hinge_rest.push(match params.rest {
                    RestShape::AsGiven => theta,
                    RestShape::Flat => 0.0,
                });
                hinge_compliance.push(1.0 / k.max(1e-15));
            } else if run.len() > 2 {
                fins += 1;
            }
            i = j;
        }
        if fins > 0 {
            repairs.push(format!(
                "{fins} edge{} shared by more than two triangles (fins): no bending across them",
                if fins == 1 { "" } else { "s" }
            ));
        }
        let mean_edge = edge_rest.iter().sum::<f64>() / edge_rest.len().max(1) as f64;
        let x: Vec<DVec3> = x.iter().map(|p| p.as_dvec3()).collect();
        Ok(Cloth {
            v: vec![DVec3::ZERO; n],
            prev: x.clone(),
            x,
            inv_mass,
            edges,
            edge_rest,
            edge_compliance,
            mean_edge,
            hinges,
            hinge_rest,
            hinge_compliance,
            followers,
            trims,
            triangles,
            repairs,
        })
    }

    /// Holds vertex `v` where it is (a pin: tests hang cloth from its corners).
    pub fn pin(&mut self, v: usize) {
        self.inv_mass[v] = 0.0;
        self.v[v] = DVec3::ZERO;
    }

    /// The vertices as they are now.
    pub fn positions(&self) -> Vec<Vec3> {
        self.x.iter().map(|p| p.as_vec3()).collect()
    }

    pub fn velocities(&self) -> Vec<Vec3> {
        self.v.iter().map(|v| v.as_vec3()).collect()
    }

    /// The triangles simulated (the garment's, less any degenerate ones).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Each edge's length over its rest length, minus one (strain), over the edges that have a
    /// rest length.
    pub fn strains(&self) -> Vec<f32> {
        self.edges
            .iter()
            .zip(&self.edge_rest)
            .filter(|(_, r)| **r > 1e-9)
            .map(|(e, &r)| (self.x[e[0] as usize].distance(self.x[e[1] as usize]) / r - 1.0) as f32)
            .collect()
    }

    /// The largest speed of any vertex (m/s).
    pub fn max_speed(&self) -> f32 {
        self.v.iter().map(|v| v.length()).fold(0.0, f64::max) as f32
    }

    /// Advances one frame (1 / `params.fps` s) against `body` (and its cached contacts).
    fn frame(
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
        let inv_h2 = 1.0 / (h * h);
        // No vertex moves more than half an edge in a substep: a step far too large for the
        // cloth slows its settling instead of tearing it apart.
        let max = (params.max_speed as f64).min(0.5 * self.mean_edge / h);
        for _ in 0..params.substeps {
            for i in 0..self.x.len() {
                if self.inv_mass[i] == 0.0 {
                    continue;
                }
                self.v[i] += gravity * h;
                self.prev[i] = self.x[i];
                self.x[i] += self.v[i] * h;
            }
            // Contact with friction on the motion the substep predicts (so friction holds
            // cloth where inertia would slide it, not where the cloth's own constraints pull
            // it), then the cloth's constraints, then contact again without friction so the
            // constraints leave nothing inside.
            let offset = params.skin_offset as f64;
            if let Some(b) = body.as_deref_mut() {
                let mu = params.fabric.friction as f64;
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, mu);
            }
            self.solve_edges(inv_h2);
            self.solve_hinges(inv_h2);
            if let Some(b) = body.as_deref_mut() {
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, 0.0);
            }
            for i in 0..self.x.len() {
                if self.inv_mass[i] == 0.0 {
                    continue;
                }
                let mut v = (self.x[i] - self.prev[i]) / h * damping;
                let s = v.length();
                if s > max {
                    v *= max / s;
                }
                self.v[i] = v;
            }
            if let Some(b) = body.as_deref_mut() {
                b.inelastic(&mut self.v);
            }
        }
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

    fn solve_edges(&mut self, inv_h2: f64) {
        for (e, &[a, b]) in self.edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            let (wa, wb) = (self.inv_mass[a], self.inv_mass[b]);
            let w = wa + wb;
            if w == 0.0 {
                continue;
            }
            let d = self.x[b] - self.x[a];
            let len = d.length();
            if len < 1e-9 {
                continue;
            }
            let c = len - self.edge_rest[e];
            let n = d / len;
            let dl = -c / (w + self.edge_compliance[e] * inv_h2);
            self.x[a] -= n * (wa * dl);
            self.x[b] += n * (wb * dl);
        }
    }

    fn solve_hinges(&mut self, inv_h2: f64) {
        for (k, h) in self.hinges.iter().enumerate() {
            let w = h.map(|v| self.inv_mass[v as usize]);
            if w.iter().sum::<f64>() == 0.0 {
                continue;
            }
            let p = h.map(|v| self.x[v as usize]);
            let (theta, grad) = dihedral(p);
            let Some(grad) = grad else {
                continue;
            };
            let mut c = theta - self.hinge_rest[k];
            // The short way round: an angle passing ±π is not a bend of 2π.
            if c > std::f64::consts::PI {
                c -= std::f64::consts::TAU;
            } else if c < -std::f64::consts::PI {
                c += std::f64::consts::TAU;
            }
            let denom: f64 = (0..4).map(|i| w[i] * grad[i].length_squared()).sum::<f64>()
                + self.hinge_compliance[k] * inv_h2;
            if denom < 1e-20 {
                continue;
            }
            let dl = -c / denom;
            for i in 0..4 {
                self.x[h[i] as usize] += grad[i] * (w[i] * dl);
            }
        }
    }
}

/// A small closed piece carried by a cloth vertex: its vertices keep their offsets from it.
struct Trim {
    anchor: u32,
    anchor_rest: Vec3,
    vertices: Vec<u32>,
    rest: Vec<Vec3>,
}

/// The triangles of cloth, and the vertices of each small closed piece (a connected part with
/// no rim and under 2 % of the triangles: a button).
fn split_trims(x: &[Vec3], triangles: Vec<[u32; 3]>) -> (Vec<[u32; 3]>, Vec<Vec<u32>>) {
    let mesh = TriMesh::new(x.to_vec(), triangles);
    let parts = mesh.connected_components();
    if parts.len() < 2 {
        return (mesh.triangles, Vec::new());
    }
    let total = mesh.triangles.len();
    let mut trim_face = vec![false; total];
    let mut trims = Vec::new();
    for faces in &parts {
        if faces.len() * 50 >= total {
            continue;
        }
        let piece = mesh.submesh(faces);
        if !piece.is_closed() {
            continue;
        }
        let mut vertices: Vec<u32> = faces
            .iter()
            .flat_map(|&f| mesh.triangles[f as usize])
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        for &f in faces {
            trim_face[f as usize] = true;
        }
        trims.push(vertices);
    }
    let cloth = mesh
        .triangles
        .iter()
        .zip(&trim_face)
        .filter(|(_, t)| !**t)
        .map(|(t, _)| *t)
        .collect();
    (cloth, trims)
}

/// (start, end) of edge {a, b} in the order triangle `t` winds it.
fn oriented(t: &[u32; 3], a: u32, b: u32) -> (u32, u32) {
    for k in 0..3 {
        if t[k] == a && t[(k + 1) % 3] == b {
            return (a, b);
        }
    }
    (b, a)
}

/// Edges shorter than this (m) are closed up before simulating.
const MERGE_EDGE: f32 = 0.001;

/// For each vertex, the vertex it is simulated as: the lowest of those joined to it by edges
/// shorter than [`MERGE_EDGE`] or lying at the same place (within 1 µm).
fn merged_vertices(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u32> {
    let n = x.len();
    let mut sets = crate::geom::mesh::UnionFind::new(n);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if a != b && x[a].distance(x[b]) < MERGE_EDGE {
                sets.union(a, b);
            }
        }
    }
    let key = |p: Vec3| {
        let q = (p * 1e6).round();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&v| (key(x[v as usize]), v));
    for w in order.windows(2) {
        if key(x[w[0] as usize]) == key(x[w[1] as usize]) {
            sets.union(w[0] as usize, w[1] as usize);
        }
    }
    let mut lowest = vec![u32::MAX; n];
    for v in 0..n {
        let r = sets.find(v);
        lowest[r] = lowest[r].min(v as u32);
    }
    (0..n).map(|v| lowest[sets.find(v)]).collect()
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct FrameTimes {
    pub median: f64,
    pub p95: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct BeforeAfter {
    pub before: f64,
    pub after: f64,
}

/// What a drape did.
#[derive(Clone, Debug, Serialize)]
pub struct DrapeReport {
    pub vertices: usize,
    pub frames: usize,
    pub ms_per_frame: FrameTimes,
    /// Garment vertices inside the body at the end (signed distance).
    pub vertices_inside_after: usize,
    /// The deepest any vertex was inside the body at any frame after the tenth (mm).
    pub deepest_inside_mm: f64,
    pub self_intersections_before: usize,
    pub self_intersections_after: usize,
    /// |length / rest length − 1| over the edges, in per cent.
    pub stretch_pct: Spread,
    /// Simulated seconds until no vertex moved faster than 1 cm/s on average over a tenth of a
    /// second (and none did again); `None` when it was still moving at the end.
    pub settled_after_s: Option<f64>,
    /// The fastest vertex at the end (mm/s), and the 99th percentile of the speeds.
    pub speed_at_end_mm_s: Spread,
    /// How far the garment's centroid came down (mm).
    pub centroid_drop_mm: f64,
    /// Mean signed distance of the garment's vertices from the skin (mm).
    pub mean_gap_mm: BeforeAfter,
    pub fabric: String,
    pub rest: RestShape,
    /// What was left out or mended to make the garment simulable.
    pub repairs: Vec<String>,
}

/// A draped garment: the mesh as it came to rest, and the report.
#[derive(Clone, Debug)]
pub struct Draped {
    pub mesh: TriMesh,
    pub report: DrapeReport,
}

/// Settled: no vertex faster than this (m/s), on average over [`SETTLE_WINDOW`] frames (the
/// solver's own tremble about its rest, a few mm/s from substep to substep, averages out; a
/// garment still sliding or swinging does not).
pub const SETTLED_SPEED: f32 = 0.01;
pub const SETTLE_WINDOW: usize = 6;

/// A drape as a job: one frame a unit, `frames` in all.
pub struct DrapeJob {
    garment: TriMesh,
    cloth: Cloth,
    body: Option<BodyContact>,
    params: DrapeParams,
    frames: usize,
    frame: usize,
    ms: Vec<f64>,
    deepest_after_10: f32,
    last_moving: Option<usize>,
    /// The last frame a settling window ended.
    last_check: usize,
    /// The positions at the start of the current settling window.
    window_start: Vec<Vec3>,
    gap_before: f64,
    centroid_before: Vec3,
    intersections_before: usize,
}

/// Self-intersecting pairs are counted up to this many.
const INTERSECTION_LIMIT: usize = 100_000;

impl DrapeJob {
    /// A drape of `garment` on `body` (none: in free fall, or hung from pins) for `seconds`.
    pub fn new(
        garment: TriMesh,
        body: Option<&TriMesh>,
        params: DrapeParams,
        seconds: f32,
    ) -> Result<DrapeJob, DrapeError> {
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
            return Err(DrapeError::Params(format!(
                "{seconds} s of simulation; give 0–600 s"
            )));
        }
        let cloth = Cloth::new(&garment, &params)?;
        let body = body.map(|b| BodyContact::new(b, garment.positions.len()));
        let gap_before = body
            .as_ref()
            .map_or(0.0, |b| mean_gap_mm(b.skin(), &garment.positions));
        let simulated = TriMesh::new(garment.positions.clone(), cloth.triangles.clone());
        Ok(DrapeJob {
            frames: (seconds * params.fps).round().max(1.0) as usize,
            centroid_before: centroid(&garment.positions),
            intersections_before: crate::geom::intersect::self_intersections(
                &simulated,
                INTERSECTION_LIMIT,
            )
            .len(),
            garment,
            cloth,
            body,
            params,
            frame: 0,
            ms: Vec::new(),
            deepest_after_10: 0.0,
            last_moving: None,
            window_start: Vec::new(),
            last_check: 0,
            gap_before,
        })
    }

    /// The cloth, to pin vertices before the first step or to look at it while it moves.
    pub fn cloth_mut(&mut self) -> &mut Cloth {
        &mut self.cloth
    }

    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// The garment's vertices as they are now.
    pub fn positions(&self) -> Vec<Vec3> {
        self.cloth.positions()
    }

    fn advance(&mut self) -> Result<(), DrapeError> {
        let t = std::time::Instant::now();
        self.cloth
            .frame(self.body.as_mut(), &self.params, self.frame)?;
        self.ms.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(b) = &self.body {
            // The refresh saw the state the last frame left.
            if self.frame > 10 {
                self.deepest_after_10 = self.deepest_after_10.max(b.deepest_inside);
            }
        }
        if self.frame.is_multiple_of(SETTLE_WINDOW) {
            let now = self.cloth.positions();
            if !self.window_start.is_empty() {
                let seconds = SETTLE_WINDOW as f32 / self.params.fps;
                let fastest = now
                    .iter()
                    .zip(&self.window_start)
                    .map(|(a, b)| a.distance(*b))
                    .fold(0.0f32, f32::max)
                    / seconds;
                if fastest >= SETTLED_SPEED {
                    self.last_moving = Some(self.frame);
                }
                self.last_check = self.frame;
            }
            self.window_start = now;
        }
        self.frame += 1;
        Ok(())
    }

    fn finish(&mut self) -> Draped {
        let x = self.cloth.positions().to_vec();
        let mut mesh = self.garment.clone();
        mesh.positions = x.clone();
        mesh.normals = None;
        let mesh = mesh.with_vertex_normals();
        let (inside, deepest_now, gap_after) = match &self.body {
            Some(b) => {
                let d = b.skin().distances(&x);
                let inside = d.iter().filter(|&&d| d < 0.0).count();
                let deepest = d.iter().fold(0.0f32, |m, &d| m.max(-d));
                (inside, deepest, mean_gap_mm(b.skin(), &x))
            }
            None => (0, 0.0, 0.0),
        };
        if self.frame > 10 {
            self.deepest_after_10 = self.deepest_after_10.max(deepest_now);
        }
        let mut strain: Vec<f64> = self
            .cloth
            .strains()
            .iter()
            .map(|s| s.abs() as f64 * 100.0)
            .collect();
        strain.sort_by(f64::total_cmp);
        let q = |v: &[f64], f: f64| {
            if v.is_empty() {
                0.0
            } else {
                v[((v.len() - 1) as f64 * f).round() as usize]
            }
        };
        let mut ms = self.ms.clone();
        ms.sort_by(f64::total_cmp);
        let dt = 1.0 / self.params.fps as f64;
        let simulated = TriMesh::new(x.clone(), self.cloth.triangles.clone());
        Draped {
            report: DrapeReport {
                vertices: x.len(),
                frames: self.frame,
                ms_per_frame: FrameTimes {
                    median: q(&ms, 0.5),
                    p95: q(&ms, 0.95),
                },
                vertices_inside_after: inside,
                deepest_inside_mm: self.deepest_after_10 as f64 * 1000.0,
                self_intersections_before: self.intersections_before,
                self_intersections_after: crate::geom::intersect::self_intersections(
                    &simulated,
                    INTERSECTION_LIMIT,
                )
                .len(),
                stretch_pct: Spread {
                    mean: strain.iter().sum::<f64>() / strain.len().max(1) as f64,
                    p95: q(&strain, 0.95),
                    max: strain.last().copied().unwrap_or(0.0),
                },
                // Settled when a still window followed the last moving one: at the end of the
                // last moving window.
                settled_after_s: match self.last_moving {
                    None if self.last_check > 0 => Some(0.0),
                    None => None,
                    Some(f) if f < self.last_check => Some(f as f64 * dt),
                    Some(_) => None,
                },
                speed_at_end_mm_s: {
                    let mut v: Vec<f64> = self
                        .cloth
                        .velocities()
                        .iter()
                        .map(|v| v.length() as f64 * 1000.0)
                        .collect();
                    v.sort_by(f64::total_cmp);
                    Spread {
                        mean: v.iter().sum::<f64>() / v.len().max(1) as f64,
                        p95: q(&v, 0.99),
                        max: v.last().copied().unwrap_or(0.0),
                    }
                },
                centroid_drop_mm: (self.centroid_before.y - centroid(&x).y) as f64 * 1000.0,
                mean_gap_mm: BeforeAfter {
                    before: self.gap_before,
                    after: gap_after,
                },
                fabric: self.params.fabric.name.clone(),
                rest: self.params.rest,
                repairs: self.cloth.repairs.clone(),
            },
            mesh,
        }
    }
}

fn centroid(x: &[Vec3]) -> Vec3 {
    x.iter().fold(Vec3::ZERO, |a, &b| a + b) / x.len().max(1) as f32
}

/// Mean signed distance of `x` from the skin (mm).
fn mean_gap_mm(skin: &SignedBvh, x: &[Vec3]) -> f64 {
    let d = skin.distances(x);
    d.iter()
        .filter(|d| d.is_finite())
        .map(|&d| d as f64)
        .sum::<f64>()
        / d.len().max(1) as f64
        * 1000.0
}

impl Job for DrapeJob {
    type Output = Result<Draped, DrapeError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        while self.frame < self.frames {
            if !budget.take() {
                return Step::Working(Progress {
                    done: self.frame as u64,
                    total: self.frames as u64,
                    stage: "draping",
                });
            }
            if let Err(e) = self.advance() {
                self.frame = self.frames;
                return Step::Done(Err(e));
            }
        }
        Step::Done(Ok(self.finish()))
    }
}
