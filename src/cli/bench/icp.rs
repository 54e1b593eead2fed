//! ICP, point to point and point to plane, on the harness's clouds.

use super::{CliError, Ctx, line, read_ply_points, round6, time};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, meta, wanted } = ctx;
    if wanted("icp_p2p") || wanted("icp_p2plane") {
        use hakka_museum::geom::icp::{Icp, IcpParams, Method, Rigid};
        use hakka_museum::job::Job;
        let icp = &meta["icp"];
        let name = |k: &str| icp[k].as_str().unwrap_or_default().to_string();
        let (src, _) = read_ply_points(&dir.join(name("source")))?;
        let (src0, _) = read_ply_points(&dir.join(name("source_unperturbed")))?;
        let (tgt, normals) = read_ply_points(&dir.join(name("target")))?;
        let t = &icp["T_perturb"];
        let m = |r: usize, c: usize| t[r][c].as_f64().unwrap_or(0.0);
        let r_perturb = glam::DMat3::from_cols(
            glam::DVec3::new(m(0, 0), m(1, 0), m(2, 0)),
            glam::DVec3::new(m(0, 1), m(1, 1), m(2, 1)),
            glam::DVec3::new(m(0, 2), m(1, 2), m(2, 2)),
        );
        for (op, method) in [
            ("icp_p2p", Method::PointToPoint),
            ("icp_p2plane", Method::PointToPlane),
        ] {
            if !wanted(op) {
                continue;
            }
            let params = IcpParams {
                method,
                max_distance: 0.1,
                iterations: 50,
            };
            let (times, r) =
                time(|| Icp::new(&src, &tgt, &normals, params).map(|mut job| job.run()));
            let r = r.map_err(|e| CliError::Message(e.to_string()))?;
            let err = Rigid {
                rotation: r.transform.rotation * r_perturb,
                translation: glam::DVec3::ZERO,
            };
            let gt: f64 = src
                .iter()
                .zip(&src0)
                .map(|(&p, &p0)| (r.transform.apply(p) - p0).as_dvec3().length_squared())
                .sum::<f64>()
                / src.len() as f64;
            let summary = json!({
                "fitness": round6(r.fitness), "inlier_rmse_m": round6(r.inlier_rmse),
                "correspondences": r.correspondences,
                "rotation_error_deg": round6(err.angle_deg()), "gt_rmse_m": round6(gt.sqrt()),
            });
            println!(
                "{}",
                line(
                    op,
                    src.len(),
                    "source_points",
                    &times,
                    summary,
                    json!({"max_correspondence_distance_m": 0.1, "max_iteration": 50, "init": "identity",
                           "what": "geom::icp (kd-tree pairs, Horn / linearised point-to-plane), including the kd-tree build"}),
                )
            );
        }
    }
    Ok(())
}
