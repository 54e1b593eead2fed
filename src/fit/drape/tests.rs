use super::*;

fn turn_wing(p: [DVec3; 4], angle: f64) -> [DVec3; 4] {
    let axis = (p[3] - p[2]).normalize();
    let q = glam::DQuat::from_axis_angle(axis, angle);
    let mut out = p;
    out[0] = p[2] + q * (p[0] - p[2]);
    out
}

/// The bending weights vanish on the flat hinge and on any rigid motion of it, and a wing
/// turned by δ about the edge moves the curvature vector by |e| δ.
#[test]
fn bending_weights_measure_the_bend() {
    let flat = [
        DVec3::new(0.3, 0.7, 0.0),
        DVec3::new(0.8, -0.4, 0.0),
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(1.2, 0.1, 0.0),
    ];
    let k = bending_weights(flat).unwrap();
    assert!(curvature(flat, &k).length() < 1e-12);
    let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
    let moved = flat.map(|p| q * p + DVec3::new(4.0, -2.0, 7.0));
    assert!(curvature(moved, &k).length() < 1e-9);
    let len = (flat[3] - flat[2]).length();
    for delta in [1e-3, 1e-2, 0.1] {
        let c = curvature(turn_wing(flat, delta), &k).length();
        assert!(
            (c / (len * delta) - 1.0).abs() < 0.01,
            "δ {delta}: {c} against {}",
            len * delta
        );
    }
    // Folded the other way, the curvature along the hinge's normal changes sign.
    let up = turn_wing(flat, 0.2);
    let down = turn_wing(flat, -0.2);
    let s = |p| curvature(p, &k).dot(hinge_normal(p));
    assert!(s(up) * s(down) < 0.0, "{} {}", s(up), s(down));
    // A wing on the edge's line has no weights.
    let mut needle = flat;
    needle[0] = DVec3::new(0.5, 0.0, 0.0);
    needle[3] = DVec3::new(1.2, 0.0, 0.0);
    assert!(bending_weights(needle).is_none());
}

/// A sheet (5 mm grid) with a slit cut up from its middle: the slit's two edges, `gap`
/// apart, are separate rim vertices above the slit's foot. Returns the sheet and, for each
/// row above the foot, the two vertices facing each other across the slit.
fn slit_sheet(gap: f32) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<(u32, u32)>) {
    let (n, h, s, foot) = (41usize, 0.005f32, 20usize, 10usize);
    let mut x = Vec::new();
    let mut id = vec![vec![0u32; n]; n];
    for (j, row) in id.iter_mut().enumerate() {
        for (i, v) in row.iter_mut().enumerate() {
            let shift = if i == s && j > foot { -gap / 2.0 } else { 0.0 };
            *v = x.len() as u32;
            x.push(Vec3::new(i as f32 * h + shift, j as f32 * h, 0.0));
        }
    }
    // The right edge of the slit: a second vertex beside each left-edge one.
    let mut twin = vec![None; n];
    let mut facing = Vec::new();
    for (j, t) in twin.iter_mut().enumerate().skip(foot + 1) {
        *t = Some(x.len() as u32);
        facing.push((id[j][s], x.len() as u32));
        x.push(Vec3::new(s as f32 * h + gap / 2.0, j as f32 * h, 0.0));
    }
    let at = |i: usize, j: usize, right: bool| match twin[j] {
        Some(t) if i == s && right => t,
        _ => id[j][i],
    };
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let right = i >= s;
            let (a, b) = (at(i, j, right), at(i + 1, j, right));
            let (c, d) = (at(i, j + 1, right), at(i + 1, j + 1, right));
            triangles.push([a, b, d]);
            triangles.push([a, d, c]);
        }
    }
    (x, triangles, facing)
}

/// A narrow slit is held closed edge to edge, at its width, wherever its two edges are far
/// apart along the cloth (not next to the slit's foot, where the way round is short); a
/// wide opening and the sheet's outer rim are left alone.
#[test]
fn a_placket_slit_is_held_as_it_lies() {
    let gap = 0.004;
    let (x, triangles, facing) = slit_sheet(gap);
    let ties = placket_closed(&x, &triangles);
    let middle = 0.1;
    for &([a, b], d) in &ties {
        let (p, q) = (x[a as usize], x[b as usize]);
        assert!(
            (p.x - middle) * (q.x - middle) < 0.0,
            "tie {p}–{q} is not across the slit"
        );
        assert!((d - p.distance(q) as f64).abs() < 1e-6 && d <= PLACKET_REACH as f64);
    }
    // Along the cloth, the way round the foot is over three times the gap from the second
    // row up: each of those rows is tied straight across.
    let straight = |&(l, r): &(u32, u32)| {
        ties.iter()
            .any(|&(t, d)| t == [l.min(r), l.max(r)] && (d - gap as f64).abs() < 1e-6)
    };
    assert!(!straight(&facing[0]));
    assert!(facing[1..].iter().all(straight), "{ties:?}");
    // A slot two cells (10 mm) wide cut up the same sheet: an opening, not a placket.
    let (n, h) = (41usize, 0.005f32);
    let x: Vec<Vec3> = (0..n * n)
        .map(|k| Vec3::new((k % n) as f32 * h, (k / n) as f32 * h, 0.0))
        .collect();
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            if (20..22).contains(&i) && j >= 10 {
                continue;
            }
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
            triangles.extend([[a, b, d], [a, d, c]]);
        }
    }
    assert!(placket_closed(&x, &triangles).is_empty());
}

/// A point's foot on a triangle: its barycentric weights (the corners' own are the unit
/// weights), the unit normal and the signed height; beside the triangle, no foot.
#[test]
fn a_point_over_a_triangle_has_its_foot_and_height() {
    let t = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    for (i, c) in t.iter().enumerate() {
        let (w, _, d) = layers::over(*c + DVec3::Z * 0.5, t).unwrap();
        assert!((w[i] - 1.0).abs() < 1e-12 && d == 0.5, "{w:?} {d}");
    }
    let (w, n, d) = layers::over(DVec3::new(0.5, 0.25, -0.003), t).unwrap();
    assert!(
        (w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.25).abs() < 1e-12 && (w[2] - 0.25).abs() < 1e-12
    );
    assert!((n - DVec3::Z).length() < 1e-12 && (d + 0.003).abs() < 1e-12);
    // Beside the triangle in its own plane, or past an edge by more than a twentieth.
    assert!(layers::over(DVec3::new(1.5, 1.0, 0.0), t).is_none());
    assert!(layers::over(DVec3::new(-0.2, 0.5, 0.001), t).is_none());
    assert!(layers::over(DVec3::new(-0.01, 0.5, 0.001), t).is_some());
}

/// The edges' and hinges' passes on whole positions (where this processor has them) move a
/// crumpled sheet's vertices as the scalar passes do, to the rounding of fused multiply-adds.
#[test]
fn the_passes_on_whole_positions_are_the_scalar_passes() {
    let (n, h) = (30usize, 0.01f32);
    let mut positions = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (u, v) = (i as f32 * h, j as f32 * h);
            positions.push(Vec3::new(u, v, 0.02 * (37.0 * u).sin() * (23.0 * v).cos()));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n as u32 - 1 {
        for i in 0..n as u32 - 1 {
            let a = j * n as u32 + i;
            triangles.push([a, a + 1, a + n as u32 + 1]);
            triangles.push([a, a + n as u32 + 1, a + n as u32]);
        }
    }
    let sheet = TriMesh::new(positions, triangles);
    let mut cloth = Cloth::new(&sheet, &DrapeParams::default()).unwrap();
    // Stretched and bent away from its rest: every step corrects something.
    for (i, p) in cloth.x.iter_mut().enumerate() {
        *p = DVec3::new(
            p.x * 1.05,
            p.y * 0.97,
            p.z + 0.003 * ((i * 7919) % 13) as f64,
        );
    }
    cloth.prepare(1e6);
    assert!(cloth.edge_steps.len() > 2000 && cloth.hinge_steps.len() > 2000);
    let mut scalar = cloth.x.clone();
    super::simd::edge_pass(&mut scalar, &cloth.edge_steps);
    super::simd::hinge_pass(&mut scalar, &cloth.hinge_steps);
    let moved = scalar
        .iter()
        .zip(&cloth.x)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f64::max);
    assert!(
        moved > 1e-4,
        "the passes moved the sheet by {moved} m at most"
    );
    if !super::simd::available() {
        eprintln!("this processor has no AVX2 and FMA: the scalar passes are the only ones");
        return;
    }
    #[cfg(target_arch = "x86_64")]
    {
        cloth.solve_edges();
        cloth.solve_hinges();
        let apart = scalar
            .iter()
            .zip(&cloth.x)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0, f64::max);
        assert!(apart < 1e-12, "the two passes differ by {apart} m");
    }
}
