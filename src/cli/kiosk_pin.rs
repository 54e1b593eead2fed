//! `kiosk-pin [--config FILE]`: the kiosk's curator PIN, read from standard input; only its
//! salted hash is written.

use super::{CliError, files};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The settings file (default: ~/.config/hakka-museum/kiosk.json).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let path = args.config.unwrap_or_else(files::kiosk_config);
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
