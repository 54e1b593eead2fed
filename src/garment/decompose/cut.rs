//! The cuts: sleeves off at their armholes, the body parted into front and back and the front at the centre, each face given its part; the named patches of the cut mesh.

use super::*;

/// Faces of the body not yet given to a patch, and of the front before it is parted.
pub(super) const BODY: u8 = u8::MAX;
pub(super) const FRONT: u8 = u8::MAX - 1;
/// The collar's part (`PATCH_NAMES[5]`).
pub(super) const COLLAR: u8 = 5;

/// Cuts `cut` open along the zero set of `h` where `mask` allows (`split_along_masked`), each
/// new face keeping its source face's part; whether anything was cut.
pub(super) fn part_along(
    cut: &mut TriMesh,
    part: &mut Vec<u8>,
    h: impl Fn(Vec3) -> f32,
    mask: &[bool],
) -> bool {
    let (next, _, src) = split_along_masked(cut, h, mask, 0.0);
    let changed = next.triangles.len() != cut.triangles.len();
    *part = src.iter().map(|&f| part[f as usize]).collect();
    *cut = next;
    changed
}

/// Per vertex of `mesh`, whether a face of part `want` uses it.
pub(super) fn vertices_of(mesh: &TriMesh, part: &[u8], want: u8) -> Vec<bool> {
    let mut m = vec![false; mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        if part[f] == want {
            for &v in t {
                m[v as usize] = true;
            }
        }
    }
    m
}

pub(super) fn centre_of(mesh: &TriMesh, f: usize) -> Vec3 {
    let [a, b, c] = mesh.corners(f);
    (a + b + c) / 3.0
}

/// Cuts both sleeves off `cloth` at their armholes: the cut mesh and each face's part (3 + side
/// for a sleeve, `BODY` for the rest). `together`: both in one split (`Some(true)`), one after
/// the other (`Some(false)`), or (`None`) together when their neighbourhoods lie apart.
pub(super) fn cut_sleeves(
    cloth: TriMesh,
    sleeves: &[Sleeve; 2],
    together: Option<bool>,
) -> Result<(TriMesh, Vec<u8>), DecomposeError> {
    let mut cut = cloth;
    let mut part: Vec<u8> = vec![BODY; cut.triangles.len()];
    // Both armholes in one cut when their neighbourhoods lie apart (by more than an edge, so
    // no edge joins them): each vertex near one armhole is cut by that armhole's plane.
    let reach = |sl: &Sleeve| 1.5 * sl.ring_radius + 0.02;
    let apart = together.unwrap_or_else(|| {
        let longest = cut
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| cut.positions[a as usize].distance_squared(cut.positions[b as usize]))
            .fold(0.0f32, f32::max)
            .sqrt();
        sleeves[0].ring_centre.distance(sleeves[1].ring_centre)
            > reach(&sleeves[0]) + reach(&sleeves[1]) + longest
    });
    let rounds: &[&[usize]] = if apart { &[&[0, 1]] } else { &[&[0], &[1]] };
    for &sides in rounds {
        let side_of = |p: Vec3| {
            sides
                .iter()
                .copied()
                .find(|&s| p.distance(sleeves[s].ring_centre) < reach(&sleeves[s]))
        };
        let mut mask = vertices_of(&cut, &part, BODY);
        for (m, p) in mask.iter_mut().zip(&cut.positions) {
            *m &= side_of(*p).is_some();
        }
        let plane = |p: Vec3| {
            let sl = &sleeves[side_of(p).unwrap_or(sides[0])];
            (p - sl.armpit).dot(sl.normal)
        };
        part_along(&mut cut, &mut part, plane, &mask);
        let comps = cut.connected_components();
        for &s in sides {
            let sl = &sleeves[s];
            let sign = if s == 0 { 1.0 } else { -1.0 };
            // The sleeve: the largest body piece beyond the armhole on its side, other than the
            // largest of all (scraps of a torn scan are placed at the end).
            let beyond =
                |c: Vec3| (c - sl.armpit).dot(sl.normal) > 0.0 && (c.x - sl.armpit.x) * sign > 0.0;
            let body_comps: Vec<&Vec<u32>> = comps
                .iter()
                .filter(|c| part[c[0] as usize] == BODY)
                .collect();
            let biggest = body_comps.iter().map(|c| c.len()).max().unwrap_or(0);
            if let Some(sleeve) = body_comps
                .iter()
                .filter(|c| c.len() < biggest)
                .filter(|c| {
                    let centre = c.iter().map(|&f| centre_of(&cut, f as usize)).sum::<Vec3>()
                        / c.len() as f32;
                    beyond(centre)
                })
                .max_by_key(|c| c.len())
            {
                for &f in sleeve.iter() {
                    part[f as usize] = 3 + s as u8;
                }
            } else {
                return Err(DecomposeError::NoSleeve(if s == 0 {
                    "left"
                } else {
                    "right"
                }));
            }
        }
    }
    Ok((cut, part))
}

/// The named patches of the cut mesh, part `i` named `names[i]`: each one mesh, or (to be
/// flattened) its connected pieces, largest first, as `pieces_of` would give them from the
/// patch's own mesh. `comps` are the cut mesh's connected pieces, so the pieces come from them
/// without a mesh per patch in between.
pub(super) fn cut_patches(
    cut: &TriMesh,
    part: &[u8],
    comps: Vec<Vec<u32>>,
    names: &[PatchName],
    flatten: bool,
) -> Vec<(PatchName, Vec<TriMesh>)> {
    let mut out = Vec::new();
    if !flatten {
        for (i, name) in names.iter().enumerate() {
            let faces: Vec<u32> = (0..part.len() as u32)
                .filter(|&f| part[f as usize] == i as u8)
                .collect();
            if !faces.is_empty() {
                out.push((*name, vec![keep_faces(cut, &faces)]));
            }
        }
        return out;
    }
    let mut pieces: Vec<Vec<Vec<u32>>> = vec![Vec::new(); names.len()];
    for c in comps {
        let p = part[c[0] as usize];
        if c.iter().all(|&f| part[f as usize] == p) {
            if let Some(list) = pieces.get_mut(p as usize) {
                list.push(c);
            }
            continue;
        }
        // A piece the cuts did not part: each part's faces of it, in their own pieces.
        for (q, list) in pieces.iter_mut().enumerate() {
            let faces: Vec<u32> = c
                .iter()
                .copied()
                .filter(|&f| part[f as usize] == q as u8)
                .collect();
            if !faces.is_empty() {
                let sub = keep_faces(cut, &faces);
                list.extend(
                    sub.connected_components()
                        .into_iter()
                        .map(|local| local.iter().map(|&f| faces[f as usize]).collect()),
                );
            }
        }
    }
    // As a patch's own mesh orders them: by first face, then largest first; all the pieces'
    // meshes made in one pass.
    let mut counts = Vec::new();
    let mut all = Vec::new();
    for mut list in pieces {
        list.sort_by_key(|c| c[0]);
        list.sort_by_key(|c| std::cmp::Reverse(c.len()));
        counts.push(list.len());
        all.extend(list);
    }
    let mut meshes = keep_faces_many(cut, &all).into_iter();
    for (name, count) in names.iter().zip(counts) {
        if count > 0 {
            out.push((*name, meshes.by_ref().take(count).collect()));
        }
    }
    out
}

/// A mesh's connected pieces, largest first.
pub(super) fn pieces_of(mesh: &TriMesh) -> Vec<TriMesh> {
    mesh.connected_components()
        .iter()
        .map(|c| keep_faces(mesh, c))
        .collect()
}
