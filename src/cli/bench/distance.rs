//! Closest points and signed distances to the 20k-triangle body, and the BVH they need.

use super::files;
use super::{CliError, Ctx, line, round6, time};
use hakka_museum::geom::io::ImportOptions;
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, meta, wanted } = ctx;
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
    Ok(())
}
