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
//!   swept top down and the upper half of the edges swept again each substep (the solver's
//!   lag piles up as stretch where the cloth bears the most, near what holds it: the second
//!   sweep took the loose M cardigan's stretch p95 from 3.2 % to 1.9 % for a sixth more of a
//!   frame),
//!   the energy of a membrane of that stiffness. (Each step's strain factor is taken as
//!   (|d|² − r²) / (|d|² + r²), first-order exact and zero at rest, for a division where the
//!   exact (|d| − r) / |d| needs a square root as well: see `simd::edge_pass`.) A triangle's three edges hold its shape, so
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
//!   rim runs within 3 mm of another's (a collar on its neckline) is joined to it there the
//!   same way, so the seam bends as cloth;
//! - **buttons**: a small closed piece is carried by the cloth vertex under it; a button and its
//!   loop on the two sides of an opening (the 大襟's placket) fasten it, their anchors held at
//!   their dressed distance, so the front flap does not fall open. The ties (and a placket's
//!   slit held as it lies) are hard and solved after the edges' sweeps, so the edges round
//!   them take up what the ties undo: the two are iterated together once more each substep
//!   (`TIE_ROUNDS`; the loose M cardigan's longest stretch, at the top of its slit, went from
//!   62 % to 30 %, now at the back of the neck, for a few per cent more a frame);
//! - **contact with the body**: the body's signed distance (`geom::bvh::SignedBvh`), queried
//!   once a frame per vertex near the body (the distance is 1-Lipschitz, so a vertex far from
//!   the skin is not asked again until it has moved that far), and each substep every such
//!   vertex kept `skin_offset` (3 mm, as the dressing) outside the tangent plane of its closest
//!   skin point, before the cloth's constraints and after them, then Coulomb friction on the
//!   substep's whole tangential motion bounded by μ times the substep's normal push (Macklin
//!   et al. 2014, "Unified particle physics", §6), so cloth rests on the shoulders instead of
//!   sliding. (Friction on the predicted motion alone, before the constraints, let a sheet on a
//!   sphere creep at 2 mm/s and never settle.);
//! - **cloth against cloth** (`layers`): each vertex kept [`DrapeParams::layer_gap`] on its
//!   side of the triangles it lies over or under (the 大襟's fronts, a sleeve on the trunk, a
//!   collar on its neckline), a vertex–triangle inequality per pair found in a spatial hash
//!   that is searched again only round the vertices that moved. Edge-against-edge crossings
//!   are not caught; the report counts the garment's self-intersecting triangle pairs before
//!   and after, so a drape that makes new ones is seen;
//! - **a stand collar** is stiffer than the cloth below it: [`COLLAR_STIFFENING`] times the
//!   bending rigidity in the face group named "collar" and on its seam.
//!
//! **Rest state.** [`RestShape::AsGiven`]: rest lengths and rest angles from the garment as it
//! comes (a scanned piece keeps its own folds). [`RestShape::Flat`]: rest lengths as given (the
//! pattern's flattening changes them by about 1 %) and every rest angle flat, as a garment sewn
//! from flat pattern pieces, which falls into folds of its own.
//!
//! **Speed.** The edges' and hinges' passes take a whole position into one 256-bit register
//! where the processor has AVX2 and FMA (`simd`; scalar elsewhere, as in the browser); the
//! steps' factors are made again only when the masses or the step size change, the hinges'
//! rest curvatures each frame from the faces' normals; a substep's velocities and the next
//! one's prediction are one pass; the body's contact planes are kept for the frames a vertex
//! moves less than half a millimetre. On this project's 2-core build machine, one core, the
//! loose M cardigan (13,297 vertices) on the S mannequin without cloth against cloth went from
//! 38.5 to 19–22 ms a frame with these (`hakka-museum drape … --no-self-contact --json`).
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

mod build;
mod job;
mod layers;
mod simd;
mod solve;
mod ties;
pub use build::COLLAR_STIFFENING;
pub use job::{
    BeforeAfter, DrapeJob, DrapeReport, Draped, FrameTimes, SETTLE_WINDOW, SETTLED_SPEED, Spread,
};
use solve::*;
use ties::*;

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
    /// Cloth against cloth: layers kept [`DrapeParams::layer_gap`] apart.
    pub self_contact: bool,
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
            self_contact: true,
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
    pub fn with_self_contact(mut self, on: bool) -> Self {
        self.self_contact = on;
        self
    }
    /// The distance two layers of cloth keep (m): twice the fabric's thickness (each layer's
    /// middle surface is half a thickness inside it), and at least 2 mm: with the cloth's
    /// edges a few millimetres long, a thinner gap lets one layer's edge slip between the
    /// other's vertices.
    pub fn layer_gap(&self) -> f64 {
        (2.0 * self.fabric.thickness_mm as f64 * 1e-3).max(0.002)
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
    /// Each hinge's two faces (the second's normal turned when its winding is not the
    /// hinge's), for the hinge's normal from theirs.
    hinge_faces: Vec<([u32; 2], bool)>,
    /// The hinge each of `hinge_steps` is the step of, and the faces' unit normals this frame.
    hinge_of_step: Vec<u32>,
    face_normals: Vec<DVec3>,
    /// The 1 / h² the steps were made for with the masses as they are (none once a pin has
    /// changed them): only the hinges' rest curvatures are made again each frame.
    prepared_for: Option<f64>,
    /// Per frame: each constraint's step with this frame's masses and step size folded in
    /// (one stream of memory per pass, no division by a denominator in the substeps).
    edge_steps: Vec<EdgeStep>,
    /// The steps of the edges with an end on a tie (iterated with the ties).
    tie_edge_steps: Vec<EdgeStep>,
    hinge_steps: Vec<HingeStep>,
    /// Vertices simulated as another (merged): (vertex, the one it follows, its offset).
    followers: Vec<(u32, u32, DVec3)>,
    trims: Vec<Trim>,
    /// Buttons fastened across an opening: two cloth vertices held at their dressed distance.
    ties: Vec<([u32; 2], f64)>,
    triangles: Vec<[u32; 3]>,
    /// Cloth against cloth (none when the drape is asked without it).
    layers: Option<layers::SelfContact>,
    /// What was left out or mended to make the mesh simulable, in words.
    pub repairs: Vec<String>,
    /// The edges' and hinges' passes run on whole positions (`simd::avx2`): the processor
    /// has AVX2 and FMA (never elsewhere).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    simd: bool,
}

impl Cloth {
    /// Holds vertex `v` where it is (a pin: tests hang cloth from its corners).
    pub fn pin(&mut self, v: usize) {
        self.inv_mass[v] = 0.0;
        self.v[v] = DVec3::ZERO;
        self.prepared_for = None;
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

    /// Vertices held off another layer of the cloth this frame.
    pub fn layer_contacts(&self) -> usize {
        self.layers.as_ref().map_or(0, |l| l.held_count())
    }

    /// The largest speed of any vertex (m/s).
    pub fn max_speed(&self) -> f32 {
        self.v.iter().map(|v| v.length()).fold(0.0, f64::max) as f32
    }
}

#[cfg(test)]
mod tests;
