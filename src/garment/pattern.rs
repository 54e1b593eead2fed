//! The pattern sheet: every flattened patch laid out on one page, to scale (1 SVG unit = 1 mm,
//! the page sized in millimetres so it prints true), with its name in both languages, its seam
//! lines coloured seam by seam, matching notches at a quarter, half and three quarters of each
//! seam on both of its twin lines, a 5 cm grid and a 10 cm ruler with centimetre ticks.

use super::decompose::{Decomposition, Patch};
use crate::garment::decompose::PatchName;
use glam::Vec2;
use std::fmt::Write;

const GAP_MM: f32 = 40.0;
/// "cm²" with the 2 raised in the drawing: the museum's font has no ² of its own.
const CM2: &str = r#"cm<tspan baseline-shift="super" font-size="70%">2</tspan>"#;
/// Pieces of a patch smaller than this (m²) are slivers two cuts left (a scan's are mostly
/// under a square millimetre): not laid out, so the sheet shows the pieces a tailor cuts.
const SLIVER_M2: f64 = 1e-4;
const MARGIN_MM: f32 = 30.0;
const PALETTE: [&str; 8] = [
    "#1f4e8c", "#b8322a", "#2e7d32", "#8e44ad", "#d35400", "#00838f", "#6d4c41", "#c2185b",
];

fn names(patch: PatchName) -> (&'static str, &'static str) {
    match patch {
        PatchName::FrontLeft => ("左前片", "front left"),
        PatchName::FrontRight => ("右前片 大襟", "front right"),
        PatchName::Back => ("后片", "back"),
        PatchName::SleeveLeft => ("左袖", "left sleeve"),
        PatchName::SleeveRight => ("右袖", "right sleeve"),
        PatchName::Collar => ("领", "collar"),
        PatchName::BackLeft => ("左后片", "back left"),
        PatchName::BackRight => ("右后片", "back right"),
    }
}

/// Per vertex of `p`, whether it lies on a piece of the patch that is drawn (not a sliver), and
/// how many slivers there are.
fn drawn(p: &Patch) -> (Vec<bool>, usize) {
    let mut shown = vec![false; p.mesh.positions.len()];
    let mut slivers = 0;
    for piece in p.mesh.connected_components() {
        let area: f64 = piece
            .iter()
            .map(|&f| p.mesh.face_area(f as usize) as f64)
            .sum();
        if area < SLIVER_M2 {
            slivers += 1;
            continue;
        }
        for &f in &piece {
            for v in p.mesh.triangles[f as usize] {
                shown[v as usize] = true;
            }
        }
    }
    (shown, slivers)
}

/// Where each patch goes on the sheet (mm): its offset, and the page size.
fn layout(patches: &[Patch], shown: &[Vec<bool>]) -> (Vec<(Vec2, Vec2, Vec2)>, Vec2) {
    let sizes: Vec<(Vec2, Vec2)> = patches
        .iter()
        .zip(shown)
        .map(|(p, shown)| {
            p.flat
                .iter()
                .zip(shown)
                .filter(|(_, s)| **s)
                .fold((Vec2::MAX, Vec2::MIN), |(a, b), (q, _)| {
                    (a.min(*q), b.max(*q))
                })
        })
        .map(|(lo, hi)| {
            if lo.x > hi.x {
                (Vec2::ZERO, Vec2::ZERO)
            } else {
                (lo, hi)
            }
        })
        .map(|(lo, hi)| (lo * 1000.0, hi * 1000.0))
        .collect();
    let widest = sizes.iter().map(|(lo, hi)| hi.x - lo.x).fold(0.0, f32::max);
    let page_w = widest.max(1200.0);
    let mut order: Vec<usize> = (0..patches.len()).collect();
    order.sort_by(|&a, &b| {
        let h = |i: usize| sizes[i].1.y - sizes[i].0.y;
        h(b).total_cmp(&h(a))
    });
    let mut at = vec![(Vec2::ZERO, Vec2::ZERO, Vec2::ZERO); patches.len()];
    let (mut x, mut y, mut row_h) = (0.0f32, 0.0f32, 0.0f32);
    for i in order {
        let (lo, hi) = sizes[i];
        let size = hi - lo;
        if x > 0.0 && x + size.x > page_w {
            x = 0.0;
            y += row_h + GAP_MM;
            row_h = 0.0;
        }
        at[i] = (Vec2::new(MARGIN_MM + x, MARGIN_MM + 40.0 + y), lo, hi);
        x += size.x + GAP_MM;
        row_h = row_h.max(size.y);
    }
    (
        at,
        Vec2::new(page_w + 2.0 * MARGIN_MM, y + row_h + 2.0 * MARGIN_MM + 90.0),
    )
}

pub fn pattern_svg(d: &Decomposition) -> String {
    let (shown, slivers): (Vec<Vec<bool>>, Vec<usize>) = d.patches.iter().map(drawn).unzip();
    let slivers: usize = slivers.iter().sum();
    let (at, page) = layout(&d.patches, &shown);
    // A flat point of patch `i` on the page (y down, the garment's up is up the page).
    let to_page = |i: usize, q: Vec2| -> Vec2 {
        let (off, lo, hi) = at[i];
        let q = q * 1000.0;
        Vec2::new(off.x + q.x - lo.x, off.y + (hi.y - q.y))
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}mm" height="{h:.0}mm" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif">"#,
        w = page.x,
        h = page.y
    );
    let _ = writeln!(s, r##"<rect width="100%" height="100%" fill="#fbf8f2"/>"##);
    grid(&mut s, page);
    let _ = writeln!(
        s,
        r##"<text x="{MARGIN_MM}" y="{:.0}" font-size="14" fill="#3a2418">纸样 pattern pieces · 1:1 · grid 5 cm · flattening {:.2} % mean edge-length change{}</text>"##,
        MARGIN_MM + 10.0,
        100.0 * d.mean_abs_edge_deviation(),
        if slivers > 0 {
            let s = if slivers == 1 { "" } else { "s" };
            format!(" · {slivers} sliver{s} under 1 {CM2} left off")
        } else {
            String::new()
        }
    );
    for (i, p) in d.patches.iter().enumerate() {
        piece(&mut s, p, &shown[i], &|q| to_page(i, q));
    }
    // Seams with matching notches.
    for (k, seam) in d.seams.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        for (name, line) in [(seam.a, &seam.line_a), (seam.b, &seam.line_b)] {
            let Some(i) = d.patches.iter().position(|p| p.name == name) else {
                continue;
            };
            let p = &d.patches[i];
            let all: Vec<Vec2> = line
                .iter()
                .filter(|&&v| shown[i][v as usize])
                .map(|&v| to_page(i, p.flat[v as usize]))
                .collect();
            seam_side(&mut s, k, colour, &all);
        }
    }
    ruler(&mut s, page);
    s.push_str("</svg>\n");
    s
}

/// The 5 cm grid over the page.
fn grid(s: &mut String, page: Vec2) {
    let _ = write!(s, r##"<g stroke="#e6ddd0" stroke-width="0.4">"##);
    let mut g = 0.0;
    while g <= page.x {
        let _ = write!(
            s,
            r#"<line x1="{g:.0}" y1="0" x2="{g:.0}" y2="{:.0}"/>"#,
            page.y
        );
        g += 50.0;
    }
    g = 0.0;
    while g <= page.y {
        let _ = write!(
            s,
            r#"<line x1="0" y1="{g:.0}" x2="{:.0}" y2="{g:.0}"/>"#,
            page.x
        );
        g += 50.0;
    }
    s.push_str("</g>\n");
}

/// An SVG path's move to the first point and lines on through the rest (0.1 unit precision).
fn polyline(path: &mut String, points: impl Iterator<Item = Vec2>) {
    for (k, q) in points.enumerate() {
        let _ = write!(
            path,
            "{}{:.1},{:.1} ",
            if k == 0 { "M" } else { "L" },
            q.x,
            q.y
        );
    }
}

/// A pattern piece: its outline (the rims of its drawn pieces) and its name, area and
/// flattening at its middle.
fn piece(
    s: &mut String,
    p: &crate::garment::decompose::Patch,
    shown: &[bool],
    to_page: &dyn Fn(Vec2) -> Vec2,
) {
    let mut path = String::new();
    for lp in p.mesh.boundary_loops() {
        if !shown[lp[0] as usize] {
            continue;
        }
        polyline(&mut path, lp.iter().map(|&v| to_page(p.flat[v as usize])));
        path.push('Z');
    }
    let _ = writeln!(
        s,
        r##"<path d="{path}" fill="#efe6d6" fill-rule="evenodd" stroke="#3a2418" stroke-width="0.8"/>"##
    );
    let (sum, count) = p
        .flat
        .iter()
        .zip(shown)
        .filter(|(_, s)| **s)
        .fold((Vec2::ZERO, 0usize), |(a, n), (q, _)| (a + *q, n + 1));
    let c = to_page(sum / count.max(1) as f32);
    let (zh, en) = names(p.name);
    let _ = writeln!(
        s,
        r##"<text x="{:.0}" y="{:.0}" font-size="16" text-anchor="middle" fill="#3a2418">{zh}</text><text x="{:.0}" y="{:.0}" font-size="12" text-anchor="middle" fill="#3a2418">{en} · {:.0} {CM2} · {:.2} %</text>"##,
        c.x,
        c.y - 4.0,
        c.x,
        c.y + 14.0,
        p.mesh.area() * 1e4,
        100.0 * p.edge_deviation
    );
}

/// One side of seam `k` (its points `all` on the page), in its colour with notches at a
/// quarter, half and three quarters of its length and its number at the middle.
fn seam_side(s: &mut String, k: usize, colour: &str, all: &[Vec2]) {
    // A seam can run onto another piece of the patch (a scrap the cuts left): draw
    // only its longest stretch on one piece (no jump over 3 cm).
    let mut best = (0usize, 0usize);
    let mut from = 0;
    for j in 1..=all.len() {
        if j == all.len() || all[j].distance(all[j - 1]) > 30.0 {
            if j - from > best.1 - best.0 {
                best = (from, j);
            }
            from = j;
        }
    }
    let pts = &all[best.0..best.1];
    if pts.len() < 2 {
        return;
    }
    let mut path = String::new();
    polyline(&mut path, pts.iter().copied());
    let _ = writeln!(
        s,
        r#"<path d="{path}" fill="none" stroke="{colour}" stroke-width="2"/>"#
    );
    let mut acc = vec![0.0f32];
    for w in pts.windows(2) {
        acc.push(acc.last().unwrap() + w[0].distance(w[1]));
    }
    let total = *acc.last().unwrap();
    for f in [0.25f32, 0.5, 0.75] {
        let t = f * total;
        let j = acc.partition_point(|&a| a < t).clamp(1, pts.len() - 1);
        let dir = (pts[j] - pts[j - 1]).normalize_or_zero();
        let q = pts[j - 1].lerp(
            pts[j],
            ((t - acc[j - 1]) / (acc[j] - acc[j - 1]).max(1e-6)).clamp(0.0, 1.0),
        );
        let n = dir.perp() * 6.0;
        let _ = write!(
            s,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="1.5"/>"#,
            q.x - n.x,
            q.y - n.y,
            q.x + n.x,
            q.y + n.y
        );
        if f == 0.5 {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="9" fill="{colour}">{}</text>"#,
                q.x + n.x * 1.6,
                q.y + n.y * 1.6,
                k + 1
            );
        }
    }
    s.push('\n');
}

/// A 10 cm ruler at the page's foot.
fn ruler(s: &mut String, page: Vec2) {
    let (rx, ry) = (MARGIN_MM, page.y - MARGIN_MM - 20.0);
    let _ = write!(
        s,
        r##"<g stroke="#3a2418" stroke-width="0.8"><line x1="{rx}" y1="{ry}" x2="{:.0}" y2="{ry}"/>"##,
        rx + 100.0
    );
    for cm in 0..=10 {
        let x = rx + 10.0 * cm as f32;
        let len = if cm % 5 == 0 { 8.0 } else { 4.0 };
        let _ = write!(
            s,
            r#"<line x1="{x}" y1="{ry}" x2="{x}" y2="{:.0}"/>"#,
            ry - len
        );
    }
    let _ = writeln!(
        s,
        r##"</g><text x="{:.0}" y="{:.0}" font-size="10" fill="#3a2418">10 cm</text>"##,
        rx + 104.0,
        ry
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::garment::decompose::{Decomposition, Seam, Timings};
    use crate::geom::TriMesh;
    use glam::Vec3;

    /// A 2 cm square piece with a sliver of 0.05 mm² beside it (as two close cuts leave one),
    /// its flat coordinates 3 m away, and a seam on each: the sheet lays out and outlines the
    /// square only, draws the square's seam and not the sliver's, and says one sliver was left
    /// off. (Drawn, the sliver would stretch the page to over 3 m.)
    #[test]
    fn slivers_are_left_off_the_sheet() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.02, 0.0, 0.0),
            Vec3::new(0.02, 0.02, 0.0),
            Vec3::new(0.0, 0.02, 0.0),
            Vec3::new(0.2, 0.0, 0.0),
            Vec3::new(0.2001, 0.0, 0.0),
            Vec3::new(0.2, 0.001, 0.0),
        ];
        let mesh = TriMesh::new(positions.clone(), vec![[0, 1, 2], [0, 2, 3], [4, 5, 6]]);
        let mut flat: Vec<Vec2> = positions.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        for q in &mut flat[4..] {
            *q += Vec2::splat(3.0);
        }
        let seam = |line: Vec<u32>| Seam {
            a: PatchName::Back,
            b: PatchName::Back,
            pairs: line.iter().map(|&v| (v, v)).collect(),
            line_a: line.clone(),
            line_b: line,
            one_to_many: false,
            length_a: 0.02,
            length_b: 0.02,
        };
        let d = Decomposition {
            patches: vec![Patch {
                name: PatchName::Back,
                mesh,
                flat,
                edge_deviation: 0.0,
                edges: 6,
                cut_pairs: Vec::new(),
            }],
            seams: vec![seam(vec![0, 1]), seam(vec![4, 5])],
            trims: TriMesh::default(),
            others: TriMesh::default(),
            landmarks: Default::default(),
            timings_ms: Timings::default(),
        };
        let svg = pattern_svg(&d);
        let width: f32 = svg
            .split("width=\"")
            .nth(1)
            .and_then(|w| w.split("mm").next())
            .and_then(|w| w.parse().ok())
            .expect("a page width");
        assert!(width < 1500.0, "page {width} mm wide");
        assert!(svg.contains(&format!("· 1 sliver under 1 {CM2} left off")));
        let piece = svg
            .lines()
            .find(|l| l.contains("fill=\"#efe6d6\""))
            .expect("the piece");
        assert_eq!(piece.matches('Z').count(), 1, "{piece}");
        // The first seam is drawn (its colour), the second, on the sliver, is not.
        assert!(svg.contains(&format!("stroke=\"{}\" stroke-width=\"2\"", PALETTE[0])));
        assert!(!svg.contains(&format!("stroke=\"{}\" stroke-width=\"2\"", PALETTE[1])));
    }
}
