//! The cotangent Laplacian: built, factored, solved, and the harmonic deformation.

use super::{CliError, Ctx, line, raw_obj, round6, time};
use serde_json::Value;
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { dir, wanted, .. } = ctx;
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
    Ok(())
}
