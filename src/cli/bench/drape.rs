//! The drape: 60 frames of cotton on the generated body (peers: bench/peers/cloth_peer.py).

use super::{CliError, Ctx, cardigan_for_m, line, round6, time};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { wanted, .. } = ctx;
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
