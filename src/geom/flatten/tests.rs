use super::*;
use glam::Vec3;

/// A strip of a cylinder (developable): it unrolls to a rectangle π r/2 wide, edges kept.
#[test]
fn a_cylinder_strip_unrolls_to_its_rectangle() {
    let (r, h) = (0.12f32, 0.3f32);
    let (nu, nv) = (24, 12);
    let mut pos = Vec::new();
    for j in 0..=nv {
        for i in 0..=nu {
            let th = std::f32::consts::FRAC_PI_2 * i as f32 / nu as f32;
            pos.push(Vec3::new(
                r * th.cos(),
                h * j as f32 / nv as f32,
                r * th.sin(),
            ));
        }
    }
    let id = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            tris.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
            tris.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
        }
    }
    let m = TriMesh::new(pos, tris);
    let f = flatten(&m).unwrap();
    assert!(
        f.mean_abs_edge_deviation < 1e-3,
        "{}",
        f.mean_abs_edge_deviation
    );
    // The unrolled width is the polygon's length round the quarter circle.
    let width = f.uv[id(0, 0) as usize].distance(f.uv[id(nu, 0) as usize]);
    let chord = 2.0 * r * (std::f32::consts::FRAC_PI_4 / nu as f32).sin() * nu as f32;
    assert!((width - chord).abs() / chord < 2e-3, "{width} vs {chord}");
    let height = f.uv[id(0, 0) as usize].distance(f.uv[id(0, nv) as usize]);
    assert!((height - h).abs() / h < 2e-3, "{height}");
}

/// The start alone (faces unfolded, one global step, no rounds) already lays a developable
/// strip flat with its lengths; on a curved piece (a cap of a sphere) it cannot, and the
/// rounds lower the deviation.
#[test]
fn unfolding_is_exact_on_a_developable_strip_and_the_rounds_improve_a_curved_cap() {
    let strip = |bend: f32| {
        let (nu, nv) = (20, 10);
        let mut pos = Vec::new();
        for j in 0..=nv {
            for i in 0..=nu {
                let (u, v) = (i as f32 / nu as f32 - 0.5, j as f32 / nv as f32 - 0.5);
                // bend 0: a cylinder (developable); otherwise a sphere's cap.
                let th = 1.2 * u;
                let ph = 1.2 * v * bend;
                let r = 0.2;
                pos.push(if bend == 0.0 {
                    Vec3::new(r * th.sin(), 0.3 * v, r * th.cos())
                } else {
                    Vec3::new(
                        r * th.sin() * ph.cos(),
                        r * ph.sin(),
                        r * th.cos() * ph.cos(),
                    )
                });
            }
        }
        let id = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
        let mut tris = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        TriMesh::new(pos, tris)
    };
    let deviation = |mesh: &TriMesh, rounds: usize| {
        let frames = local_frames(mesh);
        let nb = mesh.face_neighbours();
        let rot = unfold_rotations(mesh, &frames, &nb);
        let uv = Plane::new(mesh, &frames, &nb).solve(rot, rounds, rounds);
        let uv: Vec<Vec2> = uv.iter().map(|p| p.as_vec2()).collect();
        edge_deviation(mesh, &uv)
    };
    let flat = strip(0.0);
    assert!(deviation(&flat, 0) < 1e-5, "{}", deviation(&flat, 0));
    let cap = strip(1.0);
    let (start, rounds) = (deviation(&cap, 0), deviation(&cap, 6));
    assert!(start > 1e-3, "{start}");
    assert!(rounds < 0.6 * start, "{start} -> {rounds}");
}

/// The Laplacian assembled from edges is the one the mesh's own pattern gets entry by entry,
/// an edge listed twice counting twice and the pinned vertex's row and column the identity's.
#[test]
fn the_edge_laplacian_matches_entry_by_entry_assembly() {
    let m = crate::geom::primitives::cylinder(0.1, 0.2, 7, 3);
    let n = m.positions.len();
    let mut edges = Vec::new();
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a < b {
                edges.push((a, b, 0.0, 1.0 + (a * 3 + b) as f64 * 0.01));
            }
        }
    }
    edges.push(edges[5]);
    let pin = 2u32;
    let fast = edge_laplacian(n, &edges, pin);
    let mut slow = Csr::mesh_pattern(n, &m.triangles, 1);
    for &(i, j, _, w) in &edges {
        for (r, c, v) in [(i, i, w), (j, j, w), (i, j, -w), (j, i, -w)] {
            if r != pin && c != pin {
                slow.add(r, c, v);
            }
        }
    }
    slow.add(pin, pin, 1.0);
    let dense = |a: &Csr| {
        let mut d = vec![0.0; n * n];
        for r in 0..n {
            for k in a.start[r]..a.start[r + 1] {
                d[r * n + a.col[k] as usize] += a.val[k];
            }
        }
        d
    };
    let (f, s) = (dense(&fast), dense(&slow));
    for k in 0..n * n {
        assert!(
            (f[k] - s[k]).abs() < 1e-12,
            "entry {k}: {} vs {}",
            f[k],
            s[k]
        );
    }
    // At most one entry per row and column, as the factorisation needs.
    for r in 0..n {
        let mut cols: Vec<u32> = fast.col[fast.start[r]..fast.start[r + 1]].to_vec();
        cols.sort_unstable();
        cols.dedup();
        assert_eq!(cols.len(), fast.start[r + 1] - fast.start[r]);
    }
}

/// A whole open tube (a sleeve) is cut along a line between its two rims, then unrolled.
#[test]
fn a_tube_is_cut_open_and_unrolled() {
    let c = crate::geom::primitives::cylinder(0.1, 0.4, 32, 10);
    // Drop the caps: the faces touching a cap centre (the last two vertices).
    let n = c.positions.len() as u32;
    let keep: Vec<u32> = (0..c.triangles.len() as u32)
        .filter(|&f| c.triangles[f as usize].iter().all(|&v| v < n - 2))
        .collect();
    let tube = crate::geom::clip::keep_faces(&c, &keep);
    assert_eq!(tube.boundary_loops().len(), 2);
    let f = flatten(&tube).unwrap();
    assert_eq!(f.mesh.boundary_loops().len(), 1, "cut to a disk");
    assert!(f.cut_pairs.len() >= 11);
    assert!(
        f.mean_abs_edge_deviation < 2e-3,
        "{}",
        f.mean_abs_edge_deviation
    );
}

/// A sleeve closed at its cuff, as a scan can leave it (a tube of radius 5 cm and length 40
/// cm with its bottom capped): one rim 31 cm round, but 0.133 m² inside it, 17 times what a
/// flat piece could hold. It is slit from its rim to the cap's centre (which both sides
/// keep) and lies far flatter than laid out whole; a cap of a sphere (1.1 times) is not.
#[test]
fn a_cup_is_slit_from_its_rim_to_its_far_end() {
    let c = crate::geom::primitives::cylinder(0.05, 0.4, 24, 16);
    let top = c.positions.len() as u32 - 1;
    let keep: Vec<u32> = (0..c.triangles.len() as u32)
        .filter(|&f| !c.triangles[f as usize].contains(&top))
        .collect();
    let cup = crate::geom::clip::keep_faces(&c, &keep);
    assert_eq!(cup.boundary_loops().len(), 1);
    let centre = (0..cup.positions.len())
        .find(|&v| cup.positions[v].length() < 1e-9)
        .expect("the cap's centre") as u32;
    let f = flatten(&cup).unwrap();
    assert_eq!(f.rims.len(), 1);
    assert!(f.cut_pairs.len() >= 17, "{} pairs", f.cut_pairs.len());
    assert!(f.cut_pairs.iter().all(|&(a, b)| a != centre && b != centre));
    // Laid out whole (no slit), for comparison.
    let frames = local_frames(&cup);
    let nb = cup.face_neighbours();
    let rot = unfold_rotations(&cup, &frames, &nb);
    let whole = Plane::new(&cup, &frames, &nb).solve(rot, ARAP_ITERATIONS, SPRING_ITERATIONS);
    let whole: Vec<Vec2> = whole.iter().map(|p| p.as_vec2()).collect();
    let (slit, uncut) = (f.mean_abs_edge_deviation, edge_deviation(&cup, &whole));
    println!("slit {slit:.4}, whole {uncut:.4}");
    assert!(slit < 0.5 * uncut, "slit {slit} vs whole {uncut}");
    // A cap of a sphere (40° round its pole) stays as it is.
    let mut cap = TriMesh::default();
    let (nr, ns) = (6usize, 24usize);
    cap.positions.push(Vec3::Y * 0.2);
    for r in 1..=nr {
        let th = 40f32.to_radians() * r as f32 / nr as f32;
        for s in 0..ns {
            let ph = std::f32::consts::TAU * s as f32 / ns as f32;
            cap.positions
                .push(Vec3::new(th.sin() * ph.cos(), th.cos(), -th.sin() * ph.sin()) * 0.2);
        }
    }
    let id = |r: usize, s: usize| {
        if r == 0 {
            0
        } else {
            (1 + (r - 1) * ns + s % ns) as u32
        }
    };
    for s in 0..ns {
        cap.triangles.push([0, id(1, s), id(1, s + 1)]);
    }
    for r in 1..nr {
        for s in 0..ns {
            cap.triangles
                .push([id(r, s), id(r + 1, s), id(r + 1, s + 1)]);
            cap.triangles
                .push([id(r, s), id(r + 1, s + 1), id(r, s + 1)]);
        }
    }
    assert_eq!(cap.boundary_loops().len(), 1);
    assert!(flatten(&cap).unwrap().cut_pairs.is_empty());
}

/// A 1 cm grid with an interior vertex pulled within 1 mm of another and a vertex beside the
/// rim pulled within 1 mm of a rim vertex: both short edges go, the interior pair to its
/// middle, the other onto the rim, and the rim is exactly as it was. The rim test of the short
/// edges' ends agrees with the whole mesh's.
#[test]
fn short_edges_merge_inwards_and_leave_the_rim_as_it_was() {
    let n = 7u32;
    let mut m = crate::testing::grid_cm(0, n - 1, n - 1, 0.0);
    let id = |x: u32, y: u32| (y * n + x) as usize;
    m.positions[id(3, 3)] = m.positions[id(3, 4)] - Vec3::new(0.0, 0.001, 0.0);
    m.positions[id(2, 1)] = m.positions[id(2, 0)] + Vec3::new(0.0, 0.001, 0.0);
    use crate::testing::rim_points;
    let c = collapse_short_edges(&m, MIN_EDGE);
    assert_eq!(
        c.triangles.len(),
        m.triangles.len() - 4,
        "two edges, two faces each"
    );
    assert_eq!(rim_points(&c), rim_points(&m));
    for t in &c.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            assert!(c.positions[a].distance(c.positions[b]) >= MIN_EDGE);
        }
    }
    let middle = (m.positions[id(3, 3)] + m.positions[id(3, 4)]) * 0.5;
    assert!(c.positions.iter().any(|p| p.distance(middle) < 1e-7));
    let asked = rim_ends(&m, &short_edges(&m, MIN_EDGE));
    let whole = m.boundary_vertices();
    for v in [id(3, 3), id(3, 4), id(2, 1), id(2, 0)] {
        assert_eq!(asked[v], whole[v], "vertex {v}");
    }
    assert!(asked[id(2, 0)] && !asked[id(2, 1)]);
}

/// A short edge whose ends share a neighbour that is not a far corner of its faces (the
/// triangle it makes with that neighbour encloses a vertex): merging its ends lays the two
/// faces between them onto each other, a fin of no area; the fin goes, so no face comes
/// out twice and no edge has three faces, and the edge is merged all the same.
#[test]
fn a_fin_a_merge_folds_together_is_dropped() {
    let mm = |x: f32, y: f32| Vec3::new(x, y, 0.0) * 0.001;
    // a, b (1 mm apart), x, p inside the triangle a b x, and q, r, t, s round it.
    let (a, b, x, p, q, r, t, s) = (0, 1, 2, 3, 4, 5, 6, 7);
    let m = TriMesh::new(
        vec![
            mm(0.0, 0.0),
            mm(1.0, 0.0),
            mm(0.5, 20.0),
            mm(0.5, 5.0),
            mm(0.5, -20.0),
            mm(20.0, 10.0),
            mm(0.5, 30.0),
            mm(-20.0, 10.0),
        ],
        vec![
            [a, b, p],
            [b, x, p],
            [x, a, p],
            [b, a, q],
            [b, q, r],
            [b, r, x],
            [a, x, s],
            [a, s, q],
            [x, r, t],
            [x, t, s],
        ],
    );
    let c = collapse_short_edges(&m, MIN_EDGE);
    let mut sets: Vec<[u32; 3]> = c
        .triangles
        .iter()
        .map(|t| {
            let mut k = *t;
            k.sort_unstable();
            k
        })
        .collect();
    sets.sort_unstable();
    let before = sets.len();
    sets.dedup();
    assert_eq!(sets.len(), before, "a face twice: {:?}", c.triangles);
    // Two faces on the edge, the fin's two: eight left, none touching p.
    assert_eq!(
        c.triangles.len(),
        m.triangles.len() - 4,
        "{:?}",
        c.triangles
    );
    let at = |q: Vec3| c.positions.iter().position(|&v| v.distance(q) < 1e-9);
    assert!(at(m.positions[p as usize]).is_none(), "p is left");
    assert!(
        at(mm(0.5, 0.0)).is_some(),
        "a and b not merged at their middle"
    );
    let mut edges: Vec<(u32, u32)> = c
        .triangles
        .iter()
        .flat_map(|f| (0..3).map(move |k| crate::geom::mesh::edge_key(f[k], f[(k + 1) % 3])))
        .collect();
    edges.sort_unstable();
    assert!(
        edges.chunk_by(|x, y| x == y).all(|run| run.len() <= 2),
        "an edge of three faces"
    );
    // Faces on the same corners facing the same way: one stays.
    let mut keep: Vec<u32> = vec![0, 1, 2, 3];
    drop_folded_pairs(
        &[[0, 1, 2], [1, 2, 0], [3, 4, 5], [5, 4, 3]],
        &mut keep,
        |_| true,
    );
    assert_eq!(keep, [0]);
}

#[test]
fn a_closed_surface_is_refused() {
    let e = flatten(&crate::geom::primitives::cylinder(0.1, 0.2, 12, 2)).unwrap_err();
    assert_eq!(e, FlattenError::Closed);
}
