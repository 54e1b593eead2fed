//! `hakka-museum scan`: frames from the simulated rig or a recording, fused into a mesh.

use super::{CliError, files};
use hakka_museum::geom::io::{self, Format, ImportOptions};
use hakka_museum::scan::pipeline::{ScanJob, ScanParams};
use hakka_museum::scan::recording;
use hakka_museum::scan::sim::{SimParams, SimRig, stand_on_table};
use hakka_museum::scan::sources::{FrameSource, SourceError, TumSource};
use std::path::PathBuf;

/// Scan: frames from the simulated turntable (sim:MESH) or a recording (tum:DIR, redwood:DIR)
/// filtered, segmented, fused and meshed.
#[derive(clap::Args, Debug)]
pub struct ScanArgs {
    /// sim:MESH, tum:DIR (depth.txt, poses from groundtruth.txt when there is one) or redwood:DIR (depth/*.png, trajectory.log).
    #[arg(long)]
    pub source: String,
    /// Frames in one turn of the simulated table (default 36), or at most N of a recording.
    #[arg(long)]
    pub frames: Option<usize>,
    /// No filtering or segmentation: plain back-projection of every pixel.
    #[arg(long)]
    pub raw: bool,
    /// Refine each frame's pose by ICP against the model so far.
    #[arg(long)]
    pub register: bool,
    /// Drive the turntable through the grbl controller on this serial port (with sim:, the
    /// simulated camera follows the angle the controller reports).
    #[arg(long)]
    pub rig: Option<String>,
    /// Keep every frame in DIR as it comes (Redwood layout: redwood:DIR reads it back).
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Continue the scan recorded in --record DIR: its frames are fused again and the table
    /// goes on from the next angle.
    #[arg(long)]
    pub resume: bool,
    /// The point cloud (PLY): the coarse cloud, or with --raw every back-projected pixel.
    #[arg(long)]
    pub cloud: Option<PathBuf>,
    /// The fused mesh (GLB, OBJ or PLY, metres).
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
}

/// At most `n` frames of a source.
struct Limit(Box<dyn FrameSource>, usize);
impl FrameSource for Limit {
    fn next_frame(
        &mut self,
    ) -> Option<
        Result<hakka_museum::scan::sources::Captured, hakka_museum::scan::sources::SourceError>,
    > {
        if self.1 == 0 {
            return None;
        }
        self.1 -= 1;
        self.0.next_frame()
    }
    fn remaining(&self) -> Option<usize> {
        self.0.remaining().map(|r| r.min(self.1))
    }
}

/// The turntable on `port`, driven a step before each frame.
#[cfg(feature = "rig")]
fn driven(
    port: &str,
    camera: SimRig,
    frames: usize,
    from: usize,
) -> Result<Box<dyn FrameSource>, CliError> {
    hakka_museum::scan::turntable::open_driven(port, camera, frames, from)
        .map(|d| Box::new(d) as Box<dyn FrameSource>)
        .map_err(|e| CliError::Message(format!("--rig {port}: {e}")))
}

#[cfg(not(feature = "rig"))]
fn driven(_: &str, _: SimRig, _: usize, _: usize) -> Result<Box<dyn FrameSource>, CliError> {
    Err(CliError::Message(
        "--rig: this build has no serial port support; build with --features rig".into(),
    ))
}

pub fn run(a: ScanArgs) -> Result<(), CliError> {
    let (kind, path) = a.source.split_once(':').ok_or_else(|| {
        CliError::Message(format!(
            "--source {}: say where frames come from: sim:MESH, tum:DIR or redwood:DIR",
            a.source
        ))
    })?;
    let path = PathBuf::from(path);
    let mut params = ScanParams {
        register: a.register,
        ..Default::default()
    };
    if a.raw {
        params.filter = None;
        params.segment = None;
        params.every_point = true;
    }
    let mut resumed_from = 0usize;
    let mut table_shift: Option<glam::Vec3> = None;
    let source: Box<dyn FrameSource> = match kind {
        "sim" => {
            let (read, _) = files::load_mesh(&path, &ImportOptions::default())?;
            let mesh = stand_on_table(&read);
            // The turntable centres the mesh on its axis and stands it on its top; the scan
            // is moved back by as much, so it lies where the mesh lay in its own file.
            table_shift = Some(hakka_museum::scan::sim::table_shift(&read));
            let mut sp = SimParams::aimed_at(&mesh);
            sp.frames = a.frames.unwrap_or(36).max(1);
            let camera = SimRig::new(&mesh, sp);
            // A resumed scan re-reads what is on disk and goes on from the next angle.
            let from = match (&a.record, a.resume) {
                (Some(dir), true) => Some(dir.as_path()),
                (None, true) => {
                    return Err(CliError::Message(
                        "--resume continues the scan recorded in --record DIR; give that folder"
                            .into(),
                    ));
                }
                _ => None,
            };
            let (source, k) = recording::resumed(from, sp.frames, |k| match &a.rig {
                Some(port) => driven(port, camera, sp.frames, k).map_err(|e| e.to_string()),
                None => Ok(Box::new(camera.starting_at(k))),
            })
            .map_err(CliError::Message)?;
            resumed_from = k;
            source
        }
        "redwood" | "tum" if a.rig.is_some() => {
            return Err(CliError::Message(
                "--rig drives the table for a live scan; a recording has already been taken (use sim:MESH to try the rig without a camera)".into(),
            ));
        }
        "redwood" | "tum" => {
            let in_words = |e: SourceError| CliError::Message(format!("{}: {e}", path.display()));
            // Recordings have no table to cut away.
            if let Some(s) = params.segment.as_mut() {
                s.above_table = None;
            }
            let src: Box<dyn FrameSource> = if kind == "tum" {
                let k = recording::camera(&path).map_err(in_words)?;
                Box::new(TumSource::new(recording::reader(&path), k).map_err(in_words)?)
            } else {
                Box::new(recording::open(&path, None).map_err(in_words)?)
            };
            match a.frames {
                Some(n) => Box::new(Limit(src, n)),
                None => src,
            }
        }
        other => {
            return Err(CliError::Message(format!(
                "--source {other}:…: the sources are sim:MESH, tum:DIR and redwood:DIR"
            )));
        }
    };
    let mut job = ScanJob::new(source, params);
    // A live scan keeps its frames even when not asked to: a table that stops answering must
    // not cost the frames taken (they resume from there).
    let record = a.record.clone().or_else(|| {
        a.rig.as_ref().map(|_| {
            let dir = a.out.with_extension("frames");
            eprintln!(
                "frames are kept in {} as they come (--record DIR to choose the folder)",
                dir.display()
            );
            dir
        })
    });
    if let Some(dir) = &record {
        // Every frame goes to disk as it comes, in the Redwood layout (`redwood:DIR` reads it
        // back), so a scan that stops keeps what it captured.
        let mut rec = recording::Recorder::new(dir, resumed_from).map_err(CliError::Message)?;
        job.on_frame = Some(Box::new(move |c| rec.keep(c)));
    }
    let result = super::run_with_bar(&mut job);
    let r = result.map_err(|e| {
        CliError::Message(match record.as_ref().filter(|_| a.rig.is_some()) {
            Some(dir) => format!(
                "{}: {e} The frames taken so far are in {}; `--record {} --resume` goes on from there.",
                a.source,
                dir.display(),
                dir.display()
            ),
            None => format!("{}: {e}", a.source),
        })
    })?;
    let mut r = r;
    if let Some(shift) = table_shift {
        for p in r.mesh.positions.iter_mut().chain(r.cloud.iter_mut()) {
            *p -= shift;
        }
    }
    if let Some(c) = &a.cloud {
        let cloud = hakka_museum::geom::TriMesh::new(r.cloud.clone(), Vec::new());
        files::write_atomic(c, &io::write_ply(&cloud))?;
    }
    let fmt = Format::from_path(&a.out.to_string_lossy())
        .map_err(|e| CliError::Message(e.to_string()))?;
    files::write_atomic(&a.out, &io::export(&r.mesh, fmt, [0.75, 0.72, 0.66, 1.0]))?;
    if a.json {
        let mut json = serde_json::to_value(&r).expect("plain data serialises");
        json["placement"] = match table_shift {
            Some(shift) => serde_json::json!({
                "frame": "mesh",
                "note": "the scan is written in the frame of the mesh as read; the turntable stood it centred on its axis, moved by table_shift_m",
                "table_shift_m": shift.to_array(),
            }),
            None => {
                serde_json::json!({"frame": "camera", "note": "the recording's own frame (its first camera, or its ground truth)"})
            }
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("plain data serialises")
        );
    } else {
        eprintln!(
            "{}: {} frames fused into {} triangles ({}), coarse cloud of {} points",
            a.out.display(),
            r.frames.len(),
            r.triangles,
            r.surface_in_words(),
            r.cloud.len()
        );
    }
    Ok(())
}
