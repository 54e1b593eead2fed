//! Clipping a mesh by an implicit function: keep where `g < 0`, splitting every triangle that
//! straddles `g = 0` so the new boundary lies on it (found by bisection on `g` along the edge,
//! so curved cut surfaces are followed, not only planes). Crossing vertices are shared by the
//! two triangles of an edge, so the result stays connected along the cut.

use super::mesh::{FaceGroup, TriMesh, edge_key};
use super::sdf::bisect_crossing;
use glam::{Vec2, Vec3};
use std::collections::HashMap;

pub fn clip(mesh: &TriMesh, g: impl Fn(Vec3) -> f32) -> TriMesh {
    let gv: Vec<f32> = mesh.positions.iter().map(|&p| g(p)).collect();
    let keep_v = |v: u32| gv[v as usize] < 0.0;
    let mut out = TriMesh {
        positions: Vec::new(),
        triangles: Vec::new(),
        uvs: mesh.uvs.as_ref().map(|_| Vec::new()),
        normals: None,
        groups: Vec::new(),
    };
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut cut: HashMap<(u32, u32), u32> = HashMap::new();
    let group_of = mesh.face_group_index();
    let mut group_faces: Vec<Vec<u32>> = vec![Vec::new(); mesh.groups.len()];
    let keep = |v: u32, out: &mut TriMesh, remap: &mut Vec<u32>| -> u32 {
        if remap[v as usize] == u32::MAX {
            remap[v as usize] = out.positions.len() as u32;
            out.positions.push(mesh.positions[v as usize]);
            if let (Some(o), Some(u)) = (out.uvs.as_mut(), mesh.uvs.as_ref()) {
                o.push(u[v as usize]);
            }
        }
        remap[v as usize]
    };
    let crossing = |a: u32, b: u32, out: &mut TriMesh, cut: &mut HashMap<(u32, u32), u32>| -> u32 {
        let key = edge_key(a, b);
        if let Some(&v) = cut.get(&key) {
            return v;
        }
        // From the inside end (g < 0) to the outside end.
        let (lo_v, hi_v) = if gv[a as usize] < 0.0 { (a, b) } else { (b, a) };
        let (pa, pb) = (mesh.positions[lo_v as usize], mesh.positions[hi_v as usize]);
        let t = bisect_crossing(&g, pa, pb);
        let id = out.positions.len() as u32;
        out.positions.push(pa.lerp(pb, t));
        if let (Some(o), Some(u)) = (out.uvs.as_mut(), mesh.uvs.as_ref()) {
            o.push(u[lo_v as usize].lerp(u[hi_v as usize], t));
        }
        cut.insert(key, id);
        id
    };
    for (f, t) in mesh.triangles.iter().enumerate() {
        let k = t.map(keep_v);
        let n_in = k.iter().filter(|&&x| x).count();
        let mut emit = |tri: [u32; 3], out: &mut TriMesh| {
            let id = out.triangles.len() as u32;
            out.triangles.push(tri);
            if let Some(gi) = group_of[f] {
                group_faces[gi].push(id);
            }
        };
        match n_in {
            0 => {}
            3 => {
                let tri = t.map(|v| keep(v, &mut out, &mut remap));
                emit(tri, &mut out);
            }
            _ => {
                // Rotate so the odd vertex (alone on its side) comes first, keeping the winding.
                let odd = (0..3)
                    .find(|&i| k[i] != k[(i + 1) % 3] && k[i] != k[(i + 2) % 3])
                    .unwrap_or(0);
                let (a, b, c) = (t[odd], t[(odd + 1) % 3], t[(odd + 2) % 3]);
                let ab = crossing(a, b, &mut out, &mut cut);
                let ac = crossing(a, c, &mut out, &mut cut);
                if k[odd] {
                    let a2 = keep(a, &mut out, &mut remap);
                    emit([a2, ab, ac], &mut out);
                } else {
                    let (b2, c2) = (keep(b, &mut out, &mut remap), keep(c, &mut out, &mut remap));
                    emit([ab, b2, c2], &mut out);
                    emit([ab, c2, ac], &mut out);
                }
            }
        }
    }
    out.groups = carried_groups(mesh, group_faces);
    if out
        .uvs
        .as_ref()
        .is_some_and(|u: &Vec<Vec2>| u.len() != out.positions.len())
    {
        out.uvs = None;
    }
    out
}

/// Keeps only the connected component with the largest area (groups and UVs kept).
pub fn largest_component(mesh: &TriMesh) -> TriMesh {
    let comps = mesh.connected_components();
    let Some(best) = comps.iter().max_by(|a, b| {
        let area = |c: &Vec<u32>| {
            c.iter()
                .map(|&f| mesh.face_area(f as usize) as f64)
                .sum::<f64>()
        };
        area(a).total_cmp(&area(b))
    }) else {
        return mesh.clone();
    };
    keep_faces(mesh, best)
}

/// `mesh`'s groups with new face lists (one per group, in order), those left empty dropped.
fn carried_groups(mesh: &TriMesh, faces: impl IntoIterator<Item = Vec<u32>>) -> Vec<FaceGroup> {
    mesh.groups
        .iter()
        .zip(faces)
        .filter(|(_, faces)| !faces.is_empty())
        .map(|(g, faces)| FaceGroup {
            name: g.name.clone(),
            faces,
        })
        .collect()
}

/// `keep_faces` for each of several face sets (disjoint, each in increasing order, as
/// `connected_components` gives them): one pass over the groups for all of them instead of one
/// per set. Other sets are kept one by one.
pub fn keep_faces_many(mesh: &TriMesh, sets: &[Vec<u32>]) -> Vec<TriMesh> {
    // Each face's set and place in it; a face named twice, out of order or past the end sends
    // the sets the one-by-one way.
    const NONE: (u32, u32) = (u32::MAX, u32::MAX);
    let mut owner = vec![NONE; mesh.triangles.len()];
    for (k, s) in sets.iter().enumerate() {
        for (i, &f) in s.iter().enumerate() {
            let ordered = i == 0 || s[i - 1] < f;
            match owner.get_mut(f as usize) {
                Some(o) if *o == NONE && ordered => *o = (k as u32, i as u32),
                _ => return sets.iter().map(|s| keep_faces(mesh, s)).collect(),
            }
        }
    }
    let mut groups: Vec<Vec<Vec<u32>>> = vec![vec![Vec::new(); mesh.groups.len()]; sets.len()];
    for (gi, g) in mesh.groups.iter().enumerate() {
        for &f in &g.faces {
            if let Some(&(k, i)) = owner.get(f as usize).filter(|o| **o != NONE) {
                groups[k as usize][gi].push(i);
            }
        }
    }
    sets.iter()
        .zip(groups)
        .map(|(s, faces)| {
            let mut m = mesh.submesh(s);
            m.groups = carried_groups(mesh, faces);
            m
        })
        .collect()
}

/// A submesh of `faces` with its groups carried over.
pub fn keep_faces(mesh: &TriMesh, faces: &[u32]) -> TriMesh {
    let mut sorted = faces.to_vec();
    sorted.sort_unstable();
    let mut out = mesh.submesh(&sorted);
    let mut new_index = vec![u32::MAX; mesh.triangles.len()];
    for (i, &f) in sorted.iter().enumerate() {
        new_index[f as usize] = i as u32;
    }
    out.groups = carried_groups(
        mesh,
        mesh.groups.iter().map(|g| {
            g.faces
                .iter()
                .filter_map(|&f| new_index.get(f as usize).copied())
                .filter(|&f| f != u32::MAX)
                .collect()
        }),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Many sets at once give what one `keep_faces` each gives, groups included (a face in two
    /// groups, a group wholly outside a set, a group naming a face past the end); sets that
    /// overlap or are out of order take the one-by-one way and still agree.
    #[test]
    fn keeping_many_face_sets_at_once_is_keeping_each() {
        let mut m = cylinder(0.1, 0.3, 10, 4);
        let nf = m.triangles.len() as u32;
        m.groups = vec![
            FaceGroup {
                name: "evens".into(),
                faces: (0..nf).step_by(2).collect(),
            },
            FaceGroup {
                name: "first".into(),
                faces: (0..12).rev().collect(),
            },
            FaceGroup {
                name: "stray".into(),
                faces: vec![3, nf + 5],
            },
        ];
        let same = |a: &TriMesh, b: &TriMesh| {
            assert_eq!(a.positions, b.positions);
            assert_eq!(a.triangles, b.triangles);
            assert_eq!(a.uvs, b.uvs);
            let names = |m: &TriMesh| -> Vec<(String, Vec<u32>)> {
                m.groups
                    .iter()
                    .map(|g| (g.name.clone(), g.faces.clone()))
                    .collect()
            };
            assert_eq!(names(a), names(b));
        };
        let disjoint = vec![
            (0..nf / 3).collect::<Vec<u32>>(),
            (nf / 3..nf).filter(|f| f % 3 != 0).collect(),
            vec![nf / 3 + 3],
        ];
        let messy = vec![vec![5, 2, 9], vec![2, 3, 4]];
        let overlapping = vec![vec![1, 2, 3], vec![3, 4]];
        for sets in [disjoint, messy, overlapping] {
            let many = keep_faces_many(&m, &sets);
            assert_eq!(many.len(), sets.len());
            for (s, got) in sets.iter().zip(&many) {
                same(got, &keep_faces(&m, s));
            }
        }
    }
    use crate::geom::primitives::cylinder;
    use crate::geom::slice::{Plane, slice};

    #[test]
    fn clipping_a_cylinder_by_a_plane_leaves_an_exact_rim() {
        let c = cylinder(0.1, 1.0, 48, 7);
        let half = clip(&c, |p| p.y - 0.37);
        let loops = half.boundary_loops();
        assert_eq!(loops.len(), 1);
        for &v in &loops[0] {
            assert!((half.positions[v as usize].y - 0.37).abs() < 1e-5);
        }
        assert!(half.bounding_box().max.y <= 0.37 + 1e-5);
        let rim = slice(&c.positions, &c.triangles, &Plane::horizontal(0.37));
        assert!(
            (rim[0].perimeter() - 2.0 * 48.0 * 0.1 * (std::f64::consts::PI / 48.0).sin()).abs()
                < 1e-5
        );
    }
}
