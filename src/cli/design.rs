//! `design BODY --strokes S.json --inside X,Y,Z --out PIECE`: a garment piece designed by style
//! lines drawn over the body (`garment::design`), the strokes read from a JSON file:
//! `[{"view": "front", "points": [[u, v], …]}, …]` (metres in the view's plane).

use super::{CliError, files};
use hakka_museum::garment::design::{DesignParams, design, strokes_from_json};
use hakka_museum::geom::io::{Format, ImportOptions, export};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub body: PathBuf,
    /// The strokes: [{"view": "front", "points": [[u, v], …]}, …] (metres; front: u = x,
    /// back: u = −x, left: u = −z, right: u = z; v = y).
    #[arg(long)]
    pub strokes: PathBuf,
    /// A point of the body the piece is to hold, X,Y,Z in metres.
    #[arg(long)]
    pub inside: String,
    /// How far the piece stands off the skin.
    #[arg(long, default_value_t = 1.5)]
    pub ease_cm: f32,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<(), CliError> {
    let format = Format::from_path(&a.out.to_string_lossy())
        .map_err(|e| CliError::Message(format!("{}: {e}", a.out.display())))?;
    let inside: Vec<f32> = a
        .inside
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    if inside.len() != 3 || inside.iter().any(|x| !x.is_finite()) {
        return Err(CliError::Message(format!(
            "--inside {}: give the point of the body the piece is to hold as X,Y,Z in metres",
            a.inside
        )));
    }
    if !(0.0..=10.0).contains(&a.ease_cm) {
        return Err(CliError::Message(format!(
            "--ease-cm {}: give an ease between 0 and 10 cm",
            a.ease_cm
        )));
    }
    let text = std::fs::read_to_string(&a.strokes).map_err(|source| CliError::Io {
        path: a.strokes.clone(),
        source,
    })?;
    let strokes = strokes_from_json(&text)
        .map_err(|why| CliError::Message(format!("{}: {why}", a.strokes.display())))?;
    let (body, _) = files::load_mesh(&a.body, &ImportOptions::default())?;
    let params = DesignParams {
        ease: a.ease_cm / 100.0,
        ..DesignParams::default()
    };
    let t0 = std::time::Instant::now();
    let d = design(
        &body,
        &strokes,
        glam::Vec3::new(inside[0], inside[1], inside[2]),
        &params,
    )
    .map_err(|e| CliError::Message(format!("{}: {e}", a.strokes.display())))?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    files::write_atomic(&a.out, &export(&d.piece, format, [0.12, 0.23, 0.42, 1.0]))?;
    let rims = d.piece.boundary_loops().len();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "loops": d.loops.len(), "triangles": d.piece.triangles.len(),
                "area_m2": d.piece.area(), "rims": rims, "timings_ms": {"design": ms},
            }))
            .expect("plain JSON")
        );
    } else {
        println!(
            "{}: {} loops drawn, a piece of {} triangles, {:.3} m², {rims} rims, in {ms:.0} ms",
            a.out.display(),
            d.loops.len(),
            d.piece.triangles.len(),
            d.piece.area()
        );
    }
    Ok(())
}
