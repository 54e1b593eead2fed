//! The drape: 60 frames of cotton on the generated body (peers: bench/peers/cloth_peer.py).
//! `drape`: the bench's cardigan (13,297 vertices) with everything on; `drape_10k` and
//! `drape_10k_no_self`: the same cardigan sampled to about 10,000 vertices, the size the drape's
//! speed targets are set for, with and without cloth against cloth.

use super::{CliError, Ctx, cardigan_for_m, cardigan_for_m_at, line, round6, time};
use serde_json::json;

/// The cardigan's sampling (m) that gives it about 10,000 vertices.
const STEP_10K: f32 = 0.0144;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { wanted, .. } = ctx;
    for (op, step, self_contact) in [
        ("drape", None, true),
        ("drape_10k", Some(STEP_10K), true),
        ("drape_10k_no_self", Some(STEP_10K), false),
    ] {
        if !wanted(op) {
            continue;
        }
        // Ours: the cardigan cut for the female M mannequin, dressed onto the female S one
        // (untimed), then 60 frames at 60 fps of cotton settling on that body: stretch,
        // bending, body contact with friction, cloth against cloth unless said otherwise.
        use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
        use hakka_museum::fit::drape::{DrapeJob, DrapeParams};
        use hakka_museum::fit::redress::{RedressJob, RedressParams};
        use hakka_museum::job::Job;
        let body = generate_body(BodyParams::size(Sex::Female, Size::S))
            .map_err(|e| CliError::Message(e.to_string()))?
            .mesh;
        let garment = match step {
            None => cardigan_for_m()?,
            Some(step) => cardigan_for_m_at(step)?,
        };
        let dressed = RedressJob::new(body.clone(), garment, RedressParams::default())
            .run()
            .map_err(|e| CliError::Message(e.to_string()))?
            .mesh;
        let frames = 60;
        let params = DrapeParams::default().with_self_contact(self_contact);
        let (times, d) = time(|| {
            DrapeJob::new(dressed.clone(), Some(&body), params.clone(), 1.0)
                .and_then(|mut j| j.run())
        });
        let d = d.map_err(|e| CliError::Message(e.to_string()))?;
        let r = &d.report;
        let summary = json!({
            "garment_vertices": dressed.positions.len(), "body_triangles": body.triangles.len(),
            "body_vertices": body.positions.len(),
            "frames": frames, "vertices_inside_after": r.vertices_inside_after,
            "deepest_inside_mm": round6(r.deepest_inside_mm),
            "self_intersections_before": r.self_intersections_before,
            "self_intersections_after": r.self_intersections_after,
            "stretch_pct_mean": round6(r.stretch_pct.mean),
            "stretch_pct_p95": round6(r.stretch_pct.p95),
            "stretch_pct_max": round6(r.stretch_pct.max),
            "centroid_drop_mm": round6(r.centroid_drop_mm),
            "ms_per_frame_median": round6(r.ms_per_frame.median),
            "ms_per_frame_p95": round6(r.ms_per_frame.p95),
        });
        let what = format!(
            "fit::drape::DrapeJob: 60 frames at 60 fps, 32 substeps, cotton, {}, the cardigan cut for the female M mannequin{} dressed on the generated female S body",
            if self_contact {
                "cloth against cloth"
            } else {
                "no cloth against cloth"
            },
            step.map_or(String::new(), |s| format!(
                " sampled every {:.1} mm",
                s * 1000.0
            )),
        );
        println!(
            "{}",
            line(
                op,
                dressed.positions.len(),
                "vertices",
                &times,
                summary,
                json!({"what": what, "frames": frames, "fps": 60, "self_contact": self_contact}),
            )
        );
    }
    Ok(())
}
