//! PLY: ASCII and binary little-endian, faces (any polygon, fan-triangulated) or points only.
//! Counts in the header are checked against the limits and the input length before anything is
//! allocated, so a lying header cannot ask for gigabytes.

use super::{ImportOptions, IoError};
use crate::geom::mesh::TriMesh;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn read_le(self, b: &[u8]) -> f64 {
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

fn err(msg: impl Into<String>) -> IoError {
    IoError::Ply(msg.into())
}

pub(super) fn read_ply(
    bytes: &[u8],
    options: &ImportOptions,
    notes: &mut Vec<String>,
) -> Result<TriMesh, IoError> {
    let end = find_header_end(bytes).ok_or_else(|| {
        err("no 'end_header' line: this is not a PLY file, or its header is cut short")
    })?;
    let header = std::str::from_utf8(&bytes[..end.0]).map_err(|_| err("the header is not text"))?;
    let body = &bytes[end.1..];
    let (binary, elements) = parse_header(header)?;
    check_counts(&elements, binary, body.len(), options)?;
    let mut read = Read {
        mesh: TriMesh::default(),
        normals: Vec::new(),
        uvs: Vec::new(),
        polygons: 0,
    };
    let mut cursor = Cursor {
        data: body,
        pos: 0,
        binary,
    };
    for e in &elements {
        read.element(e, &mut cursor, options)?;
    }
    let Read {
        mut mesh,
        normals,
        uvs,
        polygons,
    } = read;
    let n = mesh.positions.len();
    if let Some((f, t)) = mesh
        .triangles
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&v| v as usize >= n))
    {
        return Err(err(format!(
            "face {f} names vertex {} but there are only {n} vertices",
            t.iter().max().unwrap_or(&0)
        )));
    }
    if normals.len() == n && n > 0 {
        mesh.normals = Some(normals);
    }
    if uvs.len() == n && n > 0 {
        mesh.uvs = Some(uvs);
    }
    if polygons > 0 {
        notes.push(format!(
            "{polygons} polygons with more than three corners were triangulated"
        ));
    }
    if mesh.triangles.is_empty() {
        notes.push("the file holds points only (no faces)".into());
    }
    Ok(mesh)
}

/// The header's format (binary or not) and its elements with their properties.
fn parse_header(header: &str) -> Result<(bool, Vec<Element>), IoError> {
    let mut lines = header.lines().map(str::trim);
    if lines.next() != Some("ply") {
        return Err(err("the file does not start with 'ply'"));
    }
    let mut binary = None;
    let mut elements: Vec<Element> = Vec::new();
    for line in lines {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["format", "ascii", _] => binary = Some(false),
            ["format", "binary_little_endian", _] => binary = Some(true),
            ["format", "binary_big_endian", _] => {
                return Err(err(
                    "binary big-endian PLY is not supported; re-save it as binary little-endian or ASCII",
                ));
            }
            ["element", name, count] => {
                let count: usize = count
                    .parse()
                    .map_err(|_| err(format!("element '{name}' has a bad count '{count}'")))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            ["property", "list", c, i, name] => {
                let (Some(count), Some(item)) = (Scalar::parse(c), Scalar::parse(i)) else {
                    return Err(err(format!("unknown list type in '{line}'")));
                };
                elements
                    .last_mut()
                    .ok_or_else(|| err("a property comes before any element"))?
                    .props
                    .push(Property::List {
                        name: name.to_string(),
                        count,
                        item,
                    });
            }
            ["property", ty, name] => {
                let ty = Scalar::parse(ty)
                    .ok_or_else(|| err(format!("unknown property type in '{line}'")))?;
                elements
                    .last_mut()
                    .ok_or_else(|| err("a property comes before any element"))?
                    .props
                    .push(Property::Scalar {
                        name: name.to_string(),
                        ty,
                    });
            }
            ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => return Err(err(format!("unexpected header line '{line}'"))),
        }
    }
    let binary = binary.ok_or_else(|| err("the header has no 'format' line"))?;
    Ok((binary, elements))
}

/// Every element costs at least one byte (ASCII) or its fixed size (binary) per item: a count
/// larger than the data could hold is a lie, refused before allocating; so are more faces than
/// allowed.
fn check_counts(
    elements: &[Element],
    binary: bool,
    body_len: usize,
    options: &ImportOptions,
) -> Result<(), IoError> {
    for e in elements {
        let min_item = if binary {
            e.props
                .iter()
                .map(|p| match p {
                    Property::Scalar { ty, .. } => ty.size(),
                    Property::List { count, .. } => count.size(),
                })
                .sum::<usize>()
                .max(1)
        } else {
            1
        };
        if e.count.saturating_mul(min_item) > body_len {
            return Err(err(format!(
                "the header promises {} {} items but the file is too short for them; it is truncated",
                e.count, e.name
            )));
        }
        if e.name == "face" && e.count > options.max_triangles {
            return Err(IoError::TooManyTriangles {
                triangles: e.count,
                limit: options.max_triangles,
            });
        }
    }
    Ok(())
}

/// What the body's elements give, read item by item.
struct Read {
    mesh: TriMesh,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    /// Faces of more than three corners, triangulated.
    polygons: usize,
}

impl Read {
    /// Reads element `e`'s items: vertices (positions, normals and texture coordinates when it
    /// has them) and faces (fans of their corner lists); other elements are read past.
    fn element(
        &mut self,
        e: &Element,
        cursor: &mut Cursor,
        options: &ImportOptions,
    ) -> Result<(), IoError> {
        let mesh = &mut self.mesh;
        let is_vertex = e.name == "vertex";
        let is_face = e.name == "face";
        let idx = |n: &str| {
            e.props
                .iter()
                .position(|p| matches!(p, Property::Scalar { name, .. } if name == n))
        };
        let (ix, iy, iz) = (idx("x"), idx("y"), idx("z"));
        let (inx, iny, inz) = (idx("nx"), idx("ny"), idx("nz"));
        let iu = idx("u").or(idx("s")).or(idx("texture_u"));
        let iv = idx("v").or(idx("t")).or(idx("texture_v"));
        if is_vertex {
            if ix.is_none() || iy.is_none() || iz.is_none() {
                return Err(err("the vertex element has no x, y and z"));
            }
            mesh.positions.reserve(e.count);
        }
        let mut scalars = vec![0f64; e.props.len()];
        for item in 0..e.count {
            for (k, p) in e.props.iter().enumerate() {
                match p {
                    Property::Scalar { ty, .. } => scalars[k] = cursor.scalar(*ty)?,
                    Property::List {
                        name,
                        count,
                        item: it,
                    } => {
                        let n = cursor.scalar(*count)?;
                        if !(0.0..=1024.0).contains(&n) {
                            return Err(err(format!(
                                "{} {item} has a list of {n} entries",
                                e.name
                            )));
                        }
                        let n = n as usize;
                        let mut list = Vec::with_capacity(n);
                        for _ in 0..n {
                            list.push(cursor.scalar(*it)?);
                        }
                        if is_face && (name == "vertex_indices" || name == "vertex_index") && n >= 3
                        {
                            self.polygons += (n > 3) as usize;
                            for j in 1..n - 1 {
                                let tri = [list[0], list[j], list[j + 1]];
                                if tri
                                    .iter()
                                    .any(|&v| v < 0.0 || v >= u32::MAX as f64 || v.fract() != 0.0)
                                {
                                    return Err(err(format!(
                                        "face {item} has an invalid vertex index"
                                    )));
                                }
                                mesh.triangles.push(tri.map(|v| v as u32));
                            }
                        }
                    }
                }
            }
            if is_vertex {
                let g = |i: Option<usize>| i.map(|i| scalars[i] as f32).unwrap_or(0.0);
                mesh.positions.push(Vec3::new(g(ix), g(iy), g(iz)));
                if inx.is_some() && iny.is_some() && inz.is_some() {
                    self.normals.push(Vec3::new(g(inx), g(iny), g(inz)));
                }
                if iu.is_some() && iv.is_some() {
                    self.uvs.push(Vec2::new(g(iu), g(iv)));
                }
            }
            if mesh.triangles.len() > options.max_triangles {
                return Err(IoError::TooManyTriangles {
                    triangles: mesh.triangles.len(),
                    limit: options.max_triangles,
                });
            }
        }
        Ok(())
    }
}

/// (end of the header text, start of the body): the byte after "end_header\n" (or "\r\n").
fn find_header_end(bytes: &[u8]) -> Option<(usize, usize)> {
    let limit = bytes.len().min(64 * 1024);
    let tag = b"end_header";
    let pos = bytes[..limit].windows(tag.len()).position(|w| w == tag)?;
    let mut body = pos + tag.len();
    while body < bytes.len() && (bytes[body] == b'\r' || bytes[body] == b' ') {
        body += 1;
    }
    if bytes.get(body) == Some(&b'\n') {
        body += 1;
    }
    Some((pos, body))
}

struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    binary: bool,
}

impl Cursor<'_> {
    fn scalar(&mut self, ty: Scalar) -> Result<f64, IoError> {
        if self.binary {
            let n = ty.size();
            let b = self
                .data
                .get(self.pos..self.pos + n)
                .ok_or_else(|| err("the data ends early; the file is truncated"))?;
            self.pos += n;
            Ok(ty.read_le(b))
        } else {
            while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            let start = self.pos;
            while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
                self.pos += 1;
            }
            if start == self.pos {
                return Err(err("the data ends early; the file is truncated"));
            }
            let word = std::str::from_utf8(&self.data[start..self.pos])
                .map_err(|_| err("a number is not text"))?;
            word.parse::<f64>()
                .map_err(|_| err(format!("'{word}' is not a number")))
        }
    }
}

/// Binary little-endian PLY with positions, normals and UVs when present, and triangle faces.
pub fn write_ply(mesh: &TriMesh) -> Vec<u8> {
    let mut h = String::from(
        "ply\nformat binary_little_endian 1.0\ncomment hakka-museum mesh, metres, Y up\n",
    );
    h += &format!(
        "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        mesh.positions.len()
    );
    if mesh.normals.is_some() {
        h += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if mesh.uvs.is_some() {
        h += "property float s\nproperty float t\n";
    }
    h += &format!(
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.triangles.len()
    );
    let mut out = h.into_bytes();
    for (i, p) in mesh.positions.iter().enumerate() {
        for c in p.to_array() {
            out.extend_from_slice(&c.to_le_bytes());
        }
        if let Some(n) = &mesh.normals {
            for c in n[i].to_array() {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        if let Some(uv) = &mesh.uvs {
            for c in uv[i].to_array() {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    for t in &mesh.triangles {
        out.push(3);
        for v in t {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}
