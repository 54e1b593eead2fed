//! `measure BODY [--json] [--segments F] [--chart F] [--trousers F]`: an A-pose body's landmarks
//! and tape girths from slice loops, its segments, its chart and its trouser parts.

use super::{CliError, files, parse_units};
use hakka_museum::body::segment::{segment_body, segmented_mesh, trousers_mesh};
use hakka_museum::geom::io::{self, Format, ImportOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct Args {
    pub body: PathBuf,
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub units: Option<String>,
    /// Also write the body with one face group per segment (head_neck, torso, arms, legs).
    #[arg(long)]
    pub segments: Option<PathBuf>,
    /// Draw the measurement chart (front and side silhouettes, levels, landmarks) as .svg or .png.
    #[arg(long)]
    pub chart: Option<PathBuf>,
    /// Also write the body below the waist as the four trouser parts (front/back, left/right).
    #[arg(long)]
    pub trousers: Option<PathBuf>,
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn write_mesh(out: &Path, mesh: &hakka_museum::geom::TriMesh) -> Result<(), CliError> {
    let fmt =
        Format::from_path(&out.to_string_lossy()).map_err(|e| CliError::Message(e.to_string()))?;
    files::write_atomic(out, &io::export(mesh, fmt, [0.7, 0.66, 0.58, 1.0]))
}

pub fn run(args: Args) -> Result<(), CliError> {
    let Args {
        body,
        json,
        units,
        segments,
        chart,
        trousers,
    } = args;
    let t0 = Instant::now();
    let (mesh, report) = files::load_mesh(
        &body,
        &ImportOptions::default().with_units(parse_units(&units)?),
    )?;
    let load_ms = ms_since(t0);
    let t1 = Instant::now();
    let m = hakka_museum::body::measure::measure_body(&mesh)
        .map_err(|e| CliError::Message(format!("{}: {e}", body.display())))?;
    let measure_ms = ms_since(t1);
    if let Some(out) = &chart {
        let svg = hakka_museum::body::chart::measurement_chart_svg(&mesh, &m);
        files::write_drawing(out, svg, "chart", |svg| {
            hakka_museum::picture::svg_to_png(svg, 1.0)
        })?;
    }
    let mut segment_ms = None;
    if segments.is_some() || trousers.is_some() {
        let t2 = Instant::now();
        let labels = segment_body(&mesh, &m);
        segment_ms = Some(ms_since(t2));
        if let Some(out) = &trousers {
            write_mesh(out, &trousers_mesh(&mesh, &m, &labels))?;
        }
        if let Some(out) = &segments {
            write_mesh(out, &segmented_mesh(&mesh, &labels))?;
        }
    }
    if json {
        let landmarks: serde_json::Map<String, serde_json::Value> = m
            .landmarks
            .iter()
            .map(|(k, l)| (k.to_string(), serde_json::json!(l.position)))
            .collect();
        let rules: serde_json::Map<String, serde_json::Value> = m
            .landmarks
            .iter()
            .map(|(k, l)| (k.to_string(), serde_json::json!(l.rule)))
            .collect();
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({
            "units_detected": report.units_detected, "landmarks": landmarks, "landmark_rules": rules,
            "measurements": m.measurements, "loop_perimeters_m": m.loop_perimeters, "notes": m.notes,
            "timings_ms": {"load": load_ms, "measure": measure_ms, "segment": segment_ms}
        })).expect("plain JSON"));
    } else {
        println!(
            "{} ({:?}, measured in {measure_ms:.1} ms)",
            body.display(),
            report.units_detected
        );
        for (k, v) in &m.measurements {
            println!("  {k:<18} {:.1} cm", v * 100.0);
        }
        for n in &m.notes {
            println!("  note: {n}");
        }
    }
    Ok(())
}
