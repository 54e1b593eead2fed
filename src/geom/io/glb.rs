//! glTF 2.0 / GLB. Reading: every mesh primitive of the default scene (or of every root node),
//! node transforms applied, triangle strips and fans converted, one face group per primitive
//! named after its material (else its mesh). Primitives of one node that share a POSITION
//! accessor share vertices, so a mesh written by `write_glb` reads back with its topology.
//!
//! Writing: one node and mesh per part, one primitive per face group, all primitives of a part
//! sharing one set of vertex accessors; a material per primitive named after the group, with the
//! part's base colour. The output passes the Khronos glTF-Validator with no errors.

use super::{ImportOptions, IoError};
use crate::geom::mesh::{FaceGroup, TriMesh};
use glam::{Mat3, Mat4, Vec2, Vec3};
use serde_json::json;
use std::collections::HashMap;

fn err(msg: impl Into<String>) -> IoError {
    IoError::Gltf(msg.into())
}

/// A binary glTF's header and chunk lengths checked against the bytes there are, before the
/// `gltf` crate reads them (a length larger than the file makes its reader subtract with
/// overflow). Text glTF (not starting with the magic) passes unchecked.
fn check_glb_header(bytes: &[u8]) -> Result<(), IoError> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as usize)
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(err("the GLB header is cut short (under 12 bytes)"));
    };
    if version != 2 {
        return Err(err(format!(
            "the GLB is version {version}; only glTF 2.0 is read"
        )));
    }
    if length > bytes.len() {
        return Err(err(format!(
            "the GLB header says the file is {length} bytes but it holds {}; it is cut short or corrupt",
            bytes.len()
        )));
    }
    let mut at = 12;
    let mut chunk = 0;
    while at < length {
        let Some(chunk_len) = word(at) else {
            return Err(err(format!(
                "chunk {chunk} of the GLB has no complete header at byte {at}; the file is corrupt"
            )));
        };
        let end = (at + 8).checked_add(chunk_len).filter(|&e| e <= length);
        let Some(end) = end else {
            return Err(err(format!(
                "chunk {chunk} of the GLB says it is {chunk_len} bytes but only {} are left in the file; it is cut short or corrupt",
                length.saturating_sub(at + 8)
            )));
        };
        at = end;
        chunk += 1;
    }
    Ok(())
}

pub(super) fn read_gltf(
    bytes: &[u8],
    options: &ImportOptions,
    resolve: &dyn Fn(&str) -> Option<Vec<u8>>,
    notes: &mut Vec<String>,
    colour: &mut Option<[f32; 4]>,
) -> Result<TriMesh, IoError> {
    check_glb_header(bytes)?;
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| err(e.to_string()))?;
    let buffers = load_buffers(&gltf, resolve)?;
    check_ranges(&gltf.document, &buffers)?;
    let total_tris: usize = gltf
        .document
        .meshes()
        .flat_map(|m| m.primitives())
        .map(|p| {
            p.indices().map_or_else(
                || p.get(&gltf::Semantic::Positions).map_or(0, |a| a.count()),
                |a| a.count(),
            ) / 3
        })
        .sum();
    if total_tris > options.max_triangles {
        return Err(IoError::TooManyTriangles {
            triangles: total_tris,
            limit: options.max_triangles,
        });
    }
    let mut acc = Gathered {
        out: TriMesh {
            uvs: Some(Vec::new()),
            normals: Some(Vec::new()),
            ..Default::default()
        },
        all_uv: true,
        all_n: true,
        by_material: HashMap::new(),
    };
    for (node, world) in nodes_in_scene(&gltf.document)? {
        if let Some(mesh) = node.mesh() {
            acc.add_mesh(&mesh, world, &buffers, notes)?;
        }
    }
    acc.finish(colour)
}

/// The file's buffers: the GLB's binary chunk, data URIs, or files `resolve` finds beside it;
/// each at least as long as it declares.
fn load_buffers(
    gltf: &gltf::Gltf,
    resolve: &dyn Fn(&str) -> Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, IoError> {
    let mut buffers: Vec<Vec<u8>> = Vec::new();
    for b in gltf.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| err("the GLB has no binary chunk but its buffer needs one"))?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let b64 = rest
                        .split_once(";base64,")
                        .map(|(_, d)| d)
                        .ok_or_else(|| err("a data URI buffer is not base64"))?;
                    decode_base64(b64)
                        .ok_or_else(|| err("a data URI buffer is not valid base64"))?
                } else {
                    resolve(uri).ok_or_else(|| {
                        err(format!(
                            "the external buffer '{uri}' was not found next to the file"
                        ))
                    })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} holds {} bytes but declares {}; the file is truncated",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Every accessor must lie inside its view and every view inside its buffer, else the reader
/// would read past the end.
fn check_ranges(doc: &gltf::Document, buffers: &[Vec<u8>]) -> Result<(), IoError> {
    for v in doc.views() {
        let end = v
            .offset()
            .checked_add(v.length())
            .ok_or_else(|| err("a buffer view overflows"))?;
        if end > buffers.get(v.buffer().index()).map_or(0, |b| b.len()) {
            return Err(err(format!(
                "buffer view {} reaches past the end of its buffer",
                v.index()
            )));
        }
    }
    for a in doc.accessors() {
        let Some(view) = a.view() else {
            return Err(err(format!(
                "accessor {} has no data (sparse-only accessors are not supported)",
                a.index()
            )));
        };
        let elem = a.size();
        let stride = view.stride().unwrap_or(elem).max(elem);
        let need = if a.count() == 0 {
            0
        } else {
            a.offset() + stride * (a.count() - 1) + elem
        };
        if need > view.length() {
            return Err(err(format!(
                "accessor {} reaches past the end of its buffer view",
                a.index()
            )));
        }
    }
    Ok(())
}

/// The nodes of the default scene (or the first, or every root node when there is no scene),
/// each with its world transform, depth first.
fn nodes_in_scene(doc: &gltf::Document) -> Result<Vec<(gltf::Node<'_>, Mat4)>, IoError> {
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    let roots: Vec<gltf::Node> = match &scene {
        Some(s) => s.nodes().collect(),
        None => {
            let mut is_child = vec![false; doc.nodes().count()];
            for n in doc.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut out = Vec::new();
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 64 {
            return Err(err(
                "the node hierarchy is more than 64 levels deep (a cycle?)",
            ));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children() {
            stack.push((c, world, depth + 1));
        }
        out.push((node, world));
    }
    Ok(out)
}

/// The triangles of a primitive's indices in its mode, wound as the node's transform leaves
/// them.
fn primitive_triangles(idx: &[u32], mode: gltf::mesh::Mode, flip: bool) -> Vec<[u32; 3]> {
    let mut tris: Vec<[u32; 3]> = match mode {
        gltf::mesh::Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        gltf::mesh::Mode::TriangleStrip => (2..idx.len())
            .map(|i| {
                if i % 2 == 0 {
                    [idx[i - 2], idx[i - 1], idx[i]]
                } else {
                    [idx[i - 1], idx[i - 2], idx[i]]
                }
            })
            .collect(),
        _ => (2..idx.len())
            .map(|i| [idx[0], idx[i - 1], idx[i]])
            .collect(),
    };
    if flip {
        tris.iter_mut().for_each(|t| t.swap(1, 2));
    }
    tris
}

/// The scene's meshes gathered into one: normals and texture coordinates while every
/// primitive has them, and the faces of each material with a plain base colour (no texture),
/// to name the cloth's colour.
struct Gathered {
    out: TriMesh,
    all_uv: bool,
    all_n: bool,
    by_material: HashMap<usize, (usize, [f32; 4])>,
}

impl Gathered {
    /// Adds the triangle primitives of `mesh` at `world` (a face group per material or mesh).
    fn add_mesh(
        &mut self,
        mesh: &gltf::Mesh,
        world: Mat4,
        buffers: &[Vec<u8>],
        notes: &mut Vec<String>,
    ) -> Result<(), IoError> {
        let flip = Mat3::from_mat4(world).determinant() < 0.0;
        let mut base_of_accessor: HashMap<usize, u32> = HashMap::new();
        for prim in mesh.primitives() {
            let mode = prim.mode();
            if !matches!(
                mode,
                gltf::mesh::Mode::Triangles
                    | gltf::mesh::Mode::TriangleStrip
                    | gltf::mesh::Mode::TriangleFan
            ) {
                notes.push(format!(
                    "a {mode:?} primitive of mesh '{}' has no faces and was skipped",
                    mesh.name().unwrap_or("?")
                ));
                continue;
            }
            let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else {
                continue;
            };
            let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
            let base = match base_of_accessor.get(&pos_acc.index()) {
                Some(&b) => b,
                None => {
                    let b = self.add_vertices(&reader, world)?;
                    base_of_accessor.insert(pos_acc.index(), b);
                    b
                }
            };
            let count = pos_acc.count() as u32;
            let idx: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..count).collect(),
            };
            if let Some(&bad) = idx.iter().find(|&&i| i >= count) {
                return Err(err(format!(
                    "mesh '{}' has index {bad} but only {count} vertices",
                    mesh.name().unwrap_or("?")
                )));
            }
            let tris = primitive_triangles(&idx, mode, flip);
            let material = prim.material();
            if let Some(m) = material.index() {
                let pbr = material.pbr_metallic_roughness();
                if pbr.base_color_texture().is_none() {
                    let e = self
                        .by_material
                        .entry(m)
                        .or_insert((0, pbr.base_color_factor()));
                    e.0 += tris.len();
                }
            }
            let out = &mut self.out;
            let first = out.triangles.len() as u32;
            out.triangles
                .extend(tris.into_iter().map(|t| t.map(|v| v + base)));
            let name = prim
                .material()
                .name()
                .map(str::to_string)
                .or_else(|| mesh.name().map(str::to_string))
                .unwrap_or_else(|| format!("mesh{}_{}", mesh.index(), prim.index()));
            let faces = first..out.triangles.len() as u32;
            match out.groups.iter_mut().find(|g| g.name == name) {
                Some(g) => g.faces.extend(faces),
                None => out.groups.push(FaceGroup {
                    name,
                    faces: faces.collect(),
                }),
            }
        }
        Ok(())
    }

    /// Adds a primitive's vertices (positions, and normals and texture coordinates while every
    /// primitive so far had them) at `world`; returns the index of the first.
    fn add_vertices<'a, 's, F>(
        &mut self,
        reader: &gltf::mesh::Reader<'a, 's, F>,
        world: Mat4,
    ) -> Result<u32, IoError>
    where
        F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
    {
        let out = &mut self.out;
        let b = out.positions.len() as u32;
        let positions: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or_else(|| err("unreadable positions"))?
            .collect();
        let n = positions.len();
        out.positions.extend(
            positions
                .into_iter()
                .map(|p| world.transform_point3(Vec3::from(p))),
        );
        let normal_m = Mat3::from_mat4(world).inverse().transpose();
        match reader.read_normals() {
            Some(it) if self.all_n => {
                let before = out.normals.as_ref().map_or(0, |v| v.len());
                let nv = out.normals.as_mut().expect("normals present");
                nv.extend(it.map(|v| (normal_m * Vec3::from(v)).normalize_or(Vec3::Y)));
                if nv.len() - before != n {
                    self.all_n = false;
                }
            }
            _ => self.all_n = false,
        }
        match reader.read_tex_coords(0) {
            Some(it) if self.all_uv => {
                let before = out.uvs.as_ref().map_or(0, |v| v.len());
                let uv = out.uvs.as_mut().expect("uvs present");
                uv.extend(it.into_f32().map(Vec2::from));
                if uv.len() - before != n {
                    self.all_uv = false;
                }
            }
            _ => self.all_uv = false,
        }
        Ok(b)
    }

    /// The mesh, its normals and texture coordinates kept only if every vertex has them; the
    /// colour of the material over most faces (lowest index among equals).
    fn finish(self, colour: &mut Option<[f32; 4]>) -> Result<TriMesh, IoError> {
        let mut out = self.out;
        if !self.all_uv
            || out
                .uvs
                .as_ref()
                .is_some_and(|u| u.len() != out.positions.len())
        {
            out.uvs = None;
        }
        if !self.all_n
            || out
                .normals
                .as_ref()
                .is_some_and(|u| u.len() != out.positions.len())
        {
            out.normals = None;
        }
        if out.positions.is_empty() {
            return Err(IoError::NoGeometry(
                "the glTF scene has no triangle meshes".into(),
            ));
        }
        *colour = self
            .by_material
            .into_iter()
            .max_by(|a, b| a.1.0.cmp(&b.1.0).then(b.0.cmp(&a.0)))
            .map(|(_, (_, c))| c);
        Ok(out)
    }
}

fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' | b'\n' | b'\r' => continue,
            _ => return None,
        } as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Some(out)
}

/// A value in [−1, 1] as a normalised `i16` (glTF: `round(c × 32767)`).
fn snorm16(c: f32) -> i16 {
    (c.clamp(-1.0, 1.0) * 32767.0).round() as i16
}

/// A value in [−1, 1] as a normalised `i8`.
fn snorm8(c: f32) -> i8 {
    (c.clamp(-1.0, 1.0) * 127.0).round() as i8
}

/// One mesh of a GLB file, with its material.
pub struct GlbPart<'a> {
    pub name: &'a str,
    pub mesh: &'a TriMesh,
    /// Linear RGBA base colour.
    pub base_colour: [f32; 4],
    /// Single-layer garments are seen from both sides.
    pub double_sided: bool,
    /// Face groups drawn in another colour (contrast edging).
    pub group_colours: &'a [(&'a str, [f32; 4])],
}

/// A self-contained GLB (JSON + one binary chunk) of the parts.
pub fn write_glb(parts: &[GlbPart]) -> Vec<u8> {
    write_glb_encoded(parts, Encoding::Float)
}

/// How a GLB's vertices are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Positions and normals as `f32`, corners as `u32`: exact, and what every reader reads.
    Float,
    /// For a browser to download (KHR_mesh_quantization, which three.js's GLTFLoader reads):
    /// positions as normalised `i16` inside each part's bounding cube (its node's translation
    /// and uniform scale undo it; 1.8 m in 65,534 steps is 0.03 mm), normals as normalised `i8`,
    /// corners as `u16` where a part has fewer than 65,536 vertices. About half the bytes, and
    /// they gzip better. This crate's own importer does not read it.
    Quantised,
}

/// A GLB's binary chunk as it is filled, with its buffer views and accessors.
#[derive(Default)]
struct Chunks {
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
}

impl Chunks {
    /// A buffer view of `data`, 4-byte aligned; `stride` 0 for tightly packed elements.
    fn view(&mut self, data: &[u8], target: u32, stride: usize) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(data);
        let mut view =
            json!({"buffer": 0, "byteOffset": offset, "byteLength": data.len(), "target": target});
        if stride > 0 {
            view["byteStride"] = json!(stride);
        }
        self.views.push(view);
        self.views.len() - 1
    }

    fn accessor(&mut self, a: serde_json::Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

/// A part's positions and normals as accessors (position's, normal's), and where a quantised
/// part's node puts it (centre, uniform scale).
fn vertex_attributes(
    c: &mut Chunks,
    m: &TriMesh,
    quantised: bool,
) -> (usize, usize, Option<(Vec3, f32)>) {
    let normals = m
        .normals
        .clone()
        .unwrap_or_else(|| m.compute_vertex_normals());
    let bb = m.bounding_box();
    // Quantised: each position as (p − centre) / half, half the largest half-extent.
    let centre = (bb.min + bb.max) * 0.5;
    let half = ((bb.max - bb.min) * 0.5).max_element().max(1e-6);
    let mut pos_bytes = Vec::with_capacity(m.positions.len() * 12);
    let mut nrm_bytes = Vec::with_capacity(m.positions.len() * 12);
    for (p, n) in m.positions.iter().zip(&normals) {
        let n = n.normalize_or(Vec3::Y);
        if quantised {
            for x in ((*p - centre) / half).to_array() {
                pos_bytes.extend_from_slice(&snorm16(x).to_le_bytes());
            }
            pos_bytes.extend_from_slice(&[0, 0]);
            nrm_bytes.extend(n.to_array().map(|x| snorm8(x) as u8));
            nrm_bytes.push(0);
        } else {
            p.to_array()
                .iter()
                .for_each(|x| pos_bytes.extend_from_slice(&x.to_le_bytes()));
            n.to_array()
                .iter()
                .for_each(|x| nrm_bytes.extend_from_slice(&x.to_le_bytes()));
        }
    }
    let count = m.positions.len();
    if quantised {
        let pv = c.view(&pos_bytes, 34962, 8);
        let (lo, hi) = ((bb.min - centre) / half, (bb.max - centre) / half);
        let (lo, hi) = (lo.to_array().map(snorm16), hi.to_array().map(snorm16));
        let pos = c.accessor(
            json!({"bufferView": pv, "componentType": 5122, "normalized": true,
            "count": count, "type": "VEC3", "min": lo, "max": hi}),
        );
        let nv = c.view(&nrm_bytes, 34962, 4);
        let nrm = c.accessor(
            json!({"bufferView": nv, "componentType": 5120, "normalized": true,
            "count": count, "type": "VEC3"}),
        );
        (pos, nrm, Some((centre, half)))
    } else {
        let pv = c.view(&pos_bytes, 34962, 0);
        let pos = c.accessor(
            json!({"bufferView": pv, "componentType": 5126, "count": count, "type": "VEC3",
            "min": bb.min.to_array(), "max": bb.max.to_array()}),
        );
        let nv = c.view(&nrm_bytes, 34962, 0);
        let nrm = c.accessor(
            json!({"bufferView": nv, "componentType": 5126, "count": count, "type": "VEC3"}),
        );
        (pos, nrm, None)
    }
}

/// A GLB of the parts, its vertices stored as `encoding` says.
pub fn write_glb_encoded(parts: &[GlbPart], encoding: Encoding) -> Vec<u8> {
    let quantised = encoding == Encoding::Quantised;
    let mut c = Chunks::default();
    let mut meshes = Vec::new();
    let mut materials = Vec::new();
    let mut nodes = Vec::new();
    for part in parts {
        let m = part.mesh;
        if m.positions.is_empty() || m.triangles.is_empty() {
            continue;
        }
        let (pos_acc, nrm_acc, placed) = vertex_attributes(&mut c, m, quantised);
        let count = m.positions.len();
        let f32s = |v: &mut Vec<u8>, xs: &[f32]| {
            xs.iter()
                .for_each(|x| v.extend_from_slice(&x.to_le_bytes()))
        };
        let short_corners = quantised && count <= u16::MAX as usize;
        let uv_acc = m.uvs.as_ref().filter(|u| u.len() == m.positions.len()).map(|uvs| {
            let mut b = Vec::with_capacity(uvs.len() * 8);
            uvs.iter().for_each(|t| f32s(&mut b, &t.to_array()));
            let v = c.view(&b, 34962, 0);
            c.accessor(json!({"bufferView": v, "componentType": 5126, "count": uvs.len(), "type": "VEC2"}))
        });
        let group_of = m.face_group_index();
        let mut runs: Vec<(String, Vec<u32>)> = Vec::new();
        let ungrouped: Vec<u32> = (0..m.triangles.len() as u32)
            .filter(|&f| group_of[f as usize].is_none())
            .collect();
        if !ungrouped.is_empty() {
            runs.push((part.name.to_string(), ungrouped));
        }
        for (gi, g) in m.groups.iter().enumerate() {
            let faces: Vec<u32> = g
                .faces
                .iter()
                .copied()
                .filter(|&f| group_of.get(f as usize) == Some(&Some(gi)))
                .collect();
            if !faces.is_empty() {
                runs.push((g.name.clone(), faces));
            }
        }
        let mut prims = Vec::new();
        for (name, faces) in runs {
            let mut ib = Vec::with_capacity(faces.len() * 12);
            for &f in &faces {
                for v in m.triangles[f as usize] {
                    if short_corners {
                        ib.extend_from_slice(&(v as u16).to_le_bytes());
                    } else {
                        ib.extend_from_slice(&v.to_le_bytes());
                    }
                }
            }
            let iv = c.view(&ib, 34963, 0);
            let kind = if short_corners { 5123 } else { 5125 };
            let indices = c.accessor(json!({"bufferView": iv, "componentType": kind, "count": faces.len() * 3, "type": "SCALAR"}));
            let [r, g, b, a] = part
                .group_colours
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(part.base_colour, |c| c.1);
            materials.push(json!({"name": name, "doubleSided": part.double_sided,
                "pbrMetallicRoughness": {"baseColorFactor": [r, g, b, a], "metallicFactor": 0.0, "roughnessFactor": 0.85}}));
            let mut attrs = json!({"POSITION": pos_acc, "NORMAL": nrm_acc});
            if let Some(u) = uv_acc {
                attrs["TEXCOORD_0"] = json!(u);
            }
            prims.push(json!({"attributes": attrs, "indices": indices, "material": materials.len() - 1, "mode": 4}));
        }
        meshes.push(json!({"name": part.name, "primitives": prims}));
        let mut node = json!({"name": part.name, "mesh": meshes.len() - 1});
        if let Some((centre, half)) = placed {
            node["translation"] = json!(centre.to_array());
            node["scale"] = json!([half, half, half]);
        }
        nodes.push(node);
    }
    let Chunks {
        mut bin,
        views,
        accessors,
    } = c;
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "hakka-museum"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
    });
    if !bin.is_empty() {
        doc["buffers"] = json!([{"byteLength": bin.len()}]);
    }
    if quantised {
        doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    }
    container(&doc, &bin)
}

/// The GLB container: header, the JSON chunk (space-padded), the binary chunk when there is one.
fn container(doc: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(doc).expect("JSON of plain values");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
    }
    out
}
