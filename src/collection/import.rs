//! Turning a curator's garment file into an exhibit: the file examined (validation in words, its
//! patches, its measurements), its measurements taken from the mesh and its GLB written, for the
//! collection command line and the curator's desk alike.

use super::manifest::{Exhibit, Measurements};
use crate::geom::TriMesh;
use crate::geom::io::{Format, ImportOptions, import};
use crate::geom::io::{GlbPart, write_glb};
use crate::geom::slice::{Plane, slice};
use std::path::PathBuf;

/// Fills `exhibit.measurements` from `mesh` and returns the exhibit's `garment.glb`.
pub fn exhibit_from_mesh(mesh: &TriMesh, exhibit: &mut Exhibit) -> Vec<u8> {
    exhibit.measurements = measure_garment(mesh);
    write_glb(&[GlbPart {
        name: "cardigan",
        mesh,
        base_colour: exhibit.colour.unwrap_or([0.12, 0.23, 0.42, 1.0]),
        double_sided: true,
        group_colours: &[],
    }])
}

/// A garment's measurements from its mesh: the largest loop round its middle in its upper half
/// (chest, as a tape takes it), its height, and its smallest boundary loop (a cuff).
pub fn measure_garment(mesh: &TriMesh) -> Measurements {
    let bb = mesh.bounding_box();
    let cx = bb.center().x;
    let chest = (0..20)
        .map(|k| bb.min.y + bb.size().y * (0.5 + 0.4 * k as f32 / 20.0))
        .map(|y| {
            let plane = Plane::horizontal(y);
            slice(&mesh.positions, &mesh.triangles, &plane)
                .iter()
                .filter(|l| l.points.len() >= 3)
                .filter(|l| {
                    let (lo, hi) = l
                        .positions()
                        .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
                    lo <= cx && cx <= hi
                })
                .map(|l| l.hull_perimeter(&plane))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    let cuff = mesh
        .boundary_loops()
        .iter()
        .map(|l| {
            (0..l.len())
                .map(|i| {
                    mesh.positions[l[i] as usize]
                        .distance(mesh.positions[l[(i + 1) % l.len()] as usize])
                })
                .sum::<f32>()
        })
        .filter(|&p| p > 0.1)
        .fold(f32::INFINITY, f32::min);
    Measurements {
        chest_girth_m: chest as f32,
        length_m: bb.size().y,
        cuff_girth_m: if cuff.is_finite() { cuff } else { 0.0 },
    }
}

/// A file examined (at the curator's desk, by `collection import`): what a curator reads before
/// publishing it.
#[derive(Clone, Debug)]
pub struct Examined {
    pub path: PathBuf,
    pub mesh: TriMesh,
    /// The validation report, in words, one finding a line.
    pub report: Vec<String>,
    /// Patches (name, share of the area) or why the garment could not be decomposed.
    pub patches: Result<Vec<(String, f64)>, String>,
    pub measurements: Measurements,
    /// The cloth's colour as the file gave it (glTF), kept on publishing.
    pub colour: Option<[f32; 4]>,
}

/// What a glTF file at `path` names by a relative URI (its external buffers), read from the
/// file's own folder; nothing above it (`..`) or elsewhere (an absolute path) is read.
pub fn beside(path: &std::path::Path) -> impl Fn(&str) -> Option<Vec<u8>> + use<> {
    let dir = path.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    move |uri: &str| -> Option<Vec<u8>> {
        if uri.contains("..") || uri.starts_with('/') {
            return None;
        }
        std::fs::read(dir.join(uri)).ok()
    }
}

/// Reads and examines a garment file (the curator desk's reading thread runs it).
pub fn examine(path: &std::path::Path) -> Result<Examined, String> {
    let shown = path.display().to_string();
    let fmt = Format::from_path(&shown).map_err(|e| format!("{shown}: {e}"))?;
    let bytes = std::fs::read(path).map_err(|e| format!("{shown} could not be read: {e}"))?;
    let resolve = beside(path);
    let (mesh, imported) = import(&bytes, fmt, &ImportOptions::default(), &resolve)
        .map_err(|e| format!("{shown}: {e}"))?;
    let units = match imported.units_detected {
        crate::geom::io::Units::Metres => "units: metres".to_string(),
        u => format!(
            "units: {} in the file, converted to metres",
            format!("{u:?}").to_lowercase()
        ),
    };
    Ok(examine_mesh(path, mesh, units, imported.base_colour))
}

/// Makes a garment from its front and back photos and examines it (the reading thread's work
/// for `CuratorAction::FromPhotos`).
pub fn examine_photos(
    front: &std::path::Path,
    back: &std::path::Path,
    length: f32,
) -> Result<Examined, String> {
    let read = |p: &std::path::Path| {
        std::fs::read(p).map_err(|e| format!("{} could not be read: {e}", p.display()))
    };
    let params = crate::garment::photo::PhotoParams {
        length,
        ..Default::default()
    };
    let g = crate::garment::photo::garment_from_photos(&read(front)?, &read(back)?, &params)
        .map_err(|e| e.to_string())?;
    let r = &g.report;
    let sewn = r.edges.iter().filter(|e| e.sewn).count();
    let line = format!(
        "made from photos: {:.0} × {:.0} cm laid flat, {} corners paired, {} pieces sewn, {} left open",
        r.flat_width * 100.0,
        r.flat_length * 100.0,
        r.matched,
        sewn,
        r.edges.len() - sewn
    );
    let colour = r.linear_colour();
    Ok(examine_mesh(front, g.mesh, line, Some(colour)))
}

/// The examination of a garment read or made: validation in words, decomposition, measurements.
fn examine_mesh(
    path: &std::path::Path,
    mesh: TriMesh,
    origin: String,
    colour: Option<[f32; 4]>,
) -> Examined {
    let v = crate::geom::validate::validate(&mesh);
    let mut report = vec![
        format!(
            "{} triangles, {} vertices, {} piece(s), {:.2} m² of cloth",
            mesh.triangle_count(),
            mesh.vertex_count(),
            v.components,
            mesh.area()
        ),
        origin,
    ];
    if v.non_manifold_edges > 0 {
        report.push(format!(
            "{} edges are shared by more than two faces (a scan artefact; decomposition may cut round them)",
            v.non_manifold_edges
        ));
    }
    if v.degenerate_triangles > 0 {
        report.push(format!("{} triangles have no area", v.degenerate_triangles));
    }
    report.push(if v.watertight {
        "closed surface".into()
    } else {
        format!("open surface with {} rims (as cloth is)", v.boundary_loops)
    });
    let patches = crate::garment::decompose::decompose_with(&mesh, false)
        .map(|d| {
            let total: f64 = d
                .patches
                .iter()
                .map(|p| p.mesh.area())
                .sum::<f64>()
                .max(1e-12);
            d.patches
                .iter()
                .map(|p| (p.name.to_string(), p.mesh.area() / total))
                .collect()
        })
        .map_err(|e| e.to_string());
    let measurements = measure_garment(&mesh);
    Examined {
        path: path.to_path_buf(),
        mesh,
        report,
        patches,
        measurements,
        colour,
    }
}
