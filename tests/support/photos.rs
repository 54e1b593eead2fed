//! Photos drawn for the tests of garments made from photos: PNG bytes of a picture, and of a
//! long-sleeved top laid flat on a plain background.

/// An RGB PNG of `w` × `h` pixels, each from `colour(x, y)`.
pub fn png_of(w: usize, h: usize, colour: impl Fn(usize, usize) -> [u8; 3]) -> Vec<u8> {
    let mut data = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        for x in 0..w {
            data.extend_from_slice(&colour(x, y));
        }
    }
    let mut out = Vec::new();
    {
        let mut e = png::Encoder::new(&mut out, w as u32, h as u32);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        e.write_header().unwrap().write_image_data(&data).unwrap();
    }
    out
}

/// A top laid flat, 4 px per cm on light grey, in `cloth`: body 50 cm wide and 60 long, sleeves
/// 50 out each side and 18 deep, a round neck 16 wide and `neck` cm deep; `mirror`: seen from
/// behind. 700 × 340 pixels.
pub fn drawn_top(neck: f64, mirror: bool, cloth: [u8; 3]) -> Vec<u8> {
    png_of(700, 340, |px, py| {
        let (x, y) = ((px as f64 - 50.0) / 4.0, (py as f64 - 50.0) / 4.0);
        let x = if mirror { 150.0 - x } else { x };
        let body = (50.0..100.0).contains(&x) && (0.0..60.0).contains(&y);
        let sleeves = (0.0..150.0).contains(&x) && (0.0..18.0).contains(&y);
        let neck_hole = ((x - 75.0) / 8.0).powi(2) + (y / neck).powi(2) < 1.0;
        if (body || sleeves) && !neck_hole {
            cloth
        } else {
            [240, 240, 240]
        }
    })
}
