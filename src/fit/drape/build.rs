//! The cloth built from a garment's mesh: the input checked, short edges and coincident
//! vertices merged, the masses, the buttons carried and the ties, then the edges and hinges with
//! their rest state and compliance, in the order the solver sweeps them.

use super::*;

/// "s" after a count other than one.
fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// A triangle's area, corners in `x`.
fn area(x: &[Vec3], t: &[u32; 3]) -> f32 {
    let [a, b, c] = t.map(|v| x[v as usize]);
    0.5 * (b - a).cross(c - a).length()
}

/// How many times one layer's bending rigidity a stand collar has: it is cut double and
/// stitched through (often over an interlining), and two layers that bend as one of twice the
/// thickness are 2³ = 8 times as rigid (a plate's rigidity grows as the cube of its
/// thickness), so a collar stands round the neck instead of folding over like the cloth below.
pub const COLLAR_STIFFENING: f64 = 8.0;

/// The vertices of the garment's collar (its face group named "collar", as the generated
/// cardigans and the decomposition's patches name it), and the vertices they are simulated
/// as: the collar's seam on the neckline is its too.
fn collar_vertices(garment: &TriMesh, followers: &[(u32, u32, DVec3)]) -> Vec<bool> {
    let mut collar = vec![false; garment.positions.len()];
    for g in garment.groups.iter().filter(|g| g.name == "collar") {
        for &f in &g.faces {
            if let Some(t) = garment.triangles.get(f as usize) {
                for &v in t {
                    collar[v as usize] = true;
                }
            }
        }
    }
    for &(v, r, _) in followers {
        if collar[v as usize] {
            collar[r as usize] = true;
        }
    }
    collar
}

/// The distance and bending constraints of the cloth, in the solver's order.
struct Constraints {
    edges: Vec<[u32; 2]>,
    edge_rest: Vec<f64>,
    edge_compliance: Vec<f64>,
    hinges: Vec<[u32; 4]>,
    hinge_k: Vec<[f64; 4]>,
    hinge_rest: Vec<f64>,
    hinge_compliance: Vec<f64>,
    /// Each hinge's two faces, and whether the second's own winding runs along the edge as
    /// the first's does (its normal then points the other way from the hinge's).
    hinge_faces: Vec<([u32; 2], bool)>,
    /// Edges shared by more than two triangles: no bending across them.
    fins: usize,
}

impl Cloth {
    /// Builds the cloth of `garment` with `params`'s fabric and rest shape.
    pub fn new(garment: &TriMesh, params: &DrapeParams) -> Result<Cloth, DrapeError> {
        check(garment, params)?;
        let n = garment.positions.len();
        let mut repairs = Vec::new();
        let x = garment.positions.clone();
        let (followers, triangles) = merged(&x, &garment.triangles, &mut repairs)?;
        // Small closed pieces (buttons, knots) are not cloth: each is carried by the cloth
        // vertex nearest its centre, as sewn on.
        let (triangles, trims) = split_trims(&x, triangles);
        if !trims.is_empty() {
            repairs.push(format!(
                "{} small closed piece{} (buttons) carried on the cloth, not simulated",
                trims.len(),
                plural(trims.len())
            ));
        }
        if triangles.is_empty() {
            return Err(DrapeError::Empty);
        }
        let mass = masses(&x, &triangles, params.fabric.density_kg_m2());
        let inv_mass = inverse_masses(&mass);
        let trims = carried(&x, trims, &mass);
        let ties = tied(&x, &triangles, &trims, &mut repairs);
        let stiffened = collar_vertices(garment, &followers);
        let c = constraints(&x, &triangles, params, &stiffened);
        if c.fins > 0 {
            repairs.push(format!(
                "{} edge{} shared by more than two triangles (fins): no bending across them",
                c.fins,
                plural(c.fins)
            ));
        }
        let mean_edge = c.edge_rest.iter().sum::<f64>() / c.edge_rest.len().max(1) as f64;
        let order = interleaved(&c.edges);
        let (edges, edge_rest, edge_compliance) = (
            permuted(&c.edges, &order),
            permuted(&c.edge_rest, &order),
            permuted(&c.edge_compliance, &order),
        );
        let order = interleaved(&c.hinges);
        let (hinges, hinge_k, hinge_rest, hinge_compliance) = (
            permuted(&c.hinges, &order),
            permuted(&c.hinge_k, &order),
            permuted(&c.hinge_rest, &order),
            permuted(&c.hinge_compliance, &order),
        );
        let hinge_faces = permuted(&c.hinge_faces, &order);
        let layers = params
            .self_contact
            .then(|| layers::SelfContact::new(&x, &triangles, params.layer_gap()));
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
            tie_edge_steps: Vec::new(),
            hinge_steps: Vec::new(),
            hinges,
            hinge_k,
            hinge_rest,
            hinge_compliance,
            hinge_faces,
            hinge_of_step: Vec::new(),
            face_normals: Vec::new(),
            prepared_for: None,
            followers,
            trims,
            ties,
            layers,
            triangles,
            simd: super::simd::available(),
            repairs,
        })
    }
}

/// The settings and the mesh are usable: steps, size, finite positions, indices in range.
fn check(garment: &TriMesh, params: &DrapeParams) -> Result<(), DrapeError> {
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
    Ok(())
}

/// Vertices joined by an edge shorter than `MERGE_EDGE` (slivers a cut leaves: a particle of
/// almost no mass between heavy ones is what XPBD handles worst), and vertices at one place (the
/// two sides of a seam sewn between separate pieces), simulated as one; the others follow it
/// (vertex, the one it follows, its offset). The triangles on the merged vertices, less the
/// degenerate ones (no area, or a repeated corner once merged), which carry no cloth.
#[allow(clippy::type_complexity)]
fn merged(
    x: &[Vec3],
    triangles: &[[u32; 3]],
    repairs: &mut Vec<String>,
) -> Result<(Vec<(u32, u32, DVec3)>, Vec<[u32; 3]>), DrapeError> {
    // A separate piece lying along another's edge (a collar on its neckline) is joined to it
    // there, so the seam bends as cloth (tied only point to point, the collar folds over at
    // its seam as on a hinge).
    let (sewn, pieces) = sewn_on(x, triangles);
    if pieces > 0 {
        repairs.push(format!(
            "{pieces} piece{} lying along another's edge (a collar on its neckline) sewn on at {} points",
            plural(pieces),
            sewn.len()
        ));
    }
    let rep = merged_vertices(x, triangles, &sewn);
    let followers: Vec<(u32, u32, DVec3)> = (0..x.len() as u32)
        .filter(|&v| rep[v as usize] != v)
        .map(|v| {
            let r = rep[v as usize];
            (v, r, (x[v as usize] - x[r as usize]).as_dvec3())
        })
        .collect();
    let kept: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| t.map(|v| rep[v as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2] && area(x, t) > 1e-12)
        .collect();
    let dropped = triangles.len() - kept.len();
    if dropped > 0 {
        repairs.push(format!(
            "{dropped} sliver or degenerate triangle{} (edges under {} mm) closed up",
            plural(dropped),
            MERGE_EDGE * 1000.0
        ));
    }
    if kept.is_empty() {
        return Err(DrapeError::Empty);
    }
    Ok((followers, kept))
}

/// Each vertex's mass (kg): a third of each of its triangles' cloth.
fn masses(x: &[Vec3], triangles: &[[u32; 3]], density: f32) -> Vec<f32> {
    let mut mass = vec![0.0f32; x.len()];
    for t in triangles {
        let m = density * area(x, t) / 3.0;
        for &v in t {
            mass[v as usize] += m;
        }
    }
    mass
}

/// Inverse masses. A vertex only on needle triangles (a corner nearly on the opposite edge,
/// which marching cubes and cutting leave) would weigh almost nothing, and a particle of almost
/// no mass between heavy ones is what XPBD handles worst: every vertex weighs at least
/// `MIN_MASS_SHARE` of the mean (the garment's mass grows by well under 1 %). Vertices on no
/// triangle of cloth do not move of themselves (0).
fn inverse_masses(mass: &[f32]) -> Vec<f64> {
    let (sum, count) = mass
        .iter()
        .filter(|&&m| m > 0.0)
        .fold((0.0f64, 0usize), |(s, c), &m| (s + m as f64, c + 1));
    let floor = MIN_MASS_SHARE * sum / count.max(1) as f64;
    mass.iter()
        .map(|&m| {
            if m > 0.0 {
                1.0 / (m as f64).max(floor)
            } else {
                0.0
            }
        })
        .collect()
}

/// Each trim (its vertices) carried by the cloth vertex nearest its centre.
fn carried(x: &[Vec3], trims: Vec<Vec<u32>>, mass: &[f32]) -> Vec<Trim> {
    let cloth_vertices: Vec<u32> = (0..x.len() as u32)
        .filter(|&v| mass[v as usize] > 0.0)
        .collect();
    let tree = crate::geom::kdtree::KdTree::new(
        &cloth_vertices
            .iter()
            .map(|&v| x[v as usize])
            .collect::<Vec<_>>(),
    );
    trims
        .into_iter()
        .filter_map(|vertices| {
            let c = vertices.iter().map(|&v| x[v as usize]).sum::<Vec3>() / vertices.len() as f32;
            let (i, _) = tree.nearest(c, f32::INFINITY)?;
            let anchor = cloth_vertices[i as usize];
            Some(Trim {
                anchor,
                anchor_rest: x[anchor as usize],
                rest: vertices.iter().map(|&v| x[v as usize]).collect(),
                vertices,
            })
        })
        .collect()
}

/// The ties, each pair of cloth vertices held at its dressed distance: buttons fastened across
/// an opening, a placket's slit held as it lies. (Pieces sewn on along another's edge are
/// joined to it before: see `merged`.)
fn tied(
    x: &[Vec3],
    triangles: &[[u32; 3]],
    trims: &[Trim],
    repairs: &mut Vec<String>,
) -> Vec<([u32; 2], f64)> {
    let mut ties = fastenings(x, triangles, trims);
    if !ties.is_empty() {
        repairs.push(format!(
            "{} button{} fastened across the opening",
            ties.len(),
            plural(ties.len())
        ));
    }
    let closed = placket_closed(x, triangles);
    if !closed.is_empty() {
        repairs.push(format!(
            "an opening's two edges lying within {} mm of each other (a placket's slit) held as they lie, at {} points",
            PLACKET_REACH * 1000.0,
            closed.len()
        ));
    }
    ties.extend(closed);
    ties
}

/// The edges with their faces, sorted top down: a garment hangs from its shoulders, and a
/// Gauss–Seidel pass that meets the constraints nearest the support first carries the support
/// down the cloth in one pass (and the order is the same every run).
fn sides(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<([u32; 2], u32, u32)> {
    let mut sides: Vec<([u32; 2], u32, u32)> = Vec::with_capacity(triangles.len() * 3);
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            sides.push(([a.min(b), a.max(b)], f as u32, t[(k + 2) % 3]));
        }
    }
    let top = |e: [u32; 2]| -(x[e[0] as usize].y.max(x[e[1] as usize].y));
    sides.sort_unstable_by(|a, b| {
        top(a.0)
            .total_cmp(&top(b.0))
            .then(a.0.cmp(&b.0))
            .then(a.1.cmp(&b.1))
    });
    sides
}

/// An edge constraint per edge (E·A_e over L², A_e a third of the faces' area round it) and a
/// hinge per edge between two faces, with its weights, rest curvature and compliance.
fn constraints(
    x: &[Vec3],
    triangles: &[[u32; 3]],
    params: &DrapeParams,
    collar: &[bool],
) -> Constraints {
    let sides = sides(x, triangles);
    let stretch = params.fabric.stretch_n_m as f64;
    let bending = params.fabric.bending_n_m() as f64;
    let mut c = Constraints {
        edges: Vec::new(),
        edge_rest: Vec::new(),
        edge_compliance: Vec::new(),
        hinges: Vec::new(),
        hinge_k: Vec::new(),
        hinge_rest: Vec::new(),
        hinge_compliance: Vec::new(),
        hinge_faces: Vec::new(),
        fins: 0,
    };
    for run in sides.chunk_by(|a, b| a.0 == b.0) {
        let [a, b] = run[0].0;
        let faces_area = run
            .iter()
            .map(|s| area(x, &triangles[s.1 as usize]))
            .sum::<f32>() as f64;
        let len = x[a as usize].distance(x[b as usize]) as f64;
        c.edges.push([a, b]);
        c.edge_rest.push(len);
        let k = stretch * (faces_area / 3.0) / (len * len).max(1e-12);
        c.edge_compliance.push(1.0 / k.max(1e-9));
        if run.len() > 2 {
            c.fins += 1;
            continue;
        }
        if run.len() < 2 {
            continue;
        }
        // Keep the edge's direction as the first face winds it, so θ's sign is the same for
        // every hinge.
        let (s, e) = oriented(&triangles[run[0].1 as usize], a, b);
        let h = [run[0].2, run[1].2, s, e];
        // A face given twice (both wings one vertex) has no bend; a hinge's four vertices are
        // distinct (its step moves each once).
        if (0..4).any(|i| (i + 1..4).any(|j| h[i] == h[j])) {
            continue;
        }
        let p = h.map(|v| x[v as usize].as_dvec3());
        let Some(k) = bending_weights(p) else {
            continue;
        };
        // A sliver pair (area far below |e|²) would make its hinge rigid; its area is taken as
        // at least a quarter of |e|², as a fair pair of triangles has.
        let mut stiff = 3.0 * bending / faces_area.max(0.25 * len * len).max(1e-12);
        // A hinge in the collar or on its seam (three of its four corners the collar's).
        if h.iter().filter(|&&v| collar[v as usize]).count() >= 3 {
            stiff *= COLLAR_STIFFENING;
        }
        c.hinges.push(h);
        c.hinge_k.push(k);
        c.hinge_rest.push(match params.rest {
            RestShape::AsGiven => curvature(p, &k).dot(hinge_normal(p)),
            RestShape::Flat => 0.0,
        });
        c.hinge_compliance.push(1.0 / stiff.max(1e-15));
        let flip = oriented(&triangles[run[1].1 as usize], a, b) == (s, e);
        c.hinge_faces.push(([run[0].1, run[1].1], flip));
    }
    c
}
