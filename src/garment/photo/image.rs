//! The photos as pictures: decoded (size-checked), the garment told from its plain background, and its colours.

use super::*;

/// The most pixels a photo may have (a 4000 × 3000 camera picture).
pub(super) const MAX_PIXELS: usize = 12_000_000;

/// An 8-bit RGB picture.
pub(super) struct Picture {
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) rgb: Vec<[u8; 3]>,
}

pub(super) fn decode(bytes: &[u8], which: &'static str) -> Result<Picture, PhotoError> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| PhotoError::Decode(which, e.to_string()))?;
    let (w, h) = (reader.info().width as usize, reader.info().height as usize);
    if w * h > MAX_PIXELS {
        return Err(PhotoError::Decode(
            which,
            format!("{w}×{h} pixels is more than needed: scale it to 12 megapixels or fewer"),
        ));
    }
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| PhotoError::Decode(which, e.to_string()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    if w < 16 || h < 16 {
        return Err(PhotoError::Decode(
            which,
            format!("{w}×{h} pixels is too small"),
        ));
    }
    let rgb = (0..w * h)
        .map(|i| {
            let p = &buf[i * channels..(i + 1) * channels];
            match channels {
                1 | 2 => [p[0]; 3],
                _ => [p[0], p[1], p[2]],
            }
        })
        .collect();
    Ok(Picture {
        width: w,
        height: h,
        rgb,
    })
}

/// The garment's pixels: those far in colour from the background (the median of the picture's
/// border), the largest 4-connected piece of them, its holes filled.
pub(super) fn garment_mask(pic: &Picture, which: &'static str) -> Result<Vec<bool>, PhotoError> {
    let (w, h) = (pic.width, pic.height);
    let mut border: Vec<[u8; 3]> = Vec::new();
    for x in 0..w {
        border.push(pic.rgb[x]);
        border.push(pic.rgb[(h - 1) * w + x]);
    }
    for y in 0..h {
        border.push(pic.rgb[y * w]);
        border.push(pic.rgb[y * w + w - 1]);
    }
    let median = |k: usize| {
        let mut v: Vec<u8> = border.iter().map(|c| c[k]).collect();
        v.sort_unstable();
        v[v.len() / 2] as f64
    };
    let bg = [median(0), median(1), median(2)];
    let dist = |c: &[u8; 3]| {
        ((c[0] as f64 - bg[0]).powi(2)
            + (c[1] as f64 - bg[1]).powi(2)
            + (c[2] as f64 - bg[2]).powi(2))
        .sqrt()
    };
    // The threshold: well above the background's own spread (its median, so garment pixels on
    // the border, refused below, cannot raise it).
    let mut spread: Vec<f64> = border.iter().map(dist).collect();
    spread.sort_by(f64::total_cmp);
    let threshold = (4.0 * spread[spread.len() / 2]).max(40.0);
    let fg: Vec<bool> = pic.rgb.iter().map(|c| dist(c) > threshold).collect();
    // The largest piece.
    let mut label = vec![u32::MAX; w * h];
    let (mut best, mut best_size) = (u32::MAX, 0usize);
    let mut stack = Vec::new();
    let mut next = 0u32;
    for start in 0..w * h {
        if !fg[start] || label[start] != u32::MAX {
            continue;
        }
        let mut size = 0;
        label[start] = next;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            let mut visit = |j: usize| {
                if fg[j] && label[j] == u32::MAX {
                    label[j] = next;
                    stack.push(j);
                }
            };
            if x > 0 {
                visit(i - 1);
            }
            if x + 1 < w {
                visit(i + 1);
            }
            if y > 0 {
                visit(i - w);
            }
            if y + 1 < h {
                visit(i + w);
            }
        }
        if size > best_size {
            (best, best_size) = (next, size);
        }
        next += 1;
    }
    if best_size < (w * h) / 100 {
        return Err(PhotoError::NoGarment(which));
    }
    let piece: Vec<bool> = label.iter().map(|&l| l == best).collect();
    // Holes: what the background does not reach from the border.
    let mut outside = vec![false; w * h];
    let mut stack: Vec<usize> = Vec::new();
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        if (x == 0 || y == 0 || x + 1 == w || y + 1 == h) && !piece[i] {
            outside[i] = true;
            stack.push(i);
        }
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i % w, i / w);
        for (ok, j) in [
            (x > 0, i.wrapping_sub(1)),
            (x + 1 < w, i + 1),
            (y > 0, i.wrapping_sub(w)),
            (y + 1 < h, i + w),
        ] {
            if ok && !piece[j] && !outside[j] {
                outside[j] = true;
                stack.push(j);
            }
        }
    }
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        if piece[i] && (x == 0 || y == 0 || x + 1 == w || y + 1 == h) {
            return Err(PhotoError::Cropped(which));
        }
    }
    Ok(outside.iter().map(|&o| !o).collect())
}

/// The garment's median colour in a picture, over its mask.
pub(super) fn colours_of(pic: &Picture, mask: &[bool]) -> Vec<[u8; 3]> {
    pic.rgb
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(c, _)| *c)
        .step_by(7)
        .collect()
}
