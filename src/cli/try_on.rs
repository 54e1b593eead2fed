//! `try-on --garment G --out F [--sex S] [--size Z] [--stature-cm …] [--drape-s T] [--report R]`:
//! a cardigan tried on an avatar of a size, or of a visitor's own measurements, as the booths
//! and the web page do it (`web::tryon`, the same job): the avatar made, the cardigan dressed on
//! it, the cloth let settle; the avatar and the dressed cardigan written as one GLB, the fit
//! reported.

use super::{CliError, files};
use hakka_museum::geom::io::{GlbPart, ImportOptions, write_glb};
use hakka_museum::geom::mesh::TriMesh;
use hakka_museum::web::tryon::{Request, State, WebTryOn};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The cardigan (.glb, .obj or .ply; a collection's garment.glb, its mannequin left out).
    #[arg(long)]
    pub garment: PathBuf,
    #[arg(long, default_value = "female")]
    pub sex: String,
    /// S, M, L or XL (ANSUR II percentiles 15, 40, 65, 90).
    #[arg(long, default_value = "M")]
    pub size: String,
    /// The visitor's own height (cm), replacing the size's.
    #[arg(long)]
    pub stature_cm: Option<f32>,
    /// Chest girth (cm), replacing the size's.
    #[arg(long)]
    pub chest_cm: Option<f32>,
    /// Waist girth (cm), replacing the size's.
    #[arg(long)]
    pub waist_cm: Option<f32>,
    /// Hip girth (cm), replacing the size's.
    #[arg(long)]
    pub hip_cm: Option<f32>,
    /// makehuman (MakeHuman's body morphed to the measurements, as the booths have it) or
    /// mannequin (the parametric one).
    #[arg(long, default_value = "makehuman")]
    pub body: String,
    /// The cloth: cotton, ramie, silk or wool.
    #[arg(long, default_value = "cotton")]
    pub fabric: String,
    /// The most simulated seconds the cloth settles for: it stops once still (0: the
    /// geometric dressing alone).
    #[arg(long, default_value_t = hakka_museum::fit::try_on::DRAPE_SECONDS)]
    pub drape_s: f32,
    /// The avatar and the dressed cardigan (GLB, metres).
    #[arg(long)]
    pub out: PathBuf,
    /// The fit report (JSON, as the web page gets it); printed when not given.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), CliError> {
    let (mesh, _) = files::load_mesh(&a.garment, &ImportOptions::default())?;
    let garment = hakka_museum::collection::display::without_mannequin(&mesh);
    let req = Request {
        sex: a.sex.clone(),
        size: a.size.clone(),
        stature_cm: a.stature_cm,
        chest_cm: a.chest_cm,
        waist_cm: a.waist_cm,
        hip_cm: a.hip_cm,
        drape_s: Some(a.drape_s),
        body: Some(a.body.clone()),
        fabric: Some(a.fabric.clone()),
    };
    let model = match a.body.as_str() {
        "makehuman" => {
            let dir = hakka_museum::body::morph::MacroModel::default_dir();
            let m = hakka_museum::body::morph::MacroModel::load(&dir)
                .map_err(|e| CliError::Message(format!("{e} (or give --body mannequin)")))?;
            Some(std::sync::Arc::new(m))
        }
        _ => None,
    };
    let mut t = WebTryOn::of_mesh(&req, garment, model).map_err(CliError::Message)?;
    let bar = indicatif::ProgressBar::new(1);
    let end = loop {
        match t.step(1) {
            State::Working(p) => {
                bar.set_length(p.total);
                bar.set_position(p.done);
                bar.set_message(p.stage);
            }
            other => break other,
        }
    };
    bar.finish_and_clear();
    if let State::Failed(why) = end {
        return Err(CliError::Message(format!("{}: {why}", a.garment.display())));
    }
    let avatar = t.avatar().cloned().unwrap_or_default();
    let dressed: TriMesh = t.garment().unwrap_or_default();
    let parts = [
        GlbPart {
            name: "avatar",
            mesh: &avatar,
            base_colour: hakka_museum::collection::builtin::MANNEQUIN_RGBA,
            double_sided: false,
            group_colours: &[],
        },
        GlbPart {
            name: "garment",
            mesh: &dressed,
            base_colour: [0.12, 0.23, 0.42, 1.0],
            double_sided: true,
            group_colours: &[],
        },
    ];
    files::write_atomic(&a.out, &write_glb(&parts))?;
    let report = t.report().unwrap_or_default();
    let text = serde_json::to_string_pretty(&report).expect("plain JSON");
    eprintln!(
        "{}: {} · {} on the {} {} avatar, {} of its {} vertices inside it, in {:.1} s",
        a.out.display(),
        report["verdict_words"][0].as_str().unwrap_or(""),
        report["verdict_words"][1].as_str().unwrap_or(""),
        a.sex,
        a.size,
        report["vertices_inside"],
        report["vertices"],
        report["total_ms"].as_f64().unwrap_or(0.0) / 1e3
    );
    match &a.report {
        Some(path) => files::write_atomic(path, text.as_bytes()),
        None => {
            println!("{text}");
            Ok(())
        }
    }
}
