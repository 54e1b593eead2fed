//! Mesh import and export on bytes (no file system here: the CLI and the collection store read
//! and write files). Formats: OBJ (tobj), PLY (ASCII and binary little-endian, ours), glTF 2.0 /
//! GLB (gltf crate to read, our own writer).
//!
//! Import normalises units only: a file's frame is never changed beyond the unit scale, and the
//! report says what was converted.

mod glb;
mod obj;
mod ply;

pub use glb::{Encoding, GlbPart, write_glb, write_glb_encoded};
pub use obj::write_obj;
pub use ply::write_ply;

use super::mesh::TriMesh;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Obj,
    Ply,
    Gltf,
    Glb,
}

impl Format {
    /// The format named by a file name's extension.
    pub fn from_path(path: &str) -> Result<Format, IoError> {
        let ext = path.rsplit('.').next().unwrap_or("").to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Ok(Format::Obj),
            "ply" => Ok(Format::Ply),
            "gltf" => Ok(Format::Gltf),
            "glb" => Ok(Format::Glb),
            _ => Err(IoError::UnknownFormat {
                name: path.to_string(),
            }),
        }
    }
}

/// Length units a file may be written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    Metres,
    Decimetres,
    Centimetres,
    Millimetres,
}

impl Units {
    /// Metres per file unit.
    pub fn to_metres(self) -> f32 {
        match self {
            Units::Metres => 1.0,
            Units::Decimetres => 0.1,
            Units::Centimetres => 0.01,
            Units::Millimetres => 0.001,
        }
    }

    /// Guesses the unit from the largest bounding-box side, assuming the object is between
    /// 0.4 m and 4 m across (a person, a garment, a mannequin): a 1.7 m body reads 1.7, 17, 170
    /// or 1700, each in its own band. MakeHuman's meshes are decimetres and land in that band.
    pub fn detect(largest_extent: f32) -> Units {
        if largest_extent <= 4.0 {
            Units::Metres
        } else if largest_extent <= 40.0 {
            Units::Decimetres
        } else if largest_extent <= 400.0 {
            Units::Centimetres
        } else {
            Units::Millimetres
        }
    }

    pub fn parse(s: &str) -> Option<Units> {
        match s {
            "m" | "metres" | "meters" => Some(Units::Metres),
            "dm" | "decimetres" | "decimeters" => Some(Units::Decimetres),
            "cm" | "centimetres" | "centimeters" => Some(Units::Centimetres),
            "mm" | "millimetres" | "millimeters" => Some(Units::Millimetres),
            _ => None,
        }
    }
}

/// Import settings. Defaults: units detected, at most 5 million triangles and 512 MiB of input.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// `None` detects the unit from the size (see `Units::detect`).
    pub units: Option<Units>,
    /// Larger meshes are refused before their faces are allocated.
    pub max_triangles: usize,
    /// Larger inputs are refused before they are parsed.
    pub max_bytes: usize,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            units: None,
            max_triangles: 5_000_000,
            max_bytes: 512 << 20,
        }
    }
}

impl ImportOptions {
    pub fn with_units(mut self, units: Option<Units>) -> Self {
        self.units = units;
        self
    }
    pub fn with_max_triangles(mut self, n: usize) -> Self {
        self.max_triangles = n;
        self
    }
}

/// What an import found and did.
#[derive(Clone, Debug, Serialize)]
pub struct ImportReport {
    pub format: Format,
    pub units_detected: Units,
    /// Metres per file unit that was applied to every coordinate.
    pub scale_applied: f32,
    /// Whether the unit came from the caller rather than detection.
    pub units_given: bool,
    pub vertices: usize,
    pub triangles: usize,
    pub groups: Vec<String>,
    /// Anything a curator should know (triangulated n-gons, merged UV seams, skipped primitives).
    pub notes: Vec<String>,
    /// The base colour (linear RGBA) of the material over most faces, when a glTF gives one
    /// plainly (not from a texture).
    pub base_colour: Option<[f32; 4]>,
}

#[derive(Debug, thiserror::Error)]
pub enum IoError {
    #[error("'{name}' is not a mesh format we read; use .obj, .ply, .gltf or .glb")]
    UnknownFormat { name: String },
    #[error("the file is empty")]
    Empty,
    #[error("the file is {bytes} bytes, over the limit of {limit}; split it or raise the limit")]
    TooLarge { bytes: usize, limit: usize },
    #[error(
        "the mesh has {triangles} triangles, over the limit of {limit}; decimate it first or raise the limit"
    )]
    TooManyTriangles { triangles: usize, limit: usize },
    #[error(
        "the OBJ file could not be read: {0}; check that it is a text OBJ file and not cut short"
    )]
    Obj(String),
    #[error("the PLY file could not be read: {0}")]
    Ply(String),
    #[error("the glTF file could not be read: {0}")]
    Gltf(String),
    #[error(
        "the {format:?} reader failed on this file; it is corrupt or not what its name says (the collection is unchanged)"
    )]
    ReaderFailed { format: Format },
    #[error("the file has no geometry: {0}")]
    NoGeometry(String),
    #[error(
        "coordinate {index} is not a finite number; the file is corrupt or was exported wrongly"
    )]
    NonFinite { index: usize },
}

/// Reads a mesh from `bytes` in `format`. `resolve` supplies external buffers a `.gltf` names
/// by URI (return `None` when there is none: the error says which is missing).
pub fn import(
    bytes: &[u8],
    format: Format,
    options: &ImportOptions,
    resolve: &dyn Fn(&str) -> Option<Vec<u8>>,
) -> Result<(TriMesh, ImportReport), IoError> {
    if bytes.is_empty() {
        return Err(IoError::Empty);
    }
    if bytes.len() > options.max_bytes {
        return Err(IoError::TooLarge {
            bytes: bytes.len(),
            limit: options.max_bytes,
        });
    }
    let mut notes = Vec::new();
    let mut base_colour = None;
    // The readers lean on third-party parsers (tobj, gltf); a panic in one is a corrupt file,
    // said in words, never the end of the program or the museum.
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match format {
        Format::Obj => obj::read_obj(bytes, options, &mut notes),
        Format::Ply => ply::read_ply(bytes, options, &mut notes),
        Format::Gltf | Format::Glb => {
            glb::read_gltf(bytes, options, resolve, &mut notes, &mut base_colour)
        }
    }));
    let mut mesh = read.map_err(|_| IoError::ReaderFailed { format })??;
    if mesh.triangles.len() > options.max_triangles {
        return Err(IoError::TooManyTriangles {
            triangles: mesh.triangles.len(),
            limit: options.max_triangles,
        });
    }
    if let Some(index) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(IoError::NonFinite { index });
    }
    if mesh.positions.is_empty() {
        return Err(IoError::NoGeometry("no vertices".into()));
    }
    let extent = mesh.bounding_box().size().max_element();
    let (units, given) = match options.units {
        Some(u) => (u, true),
        None => (Units::detect(extent), false),
    };
    let scale = units.to_metres();
    if scale != 1.0 {
        mesh.scale(scale);
        notes.push(format!(
            "coordinates were in {units:?} ({}), scaled by {scale} to metres",
            if given {
                "as given"
            } else {
                "detected from the size"
            }
        ));
    }
    let report = ImportReport {
        format,
        units_detected: units,
        scale_applied: scale,
        units_given: given,
        vertices: mesh.positions.len(),
        triangles: mesh.triangles.len(),
        groups: mesh.groups.iter().map(|g| g.name.clone()).collect(),
        notes,
        base_colour,
    };
    Ok((mesh, report))
}

/// Writes `mesh` in `format` (GLB for both glTF kinds: one self-contained file).
pub fn export(mesh: &TriMesh, format: Format, base_colour: [f32; 4]) -> Vec<u8> {
    match format {
        Format::Obj => write_obj(mesh).into_bytes(),
        Format::Ply => write_ply(mesh),
        Format::Gltf | Format::Glb => write_glb(&[GlbPart {
            name: "mesh",
            mesh,
            base_colour,
            double_sided: true,
            group_colours: &[],
        }]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_detected_by_size_band() {
        assert_eq!(Units::detect(1.7), Units::Metres);
        assert_eq!(Units::detect(17.0), Units::Decimetres);
        assert_eq!(Units::detect(170.0), Units::Centimetres);
        assert_eq!(Units::detect(1700.0), Units::Millimetres);
        assert_eq!(Units::detect(0.7), Units::Metres);
        assert_eq!(Units::detect(700.0), Units::Millimetres);
    }

    /// A GLB whose header or chunk lengths claim more bytes than the file holds is refused in
    /// words (the `gltf` crate alone subtracts with overflow on some of them).
    #[test]
    fn a_glb_with_lying_lengths_is_refused_in_words() {
        let mesh = crate::geom::primitives::cylinder(0.2, 1.0, 12, 3);
        let good = export(&mesh, Format::Glb, [1.0; 4]);
        let read = |b: &[u8]| import(b, Format::Glb, &ImportOptions::default(), &|_| None);
        assert!(read(&good).is_ok());
        let put =
            |b: &mut Vec<u8>, at: usize, v: u32| b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        let json_len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
        let bin_at = 12 + 8 + json_len;
        let cases: Vec<(usize, u32, &str)> = vec![
            (8, good.len() as u32 + 100, "says the file is"),
            (12, good.len() as u32, "chunk 0"),
            (bin_at, u32::MAX - 3, "chunk 1"),
            (bin_at, (good.len() - bin_at) as u32, "chunk 1"),
        ];
        for (at, v, words) in cases {
            let mut bad = good.clone();
            put(&mut bad, at, v);
            let e = read(&bad)
                .expect_err("a lying length must be refused")
                .to_string();
            assert!(e.contains(words), "{e}");
        }
        let e = read(&good[..10]).expect_err("cut short").to_string();
        assert!(e.contains("cut short"), "{e}");
    }
}
