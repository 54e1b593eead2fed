//! Turning a curator's garment file into an exhibit: its measurements taken from the mesh and
//! its GLB written, for the collection command line and the curator's desk alike.

use super::manifest::{Exhibit, Measurements};
use crate::geom::TriMesh;
use crate::geom::io::{GlbPart, write_glb};
use crate::geom::slice::{Plane, slice};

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
