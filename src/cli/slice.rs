//! `slice MESH [--planes N] [--json]`: a mesh cut by evenly spaced horizontal planes into loops.

use super::{CliError, files};
use hakka_museum::geom::io::ImportOptions;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub mesh: PathBuf,
    #[arg(long, default_value_t = 200)]
    pub planes: usize,
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<(), CliError> {
    let Args { mesh, planes, json } = a;
    if planes == 0 {
        return Err(CliError::Message("--planes must be at least 1".into()));
    }
    let (m, _) = files::load_mesh(&mesh, &ImportOptions::default())?;
    let bb = m.bounding_box();
    let heights: Vec<f32> = (0..planes)
        .map(|k| bb.min.y + (k as f32 + 0.5) * bb.size().y / planes as f32)
        .collect();
    let start = std::time::Instant::now();
    let loops = hakka_museum::geom::slice::slice_horizontal(&m.positions, &m.triangles, &heights);
    let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
    let total: f64 = loops.iter().flatten().map(|l| l.perimeter()).sum();
    let count = loops.iter().flatten().count();
    let open = loops.iter().flatten().filter(|l| !l.closed).count();
    if json {
        let per_plane: Vec<_> = loops.iter().zip(&heights).map(|(ls, h)| serde_json::json!({"y_m": h, "loops": ls.iter().map(|l| serde_json::json!({"closed": l.closed, "points": l.points.len(), "perimeter_m": l.perimeter()})).collect::<Vec<_>>()})).collect();
        println!(
            "{}",
            serde_json::json!({"loops": count, "open_loops": open, "planes": per_plane, "total_perimeter_m": total, "elapsed_ms": elapsed_ms})
        );
    } else {
        println!(
            "{count} loops ({open} open) on {planes} planes, total perimeter {total:.4} m, sliced in {elapsed_ms:.2} ms"
        );
    }
    Ok(())
}
