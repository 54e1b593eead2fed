//! `from-photos --front F.png --back B.png --out G.glb`: a garment made from its two photos
//! (`garment::photo`), written with its colour, and what was found said in words or JSON.

use super::{CliError, files};
use hakka_museum::garment::photo::{PhotoParams, garment_from_photos};
use hakka_museum::geom::io::{Format, GlbPart, export, write_glb};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long)]
    pub front: PathBuf,
    #[arg(long)]
    pub back: PathBuf,
    /// The garment (.glb, .obj or .ply), metres, hem at y = 0.
    #[arg(long)]
    pub out: PathBuf,
    /// The garment's length, top of the shoulder to the hem (the photos' scale).
    #[arg(long, default_value_t = 58.5)]
    pub length_cm: f32,
    /// The most depth each panel is given from its sewn edges.
    #[arg(long, default_value_t = 7.0)]
    pub depth_cm: f32,
    /// How far the sleeves are turned down from where they lie in the photos (degrees).
    #[arg(long, default_value_t = 40.0)]
    pub sleeve_drop: f32,
    #[arg(long)]
    pub json: bool,
}

fn read(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

pub fn run(a: Args) -> Result<(), CliError> {
    let format = Format::from_path(&a.out.to_string_lossy())
        .map_err(|e| CliError::Message(format!("{}: {e}", a.out.display())))?;
    let params = PhotoParams {
        length: a.length_cm / 100.0,
        depth: a.depth_cm / 100.0,
        sleeve_drop: a.sleeve_drop,
        ..PhotoParams::default()
    };
    let t0 = std::time::Instant::now();
    let g = garment_from_photos(&read(&a.front)?, &read(&a.back)?, &params).map_err(|e| {
        CliError::Message(format!(
            "{} and {}: {e}",
            a.front.display(),
            a.back.display()
        ))
    })?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let r = &g.report;
    let colour = r.linear_colour();
    let bytes = match format {
        Format::Glb | Format::Gltf => write_glb(&[GlbPart {
            name: "garment",
            mesh: &g.mesh,
            base_colour: colour,
            double_sided: true,
            group_colours: &[],
        }]),
        f => export(&g.mesh, f, colour),
    };
    files::write_atomic(&a.out, &bytes)?;
    let sewn = r.edges.iter().filter(|e| e.sewn).count();
    if a.json {
        let edges: Vec<serde_json::Value> = r
            .edges
            .iter()
            .map(|e| serde_json::json!({"sewn": e.sewn, "length_m": e.length_m}))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "corners": {"front": r.corners_front, "back": r.corners_back, "matched": r.matched},
                "edges": edges, "flat_width_m": r.flat_width, "flat_length_m": r.flat_length,
                "colour_srgb": r.colour, "area_ratio": r.area_ratio,
                "triangles": g.mesh.triangles.len(), "openings": g.mesh.boundary_loops().len(),
                "timings_ms": {"total": ms},
            }))
            .expect("plain JSON")
        );
    } else {
        println!(
            "{}: {} triangles, {:.0} × {:.0} cm laid flat; {} corners paired, {} pieces sewn, {} open (neck, hem, cuffs); {} openings; in {ms:.0} ms",
            a.out.display(),
            g.mesh.triangles.len(),
            r.flat_width * 100.0,
            r.flat_length * 100.0,
            r.matched,
            sewn,
            r.edges.len() - sewn,
            g.mesh.boundary_loops().len()
        );
    }
    Ok(())
}
