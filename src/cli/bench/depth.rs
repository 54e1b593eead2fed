//! Depth frames: the bilateral filter, back-projection and TSDF fusion.

use super::{CliError, Ctx, line, pose_of, round6, time};
use serde_json::Value;
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, wanted, .. } = ctx;
    let depth_ops = [
        "bilateral",
        "depth_to_pointcloud",
        "tsdf_integrate",
        "tsdf_extract",
        "tsdf",
    ];
    if depth_ops.iter().any(|op| wanted(op)) {
        use hakka_museum::scan::depth::{DepthFrame, Intrinsics};
        let cam_path = dir.join("depth/cameras.json");
        let cams: Value =
            serde_json::from_slice(&std::fs::read(&cam_path).map_err(|source| CliError::Io {
                path: cam_path.clone(),
                source,
            })?)
            .map_err(|e| CliError::Message(format!("{}: not JSON ({e})", cam_path.display())))?;
        let g = |k: &str| cams[k].as_f64().unwrap_or(0.0);
        let k = Intrinsics {
            width: g("width") as u32,
            height: g("height") as u32,
            fx: g("fx"),
            fy: g("fy"),
            cx: g("cx"),
            cy: g("cy"),
        };
        let png = dir.join("depth/depth_000.png");
        let bytes = std::fs::read(&png).map_err(|source| CliError::Io {
            path: png.clone(),
            source,
        })?;
        let frame = DepthFrame::from_png(&bytes, g("depth_scale"), k)
            .map_err(|e| CliError::Message(format!("{}: {e}", png.display())))?;
        let n = (k.width * k.height) as usize;
        if wanted("bilateral") {
            use hakka_museum::scan::filter::{Bilateral, bilateral};
            let p = Bilateral::default();
            let (times, out) = time(|| bilateral(&frame, &p));
            let changes: Vec<f64> = frame
                .depth
                .iter()
                .zip(&out)
                .filter(|(d, _)| **d != 0)
                .map(|(&d, &f)| (d as f64 - f as f64).abs())
                .collect();
            let valid = changes.len();
            let mean_mm: f64 = out
                .iter()
                .filter(|&&f| f != 0.0)
                .map(|&f| f as f64)
                .sum::<f64>()
                / valid.max(1) as f64;
            let summary = json!({"valid_pixels": valid,
                "mean_abs_change_mm": round6(changes.iter().sum::<f64>() / valid.max(1) as f64),
                "max_abs_change_mm": round6(changes.iter().copied().fold(0.0, f64::max)),
                "mean_mm": round6(mean_mm)});
            println!(
                "{}",
                line(
                    "bilateral",
                    n,
                    "pixels",
                    &times,
                    summary,
                    json!({"frame": "depth/depth_000.png", "radius_px": 4, "sigma_space_px": 4.0, "sigma_depth_mm": 4.0,
                       "what": "scan::filter::bilateral: a disc of radius 4 (d = 9), zeros lend no weight and stay zero"})
                )
            );
        }
        if wanted("depth_to_pointcloud") {
            let pose = pose_of(&cams["frames"][0]["T_world_camera"]);
            let (times, pts) = time(|| frame.to_points(&pose, 3.0));
            let c = pts.iter().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / pts.len().max(1) as f64;
            let summary =
                json!({"points": pts.len(), "centroid_m": [round6(c.x), round6(c.y), round6(c.z)]});
            println!(
                "{}",
                line(
                    "depth_to_pointcloud",
                    n,
                    "pixels",
                    &times,
                    summary,
                    json!({"frame": "depth/depth_000.png", "depth_scale": 1000.0, "depth_trunc_m": 3.0,
                       "what": "scan::depth::DepthFrame::to_points with frame 0's T_world_camera"})
                )
            );
        }
        if wanted("tsdf_integrate") || wanted("tsdf_extract") || wanted("tsdf") {
            tsdf_ops(dir, *wanted, &cams, k)?;
        }
    }
    Ok(())
}

/// TSDF fusion of the harness's frames: integrating, extracting, and both.
fn tsdf_ops(
    dir: &std::path::Path,
    wanted: &dyn Fn(&str) -> bool,
    cams: &Value,
    k: hakka_museum::scan::depth::Intrinsics,
) -> Result<(), CliError> {
    use hakka_museum::scan::depth::DepthFrame;
    let g = |k: &str| cams[k].as_f64().unwrap_or(0.0);
    use hakka_museum::scan::tsdf::{DepthMetres, Tsdf, TsdfParams};
    let mut frames = Vec::new();
    for f in cams["frames"].as_array().into_iter().flatten() {
        let png = dir.join(f["file"].as_str().unwrap_or_default());
        let bytes = std::fs::read(&png).map_err(|source| CliError::Io {
            path: png.clone(),
            source,
        })?;
        let frame = DepthFrame::from_png(&bytes, g("depth_scale"), k)
            .map_err(|e| CliError::Message(format!("{}: {e}", png.display())))?;
        let pose = pose_of(&f["T_world_camera"]);
        frames.push((frame, pose));
    }
    let params = TsdfParams {
        voxel: 0.005,
        trunc: 0.02,
        depth_trunc: 3.0,
        max_weight: f32::MAX,
    };
    let integrate = || {
        let mut v = Tsdf::new(params);
        let mut buf = Vec::new();
        for (frame, pose) in &frames {
            v.integrate(&DepthMetres::of(frame, &mut buf), pose);
        }
        v
    };
    let summary = |m: &hakka_museum::geom::TriMesh| {
        let b = m.bounding_box();
        json!({"triangles": m.triangle_count(), "vertices": m.vertex_count(),
               "bbox_min": [round6(b.min.x as f64), round6(b.min.y as f64), round6(b.min.z as f64)],
               "bbox_max": [round6(b.max.x as f64), round6(b.max.y as f64), round6(b.max.z as f64)]})
    };
    let tparams = json!({"frames": frames.len(), "voxel_m": 0.005, "sdf_trunc_m": 0.02,
        "depth_trunc_m": 3.0, "block_resolution": hakka_museum::scan::tsdf::BLOCK,
        "extract": "marching cubes over voxels seen at least once",
        "what": "scan::tsdf (blocks allocated around each frame's points, running average, weight 1 per frame)"});
    let volume = integrate();
    let mesh = volume.extract(0.5);
    for (op, which) in [("tsdf_integrate", 0), ("tsdf_extract", 1), ("tsdf", 2)] {
        if !wanted(op) {
            continue;
        }
        let times = match which {
            0 => time(integrate).0,
            1 => time(|| volume.extract(0.5)).0,
            _ => time(|| integrate().extract(0.5)).0,
        };
        println!(
            "{}",
            line(
                op,
                frames.len(),
                "frames",
                &times,
                summary(&mesh),
                tparams.clone()
            )
        );
    }
    Ok(())
}
