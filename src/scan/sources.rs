//! Where depth frames come from, behind one trait: recorded datasets in the TUM RGB-D layout
//! (`depth.txt` listing 16-bit PNGs at 5000 per metre) and the Redwood layout (`depth/*.png` in
//! millimetres with a `trajectory.log` of camera poses). Readers work on bytes handed to them by
//! a file-access closure, so the core never touches the file system.

use super::depth::{DepthError, DepthFrame, Intrinsics};
use glam::DMat4;

#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    #[error("{file}: {why}")]
    Listing { file: String, why: String },
    #[error("{file} could not be read: {why}")]
    Missing { file: String, why: String },
    /// The live rig failed; the text is the driver's advice (one sentence).
    #[error("{0}")]
    Rig(String),
    #[error("{file}: {source}")]
    Frame {
        file: String,
        #[source]
        source: DepthError,
    },
}

/// A frame and, when the source knows it, the camera's pose (camera to world).
pub struct Captured {
    pub frame: DepthFrame,
    pub pose: Option<DMat4>,
    pub name: String,
}

pub trait FrameSource: Send {
    /// The next frame, `None` at the end.
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>>;
    /// Frames still to come, if known.
    fn remaining(&self) -> Option<usize>;
}

/// One source after another (a resumed scan: the recorded frames, then the live ones).
pub struct Chain(pub Box<dyn FrameSource>, pub Box<dyn FrameSource>);

impl FrameSource for Chain {
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>> {
        self.0.next_frame().or_else(|| self.1.next_frame())
    }
    fn remaining(&self) -> Option<usize> {
        Some(self.0.remaining()? + self.1.remaining()?)
    }
}

type Reader = Box<dyn Fn(&str) -> Result<Vec<u8>, String> + Send>;

/// TUM RGB-D: `depth.txt` lines `timestamp filename`, `#` comments; depth 5000 per metre. The
/// camera's poses, when the sequence has them, come from `groundtruth.txt` (lines `timestamp tx
/// ty tz qx qy qz qw`, the camera's optical centre in the world), each depth frame taking the
/// pose nearest in time within [`TUM_MAX_DIFFERENCE`] (as the benchmark's `associate.py`).
pub struct TumSource {
    entries: Vec<(f64, String)>,
    /// (timestamp, camera to world), in time order; empty without `groundtruth.txt`.
    poses: Vec<(f64, DMat4)>,
    next: usize,
    read: Reader,
    intrinsics: Intrinsics,
}

/// How far (s) a groundtruth pose may be from a depth frame's time to be its pose.
pub const TUM_MAX_DIFFERENCE: f64 = 0.02;

/// Parses a TUM `groundtruth.txt` into (timestamp, camera to world), sorted by time.
pub fn parse_tum_groundtruth(text: &str) -> Result<Vec<(f64, DMat4)>, String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {} is not eight numbers", n + 1))?;
        let [t, tx, ty, tz, qx, qy, qz, qw] = v[..] else {
            return Err(format!(
                "line {} has {} numbers; a pose is 'timestamp tx ty tz qx qy qz qw'",
                n + 1,
                v.len()
            ));
        };
        let q = glam::DQuat::from_xyzw(qx, qy, qz, qw);
        let len = q.length();
        if !v.iter().all(|x| x.is_finite()) || !(0.5..=2.0).contains(&len) {
            return Err(format!(
                "line {}: the rotation is not a unit quaternion (length {len:.3})",
                n + 1
            ));
        }
        out.push((
            t,
            DMat4::from_rotation_translation(q / len, glam::DVec3::new(tx, ty, tz)),
        ));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

impl TumSource {
    pub fn new(read: Reader, intrinsics: Intrinsics) -> Result<TumSource, SourceError> {
        let listing = read("depth.txt").map_err(|why| SourceError::Missing {
            file: "depth.txt".into(),
            why,
        })?;
        let text = String::from_utf8_lossy(&listing);
        let mut entries = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut it = line.split_whitespace();
            let (Some(t), Some(f)) = (it.next(), it.next()) else {
                return Err(SourceError::Listing {
                    file: "depth.txt".into(),
                    why: format!("line {} is not 'timestamp filename'", n + 1),
                });
            };
            let t: f64 = t.parse().map_err(|_| SourceError::Listing {
                file: "depth.txt".into(),
                why: format!("line {}: '{t}' is not a timestamp", n + 1),
            })?;
            entries.push((t, f.to_string()));
        }
        // Poses are optional (a single frame needs none); a file that is there must be sound.
        let poses = match read("groundtruth.txt") {
            Ok(bytes) => {
                parse_tum_groundtruth(&String::from_utf8_lossy(&bytes)).map_err(|why| {
                    SourceError::Listing {
                        file: "groundtruth.txt".into(),
                        why,
                    }
                })?
            }
            Err(_) => Vec::new(),
        };
        Ok(TumSource {
            entries,
            poses,
            next: 0,
            read,
            intrinsics,
        })
    }

    /// The groundtruth pose nearest in time to `t`, within [`TUM_MAX_DIFFERENCE`].
    fn pose_at(&self, t: f64) -> Option<DMat4> {
        let i = self.poses.partition_point(|p| p.0 < t);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| self.poses.get(j))
            .map(|p| ((p.0 - t).abs(), p.1))
            .filter(|p| p.0 <= TUM_MAX_DIFFERENCE)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|p| p.1)
    }
}

impl FrameSource for TumSource {
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>> {
        let (t, file) = self.entries.get(self.next)?.clone();
        self.next += 1;
        Some((|| {
            let bytes = (self.read)(&file).map_err(|why| SourceError::Missing {
                file: file.clone(),
                why,
            })?;
            let mut frame =
                DepthFrame::from_png(&bytes, 5000.0, self.intrinsics).map_err(|source| {
                    SourceError::Frame {
                        file: file.clone(),
                        source,
                    }
                })?;
            frame.timestamp = t;
            let pose = if self.poses.is_empty() {
                None
            } else {
                Some(self.pose_at(t).ok_or_else(|| SourceError::Listing {
                    file: "groundtruth.txt".into(),
                    why: format!(
                        "no pose within {TUM_MAX_DIFFERENCE} s of frame {file} (time {t:.6}); the groundtruth does not cover the sequence"
                    ),
                })?)
            };
            Ok(Captured {
                frame,
                pose,
                name: file,
            })
        })())
    }
    fn remaining(&self) -> Option<usize> {
        Some(self.entries.len() - self.next)
    }
}

/// Redwood: `depth/NNNNN.png` in millimetres, poses in `trajectory.log` (a `i j n` line, then the
/// 4×4 camera-to-world matrix, per frame).
pub struct RedwoodSource {
    files: Vec<String>,
    poses: Vec<DMat4>,
    next: usize,
    read: Reader,
    intrinsics: Intrinsics,
}

/// Parses a Redwood/Open3D `trajectory.log`.
pub fn parse_trajectory(text: &str) -> Result<Vec<DMat4>, String> {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if !lines.len().is_multiple_of(5) {
        return Err(format!(
            "{} lines: a pose takes 5 (a header and 4 rows)",
            lines.len()
        ));
    }
    lines
        .chunks(5)
        .enumerate()
        .map(|(k, c)| {
            let mut m = [[0.0f64; 4]; 4];
            for (r, row) in c[1..].iter().enumerate() {
                let v: Vec<f64> = row
                    .split_whitespace()
                    .map(|x| x.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("pose {k}, row {r}: not numbers"))?;
                if v.len() != 4 {
                    return Err(format!("pose {k}, row {r}: {} numbers, not 4", v.len()));
                }
                m[r].copy_from_slice(&v);
            }
            Ok(DMat4::from_cols_array_2d(&m).transpose())
        })
        .collect()
}

/// One pose as a `trajectory.log` entry (frame `k`), the layout [`parse_trajectory`] reads.
pub fn trajectory_entry(k: usize, pose: &DMat4) -> String {
    let m = pose.transpose().to_cols_array_2d();
    let mut s = format!("{k} {k} {}\n", k + 1);
    for row in m {
        s += &format!("{:.9} {:.9} {:.9} {:.9}\n", row[0], row[1], row[2], row[3]);
    }
    s
}

impl RedwoodSource {
    /// `files` are the depth images in order (as the folder lists them).
    pub fn new(
        read: Reader,
        files: Vec<String>,
        intrinsics: Intrinsics,
    ) -> Result<RedwoodSource, SourceError> {
        let poses = match read("trajectory.log") {
            Ok(bytes) => parse_trajectory(&String::from_utf8_lossy(&bytes)).map_err(|why| {
                SourceError::Listing {
                    file: "trajectory.log".into(),
                    why,
                }
            })?,
            Err(_) => Vec::new(),
        };
        Ok(RedwoodSource {
            files,
            poses,
            next: 0,
            read,
            intrinsics,
        })
    }
}

impl FrameSource for RedwoodSource {
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>> {
        let file = self.files.get(self.next)?.clone();
        let k = self.next;
        self.next += 1;
        Some((|| {
            let bytes = (self.read)(&file).map_err(|why| SourceError::Missing {
                file: file.clone(),
                why,
            })?;
            let frame =
                DepthFrame::from_png(&bytes, 1000.0, self.intrinsics).map_err(|source| {
                    SourceError::Frame {
                        file: file.clone(),
                        source,
                    }
                })?;
            Ok(Captured {
                frame,
                pose: self.poses.get(k).copied(),
                name: file,
            })
        })())
    }
    fn remaining(&self) -> Option<usize> {
        Some(self.files.len() - self.next)
    }
}
