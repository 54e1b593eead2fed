use super::*;

#[test]
fn a_rectangles_outline_runs_round_its_pixels() {
    let (w, h) = (12usize, 9usize);
    let mask: Vec<bool> = (0..w * h)
        .map(|i| (3..9).contains(&(i % w)) && (2..6).contains(&(i / w)))
        .collect();
    let poly = trace(&mask, w, h);
    // 6 × 4 pixels: 20 pixel edges, enclosing 24 (y down: clockwise, negative area).
    assert_eq!(poly.len(), 20);
    assert!((crate::geom::slice::polygon_area(&poly).abs() - 24.0).abs() < 1e-9);
    let up = upright(&poly, 0.4);
    let (lo, hi) = up.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), q| (lo.min(*q), hi.max(*q)),
    );
    assert!((hi.y - lo.y - 0.4).abs() < 1e-9 && lo.y.abs() < 1e-9);
    assert!((hi.x - lo.x - 0.6).abs() < 1e-9 && (hi.x + lo.x).abs() < 1e-9);
    assert!(crate::geom::slice::polygon_area(&up) > 0.0);
}

#[test]
fn the_photos_colour_becomes_linear_as_a_material_takes_it() {
    let r = |colour| PhotoReport {
        corners_front: 0,
        corners_back: 0,
        matched: 0,
        edges: Vec::new(),
        flat_width: 0.0,
        flat_length: 0.0,
        colour,
        area_ratio: 1.0,
    };
    assert_eq!(r([0, 255, 10]).linear_colour()[..2], [0.0, 1.0]);
    // sRGB 128 is 21.6 % linear; 10 is on the straight foot, 10 / 255 / 12.92.
    let c = r([128, 10, 0]).linear_colour();
    assert!((c[0] - 0.2158605).abs() < 1e-6 && (c[1] - 10.0 / 255.0 / 12.92).abs() < 1e-7);
}

/// An L of pixels: its concave corner turns right, its five others left.
#[test]
fn corners_are_where_the_outline_turns() {
    let (w, h) = (60usize, 60usize);
    let mask: Vec<bool> = (0..w * h)
        .map(|i| {
            let (x, y) = (i % w, i / w);
            (10..50).contains(&x) && (10..50).contains(&y) && !(x >= 30 && y < 30)
        })
        .collect();
    let up = upright(&trace(&mask, w, h), 0.4);
    let step = 0.005;
    let outline = resample(&up, step);
    let t = turning(&outline, step);
    let c = corners(&t, step);
    assert_eq!(c.len(), 6, "{c:?}");
    assert_eq!(c.iter().filter(|&&i| t[i] < 0.0).count(), 1);
}
