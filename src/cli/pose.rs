//! `pose BODY --pose NAME --out FILE [--garment G --garment-out FILE]`: an A-pose body (and a
//! garment dressed on it) moved into one of the named poses: the skeleton placed from the body's
//! landmarks, the skin weighted from its segments, the bones blended by dual quaternions (or
//! linear blending, or QLERP).

use super::{CliError, files};
use hakka_museum::body::measure::measure_body;
use hakka_museum::body::pose::{Blend, JOINTS, POSES, Pose, Skeleton, skin};
use hakka_museum::body::segment::segment_body;
use hakka_museum::geom::TriMesh;
use hakka_museum::geom::bvh::SignedBvh;
use hakka_museum::geom::io::{self, Format, ImportOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub body: PathBuf,
    /// a-pose, arms-down, arms-forward, wave or stride.
    #[arg(long, default_value = "arms-down")]
    pub pose: String,
    /// dual-quaternion (dqs), linear (lbs) or qlerp.
    #[arg(long, default_value = "dual-quaternion")]
    pub blend: String,
    /// The posed body (.obj, .ply or .glb, metres).
    #[arg(long)]
    pub out: PathBuf,
    /// A garment dressed on the body (as `dress` writes it), posed with it.
    #[arg(long)]
    pub garment: Option<PathBuf>,
    /// Where the posed garment goes.
    #[arg(long)]
    pub garment_out: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

fn format_of(path: &Path) -> Result<Format, CliError> {
    Format::from_path(&path.to_string_lossy())
        .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))
}

/// How deep (m) a garment vertex must be in the skin to count as pressed in by the skinning.
const PRESSED_IN: f32 = 0.002;

/// The share of `points` more than `PRESSED_IN` under the skin of `body` (`fit::recover`'s
/// definition of under the skin).
fn under_skin(body: &TriMesh, points: &[glam::Vec3]) -> f64 {
    hakka_museum::fit::recover::share_deeper_than(&SignedBvh::new(body), points, PRESSED_IN)
}

/// A body's skeleton and skin weights, and the weights of a garment dressed on it.
pub(super) struct Rigged {
    pub skeleton: Skeleton,
    weights: hakka_museum::body::pose::SkinWeights,
    garment_weights: Option<hakka_museum::body::pose::SkinWeights>,
}

impl Rigged {
    /// Rigs `body` (read from `path`, named in errors) and the garment on it.
    pub fn new(body: &TriMesh, garment: Option<&TriMesh>, path: &Path) -> Result<Rigged, CliError> {
        let m = measure_body(body)
            .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?;
        let parts = segment_body(body, &m);
        let skeleton = Skeleton::fit(body, &m, &parts)
            .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?;
        let weights = skeleton.weights(body, &parts);
        let garment_weights = garment.map(|g| weights.transfer(body, g));
        Ok(Rigged {
            skeleton,
            weights,
            garment_weights,
        })
    }

    /// The body and its garment moved into `pose` by `blend` skinning.
    pub fn pose(
        &self,
        body: &TriMesh,
        garment: Option<&TriMesh>,
        pose: &Pose,
        blend: Blend,
    ) -> (TriMesh, Option<TriMesh>) {
        let motions = pose.motions(&self.skeleton);
        let mut posed = body.clone();
        posed.positions = skin(&body.positions, &self.weights, &motions, blend);
        posed.normals = None;
        let posed_garment = garment.zip(self.garment_weights.as_ref()).map(|(g, w)| {
            let mut out = g.clone();
            out.positions = skin(&g.positions, w, &motions, blend);
            out.normals = None;
            out
        });
        (posed, posed_garment)
    }
}

pub fn run(a: Args) -> Result<(), CliError> {
    let pose = Pose::named(&a.pose).map_err(|e| CliError::Message(e.to_string()))?;
    let blend = Blend::parse(&a.blend).ok_or_else(|| {
        CliError::Message(format!(
            "--blend {}: say dual-quaternion (dqs), linear (lbs) or qlerp",
            a.blend
        ))
    })?;
    if a.garment.is_some() != a.garment_out.is_some() {
        return Err(CliError::Message(
            "--garment and --garment-out go together: the garment to pose and where to write it"
                .into(),
        ));
    }
    // Refuse a bad output name before any work.
    let body_format = format_of(&a.out)?;
    let garment_format = a.garment_out.as_deref().map(format_of).transpose()?;
    let (body, _) = files::load_mesh(&a.body, &ImportOptions::default())?;
    let garment = match &a.garment {
        Some(p) => Some(files::load_mesh(p, &ImportOptions::default())?.0),
        None => None,
    };
    let t0 = Instant::now();
    let rig = Rigged::new(&body, garment.as_ref(), &a.body)?;
    let rig_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let (posed, mut posed_garment) = rig.pose(&body, garment.as_ref(), &pose, blend);
    let skeleton = rig.skeleton;
    // What the skinning left under the skin (a sleeve's underside pressed into the side by a
    // lowered arm) is pushed clear again, as the dressing does.
    let under_skinned = posed_garment
        .as_ref()
        .map(|g| under_skin(&posed, &g.positions));
    let cleared = posed_garment
        .as_mut()
        .map(|g| hakka_museum::fit::recover::clear_of_skin(&posed, g, &Default::default()));
    let skin_ms = t1.elapsed().as_secs_f64() * 1e3;
    files::write_atomic(
        &a.out,
        &io::export(&posed, body_format, [0.7, 0.66, 0.58, 1.0]),
    )?;
    if let (Some(out), Some(g), Some(fmt)) = (&a.garment_out, &posed_garment, garment_format) {
        files::write_atomic(out, &io::export(g, fmt, [0.12, 0.23, 0.42, 1.0]))?;
    }
    let volume_change = (posed.signed_volume() - body.signed_volume()) / body.signed_volume();
    let garment_report = garment.as_ref().zip(posed_garment.as_ref()).map(|(g, pg)| {
        serde_json::json!({
            "vertices": g.positions.len(),
            "under_skin_before": under_skin(&body, &g.positions),
            "under_skin_skinned": under_skinned,
            "under_skin_after": under_skin(&posed, &pg.positions),
            "too_close_before_clearing": cleared.map(|c| c.0),
            "too_close_after_clearing": cleared.map(|c| c.1),
        })
    });
    if a.json {
        let joints: serde_json::Map<String, serde_json::Value> = JOINTS
            .iter()
            .zip(&skeleton.joints)
            .map(|(n, p)| (n.to_string(), serde_json::json!(p.to_array())))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "pose": a.pose, "blend": blend.name(), "joints": joints,
                "volume_change": volume_change, "garment": garment_report,
                "timings_ms": {"rig": rig_ms, "skin": skin_ms},
            }))
            .expect("plain JSON")
        );
    } else {
        let what = POSES
            .iter()
            .find(|p| p.0.name() == a.pose)
            .map_or("", |p| p.2);
        println!(
            "{} posed \"{}\" ({what}) by {} blending in {:.0} ms: volume {:+.2} %",
            a.body.display(),
            a.pose,
            blend.name(),
            rig_ms + skin_ms,
            volume_change * 100.0
        );
        if let Some(g) = &garment_report {
            println!(
                "  garment: {:.1} % of its vertices under the skin when moved, {:.1} % once pushed clear ({:.1} % before posing)",
                g["under_skin_skinned"].as_f64().unwrap_or(0.0) * 100.0,
                g["under_skin_after"].as_f64().unwrap_or(0.0) * 100.0,
                g["under_skin_before"].as_f64().unwrap_or(0.0) * 100.0
            );
        }
    }
    Ok(())
}
