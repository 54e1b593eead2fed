//! `bench INPUT_DIR`: our side of `../shared/peerbench`, printing `peerbench.v1` JSON lines
//! (`"peer": "ours"`) for the same ops on the same inputs: inputs parsed once, one untimed
//! warm-up, the median of five timed runs.

use super::{CliError, files};
use hakka_museum::geom::io::ImportOptions;
use hakka_museum::geom::slice::{horizontal_segments, slice_horizontal};
use serde_json::{Value, json};
use std::path::Path;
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
        "peer_version": env!("CARGO_PKG_VERSION"), "threads": 1,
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
    if wanted("decompose") {
        // No peer decomposes garments; ours on our own cardigan (the harness's jacket holds its
        // sleeves out level, which decomposition refuses).
        let shape = hakka_museum::body::BodyShape::new(hakka_museum::body::BodyParams::size(
            hakka_museum::body::Sex::Female,
            hakka_museum::body::Size::M,
        ))
        .map_err(|e| CliError::Message(e.to_string()))?;
        let garment = hakka_museum::garment::generate_cardigan(
            &shape,
            &hakka_museum::garment::CardiganStyle::default(),
            0.0,
        )
        .map_err(|e| CliError::Message(e.to_string()))?
        .mesh;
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
                "decompose",
                garment.triangles.len(),
                "triangles",
                &times,
                summary,
                json!({"what": "garment::decompose::decompose of the generated female M short cardigan with a stand collar: landmarks, cuts, seams, flattening"}),
            )
        );
    }
    Ok(())
}
