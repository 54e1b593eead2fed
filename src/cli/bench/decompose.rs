//! Garment decomposition (no peer): our own cardigan at 25k and 15k triangles.

use super::{CliError, Ctx, cardigan_for_m, cardigan_for_m_at, line, round6, time};
use serde_json::json;

pub(super) fn run(ctx: &Ctx) -> Result<(), CliError> {
    let Ctx { wanted, .. } = ctx;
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
    Ok(())
}
