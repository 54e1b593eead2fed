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

/// Decodes an 8-bit RGB(A) PNG and measures it.
pub fn picture_stats(bytes: &[u8]) -> Result<PictureStats, PictureError> {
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
        width: info.width,
        height: info.height,
        luminance_std: (sum2 / n - mean * mean).max(0.0).sqrt(),
        blue_cloth: blue as f64 / n,
        black_cloth: black as f64 / n,
        grey_cloth: grey as f64 / n,
    })
}
