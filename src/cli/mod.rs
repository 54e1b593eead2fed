//! Command-line interface: argument parsing and the file-system side of every command.

mod bench;
mod collection;
mod design;
mod drape;
mod files;
mod generate;
mod photo;
mod pose;
mod scan;
mod web;

use clap::{Parser, Subcommand};
use hakka_museum::geom::io::{self, Format, ImportOptions, Units};
use hakka_museum::geom::validate;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "hakka-museum",
    version,
    about = "A 3D virtual museum of Hakka cardigans (客家大襟衫). With no command, opens the museum."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The collection folder the museum shows (default: the built-in assets/collection).
    #[arg(long, global = true)]
    pub collection: Option<PathBuf>,
    /// Public display: full screen, the curator's desk locked behind the PIN (see kiosk-pin),
    /// and after 60 s without a visitor the guided tour plays and the booths are cleared.
    #[arg(long)]
    pub kiosk: bool,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Generate a body, a cardigan or a whole collection.
    #[command(subcommand)]
    Generate(generate::GenerateCommand),
    /// List, import or remove the collection's exhibits.
    #[command(subcommand)]
    Collection(collection::CollectionCommand),
    /// Set the kiosk's curator PIN (4–12 digits, read from standard input); only its salted
    /// hash is written, to the kiosk settings file.
    KioskPin {
        /// The settings file (default: ~/.config/hakka-museum/kiosk.json).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// Print a mesh file's validation report.
    Info {
        file: PathBuf,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
        /// The file's length unit (m, dm, cm, mm); detected from the size when left out.
        #[arg(long)]
        units: Option<String>,
    },
    /// Convert a mesh between OBJ, PLY and GLB (by the file extensions).
    Convert {
        input: PathBuf,
        output: PathBuf,
        #[arg(long)]
        units: Option<String>,
    },
    /// Measure an A-pose body: landmarks and tape girths from slice loops.
    Measure {
        body: PathBuf,
        #[arg(long)]
        json: bool,
        #[arg(long)]
        units: Option<String>,
        /// Also write the body with one face group per segment (head_neck, torso, arms, legs).
        #[arg(long)]
        segments: Option<PathBuf>,
        /// Draw the measurement chart (front and side silhouettes, levels, landmarks) as .svg or .png.
        #[arg(long)]
        chart: Option<PathBuf>,
        /// Also write the body below the waist as the four trouser parts (front/back, left/right).
        #[arg(long)]
        trousers: Option<PathBuf>,
    },
    /// Dress a garment onto a body: sizing verdict, positioning, penetration recovery.
    Dress {
        #[arg(long)]
        body: PathBuf,
        #[arg(long)]
        garment: PathBuf,
        /// A garment worn beneath (a shirt under the cardigan): dressed first, then the garment
        /// over it, clear of both the skin and this layer.
        #[arg(long)]
        under: Option<PathBuf>,
        /// The body the garment was fitted on, of the same mesh as --body (two MakeHuman bodies):
        /// the garment is carried over keeping its style (seed 000 §3.2) instead of placed afresh.
        #[arg(long)]
        from: Option<PathBuf>,
        /// Clearance every garment vertex keeps from the skin, in millimetres.
        #[arg(long, default_value_t = 3.0)]
        skin_offset_mm: f32,
        /// The dressed garment (GLB, metres, in the body file's frame).
        #[arg(long)]
        out: PathBuf,
        /// The fit report (JSON).
        #[arg(long)]
        report: Option<PathBuf>,
        /// Colour the garment by its gap from the skin (tight red to loose blue).
        #[arg(long)]
        gap_map: bool,
    },
    /// Cut a garment (a top) into its patches, with seams and flattened pattern pieces.
    Decompose {
        garment: PathBuf,
        /// Folder for one GLB per patch (each with its own texture chart).
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        json: bool,
        /// Draw the pattern sheet (every piece flat, to scale) as .svg or .png.
        #[arg(long)]
        pattern: Option<PathBuf>,
    },
    Scan(scan::ScanArgs),
    /// Slice a mesh with N evenly spaced horizontal planes into loops.
    Slice {
        mesh: PathBuf,
        #[arg(long, default_value_t = 200)]
        planes: usize,
        #[arg(long)]
        json: bool,
    },
    /// Time our side of the peer benchmark (bench/peers) on its input folder.
    Bench {
        input_dir: PathBuf,
        /// Comma-separated ops (default: all we implement: slice, slice_segments).
        #[arg(long)]
        only: Option<String>,
    },
    /// Pose an A-pose body, and a garment dressed on it: a skeleton placed from its landmarks, skin
    /// weights from its segments, the bones blended by dual quaternions (or linear, or QLERP).
    Pose(pose::Args),
    /// Let a garment dressed on a body settle under its own weight: a cloth simulation in a
    /// fabric's measured properties, with gravity, contact and friction with the body.
    Drape(drape::Args),
    /// Design a garment piece by style lines drawn over a body from the front, back or sides:
    /// the lines closed into loops on it, the body's surface between them eased out.
    Design(design::Args),
    /// Make a garment from two photos of it laid flat, front and back, on a plain background:
    /// outlines, corners paired, sewn where the photos' silhouettes meet, the sleeves lowered.
    FromPhotos(photo::Args),
    /// Write the web build of the hall: a static site (the hall, every exhibit and its card in
    /// Chinese and English) any browser with WebGL 2 shows; --serve also serves it on localhost.
    Web {
        #[arg(long)]
        out: PathBuf,
        /// Serve the site at http://localhost:PORT/ until stopped.
        #[arg(long)]
        serve: Option<u16>,
    },
    /// Check that a rendered PNG is not blank and shows a cloth colour (used by CI).
    CheckPicture {
        file: PathBuf,
        /// blue, black or grey: the share of such pixels must be at least 0.2 %.
        #[arg(long)]
        expect_colour: Option<String>,
        /// Another picture this one must differ from (another view, not the same frame again).
        #[arg(long)]
        differs_from: Option<PathBuf>,
    },
    /// Render one frame of the museum to a PNG, with no GPU or display needed (lavapipe + Xvfb).
    Shot {
        #[arg(long)]
        out: PathBuf,
        /// What to show: hall, exhibit:ID (the first exhibit when ID is left out), or try-on
        /// (the first booth, once the first exhibit is dressed on its avatar), or try-on:POSE
        /// (then moved into that pose: arms-down, arms-forward, wave, stride).
        #[arg(long, default_value = "hall")]
        view: String,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 720)]
        height: u32,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Message(String),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Import { path: PathBuf, source: io::IoError },
    #[error(transparent)]
    Store(#[from] hakka_museum::collection::StoreError),
    #[error(transparent)]
    Build(#[from] hakka_museum::collection::builtin::BuildError),
    #[error(transparent)]
    Body(#[from] hakka_museum::body::parametric::BodyError),
    #[error(transparent)]
    Cardigan(#[from] hakka_museum::garment::cardigan::CardiganError),
}

pub fn parse_units(s: &Option<String>) -> Result<Option<Units>, CliError> {
    match s {
        None => Ok(None),
        Some(u) => Units::parse(u)
            .map(Some)
            .ok_or_else(|| CliError::Message(format!("unknown unit '{u}'; use m, dm, cm or mm"))),
    }
}

pub fn run(cli: Cli) -> Result<(), CliError> {
    let collection = files::collection_dir(cli.collection.as_deref());
    match cli.command {
        None => run_museum(collection, cli.kiosk),
        Some(Command::KioskPin { config }) => {
            let path = config.unwrap_or_else(files::kiosk_config);
            let mut line = String::new();
            std::io::stdin()
                .read_line(&mut line)
                .map_err(|e| CliError::Message(format!("the PIN could not be read: {e}")))?;
            let lock = hakka_museum::kiosk::PinLock::new(&line, files::random_salt())
                .map_err(|e| CliError::Message(e.to_string()))?;
            files::write_atomic(&path, lock.to_json().as_bytes())?;
            eprintln!(
                "the curator PIN is set ({} holds only its hash)",
                path.display()
            );
            Ok(())
        }
        Some(Command::Generate(g)) => generate::run(g),
        Some(Command::Collection(c)) => collection::run(c, Some(collection.as_path())),
        Some(Command::Info { file, json, units }) => {
            let opts = ImportOptions::default().with_units(parse_units(&units)?);
            let (mesh, report) = files::load_mesh(&file, &opts)?;
            let v = validate(&mesh);
            if json {
                let out = serde_json::json!({"file": file, "import": report, "validation": v, "problems": v.problems()});
                println!(
                    "{}",
                    serde_json::to_string_pretty(&out).expect("plain JSON")
                );
            } else {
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
            }
            Ok(())
        }
        Some(Command::Convert {
            input,
            output,
            units,
        }) => {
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
        Some(Command::Measure {
            body,
            json,
            units,
            segments,
            chart,
            trousers,
        }) => {
            let t0 = std::time::Instant::now();
            let (mesh, report) = files::load_mesh(
                &body,
                &ImportOptions::default().with_units(parse_units(&units)?),
            )?;
            let load_ms = t0.elapsed().as_secs_f64() * 1e3;
            let t1 = std::time::Instant::now();
            let m = hakka_museum::body::measure::measure_body(&mesh)
                .map_err(|e| CliError::Message(format!("{}: {e}", body.display())))?;
            let measure_ms = t1.elapsed().as_secs_f64() * 1e3;
            if let Some(out) = &chart {
                let svg = hakka_museum::body::chart::measurement_chart_svg(&mesh, &m);
                let name = out.to_string_lossy().to_ascii_lowercase();
                let bytes = if name.ends_with(".svg") {
                    svg.into_bytes()
                } else if name.ends_with(".png") {
                    hakka_museum::picture::svg_to_png(&svg, 1.0)
                        .map_err(|e| CliError::Message(format!("{}: {e}", out.display())))?
                } else {
                    return Err(CliError::Message(format!(
                        "{}: the chart is drawn as SVG or PNG; name the file .svg or .png",
                        out.display()
                    )));
                };
                files::write_atomic(out, &bytes)?;
            }
            let mut segment_ms = None;
            let mut labels = None;
            if segments.is_some() || trousers.is_some() {
                let t2 = std::time::Instant::now();
                labels = Some(hakka_museum::body::segment::segment_body(&mesh, &m));
                segment_ms = Some(t2.elapsed().as_secs_f64() * 1e3);
            }
            if let (Some(out), Some(labels)) = (&trousers, &labels) {
                let mut all = hakka_museum::geom::TriMesh::default();
                for (part, mut piece) in
                    hakka_museum::body::segment::trouser_parts(&mesh, &m, labels)
                {
                    piece.groups = vec![hakka_museum::geom::FaceGroup {
                        name: part.name().to_string(),
                        faces: (0..piece.triangles.len() as u32).collect(),
                    }];
                    all.append(&piece);
                }
                let fmt = Format::from_path(&out.to_string_lossy())
                    .map_err(|e| CliError::Message(e.to_string()))?;
                files::write_atomic(out, &io::export(&all, fmt, [0.7, 0.66, 0.58, 1.0]))?;
            }
            if let (Some(out), Some(labels)) = (&segments, &labels) {
                let mut seg = mesh.clone();
                seg.groups = hakka_museum::body::segment::BodyPart::ALL
                    .iter()
                    .map(|&p| hakka_museum::geom::FaceGroup {
                        name: p.name().to_string(),
                        faces: (0..labels.len() as u32)
                            .filter(|&f| labels[f as usize] == p)
                            .collect(),
                    })
                    .collect();
                let fmt = Format::from_path(&out.to_string_lossy())
                    .map_err(|e| CliError::Message(e.to_string()))?;
                files::write_atomic(out, &io::export(&seg, fmt, [0.7, 0.66, 0.58, 1.0]))?;
            }
            if json {
                let landmarks: serde_json::Map<String, serde_json::Value> = m
                    .landmarks
                    .iter()
                    .map(|(k, l)| (k.to_string(), serde_json::json!(l.position)))
                    .collect();
                let rules: serde_json::Map<String, serde_json::Value> = m
                    .landmarks
                    .iter()
                    .map(|(k, l)| (k.to_string(), serde_json::json!(l.rule)))
                    .collect();
                println!("{}", serde_json::to_string_pretty(&serde_json::json!({
                    "units_detected": report.units_detected, "landmarks": landmarks, "landmark_rules": rules,
                    "measurements": m.measurements, "loop_perimeters_m": m.loop_perimeters, "notes": m.notes,
                    "timings_ms": {"load": load_ms, "measure": measure_ms, "segment": segment_ms}
                })).expect("plain JSON"));
            } else {
                println!(
                    "{} ({:?}, measured in {measure_ms:.1} ms)",
                    body.display(),
                    report.units_detected
                );
                for (k, v) in &m.measurements {
                    println!("  {k:<18} {:.1} cm", v * 100.0);
                }
                for n in &m.notes {
                    println!("  note: {n}");
                }
            }
            Ok(())
        }
        Some(Command::Dress {
            body,
            garment,
            under,
            from,
            skin_offset_mm,
            out,
            report,
            gap_map,
        }) => {
            if !(0.0..=50.0).contains(&skin_offset_mm) {
                return Err(CliError::Message(format!(
                    "--skin-offset-mm {skin_offset_mm}: give a clearance between 0 and 50 mm"
                )));
            }
            let (b, _) = files::load_mesh(&body, &ImportOptions::default())?;
            let (g, _) = files::load_mesh(&garment, &ImportOptions::default())?;
            let params = hakka_museum::fit::redress::RedressParams {
                skin_offset: skin_offset_mm / 1000.0,
                ..Default::default()
            };
            // The layer beneath first; then the body lifted over it is what the garment meets.
            let (obstacle, inner) = match &under {
                Some(path) => {
                    let (u, _) = files::load_mesh(path, &ImportOptions::default())?;
                    let mut job = hakka_museum::fit::redress::RedressJob::new(b.clone(), u, params);
                    let inner = run_with_bar(&mut job).map_err(|e| {
                        CliError::Message(format!(
                            "{} (under) on {}: {e}",
                            path.display(),
                            body.display()
                        ))
                    })?;
                    (
                        hakka_museum::fit::layer::layered_body(&b, &inner.mesh),
                        Some(inner),
                    )
                }
                None => (b.clone(), None),
            };
            let (g, params) = match &from {
                Some(path) => {
                    let (source, _) = files::load_mesh(path, &ImportOptions::default())?;
                    let carried =
                        hakka_museum::fit::transfer::transfer(&source, &b, &g).map_err(|e| {
                            CliError::Message(format!(
                                "{} to {}: {e}",
                                path.display(),
                                body.display()
                            ))
                        })?;
                    let params = hakka_museum::fit::redress::RedressParams {
                        keep_placement: true,
                        ..params
                    };
                    (carried, params)
                }
                None => (g, params),
            };
            let mut job = hakka_museum::fit::redress::RedressJob::new(obstacle, g, params);
            let dressed = run_with_bar(&mut job);
            let dressed = dressed.map_err(|e| {
                CliError::Message(format!("{} on {}: {e}", garment.display(), body.display()))
            })?;
            // The gap map: five bands of clearance as face groups, each its own colour, and the
            // legend picture beside the output.
            use hakka_museum::fit::gap::{GAP_BANDS, area_shares, band_of, legend_svg};
            let mut mesh = dressed.mesh.clone();
            if gap_map {
                let band_of_face: Vec<usize> = mesh
                    .triangles
                    .iter()
                    .map(|t| band_of(t.iter().map(|&v| dressed.gap[v as usize]).sum::<f32>() / 3.0))
                    .collect();
                mesh.groups = GAP_BANDS
                    .iter()
                    .enumerate()
                    .map(|(i, b)| hakka_museum::geom::FaceGroup {
                        name: b.group.to_string(),
                        faces: (0..mesh.triangles.len() as u32)
                            .filter(|&f| band_of_face[f as usize] == i)
                            .collect(),
                    })
                    .collect();
                let legend = out.with_extension("legend.png");
                let svg = legend_svg(&area_shares(&dressed.mesh, &dressed.gap));
                let png = hakka_museum::picture::svg_to_png(&svg, 2.0)
                    .map_err(|e| CliError::Message(format!("the gap map's legend: {e}")))?;
                files::write_atomic(&legend, &png)?;
                eprintln!("gap map legend: {}", legend.display());
            }
            let colours: Vec<(&str, [f32; 4])> = if gap_map {
                GAP_BANDS.iter().map(|b| (b.group, b.colour)).collect()
            } else {
                Vec::new()
            };
            let mut parts = vec![hakka_museum::geom::io::GlbPart {
                name: "garment",
                mesh: &mesh,
                base_colour: [0.12, 0.23, 0.42, 1.0],
                double_sided: true,
                group_colours: &colours,
            }];
            // The layer beneath as one face group "under", so it is known again on import.
            let under_mesh = inner.as_ref().map(|i| {
                let mut m = i.mesh.clone();
                m.groups = vec![hakka_museum::geom::FaceGroup {
                    name: "under".into(),
                    faces: (0..m.triangles.len() as u32).collect(),
                }];
                m
            });
            if let Some(under_mesh) = &under_mesh {
                parts.push(hakka_museum::geom::io::GlbPart {
                    name: "under",
                    mesh: under_mesh,
                    base_colour: [0.85, 0.82, 0.74, 1.0],
                    double_sided: true,
                    group_colours: &[],
                });
            }
            let glb = hakka_museum::geom::io::write_glb(&parts);
            files::write_atomic(&out, &glb)?;
            let mut value = serde_json::to_value(&dressed.report).expect("plain JSON");
            if let Some(path) = &from {
                value["carried_from"] = path.display().to_string().into();
            }
            if let Some(inner) = &inner {
                // The garment's clearances above are to the layer beneath; the layer's own to
                // the skin, and a check through both garments that none of it lies under.
                let under_count =
                    hakka_museum::fit::layer::vertices_under_layer(&b, &inner.mesh, &dressed.mesh);
                value["under"] = serde_json::to_value(&inner.report).expect("plain JSON");
                value["vertices_under_the_layer_beneath"] = under_count.into();
            }
            let json = serde_json::to_string_pretty(&value).expect("plain JSON");
            match &report {
                Some(path) => files::write_atomic(path, json.as_bytes())?,
                None => println!("{json}"),
            }
            let r = &dressed.report;
            eprintln!(
                "{}: fit {:?} (shoulders ×{:.2}, {:+.1} cm; {} ×{:.2}, {:+.1} cm); {} vertices inside before, {} after; clearance min {:.1} mm",
                out.display(),
                r.fit.verdict,
                r.fit.shoulder_width_ratio,
                r.fit.shoulder_ease_cm,
                r.fit.girth_at,
                r.fit.hip_girth_ratio,
                r.fit.girth_ease_cm,
                r.penetrating_vertices_before,
                r.penetrating_vertices_after,
                r.clearance_mm.min
            );
            Ok(())
        }
        Some(Command::Scan(args)) => scan::run(args),
        Some(Command::Decompose {
            garment,
            out,
            json,
            pattern,
        }) => {
            let (mesh, _) = files::load_mesh(&garment, &ImportOptions::default())?;
            let d = hakka_museum::garment::decompose::decompose(&mesh)
                .map_err(|e| CliError::Message(format!("{}: {e}", garment.display())))?;
            std::fs::create_dir_all(&out).map_err(|e| {
                CliError::Message(format!("{}: cannot make the folder: {e}", out.display()))
            })?;
            for p in &d.patches {
                let path = out.join(format!("{}.glb", p.name));
                files::write_atomic(
                    &path,
                    &io::export(&p.mesh, Format::Glb, [0.12, 0.23, 0.42, 1.0]),
                )?;
            }
            if let Some(path) = &pattern {
                let svg = hakka_museum::garment::pattern::pattern_svg(&d);
                let name = path.to_string_lossy().to_ascii_lowercase();
                let bytes = if name.ends_with(".svg") {
                    svg.into_bytes()
                } else if name.ends_with(".png") {
                    hakka_museum::picture::svg_to_png_fit(&svg, 4000.0)
                        .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?
                } else {
                    return Err(CliError::Message(format!(
                        "{}: the pattern is drawn as SVG or PNG; name the file .svg or .png",
                        path.display()
                    )));
                };
                files::write_atomic(path, &bytes)?;
            }
            let per_patch: serde_json::Map<String, serde_json::Value> = d
                .patches
                .iter()
                .map(|p| (p.name.to_string(), serde_json::json!(p.edge_deviation)))
                .collect();
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&serde_json::json!({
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
                    }))
                    .expect("plain JSON")
                );
            } else {
                println!(
                    "{}: {} patches, {} seams",
                    garment.display(),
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
                println!("  written to {}", out.display());
            }
            Ok(())
        }
        Some(Command::Slice { mesh, planes, json }) => {
            if planes == 0 {
                return Err(CliError::Message("--planes must be at least 1".into()));
            }
            let (m, _) = files::load_mesh(&mesh, &ImportOptions::default())?;
            let bb = m.bounding_box();
            let heights: Vec<f32> = (0..planes)
                .map(|k| bb.min.y + (k as f32 + 0.5) * bb.size().y / planes as f32)
                .collect();
            let start = std::time::Instant::now();
            let loops =
                hakka_museum::geom::slice::slice_horizontal(&m.positions, &m.triangles, &heights);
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
        Some(Command::Bench { input_dir, only }) => bench::run(&input_dir, only.as_deref()),
        Some(Command::Web { out, serve }) => web::run(&collection, &out, serve),
        Some(Command::Design(args)) => design::run(args),
        Some(Command::FromPhotos(args)) => photo::run(args),
        Some(Command::Pose(args)) => pose::run(args),
        Some(Command::Drape(args)) => drape::run(args),
        Some(Command::CheckPicture {
            file,
            expect_colour,
            differs_from,
        }) => {
            let bytes = std::fs::read(&file).map_err(|source| CliError::Io {
                path: file.clone(),
                source,
            })?;
            let s = hakka_museum::picture::picture_stats(&bytes)
                .map_err(|e| CliError::Message(format!("{}: {e}", file.display())))?;
            println!("{}", serde_json::to_string(&s).expect("plain JSON"));
            if s.luminance_std < 8.0 {
                return Err(CliError::Message(format!(
                    "{} is blank (luminance deviation {:.1})",
                    file.display(),
                    s.luminance_std
                )));
            }
            let share = match expect_colour.as_deref() {
                None => None,
                Some("blue") => Some(s.blue_cloth),
                Some("black") => Some(s.black_cloth),
                Some("grey") => Some(s.grey_cloth),
                Some(c) => {
                    return Err(CliError::Message(format!(
                        "unknown colour '{c}'; use blue, black or grey"
                    )));
                }
            };
            if let Some(share) = share.filter(|&x| x < 0.002) {
                return Err(CliError::Message(format!(
                    "{} shows too little of the expected cloth colour ({:.3} %)",
                    file.display(),
                    share * 100.0
                )));
            }
            if let Some(other) = &differs_from {
                let theirs = std::fs::read(other).map_err(|source| CliError::Io {
                    path: other.clone(),
                    source,
                })?;
                let d = hakka_museum::picture::mean_difference(&bytes, &theirs)
                    .map_err(|e| CliError::Message(format!("{}: {e}", other.display())))?;
                println!(
                    "{{\"mean_difference_from\":{:?},\"value\":{d:.2}}}",
                    other.display().to_string()
                );
                if d < 4.0 {
                    return Err(CliError::Message(format!(
                        "{} is the same picture as {} (mean difference {d:.2} of 255)",
                        file.display(),
                        other.display()
                    )));
                }
            }
            Ok(())
        }
        Some(Command::Shot {
            out,
            view,
            width,
            height,
        }) => run_shot(collection, out, view, width, height),
    }
}

#[cfg(feature = "app")]
fn run_museum(collection: PathBuf, kiosk: bool) -> Result<(), CliError> {
    let pin = if kiosk {
        let path = files::kiosk_config();
        match std::fs::read_to_string(&path) {
            Ok(text) => Some(
                hakka_museum::kiosk::PinLock::from_json(&text)
                    .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?,
            ),
            Err(_) => {
                return Err(CliError::Message(format!(
                    "kiosk mode needs a curator PIN: run `hakka-museum kiosk-pin` first (it writes {})",
                    path.display()
                )));
            }
        }
    } else {
        None
    };
    needs_display()?;
    hakka_museum::app::run(hakka_museum::app::MuseumOptions {
        collection,
        kiosk: pin,
        ..Default::default()
    });
    Ok(())
}

/// The window system refuses in a backtrace when there is no display; say what to do instead.
#[cfg(feature = "app")]
fn needs_display() -> Result<(), CliError> {
    if !cfg!(target_os = "linux") {
        return Ok(());
    }
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    let wayland = var("WAYLAND_DISPLAY").is_some_and(|w| {
        let w = std::path::PathBuf::from(w);
        w.is_absolute()
            || var("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).join(&w).exists())
    });
    // A local X display (":0", ":99.0") has its socket in /tmp/.X11-unix; a remote one
    // ("host:10.0", forwarded by ssh) is trusted as given.
    let x11 = var("DISPLAY").is_some_and(|d| {
        let d = d.to_string_lossy().into_owned();
        match d.strip_prefix(':') {
            Some(n) => {
                let n = n.split('.').next().unwrap_or("");
                std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            }
            None => true,
        }
    });
    if wayland || x11 {
        Ok(())
    } else {
        Err(CliError::Message(
            "no display to open the museum on: run `bash scripts/museum.sh` (it starts a virtual display with Xvfb), or set DISPLAY to a running X server".into(),
        ))
    }
}

#[cfg(not(feature = "app"))]
fn run_museum(_collection: PathBuf, _kiosk: bool) -> Result<(), CliError> {
    Err(CliError::Message("this build has no museum app (built without the 'app' feature); see --help for the commands".into()))
}

#[cfg(feature = "app")]
fn run_shot(
    collection: PathBuf,
    out: PathBuf,
    view: String,
    width: u32,
    height: u32,
) -> Result<(), CliError> {
    let mut start_try_on = None;
    let mut start_pose = None;
    let start_exhibit = match view.as_str() {
        "hall" => None,
        v if v == "try-on" || v.starts_with("try-on:") => {
            if let Some(name) = v.strip_prefix("try-on:") {
                let Some(p) = hakka_museum::body::pose::POSES.iter().find(|p| p.0 == name) else {
                    let names: Vec<&str> = hakka_museum::body::pose::POSES
                        .iter()
                        .map(|p| p.0)
                        .collect();
                    return Err(CliError::Message(format!(
                        "no pose is called '{name}'; the poses are {}",
                        names.join(", ")
                    )));
                };
                start_pose = Some(p.0);
            }
            let listing = hakka_museum::collection::load_collection(&collection)?;
            start_try_on = listing
                .exhibits
                .iter()
                .find(|e| !e.exhibit.hidden)
                .map(|e| e.exhibit.id.clone());
            if start_try_on.is_none() {
                return Err(CliError::Message(format!(
                    "the collection {} has no exhibits to try on",
                    collection.display()
                )));
            }
            None
        }
        v if v == "exhibit" || v.starts_with("exhibit:") => {
            let id = v.strip_prefix("exhibit:").map(str::to_string);
            let listing = hakka_museum::collection::load_collection(&collection)?;
            let first = listing
                .exhibits
                .iter()
                .find(|e| !e.exhibit.hidden)
                .map(|e| e.exhibit.id.clone());
            match id.or(first) {
                Some(id) if listing.exhibits.iter().any(|e| e.exhibit.id == id) => Some(id),
                Some(id) => {
                    return Err(CliError::Message(format!(
                        "no exhibit '{id}' in {}",
                        collection.display()
                    )));
                }
                None => {
                    return Err(CliError::Message(format!(
                        "the collection {} has no exhibits",
                        collection.display()
                    )));
                }
            }
        }
        _ => {
            return Err(CliError::Message(format!(
                "unknown view '{view}'; use hall, exhibit:ID, try-on or try-on:POSE"
            )));
        }
    };
    let opts = hakka_museum::app::MuseumOptions {
        collection,
        shot: Some(hakka_museum::app::ShotRequest {
            path: out.clone(),
            width,
            height,
        }),
        start_exhibit,
        start_try_on,
        start_pose,
        kiosk: None,
        ..Default::default()
    };
    needs_display()?;
    hakka_museum::app::run(opts);
    if !out.exists() {
        return Err(CliError::Message(format!(
            "no picture was written to {}; is a Vulkan driver (mesa-vulkan-drivers) installed and a display (xvfb-run) available?",
            out.display()
        )));
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}

#[cfg(not(feature = "app"))]
fn run_shot(_: PathBuf, _: PathBuf, _: String, _: u32, _: u32) -> Result<(), CliError> {
    Err(CliError::Message(
        "this build cannot render (built without the 'app' feature)".into(),
    ))
}

/// Runs a job a unit at a time behind a progress bar showing its stage (as the museum steps it).
pub(crate) fn run_with_bar<J: hakka_museum::job::Job>(job: &mut J) -> J::Output {
    use hakka_museum::job::{Budget, Step};
    let bar = indicatif::ProgressBar::new(1);
    let out = loop {
        match job.step(&mut Budget::units(1)) {
            Step::Working(p) => {
                bar.set_length(p.total);
                bar.set_position(p.done);
                bar.set_message(p.stage);
            }
            Step::Done(r) => break r,
        }
    };
    bar.finish_and_clear();
    out
}
