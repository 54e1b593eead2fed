//! The gap map: a dressed garment's clearance from the skin in CLO-like bands, tight red to
//! loose blue — one definition for the museum's booths (vertex colours), `dress --gap-map`
//! (face groups of the GLB) and the legend picture beside it.

/// One band: clearances below `below` (m) and at or above the band before; its colour (linear
/// RGBA, as glTF and the renderer take it), the words for it and its face group's name.
#[derive(Clone, Copy, Debug)]
pub struct GapBand {
    pub below: f32,
    pub colour: [f32; 4],
    pub label: &'static str,
    pub group: &'static str,
}

pub const GAP_BANDS: [GapBand; 5] = [
    GapBand {
        below: 0.005,
        colour: [0.80, 0.10, 0.08, 1.0],
        label: "< 5 mm",
        group: "gap_under_5mm",
    },
    GapBand {
        below: 0.015,
        colour: [0.90, 0.55, 0.10, 1.0],
        label: "5–15 mm",
        group: "gap_5_to_15mm",
    },
    GapBand {
        below: 0.030,
        colour: [0.85, 0.85, 0.25, 1.0],
        label: "15–30 mm",
        group: "gap_15_to_30mm",
    },
    GapBand {
        below: 0.060,
        colour: [0.35, 0.70, 0.40, 1.0],
        label: "30–60 mm",
        group: "gap_30_to_60mm",
    },
    GapBand {
        below: f32::INFINITY,
        colour: [0.15, 0.35, 0.80, 1.0],
        label: "> 60 mm",
        group: "gap_over_60mm",
    },
];

/// The band a clearance (m) falls in (inside the skin counts as tightest).
pub fn band_of(gap: f32) -> usize {
    GAP_BANDS
        .iter()
        .position(|b| gap < b.below)
        .unwrap_or(GAP_BANDS.len() - 1)
}

/// A linear colour as 8-bit sRGB (for pictures and panels, which are in sRGB).
pub fn srgb8(c: [f32; 4]) -> [u8; 3] {
    std::array::from_fn(|k| {
        let l = c[k].clamp(0.0, 1.0);
        let s = if l <= 0.003_130_8 {
            12.92 * l
        } else {
            1.055 * l.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    })
}

/// Each band's share of the garment's area, a face in the band of its corners' mean clearance.
pub fn area_shares(mesh: &crate::geom::mesh::TriMesh, gap: &[f32]) -> [f64; 5] {
    let mut area = [0.0f64; 5];
    for (f, t) in mesh.triangles.iter().enumerate() {
        let g = t.iter().map(|&v| gap[v as usize]).sum::<f32>() / 3.0;
        area[band_of(g)] += mesh.face_area(f) as f64;
    }
    let total: f64 = area.iter().sum();
    area.map(|a| if total > 0.0 { a / total } else { 0.0 })
}

/// The gap map as face groups, one a band (named as [`GapBand::group`]), a face in the band of
/// its corners' mean clearance: the groups `dress --gap-map` writes to the GLB.
pub fn band_groups(mesh: &crate::geom::mesh::TriMesh, gap: &[f32]) -> Vec<crate::geom::FaceGroup> {
    let band_of_face: Vec<usize> = mesh
        .triangles
        .iter()
        .map(|t| band_of(t.iter().map(|&v| gap[v as usize]).sum::<f32>() / 3.0))
        .collect();
    GAP_BANDS
        .iter()
        .enumerate()
        .map(|(i, b)| crate::geom::FaceGroup {
            name: b.group.to_string(),
            faces: (0..mesh.triangles.len() as u32)
                .filter(|&f| band_of_face[f as usize] == i)
                .collect(),
        })
        .collect()
}

/// The legend as SVG: a swatch, the band and its share of the garment for each band.
pub fn legend_svg(shares: &[f64; 5]) -> String {
    let mut s = String::from(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="260" height="200" viewBox="0 0 260 200"><rect width="260" height="200" fill="#fbf7f0"/><text x="14" y="26" font-size="15" fill="#3a2418">松紧 · gap to the skin</text>"##,
    );
    for (i, (b, share)) in GAP_BANDS.iter().zip(shares).enumerate() {
        let [r, g, bl] = srgb8(b.colour);
        let y = 44 + i as i32 * 30;
        s.push_str(&format!(
            r##"<rect x="14" y="{y}" width="30" height="20" fill="#{r:02x}{g:02x}{bl:02x}"/><text x="54" y="{}" font-size="13" fill="#3a2418">{}  ·  {:.0} %</text>"##,
            y + 15,
            // The museum's font subset has no en dash.
            b.label
                .replace('<', "&lt;")
                .replace('>', "&gt;")
                .replace('–', "-"),
            share * 100.0
        ));
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bands by their bounds; inside the skin is tightest; sRGB of white and black.
    #[test]
    fn clearances_fall_in_their_bands() {
        assert_eq!(band_of(-0.01), 0);
        assert_eq!(band_of(0.0049), 0);
        assert_eq!(band_of(0.005), 1);
        assert_eq!(band_of(0.029), 2);
        assert_eq!(band_of(0.059), 3);
        assert_eq!(band_of(0.5), 4);
        assert_eq!(srgb8([1.0, 0.0, 0.5, 1.0]), [255, 0, 188]);
        let svg = legend_svg(&[0.1, 0.2, 0.3, 0.25, 0.15]);
        assert!(svg.contains("30 %") && svg.contains("&gt; 60 mm") && svg.contains("&lt; 5 mm"));
        // It renders, and is not blank.
        let png = crate::picture::svg_to_png(&svg, 1.0).unwrap();
        let stats = crate::picture::picture_stats(&png).unwrap();
        assert_eq!((stats.width, stats.height), (260, 200));
        assert!(stats.luminance_std > 8.0, "{stats:?}");
    }
}
