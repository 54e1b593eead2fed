//! Checks on rendered pictures (PNG bytes): is it blank, and how much of it shows a colour. Used
//! by `check-picture`, CI and the screenshot tests, so a broken renderer cannot pass unseen.

use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct PictureStats {
    pub width: u32,
    pub height: u32,
    /// Standard deviation of luminance (0–255): a blank or single-colour frame is near 0.
    pub luminance_std: f64,
    /// Share of pixels in each named colour class.
    pub blue_cloth: f64,
    pub black_cloth: f64,
    pub grey_cloth: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error("the picture is not a readable PNG: {0}")]
    Decode(String),
}

/// An 8-bit RGB(A) PNG decoded: width, height, channels, samples.
fn decode(bytes: &[u8]) -> Result<(u32, u32, usize, Vec<u8>), PictureError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| PictureError::Decode(e.to_string()))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| PictureError::Decode("the image is too large".into()))?;
    let mut buf = vec![0u8; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| PictureError::Decode(e.to_string()))?;
    let channels = info.color_type.samples();
    let px = (info.width * info.height) as usize;
    if channels < 3 || px == 0 {
        return Err(PictureError::Decode("expected a colour image".into()));
    }
    buf.truncate(px * channels);
    Ok((info.width, info.height, channels, buf))
}

/// The mean absolute difference of two pictures' RGB values (0–255): two views of the museum
/// differ by tens; the same frame twice by nothing. Pictures of different sizes differ wholly.
pub fn mean_difference(a: &[u8], b: &[u8]) -> Result<f64, PictureError> {
    let (wa, ha, ca, pa) = decode(a)?;
    let (wb, hb, cb, pb) = decode(b)?;
    if (wa, ha) != (wb, hb) {
        return Ok(255.0);
    }
    let total: u64 = pa
        .chunks_exact(ca)
        .zip(pb.chunks_exact(cb))
        .map(|(x, y)| {
            (0..3)
                .map(|k| (x[k] as i32 - y[k] as i32).unsigned_abs() as u64)
                .sum::<u64>()
        })
        .sum();
    Ok(total as f64 / (3.0 * (wa * ha) as f64))
}

/// Decodes an 8-bit RGB(A) PNG and measures it.
pub fn picture_stats(bytes: &[u8]) -> Result<PictureStats, PictureError> {
    let (width, height, channels, buf) = decode(bytes)?;
    let px = (width * height) as usize;
    let (mut sum, mut sum2) = (0f64, 0f64);
    let (mut blue, mut black, mut grey) = (0usize, 0usize, 0usize);
    for p in buf[..px * channels].chunks_exact(channels) {
        let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
        let l = 0.2126 * r as f64 + 0.7152 * g as f64 + 0.0722 * b as f64;
        sum += l;
        sum2 += l * l;
        // Hakka indigo: clearly bluer than red and green, and darker than the sky.
        if b > r + 30 && b > g + 8 && b < 200 && b > 35 {
            blue += 1;
        }
        if r.max(g).max(b) < 28 {
            black += 1;
        }
        if (r - g).abs() < 10 && (g - b).abs() < 12 && (60..140).contains(&g) {
            grey += 1;
        }
    }
    let n = px as f64;
    let mean = sum / n;
    Ok(PictureStats {
        width,
        height,
        luminance_std: (sum2 / n - mean * mean).max(0.0).sqrt(),
        blue_cloth: blue as f64 / n,
        black_cloth: black as f64 / n,
        grey_cloth: grey as f64 / n,
    })
}

/// The Chinese and Latin font the museum draws its words in (Noto Sans CJK SC, a GB2312 subset,
/// SIL Open Font License; see assets/fonts).
pub const CJK_FONT: &[u8] = include_bytes!("../assets/fonts/NotoSansSC-Subset.otf");

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("the drawing could not be read: {0}")]
    Parse(String),
    #[error("the drawing is {0}×{1} pixels; nothing that size can be rendered")]
    Size(u32, u32),
    #[error("the picture could not be encoded: {0}")]
    Encode(String),
}

/// Renders an SVG drawing (charts, pattern sheets) to PNG bytes at `scale` pixels per SVG unit,
/// its text set in `CJK_FONT`.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, RenderError> {
    encode(render_svg(svg, |_, _| scale)?)
}

/// As `svg_to_png`, scaled so the longer side is `max_side` pixels (or less).
pub fn svg_to_png_fit(svg: &str, max_side: f32) -> Result<Vec<u8>, RenderError> {
    encode(render_svg(svg, |w, h| (max_side / w.max(h)).min(4.0))?)
}

/// As `svg_to_png_fit`, as (width, height, premultiplied RGBA pixels) for a texture.
pub fn svg_to_rgba_fit(svg: &str, max_side: f32) -> Result<(u32, u32, Vec<u8>), RenderError> {
    let p = render_svg(svg, |w, h| (max_side / w.max(h)).min(4.0))?;
    Ok((p.width(), p.height(), p.take()))
}

fn encode(pixmap: resvg::tiny_skia::Pixmap) -> Result<Vec<u8>, RenderError> {
    pixmap
        .encode_png()
        .map_err(|e| RenderError::Encode(e.to_string()))
}

fn render_svg(
    svg: &str,
    scale_for: impl Fn(f32, f32) -> f32,
) -> Result<resvg::tiny_skia::Pixmap, RenderError> {
    let mut opt = resvg::usvg::Options {
        font_family: "Noto Sans CJK SC".into(),
        ..Default::default()
    };
    opt.fontdb_mut().load_font_data(CJK_FONT.to_vec());
    let db = opt.fontdb_mut();
    db.set_sans_serif_family("Noto Sans CJK SC");
    let tree =
        resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| RenderError::Parse(e.to_string()))?;
    let size = tree.size();
    let scale = scale_for(size.width(), size.height());
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    if w == 0 || h == 0 || w > 16_384 || h > 16_384 {
        return Err(RenderError::Size(w, h));
    }
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or(RenderError::Size(w, h))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_of(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut e = png::Encoder::new(&mut out, w, h);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        e.write_header().unwrap().write_image_data(rgb).unwrap();
        out
    }

    /// Black against half white differs by half the range; a picture from itself by nothing;
    /// pictures of different sizes wholly.
    #[test]
    fn pictures_differ_as_their_pixels_do() {
        let black = png_of(4, 2, &[0; 24]);
        let mut half = vec![0u8; 24];
        half[..12].fill(255);
        let half = png_of(4, 2, &half);
        assert!((mean_difference(&black, &half).unwrap() - 127.5).abs() < 1e-9);
        assert_eq!(mean_difference(&half, &half).unwrap(), 0.0);
        assert_eq!(
            mean_difference(&black, &png_of(2, 2, &[0; 12])).unwrap(),
            255.0
        );
        assert!(mean_difference(&black, b"not a png").is_err());
    }
}
