//! Laplacian and Taubin smoothing of the noisy body.

use super::{CliError, Ctx, line, raw_obj, round6, time};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, wanted, .. } = ctx;
    if wanted("smooth_laplacian") || wanted("smooth_taubin") {
        use hakka_museum::geom::laplacian::Weights;
        use hakka_museum::geom::smooth::{SmoothParams, smooth};
        let mesh = raw_obj(&dir.join("garment_20k.obj"))?;
        for (op, taubin) in [("smooth_laplacian", false), ("smooth_taubin", true)] {
            if !wanted(op) {
                continue;
            }
            // Open3D's weights (inverse distance) and trimesh's (uniform), every vertex free.
            for (weights, like) in [
                (Weights::InverseDistance, "open3d"),
                (Weights::Uniform, "trimesh"),
            ] {
                let params = if taubin {
                    SmoothParams::taubin(weights, 10)
                } else {
                    SmoothParams::laplacian(weights, 10)
                };
                let (times, out) = time(|| smooth(&mesh, &params, &[]));
                let d: Vec<f64> = out
                    .iter()
                    .zip(&mesh.positions)
                    .map(|(a, b)| (*a - *b).length() as f64)
                    .collect();
                let summary = json!({
                    "mean_disp_m": round6(d.iter().sum::<f64>() / d.len().max(1) as f64),
                    "max_disp_m": round6(d.iter().copied().fold(0.0, f64::max)),
                });
                println!(
                    "{}",
                    line(
                        op,
                        mesh.positions.len(),
                        "vertices",
                        &times,
                        summary,
                        json!({"iterations": 10, "lambda": params.lambda, "mu": params.mu,
                               "weights": weights, "weights_as": like,
                               "what": "geom::smooth (weights from the current positions each pass, boundary vertices free)"}),
                    )
                );
            }
        }
    }
    Ok(())
}
