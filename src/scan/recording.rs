//! A recording folder on disk, in the Redwood layout `scan --record` writes and `redwood:DIR`
//! reads: `depth/NNNNN.png`, `trajectory.log` (one pose a frame), `camera.json` (Open3D
//! intrinsics; for Open3D's own test data, `../camera_primesense.json`). The scanner's one door
//! to the file system, as `collection::store` is the collection's: the command line and the
//! scanner desk open recordings the same way.

use super::depth::Intrinsics;
use super::sources::{Captured, RedwoodSource, SourceError, parse_trajectory, trajectory_entry};
use std::path::{Path, PathBuf};

/// Reads a recording's files by name (relative to its folder).
pub type FileReader = Box<dyn Fn(&str) -> Result<Vec<u8>, String> + Send>;

pub fn reader(dir: &Path) -> FileReader {
    let root = dir.to_path_buf();
    Box::new(move |name: &str| std::fs::read(root.join(name)).map_err(|e| e.to_string()))
}

/// The recording's camera: `camera.json` in the folder or beside it, else a PrimeSense's.
pub fn camera(dir: &Path) -> Result<Intrinsics, SourceError> {
    for p in [
        dir.join("camera.json"),
        dir.join("../camera_primesense.json"),
    ] {
        if let Ok(text) = std::fs::read_to_string(&p) {
            return Intrinsics::from_open3d_json(&text).map_err(|e| SourceError::Listing {
                file: p.display().to_string(),
                why: e.to_string(),
            });
        }
    }
    Ok(Intrinsics::PRIMESENSE)
}

/// The depth frames (`depth/*.png`, in name order).
pub fn frames(dir: &Path) -> Result<Vec<String>, SourceError> {
    let mut names: Vec<String> = std::fs::read_dir(dir.join("depth"))
        .map_err(|e| SourceError::Missing {
            file: format!("{}/depth", dir.display()),
            why: format!("no folder of PNG frames ({e})"),
        })?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".png"))
        .map(|n| format!("depth/{n}"))
        .collect();
    names.sort();
    Ok(names)
}

/// The frames that were taken whole: each with its pose in `trajectory.log` (a frame written
/// without its pose, when a scan stopped between the two, is taken again on resuming).
pub fn posed_frames(dir: &Path) -> Vec<String> {
    let poses = std::fs::read_to_string(dir.join("trajectory.log"))
        .ok()
        .and_then(|t| parse_trajectory(&t).ok())
        .map_or(0, |p| p.len());
    let mut names = frames(dir).unwrap_or_default();
    names.truncate(poses);
    names
}

/// The recording as a frame source: `names` of its frames (all of them when `None`).
pub fn open(dir: &Path, names: Option<Vec<String>>) -> Result<RedwoodSource, SourceError> {
    let names = match names {
        Some(n) => n,
        None => frames(dir)?,
    };
    RedwoodSource::new(reader(dir), names, camera(dir)?)
}

/// A scan going on from the frames already whole in the recording `dir` (`None`, or none
/// there: from the start): those frames come first, then `live(k)`, the source for frames k
/// onwards. Returns the source and k.
pub fn resumed(
    dir: Option<&Path>,
    frames: usize,
    live: impl FnOnce(usize) -> Result<Box<dyn super::sources::FrameSource>, String>,
) -> Result<(Box<dyn super::sources::FrameSource>, usize), String> {
    let taken = dir.map(posed_frames).unwrap_or_default();
    let k = taken.len().min(frames);
    let live = live(k)?;
    match dir {
        Some(dir) if k > 0 => {
            let old = open(dir, Some(taken[..k].to_vec()))
                .map_err(|e| format!("{}: {e}", dir.display()))?;
            Ok((Box::new(super::sources::Chain(Box::new(old), live)), k))
        }
        _ => Ok((live, 0)),
    }
}

/// Writes a scan's frames into a recording folder as they come (each file written whole to a
/// temporary name, then renamed), so a scan that stops keeps what it captured and `redwood:DIR`
/// or a resumed scan reads it back.
pub struct Recorder {
    dir: PathBuf,
    /// Frames seen, and how many of the first were already on disk (a resumed scan's).
    k: usize,
    resumed_from: usize,
    log: String,
}

impl Recorder {
    /// Records into `dir` (made if missing); the first `resumed_from` frames that come are the
    /// ones already there and are kept as they are.
    pub fn new(dir: &Path, resumed_from: usize) -> Result<Recorder, String> {
        std::fs::create_dir_all(dir.join("depth"))
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        let log = if resumed_from > 0 {
            std::fs::read_to_string(dir.join("trajectory.log"))
                .map(|t| {
                    t.lines()
                        .take(5 * resumed_from)
                        .map(|l| format!("{l}\n"))
                        .collect()
                })
                .unwrap_or_default()
        } else {
            String::new()
        };
        Ok(Recorder {
            dir: dir.to_path_buf(),
            k: 0,
            resumed_from,
            log,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Keeps one frame: its PNG, then its pose (a frame is whole once its pose is written). A
    /// frame that cannot be written is said in a sentence (the scan stops there rather than
    /// go on as if it were kept; the frames before it stay whole on disk).
    pub fn keep(&mut self, c: &Captured) -> Result<(), String> {
        let k = self.k;
        self.k += 1;
        if k < self.resumed_from {
            return Ok(());
        }
        let kept = (|| {
            write_whole(
                &self.dir.join(format!("depth/{k:05}.png")),
                &c.frame.to_png(),
            )?;
            if let Some(p) = &c.pose {
                self.log += &trajectory_entry(k, p);
                write_whole(&self.dir.join("trajectory.log"), self.log.as_bytes())?;
            }
            if k == self.resumed_from {
                // The camera, once: it is the same for every frame of a scan.
                write_whole(
                    &self.dir.join("camera.json"),
                    c.frame.intrinsics.to_open3d_json().as_bytes(),
                )?;
            }
            Ok::<(), std::io::Error>(())
        })();
        kept.map_err(|e| {
            format!(
                "frame {} could not be kept in {} ({e}); the scan stopped there: make room or choose another folder, then resume",
                k + 1,
                self.dir.display()
            )
        })
    }
}

/// `data` to a temporary file beside `path`, renamed over it.
fn write_whole(path: &Path, data: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::write(&tmp, data)?;
    std::fs::rename(&tmp, path)
}
