//! `check-picture FILE [--expect-colour C] [--differs-from OTHER]`: a rendered PNG is not blank,
//! shows a cloth colour and is not another view's frame again (used by CI).

use super::CliError;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    pub file: PathBuf,
    /// blue, black or grey: the share of such pixels must be at least 0.2 %.
    #[arg(long)]
    pub expect_colour: Option<String>,
    /// Another picture this one must differ from (another view, not the same frame again).
    #[arg(long)]
    pub differs_from: Option<PathBuf>,
}

fn read(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })
}

pub fn run(a: Args) -> Result<(), CliError> {
    let file = &a.file;
    let bytes = read(file)?;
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
    let share = match a.expect_colour.as_deref() {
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
    if let Some(other) = &a.differs_from {
        let theirs = read(other)?;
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
