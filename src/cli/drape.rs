//! `drape --body B --garment G --out D [--fabric NAME|FILE] [--seconds S] [--pose NAME]
//! [--rest as-given|flat] [--json]`: a garment dressed on a body (as `dress` writes it) settled
//! under its own weight by the cloth solver (`fit::drape`), optionally on the body posed first
//! (the garment skinned with it, then simulated against the posed body).

use super::pose::Rigged;
use super::{CliError, files};
use hakka_museum::body::pose::{Blend, Pose};
use hakka_museum::fit::drape::{DrapeError, DrapeJob, DrapeParams, RestShape};
use hakka_museum::fit::fabric::Fabric;
use hakka_museum::geom::io::{self, Format, ImportOptions};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The body the garment is dressed on (.obj, .ply or .glb).
    #[arg(long)]
    pub body: PathBuf,
    /// The dressed garment (as `dress` writes it).
    #[arg(long)]
    pub garment: PathBuf,
    /// Where the draped garment goes (.obj, .ply or .glb).
    #[arg(long)]
    pub out: PathBuf,
    /// cotton, ramie, silk, wool, or a fabric file (.ron, as assets/fabrics/ has).
    #[arg(long, default_value = "cotton")]
    pub fabric: String,
    /// Simulated seconds.
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f32,
    /// Pose the body (and the garment with it) first: a-pose, arms-down, arms-forward, wave or
    /// stride.
    #[arg(long)]
    pub pose: Option<String>,
    /// as-given (a scanned piece keeps its folds) or flat (a piece sewn from flat pattern
    /// pieces).
    #[arg(long, default_value = "as-given")]
    pub rest: String,
    /// Substeps a frame (60 frames a second): more is stiffer cloth and slower.
    #[arg(long, default_value_t = 32)]
    pub substeps: usize,
    /// Let the layers of cloth pass through each other (no cloth-against-cloth contact):
    /// faster, for comparison.
    #[arg(long)]
    pub no_self_contact: bool,
    /// Where the posed body goes, with --pose.
    #[arg(long)]
    pub body_out: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

fn fabric_of(name: &str) -> Result<Fabric, CliError> {
    if name.ends_with(".ron") {
        let path = PathBuf::from(name);
        let text = std::fs::read_to_string(&path).map_err(|source| CliError::Io {
            path: path.clone(),
            source,
        })?;
        return Fabric::from_ron(&text)
            .map_err(|e| CliError::Message(format!("{}: {e}", path.display())));
    }
    Fabric::named(name).map_err(|e| CliError::Message(e.to_string()))
}

pub fn run(a: Args) -> Result<(), CliError> {
    let fabric = fabric_of(&a.fabric)?;
    let rest = RestShape::parse(&a.rest)
        .ok_or_else(|| CliError::Message(format!("--rest {}: say as-given or flat", a.rest)))?;
    let pose = a
        .pose
        .as_deref()
        .map(|p| Pose::named(p).map_err(|e| CliError::Message(e.to_string())))
        .transpose()?;
    // Refuse a bad output name before any work.
    let out_format = Format::from_path(&a.out.to_string_lossy())
        .map_err(|e| CliError::Message(format!("{}: {e}", a.out.display())))?;
    let body_out_format = a
        .body_out
        .as_ref()
        .map(|p| {
            Format::from_path(&p.to_string_lossy())
                .map_err(|e| CliError::Message(format!("{}: {e}", p.display())))
        })
        .transpose()?;
    let (mut body, _) = files::load_mesh(&a.body, &ImportOptions::default())?;
    let (garment, _) = files::load_mesh(&a.garment, &ImportOptions::default())?;
    // Posed: the garment skinned with the body is where the cloth starts, the garment as given
    // stays its rest shape.
    let mut start = None;
    if let Some(pose) = &pose {
        let rig = Rigged::new(&body, Some(&garment), &a.body)?;
        let (posed, posed_garment) = rig.pose(&body, Some(&garment), pose, Blend::DualQuaternion);
        body = posed;
        start = posed_garment.map(|g| g.positions);
    }
    let params = DrapeParams::default()
        .with_fabric(fabric)
        .with_rest(rest)
        .with_substeps(a.substeps)
        .with_self_contact(!a.no_self_contact);
    let said = |e: DrapeError| CliError::Message(format!("{}: {e}", a.garment.display()));
    let mut job = DrapeJob::new(garment, Some(&body), params, a.seconds).map_err(said)?;
    if let Some(start) = &start {
        job = job.starting_at(start).map_err(said)?;
    }
    let draped = super::run_with_bar(&mut job)
        .map_err(|e| CliError::Message(format!("{}: {e}", a.garment.display())))?;
    files::write_atomic(
        &a.out,
        &io::export(&draped.mesh, out_format, [0.12, 0.23, 0.42, 1.0]),
    )?;
    if let (Some(path), Some(fmt)) = (&a.body_out, body_out_format) {
        files::write_atomic(path, &io::export(&body, fmt, [0.7, 0.66, 0.58, 1.0]))?;
    }
    let r = &draped.report;
    if a.json {
        println!("{}", serde_json::to_string_pretty(r).expect("plain JSON"));
    } else {
        for said in &r.repairs {
            eprintln!("note: {said}");
        }
        println!(
            "{} draped in {} ({} frames, {:.1} ms a frame): centroid {:.1} mm lower, {} vertices inside after (deepest {:.1} mm), stretch mean {:.2} % / max {:.1} %, {}; written to {}",
            a.garment.display(),
            r.fabric,
            r.frames,
            r.ms_per_frame.median,
            r.centroid_drop_mm,
            r.vertices_inside_after,
            r.deepest_inside_mm,
            r.stretch_pct.mean,
            r.stretch_pct.max,
            match r.settled_after_s {
                Some(s) => format!("settled after {s:.2} s"),
                None => "still moving at the end".to_string(),
            },
            a.out.display()
        );
    }
    Ok(())
}
