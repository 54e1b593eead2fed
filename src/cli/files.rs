//! Reading and writing files for the commands (the core itself never touches the file system).

use super::CliError;
use hakka_museum::geom::TriMesh;
use hakka_museum::geom::io::{self, Format, ImportOptions, ImportReport};
use std::path::{Path, PathBuf};

/// The collection folder: the one given, else `assets/collection` of the working folder, else
/// the one beside the sources this binary was built from.
pub fn collection_dir(given: Option<&Path>) -> PathBuf {
    if let Some(p) = given {
        return p.to_path_buf();
    }
    let local = PathBuf::from("assets/collection");
    if local.is_dir() {
        return local;
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection")
}

pub fn load_mesh(path: &Path, opts: &ImportOptions) -> Result<(TriMesh, ImportReport), CliError> {
    let io_err = |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    };
    let fmt =
        Format::from_path(&path.to_string_lossy()).map_err(|e| CliError::Message(e.to_string()))?;
    let len = std::fs::metadata(path).map_err(io_err)?.len() as usize;
    if len > opts.max_bytes {
        return Err(CliError::Import {
            path: path.to_path_buf(),
            source: io::IoError::TooLarge {
                bytes: len,
                limit: opts.max_bytes,
            },
        });
    }
    let bytes = std::fs::read(path).map_err(io_err)?;
    let resolve = hakka_museum::collection::import::beside(path);
    io::import(&bytes, fmt, opts, &resolve).map_err(|source| CliError::Import {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `data` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<(), CliError> {
    let io_err = |source| CliError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io_err)?;
    }
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    // Written and flushed to the disk before the rename, so a crash or a full disk leaves the
    // old file or the new one, never half of one; a failed temporary is taken away again.
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(data)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(io_err)
}

/// Writes a drawing (`what`: "chart", "pattern"…) as SVG, or as PNG through `to_png`, by the
/// name `path` ends with.
pub fn write_drawing<E: std::fmt::Display>(
    path: &Path,
    svg: String,
    what: &str,
    to_png: impl FnOnce(&str) -> Result<Vec<u8>, E>,
) -> Result<(), CliError> {
    let name = path.to_string_lossy().to_ascii_lowercase();
    let bytes = if name.ends_with(".svg") {
        svg.into_bytes()
    } else if name.ends_with(".png") {
        to_png(&svg).map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?
    } else {
        return Err(CliError::Message(format!(
            "{}: the {what} is drawn as SVG or PNG; name the file .svg or .png",
            path.display()
        )));
    };
    write_atomic(path, &bytes)
}

/// The kiosk settings file: `$HAKKA_KIOSK_CONFIG`, else `$XDG_CONFIG_HOME/hakka-museum/kiosk.json`,
/// else `~/.config/hakka-museum/kiosk.json`.
pub fn kiosk_config() -> PathBuf {
    if let Some(p) = std::env::var_os("HAKKA_KIOSK_CONFIG") {
        return PathBuf::from(p);
    }
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))
        .unwrap_or_else(|| PathBuf::from("."));
    base.join("hakka-museum/kiosk.json")
}

/// 16 bytes from the system's randomness (a salt).
pub fn random_salt() -> [u8; 16] {
    use std::io::Read;
    let mut salt = [0u8; 16];
    let got = std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut salt));
    if got.is_err() {
        // No /dev/urandom: the clock and the process id, hashed, are unique enough for a salt.
        let seed = format!("{:?}{}", std::time::SystemTime::now(), std::process::id());
        salt.copy_from_slice(&blake3::hash(seed.as_bytes()).as_bytes()[..16]);
    }
    salt
}
