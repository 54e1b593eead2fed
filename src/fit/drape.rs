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
//! - **bending per pair of triangles** with a rest curvature: the quadratic bending model
//!   (Bergou, Wardetzky, Harmon, Zorin & Grinspun 2006): each hinge's curvature vector
//!   Σ Kᵢ xᵢ, with weights K from its rest shape unfolded flat, so |Σ Kᵢ xᵢ| ≈ |e| θ, held with
//!   compliance (A₁ + A₂) / (3 B), the discrete-shell energy of rigidity B (Grinspun et al.
//!   2003) for small bends. A rest shape that is not flat keeps its curvature along the
//!   hinge's normal (the projective-dynamics bending of Bouaziz, Martin, Liu, Kavan & Pauly
//!   2014). Chosen over a constraint on the dihedral angle itself, which was here first, on
//!   measurement: the constraint is linear, so a step is a weighted sum with no trigonometry
//!   (the cardigan's frame went from 140 to 38 ms), and it has no singular gradient, where the
//!   dihedral constraint on a generated cardigan's needle triangles trembled at 3.7 m/s;
//! - **seams**: vertices that coincide in the dressed garment (the two sides of a sewn seam
//!   between separate pieces) are simulated as one, so they stay closed; a separate piece whose
//!   rim runs within 3 mm of another's (a collar on its neckline) is sewn on there;
//! - **buttons**: a small closed piece is carried by the cloth vertex under it; a button and its
//!   loop on the two sides of an opening (the 大襟's placket) fasten it, their anchors held at
//!   their dressed distance, so the front flap does not fall open;
//! - **contact with the body**: the body's signed distance (`geom::bvh::SignedBvh`), queried
//!   once a frame per vertex near the body (the distance is 1-Lipschitz, so a vertex far from
//!   the skin is not asked again until it has moved that far), and each substep every such
//!   vertex kept `skin_offset` (3 mm, as the dressing) outside the tangent plane of its closest
//!   skin point, before the cloth's constraints and after them, then Coulomb friction on the
//!   substep's whole tangential motion bounded by μ times the substep's normal push (Macklin
//!   et al. 2014, "Unified particle physics", §6), so cloth rests on the shoulders instead of
//!   sliding. (Friction on the predicted motion alone, before the constraints, let a sheet on a
//!   sphere creep at 2 mm/s and never settle.)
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
    /// Each hinge's weights K: Σ Kᵢ xᵢ is its curvature vector (zero when it lies flat as at
    /// rest), |Σ Kᵢ xᵢ| ≈ |e| θ for a small bend θ.
    hinge_k: Vec<[f64; 4]>,
    /// The rest curvature along the hinge's normal (0 for a flat rest).
    hinge_rest: Vec<f64>,
    hinge_compliance: Vec<f64>,
    /// Per frame: each constraint's step with this frame's masses and step size folded in
    /// (one stream of memory per pass, no division by a denominator in the substeps).
    edge_steps: Vec<EdgeStep>,
    hinge_steps: Vec<HingeStep>,
    /// Vertices simulated as another (merged): (vertex, the one it follows, its offset).
    followers: Vec<(u32, u32, DVec3)>,
    trims: Vec<Trim>,
    /// Buttons fastened across an opening: two cloth vertices held at their dressed distance.
    ties: Vec<([u32; 2], f64)>,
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
        // A vertex only on needle triangles (a corner nearly on the opposite edge, which
        // marching cubes and cutting leave) would weigh almost nothing, and a particle of almost
        // no mass between heavy ones is what XPBD handles worst: every vertex weighs at least
        // `MIN_MASS_SHARE` of the mean (the garment's mass grows by well under 1 %).
        let (sum, count) = mass
            .iter()
            .filter(|&&m| m > 0.0)
            .fold((0.0f64, 0usize), |(s, c), &m| (s + m as f64, c + 1));
        let floor = MIN_MASS_SHARE * sum / count.max(1) as f64;
        // Vertices on no triangle of cloth do not move of themselves.
        let inv_mass: Vec<f64> = mass
            .iter()
            .map(|&m| {
                if m > 0.0 {
                    1.0 / (m as f64).max(floor)
                } else {
                    0.0
                }
            })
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
        let mut ties = fastenings(&x, &triangles, &trims);
        if !ties.is_empty() {
            repairs.push(format!(
                "{} button{} fastened across the opening",
                ties.len(),
                if ties.len() == 1 { "" } else { "s" }
            ));
        }
        let (mut sewn, pieces) = sewn_on(&x, &triangles);
        for t in &mut sewn {
            t.0 = [t.0[0].min(t.0[1]), t.0[0].max(t.0[1])];
        }
        // A collar's rim within the placket's reach of its neckline is found by both: one tie
        // a pair, the sewing's.
        let sewn_pairs: std::collections::HashSet<[u32; 2]> = sewn.iter().map(|t| t.0).collect();
        let mut closed = placket_closed(&x, &triangles);
        closed.retain(|t| !sewn_pairs.contains(&t.0));
        if !closed.is_empty() {
            repairs.push(format!(
                "an opening's two edges lying within {} mm of each other (a placket's slit) held as they lie, at {} points",
                PLACKET_REACH * 1000.0,
                closed.len()
            ));
        }
        ties.extend(closed);
        if !sewn.is_empty() {
            repairs.push(format!(
                "{pieces} piece{} lying along another's edge (a collar on its neckline) sewn on at {} points",
                if pieces == 1 { "" } else { "s" },
                sewn.len()
            ));
        }
        ties.extend(sewn);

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
        let (mut hinges, mut hinge_k, mut hinge_rest, mut hinge_compliance) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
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
                let p = h.map(|v| x[v as usize].as_dvec3());
                if let Some(k) = bending_weights(p) {
                    // A sliver pair (area far below |e|²) would make its hinge rigid; its area
                    // is taken as at least a quarter of |e|², as a fair pair of triangles has.
                    let l2 = (len as f64).powi(2);
                    let stiff =
                        3.0 * bending as f64 / (faces_area as f64).max(0.25 * l2).max(1e-12);
                    hinges.push(h);
                    hinge_k.push(k);
                    hinge_rest.push(match params.rest {
                        RestShape::AsGiven => curvature(p, &k).dot(hinge_normal(p)),
                        RestShape::Flat => 0.0,
                    });
                    hinge_compliance.push(1.0 / stiff.max(1e-15));
                }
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
        let order = interleaved(&edges);
        let (edges, edge_rest, edge_compliance) = (
            permuted(&edges, &order),
            permuted(&edge_rest, &order),
            permuted(&edge_compliance, &order),
        );
        let order = interleaved(&hinges);
        let (hinges, hinge_k, hinge_rest, hinge_compliance) = (
            permuted(&hinges, &order),
            permuted(&hinge_k, &order),
            permuted(&hinge_rest, &order),
            permuted(&hinge_compliance, &order),
        );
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
            edge_steps: Vec::new(),
            hinge_steps: Vec::new(),
            hinges,
            hinge_k,
            hinge_rest,
            hinge_compliance,
            followers,
            trims,
            ties,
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

    /// Moves the cloth to `positions` (one per garment vertex), at rest there; its rest shape
    /// stays the one it was built with, so it relaxes back towards it from there (the dressing
    /// skinned into a pose: the skinning's stretch is not taken for the cloth's own shape).
    pub fn place(&mut self, positions: &[Vec3]) -> Result<(), DrapeError> {
        if positions.len() != self.x.len() {
            return Err(DrapeError::Params(format!(
                "{} start positions for a garment of {} vertices",
                positions.len(),
                self.x.len()
            )));
        }
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(DrapeError::Params(format!(
                "the start of vertex {index} is not a finite number"
            )));
        }
        for (i, p) in positions.iter().enumerate() {
            self.x[i] = p.as_dvec3();
            self.prev[i] = self.x[i];
            self.v[i] = DVec3::ZERO;
        }
        for &(v, r, offset) in &self.followers {
            self.x[v as usize] = self.x[r as usize] + offset;
        }
        Ok(())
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
        self.prepare(inv_h2);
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
            // Contact on the motion the substep predicts, then the cloth's constraints, then
            // contact again so the constraints leave nothing inside, with friction on the
            // substep's whole tangential motion.
            let offset = params.skin_offset as f64;
            if let Some(b) = body.as_deref_mut() {
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, 0.0);
            }
            self.solve_edges();
            self.solve_ties();
            self.solve_hinges();
            if let Some(b) = body.as_deref_mut() {
                let mu = params.fabric.friction as f64;
                b.project(&mut self.x, &self.prev, &self.inv_mass, offset, mu);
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

    /// Stretch: each edge back towards its rest length, one XPBD step.
    fn solve_edges(&mut self) {
        for e in &self.edge_steps {
            let (a, b) = (e.a as usize, e.b as usize);
            let d = self.x[b] - self.x[a];
            let len = d.length();
            if len < 1e-9 {
                continue;
            }
            let corr = d * ((len - e.rest) / len);
            self.x[a] += corr * e.ca;
            self.x[b] -= corr * e.cb;
        }
    }

    /// Fastened buttons hold their two sides at the dressed distance, with no give.
    fn solve_ties(&mut self) {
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
    /// can change them between frames), the compliance over h² and each hinge's normal now.
    fn prepare(&mut self, inv_h2: f64) {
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
        self.hinge_steps.clear();
        for (k, h) in self.hinges.iter().enumerate() {
            let kw = self.hinge_k[k];
            let wi = h.map(|v| w[v as usize]);
            let denom: f64 = (0..4).map(|i| wi[i] * kw[i] * kw[i]).sum::<f64>()
                + self.hinge_compliance[k] * inv_h2;
            if denom < 1e-20 || wi.iter().all(|&m| m == 0.0) {
                continue;
            }
            // A flat rest needs no normal.
            let normal = if self.hinge_rest[k] == 0.0 {
                DVec3::ZERO
            } else {
                hinge_normal(h.map(|v| self.x[v as usize]))
            };
            self.hinge_steps.push(HingeStep {
                v: *h,
                k: kw,
                c: std::array::from_fn(|i| wi[i] * kw[i] / denom),
                rest: normal * self.hinge_rest[k],
            });
        }
    }

    /// Bending: each hinge's curvature vector Σ Kᵢ xᵢ held to its rest curvature along the
    /// hinge's normal, one XPBD step of a linear constraint (its gradient is Kᵢ, constant).
    fn solve_hinges(&mut self) {
        for h in &self.hinge_steps {
            let [a, b, c, d] = h.v.map(|v| v as usize);
            let curv =
                self.x[a] * h.k[0] + self.x[b] * h.k[1] + self.x[c] * h.k[2] + self.x[d] * h.k[3]
                    - h.rest;
            self.x[a] -= curv * h.c[0];
            self.x[b] -= curv * h.c[1];
            self.x[c] -= curv * h.c[2];
            self.x[d] -= curv * h.c[3];
        }
    }
}

/// An order of `constraints` (each a set of vertices) close to the given one (no constraint
/// moves more than [`INTERLEAVE_LOOKAHEAD`] places) in which none shares a vertex with the
/// [`INTERLEAVE_GAP`] before it: a Gauss–Seidel pass in that order keeps the top-down sweep
/// but no step waits on the one before it to store its vertices (the pass is bound by that
/// wait in the mesh's own order).
fn interleaved<const N: usize>(constraints: &[[u32; N]]) -> Vec<usize> {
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

const INTERLEAVE_LOOKAHEAD: usize = 64;
const INTERLEAVE_GAP: usize = 8;

fn permuted<T: Copy>(items: &[T], order: &[usize]) -> Vec<T> {
    order.iter().map(|&i| items[i]).collect()
}

/// An edge's XPBD step for a frame: `x[a] += Δ ca`, `x[b] −= Δ cb` with Δ the edge vector
/// times its strain.
struct EdgeStep {
    a: u32,
    b: u32,
    rest: f64,
    ca: f64,
    cb: f64,
}

/// A hinge's XPBD step for a frame: `x[vᵢ] −= cᵢ (Σ kⱼ x[vⱼ] − rest)`.
struct HingeStep {
    v: [u32; 4],
    k: [f64; 4],
    c: [f64; 4],
    rest: DVec3,
}

/// The weights of the quadratic bending model (Bergou, Wardetzky, Harmon, Zorin & Grinspun
/// 2006, "A quadratic bending model for inextensible surfaces") for a hinge `[wing0, wing1,
/// edge start, edge end]`, from its intrinsic shape (edge length, each wing's place along and
/// off the edge) unfolded flat: the one combination K with Σ Kᵢ = 0 and Σ Kᵢ xᵢ = 0 for the
/// unfolded hinge, scaled so a wing turned by a small angle δ about the edge moves Σ Kᵢ xᵢ by
/// |e| δ. `None` for a hinge with a wing on its edge's line.
fn bending_weights(p: [DVec3; 4]) -> Option<[f64; 4]> {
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
fn curvature(p: [DVec3; 4], k: &[f64; 4]) -> DVec3 {
    p[0] * k[0] + p[1] * k[1] + p[2] * k[2] + p[3] * k[3]
}

/// The hinge's normal: the unit sum of its two faces' normals, each face wound as the first
/// face winds the edge (start → end, then wing 0; end → start, then wing 1).
fn hinge_normal(p: [DVec3; 4]) -> DVec3 {
    let [w0, w1, s, e] = p;
    let n0 = (e - s).cross(w0 - s).normalize_or_zero();
    let n1 = (s - e).cross(w1 - e).normalize_or_zero();
    (n0 + n1).normalize_or_zero()
}

/// A small closed piece carried by a cloth vertex: its vertices keep their offsets from it.
struct Trim {
    anchor: u32,
    anchor_rest: Vec3,
    vertices: Vec<u32>,
    rest: Vec<Vec3>,
}

/// Buttons that fasten an opening: two trims (a button and its loop, the two discs of a 盘扣)
/// whose centres lie within [`FASTEN_REACH`] of each other but whose anchors are far apart
/// along the cloth (more than [`FASTEN_DETOUR`] times their straight distance: the two sides of
/// a placket's slit) hold their anchors together at the dressed distance. Without them the
/// 大襟's flap of a cardigan falls open and the garment slides off a shoulder.
fn fastenings(x: &[Vec3], triangles: &[[u32; 3]], trims: &[Trim]) -> Vec<([u32; 2], f64)> {
    if trims.len() < 2 {
        return Vec::new();
    }
    let next = edge_graph(x, triangles);
    let centre = |t: &Trim| t.rest.iter().sum::<Vec3>() / t.rest.len().max(1) as f32;
    let mut ties = Vec::new();
    let mut used = vec![false; trims.len()];
    for i in 0..trims.len() {
        if used[i] {
            continue;
        }
        // The nearest other trim is this one's partner.
        let ci = centre(&trims[i]);
        let Some((j, d)) = (0..trims.len())
            .filter(|&j| j != i && !used[j])
            .map(|j| (j, centre(&trims[j]).distance(ci)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            continue;
        };
        let (a, b) = (trims[i].anchor, trims[j].anchor);
        if d > FASTEN_REACH || a == b {
            continue;
        }
        let straight = x[a as usize].distance(x[b as usize]);
        let along = along_cloth(&next, a, b, FASTEN_DETOUR * straight.max(0.005));
        if along.is_none() {
            used[i] = true;
            used[j] = true;
            ties.push(([a, b], straight as f64));
        }
    }
    ties
}

/// Separate pieces of cloth whose rims run alongside each other within [`SEW_REACH`] (a collar
/// grown 1 mm above its neckline, a sleeve set against its armhole) are sewn together there:
/// each rim vertex of the smaller piece held at its dressed distance from the nearest rim
/// vertex of the larger. Without it a collar slides off the neck on its own. Returns the ties
/// and how many pieces were sewn on.
fn sewn_on(x: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<([u32; 2], f64)>, usize) {
    let mesh = TriMesh::new(x.to_vec(), triangles.to_vec());
    let mut parts = mesh.connected_components();
    if parts.len() < 2 {
        return (Vec::new(), 0);
    }
    let rim = mesh.boundary_vertices();
    let rim_of = |faces: &[u32]| {
        let mut v: Vec<u32> = faces
            .iter()
            .flat_map(|&f| triangles[f as usize])
            .filter(|&v| rim[v as usize])
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    parts.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let rims: Vec<Vec<u32>> = parts.iter().map(|p| rim_of(p)).collect();
    let mut ties = Vec::new();
    let mut pieces = 0;
    for small in 1..rims.len() {
        let before = ties.len();
        for large in 0..small {
            if rims[large].is_empty() {
                continue;
            }
            let tree = crate::geom::kdtree::KdTree::new(
                &rims[large]
                    .iter()
                    .map(|&v| x[v as usize])
                    .collect::<Vec<_>>(),
            );
            for &v in &rims[small] {
                if let Some((i, d)) = tree.nearest(x[v as usize], SEW_REACH) {
                    ties.push(([v, rims[large][i as usize]], d as f64));
                }
            }
        }
        if ties.len() > before {
            pieces += 1;
        }
    }
    (ties, pieces)
}

/// Rims of two pieces this close (m) are sewn together.
const SEW_REACH: f32 = 0.003;

/// Each vertex's neighbours along the mesh's edges, with the edges' lengths.
fn edge_graph(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec<(u32, f32)>> {
    let mut next: Vec<Vec<(u32, f32)>> = vec![Vec::new(); x.len()];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let l = x[a as usize].distance(x[b as usize]);
            next[a as usize].push((b, l));
            next[b as usize].push((a, l));
        }
    }
    next
}

/// An opening whose two edges lie within [`PLACKET_REACH`] of each other all along (the
/// 大襟's placket, cut as a narrow slit from the neck to the side) is held as it lies: each rim
/// vertex tied at its dressed distance to the nearest rim vertex across the opening (far
/// along the cloth, as [`fastenings`] tells the sides apart). On the garment the right front
/// overlaps the left there and the buttons hold it; without the ties the slit gapes open
/// between the buttons and shows the lining side.
fn placket_closed(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<([u32; 2], f64)> {
    let rim = TriMesh::new(x.to_vec(), triangles.to_vec()).boundary_vertices();
    let rims: Vec<u32> = (0..x.len() as u32).filter(|&v| rim[v as usize]).collect();
    if rims.len() < 2 {
        return Vec::new();
    }
    let next = edge_graph(x, triangles);
    let tree =
        crate::geom::kdtree::KdTree::new(&rims.iter().map(|&v| x[v as usize]).collect::<Vec<_>>());
    let mut ties = Vec::new();
    let mut near = Vec::new();
    for &v in &rims {
        tree.nearest_k_within(x[v as usize], 8, PLACKET_REACH * PLACKET_REACH, &mut near);
        near.sort_by(|a, b| a.1.total_cmp(&b.1));
        for &(i, d2) in &near {
            let u = rims[i as usize];
            if u == v {
                continue;
            }
            let d = d2.sqrt();
            if along_cloth(&next, v, u, FASTEN_DETOUR * d.max(0.002)).is_none() {
                ties.push(([v.min(u), v.max(u)], d as f64));
                break;
            }
        }
    }
    ties.sort_unstable_by_key(|t| t.0);
    ties.dedup_by_key(|t| t.0);
    ties
}

/// The two edges of an opening this close (m) are a placket's.
const PLACKET_REACH: f32 = 0.008;

/// Two trims this close (m, centre to centre) may be a button and its loop.
const FASTEN_REACH: f32 = 0.03;
/// Anchors farther apart along the cloth than this many times their straight distance are on
/// two sides of an opening.
const FASTEN_DETOUR: f32 = 3.0;

/// The distance along the mesh's edges from `a` to `b`, if it is under `limit`.
fn along_cloth(next: &[Vec<(u32, f32)>], a: u32, b: u32, limit: f32) -> Option<f32> {
    use std::cmp::Reverse;
    use std::collections::{BinaryHeap, HashMap};
    let mut best: HashMap<u32, f32> = HashMap::from([(a, 0.0)]);
    let mut heap = BinaryHeap::from([(Reverse(0u32), a)]);
    while let Some((Reverse(d), v)) = heap.pop() {
        let d = f32::from_bits(d);
        if v == b {
            return Some(d);
        }
        if d > best.get(&v).copied().unwrap_or(f32::INFINITY) {
            continue;
        }
        for &(w, l) in &next[v as usize] {
            let e = d + l;
            if e < limit && e < best.get(&w).copied().unwrap_or(f32::INFINITY) {
                best.insert(w, e);
                // Non-negative floats order as their bits do.
                heap.push((Reverse(e.to_bits()), w));
            }
        }
    }
    None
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

/// No cloth vertex weighs less than this share of the mean vertex.
const MIN_MASS_SHARE: f64 = 0.2;

/// Edges shorter than this (m) are closed up before simulating.
const MERGE_EDGE: f32 = 0.0025;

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
    /// Each vertex's signed distance to the body's skin at the end (m; empty with no body).
    pub gap: Vec<f32>,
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

    /// The same drape started from `positions` instead of the garment's own (which stay its
    /// rest shape): the dressing skinned into a pose, relaxing on the posed body. The report's
    /// "before" figures are then the start's.
    pub fn starting_at(mut self, positions: &[Vec3]) -> Result<DrapeJob, DrapeError> {
        self.cloth.place(positions)?;
        let start = self.cloth.positions();
        self.centroid_before = centroid(&start);
        if let Some(b) = &self.body {
            self.gap_before = mean_gap_mm(b.skin(), &start);
        }
        let simulated = TriMesh::new(start, self.cloth.triangles.clone());
        self.intersections_before =
            crate::geom::intersect::self_intersections(&simulated, INTERSECTION_LIMIT).len();
        Ok(self)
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
        let gap = self
            .body
            .as_ref()
            .map_or_else(Vec::new, |b| b.skin().distances(&x));
        let inside = gap.iter().filter(|&&d| d < 0.0).count();
        let deepest_now = gap.iter().fold(0.0f32, |m, &d| m.max(-d));
        let gap_after = if self.body.is_some() {
            mean_mm(&gap)
        } else {
            0.0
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
            gap,
        }
    }
}

fn centroid(x: &[Vec3]) -> Vec3 {
    x.iter().fold(Vec3::ZERO, |a, &b| a + b) / x.len().max(1) as f32
}

/// Mean signed distance of `x` from the skin (mm).
fn mean_gap_mm(skin: &SignedBvh, x: &[Vec3]) -> f64 {
    mean_mm(&skin.distances(x))
}

/// The mean of the finite distances `d` (m), in mm.
fn mean_mm(d: &[f32]) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn turn_wing(p: [DVec3; 4], angle: f64) -> [DVec3; 4] {
        let axis = (p[3] - p[2]).normalize();
        let q = glam::DQuat::from_axis_angle(axis, angle);
        let mut out = p;
        out[0] = p[2] + q * (p[0] - p[2]);
        out
    }

    /// The bending weights vanish on the flat hinge and on any rigid motion of it, and a wing
    /// turned by δ about the edge moves the curvature vector by |e| δ.
    #[test]
    fn bending_weights_measure_the_bend() {
        let flat = [
            DVec3::new(0.3, 0.7, 0.0),
            DVec3::new(0.8, -0.4, 0.0),
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.2, 0.1, 0.0),
        ];
        let k = bending_weights(flat).unwrap();
        assert!(curvature(flat, &k).length() < 1e-12);
        let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
        let moved = flat.map(|p| q * p + DVec3::new(4.0, -2.0, 7.0));
        assert!(curvature(moved, &k).length() < 1e-9);
        let len = (flat[3] - flat[2]).length();
        for delta in [1e-3, 1e-2, 0.1] {
            let c = curvature(turn_wing(flat, delta), &k).length();
            assert!(
                (c / (len * delta) - 1.0).abs() < 0.01,
                "δ {delta}: {c} against {}",
                len * delta
            );
        }
        // Folded the other way, the curvature along the hinge's normal changes sign.
        let up = turn_wing(flat, 0.2);
        let down = turn_wing(flat, -0.2);
        let s = |p| curvature(p, &k).dot(hinge_normal(p));
        assert!(s(up) * s(down) < 0.0, "{} {}", s(up), s(down));
        // A wing on the edge's line has no weights.
        let mut needle = flat;
        needle[0] = DVec3::new(0.5, 0.0, 0.0);
        needle[3] = DVec3::new(1.2, 0.0, 0.0);
        assert!(bending_weights(needle).is_none());
    }

    /// A sheet (5 mm grid) with a slit cut up from its middle: the slit's two edges, `gap`
    /// apart, are separate rim vertices above the slit's foot. Returns the sheet and, for each
    /// row above the foot, the two vertices facing each other across the slit.
    fn slit_sheet(gap: f32) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<(u32, u32)>) {
        let (n, h, s, foot) = (41usize, 0.005f32, 20usize, 10usize);
        let mut x = Vec::new();
        let mut id = vec![vec![0u32; n]; n];
        for (j, row) in id.iter_mut().enumerate() {
            for (i, v) in row.iter_mut().enumerate() {
                let shift = if i == s && j > foot { -gap / 2.0 } else { 0.0 };
                *v = x.len() as u32;
                x.push(Vec3::new(i as f32 * h + shift, j as f32 * h, 0.0));
            }
        }
        // The right edge of the slit: a second vertex beside each left-edge one.
        let mut twin = vec![None; n];
        let mut facing = Vec::new();
        for (j, t) in twin.iter_mut().enumerate().skip(foot + 1) {
            *t = Some(x.len() as u32);
            facing.push((id[j][s], x.len() as u32));
            x.push(Vec3::new(s as f32 * h + gap / 2.0, j as f32 * h, 0.0));
        }
        let at = |i: usize, j: usize, right: bool| match twin[j] {
            Some(t) if i == s && right => t,
            _ => id[j][i],
        };
        let mut triangles = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let right = i >= s;
                let (a, b) = (at(i, j, right), at(i + 1, j, right));
                let (c, d) = (at(i, j + 1, right), at(i + 1, j + 1, right));
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
        }
        (x, triangles, facing)
    }

    /// A narrow slit is held closed edge to edge, at its width, wherever its two edges are far
    /// apart along the cloth (not next to the slit's foot, where the way round is short); a
    /// wide opening and the sheet's outer rim are left alone.
    #[test]
    fn a_placket_slit_is_held_as_it_lies() {
        let gap = 0.004;
        let (x, triangles, facing) = slit_sheet(gap);
        let ties = placket_closed(&x, &triangles);
        let middle = 0.1;
        for &([a, b], d) in &ties {
            let (p, q) = (x[a as usize], x[b as usize]);
            assert!(
                (p.x - middle) * (q.x - middle) < 0.0,
                "tie {p}–{q} is not across the slit"
            );
            assert!((d - p.distance(q) as f64).abs() < 1e-6 && d <= PLACKET_REACH as f64);
        }
        // Along the cloth, the way round the foot is over three times the gap from the second
        // row up: each of those rows is tied straight across.
        let straight = |&(l, r): &(u32, u32)| {
            ties.iter()
                .any(|&(t, d)| t == [l.min(r), l.max(r)] && (d - gap as f64).abs() < 1e-6)
        };
        assert!(!straight(&facing[0]));
        assert!(facing[1..].iter().all(straight), "{ties:?}");
        // A slot two cells (10 mm) wide cut up the same sheet: an opening, not a placket.
        let (n, h) = (41usize, 0.005f32);
        let x: Vec<Vec3> = (0..n * n)
            .map(|k| Vec3::new((k % n) as f32 * h, (k / n) as f32 * h, 0.0))
            .collect();
        let mut triangles = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                if (20..22).contains(&i) && j >= 10 {
                    continue;
                }
                let a = (j * n + i) as u32;
                let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
                triangles.extend([[a, b, d], [a, d, c]]);
            }
        }
        assert!(placket_closed(&x, &triangles).is_empty());
    }
}
