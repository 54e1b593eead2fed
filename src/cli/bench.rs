//! `bench INPUT_DIR`: our side of the peer benchmark (`bench/peers/`), printing `peerbench.v1` JSON lines
//! (`"peer": "ours"`) for the same ops on the same inputs: inputs parsed once, one untimed
//! warm-up, the median of five timed runs.

use super::{CliError, files};
use hakka_museum::geom::io::ImportOptions;
use hakka_museum::geom::slice::{horizontal_segments, slice_horizontal};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

const WARMUP: usize = 1;
const REPEATS: usize = 5;

/// Times `f` (warm-up, then `REPEATS` runs) and returns the times and the last result.
fn time<T>(mut f: impl FnMut() -> T) -> (Vec<f64>, T) {
    for _ in 0..WARMUP {
        std::hint::black_box(f());
    }
    let mut times = Vec::with_capacity(REPEATS);
    let mut last = None;
    for _ in 0..REPEATS {
        let t = Instant::now();
        let r = f();
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (times, last.expect("at least one repeat"))
}

fn line(op: &str, n_in: usize, unit: &str, times: &[f64], summary: Value, params: Value) -> String {
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    json!({
        "op": op, "peer": "ours", "n_in": n_in, "median_s": sorted[sorted.len() / 2],
        "result_summary": summary, "schema": "peerbench.v1", "n_in_unit": unit, "times_s": times,
        "min_s": sorted[0], "repeats": REPEATS, "warmup": WARMUP, "params": params,
        "peer_version": env!("CARGO_PKG_VERSION"), "threads": hakka_museum::par::threads(),
    })
    .to_string()
}

fn round6(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let m = 10f64.powi(5 - x.abs().log10().floor() as i32);
    (x * m).round() / m
}

#[derive(clap::Args, Debug)]
pub struct Args {
    pub input_dir: PathBuf,
    /// Comma-separated ops (default: all we implement: slice, slice_segments).
    #[arg(long)]
    pub only: Option<String>,
}

pub fn run(dir: &Path, only: Option<&str>) -> Result<(), CliError> {
    let wanted = |op: &str| only.is_none_or(|o| o.split(',').any(|w| w.trim() == op));
    let meta_path = dir.join("meta.json");
    let meta: Value =
        serde_json::from_slice(&std::fs::read(&meta_path).map_err(|source| CliError::Io {
            path: meta_path.clone(),
            source,
        })?)
        .map_err(|e| CliError::Message(format!("{}: not JSON ({e})", meta_path.display())))?;
    if wanted("slice") || wanted("slice_segments") {
        let (mesh, _) = files::load_mesh(&dir.join("body_100k.obj"), &ImportOptions::default())?;
        let heights: Vec<f32> = meta["slice"]["heights_y"]
            .as_array()
            .ok_or_else(|| CliError::Message("meta.json has no slice.heights_y".into()))?
            .iter()
            .filter_map(|v| v.as_f64().map(|x| x as f32))
            .collect();
        let params = |what: &str| json!({"mesh": "body_100k.obj", "planes": heights.len(), "plane_normal": [0.0, 1.0, 0.0], "heights": "meta.json slice.heights_y", "what": what});
        if wanted("slice") {
            let (times, loops) =
                time(|| slice_horizontal(&mesh.positions, &mesh.triangles, &heights));
            let all: Vec<_> = loops.iter().flatten().collect();
            let perims: Vec<f64> = all.iter().map(|l| l.perimeter()).collect();
            let summary = json!({
                "planes_with_section": loops.iter().filter(|l| !l.is_empty()).count(),
                "loops": all.iter().filter(|l| l.closed).count(),
                "open_loops": all.iter().filter(|l| !l.closed).count(),
                "max_perimeter_m": round6(perims.iter().copied().fold(0.0, f64::max)),
                "total_perimeter_m": round6(perims.iter().sum()),
            });
            println!(
                "{}",
                line(
                    "slice",
                    mesh.triangles.len(),
                    "triangles",
                    &times,
                    summary,
                    params(
                        "geom::slice::slice_horizontal: one pass over the triangles, segments chained by shared edge into loops; perimeter = closed polygon length"
                    )
                )
            );
        }
        if wanted("slice_segments") {
            let (times, segs) =
                time(|| horizontal_segments(&mesh.positions, &mesh.triangles, &heights));
            let d: Vec<f32> = mesh.positions.iter().map(|p| p.y).collect();
            let point = |h: f32, e: (u32, u32)| {
                let (da, db) = (d[e.0 as usize] - h, d[e.1 as usize] - h);
                let t = da / (da - db);
                mesh.positions[e.0 as usize].lerp(mesh.positions[e.1 as usize], t)
            };
            let total: f64 = segs
                .iter()
                .zip(&heights)
                .flat_map(|(s, &h)| {
                    s.iter()
                        .map(move |&(a, b)| (point(h, a) - point(h, b)).as_dvec3().length())
                })
                .sum();
            let summary = json!({"segments": segs.iter().map(Vec::len).sum::<usize>(), "total_length_m": round6(total)});
            println!(
                "{}",
                line(
                    "slice_segments",
                    mesh.triangles.len(),
                    "triangles",
                    &times,
                    summary,
                    params(
                        "geom::slice::horizontal_segments: the raw triangle/plane segments, no chaining"
                    )
                )
            );
        }
    }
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
    let distance_ops = [
        "sdf_bvh_build",
        "closest_point",
        "signed_distance",
        "closest_point_subset",
        "signed_distance_subset",
    ];
    if distance_ops.iter().any(|op| wanted(op)) {
        use hakka_museum::geom::bvh::Bvh;
        let (body, _) = files::load_mesh(&dir.join("body_20k.obj"), &ImportOptions::default())?;
        let stride = meta["signed_distance"]["subset_stride"]
            .as_u64()
            .unwrap_or(5) as usize;
        // Queries in the file's vertex order (the subset is every `stride`-th `v` line; our
        // importer may order vertices differently).
        let text = std::fs::read_to_string(dir.join("garment_20k.obj")).map_err(|source| {
            CliError::Io {
                path: dir.join("garment_20k.obj"),
                source,
            }
        })?;
        let all: Vec<glam::Vec3> = text
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .filter_map(|l| {
                let v: Vec<f32> = l
                    .split_whitespace()
                    .filter_map(|x| x.parse().ok())
                    .collect();
                (v.len() >= 3).then(|| glam::Vec3::new(v[0], v[1], v[2]))
            })
            .collect();
        let subset: Vec<glam::Vec3> = all.iter().step_by(stride).copied().collect();
        let stats = |d: &[f32]| {
            let mut s: Vec<f64> = d.iter().map(|&x| x as f64).collect();
            s.sort_by(f64::total_cmp);
            let n = s.len();
            let median = if n % 2 == 1 {
                s[n / 2]
            } else {
                0.5 * (s[n / 2 - 1] + s[n / 2])
            };
            json!({"inside_count": s.iter().filter(|&&x| x < 0.0).count(), "min_m": round6(s[0]),
                   "median_m": round6(median), "max_m": round6(s[n - 1]),
                   "mean_m": round6(s.iter().sum::<f64>() / n as f64)})
        };
        let what = json!({"mesh": "body_20k.obj", "what": "geom::bvh (median-split AABB tree, 4 triangles a leaf, built before timing); sign by the closest feature's pseudonormal"});
        if wanted("sdf_bvh_build") {
            // What signed distance needs: the tree and the edge and corner pseudonormals.
            let (times, _) = time(|| {
                hakka_museum::geom::bvh::SignedBvh::new(&body)
                    .signed(glam::Vec3::ZERO)
                    .map(|c| c.2)
            });
            let summary = json!({"triangles": body.triangles.len()});
            println!(
                "{}",
                line(
                    "sdf_bvh_build",
                    body.triangles.len(),
                    "triangles",
                    &times,
                    summary,
                    what.clone()
                )
            );
        }
        for (op, queries) in [("closest_point", &all), ("closest_point_subset", &subset)] {
            if !wanted(op) {
                continue;
            }
            let bvh = Bvh::new(&body);
            let (times, d) = time(|| bvh.distances(queries));
            let mut summary = stats(&d);
            summary.as_object_mut().map(|o| o.remove("inside_count"));
            println!(
                "{}",
                line(
                    op,
                    queries.len(),
                    "query_points",
                    &times,
                    summary,
                    what.clone()
                )
            );
        }
        for (op, queries) in [
            ("signed_distance", &all),
            ("signed_distance_subset", &subset),
        ] {
            if !wanted(op) {
                continue;
            }
            // As the peers: the structure (BVH and pseudonormals) built once before timing; its
            // build is timed as sdf_bvh_build.
            let sdf = hakka_museum::geom::bvh::SignedBvh::new(&body);
            let (times, d) = time(|| sdf.distances(queries));
            println!(
                "{}",
                line(
                    op,
                    queries.len(),
                    "query_points",
                    &times,
                    stats(&d),
                    json!({"mesh": "body_20k.obj", "what": "geom::bvh::signed_distances: BVH closest point, sign by the closest feature's pseudonormal, built before timing"})
                )
            );
        }
    }
    let laplacian_ops = [
        "laplacian_build",
        "laplacian_factor",
        "laplacian_solve",
        "laplacian_harmonic",
    ];
    if laplacian_ops.iter().any(|op| wanted(op)) {
        use hakka_museum::geom::laplacian::{Harmonic, cotan_laplacian};
        let mesh = raw_obj(&dir.join("garment_20k.obj"))?;
        let path = dir.join("garment_deform_constraints.json");
        let c: Value =
            serde_json::from_slice(&std::fs::read(&path).map_err(|source| CliError::Io {
                path: path.clone(),
                source,
            })?)
            .map_err(|e| CliError::Message(format!("{}: not JSON ({e})", path.display())))?;
        let fixed: Vec<u32> = c["fixed_vertex_indices"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_u64())
                    .map(|v| v as u32)
                    .collect()
            })
            .unwrap_or_default();
        let disp: std::collections::HashMap<u32, glam::Vec3> = fixed
            .iter()
            .zip(c["fixed_displacements_m"].as_array().into_iter().flatten())
            .map(|(&v, d)| {
                let g = |i: usize| d[i].as_f64().unwrap_or(0.0) as f32;
                (v, glam::Vec3::new(g(0), g(1), g(2)))
            })
            .collect();
        let params = json!({"mesh": "garment_20k.obj", "constraints": "garment_deform_constraints.json",
            "fixed": fixed.len(), "free": mesh.positions.len() - fixed.len(),
            "what": "geom::laplacian: cotangent Laplacian on the mesh pattern; (−L_ff) d_f = L_fb d_b by faer sparse Cholesky (laplacian_factor: from L built, sliced and factored)"});
        if wanted("laplacian_build") {
            let (times, l) = time(|| cotan_laplacian(&mesh));
            let (mut diag, mut off) = (0.0, 0.0);
            let mut nnz = 0;
            for r in 0..mesh.positions.len() {
                for k in l.start[r]..l.start[r + 1] {
                    if l.val[k] != 0.0 {
                        nnz += 1;
                    }
                    if l.col[k] as usize == r {
                        diag += l.val[k];
                    } else {
                        off += l.val[k];
                    }
                }
            }
            let summary = json!({"nnz": nnz, "diag_sum": round6(diag), "offdiag_sum": round6(off)});
            println!(
                "{}",
                line(
                    "laplacian_build",
                    mesh.positions.len(),
                    "vertices",
                    &times,
                    summary,
                    params.clone()
                )
            );
        }
        let free = mesh.positions.len() - fixed.len();
        let h = Harmonic::new(&mesh, &fixed).map_err(|e| CliError::Message(e.to_string()))?;
        let at = |v: u32| disp.get(&v).copied().unwrap_or(glam::Vec3::ZERO);
        let summarise = |d: &[glam::Vec3]| {
            let free_d: Vec<f64> = (0..d.len())
                .filter(|v| !disp.contains_key(&(*v as u32)))
                .map(|v| d[v].length() as f64)
                .collect();
            (
                free_d.iter().copied().fold(0.0, f64::max),
                free_d.iter().sum::<f64>() / free_d.len().max(1) as f64,
            )
        };
        if wanted("laplacian_factor") {
            // As the peer: L built before (that is laplacian_build), then sliced and factored.
            let l = cotan_laplacian(&mesh);
            let (times, h2) = time(|| Harmonic::from_laplacian(&l, &fixed));
            let nnz = h2.map(|h| h.nnz).unwrap_or(0);
            println!(
                "{}",
                line(
                    "laplacian_factor",
                    free,
                    "free_vertices",
                    &times,
                    json!({"nnz_A": nnz}),
                    params.clone()
                )
            );
        }
        if wanted("laplacian_solve") {
            let (times, d) = time(|| h.solve(at));
            let (max, mean) = summarise(&d);
            let summary = json!({"max_disp_m": round6(max), "mean_disp_m": round6(mean)});
            println!(
                "{}",
                line(
                    "laplacian_solve",
                    free,
                    "free_vertices",
                    &times,
                    summary,
                    params.clone()
                )
            );
        }
        if wanted("laplacian_harmonic") {
            let (times, d) = time(|| Harmonic::new(&mesh, &fixed).map(|h| h.solve(at)));
            let d = d.map_err(|e| CliError::Message(e.to_string()))?;
            let (max, mean) = summarise(&d);
            let bc: f32 = fixed
                .iter()
                .map(|&v| (d[v as usize] - at(v)).length())
                .fold(0.0, f32::max);
            let summary =
                json!({"max_disp_m": round6(max), "mean_disp_m": round6(mean), "bc_error": bc});
            println!(
                "{}",
                line(
                    "laplacian_harmonic",
                    mesh.positions.len(),
                    "vertices",
                    &times,
                    summary,
                    params.clone()
                )
            );
        }
    }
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
        }
    }
    // No peer decomposes garments; ours on our own cardigan (the harness's jacket holds its
    // sleeves out level, which decomposition refuses): the bench's 25k-triangle one, and the
    // same cardigan sampled coarser to the 15k triangles the decomposition target is set for.
    for (op, step) in [("decompose", None), ("decompose_15k", Some(0.0165f32))] {
        if !wanted(op) {
            continue;
        }
        let garment = match step {
            None => cardigan_for_m()?,
            Some(step) => cardigan_for_m_at(step)?,
        };
        let (times, d) = time(|| hakka_museum::garment::decompose::decompose(&garment));
        let d = d.map_err(|e| CliError::Message(e.to_string()))?;
        let summary = json!({
            "patches": d.patches.len(), "seams": d.seams.len(),
            "mean_abs_edge_deviation": round6(d.mean_abs_edge_deviation()),
            "timings_ms": d.timings_ms,
        });
        println!(
            "{}",
            line(
                op,
                garment.triangles.len(),
                "triangles",
                &times,
                summary,
                json!({"what": format!("garment::decompose::decompose of the generated female M short cardigan with a stand collar{}: landmarks, cuts, seams, flattening", step.map_or(String::new(), |s| format!(" sampled every {:.1} mm", s * 1000.0)))}),
            )
        );
    }
    if wanted("redress") {
        // No peer redresses; ours: a cardigan cut for the female M mannequin dressed onto the
        // female S one (both generated here, about 25k triangles each), all stages.
        use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
        use hakka_museum::fit::redress::{RedressJob, RedressParams};
        use hakka_museum::job::Job;
        let garment = cardigan_for_m()?;
        let body = generate_body(BodyParams::size(Sex::Female, Size::S))
            .map_err(|e| CliError::Message(e.to_string()))?
            .mesh;
        let (times, d) =
            time(|| RedressJob::new(body.clone(), garment.clone(), RedressParams::default()).run());
        let d = d.map_err(|e| CliError::Message(e.to_string()))?;
        let r = &d.report;
        let summary = json!({
            "garment_triangles": garment.triangles.len(), "body_triangles": body.triangles.len(),
            "penetrating_vertices_after": r.penetrating_vertices_after,
            "area_change_pct": round6(r.area_change_pct), "max_seam_gap_mm": round6(r.max_seam_gap_mm),
            "timings_ms": r.timings_ms,
        });
        println!(
            "{}",
            line(
                "redress",
                garment.triangles.len(),
                "triangles",
                &times,
                summary,
                json!({"what": "fit::redress::RedressJob::run: measure, decompose, size, place + ICP, sew, recover (3 mm offset)"}),
            )
        );
    }
    if wanted("drape") {
        // Ours: the cardigan cut for the female M mannequin, dressed onto the female S one
        // (untimed), then 60 frames at 60 fps of cotton settling on that body: stretch,
        // bending, body contact with friction. The peers' side is `bench/peers/cloth_peer.py`.
        use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
        use hakka_museum::fit::drape::{DrapeJob, DrapeParams};
        use hakka_museum::fit::redress::{RedressJob, RedressParams};
        use hakka_museum::job::Job;
        let body = generate_body(BodyParams::size(Sex::Female, Size::S))
            .map_err(|e| CliError::Message(e.to_string()))?
            .mesh;
        let dressed = RedressJob::new(body.clone(), cardigan_for_m()?, RedressParams::default())
            .run()
            .map_err(|e| CliError::Message(e.to_string()))?
            .mesh;
        let frames = 60;
        let (times, d) = time(|| {
            DrapeJob::new(dressed.clone(), Some(&body), DrapeParams::default(), 1.0)
                .and_then(|mut j| j.run())
        });
        let d = d.map_err(|e| CliError::Message(e.to_string()))?;
        let r = &d.report;
        let summary = json!({
            "garment_vertices": dressed.positions.len(), "body_triangles": body.triangles.len(),
            "frames": frames, "vertices_inside_after": r.vertices_inside_after,
            "deepest_inside_mm": round6(r.deepest_inside_mm),
            "stretch_pct_mean": round6(r.stretch_pct.mean), "stretch_pct_max": round6(r.stretch_pct.max),
            "centroid_drop_mm": round6(r.centroid_drop_mm),
            "ms_per_frame_median": round6(r.ms_per_frame.median),
        });
        println!(
            "{}",
            line(
                "drape",
                dressed.positions.len(),
                "vertices",
                &times,
                summary,
                json!({"what": "fit::drape::DrapeJob: 60 frames at 60 fps, 32 substeps, cotton, on the generated female S body", "frames": frames, "fps": 60}),
            )
        );
    }
    Ok(())
}

/// A 4×4 pose written row by row in JSON (the harness's `T_world_camera`).
fn pose_of(t: &Value) -> glam::DMat4 {
    let m = |r: usize, c: usize| t[r][c].as_f64().unwrap_or(0.0);
    glam::DMat4::from_cols_array_2d(&[
        [m(0, 0), m(1, 0), m(2, 0), m(3, 0)],
        [m(0, 1), m(1, 1), m(2, 1), m(3, 1)],
        [m(0, 2), m(1, 2), m(2, 2), m(3, 2)],
        [m(0, 3), m(1, 3), m(2, 3), m(3, 3)],
    ])
}

/// The default cardigan (short, stand collar) cut for the female M mannequin.
fn cardigan_for_m() -> Result<hakka_museum::geom::TriMesh, CliError> {
    cardigan_for_m_at(hakka_museum::garment::cardigan::GRID_STEP)
}

/// As `cardigan_for_m`, the surface sampled every `step` (m).
fn cardigan_for_m_at(step: f32) -> Result<hakka_museum::geom::TriMesh, CliError> {
    use hakka_museum::body::{BodyParams, BodyShape, Sex, Size};
    let shape = BodyShape::new(BodyParams::size(Sex::Female, Size::M))
        .map_err(|e| CliError::Message(e.to_string()))?;
    Ok(hakka_museum::garment::generate_cardigan_at(
        &shape,
        &hakka_museum::garment::CardiganStyle::default(),
        0.0,
        step,
    )
    .map_err(|e| CliError::Message(e.to_string()))?
    .mesh)
}

/// Points (and normals, when the file has them) of an ASCII PLY point cloud.
fn read_ply_points(path: &Path) -> Result<(Vec<glam::Vec3>, Vec<glam::Vec3>), CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |why: &str| CliError::Message(format!("{}: {why}", path.display()));
    let (header, body) = text
        .split_once("end_header")
        .ok_or_else(|| bad("no PLY header end"))?;
    let count: usize = header
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .and_then(|n| n.trim().parse().ok())
        .ok_or_else(|| bad("no vertex count"))?;
    let props: Vec<&str> = header
        .lines()
        .filter_map(|l| l.strip_prefix("property "))
        .filter_map(|l| l.split_whitespace().last())
        .collect();
    let at = |n: &str| props.iter().position(|p| *p == n);
    let (ix, iy, iz) = (at("x"), at("y"), at("z"));
    let (nx, ny, nz) = (at("nx"), at("ny"), at("nz"));
    let (Some(ix), Some(iy), Some(iz)) = (ix, iy, iz) else {
        return Err(bad("no x y z properties"));
    };
    let mut pts = Vec::with_capacity(count);
    let mut normals = Vec::new();
    for line in body.lines().filter(|l| !l.trim().is_empty()).take(count) {
        let v: Vec<f32> = line
            .split_whitespace()
            .map(|x| x.parse().map_err(|_| bad("a number could not be read")))
            .collect::<Result<_, _>>()?;
        let get = |i: usize| v.get(i).copied().ok_or_else(|| bad("a short line"));
        pts.push(glam::Vec3::new(get(ix)?, get(iy)?, get(iz)?));
        if let (Some(a), Some(b), Some(c)) = (nx, ny, nz) {
            normals.push(glam::Vec3::new(get(a)?, get(b)?, get(c)?));
        }
    }
    if pts.len() != count {
        return Err(bad("fewer points than the header says"));
    }
    Ok((pts, normals))
}

/// A triangle OBJ read exactly as written: vertices in file order (the harness's constraint
/// indices refer to it), faces `f i j k` 1-based.
fn raw_obj(path: &Path) -> Result<hakka_museum::geom::TriMesh, CliError> {
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for l in text.lines() {
        let mut it = l.split_whitespace();
        match it.next() {
            Some("v") => {
                let v: Vec<f32> = it.filter_map(|x| x.parse().ok()).collect();
                if v.len() >= 3 {
                    pos.push(glam::Vec3::new(v[0], v[1], v[2]));
                }
            }
            Some("f") => {
                let v: Vec<u32> = it
                    .filter_map(|x| x.split('/').next()?.parse::<u32>().ok())
                    .collect();
                if v.len() == 3 && v.iter().all(|&i| i >= 1 && i as usize <= pos.len().max(1)) {
                    tris.push([v[0] - 1, v[1] - 1, v[2] - 1]);
                }
            }
            _ => {}
        }
    }
    Ok(hakka_museum::geom::TriMesh::new(pos, tris))
}
