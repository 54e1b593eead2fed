//! The redress, all stages (no peer).

use super::{CliError, Ctx, cardigan_for_m, line, round6, time};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { wanted, .. } = ctx;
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
    Ok(())
}
