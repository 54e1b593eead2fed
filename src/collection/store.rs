//! Reading and writing the collection folder, atomically per exhibit.

use super::manifest::{Exhibit, valid_id};
use std::fs;
use std::path::{Path, PathBuf};

pub const MANIFEST: &str = "exhibit.ron";
pub const GARMENT: &str = "garment.glb";

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("'{0}' is not a valid exhibit id; use lowercase letters, digits and '-' (at most 64)")]
    BadId(String),
    #[error(
        "could not write the exhibit to {path}: {}; the collection is unchanged",
        in_words(.source)
    )]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("exhibit '{id}': {reason}; the collection is unchanged")]
    BadFabric { id: String, reason: String },
    #[error("could not read the collection folder {path}: {source}")]
    ReadDir {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// Why a write failed, in a curator's words where the system's are cryptic (a read-only disk,
/// a folder this account may not write, a full disk), with what to do about it.
pub fn in_words(e: &std::io::Error) -> String {
    use std::io::ErrorKind::*;
    let what = match e.kind() {
        ReadOnlyFilesystem => {
            "the folder is on a read-only disk; copy the collection to a folder that can be written and open that one"
        }
        PermissionDenied => {
            "this account may not write in the collection folder; ask for write permission, or copy the collection to a folder of your own and open that one"
        }
        StorageFull | QuotaExceeded | FileTooLarge => "the disk is full; make room and try again",
        _ => return e.to_string(),
    };
    format!("{what} ({e})")
}

/// One exhibit read from disk.
#[derive(Clone, Debug)]
pub struct LoadedExhibit {
    pub exhibit: Exhibit,
    pub dir: PathBuf,
    pub garment_glb: Vec<u8>,
}

/// Something in the collection folder that could not be read, and why.
#[derive(Clone, Debug)]
pub struct SkippedExhibit {
    pub path: PathBuf,
    pub reason: String,
}

#[derive(Clone, Debug, Default)]
pub struct LoadedCollection {
    pub exhibits: Vec<LoadedExhibit>,
    pub skipped: Vec<SkippedExhibit>,
    /// What was wrong with exhibits that are shown all the same, in words (a fabric the
    /// museum does not know: the piece drapes as cotton).
    pub notes: Vec<String>,
}

/// Writes `exhibit` with its garment into `dir/<id>/`, replacing any earlier version whole.
pub fn write_exhibit(
    dir: &Path,
    exhibit: &Exhibit,
    garment_glb: &[u8],
) -> Result<PathBuf, StoreError> {
    if !valid_id(&exhibit.id) {
        return Err(StoreError::BadId(exhibit.id.clone()));
    }
    if let Err(reason) = known_fabric(exhibit) {
        return Err(StoreError::BadFabric {
            id: exhibit.id.clone(),
            reason,
        });
    }
    let wrap = |path: &Path| {
        let path = path.to_path_buf();
        move |source| StoreError::Write {
            path: path.clone(),
            source,
        }
    };
    fs::create_dir_all(dir).map_err(wrap(dir))?;
    let tmp = dir.join(format!(".tmp-{}-{}", exhibit.id, std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    fs::create_dir(&tmp).map_err(wrap(&tmp))?;
    let manifest = ron::ser::to_string_pretty(exhibit, ron::ser::PrettyConfig::default())
        .expect("an exhibit serialises");
    let write = |name: &str, data: &[u8]| -> Result<(), StoreError> {
        let p = tmp.join(name);
        let mut f = fs::File::create(&p).map_err(wrap(&p))?;
        std::io::Write::write_all(&mut f, data).map_err(wrap(&p))?;
        f.sync_all().map_err(wrap(&p))
    };
    // A write that fails part way (a full disk) takes its temporary folder away again.
    if let Err(e) = write(GARMENT, garment_glb).and_then(|()| write(MANIFEST, manifest.as_bytes()))
    {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let target = dir.join(&exhibit.id);
    let swapped = if target.exists() {
        // Move the old version aside first: a rename onto a non-empty folder fails. If the new
        // one cannot take its place, the old one goes back, so the exhibit never vanishes.
        let old = dir.join(format!(".old-{}-{}", exhibit.id, std::process::id()));
        fs::rename(&target, &old)
            .and_then(|()| {
                fs::rename(&tmp, &target).inspect_err(|_| {
                    let _ = fs::rename(&old, &target);
                })
            })
            .map(|()| {
                let _ = fs::remove_dir_all(&old);
            })
    } else {
        fs::rename(&tmp, &target)
    };
    if let Err(source) = swapped {
        let _ = fs::remove_dir_all(&tmp);
        return Err(StoreError::Write {
            path: target,
            source,
        });
    }
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(target)
}

/// Removes the exhibit `id` (moved aside, then deleted, so the listing never shows half of it).
pub fn remove_exhibit(dir: &Path, id: &str) -> Result<bool, StoreError> {
    if !valid_id(id) {
        return Err(StoreError::BadId(id.to_string()));
    }
    let target = dir.join(id);
    if !target.exists() {
        return Ok(false);
    }
    let gone = dir.join(format!(".old-{}-{}", id, std::process::id()));
    fs::rename(&target, &gone).map_err(|source| StoreError::Write {
        path: target.clone(),
        source,
    })?;
    let _ = fs::remove_dir_all(&gone);
    Ok(true)
}

/// Reads every exhibit folder of `dir` (sorted by id); temporary folders of unfinished writes
/// are ignored, unreadable exhibits reported in `skipped`.
pub fn load_collection(dir: &Path) -> Result<LoadedCollection, StoreError> {
    recover(dir);
    let entries = fs::read_dir(dir).map_err(|source| StoreError::ReadDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    paths.sort();
    let mut out = LoadedCollection::default();
    for path in paths {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        if name.starts_with('.') {
            continue;
        }
        match read_one(&path) {
            Ok(mut ex) => {
                // The folder name is the id that counts.
                ex.exhibit.id = name;
                if let Err(reason) = known_fabric(&ex.exhibit) {
                    out.notes.push(format!(
                        "exhibit '{}': {reason}; it is shown, and tried on in cotton",
                        ex.exhibit.id
                    ));
                    ex.exhibit.fabric = None;
                }
                out.exhibits.push(ex);
            }
            Err(reason) => out.skipped.push(SkippedExhibit { path, reason }),
        }
    }
    Ok(out)
}

/// Whether the fabric `exhibit` names (if any) is one the museum has, in words if not.
fn known_fabric(exhibit: &Exhibit) -> Result<(), String> {
    match exhibit.fabric.as_deref() {
        None => Ok(()),
        Some(name) if crate::fit::fabric::FABRICS.contains(&name) => Ok(()),
        Some(name) => Err(format!(
            "it names the fabric '{name}', which the museum does not have (it has {})",
            crate::fit::fabric::FABRICS.join(", ")
        )),
    }
}

fn read_one(path: &Path) -> Result<LoadedExhibit, String> {
    let manifest = fs::read_to_string(path.join(MANIFEST))
        .map_err(|e| format!("{MANIFEST} could not be read ({e})"))?;
    let exhibit: Exhibit = ron::from_str(&manifest)
        .map_err(|e| format!("{MANIFEST} is not a valid exhibit description: {e}"))?;
    let garment_glb =
        fs::read(path.join(GARMENT)).map_err(|e| format!("{GARMENT} could not be read ({e})"))?;
    if garment_glb.len() < 12 || &garment_glb[..4] != b"glTF" {
        return Err(format!("{GARMENT} is not a GLB file"));
    }
    Ok(LoadedExhibit {
        exhibit,
        dir: path.to_path_buf(),
        garment_glb,
    })
}

/// Whether the process `pid` is still running (Linux: /proc; elsewhere assumed alive, so
/// nothing of a live writer is ever touched).
fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    if !proc.exists() {
        return true;
    }
    pid == std::process::id() || proc.join(pid.to_string()).exists()
}

/// Finishes what a writer killed mid-way left: a previous version moved aside (`.old-<id>-<pid>`)
/// goes back in place when the new one never arrived, and is deleted when it did; an unfinished
/// new version (`.tmp-<id>-<pid>`) is deleted. Folders of writers still running are left alone.
pub fn recover(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let (kind, rest) = if let Some(r) = name.strip_prefix(".old-") {
            ("old", r)
        } else if let Some(r) = name.strip_prefix(".tmp-") {
            ("tmp", r)
        } else {
            continue;
        };
        let Some((id, pid)) = rest.rsplit_once('-') else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if alive(pid) || !valid_id(id) {
            continue;
        }
        let path = e.path();
        let target = dir.join(id);
        if kind == "old" && !target.exists() {
            let _ = fs::rename(&path, &target);
        } else {
            let _ = fs::remove_dir_all(&path);
        }
    }
}
