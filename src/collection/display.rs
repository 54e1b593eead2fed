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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collection::Text;
    use crate::garment::CardiganStyle;
    use crate::garment::cardigan::Colour;
    use crate::geom::mesh::FaceGroup;
    use glam::Vec3;

    fn manifest(style: Option<CardiganStyle>, colour: Option<[f32; 4]>) -> Exhibit {
        Exhibit {
            id: "x".into(),
            title: Text::new("衫", "jacket"),
            description: Text::default(),
            accession: String::new(),
            date: String::new(),
            region: Text::default(),
            provenance: String::new(),
            credits: String::new(),
            category: "cardigan".into(),
            style,
            mannequin: None,
            measurements: Default::default(),
            hidden: false,
            colour,
            fabric: None,
        }
    }

    /// Four separate triangles, grouped as the generator groups an exhibit's file.
    fn four(groups: &[(&str, u32)]) -> TriMesh {
        let mut m = TriMesh::default();
        for i in 0..4 {
            let o = Vec3::new(i as f32, 0.0, 0.0);
            m.append(&TriMesh::new(
                vec![o, o + Vec3::X * 0.5, o + Vec3::Y],
                vec![[0, 1, 2]],
            ));
        }
        m.groups = groups
            .iter()
            .map(|&(name, f)| FaceGroup {
                name: name.into(),
                faces: vec![f],
            })
            .collect();
        m
    }

    #[test]
    fn an_exhibit_splits_into_mannequin_cloth_and_trim_in_their_colours() {
        let m = four(&[("mannequin", 0), ("back", 1), ("collar", 2), ("buttons", 3)]);
        let edged = CardiganStyle {
            colour: Colour::Black,
            edging: true,
            ..CardiganStyle::default()
        };
        let parts = exhibit_parts(&m, &manifest(Some(edged), None));
        let got: Vec<(Part, usize, [f32; 4])> = parts
            .iter()
            .map(|(p, m, c)| (*p, m.triangles.len(), *c))
            .collect();
        assert_eq!(
            got,
            [
                (Part::Mannequin, 1, MANNEQUIN_RGBA),
                (Part::Cloth, 1, Colour::Black.rgba()),
                (Part::Trim, 2, Colour::Black.edging_rgba()),
            ]
        );
        // With no edging the trim is the cloth's colour; a piece not made here keeps its file's.
        let own = [0.5, 0.1, 0.1, 1.0];
        let parts = exhibit_parts(&m, &manifest(None, Some(own)));
        assert!(parts[1..].iter().all(|p| p.2 == own));
        assert_eq!(without_mannequin(&m).triangles.len(), 3);
        // A file with no groups is all cloth, in Hakka blue when nothing says otherwise.
        let bare = four(&[]);
        let parts = exhibit_parts(&bare, &manifest(None, None));
        assert_eq!(parts.len(), 1);
        assert_eq!((parts[0].0, parts[0].1.triangles.len()), (Part::Cloth, 4));
        assert_eq!(parts[0].2, cloth_rgba(&manifest(None, None)));
        assert_eq!(without_mannequin(&bare).triangles.len(), 4);
    }
}
