//! The cardigan's made parts beyond its body cloth: the collar (stand or flat) and the disc buttons in their pairs.

use super::*;

/// The collar band grown from the neckline (the boundary run on the neck hole).
pub(super) fn make_collar(shell: &Shell, cloth: &TriMesh, kind: Collar) -> TriMesh {
    let on_hole = |p: Vec3| {
        let d = Vec2::new(p.x, p.z - shell.neck_centre.y) / shell.neck_radii;
        ((1.0 - d.length()) * shell.neck_radii.x).abs() < 2e-3 && p.y > shell.neck_floor
    };
    let mut best: Vec<u32> = Vec::new();
    for lp in cloth.boundary_loops() {
        let n = lp.len();
        let marks: Vec<bool> = lp
            .iter()
            .map(|&v| on_hole(cloth.positions[v as usize]))
            .collect();
        if marks.iter().all(|&m| m) {
            best = lp.clone();
            break;
        }
        let Some(start) = (0..n).find(|&i| !marks[i]) else {
            continue;
        };
        let mut run: Vec<u32> = Vec::new();
        for k in 1..=n {
            let i = (start + k) % n;
            if marks[i] {
                run.push(lp[i]);
            } else {
                if run.len() > best.len() {
                    best = run.clone();
                }
                run.clear();
            }
        }
    }
    // Keep the neckline going one way round the neck: boundary vertices where the placket meets
    // the hole can step back, and a band grown from a run that doubles back would fold.
    let angle = |v: u32| {
        let p = cloth.positions[v as usize];
        p.x.atan2(p.z - shell.neck_centre.y)
    };
    let mut unwrapped: Vec<(u32, f32)> = Vec::with_capacity(best.len());
    for &v in &best {
        let mut a = angle(v);
        if let Some(&(_, prev)) = unwrapped.last() {
            while a - prev > std::f32::consts::PI {
                a -= std::f32::consts::TAU;
            }
            while a - prev < -std::f32::consts::PI {
                a += std::f32::consts::TAU;
            }
        }
        unwrapped.push((v, a));
    }
    let dir = match (unwrapped.first(), unwrapped.last()) {
        (Some(f), Some(l)) if l.1 < f.1 => -1.0,
        _ => 1.0,
    };
    // The bottom row follows the neckline vertex for vertex (so the collar's seam matches it);
    // where the neckline steps back round the neck, the rows above take the point midway between
    // the neighbours that go on round, so the band cannot fold.
    let forward = |i: usize| i == 0 || (unwrapped[i].1 - unwrapped[i - 1].1) * dir > 1e-4;
    let best: Vec<u32> = unwrapped.iter().map(|&(v, _)| v).collect();
    let mut m = TriMesh {
        uvs: Some(Vec::new()),
        ..Default::default()
    };
    if best.len() < 3 {
        return m;
    }
    const ROWS: usize = 3;
    let n = best.len();
    let exact: Vec<Vec3> = best.iter().map(|&v| cloth.positions[v as usize]).collect();
    let smooth: Vec<Vec3> = (0..n)
        .map(|i| {
            if forward(i) && (i + 1 == n || forward(i + 1)) {
                exact[i]
            } else {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                0.5 * (exact[a] + exact[b])
            }
        })
        .collect();
    for row in 0..=ROWS {
        let t = row as f32 / ROWS as f32;
        let base = if row == 0 { &exact } else { &smooth };
        for (i, &p) in base.iter().enumerate() {
            let radial = Vec3::new(p.x, 0.0, p.z - shell.neck_centre.y).normalize_or_zero();
            // The band starts 1 mm above the neckline: a separate piece, as a sewn collar is.
            let p = p + Vec3::Y * 0.001;
            let q = match kind {
                Collar::Stand => p + Vec3::Y * (COLLAR_HEIGHT * t) - radial * (0.005 * t),
                _ => p + radial * (FLAT_COLLAR_WIDTH * t) + Vec3::Y * (0.010 * t * (1.0 - 0.5 * t)),
            };
            m.positions.push(q);
            m.uvs
                .as_mut()
                .expect("uvs")
                .push(Vec2::new(i as f32 / (n - 1) as f32, t));
        }
    }
    let id = |row: usize, i: usize| (row * n + i) as u32;
    for row in 0..ROWS {
        for i in 0..n - 1 {
            m.triangles
                .push([id(row, i + 1), id(row, i), id(row + 1, i)]);
            m.triangles
                .push([id(row, i + 1), id(row + 1, i), id(row + 1, i + 1)]);
        }
    }
    m.groups = vec![FaceGroup {
        name: "collar".into(),
        faces: (0..m.triangles.len() as u32).collect(),
    }];
    m.normals = None;
    m
}

/// Six pairs of disc buttons (盘扣) along the placket: three on the slant, three down the side.
pub(super) fn make_buttons(shell: &Shell) -> TriMesh {
    let l = shell.body.levels;
    let r = shell.placket_r;
    let mut spots: Vec<(f32, f32)> = Vec::new();
    // Along the slant: near the neck, mid-chest, under the arm.
    // The top button sits 2.2 cm below the neck hole, wherever the neckline falls on this body.
    let top_th = 0.16;
    let mut top_y = l.neck - 0.03;
    while top_y > l.chest + 0.1 {
        let p = shell.surface_point(top_th, top_y);
        let d = Vec2::new(p.x, p.z - shell.neck_centre.y) / shell.neck_radii;
        if (1.0 - d.length()) * shell.neck_radii.x < -0.022 {
            break;
        }
        top_y -= 0.004;
    }
    // The sleeves are cut in one with the body, blended into it, so under the arm the sleeve's
    // cloth reaches down well below the armpit: a button there goes no higher than where the
    // cloth, met from the torso's axis, is the body's own (within 5 mm of the torso's surface,
    // out of the curve of the blend, where a flat disc would cut into it).
    let off_sleeves = |th: f32, mut y: f32| {
        while y > l.waist {
            let p = shell.surface_point(th, y);
            if !shell.is_sleeve(0, p) && !shell.is_sleeve(1, p) && shell.torso_value(p) < 0.005 {
                break;
            }
            y -= 0.005;
        }
        y
    };
    for &(s, y) in &[
        (top_th * r, top_y),
        (0.55 * r, l.chest + 0.055),
        (1.2 * r, off_sleeves(1.2, l.armpit - 0.01)),
    ] {
        spots.push((s / r, y));
    }
    let side = std::f32::consts::FRAC_PI_2;
    let side_top = off_sleeves(side, l.armpit - 0.12);
    let span = side_top - (shell.hem + 0.08);
    for k in 0..3 {
        spots.push((side, side_top - span * k as f32 / 2.0));
    }
    let mut out = TriMesh {
        uvs: Some(Vec::new()),
        ..Default::default()
    };
    let f = |p: Vec3| shell.value(p);
    for &(th, y) in &spots {
        let p = shell.surface_point(th, y);
        let n = gradient(&f, p, 1e-4).normalize_or(Vec3::Z);
        // The placket runs roughly along the local direction of decreasing θ-and-y; across it:
        let q = shell.surface_point(th + 0.02, y - 0.01);
        let along = (q - p).normalize_or(Vec3::Y);
        let across = n.cross(along).normalize_or(Vec3::X);
        for side in [-1.0f32, 1.0] {
            // Each disc of the pair lies on the cloth at its own spot, tangent there (where the
            // cloth turns round the side, one tangent plane for both would cut into it).
            let mut q = p + across * (0.011 * side);
            let mut m = n;
            if th > 1.0 {
                for _ in 0..4 {
                    let g = gradient(&f, q, 1e-4);
                    q -= g * (f(q) / g.length_squared().max(1e-12));
                }
                m = gradient(&f, q, 1e-4).normalize_or(n);
            }
            let centre = q + m * (0.0035 + 0.0015);
            out.append(&disc(centre, m, 0.0065, 0.003, 12));
        }
    }
    let nv = out.positions.len();
    out.uvs = Some(vec![Vec2::ZERO; nv]);
    out.groups = vec![FaceGroup {
        name: "buttons".into(),
        faces: (0..out.triangles.len() as u32).collect(),
    }];
    out
}

/// A closed disc (flat cylinder) centred at `c` with axis `n`.
pub(super) fn disc(c: Vec3, n: Vec3, radius: f32, thickness: f32, sides: usize) -> TriMesh {
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let mut p = Vec::new();
    for h in [-0.5f32, 0.5] {
        for s in 0..sides {
            let a = std::f32::consts::TAU * s as f32 / sides as f32;
            p.push(c + n * (h * thickness) + (u * a.cos() + v * a.sin()) * radius);
        }
    }
    let (bot, top) = (p.len() as u32, p.len() as u32 + 1);
    p.push(c - n * (0.5 * thickness));
    p.push(c + n * (0.5 * thickness));
    let s = sides as u32;
    let mut t = Vec::new();
    for i in 0..s {
        let j = (i + 1) % s;
        t.push([i, j, s + j]);
        t.push([i, s + j, s + i]);
        t.push([bot, j, i]);
        t.push([top, s + i, s + j]);
    }
    TriMesh::new(p, t)
}
