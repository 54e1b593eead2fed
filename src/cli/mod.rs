//! Command-line interface: argument parsing and the file-system side of every command.

mod bench;
mod check_picture;
mod collection;
mod convert;
mod decompose;
mod design;
mod drape;
mod dress;
mod files;
mod generate;
mod info;
mod kiosk_pin;
mod measure;
mod museum;
mod photo;
mod pose;
mod scan;
mod slice;
mod try_on;
mod web;

use clap::{Parser, Subcommand};
use hakka_museum::geom::io::{self, Units};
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
    KioskPin(kiosk_pin::Args),
    /// Print a mesh file's validation report.
    Info(info::Args),
    /// Convert a mesh between OBJ, PLY and GLB (by the file extensions).
    Convert(convert::Args),
    /// Measure an A-pose body: landmarks and tape girths from slice loops.
    Measure(measure::Args),
    /// Dress a garment onto a body: sizing verdict, positioning, penetration recovery.
    Dress(dress::Args),
    /// Cut a garment (a top) into its patches, with seams and flattened pattern pieces.
    Decompose(decompose::Args),
    Scan(scan::ScanArgs),
    /// Slice a mesh with N evenly spaced horizontal planes into loops.
    Slice(slice::Args),
    /// Time our side of the peer benchmark (bench/peers) on its input folder.
    Bench(bench::Args),
    /// Try a cardigan on an avatar of a size or of your own measurements, as the booths and the
    /// web page do: the avatar made, the cardigan dressed on it, the cloth let settle.
    TryOn(try_on::Args),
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
    Web(web::Args),
    /// Check that a rendered PNG is not blank and shows a cloth colour (used by CI).
    CheckPicture(check_picture::Args),
    /// Render one frame of the museum to a PNG, with no GPU or display needed (lavapipe + Xvfb).
    Shot(museum::ShotArgs),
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
        None => museum::run_museum(collection, cli.kiosk),
        Some(Command::KioskPin(args)) => kiosk_pin::run(args),
        Some(Command::Generate(g)) => generate::run(g),
        Some(Command::Collection(c)) => collection::run(c, Some(collection.as_path())),
        Some(Command::Info(args)) => info::run(args),
        Some(Command::Convert(args)) => convert::run(args),
        Some(Command::Measure(args)) => measure::run(args),
        Some(Command::Dress(args)) => dress::run(args),
        Some(Command::TryOn(args)) => try_on::run(args),
        Some(Command::Scan(args)) => scan::run(args),
        Some(Command::Decompose(args)) => decompose::run(args),
        Some(Command::Slice(args)) => slice::run(args),
        Some(Command::Bench(args)) => bench::run(&args.input_dir, args.only.as_deref()),
        Some(Command::Web(args)) => {
            web::run(&collection, &args.out, args.serve, args.wasm.as_deref())
        }
        Some(Command::Design(args)) => design::run(args),
        Some(Command::FromPhotos(args)) => photo::run(args),
        Some(Command::Pose(args)) => pose::run(args),
        Some(Command::Drape(args)) => drape::run(args),
        Some(Command::CheckPicture(args)) => check_picture::run(args),
        Some(Command::Shot(args)) => museum::run_shot(collection, args),
    }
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
