//! `collection list|import|remove`: the collection folder from the command line, with the same
//! atomic writes and skip-and-report reads as the museum.

use super::{CliError, files};
use clap::Subcommand;
use hakka_museum::collection::import::exhibit_from_mesh;
use hakka_museum::collection::{Exhibit, Text, load_collection, remove_exhibit, write_exhibit};
use hakka_museum::geom::io::ImportOptions;
use std::path::{Path, PathBuf};

#[derive(Subcommand, Debug)]
pub enum CollectionCommand {
    /// List the exhibits (and anything that could not be read).
    List {
        /// The collection folder (default: the museum's).
        #[arg(long)]
        dir: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Add a garment (OBJ, PLY, glTF/GLB) as an exhibit, or replace one.
    Import {
        file: PathBuf,
        #[arg(long)]
        dir: Option<PathBuf>,
        /// Lowercase letters, digits and '-'.
        #[arg(long)]
        id: String,
        #[arg(long)]
        title_en: String,
        #[arg(long)]
        title_zh: String,
        #[arg(long, default_value = "")]
        description_en: String,
        #[arg(long, default_value = "")]
        description_zh: String,
        #[arg(long, default_value = "")]
        date: String,
        #[arg(long, default_value = "")]
        accession: String,
        #[arg(long, default_value = "")]
        provenance: String,
        #[arg(long, default_value = "")]
        credits: String,
    },
    /// Remove an exhibit.
    Remove {
        id: String,
        #[arg(long)]
        dir: Option<PathBuf>,
    },
}

pub fn run(cmd: CollectionCommand, global: Option<&Path>) -> Result<(), CliError> {
    let folder = |d: &Option<PathBuf>| files::collection_dir(d.as_deref().or(global));
    match cmd {
        CollectionCommand::List { dir, json } => {
            let dir = folder(&dir);
            let c = load_collection(&dir).map_err(|e| CliError::Message(e.to_string()))?;
            if json {
                let list: Vec<serde_json::Value> = c
                    .exhibits
                    .iter()
                    .map(|e| {
                        let x = &e.exhibit;
                        serde_json::json!({
                            "id": x.id, "title_en": x.title.en, "title_zh": x.title.zh,
                            "date": x.date, "region_en": x.region.en, "region_zh": x.region.zh,
                            "accession": x.accession, "category": x.category, "hidden": x.hidden,
                            "garment_bytes": e.garment_glb.len(),
                        })
                    })
                    .collect();
                println!(
                    "{}",
                    serde_json::to_string_pretty(&list).expect("plain JSON")
                );
            } else {
                println!("{}: {} exhibits", dir.display(), c.exhibits.len());
                for e in &c.exhibits {
                    println!(
                        "  {:<24} {} / {}",
                        e.exhibit.id, e.exhibit.title.en, e.exhibit.title.zh
                    );
                }
            }
            for s in &c.skipped {
                eprintln!("skipped {}: {}", s.path.display(), s.reason);
            }
            for note in &c.notes {
                eprintln!("note: {note}");
            }
            Ok(())
        }
        CollectionCommand::Import {
            file,
            dir,
            id,
            title_en,
            title_zh,
            description_en,
            description_zh,
            date,
            accession,
            provenance,
            credits,
        } => {
            let dir = folder(&dir);
            let (mesh, report) = files::load_mesh(&file, &ImportOptions::default())?;
            if mesh.triangles.is_empty() {
                return Err(CliError::Message(format!(
                    "{}: the file has no faces",
                    file.display()
                )));
            }
            let mut exhibit = Exhibit {
                id: id.clone(),
                title: Text::new(&title_zh, &title_en),
                description: Text::new(&description_zh, &description_en),
                accession,
                date,
                region: Text::new("", ""),
                provenance,
                credits,
                category: "garment".into(),
                style: None,
                mannequin: None,
                measurements: Default::default(),
                hidden: false,
                colour: report.base_colour,
                fabric: None,
            };
            let glb = exhibit_from_mesh(&mesh, &mut exhibit);
            let at = write_exhibit(&dir, &exhibit, &glb)
                .map_err(|e| CliError::Message(e.to_string()))?;
            println!(
                "imported {} as '{id}' ({} triangles, {:?}) into {}",
                file.display(),
                mesh.triangles.len(),
                report.units_detected,
                at.display()
            );
            Ok(())
        }
        CollectionCommand::Remove { id, dir } => {
            let dir = folder(&dir);
            match remove_exhibit(&dir, &id).map_err(|e| CliError::Message(e.to_string()))? {
                true => {
                    println!("removed '{id}' from {}", dir.display());
                    Ok(())
                }
                false => Err(CliError::Message(format!(
                    "there is no exhibit '{id}' in {}",
                    dir.display()
                ))),
            }
        }
    }
}
