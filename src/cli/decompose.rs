//! `decompose GARMENT --out DIR [--json] [--pattern F]`: a top cut into its patches, one GLB a
//! patch, with its seams, flattening and pattern sheet.

use super::{CliError, files};
use hakka_museum::garment::decompose::Decomposition;
use hakka_museum::geom::io::{self, Format, ImportOptions};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub garment: PathBuf,
    /// Folder for one GLB per patch (each with its own texture chart).
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
    /// Draw the pattern sheet (every piece flat, to scale) as .svg or .png.
    #[arg(long)]
    pub pattern: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), CliError> {
    let (mesh, _) = files::load_mesh(&a.garment, &ImportOptions::default())?;
    let d = hakka_museum::garment::decompose::decompose(&mesh)
        .map_err(|e| CliError::Message(format!("{}: {e}", a.garment.display())))?;
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Message(format!("{}: cannot make the folder: {e}", a.out.display()))
    })?;
    for p in &d.patches {
        let path = a.out.join(format!("{}.glb", p.name));
        files::write_atomic(
            &path,
            &io::export(&p.mesh, Format::Glb, [0.12, 0.23, 0.42, 1.0]),
        )?;
    }
    if let Some(path) = &a.pattern {
        let svg = hakka_museum::garment::pattern::pattern_svg(&d);
        files::write_drawing(path, svg, "pattern", |svg| {
            hakka_museum::picture::svg_to_png_fit(svg, 4000.0)
        })?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report_json(&d)).expect("plain JSON")
        );
        return Ok(());
    }
    println!(
        "{}: {} patches, {} seams",
        a.garment.display(),
        d.patches.len(),
        d.seams.len()
    );
    for p in &d.patches {
        println!(
            "  {:<13} {:>6} triangles {:>7.1} cm²  flat within {:.2} %",
            p.name,
            p.mesh.triangles.len(),
            p.mesh.area() * 1e4,
            100.0 * p.edge_deviation
        );
    }
    println!("  written to {}", a.out.display());
    Ok(())
}

fn report_json(d: &Decomposition) -> serde_json::Value {
    let per_patch: serde_json::Map<String, serde_json::Value> = d
        .patches
        .iter()
        .map(|p| (p.name.to_string(), serde_json::json!(p.edge_deviation)))
        .collect();
    serde_json::json!({
        "patches": d.patches.iter().map(|p| serde_json::json!({
            "name": p.name, "triangles": p.mesh.triangles.len(), "area_m2": p.mesh.area()
        })).collect::<Vec<_>>(),
        "seams": d.seams.iter().map(|s| serde_json::json!({
            "a": s.a, "b": s.b, "pairs": s.pairs.len(), "length_m": s.length_a,
            "length_b_m": s.length_b, "one_to_many": s.one_to_many
        })).collect::<Vec<_>>(),
        "flattening": {"mean_abs_edge_deviation": d.mean_abs_edge_deviation(), "per_patch": per_patch},
        "landmarks": d.landmarks.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v.to_array()))).collect::<serde_json::Map<_, _>>(),
        "trims_triangles": d.trims.triangles.len(),
        "other_garments_triangles": d.others.triangles.len(),
        "timings_ms": d.timings_ms,
    })
}
