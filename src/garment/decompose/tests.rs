use super::*;
use crate::body::{BodyParams, BodyShape, Sex, Size};
use crate::garment::{CardiganStyle, generate_cardigan_at};
use crate::geom::primitives::cylinder;

/// The knots' walk from an even-spacing guess lands where a binary search does: on even,
/// uneven and repeated knots, between, on and beyond them, and at NaN.
#[test]
fn knots_interpolate_as_a_binary_search_finds_them() {
    let reference = |knots: &[(f32, f32)], x: f32| match knots.partition_point(|m| m.0 < x) {
        0 => knots.first().map_or(0.0, |m| m.1),
        i if i >= knots.len() => knots.last().map_or(0.0, |m| m.1),
        i => {
            let (a, b) = (knots[i - 1], knots[i]);
            let t = (x - a.0) / (b.0 - a.0).max(1e-9);
            a.1 + (b.1 - a.1) * t
        }
    };
    let mut rng = crate::testing::Xorshift(7);
    let even: Vec<(f32, f32)> = (0..50).map(|k| (0.1 + 0.02 * k as f32, k as f32)).collect();
    let mut uneven: Vec<(f32, f32)> = Vec::new();
    let mut x = -0.3f32;
    for k in 0..60 {
        // Gaps from nothing (repeated knots) to eight times the mean.
        x += [0.0, 0.001, 0.01, 0.08][k % 4] * rng.unit();
        uneven.push((x, (k as f32).sin()));
    }
    for knots in [
        even,
        uneven,
        vec![(0.5, 2.0)],
        vec![(0.5, 2.0), (0.5, 3.0)],
        vec![],
    ] {
        let table = Knots::new(knots.clone());
        let mut probes: Vec<f32> = knots.iter().map(|m| m.0).collect();
        probes.extend((0..400).map(|_| -0.5 + 2.0 * rng.unit()));
        probes.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
        for x in probes {
            let (got, want) = (table.at(x), reference(&knots, x));
            assert!(
                got == want || (got.is_nan() && want.is_nan()),
                "{x}: {got} vs {want}"
            );
        }
    }
}

/// Both armholes in one split give what one after the other gives: the same parts, and the
/// same faces corner for corner (only the new vertices are numbered differently).
#[test]
fn armholes_cut_together_as_one_after_the_other() {
    let shape = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let garment = generate_cardigan_at(&shape, &CardiganStyle::default(), 0.0, 0.0165)
        .unwrap()
        .mesh;
    // The cardigan's body is its largest piece (the collar and buttons are apart).
    let top = keep_faces(&garment, &garment.connected_components()[0]);
    let x0 = top.bounding_box().center().x as f64;
    let work = close_small_holes(top.clone(), 0.12);
    let levels = levels_of(&work, x0);
    let sleeves = [0, 1].map(|s| find_sleeve(&work, &levels, x0, s).unwrap());
    let (a, part_a) = cut_sleeves(top.clone(), &sleeves, Some(true)).unwrap();
    let (b, part_b) = cut_sleeves(top, &sleeves, Some(false)).unwrap();
    assert!(
        part_a.contains(&3) && part_a.contains(&4),
        "both sleeves found"
    );
    assert_eq!(part_a, part_b);
    assert_eq!(a.triangles.len(), b.triangles.len());
    for f in 0..a.triangles.len() {
        assert_eq!(a.corners(f), b.corners(f), "face {f}");
    }
}

/// A sliver the cuts parted from a piece (its vertices' copies left in their places) is
/// joined back to that piece and takes its part, though the faces nearest it are another
/// part's; a scrap lying loose (no vertex shared in place) stays apart and takes the nearest
/// face's part.
#[test]
fn a_scrap_cut_from_a_piece_is_joined_back_to_it() {
    // A 1 cm grid, 60 × 30 squares (3,600 faces: scraps are pieces of 36 faces or fewer).
    let (w, h) = (60u32, 30u32);
    let mut mesh = crate::testing::grid_cm(0, w, h, 0.0);
    let mut square: Vec<(u32, u32)> = (0..2 * w * h).map(|f| ((f / 2) % w, f / 2 / w)).collect();
    // Part 0 left of x = 30, part 1 right of it, parted there; a sliver of part 0's last
    // column (rows 10 to 15) parted from it, nearer part 1's first column by its centres
    // than part 0's.
    use crate::testing::cut_apart;
    cut_apart(&mut mesh, |f| square[f].0 >= 30, |_| true);
    let sliver = |x: u32, y: u32| x == 29 && (10..16).contains(&y);
    cut_apart(&mut mesh, |f| sliver(square[f].0, square[f].1), |_| true);
    // And a loose scrap (three faces copied, lifted a millimetre) over part 1.
    let base = mesh.positions.len() as u32;
    for &v in &mesh.triangles[2 * (5 * w + 45) as usize] {
        let p = mesh.positions[v as usize];
        mesh.positions.push(p + Vec3::Z * 0.001);
    }
    mesh.triangles.push([base, base + 1, base + 2]);
    square.push((45, 5));
    let mut part: Vec<u8> = (0..mesh.triangles.len())
        .map(|f| if square[f].0 >= 30 { 1 } else { 0 })
        .collect();
    // The sliver's faces start as part 1's, as the nearest centres would have it.
    let sliver_faces: Vec<usize> = (0..2 * (w * h) as usize)
        .filter(|&f| sliver(square[f].0, square[f].1))
        .collect();
    for &f in &sliver_faces {
        part[f] = 1;
    }
    assert_eq!(mesh.connected_components().len(), 4);
    let comps = place_scraps(&mut mesh, &mut part);
    assert_eq!(comps.len(), 3, "the sliver joined, the loose scrap apart");
    // The pieces the joined mesh itself has (in any order).
    let by_first = |mut c: Vec<Vec<u32>>| {
        c.sort_by_key(|c| c[0]);
        c
    };
    assert!(
        by_first(comps.clone()) == by_first(mesh.connected_components()),
        "not the mesh's own pieces"
    );
    let left = comps
        .iter()
        .find(|c| c.contains(&0))
        .expect("part 0's piece");
    assert_eq!(left.len(), 30 * 30 * 2, "part 0 whole again");
    for &f in &sliver_faces {
        assert_eq!(part[f], 0);
        assert!(left.contains(&(f as u32)));
    }
    // Joined in place: every edge of part 0's piece has one or two faces, and its only rim
    // is the square's.
    let piece = crate::geom::clip::keep_faces(&mesh, left);
    assert_eq!(piece.boundary_loops().len(), 1);
    assert!((piece.area() - 0.3 * 0.3).abs() < 1e-6);
    let loose = mesh.triangles.len() - 1;
    assert_eq!(part[loose], 1);
    assert!(comps.iter().any(|c| c == &vec![loose as u32]));
}

/// Each front's overlap (a strip of its cloth lying over the other front's, 240 faces: more
/// than the 1 % of a small scrap) that the centre parting cut off and gave to the other front
/// by where it lies is joined back to its own front; a loose piece that shares no vertex with
/// another (50 faces, over a front) stays as it is.
#[test]
fn a_fronts_overlap_cut_off_by_the_parting_goes_back_to_it() {
    // Front 0's cloth reaches 4 cm past the centre (x = 0.30) over front 1's, which reaches
    // 4 cm past it the other way 3 mm under; a loose piece lies 1 cm over front 1. Each
    // face's column, by the grid's order.
    let mut mesh = TriMesh::default();
    let mut col = Vec::new();
    for (x0, cols, rows, z) in [(0, 34, 30, 0.0), (26, 34, 30, -0.003), (40, 5, 5, 0.01)] {
        mesh.append(&crate::testing::grid_cm(x0, cols, rows, z));
        col.extend((0..2 * cols * rows).map(|f| x0 + (f / 2) % cols));
    }
    let (front_0, front_1) = (2 * 34 * 30, 4 * 34 * 30);
    // The centre parting cuts both fronts' cloth at x = 0.30 (each lap's faces get their own
    // copies of the vertices there) and gives each face the side its centre lies on.
    let lap = |f: usize| {
        if f < front_0 {
            col[f] >= 30
        } else {
            col[f] < 30
        }
    };
    let copy = crate::testing::cut_apart(&mut mesh, |f| f < front_1 && lap(f), |_| true);
    assert_eq!(copy.len(), 62);
    let mut part: Vec<u8> = (0..mesh.triangles.len())
        .map(|f| u8::from(f >= front_1 || col[f] >= 30))
        .collect();
    assert_eq!(mesh.connected_components().len(), 5);
    let comps = place_scraps(&mut mesh, &mut part);
    assert_eq!(comps.len(), 3, "the laps joined, the loose piece apart");
    for (f, &p) in part.iter().enumerate() {
        assert_eq!(p, u8::from(f >= front_0), "face {f}");
    }
    for (i, range) in [(0..front_0), (front_0..front_1)].into_iter().enumerate() {
        let own: Vec<u32> = range.map(|f| f as u32).collect();
        assert!(comps.contains(&own), "front {i} whole again");
        let piece = crate::geom::clip::keep_faces(&mesh, &own);
        assert_eq!(piece.boundary_loops().len(), 1);
        assert!((piece.area() - 0.34 * 0.30).abs() < 1e-6);
    }
    let loose: Vec<u32> = (front_1 as u32..mesh.triangles.len() as u32).collect();
    assert!(comps.contains(&loose), "the loose piece as it was");
}

/// A slit cut into a patch from its rim (two copies of each vertex along it but the tip) is
/// a dart: one seam of the patch with itself, pairing the copies, its two lines equally
/// long. The patch's own cut to a disk (its cut pairs) is not found again as a dart.
#[test]
fn a_slit_into_a_patch_is_sewn_as_a_dart() {
    let n = 10u32;
    let mut mesh = crate::testing::grid_cm(0, n, n, 0.0);
    let id = |x: u32, y: u32| y * (n + 1) + x;
    // The slit along y = 5 from the left rim to x = 4: the faces below it get copies of
    // its vertices at x = 0..3; a second along y = 8 from the right rim to x = 7 stands for
    // the patch's cut to a disk (its copies at x = 8..10 are its cut pairs).
    // The faces of the row below the slit, from its tip on, take the copies.
    let slit = |mesh: &mut TriMesh, y: u32, xs: std::ops::Range<u32>| {
        let (from, to) = (xs.start.saturating_sub(1), xs.end);
        let row: Vec<bool> = (0..mesh.triangles.len())
            .map(|f| {
                let c = mesh.triangles[f]
                    .iter()
                    .map(|&v| mesh.positions[v as usize])
                    .sum::<Vec3>()
                    / 3.0;
                let inside = c.y < y as f32 * 0.01 && c.y > (y - 1) as f32 * 0.01;
                inside && c.x > from as f32 * 0.01 && c.x < to as f32 * 0.01 + 0.01
            })
            .collect();
        let on: Vec<u32> = xs.map(|x| id(x, y)).collect();
        crate::testing::cut_apart(mesh, |f| row[f], |v| on.contains(&v))
    };
    let copy = slit(&mut mesh, 5, 0..4);
    let opened = slit(&mut mesh, 8, 8..11);
    let loops = mesh.boundary_loops();
    assert_eq!(loops.len(), 1);
    let flat = mesh
        .positions
        .iter()
        .map(|p| glam::Vec2::new(p.x, p.y))
        .collect();
    let mut patches = vec![Patch {
        name: PatchName::Back,
        mesh,
        flat,
        edge_deviation: 0.0,
        edges: 0,
        cut_pairs: opened,
    }];
    let seams = find_seams(&mut patches, vec![loops]);
    assert_eq!(seams.len(), 1, "{seams:?}");
    let s = &seams[0];
    assert_eq!((s.a, s.b), (PatchName::Back, PatchName::Back));
    let mut pairs: Vec<(u32, u32)> = s.pairs.iter().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    pairs.sort_unstable();
    assert_eq!(pairs, copy);
    assert!((s.length_a - 0.03).abs() < 1e-6 && (s.length_b - 0.03).abs() < 1e-6);
}

/// The rims a flattened patch hands on are its mesh's own boundary loops: here of a patch in
/// two pieces, an open tube (cut open on the way) and a cup (a disk already) beside it.
#[test]
fn a_flattened_patch_knows_its_rims() {
    let mut mesh = cylinder(0.1, 0.3, 24, 6);
    mesh.triangles.truncate(2 * 24 * 6);
    let mut cup = cylinder(0.05, 0.1, 12, 3);
    let top = cup.positions.len() as u32 - 1;
    cup.triangles.retain(|t| !t.contains(&top));
    for p in cup.positions.iter_mut() {
        p.x += 0.5;
    }
    mesh.append(&cup);
    let (patch, rims) = flatten_patch(PatchName::SleeveLeft, &pieces_of(&mesh));
    assert_eq!(rims.len(), 2, "each piece a disk of one rim");
    assert_eq!(rims, patch.mesh.boundary_loops());
    assert!(!patch.cut_pairs.is_empty(), "the tube was cut open");
}
