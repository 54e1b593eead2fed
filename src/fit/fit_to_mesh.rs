//! Cutting a cardigan for a body read from a file: its measurements are taken from the mesh
//! (`body::measure` where its rules apply, else girths from slice loops at the ANSUR II levels),
//! a mannequin of those measurements gives the shell, and the result is checked vertex by vertex
//! against the file's own body with the ray-parity inside test; where any vertex falls inside,
//! the cut is loosened by a centimetre and tried again (up to three times).

use crate::body::girth::torso_girth_at;
use crate::body::measure::Measure;
use crate::body::parametric::BodyError;
use crate::body::{BodyParams, BodyShape, Sex};
use crate::garment::cardigan::{
    CardiganError, CardiganStyle, GeneratedCardigan, generate_cardigan,
};
use crate::geom::inside::InsideTest;
use crate::geom::mesh::TriMesh;
use glam::{Vec2, Vec3};

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("the body is {0:.2} m tall; a body for a cardigan must be 1.2–2.3 m (check its unit)")]
    Height(f32),
    #[error(
        "no closed loop around the torso at the {0} level; is the body in A-pose, feet down and facing +Z?"
    )]
    NoLoop(&'static str),
    #[error("the measurements taken from the body do not make a mannequin: {0}")]
    Body(#[from] BodyError),
    #[error(transparent)]
    Cardigan(#[from] CardiganError),
    #[error(
        "even loosened by 3 cm, {0} cardigan vertices fall inside the body; its pose is too far from the A-pose"
    )]
    Inside(usize),
}

pub struct MannequinFit {
    pub shape: BodyShape,
    /// Where the mannequin's origin lies in the file's frame.
    pub offset: Vec3,
}

/// A mannequin with the measurements of `mesh`.
pub fn mannequin_for(mesh: &TriMesh) -> Result<MannequinFit, FitError> {
    let bb = mesh.bounding_box();
    let stature = bb.size().y;
    if !(1.2..=2.3).contains(&stature) {
        return Err(FitError::Height(stature));
    }
    let mut p = BodyParams::percentile(Sex::Female, 50.0);
    let scale = stature / p.stature;
    p.stature = stature;
    p.arm_length *= scale;
    p.crotch_height *= scale;
    p.shoulder_width *= scale;
    let level = |f: f32| bb.min.y + f * stature;
    // Measured by the slice-loop rules where they apply; else girths at the ANSUR II levels.
    let axis = match crate::body::measure::measure_body(mesh) {
        Ok(m) => {
            let g = |k: Measure| m.measurements.get(&k).map(|&v| v as f32);
            p.chest_girth = g(Measure::ChestGirth).unwrap_or(p.chest_girth);
            p.waist_girth = g(Measure::WaistGirth).unwrap_or(p.waist_girth);
            p.hip_girth = g(Measure::HipGirth).unwrap_or(p.hip_girth);
            p.neck_girth = g(Measure::NeckGirth).unwrap_or(p.neck_girth);
            // Only a plausible crotch: the rule can land low on some bodies (see the measure notes).
            if let Some(c) =
                g(Measure::CrotchHeight).filter(|&c| (0.42 * stature..=0.52 * stature).contains(&c))
            {
                p.crotch_height = c;
            }
            Vec2::new(m.frame.axis[0] as f32, m.frame.axis[1] as f32)
        }
        Err(_) => {
            let axis = Vec2::new(bb.center().x, bb.center().z);
            let girth = |f: f32, name: &'static str| {
                torso_girth_at(mesh, level(f), axis)
                    .map(|g| g.tape as f32)
                    .ok_or(FitError::NoLoop(name))
            };
            p.chest_girth = girth(0.72, "chest")?;
            p.waist_girth = girth(0.60, "waist")?;
            p.hip_girth = girth(0.51, "hip")?;
            p.neck_girth = girth(0.862, "neck").unwrap_or(p.neck_girth * scale);
            axis
        }
    };
    p.check()?;
    let shape = BodyShape::new(p)?;
    // Line the mannequin's torso up with the body's: the chest loop's centre over the loft's.
    let plane = crate::geom::slice::Plane::horizontal(level(0.72));
    let q = glam::DVec2::new(axis.x as f64, axis.y as f64);
    let centre = crate::geom::slice::slice(&mesh.positions, &mesh.triangles, &plane)
        .into_iter()
        .find(|l| l.closed && l.contains_2d(&plane, q))
        .map(|l| l.centroid())
        .ok_or(FitError::NoLoop("chest"))?;
    let zc = shape.torso.centre_z.eval(shape.levels.chest);
    Ok(MannequinFit {
        shape,
        offset: Vec3::new(centre.x, bb.min.y, centre.z - zc),
    })
}

/// A cardigan from `shape` placed at `offset`, with no vertex inside `body`.
pub fn cardigan_clear_of(
    shape: &BodyShape,
    body: &TriMesh,
    offset: Vec3,
    style: &CardiganStyle,
) -> Result<GeneratedCardigan, FitError> {
    let test = InsideTest::new(body);
    let mut last = 0;
    for step in 0..4 {
        let mut c = generate_cardigan(shape, style, 0.01 * step as f32)?;
        for p in &mut c.mesh.positions {
            *p += offset;
        }
        last = c
            .mesh
            .positions
            .iter()
            .filter(|&&p| test.is_inside(p))
            .count();
        if last == 0 {
            return Ok(c);
        }
    }
    Err(FitError::Inside(last))
}
