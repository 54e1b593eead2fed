//! `convert IN OUT [--units U]`: a mesh between OBJ, PLY and GLB, by the file extensions.

use super::{CliError, files, parse_units};
use hakka_museum::geom::io::{self, Format, ImportOptions};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub input: PathBuf,
    pub output: PathBuf,
    #[arg(long)]
    pub units: Option<String>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let Args {
        input,
        output,
        units,
    } = args;
    let opts = ImportOptions::default().with_units(parse_units(&units)?);
    let (mesh, report) = files::load_mesh(&input, &opts)?;
    let fmt = Format::from_path(&output.to_string_lossy())
        .map_err(|e| CliError::Message(e.to_string()))?;
    files::write_atomic(&output, &io::export(&mesh, fmt, [0.6, 0.6, 0.6, 1.0]))?;
    for n in &report.notes {
        eprintln!("note: {n}");
    }
    eprintln!(
        "wrote {} ({} triangles)",
        output.display(),
        mesh.triangles.len()
    );
    Ok(())
}
