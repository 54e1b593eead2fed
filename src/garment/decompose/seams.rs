//! The twin seam lines: where two patches (or a patch and itself, at a dart) were one cloth, their rims paired point by point.

use super::*;

pub(super) fn bits(p: Vec3) -> [u32; 3] {
    p.to_array().map(f32::to_bits)
}

pub(super) fn polyline_length(mesh: &TriMesh, line: &[u32]) -> f64 {
    line.windows(2)
        .map(|w| mesh.positions[w[0] as usize].distance(mesh.positions[w[1] as usize]) as f64)
        .sum()
}

/// Runs of consecutive loop vertices for which `keep` holds (a loop wholly kept is one run).
pub(super) fn runs(lp: &[u32], keep: impl Fn(u32) -> bool) -> Vec<Vec<u32>> {
    let n = lp.len();
    let Some(start) = (0..n).find(|&i| !keep(lp[i])) else {
        let mut all = lp.to_vec();
        all.push(lp[0]);
        return vec![all];
    };
    let mut out = Vec::new();
    let mut run: Vec<u32> = Vec::new();
    for k in 1..=n {
        let v = lp[(start + k) % n];
        if keep(v) {
            run.push(v);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// Pairs two lines by arc-length fraction: every vertex of the denser line to the nearest
/// vertex of the other (one to one when they have equal counts).
pub(super) fn pair_by_fraction(
    ma: &TriMesh,
    a: &[u32],
    mb: &TriMesh,
    b: &[u32],
) -> Vec<(u32, u32)> {
    let fractions = |m: &TriMesh, l: &[u32]| -> Vec<f64> {
        let mut acc = vec![0.0];
        for w in l.windows(2) {
            let d = m.positions[w[0] as usize].distance(m.positions[w[1] as usize]) as f64;
            acc.push(acc.last().unwrap() + d);
        }
        let total = acc.last().copied().unwrap_or(0.0).max(1e-12);
        acc.iter().map(|x| x / total).collect()
    };
    let (fa, fb) = (fractions(ma, a), fractions(mb, b));
    let nearest = |f: f64, fs: &[f64]| -> usize {
        let i = fs.partition_point(|&x| x < f).min(fs.len() - 1);
        if i > 0 && (fs[i - 1] - f).abs() < (fs[i] - f).abs() {
            i - 1
        } else {
            i
        }
    };
    if a.len() >= b.len() {
        (0..a.len())
            .map(|i| (a[i], b[nearest(fa[i], &fb)]))
            .collect()
    } else {
        (0..b.len())
            .map(|j| (a[nearest(fb[j], &fa)], b[j]))
            .collect()
    }
}

/// The twin seam lines between every two patches: where a cut parted them, their rims share
/// points exactly (one to one); a separate collar is matched to the neckline within 2.5 mm (one
/// to many where the counts differ). `loops` are the patches' meshes' boundary loops (a collar's
/// are found again once its neckline's ends are put on its rim).
pub(super) fn find_seams(patches: &mut [Patch], mut loops: Vec<Vec<Vec<u32>>>) -> Vec<Seam> {
    let (at, point_of) = rim_points(patches, &loops);
    let mut seams = Vec::new();
    for i in 0..patches.len() {
        for j in i + 1..patches.len() {
            let (mi, mj) = (&patches[i].mesh, &patches[j].mesh);
            let of = &point_of[i];
            let twin = |v: u32| -> Option<u32> {
                at.get(*of.get(v as usize)? as usize)?
                    .iter()
                    .find(|(p, _)| *p == j)
                    .map(|&(_, w)| w)
            };
            let mut found = false;
            for l in &loops[i] {
                for run in runs(l, |v| twin(v).is_some()) {
                    if run.len() < 2 {
                        continue;
                    }
                    let line_b: Vec<u32> = run.iter().map(|&v| twin(v).expect("kept")).collect();
                    found = true;
                    seams.push(Seam {
                        a: patches[i].name,
                        b: patches[j].name,
                        pairs: run.iter().copied().zip(line_b.iter().copied()).collect(),
                        length_a: polyline_length(mi, &run),
                        length_b: polyline_length(mj, &line_b),
                        line_a: run,
                        line_b,
                        one_to_many: false,
                    });
                }
            }
            if found
                || (patches[i].name != PatchName::Collar && patches[j].name != PatchName::Collar)
            {
                continue;
            }
            seams.extend(collar_seam(patches, &mut loops, i, j));
        }
    }
    seams.extend(darts(patches, &loops, &at, &point_of));
    seams
}

/// The rim vertices at each point (by its coordinates' bits: `at`, the patch and vertex of
/// each), and for each patch's rim vertex the point it is at (an index into `at`), so pairing
/// two patches hashes nothing.
#[allow(clippy::type_complexity)]
fn rim_points(
    patches: &[Patch],
    loops: &[Vec<Vec<u32>>],
) -> (Vec<Vec<(usize, u32)>>, Vec<Vec<u32>>) {
    let mut point: FastMap<[u32; 3], u32> = FastMap::default();
    let mut at: Vec<Vec<(usize, u32)>> = Vec::new();
    let mut point_of: Vec<Vec<u32>> = Vec::with_capacity(patches.len());
    for (i, ls) in loops.iter().enumerate() {
        let mesh = &patches[i].mesh;
        let mut of = vec![u32::MAX; mesh.positions.len()];
        for &v in ls.iter().flatten() {
            let k = *point
                .entry(bits(mesh.positions[v as usize]))
                .or_insert_with(|| {
                    at.push(Vec::new());
                    at.len() as u32 - 1
                });
            at[k as usize].push((i, v));
            of[v as usize] = k;
        }
        point_of.push(of);
    }
    (at, point_of)
}

/// The seam of a separate collar (patch `i` or `j`) against the other patch's neckline: the
/// neckline is the longest run of that patch's rim within `COLLAR_REACH` of the collar's rim;
/// the collar's rim between the points nearest the neckline's ends is put into it as vertices,
/// so both lines span the same stretch.
fn collar_seam(
    patches: &mut [Patch],
    loops: &mut [Vec<Vec<u32>>],
    i: usize,
    j: usize,
) -> Option<Seam> {
    let (ci, bi) = if patches[i].name == PatchName::Collar {
        (i, j)
    } else {
        (j, i)
    };
    let neck = {
        let (mc, mb) = (&patches[ci].mesh, &patches[bi].mesh);
        let rim: Vec<Vec3> = loops[ci]
            .iter()
            .flatten()
            .map(|&w| mc.positions[w as usize])
            .collect();
        let rim = crate::geom::kdtree::KdTree::new(&rim);
        let near_collar = |v: u32| {
            let p = mb.positions[v as usize];
            rim.nearest(p, COLLAR_REACH)
                .is_some_and(|(_, d2)| d2 < COLLAR_REACH * COLLAR_REACH)
        };
        loops[bi]
            .iter()
            .flat_map(|l| runs(l, near_collar))
            .max_by_key(|r| r.len())
            .filter(|r| r.len() >= 2)?
    };
    // The collar's rim between the points nearest the neckline's ends, put into the
    // collar's rim as vertices so both lines span the same stretch.
    let ends = [neck[0], *neck.last().expect("two or more")]
        .map(|v| patches[bi].mesh.positions[v as usize]);
    let mut end_vertex = [0u32; 2];
    for (k, &q) in ends.iter().enumerate() {
        let p = &mut patches[ci];
        end_vertex[k] = insert_on_boundary(&mut p.mesh, &mut p.flat, &loops[ci], q);
        loops[ci] = p.mesh.boundary_loops();
    }
    let (mc, mb) = (&patches[ci].mesh, &patches[bi].mesh);
    let rim = loops[ci]
        .iter()
        .find(|l| l.contains(&end_vertex[0]) && l.contains(&end_vertex[1]))?;
    let n = rim.len();
    let s = rim.iter().position(|&v| v == end_vertex[0]).expect("found");
    let e = rim.iter().position(|&v| v == end_vertex[1]).expect("found");
    let forward: Vec<u32> = (0..=((e + n - s) % n)).map(|k| rim[(s + k) % n]).collect();
    let backward: Vec<u32> = (0..=((s + n - e) % n))
        .map(|k| rim[(s + n - k) % n])
        .collect();
    // The stretch that runs along the neckline (its middle near the neckline's middle).
    let mid = mb.positions[neck[neck.len() / 2] as usize];
    let off = |l: &[u32]| mc.positions[l[l.len() / 2] as usize].distance(mid);
    let line_c = if off(&forward) <= off(&backward) {
        forward
    } else {
        backward
    };
    let (line_a, line_b, ma, mbb) = if ci == i {
        (line_c, neck, mc, mb)
    } else {
        (neck, line_c, mb, mc)
    };
    let pairs = pair_by_fraction(ma, &line_a, mbb, &line_b);
    Some(Seam {
        a: patches[i].name,
        b: patches[j].name,
        one_to_many: line_a.len() != line_b.len(),
        length_a: polyline_length(ma, &line_a),
        length_b: polyline_length(mbb, &line_b),
        pairs,
        line_a,
        line_b,
    })
}

/// Darts: two stretches of one patch's rim in one place (a cut that opened a slit into the
/// patch, as the armhole plane does where it meets the body beside the underarm) are sewn to
/// each other; the flat piece opens them into a wedge. The patch's own cut to a disk is left
/// to its cut pairs.
fn darts(
    patches: &[Patch],
    loops: &[Vec<Vec<u32>>],
    at: &[Vec<(usize, u32)>],
    point_of: &[Vec<u32>],
) -> Vec<Seam> {
    let mut seams = Vec::new();
    for (i, p) in patches.iter().enumerate() {
        let mut opened = vec![false; p.mesh.positions.len()];
        for &(a, b) in &p.cut_pairs {
            opened[a as usize] = true;
            opened[b as usize] = true;
        }
        // A vertex the rim passes twice (where a slit runs through a vertex of the mesh, which
        // is not copied) is its own twin, so the dart runs on through it.
        let mut passes = vec![0u8; p.mesh.positions.len()];
        for &v in loops[i].iter().flatten() {
            passes[v as usize] = passes[v as usize].saturating_add(1);
        }
        let of = &point_of[i];
        let twin = |v: u32| -> Option<u32> {
            if opened[v as usize] {
                return None;
            }
            if passes[v as usize] > 1 {
                return Some(v);
            }
            at.get(*of.get(v as usize)? as usize)?
                .iter()
                .find(|&&(q, w)| q == i && w != v && !opened[w as usize])
                .map(|&(_, w)| w)
        };
        let mut seen: FastSet<Vec<(u32, u32)>> = FastSet::default();
        for l in &loops[i] {
            for run in runs(l, |v| twin(v).is_some()) {
                let line_b: Vec<u32> = run.iter().map(|&v| twin(v).expect("kept")).collect();
                // Each dart's two legs are both runs, the second the first's pairs turned round.
                let mut key: Vec<(u32, u32)> = run
                    .iter()
                    .zip(&line_b)
                    .map(|(&a, &b)| (a.min(b), a.max(b)))
                    .collect();
                key.sort_unstable();
                if run.len() < 2 || run == line_b || !seen.insert(key) {
                    continue;
                }
                seams.push(Seam {
                    a: p.name,
                    b: p.name,
                    pairs: run.iter().copied().zip(line_b.iter().copied()).collect(),
                    length_a: polyline_length(&p.mesh, &run),
                    length_b: polyline_length(&p.mesh, &line_b),
                    line_a: run,
                    line_b,
                    one_to_many: false,
                });
            }
        }
    }
    seams
}

/// The boundary vertex of `mesh` at the point of its boundary (`rims`, its boundary loops)
/// nearest `q`: an existing vertex within 0.1 mm, else a new one splitting the boundary edge
/// there (and its triangle).
pub(super) fn insert_on_boundary(
    mesh: &mut TriMesh,
    flat: &mut Vec<glam::Vec2>,
    rims: &[Vec<u32>],
    q: Vec3,
) -> u32 {
    let mut best: Option<(f32, (u32, u32), f32)> = None;
    let edges = rims
        .iter()
        .flat_map(|l| (0..l.len()).map(move |i| (l[i], l[(i + 1) % l.len()])));
    for (a, b) in edges {
        if a == b {
            continue;
        }
        let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
        let ab = pb - pa;
        let t = ((q - pa).dot(ab) / ab.length_squared().max(1e-20)).clamp(0.0, 1.0);
        let d = (pa + ab * t).distance(q);
        if best.is_none_or(|b| d < b.0) {
            best = Some((d, (a, b), t));
        }
    }
    let Some((_, (a, b), t)) = best else {
        return 0;
    };
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    let len = pa.distance(pb);
    if t * len < 1e-4 {
        return a;
    }
    if (1.0 - t) * len < 1e-4 {
        return b;
    }
    // The face on the rim edge (a rim runs with its face's winding), found before anything is
    // added, so a rim that names no face leaves the mesh as it was.
    let has = |tri: &[u32; 3], k: usize| {
        let (x, y) = (tri[k], tri[(k + 1) % 3]);
        (x == a && y == b) || (x == b && y == a)
    };
    let Some((f, k)) = mesh
        .triangles
        .iter()
        .enumerate()
        .find_map(|(f, tri)| (0..3).find(|&k| has(tri, k)).map(|k| (f, k)))
    else {
        return a;
    };
    let v = mesh.positions.len() as u32;
    mesh.positions.push(pa.lerp(pb, t));
    if let Some(uv) = mesh.uvs.as_mut() {
        let u = uv[a as usize].lerp(uv[b as usize], t);
        uv.push(u);
    }
    if flat.len() == v as usize {
        let u = flat[a as usize].lerp(flat[b as usize], t);
        flat.push(u);
    }
    mesh.normals = None;
    let tri = mesh.triangles[f];
    let (x, y, z) = (tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]);
    mesh.triangles[f] = [x, v, z];
    mesh.triangles.push([v, y, z]);
    for g in mesh.groups.iter_mut() {
        if g.faces.contains(&(f as u32)) {
            g.faces.push(mesh.triangles.len() as u32 - 1);
        }
    }
    v
}
