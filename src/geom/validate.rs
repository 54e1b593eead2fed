//! Mesh validation: a full report of what is wrong with a mesh, and the typed `ValidMesh` that
//! algorithms needing finite coordinates and in-range, non-degenerate triangles take.
//!
//! `validate()` never fails: it always returns a `ValidationReport`. `ValidMesh::new` turns the
//! first hard problem into a `ValidationError` that names the offending index and says what to do.

use super::mesh::{TriMesh, edge_key};
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// How many offending indices a report lists per problem (the counts are always complete).
const EXAMPLES: usize = 8;

#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ValidationReport {
    pub vertices: usize,
    pub triangles: usize,
    /// Vertices with a NaN or infinite coordinate (count, then the first few indices).
    pub non_finite_vertices: usize,
    pub non_finite_examples: Vec<usize>,
    /// Triangles naming a vertex that does not exist.
    pub out_of_range_triangles: usize,
    pub out_of_range_examples: Vec<usize>,
    /// Triangles with a repeated vertex or (near) zero area.
    pub degenerate_triangles: usize,
    pub degenerate_examples: Vec<usize>,
    /// Triangles using the same three vertices as an earlier one.
    pub duplicate_triangles: usize,
    pub duplicate_examples: Vec<usize>,
    /// Edges shared by more than two triangles.
    pub non_manifold_edges: usize,
    pub non_manifold_examples: Vec<(u32, u32)>,
    /// Edges whose two triangles traverse them in the same direction (flipped neighbours).
    pub inconsistent_winding_edges: usize,
    pub inconsistent_winding_examples: Vec<(u32, u32)>,
    pub boundary_edges: usize,
    pub boundary_loops: usize,
    pub components: usize,
    /// Closed (no boundary), manifold and consistently wound.
    pub watertight: bool,
    pub area_m2: f64,
    /// Enclosed volume, meaningful only when watertight.
    pub volume_m3: f64,
    pub bbox_min: [f32; 3],
    pub bbox_max: [f32; 3],
}

impl ValidationReport {
    /// One line per problem found, in words a curator can act on.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.triangles == 0 {
            out.push(
                "the mesh has no triangles; export it with faces, not as a point cloud".into(),
            );
        }
        if self.non_finite_vertices > 0 {
            out.push(format!(
                "{} vertices have NaN or infinite coordinates (first: {:?}); re-export the file or delete those vertices",
                self.non_finite_vertices, self.non_finite_examples
            ));
        }
        if self.out_of_range_triangles > 0 {
            out.push(format!(
                "{} triangles name vertices that do not exist (first: {:?}); the file is truncated or corrupt",
                self.out_of_range_triangles, self.out_of_range_examples
            ));
        }
        if self.degenerate_triangles > 0 {
            out.push(format!(
                "{} triangles have zero area (first: {:?}); merge duplicate vertices in the scanning software",
                self.degenerate_triangles, self.degenerate_examples
            ));
        }
        if self.duplicate_triangles > 0 {
            out.push(format!(
                "{} triangles are duplicates of earlier ones (first: {:?})",
                self.duplicate_triangles, self.duplicate_examples
            ));
        }
        if self.non_manifold_edges > 0 {
            out.push(format!(
                "{} edges are shared by more than two triangles (first: {:?}); the surface folds onto itself there",
                self.non_manifold_edges, self.non_manifold_examples
            ));
        }
        if self.inconsistent_winding_edges > 0 {
            out.push(format!(
                "{} edges join triangles facing opposite ways (first: {:?}); recalculate normals outward",
                self.inconsistent_winding_edges, self.inconsistent_winding_examples
            ));
        }
        out
    }
}

/// The hard problems that stop an algorithm, each naming where it is and what to do.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ValidationError {
    #[error("the mesh is empty: it has no triangles (export it with faces, not only points)")]
    Empty,
    #[error(
        "vertex {index} has a non-finite coordinate {value:?}; re-export the file or delete that vertex"
    )]
    NonFinite { index: usize, value: [f32; 3] },
    #[error(
        "triangle {face} names vertex {vertex}, but the mesh has only {vertices} vertices; the file is truncated or corrupt"
    )]
    IndexOutOfRange {
        face: usize,
        vertex: u32,
        vertices: usize,
    },
    #[error("triangle {face} has zero area; merge duplicate vertices or remove that face")]
    Degenerate { face: usize },
    #[error(
        "the mesh is not closed: {boundary_edges} edges lie on {boundary_loops} holes; fill the holes (a body must be watertight)"
    )]
    NotWatertight {
        boundary_edges: usize,
        boundary_loops: usize,
    },
    #[error("edge {edge:?} is shared by {faces} triangles; the surface folds onto itself there")]
    NonManifold { edge: (u32, u32), faces: usize },
}

/// A triangle is degenerate when twice its area is below 1e-7 times its longest edge squared
/// (its smallest angle under about 1e-7 rad): numerically a line.
const DEGENERATE_SIN2: f64 = 1e-14;

/// Checks everything about `mesh` and reports; never fails.
pub fn validate(mesh: &TriMesh) -> ValidationReport {
    let n = mesh.positions.len();
    let mut r = ValidationReport {
        vertices: n,
        triangles: mesh.triangles.len(),
        ..Default::default()
    };
    for (i, p) in mesh.positions.iter().enumerate() {
        if !p.is_finite() {
            r.non_finite_vertices += 1;
            if r.non_finite_examples.len() < EXAMPLES {
                r.non_finite_examples.push(i);
            }
        }
    }
    let bbox = super::mesh::Aabb::from_points(mesh.positions.iter().filter(|p| p.is_finite()));
    if !bbox.is_empty() {
        r.bbox_min = bbox.min.to_array();
        r.bbox_max = bbox.max.to_array();
    }
    let diag2 = (bbox.size().length_squared() as f64).max(1e-30);
    let mut seen: HashSet<[u32; 3]> = HashSet::with_capacity(mesh.triangles.len());
    // Directed-edge counts to find flipped neighbours: (a, b) and (b, a) both seen is consistent.
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 3);
    for (f, t) in mesh.triangles.iter().enumerate() {
        if t.iter().any(|&v| v as usize >= n) {
            r.out_of_range_triangles += 1;
            if r.out_of_range_examples.len() < EXAMPLES {
                r.out_of_range_examples.push(f);
            }
            continue;
        }
        let [a, b, c] = mesh.corners(f);
        let (ab, ac, bc) = ((b - a).as_dvec3(), (c - a).as_dvec3(), (c - b).as_dvec3());
        let area2 = ab.cross(ac).length_squared();
        let longest2 = ab
            .length_squared()
            .max(ac.length_squared())
            .max(bc.length_squared());
        // Zero area, or so thin that its corners are collinear to within float precision (a
        // NaN area counts as degenerate).
        let thin = area2.partial_cmp(&(DEGENERATE_SIN2 * longest2 * longest2))
            != Some(std::cmp::Ordering::Greater);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || thin || longest2 < 1e-24 * diag2 {
            r.degenerate_triangles += 1;
            if r.degenerate_examples.len() < EXAMPLES {
                r.degenerate_examples.push(f);
            }
        }
        let mut key = *t;
        key.sort_unstable();
        if !seen.insert(key) {
            r.duplicate_triangles += 1;
            if r.duplicate_examples.len() < EXAMPLES {
                r.duplicate_examples.push(f);
            }
        }
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b {
                *directed.entry((a, b)).or_default() += 1;
            }
        }
        r.area_m2 += area2.sqrt() * 0.5;
    }
    let mut undirected: HashMap<(u32, u32), (u32, u32)> = HashMap::with_capacity(directed.len());
    for (&(a, b), &count) in &directed {
        let e = undirected.entry(edge_key(a, b)).or_default();
        if a < b { e.0 += count } else { e.1 += count }
    }
    let mut keys: Vec<_> = undirected.keys().copied().collect();
    keys.sort_unstable();
    for e in keys {
        let (fwd, back) = undirected[&e];
        let total = fwd + back;
        if total == 1 {
            r.boundary_edges += 1;
        } else if total > 2 {
            r.non_manifold_edges += 1;
            if r.non_manifold_examples.len() < EXAMPLES {
                r.non_manifold_examples.push(e);
            }
        } else if fwd != 1 {
            r.inconsistent_winding_edges += 1;
            if r.inconsistent_winding_examples.len() < EXAMPLES {
                r.inconsistent_winding_examples.push(e);
            }
        }
    }
    if r.out_of_range_triangles == 0 {
        r.boundary_loops = if r.boundary_edges > 0 {
            mesh.boundary_loops().len()
        } else {
            0
        };
        r.components = mesh.connected_components().len();
        if r.non_finite_vertices == 0 {
            r.volume_m3 = mesh.signed_volume();
        }
    }
    r.watertight = r.triangles > 0
        && r.out_of_range_triangles == 0
        && r.boundary_edges == 0
        && r.non_manifold_edges == 0
        && r.inconsistent_winding_edges == 0;
    r
}

/// A mesh with finite coordinates and in-range, non-degenerate triangles.
#[derive(Clone, Debug)]
pub struct ValidMesh(TriMesh);

impl ValidMesh {
    pub fn new(mesh: TriMesh) -> Result<ValidMesh, ValidationError> {
        if mesh.triangles.is_empty() {
            return Err(ValidationError::Empty);
        }
        if let Some((index, p)) = mesh
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        {
            return Err(ValidationError::NonFinite {
                index,
                value: p.to_array(),
            });
        }
        let n = mesh.positions.len();
        for (face, t) in mesh.triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&v| v as usize >= n) {
                return Err(ValidationError::IndexOutOfRange {
                    face,
                    vertex,
                    vertices: n,
                });
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(ValidationError::Degenerate { face });
            }
        }
        Ok(ValidMesh(mesh))
    }

    /// Also requires a closed, manifold surface (bodies for inside tests).
    pub fn new_watertight(mesh: TriMesh) -> Result<ValidMesh, ValidationError> {
        let valid = ValidMesh::new(mesh)?;
        let r = validate(&valid.0);
        if r.non_manifold_edges > 0 {
            let edge = r.non_manifold_examples[0];
            let faces = valid.0.edge_adjacency().faces_of_edge[&edge].len();
            return Err(ValidationError::NonManifold { edge, faces });
        }
        if r.boundary_edges > 0 {
            return Err(ValidationError::NotWatertight {
                boundary_edges: r.boundary_edges,
                boundary_loops: r.boundary_loops,
            });
        }
        Ok(valid)
    }

    pub fn mesh(&self) -> &TriMesh {
        &self.0
    }
    pub fn into_inner(self) -> TriMesh {
        self.0
    }
}

impl std::ops::Deref for ValidMesh {
    type Target = TriMesh;
    fn deref(&self) -> &TriMesh {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn tetra() -> TriMesh {
        TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
    }

    #[test]
    fn closed_tetrahedron_is_watertight() {
        let r = validate(&tetra());
        assert!(r.watertight, "{r:?}");
        assert_eq!(r.components, 1);
        assert!((r.volume_m3 - 1.0 / 6.0).abs() < 1e-9);
        assert!(r.problems().is_empty());
    }

    #[test]
    fn every_problem_is_named_with_its_index() {
        let mut m = tetra();
        m.triangles[3].swap(1, 2); // flip one face
        m.triangles.push([0, 1, 7]); // out of range
        m.triangles.push([0, 0, 1]); // degenerate
        m.triangles.push([1, 0, 2]); // duplicate of face 0 (reversed)
        m.positions.push(Vec3::new(f32::NAN, 0.0, 0.0));
        let r = validate(&m);
        assert_eq!(r.out_of_range_examples, vec![4]);
        assert_eq!(r.degenerate_examples, vec![5]);
        assert_eq!(r.duplicate_examples, vec![6]);
        assert_eq!(r.non_finite_examples, vec![4]);
        assert!(r.inconsistent_winding_edges > 0);
        assert!(!r.watertight);
        let e = ValidMesh::new(m).unwrap_err();
        assert!(e.to_string().contains("vertex 4"), "{e}");
    }

    #[test]
    fn open_mesh_refused_as_body() {
        let mut m = tetra();
        m.triangles.pop();
        let e = ValidMesh::new_watertight(m).unwrap_err();
        assert_eq!(
            e,
            ValidationError::NotWatertight {
                boundary_edges: 3,
                boundary_loops: 1
            }
        );
    }
}
