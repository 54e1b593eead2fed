//! How an exhibit is shown: its garment file split by face group into the mannequin, the cloth
//! and the trim (collar and buttons), each in its colour. The app and the web build both draw
//! these.

use super::Exhibit;
use super::builtin::MANNEQUIN_RGBA;
use crate::geom::TriMesh;

/// Which part of an exhibit a face group is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Mannequin,
    Cloth,
    Trim,
}

impl Part {
    pub fn name(self) -> &'static str {
        match self {
            Part::Mannequin => "mannequin",
            Part::Cloth => "cloth",
            Part::Trim => "trim",
        }
    }
}

/// The colour of an exhibit's cloth (linear RGBA): its style's, else its file's, else Hakka
/// blue.
pub fn cloth_rgba(manifest: &Exhibit) -> [f32; 4] {
    match (manifest.style, manifest.colour) {
        (Some(s), _) => s.colour.rgba(),
        (None, Some(c)) => c,
        (None, None) => [0.035, 0.085, 0.24, 1.0],
    }
}

/// An exhibit GLB's cardigan: every face group but the mannequin's (all of it if it has no
/// groups).
pub fn without_mannequin(mesh: &TriMesh) -> TriMesh {
    let faces: Vec<u32> = mesh
        .groups
        .iter()
        .filter(|g| !matches!(g.name.as_str(), "body" | "mannequin"))
        .flat_map(|g| g.faces.iter().copied())
        .collect();
    if faces.is_empty() {
        mesh.clone()
    } else {
        mesh.submesh(&faces)
    }
}

/// Splits an exhibit GLB into its mannequin, cloth and trim meshes (those it has), each with
/// its linear RGBA colour.
pub fn exhibit_parts(mesh: &TriMesh, manifest: &Exhibit) -> Vec<(Part, TriMesh, [f32; 4])> {
    let cloth = cloth_rgba(manifest);
    let trim = manifest.style.map_or(cloth, |s| {
        if s.edging {
            s.colour.edging_rgba()
        } else {
            cloth
        }
    });
    let mut classes: [(Part, Vec<u32>, [f32; 4]); 3] = [
        (Part::Mannequin, Vec::new(), MANNEQUIN_RGBA),
        (Part::Cloth, Vec::new(), cloth),
        (Part::Trim, Vec::new(), trim),
    ];
    for g in &mesh.groups {
        let class = match g.name.as_str() {
            "body" | "mannequin" => 0,
            "collar" | "buttons" => 2,
            _ => 1,
        };
        classes[class].1.extend_from_slice(&g.faces);
    }
    if mesh.groups.is_empty() {
        // A file with no groups is all cloth.
        classes[1].1 = (0..mesh.triangles.len() as u32).collect();
    }
    classes
        .into_iter()
        .filter(|(_, f, _)| !f.is_empty())
        .map(|(p, f, c)| (p, mesh.submesh(&f), c))
        .collect()
}
