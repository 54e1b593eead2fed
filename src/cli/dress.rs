//! `dress --body B --garment G --out F [--under U] [--from S] [--report R] [--gap-map]`: a
//! garment dressed onto a body (`fit::layer::dress_layered`), written as GLB with the layer
//! beneath and, when asked, the gap map's bands and their legend.

use super::{CliError, files, run_with_bar};
use hakka_museum::fit::gap::{GAP_BANDS, area_shares, band_groups, legend_svg};
use hakka_museum::fit::layer::{Dressing, Layered, LayeredError, dress_layered};
use hakka_museum::fit::redress::RedressParams;
use hakka_museum::geom::io::{GlbPart, ImportOptions, write_glb};
use hakka_museum::geom::{FaceGroup, TriMesh};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long)]
    pub body: PathBuf,
    #[arg(long)]
    pub garment: PathBuf,
    /// A garment worn beneath (a shirt under the cardigan): dressed first, then the garment
    /// over it, clear of both the skin and this layer.
    #[arg(long)]
    pub under: Option<PathBuf>,
    /// The body the garment was fitted on, of the same mesh as --body (two MakeHuman bodies):
    /// the garment is carried over keeping its style (seed 000 §3.2) instead of placed afresh.
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// Clearance every garment vertex keeps from the skin, in millimetres.
    #[arg(long, default_value_t = 3.0)]
    pub skin_offset_mm: f32,
    /// The dressed garment (GLB, metres, in the body file's frame).
    #[arg(long)]
    pub out: PathBuf,
    /// The fit report (JSON).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Colour the garment by its gap from the skin (tight red to loose blue).
    #[arg(long)]
    pub gap_map: bool,
}

fn load(path: &Path) -> Result<TriMesh, CliError> {
    Ok(files::load_mesh(path, &ImportOptions::default())?.0)
}

pub fn run(a: Args) -> Result<(), CliError> {
    if !(0.0..=50.0).contains(&a.skin_offset_mm) {
        return Err(CliError::Message(format!(
            "--skin-offset-mm {}: give a clearance between 0 and 50 mm",
            a.skin_offset_mm
        )));
    }
    let body = load(&a.body)?;
    let garment = load(&a.garment)?;
    let under = a.under.as_deref().map(load).transpose()?;
    let from = a.from.as_deref().map(load).transpose()?;
    let params = RedressParams {
        skin_offset: a.skin_offset_mm / 1000.0,
        ..Default::default()
    };
    let dressing = Dressing {
        body: &body,
        garment,
        under,
        from: from.as_ref(),
        params,
    };
    let layered = dress_layered(dressing, run_with_bar).map_err(|e| {
        let on = a.body.display();
        CliError::Message(match e {
            LayeredError::Under(e) => format!(
                "{} (under) on {on}: {e}",
                a.under.as_deref().unwrap_or(Path::new("")).display()
            ),
            LayeredError::Transfer(e) => format!(
                "{} to {on}: {e}",
                a.from.as_deref().unwrap_or(Path::new("")).display()
            ),
            LayeredError::Garment(e) => format!("{} on {on}: {e}", a.garment.display()),
        })
    })?;
    write_garment(&a, &layered)?;
    write_report(&a, &layered)
}

/// The GLB: the garment (in the gap map's bands when asked, with the legend beside it) and the
/// layer beneath as one face group "under", so it is known again on import.
fn write_garment(a: &Args, layered: &Layered) -> Result<(), CliError> {
    let dressed = &layered.garment;
    let mut mesh = dressed.mesh.clone();
    let mut colours: Vec<(&str, [f32; 4])> = Vec::new();
    if a.gap_map {
        mesh.groups = band_groups(&mesh, &dressed.gap);
        colours = GAP_BANDS.iter().map(|b| (b.group, b.colour)).collect();
        let legend = a.out.with_extension("legend.png");
        let svg = legend_svg(&area_shares(&dressed.mesh, &dressed.gap));
        let png = hakka_museum::picture::svg_to_png(&svg, 2.0)
            .map_err(|e| CliError::Message(format!("the gap map's legend: {e}")))?;
        files::write_atomic(&legend, &png)?;
        eprintln!("gap map legend: {}", legend.display());
    }
    let mut parts = vec![GlbPart {
        name: "garment",
        mesh: &mesh,
        base_colour: [0.12, 0.23, 0.42, 1.0],
        double_sided: true,
        group_colours: &colours,
    }];
    let under_mesh = layered.under.as_ref().map(|(i, _)| {
        let mut m = i.mesh.clone();
        m.groups = vec![FaceGroup {
            name: "under".into(),
            faces: (0..m.triangles.len() as u32).collect(),
        }];
        m
    });
    if let Some(under_mesh) = &under_mesh {
        parts.push(GlbPart {
            name: "under",
            mesh: under_mesh,
            base_colour: [0.85, 0.82, 0.74, 1.0],
            double_sided: true,
            group_colours: &[],
        });
    }
    files::write_atomic(&a.out, &write_glb(&parts))
}

/// The fit report as JSON (to --report, or printed), and its line on standard error.
fn write_report(a: &Args, layered: &Layered) -> Result<(), CliError> {
    let dressed = &layered.garment;
    let mut value = serde_json::to_value(&dressed.report).expect("plain JSON");
    if let Some(path) = &a.from {
        value["carried_from"] = path.display().to_string().into();
    }
    if let Some((inner, under_count)) = &layered.under {
        // The garment's clearances above are to the layer beneath; the layer's own to the
        // skin, and a check through both garments that none of it lies under.
        value["under"] = serde_json::to_value(&inner.report).expect("plain JSON");
        value["vertices_under_the_layer_beneath"] = (*under_count).into();
    }
    let json = serde_json::to_string_pretty(&value).expect("plain JSON");
    match &a.report {
        Some(path) => files::write_atomic(path, json.as_bytes())?,
        None => println!("{json}"),
    }
    let r = &dressed.report;
    eprintln!(
        "{}: fit {:?} (shoulders ×{:.2}, {:+.1} cm; {} ×{:.2}, {:+.1} cm); {} vertices inside before, {} after; clearance min {:.1} mm",
        a.out.display(),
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
