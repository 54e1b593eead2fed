//! A piece cut to a disk: a tube opened along the shortest path of edges between its loops, a closed cup slit from its rim to its far end.

use super::*;

/// Cuts a piece with several boundary loops open along shortest edge paths from its first loop
/// to each other loop, so it becomes a disk. Returns the cut mesh, the vertex pairs the cut
/// made (original vertex, its copy), the cut mesh's boundary loops and its faces' neighbours.
pub(super) fn cut_to_disk(
    mut out: TriMesh,
) -> (TriMesh, Vec<(u32, u32)>, Vec<Vec<u32>>, Vec<[u32; 3]>) {
    let mut pairs = Vec::new();
    let (mut neighbours, mut loops) = out.face_neighbours_and_rims();
    for _ in 0..8 {
        if loops.len() <= 1 {
            break;
        }
        let path = shortest_path_between(&out, &loops);
        if path.len() < 2 {
            break;
        }
        pairs.extend(split_along_path(&mut out, &path, false));
        (neighbours, loops) = out.face_neighbours_and_rims();
    }
    // A cup (a sleeve a scan closed at its cuff): one rim, but far more cloth inside it than a
    // flat piece can hold (a plane region of perimeter P has at most P² / 4π). It is slit from
    // its rim to the point farthest in, so it can open out.
    if loops.len() == 1 {
        let rim = &loops[0];
        let perimeter: f64 = (0..rim.len())
            .map(|i| {
                let (a, b) = (rim[i] as usize, rim[(i + 1) % rim.len()] as usize);
                out.positions[a].distance(out.positions[b]) as f64
            })
            .sum();
        let area = out.area();
        if area > CUP_AREA * perimeter * perimeter / (4.0 * std::f64::consts::PI) {
            let path = farthest_from_rim(&out, rim);
            if path.len() >= 3 {
                pairs.extend(split_along_path(&mut out, &path, true));
                (neighbours, loops) = out.face_neighbours_and_rims();
            }
        }
    }
    (out, pairs, loops, neighbours)
}

/// How many times the most area a flat piece can have inside its rim a piece must have to be
/// slit open as a cup (a sphere's cap of 40° has 1.1, a 5 cm sleeve 40 cm long closed at its
/// end 17).
pub(super) const CUP_AREA: f64 = 3.0;

/// The shortest edge path from the boundary loop `rim` to the vertex farthest from it along
/// such paths (interior steps only), starting on the rim.
pub(super) fn farthest_from_rim(mesh: &TriMesh, rim: &[u32]) -> Vec<u32> {
    let mut on_rim = vec![false; mesh.positions.len()];
    for &v in rim {
        on_rim[v as usize] = true;
    }
    let (dist, prev, _) = edge_dijkstra(mesh, rim, |_, _| true, |w| !on_rim[w as usize], |_| false);
    // The farthest reached (the first of equals).
    let far = (0..dist.len())
        .filter(|&v| dist[v].is_finite())
        .max_by(|&a, &b| dist[a].total_cmp(&dist[b]).then(b.cmp(&a)));
    far.map_or_else(Vec::new, |v| path_back(&prev, v as u32))
}

/// A heap entry of the edge Dijkstra: (distance, vertex), nearest first.
#[derive(PartialEq)]
pub(super) struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0)
    }
}

/// Dijkstra over the mesh's edges (3D lengths) from the vertices `from`: each vertex's distance
/// and the vertex it was reached from. The search goes on from a vertex `v` reached at distance
/// `d` only if `expand(v, d)`, steps onto `w` only if `enter(w)`, and ends at the first vertex
/// `stop` takes (returned).
pub(super) fn edge_dijkstra(
    mesh: &TriMesh,
    from: &[u32],
    expand: impl Fn(u32, f64) -> bool,
    enter: impl Fn(u32) -> bool,
    stop: impl Fn(u32) -> bool,
) -> (Vec<f64>, Vec<u32>, Option<u32>) {
    let n = mesh.positions.len();
    let adjacent = super::super::mesh::vertex_neighbours(n, &mesh.triangles);
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    for &v in from {
        dist[v as usize] = 0.0;
        heap.push(Item(0.0, v));
    }
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        if stop(v) {
            return (dist, prev, Some(v));
        }
        if !expand(v, d) {
            continue;
        }
        for &w in adjacent.of(v as usize) {
            if !enter(w) {
                continue;
            }
            let nd = d + mesh.positions[v as usize].distance(mesh.positions[w as usize]) as f64;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                prev[w as usize] = v;
                heap.push(Item(nd, w));
            }
        }
    }
    (dist, prev, None)
}

/// The path `edge_dijkstra` found to `v`, from where it started.
pub(super) fn path_back(prev: &[u32], v: u32) -> Vec<u32> {
    let mut path = vec![v];
    let mut c = v;
    while prev[c as usize] != u32::MAX {
        c = prev[c as usize];
        path.push(c);
    }
    path.reverse();
    path
}

/// Dijkstra over edges from any vertex of the first of the boundary `loops` to the nearest
/// vertex of the others.
pub(super) fn shortest_path_between(mesh: &TriMesh, loops: &[Vec<u32>]) -> Vec<u32> {
    let (from, to) = (&loops[0], loops[1..].concat());
    let n = mesh.positions.len();
    let mut target = vec![false; n];
    for &v in &to {
        target[v as usize] = true;
    }
    // Paths may not run along a boundary (they would not open the piece): interior steps only,
    // except the first step off `from` and the last onto `to`.
    let mut on_boundary = vec![false; n];
    for &v in loops.iter().flatten() {
        on_boundary[v as usize] = true;
    }
    let (_, prev, end) = edge_dijkstra(
        mesh,
        from,
        |v, d| !(on_boundary[v as usize] && d > 0.0),
        |w| !on_boundary[w as usize] || target[w as usize],
        |v| target[v as usize],
    );
    end.map_or_else(Vec::new, |v| path_back(&prev, v))
}

/// Splits the mesh along an edge path that starts on a boundary and ends on one, or (`tip`)
/// inside the piece, a slit: every path vertex but a tip gets a copy used by the faces on one
/// side of the path. Returns (vertex, copy) pairs.
pub(super) fn split_along_path(mesh: &mut TriMesh, path: &[u32], tip: bool) -> Vec<(u32, u32)> {
    let n = mesh.positions.len();
    // Each path vertex's place on the path (a shortest path passes a vertex once): an edge is a
    // path edge when its ends are next to each other there.
    let mut place = vec![u32::MAX; n];
    for (i, &v) in path.iter().enumerate() {
        place[v as usize] = i as u32;
    }
    let on_path = |a: u32, b: u32| {
        let (i, j) = (place[a as usize], place[b as usize]);
        i != u32::MAX && j != u32::MAX && i.abs_diff(j) == 1
    };
    let last = path.len() as u32 - 1;
    let split = |v: u32| {
        let i = place[v as usize];
        i != u32::MAX && !(tip && i == last)
    };
    // Faces round each path vertex, grouped into fans split by path edges and boundary edges;
    // the fan on the right of the path's direction takes the copy.
    let around = Buckets::new(n, |sink| {
        for (f, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                sink.put(v, f as u32);
            }
        }
    });
    let faces_of = |v: u32| around.of(v as usize);
    // The faces on the right of the path: those having a directed path edge b→a (a→b on the
    // left), then grown round each vertex without crossing path edges.
    let mut right = vec![false; mesh.triangles.len()];
    let mut stack = Vec::new();
    for w in path.windows(2) {
        for &f in faces_of(w[0]) {
            let t = mesh.triangles[f as usize];
            for k in 0..3 {
                if t[k] == w[1] && t[(k + 1) % 3] == w[0] && !right[f as usize] {
                    right[f as usize] = true;
                    stack.push(f);
                }
            }
        }
    }
    while let Some(f) = stack.pop() {
        let t = mesh.triangles[f as usize];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if on_path(a, b) {
                continue;
            }
            // Only spread round path vertices that are split: across an edge touching one (not
            // round a tip, which both sides keep).
            if !split(a) && !split(b) {
                continue;
            }
            for &g in faces_of(a) {
                let u = mesh.triangles[g as usize];
                if right[g as usize] || !u.contains(&b) {
                    continue;
                }
                right[g as usize] = true;
                stack.push(g);
            }
        }
    }
    let mut pairs = Vec::new();
    for &v in &path[..path.len() - usize::from(tip)] {
        let copy = mesh.positions.len() as u32;
        mesh.positions.push(mesh.positions[v as usize]);
        if let Some(uv) = mesh.uvs.as_mut() {
            let u = uv[v as usize];
            uv.push(u);
        }
        let mut used = false;
        for &f in faces_of(v) {
            if right[f as usize] {
                for c in mesh.triangles[f as usize].iter_mut() {
                    if *c == v {
                        *c = copy;
                        used = true;
                    }
                }
            }
        }
        if used {
            pairs.push((v, copy));
        } else {
            mesh.positions.pop();
            if let Some(uv) = mesh.uvs.as_mut() {
                uv.pop();
            }
        }
    }
    mesh.normals = None;
    pairs
}
