//! Slicing the 100k-triangle body by the harness's planes: loops, and the raw segments.

use super::files;
use super::{CliError, Ctx, line, round6, time};
use hakka_museum::geom::io::ImportOptions;
use hakka_museum::geom::slice::{horizontal_segments, slice_horizontal};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, meta, wanted } = ctx;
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
    Ok(())
}
