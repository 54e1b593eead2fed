//! `generate body|cardigan|collection`.

use super::{CliError, files};
use clap::{Args, Subcommand, ValueEnum};
use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::collection::builtin::{
    EXHIBIT_DRAPE_S, MANNEQUIN, MANNEQUIN_RGBA, build_exhibit, builtin_exhibits,
};
use hakka_museum::collection::write_exhibit;
use hakka_museum::garment::{CardiganStyle, Collar, Colour, Length, generate_cardigan};
use hakka_museum::geom::io::{self, Format, GlbPart, ImportOptions, write_glb};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Duration;

#[derive(Subcommand, Debug)]
pub enum GenerateCommand {
    /// A watertight A-pose mannequin of a size or of given measurements (metres).
    Body {
        #[command(flatten)]
        body: BodyArgs,
        #[arg(long)]
        out: PathBuf,
    },
    /// A Hakka cardigan cut loosely around a body (the given file, or a mannequin of a size).
    Cardigan {
        /// A body mesh (A-pose, feet down, facing +Z); its measurements are taken from it.
        #[arg(long)]
        body: Option<PathBuf>,
        #[command(flatten)]
        size: BodyArgs,
        #[arg(long, value_enum, default_value_t = StyleArg::Short)]
        style: StyleArg,
        #[arg(long, value_enum, default_value_t = CollarArg::Stand)]
        collar: CollarArg,
        #[arg(long, value_enum, default_value_t = ColourArg::Blue)]
        colour: ColourArg,
        /// Contrast edging on collar and buttons (the younger style).
        #[arg(long)]
        edging: bool,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Also write the mannequin into the file (GLB only).
        #[arg(long)]
        with_body: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// The built-in collection: six exhibits, each a folder with exhibit.ron and garment.glb.
    Collection {
        #[arg(long)]
        out: PathBuf,
        /// The most simulated seconds each cardigan hangs on its mannequin before it is stored
        /// (it is stored once still; 0: store them as cut, unhung)
        #[arg(long, default_value_t = EXHIBIT_DRAPE_S)]
        drape_s: f32,
    },
}

#[derive(Args, Debug, Clone)]
pub struct BodyArgs {
    #[arg(long, default_value = "female")]
    sex: String,
    /// S, M, L or XL (ANSUR II percentiles 15, 40, 65, 90).
    #[arg(long)]
    size: Option<String>,
    /// Any percentile 1–99 of ANSUR II for every measurement.
    #[arg(long)]
    percentile: Option<f64>,
    #[arg(long)]
    stature: Option<f32>,
    #[arg(long)]
    neck: Option<f32>,
    #[arg(long)]
    chest: Option<f32>,
    #[arg(long)]
    waist: Option<f32>,
    #[arg(long)]
    hip: Option<f32>,
    #[arg(long)]
    shoulder_width: Option<f32>,
    #[arg(long)]
    arm_length: Option<f32>,
    #[arg(long)]
    crotch_height: Option<f32>,
}

impl BodyArgs {
    fn params(&self) -> Result<BodyParams, CliError> {
        let sex = Sex::parse(&self.sex).ok_or_else(|| {
            CliError::Message(format!("unknown sex '{}'; use female or male", self.sex))
        })?;
        let mut p = match (&self.size, self.percentile) {
            (Some(_), Some(_)) => {
                return Err(CliError::Message(
                    "give --size or --percentile, not both".into(),
                ));
            }
            (Some(s), None) => BodyParams::size(
                sex,
                Size::parse(s).ok_or_else(|| {
                    CliError::Message(format!("unknown size '{s}'; use S, M, L or XL"))
                })?,
            ),
            (None, Some(q)) if (1.0..=99.0).contains(&q) => BodyParams::percentile(sex, q),
            (None, Some(q)) => {
                return Err(CliError::Message(format!("percentile {q} is outside 1–99")));
            }
            (None, None) => BodyParams::size(sex, Size::M),
        };
        let set = |slot: &mut f32, v: Option<f32>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut p.stature, self.stature);
        set(&mut p.neck_girth, self.neck);
        set(&mut p.chest_girth, self.chest);
        set(&mut p.waist_girth, self.waist);
        set(&mut p.hip_girth, self.hip);
        set(&mut p.shoulder_width, self.shoulder_width);
        set(&mut p.arm_length, self.arm_length);
        set(&mut p.crotch_height, self.crotch_height);
        p.check()?;
        Ok(p)
    }
}

#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum StyleArg {
    Short,
    Mid,
}
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum CollarArg {
    Stand,
    Flat,
    None,
}
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum ColourArg {
    Blue,
    Black,
    Grey,
}

fn spinner(msg: &str) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_style(ProgressStyle::with_template("{spinner} {msg} ({elapsed})").expect("template"));
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

pub fn run(cmd: GenerateCommand) -> Result<(), CliError> {
    match cmd {
        GenerateCommand::Body { body, out } => {
            let p = body.params()?;
            let fmt = Format::from_path(&out.to_string_lossy())
                .map_err(|e| CliError::Message(e.to_string()))?;
            let pb = spinner("generating the body");
            let b = generate_body(p)?;
            pb.finish_and_clear();
            files::write_atomic(&out, &io::export(&b.mesh, fmt, MANNEQUIN_RGBA))?;
            eprintln!(
                "wrote {}: {} triangles; stature {:.3} m, chest {:.3}, waist {:.3}, hip {:.3} m",
                out.display(),
                b.mesh.triangles.len(),
                p.stature,
                p.chest_girth,
                p.waist_girth,
                p.hip_girth
            );
            Ok(())
        }
        GenerateCommand::Cardigan {
            body,
            size,
            style,
            collar,
            colour,
            edging,
            seed,
            with_body,
            out,
        } => {
            let style = CardiganStyle {
                length: match style {
                    StyleArg::Short => Length::Short,
                    StyleArg::Mid => Length::Mid,
                },
                collar: match collar {
                    CollarArg::Stand => Collar::Stand,
                    CollarArg::Flat => Collar::Flat,
                    CollarArg::None => Collar::None,
                },
                colour: match colour {
                    ColourArg::Blue => Colour::Blue,
                    ColourArg::Black => Colour::Black,
                    ColourArg::Grey => Colour::Grey,
                },
                edging,
                seed,
            };
            let fmt = Format::from_path(&out.to_string_lossy())
                .map_err(|e| CliError::Message(e.to_string()))?;
            let pb = spinner("cutting the cardigan");
            let (body_mesh, c) = match &body {
                Some(path) => {
                    let (mesh, _) = files::load_mesh(path, &ImportOptions::default())?;
                    let in_words = |e: &dyn std::fmt::Display| {
                        CliError::Message(format!("{}: {e}", path.display()))
                    };
                    let fit = hakka_museum::fit::fit_to_mesh::mannequin_for(&mesh)
                        .map_err(|e| in_words(&e))?;
                    let c = hakka_museum::fit::fit_to_mesh::cardigan_clear_of(
                        &fit.shape, &mesh, fit.offset, &style,
                    )
                    .map_err(|e| in_words(&e))?;
                    (mesh, c)
                }
                None => {
                    let g = generate_body(size.params()?)?;
                    let c = generate_cardigan(&g.shape, &style, 0.0)?;
                    (g.mesh, c)
                }
            };
            pb.finish_and_clear();
            let bytes = match (fmt, with_body) {
                (Format::Glb | Format::Gltf, true) => write_glb(&[
                    GlbPart {
                        name: MANNEQUIN,
                        mesh: &body_mesh,
                        base_colour: MANNEQUIN_RGBA,
                        double_sided: false,
                        group_colours: &[],
                    },
                    GlbPart {
                        name: "cardigan",
                        mesh: &c.mesh,
                        base_colour: style.colour.rgba(),
                        double_sided: true,
                        group_colours: &[],
                    },
                ]),
                (_, true) => {
                    return Err(CliError::Message("--with-body needs a .glb output".into()));
                }
                _ => io::export(&c.mesh, fmt, style.colour.rgba()),
            };
            files::write_atomic(&out, &bytes)?;
            eprintln!(
                "wrote {}: {} triangles, groups {}",
                out.display(),
                c.mesh.triangles.len(),
                c.mesh
                    .groups
                    .iter()
                    .map(|g| g.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(())
        }
        GenerateCommand::Collection { out, drape_s } => write_collection(&out, drape_s),
    }
}

/// Writes the built-in collection to `out`, each cardigan hung `drape_s` seconds on its mannequin.
fn write_collection(out: &std::path::Path, drape_s: f32) -> Result<(), CliError> {
    let defs = builtin_exhibits();
    let pb = ProgressBar::new(defs.len() as u64);
    pb.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("template"));
    if !(0.0..=600.0).contains(&drape_s) {
        return Err(CliError::Message(format!(
            "--drape-s {drape_s}: give the seconds to hang each cardigan, 0–600 (0: not hung)"
        )));
    }
    let drape = (drape_s > 0.0).then_some(drape_s);
    for def in &defs {
        pb.set_message(if drape.is_some() {
            format!("{}: cutting it and hanging it on its mannequin", def.id)
        } else {
            def.id.to_string()
        });
        let built = build_exhibit(def, drape)?;
        write_exhibit(out, &built.exhibit, &built.glb)?;
        if let Some(r) = &built.drape {
            let line = format!(
                "{}: hung {:.1} s, came down {:.0} mm, {} vertices inside the mannequin, {}",
                def.id,
                r.frames as f32 / hakka_museum::fit::drape::DrapeParams::default().fps,
                r.centroid_drop_mm,
                r.vertices_inside_after,
                match r.settled_after_s {
                    Some(s) => format!("still after {s:.1} s"),
                    None => "still moving a little at the end".into(),
                }
            );
            pb.suspend(|| eprintln!("{line}"));
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    eprintln!("wrote {} exhibits to {}", defs.len(), out.display());
    Ok(())
}
