//! Slivers and scraps a cut parts from a patch, joined back to the patch they belong to.

use super::*;

/// Scraps go with a larger piece: pieces under 1 % of the faces (slivers where two cuts run
/// close, bits of a torn scan) and any piece that is not its part's largest (a front's overlap,
/// which the centre parting gives to the other front by where it lies). A scrap that the cuts
/// parted from larger pieces (a cut leaves two copies of a vertex in one place) takes the part
/// it shares most such vertices with, and is joined back to its pieces of that part along them,
/// so it is flattened with its patch instead of lying apart on the pattern sheet; any other
/// small scrap takes, face by face, the part of the nearest face of a larger piece, and a larger
/// one stays as it is. Returns the mesh's connected pieces (each joined scrap in one with the
/// pieces it joins, their faces in increasing order).
pub(super) fn place_scraps(mesh: &mut TriMesh, part: &mut [u8]) -> Vec<Vec<u32>> {
    let comps = mesh.connected_components();
    let limit = mesh.triangles.len() / 100;
    // Each part's largest piece (by its first face's part); every other piece, and any piece
    // under the limit, is a scrap.
    let mut largest = [usize::MAX; 256];
    for (i, c) in comps.iter().enumerate() {
        let q = part[c[0] as usize] as usize;
        if largest[q] == usize::MAX || comps[largest[q]].len() < c.len() {
            largest[q] = i;
        }
    }
    let is_scrap: Vec<bool> = (0..comps.len())
        .map(|i| comps[i].len() <= limit || largest[part[comps[i][0] as usize] as usize] != i)
        .collect();
    let scraps: Vec<usize> = (0..comps.len()).filter(|&i| is_scrap[i]).collect();
    if scraps.is_empty() {
        return comps;
    }
    let centres: Vec<Vec3> = (0..mesh.triangles.len())
        .map(|f| centre_of(mesh, f))
        .collect();
    // Only the cells a scrap searches are filled.
    let homes: FastSet<glam::IVec3> = scraps
        .iter()
        .flat_map(|&i| &comps[i])
        .map(|&f| cell(centres[f as usize]))
        .collect();
    let wanted: FastSet<glam::IVec3> = homes.iter().flat_map(|&c| near(c)).collect();
    // The kept faces in those cells, with their pieces.
    let mut grid: Grid = FastMap::default();
    for (i, c) in comps.iter().enumerate() {
        if is_scrap[i] {
            continue;
        }
        for &f in c {
            let at = cell(centres[f as usize]);
            if wanted.contains(&at) {
                grid.entry(at).or_default().push((f, i as u32));
            }
        }
    }
    // Which pieces each joined scrap joins (by index into `comps`).
    let mut joins: Vec<(usize, Vec<u32>)> = Vec::new();
    for &s in &scraps {
        if let Some(pieces) = join_scrap(mesh, part, &comps, s, &grid, &centres) {
            joins.push((s, pieces));
            continue;
        }
        // Not cut from a piece here: a small scrap's faces each take the part of the nearest
        // kept face; a larger piece stays as it is.
        if comps[s].len() <= limit {
            nearest_part(part, &comps[s], &grid, &centres);
        }
    }
    if joins.is_empty() {
        return comps;
    }
    merged(comps, &joins)
}

/// The side of a cell of the grid the scraps search (m).
const CELL: f32 = 0.03;

/// The kept faces (and their pieces) in each cell a scrap searches.
type Grid = FastMap<glam::IVec3, Vec<(u32, u32)>>;

fn cell(p: Vec3) -> glam::IVec3 {
    (p / CELL).floor().as_ivec3()
}

/// The cells within two of a cell, where a scrap looks.
fn near(c: glam::IVec3) -> impl Iterator<Item = glam::IVec3> {
    (-2..=2).flat_map(move |dx| {
        (-2..=2).flat_map(move |dy| (-2..=2).map(move |dz| c + glam::IVec3::new(dx, dy, dz)))
    })
}

/// Joins scrap `s` to the part it shares most cut vertices with (two or more), along those
/// vertices, unless a face of the scrap would lose a corner; the pieces it joins.
fn join_scrap(
    mesh: &mut TriMesh,
    part: &mut [u8],
    comps: &[Vec<u32>],
    s: usize,
    grid: &Grid,
    centres: &[Vec3],
) -> Option<Vec<u32>> {
    // The vertices of the kept faces round the scrap, by place: where the scrap has a
    // vertex, a piece that was cut from it has the other copy.
    let mut at: FastMap<[u32; 3], Vec<(u32, u32)>> = FastMap::default();
    let cells: FastSet<glam::IVec3> = comps[s]
        .iter()
        .map(|&f| cell(centres[f as usize]))
        .collect();
    let mut seen: FastSet<u32> = FastSet::default();
    for &(g, i) in cells
        .iter()
        .flat_map(|&c| near(c))
        .filter_map(|c| grid.get(&c))
        .flatten()
    {
        for v in mesh.triangles[g as usize] {
            if seen.insert(v) {
                at.entry(bits(mesh.positions[v as usize]))
                    .or_default()
                    .push((v, i));
            }
        }
    }
    // Each of the scrap's vertices with the kept vertices in its place.
    let mut own: Vec<u32> = comps[s]
        .iter()
        .flat_map(|&f| mesh.triangles[f as usize])
        .collect();
    own.sort_unstable();
    own.dedup();
    let copies: Vec<(u32, &[(u32, u32)])> = own
        .iter()
        .filter_map(|&v| Some((v, at.get(&bits(mesh.positions[v as usize]))?.as_slice())))
        .collect();
    // The part it shares most vertices with, by its pieces' vertices in those places.
    let part_of_piece = |i: u32| part[comps[i as usize][0] as usize];
    let mut shared: Vec<(u8, usize)> = Vec::new();
    for (_, here) in &copies {
        let mut parts: Vec<u8> = here.iter().map(|&(_, i)| part_of_piece(i)).collect();
        parts.sort_unstable();
        parts.dedup();
        for q in parts {
            match shared.iter_mut().find(|(p, _)| *p == q) {
                Some(e) => e.1 += 1,
                None => shared.push((q, 1)),
            }
        }
    }
    let best = shared
        .iter()
        .copied()
        .max_by_key(|&(q, n)| (n, std::cmp::Reverse(q)))
        .filter(|&(_, n)| n >= 2);
    if let Some((q, _)) = best {
        // Joined at those vertices, unless a face of the scrap would lose a corner.
        let mut to: FastMap<u32, u32> = FastMap::default();
        let mut pieces: Vec<u32> = Vec::new();
        for &(v, here) in &copies {
            if let Some(&(w, i)) = here.iter().find(|&&(_, i)| part_of_piece(i) == q) {
                to.insert(v, w);
                if !pieces.contains(&i) {
                    pieces.push(i);
                }
            }
        }
        let joined = |t: [u32; 3]| t.map(|v| to.get(&v).copied().unwrap_or(v));
        let degenerate = comps[s].iter().any(|&f| {
            let t = joined(mesh.triangles[f as usize]);
            t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
        });
        if !degenerate {
            for &f in &comps[s] {
                mesh.triangles[f as usize] = joined(mesh.triangles[f as usize]);
                part[f as usize] = q;
            }
            return Some(pieces);
        }
    }
    None
}

/// Each face of a small scrap takes the part of the nearest kept face.
fn nearest_part(part: &mut [u8], faces: &[u32], grid: &Grid, centres: &[Vec3]) {
    for &f in faces {
        let p = centres[f as usize];
        let mut best = (f32::MAX, None);
        for &(g, _) in near(cell(p)).filter_map(|c| grid.get(&c)).flatten() {
            let d = centres[g as usize].distance_squared(p);
            if d < best.0 {
                best = (d, Some(g));
            }
        }
        if let Some(g) = best.1 {
            part[f as usize] = part[g as usize];
        }
    }
}

/// Each joined scrap and the pieces it joins (it may bridge several) become one piece, faces in
/// increasing order, largest piece first.
fn merged(comps: Vec<Vec<u32>>, joins: &[(usize, Vec<u32>)]) -> Vec<Vec<u32>> {
    let mut sets = crate::geom::mesh::UnionFind::new(comps.len());
    for (s, pieces) in joins {
        for &i in pieces {
            sets.union(*s, i as usize);
        }
    }
    let mut merged: Vec<Vec<u32>> = vec![Vec::new(); comps.len()];
    for (i, faces) in comps.into_iter().enumerate() {
        merged[sets.find(i)].extend(faces);
    }
    let mut out: Vec<Vec<u32>> = merged
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(|mut c| {
            c.sort_unstable();
            c
        })
        .collect();
    out.sort_by_key(|c| std::cmp::Reverse(c.len()));
    out
}
