//! OBJ: read with tobj (quads and n-gons triangulated, `o`/`g` kept as face groups, UVs),
//! written as plain text with `g` per face group.

use super::{ImportOptions, IoError};
use crate::geom::mesh::{FaceGroup, TriMesh};
use glam::{Vec2, Vec3};
use std::collections::HashMap;
use std::fmt::Write;

pub(super) fn read_obj(
    bytes: &[u8],
    options: &ImportOptions,
    notes: &mut Vec<String>,
) -> Result<TriMesh, IoError> {
    // An upper bound on triangles before tobj allocates them: every face line of k corners gives
    // k - 2 triangles, so counting whitespace-separated corners on `f` lines bounds the work.
    let mut corner_budget = 0usize;
    for line in bytes.split(|&b| b == b'\n') {
        if line.first() == Some(&b'f') && line.get(1).is_some_and(|c| c.is_ascii_whitespace()) {
            corner_budget += line
                .split(|b| b.is_ascii_whitespace())
                .filter(|s| !s.is_empty())
                .count()
                .saturating_sub(3);
            if corner_budget > options.max_triangles {
                return Err(IoError::TooManyTriangles {
                    triangles: corner_budget,
                    limit: options.max_triangles,
                });
            }
        }
    }
    if std::str::from_utf8(bytes).is_err()
        && bytes.iter().take(4096).filter(|&&b| b == 0).count() > 0
    {
        return Err(IoError::Obj("it contains binary data".into()));
    }
    let load = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &load, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(|e| IoError::Obj(e.to_string()))?;
    let mut mesh = TriMesh::default();
    let mut uvs: Vec<Option<Vec2>> = Vec::new();
    let mut uv_conflicts = 0usize;
    // tobj re-indexes every model on its own; bit-identical positions are welded back together
    // so that faces of different groups stay connected, as they were in the file.
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    for model in &models {
        let m = &model.mesh;
        if m.indices.len() % 3 != 0 || m.positions.len() % 3 != 0 {
            return Err(IoError::Obj(format!(
                "object '{}' has an incomplete face",
                model.name
            )));
        }
        let nv = m.positions.len() / 3;
        let mut local = Vec::with_capacity(nv);
        for i in 0..nv {
            let p = Vec3::new(
                m.positions[3 * i],
                m.positions[3 * i + 1],
                m.positions[3 * i + 2],
            );
            let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            let id = *weld.entry(key).or_insert_with(|| {
                mesh.positions.push(p);
                uvs.push(None);
                (mesh.positions.len() - 1) as u32
            });
            local.push(id);
        }
        let has_uv = !m.texcoords.is_empty() && m.texcoord_indices.len() == m.indices.len();
        let first_face = mesh.triangles.len() as u32;
        for (c, tri) in m.indices.chunks_exact(3).enumerate() {
            let mut t = [0u32; 3];
            for k in 0..3 {
                let li = tri[k] as usize;
                let Some(&gi) = local.get(li) else {
                    return Err(IoError::Obj(format!(
                        "face {} names vertex {} which does not exist",
                        c,
                        li + 1
                    )));
                };
                t[k] = gi;
                if has_uv {
                    let ti = m.texcoord_indices[3 * c + k] as usize;
                    if let (Some(u), Some(v)) =
                        (m.texcoords.get(2 * ti), m.texcoords.get(2 * ti + 1))
                    {
                        let uv = Vec2::new(*u, *v);
                        match uvs[gi as usize] {
                            None => uvs[gi as usize] = Some(uv),
                            Some(old) if old != uv => uv_conflicts += 1,
                            _ => {}
                        }
                    }
                }
            }
            mesh.triangles.push(t);
        }
        let last_face = mesh.triangles.len() as u32;
        if last_face > first_face {
            let name = if model.name.is_empty() {
                "default".to_string()
            } else {
                model.name.clone()
            };
            let faces = first_face..last_face;
            match mesh.groups.iter_mut().find(|g| g.name == name) {
                Some(g) => g.faces.extend(faces),
                None => mesh.groups.push(FaceGroup {
                    name,
                    faces: faces.collect(),
                }),
            }
        }
    }
    if uvs.iter().any(|u| u.is_some()) {
        mesh.uvs = Some(uvs.iter().map(|u| u.unwrap_or(Vec2::ZERO)).collect());
    }
    if uv_conflicts > 0 {
        notes.push(format!("{uv_conflicts} face corners had a second UV at a shared vertex (texture seams); the first UV was kept"));
    }
    if mesh.groups.len() == 1 && mesh.groups[0].name == "default" {
        mesh.groups.clear();
    }
    Ok(mesh)
}

/// Plain OBJ text: `v`, `vt` and `vn` when present, one `g` per face group (faces in no group
/// go first, ungrouped).
pub fn write_obj(mesh: &TriMesh) -> String {
    let mut s = String::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 30);
    s.push_str("# hakka-museum mesh, metres, Y up\n");
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    if let Some(uv) = &mesh.uvs {
        for t in uv {
            let _ = writeln!(s, "vt {} {}", t.x, t.y);
        }
    }
    if let Some(n) = &mesh.normals {
        for v in n {
            let _ = writeln!(s, "vn {} {} {}", v.x, v.y, v.z);
        }
    }
    let (has_uv, has_n) = (mesh.uvs.is_some(), mesh.normals.is_some());
    let face = |s: &mut String, t: [u32; 3]| {
        s.push('f');
        for v in t {
            let i = v + 1;
            let _ = match (has_uv, has_n) {
                (true, true) => write!(s, " {i}/{i}/{i}"),
                (true, false) => write!(s, " {i}/{i}"),
                (false, true) => write!(s, " {i}//{i}"),
                (false, false) => write!(s, " {i}"),
            };
        }
        s.push('\n');
    };
    let group_of = mesh.face_group_index();
    for (f, t) in mesh.triangles.iter().enumerate() {
        if group_of[f].is_none() {
            face(&mut s, *t);
        }
    }
    for (gi, g) in mesh.groups.iter().enumerate() {
        let _ = writeln!(s, "g {}", g.name);
        for &f in &g.faces {
            if group_of.get(f as usize) == Some(&Some(gi)) {
                face(&mut s, mesh.triangles[f as usize]);
            }
        }
    }
    s
}
