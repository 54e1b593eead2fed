//! `bench INPUT_DIR`: our side of the peer benchmark (`bench/peers/`), printing `peerbench.v1` JSON lines
//! (`"peer": "ours"`) for the same ops on the same inputs: inputs parsed once, one untimed
//! warm-up, the median of five timed runs.

mod decompose;
mod depth;
mod distance;
mod drape;
mod icp;
mod laplacian;
mod redress;
mod slice;
mod smooth;

use super::{CliError, files};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

const WARMUP: usize = 1;
const REPEATS: usize = 5;

/// Times `f` (warm-up, then `REPEATS` runs) and returns the times and the last result.
pub(super) fn time<T>(mut f: impl FnMut() -> T) -> (Vec<f64>, T) {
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

pub(super) fn line(
    op: &str,
    n_in: usize,
    unit: &str,
    times: &[f64],
    summary: Value,
    params: Value,
) -> String {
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

pub(super) fn round6(x: f64) -> f64 {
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

/// What every family of ops is given: the input folder, its `meta.json`, and which ops were
/// asked for.
pub(super) struct Ctx<'a> {
    pub dir: &'a Path,
    pub meta: &'a Value,
    pub wanted: &'a dyn Fn(&str) -> bool,
}

/// A family of ops timed on the same inputs (loaded once for all of them), a file each.
struct Family {
    ops: &'static [&'static str],
    run: fn(&Ctx) -> Result<(), CliError>,
}

/// The table of ops: what `bench` times, in the order it prints them.
const FAMILIES: &[Family] = &[
    Family {
        ops: &["slice", "slice_segments"],
        run: slice::run,
    },
    Family {
        ops: &["icp_p2p", "icp_p2plane"],
        run: icp::run,
    },
    Family {
        ops: &[
            "sdf_bvh_build",
            "closest_point",
            "signed_distance",
            "closest_point_subset",
            "signed_distance_subset",
        ],
        run: distance::run,
    },
    Family {
        ops: &[
            "laplacian_build",
            "laplacian_factor",
            "laplacian_solve",
            "laplacian_harmonic",
        ],
        run: laplacian::run,
    },
    Family {
        ops: &["smooth_laplacian", "smooth_taubin"],
        run: smooth::run,
    },
    Family {
        ops: &[
            "bilateral",
            "depth_to_pointcloud",
            "tsdf_integrate",
            "tsdf_extract",
            "tsdf",
        ],
        run: depth::run,
    },
    Family {
        ops: &["decompose", "decompose_15k"],
        run: decompose::run,
    },
    Family {
        ops: &["redress"],
        run: redress::run,
    },
    Family {
        ops: &["drape", "drape_10k", "drape_10k_no_self"],
        run: drape::run,
    },
];

pub fn run(dir: &Path, only: Option<&str>) -> Result<(), CliError> {
    let wanted = |op: &str| only.is_none_or(|o| o.split(',').any(|w| w.trim() == op));
    for asked in only.into_iter().flat_map(|o| o.split(',')).map(str::trim) {
        if !FAMILIES.iter().any(|f| f.ops.contains(&asked)) {
            eprintln!(
                "note: no op is called '{asked}'; the ops are {}",
                FAMILIES
                    .iter()
                    .flat_map(|f| f.ops.iter().copied())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    let meta_path = dir.join("meta.json");
    let meta: Value =
        serde_json::from_slice(&std::fs::read(&meta_path).map_err(|source| CliError::Io {
            path: meta_path.clone(),
            source,
        })?)
        .map_err(|e| CliError::Message(format!("{}: not JSON ({e})", meta_path.display())))?;
    let ctx = Ctx {
        dir,
        meta: &meta,
        wanted: &wanted,
    };
    for family in FAMILIES {
        if family.ops.iter().any(|op| wanted(op)) {
            (family.run)(&ctx)?;
        }
    }
    Ok(())
}

/// A 4×4 pose written row by row in JSON (the harness's `T_world_camera`).
pub(super) fn pose_of(t: &Value) -> glam::DMat4 {
    let m = |r: usize, c: usize| t[r][c].as_f64().unwrap_or(0.0);
    glam::DMat4::from_cols_array_2d(&[
        [m(0, 0), m(1, 0), m(2, 0), m(3, 0)],
        [m(0, 1), m(1, 1), m(2, 1), m(3, 1)],
        [m(0, 2), m(1, 2), m(2, 2), m(3, 2)],
        [m(0, 3), m(1, 3), m(2, 3), m(3, 3)],
    ])
}

/// The default cardigan (short, stand collar) cut for the female M mannequin.
pub(super) fn cardigan_for_m() -> Result<hakka_museum::geom::TriMesh, CliError> {
    cardigan_for_m_at(hakka_museum::garment::cardigan::GRID_STEP)
}

/// As `cardigan_for_m`, the surface sampled every `step` (m).
pub(super) fn cardigan_for_m_at(step: f32) -> Result<hakka_museum::geom::TriMesh, CliError> {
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
pub(super) fn read_ply_points(path: &Path) -> Result<(Vec<glam::Vec3>, Vec<glam::Vec3>), CliError> {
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
pub(super) fn raw_obj(path: &Path) -> Result<hakka_museum::geom::TriMesh, CliError> {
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
