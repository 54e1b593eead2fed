//! `info FILE [--json] [--units U]`: a mesh file's import notes and validation report.

use super::{CliError, files, parse_units};
use hakka_museum::geom::io::ImportOptions;
use hakka_museum::geom::validate;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub file: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// The file's length unit (m, dm, cm, mm); detected from the size when left out.
    #[arg(long)]
    pub units: Option<String>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let Args { file, json, units } = args;
    let opts = ImportOptions::default().with_units(parse_units(&units)?);
    let (mesh, report) = files::load_mesh(&file, &opts)?;
    let v = validate(&mesh);
    if json {
        let out = serde_json::json!({"file": file, "import": report, "validation": v, "problems": v.problems()});
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("plain JSON")
        );
        return Ok(());
    }
    println!(
        "{}: {:?}, {} vertices, {} triangles",
        file.display(),
        report.format,
        v.vertices,
        v.triangles
    );
    for n in &report.notes {
        println!("  note: {n}");
    }
    println!(
        "  size: {:.3} × {:.3} × {:.3} m",
        v.bbox_max[0] - v.bbox_min[0],
        v.bbox_max[1] - v.bbox_min[1],
        v.bbox_max[2] - v.bbox_min[2]
    );
    println!(
        "  area {:.4} m², {} components, {} boundary loops, {}",
        v.area_m2,
        v.components,
        v.boundary_loops,
        if v.watertight {
            format!("watertight, volume {:.5} m³", v.volume_m3)
        } else {
            "not watertight".into()
        }
    );
    if !report.groups.is_empty() {
        println!("  groups: {}", report.groups.join(", "));
    }
    let problems = v.problems();
    if problems.is_empty() {
        println!("  no problems found");
    }
    for p in problems {
        println!("  problem: {p}");
    }
    Ok(())
}
