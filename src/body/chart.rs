//! The measurement chart: the body's front and side silhouettes (from its slice loops, one
//! horizontal stroke per loop and level) with each measured level drawn across and labelled, and
//! every landmark marked — a picture a curator checks at a glance. SVG, to scale.

use super::measure::{BodyMeasurement, Landmark, Measure};
use crate::geom::mesh::TriMesh;
use crate::geom::slice::slice_horizontal;
use std::fmt::Write;

const LEVELS: usize = 300;
/// Pixels per metre.
const SCALE: f32 = 400.0;

pub fn measurement_chart_svg(mesh: &TriMesh, m: &BodyMeasurement) -> String {
    let bb = mesh.bounding_box();
    let f = m.frame;
    let heights: Vec<f32> = (0..LEVELS)
        .map(|k| f.floor_y + (k as f32 + 0.5) * f.stature / LEVELS as f32)
        .collect();
    let loops = slice_horizontal(&mesh.positions, &mesh.triangles, &heights);
    let (w_front, w_side) = (bb.size().x * SCALE, bb.size().z * SCALE);
    let margin = 60.0;
    let gap = 220.0;
    let table_x = margin + w_front + gap + w_side + 200.0;
    let width = table_x + 300.0;
    let height = margin * 2.0 + f.stature * SCALE;
    let y_px = |y: f32| margin + (bb.max.y - y) * SCALE;
    let xf = |x: f32| margin + (x - bb.min.x) * SCALE;
    let xs = |z: f32| margin + w_front + gap + (z - bb.min.z) * SCALE;
    let stroke = (f.stature * SCALE / LEVELS as f32) * 1.1;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#faf6ef"/>"##);
    let _ = writeln!(
        s,
        r##"<text x="{margin}" y="30" font-size="16" fill="#3a2418">正面 front</text><text x="{:.0}" y="30" font-size="16" fill="#3a2418">侧面 side</text>"##,
        margin + w_front + gap
    );
    let _ = writeln!(s, r##"<g stroke="#b9a995" stroke-width="{stroke:.2}">"##);
    for (k, ls) in loops.iter().enumerate() {
        let y = y_px(heights[k]);
        for l in ls {
            let (mut x0, mut x1, mut z0, mut z1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
            for p in l.positions() {
                x0 = x0.min(p.x);
                x1 = x1.max(p.x);
                z0 = z0.min(p.z);
                z1 = z1.max(p.z);
            }
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}"/>"#,
                xf(x0),
                xf(x1)
            );
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}"/>"#,
                xs(z0),
                xs(z1)
            );
        }
    }
    s.push_str("</g>\n");
    // Measured levels, labelled with their girths.
    for (name, key, zh) in [
        (Landmark::Neck, Measure::NeckGirth, "颈围"),
        (Landmark::Chest, Measure::ChestGirth, "胸围"),
        (Landmark::UnderBust, Measure::UnderBustGirth, "下胸围"),
        (Landmark::Waist, Measure::WaistGirth, "腰围"),
        (Landmark::Hip, Measure::HipGirth, "臀围"),
    ] {
        let (Some(l), Some(g)) = (m.landmarks.get(&name), m.measurements.get(&key)) else {
            continue;
        };
        let y = y_px(l.position[1]);
        let _ = writeln!(
            s,
            r##"<line x1="{:.0}" y1="{y:.1}" x2="{:.0}" y2="{y:.1}" stroke="#1f4e8c" stroke-width="1.5" stroke-dasharray="6 3"/>"##,
            margin - 20.0,
            margin + w_front + gap + w_side + 20.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.0}" y="{:.1}" fill="#1f4e8c">{zh} {name} {:.1} cm</text>"##,
            margin + w_front + gap + w_side + 26.0,
            y + 4.0,
            g * 100.0
        );
    }
    for (name, l) in &m.landmarks {
        let name = name.name();
        let [x, y, z] = l.position;
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="4" fill="#b8322a"><title>{name}: {}</title></circle>"##,
            xf(x),
            y_px(y),
            l.rule
        );
        let _ = writeln!(
            s,
            r##"<circle cx="{:.1}" cy="{:.1}" r="3" fill="#b8322a"/>"##,
            xs(z),
            y_px(y)
        );
        // One label per pair, and none for the neck's four points (the neck level names them).
        if !name.ends_with("_right") && !name.starts_with("neck_") {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="11" fill="#b8322a">{}</text>"##,
                xf(x) + 6.0,
                y_px(y) - 4.0,
                name.trim_end_matches("_left")
            );
        }
    }
    // Shoulder width across the front view.
    if let (Some(l), Some(r)) = (
        m.landmarks.get(&Landmark::ShoulderLeft),
        m.landmarks.get(&Landmark::ShoulderRight),
    ) {
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#1f4e8c" stroke-width="1.5"/>"##,
            xf(l.position[0]),
            y_px(l.position[1]),
            xf(r.position[0]),
            y_px(r.position[1])
        );
    }
    measurement_table(&mut s, m, table_x, margin);
    let _ = writeln!(
        s,
        r##"<text x="{margin}" y="{:.0}" fill="#3a2418">身高 stature {:.1} cm · 裆高 crotch height {:.1} cm</text>"##,
        height - 20.0,
        f.stature * 100.0,
        m.measurements
            .get(&Measure::CrotchHeight)
            .copied()
            .unwrap_or(0.0)
            * 100.0
    );
    s.push_str("</svg>\n");
    s
}

/// Every measurement in a table, in both languages, and the notes on what was not measured.
fn measurement_table(s: &mut String, m: &BodyMeasurement, table_x: f32, margin: f32) {
    let _ = writeln!(
        s,
        r##"<text x="{table_x:.0}" y="{:.0}" font-size="15" fill="#3a2418">测量 measurements</text>"##,
        margin
    );
    let mut row = 0;
    for (key, zh, en) in [
        (Measure::Stature, "身高", "stature"),
        (Measure::NeckGirth, "颈围", "neck girth"),
        (Measure::ChestGirth, "胸围", "chest girth"),
        (Measure::UnderBustGirth, "下胸围", "under-bust girth"),
        (Measure::WaistGirth, "腰围", "waist girth"),
        (Measure::HipGirth, "臀围", "hip girth"),
        (Measure::ShoulderWidth, "肩宽", "shoulder width"),
        (Measure::BackLength, "背长", "back length"),
        (Measure::ArmLength, "臂长", "arm length"),
        (Measure::UpperArmGirth, "上臂围", "upper-arm girth"),
        (Measure::WristGirth, "腕围", "wrist girth"),
        (Measure::CrotchHeight, "裆高", "crotch height"),
        (Measure::ThighGirth, "大腿围", "thigh girth"),
        (Measure::KneeGirth, "膝围", "knee girth"),
        (Measure::CalfGirth, "小腿围", "calf girth"),
        (Measure::AnkleGirth, "踝围", "ankle girth"),
    ] {
        let Some(v) = m.measurements.get(&key) else {
            continue;
        };
        row += 1;
        let _ = writeln!(
            s,
            r##"<text x="{table_x:.0}" y="{:.0}" fill="#3a2418">{zh} {en}</text><text x="{:.0}" y="{:.0}" text-anchor="end" fill="#1f4e8c">{:.1} cm</text>"##,
            margin + 8.0 + 20.0 * row as f32,
            table_x + 270.0,
            margin + 8.0 + 20.0 * row as f32,
            v * 100.0
        );
    }
    for (i, note) in m.notes.iter().enumerate() {
        let _ = writeln!(
            s,
            r##"<text x="{table_x:.0}" y="{:.0}" font-size="11" fill="#7a6a5a">{}</text>"##,
            margin + 30.0 + 20.0 * (row + 1 + i) as f32,
            xml_escape(note)
        );
    }
}

fn xml_escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
