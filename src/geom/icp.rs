//! Iterative closest point: a source cloud moved rigidly onto a target. Each iteration pairs
//! every moved source point with its nearest target point (kd-tree) within a distance, rejects
//! pairs farther than that, and solves the best rigid motion for the pairs — point to point
//! (Horn's closed form, quaternion of the largest eigenvalue) or point to plane (the linearised
//! 6×6 least squares on the target's normals). One iteration is one unit of work of the job.

use crate::geom::kdtree::KdTree;
use crate::job::{Budget, Job, Progress, Step};
use glam::{DMat3, DQuat, DVec3, Vec3, Vec4};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    PointToPoint,
    PointToPlane,
}

#[derive(Clone, Copy, Debug)]
pub struct IcpParams {
    pub method: Method,
    /// Pairs farther apart than this (m) are rejected.
    pub max_distance: f32,
    pub iterations: usize,
}

/// A rigid motion p ↦ R p + t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    pub rotation: DMat3,
    pub translation: DVec3,
}

impl Rigid {
    pub const IDENTITY: Rigid = Rigid {
        rotation: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };
    pub fn apply(&self, p: Vec3) -> Vec3 {
        (self.rotation * p.as_dvec3() + self.translation).as_vec3()
    }
    /// `self` after `other`.
    pub fn then(&self, next: &Rigid) -> Rigid {
        Rigid {
            rotation: next.rotation * self.rotation,
            translation: next.rotation * self.translation + next.translation,
        }
    }
    /// The rotation's angle (degrees).
    pub fn angle_deg(&self) -> f64 {
        let c = ((self.rotation.x_axis.x + self.rotation.y_axis.y + self.rotation.z_axis.z - 1.0)
            * 0.5)
            .clamp(-1.0, 1.0);
        c.acos().to_degrees()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct IcpResult {
    #[serde(skip)]
    pub transform: Rigid,
    /// Share of source points with a pair within `max_distance`, at the final transform.
    pub fitness: f64,
    /// RMS distance of those pairs (m).
    pub inlier_rmse: f64,
    pub correspondences: usize,
    pub iterations: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IcpError {
    #[error("the {0} cloud is empty")]
    Empty(&'static str),
    #[error(
        "point to plane needs one normal per target point ({normals} normals for {points} points)"
    )]
    Normals { points: usize, normals: usize },
}

pub struct Icp {
    source: Vec<Vec3>,
    tree: KdTree,
    normals: Vec<Vec3>,
    params: IcpParams,
    transform: Rigid,
    done: usize,
    /// Each source point's nearest target points, kept while they still answer exactly.
    tracks: Vec<Track>,
    /// How many points needed a tree search at the last pairing.
    searched: usize,
}

/// Candidates per source point: the K nearest target points to where the point was (`at`),
/// all of them within `reach`. While the point has moved by δ and its best candidate is at
/// distance d with d + δ < reach, every target point nearer than d lay within reach of `at`, so
/// it is a candidate: the best candidate is the exact nearest point, with no tree search.
#[derive(Clone, Copy)]
struct Track {
    at: Vec3,
    /// Where the point was at the last iteration, and its partner there.
    last: Vec3,
    partner: u32,
    reach: f32,
    n: u8,
    ids: [u32; TRACK_K],
    /// The candidates' positions by coordinate in lanes of four (their distances are a few
    /// vector operations, with no lookups); slots past `n` at infinity.
    x: [Vec4; LANES],
    y: [Vec4; LANES],
    z: [Vec4; LANES],
}

/// Eight: fewer instructions on the ICP bench than 4, 12 or 16 (callgrind), the same pairs.
const TRACK_K: usize = 8;
const LANES: usize = TRACK_K / 4;
/// A point that moved less than this (m) in its last iteration is likely to stay near: its
/// candidates are worth a k-nearest search. Faster movers get a plain nearest search.
const SETTLING: f32 = 0.002;

impl Track {
    /// Each candidate's squared distance from `m`, by lanes of four.
    #[inline]
    fn distances(&self, m: Vec3) -> [Vec4; LANES] {
        std::array::from_fn(|l| {
            let (dx, dy, dz) = (
                self.x[l] - Vec4::splat(m.x),
                self.y[l] - Vec4::splat(m.y),
                self.z[l] - Vec4::splat(m.z),
            );
            dx * dx + dy * dy + dz * dz
        })
    }

    /// The nearest target point to `m` (index, squared distance) when the candidates answer it
    /// exactly.
    fn exact(&self, m: Vec3) -> Option<(u32, f32)> {
        if self.n == 0 {
            return None;
        }
        let moved = m.distance(self.at);
        let d2 = self.distances(m);
        let min = d2[1..].iter().fold(d2[0], |a, &b| a.min(b)).min_element();
        // The first candidate at that distance (the nearest to `at` among ties).
        let at = d2.iter().enumerate().fold(0u32, |a, (l, d)| {
            a | d.cmpeq(Vec4::splat(min)).bitmask() << (4 * l)
        });
        if at == 0 {
            return None;
        }
        let j = at.trailing_zeros() as usize;
        (min.sqrt() + moved < self.reach).then_some((self.ids[j], min))
    }

    /// Takes the k nearest target points to `m` (ascending) as the candidates.
    fn reset(&mut self, m: Vec3, knn: &[(u32, f32)], tree: &KdTree) {
        self.at = m;
        self.n = knn.len() as u8;
        for j in 0..TRACK_K {
            let (id, p) = match knn.get(j) {
                Some(e) => (e.0, tree.point(e.0)),
                None => (0, Vec3::INFINITY),
            };
            self.ids[j] = id;
            let (l, k) = (j / 4, j % 4);
            (self.x[l][k], self.y[l][k], self.z[l][k]) = (p.x, p.y, p.z);
        }
        // Fewer points than K: every point is a candidate.
        self.reach = if knn.len() < TRACK_K {
            f32::INFINITY
        } else {
            knn[TRACK_K - 1].1.sqrt()
        };
    }

    const EMPTY: Track = Track {
        at: Vec3::ZERO,
        last: Vec3::INFINITY,
        partner: u32::MAX,
        reach: 0.0,
        n: 0,
        ids: [0; TRACK_K],
        x: [Vec4::INFINITY; LANES],
        y: [Vec4::INFINITY; LANES],
        z: [Vec4::INFINITY; LANES],
    };
}

impl Icp {
    pub fn new(
        source: &[Vec3],
        target: &[Vec3],
        target_normals: &[Vec3],
        params: IcpParams,
    ) -> Result<Icp, IcpError> {
        if source.is_empty() {
            return Err(IcpError::Empty("source"));
        }
        if target.is_empty() {
            return Err(IcpError::Empty("target"));
        }
        if params.method == Method::PointToPlane && target_normals.len() != target.len() {
            return Err(IcpError::Normals {
                points: target.len(),
                normals: target_normals.len(),
            });
        }
        Ok(Icp {
            source: source.to_vec(),
            tree: KdTree::new(target),
            normals: target_normals.to_vec(),
            params,
            transform: Rigid::IDENTITY,
            done: 0,
            tracks: vec![Track::EMPTY; source.len()],
            searched: source.len(),
        })
    }

    pub fn transform(&self) -> Rigid {
        self.transform
    }

    /// Pairs (moved source point, target index, squared distance) at the current transform, by
    /// a full search bounded by each point's last partner (the final evaluation, and the check
    /// of the tracked pairs).
    #[cfg(test)]
    fn pairs(&self) -> Vec<(Vec3, u32, f32)> {
        let idx: Vec<u32> = (0..self.source.len() as u32).collect();
        // (moved point, partner, squared distance) per source point, in parallel chunks.
        let found = crate::par::map_chunks(&idx, |chunk| {
            chunk
                .iter()
                .map(|&k| {
                    let m = self.transform.apply(self.source[k as usize]);
                    let hint = self.tracks[k as usize].partner;
                    let hint = (hint != u32::MAX).then_some(hint);
                    match self.tree.nearest_from(m, self.params.max_distance, hint) {
                        Some((i, d2)) => (m, i, d2),
                        None => (m, u32::MAX, f32::INFINITY),
                    }
                })
                .collect()
        });
        found.into_iter().filter(|f| f.1 != u32::MAX).collect()
    }

    /// As [`Icp::pairs`], answered from each point's candidates where they are still exact
    /// (the usual case once ICP has begun to converge), by a k-nearest search where not.
    fn tracked_pairs(&mut self) -> Vec<(Vec3, u32, f32)> {
        let (tree, transform, max) = (&self.tree, self.transform, self.params.max_distance);
        let mut work: Vec<(Vec3, &mut Track)> = self
            .source
            .iter()
            .copied()
            .zip(self.tracks.iter_mut())
            .collect();
        // Tracked points cost a few distances each, searched ones a tree walk: threads pay
        // while many points were still searched last time (early iterations), not after.
        let per_thread = if self.searched > 1024 {
            1024
        } else {
            usize::MAX
        };
        let searched = std::sync::atomic::AtomicUsize::new(0);
        let found = crate::par::map_chunks_mut(&mut work, per_thread, |chunk| {
            let mut knn = Vec::with_capacity(TRACK_K);
            let mut misses = 0;
            let pairs = chunk
                .iter_mut()
                .map(|(p, track)| {
                    let m = transform.apply(*p);
                    let exact = track.exact(m);
                    misses += exact.is_none() as usize;
                    let (i, d2) = match exact {
                        Some(b) => b,
                        None if m.distance(track.last) >= SETTLING => {
                            track.n = 0;
                            let hint = (track.partner != u32::MAX).then_some(track.partner);
                            tree.nearest_from(m, f32::INFINITY, hint)
                                .unwrap_or((u32::MAX, f32::INFINITY))
                        }
                        None => {
                            // The old candidates, all still within their farthest's
                            // distance, bound the search.
                            let bound = if track.n as usize == TRACK_K {
                                let d2 = track.distances(m);
                                d2[1..]
                                    .iter()
                                    .fold(d2[0], |a, &b| a.max(b))
                                    .max_element()
                                    .next_up()
                            } else {
                                f32::INFINITY
                            };
                            tree.nearest_k_within(m, TRACK_K, bound, &mut knn);
                            track.reset(m, &knn, tree);
                            knn.first().copied().unwrap_or((u32::MAX, f32::INFINITY))
                        }
                    };
                    track.last = m;
                    track.partner = i;
                    (m, i, d2)
                })
                .collect::<Vec<_>>();
            // Counted once a chunk: one shared counter bumped per point would bounce between
            // the cores.
            searched.fetch_add(misses, std::sync::atomic::Ordering::Relaxed);
            pairs
        });
        self.searched = searched.into_inner();
        found
            .into_iter()
            .filter(|f| f.1 != u32::MAX && f.2 <= max * max)
            .collect()
    }

    /// One iteration: pair, solve, move.
    fn iterate(&mut self) {
        let pairs = self.tracked_pairs();
        if pairs.len() < 3 {
            return;
        }
        let update = match self.params.method {
            Method::PointToPoint => point_to_point(&pairs, &self.tree),
            Method::PointToPlane => point_to_plane(&pairs, &self.tree, &self.normals),
        };
        if let Some(u) = update {
            self.transform = self.transform.then(&u);
        }
    }

    /// The pairs at the current transform, from the tracks where they answer exactly, else by
    /// a search (the same pairs as [`Icp::pairs`]).
    fn final_pairs(&self) -> Vec<(Vec3, u32, f32)> {
        let max = self.params.max_distance;
        let work: Vec<(Vec3, &Track)> = self.source.iter().copied().zip(&self.tracks).collect();
        let found = crate::par::map_chunks(&work, |chunk| {
            chunk
                .iter()
                .map(|&(p, track)| {
                    let m = self.transform.apply(p);
                    let found = track.exact(m).or_else(|| {
                        let hint = (track.partner != u32::MAX).then_some(track.partner);
                        self.tree.nearest_from(m, max, hint)
                    });
                    match found {
                        Some((i, d2)) if d2 <= max * max => (m, i, d2),
                        _ => (m, u32::MAX, f32::INFINITY),
                    }
                })
                .collect()
        });
        found.into_iter().filter(|f| f.1 != u32::MAX).collect()
    }

    pub fn evaluate(&self) -> IcpResult {
        let pairs = self.final_pairs();
        let n = pairs.len();
        let sum: f64 = pairs.iter().map(|p| p.2 as f64).sum();
        IcpResult {
            transform: self.transform,
            fitness: n as f64 / self.source.len() as f64,
            inlier_rmse: if n > 0 { (sum / n as f64).sqrt() } else { 0.0 },
            correspondences: n,
            iterations: self.done,
        }
    }
}

impl Job for Icp {
    type Output = IcpResult;
    fn step(&mut self, budget: &mut Budget) -> Step<IcpResult> {
        while self.done < self.params.iterations {
            if !budget.take() {
                return Step::Working(Progress {
                    done: self.done as u64,
                    total: self.params.iterations as u64,
                    stage: "ICP",
                });
            }
            self.iterate();
            self.done += 1;
        }
        Step::Done(self.evaluate())
    }
}

/// Horn's closed-form rigid motion for point pairs.
fn point_to_point(pairs: &[(Vec3, u32, f32)], tree: &KdTree) -> Option<Rigid> {
    let n = pairs.len() as f64;
    let (mut pc, mut qc) = (DVec3::ZERO, DVec3::ZERO);
    for &(p, i, _) in pairs {
        pc += p.as_dvec3();
        qc += tree.point(i).as_dvec3();
    }
    pc /= n;
    qc /= n;
    let mut s = [[0.0f64; 3]; 3];
    for &(p, i, _) in pairs {
        let a = p.as_dvec3() - pc;
        let b = tree.point(i).as_dvec3() - qc;
        for r in 0..3 {
            for c in 0..3 {
                s[r][c] += a[r] * b[c];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let m = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let q = largest_eigenvector(m);
    let rot = DQuat::from_xyzw(q[1], q[2], q[3], q[0]).normalize();
    let rotation = DMat3::from_quat(rot);
    Some(Rigid {
        rotation,
        translation: qc - rotation * pc,
    })
}

/// The unit eigenvector of the largest eigenvalue of a symmetric 4×4 matrix (cyclic Jacobi).
fn largest_eigenvector(mut a: [[f64; 4]; 4]) -> [f64; 4] {
    let mut v = [[0.0f64; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _ in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let best = (0..4)
        .max_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))
        .expect("four");
    [v[0][best], v[1][best], v[2][best], v[3][best]]
}

/// The linearised point-to-plane step: minimise Σ ((R p + t − q) · n)² for small rotations,
/// R = Rz(γ) Ry(β) Rx(α).
fn point_to_plane(pairs: &[(Vec3, u32, f32)], tree: &KdTree, normals: &[Vec3]) -> Option<Rigid> {
    let mut ata = [[0.0f64; 6]; 6];
    let mut atb = [0.0f64; 6];
    for &(p, i, _) in pairs {
        let (p, q, n) = (
            p.as_dvec3(),
            tree.point(i).as_dvec3(),
            normals[i as usize].as_dvec3(),
        );
        let c = p.cross(n);
        let row = [c.x, c.y, c.z, n.x, n.y, n.z];
        let r = (p - q).dot(n);
        for a in 0..6 {
            atb[a] -= row[a] * r;
            for b in 0..6 {
                ata[a][b] += row[a] * row[b];
            }
        }
    }
    let x = solve6(ata, atb)?;
    let rotation =
        DMat3::from_rotation_z(x[2]) * DMat3::from_rotation_y(x[1]) * DMat3::from_rotation_x(x[0]);
    Some(Rigid {
        rotation,
        translation: DVec3::new(x[3], x[4], x[5]),
    })
}

/// Solves a symmetric positive definite 6×6 system by Cholesky; `None` if it is singular.
fn solve6(a: [[f64; 6]; 6], b: [f64; 6]) -> Option<[f64; 6]> {
    let mut l = [[0.0f64; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 1e-18 {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = [0.0f64; 6];
    for i in 0..6 {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0f64; 6];
    for i in (0..6).rev() {
        x[i] = (y[i] - (i + 1..6).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::job::{Budget, Job, Step};

    /// Points on a bumpy, curved patch (so both methods are well posed), their normals.
    fn surface() -> (Vec<Vec3>, Vec<Vec3>) {
        let f = |x: f32, z: f32| 0.02 * (20.0 * x).sin() * (17.0 * z).cos() + 0.2 * x * x;
        let mut p = Vec::new();
        let mut n = Vec::new();
        // Jittered samples: a regular grid lets point-to-point ICP lock one grid step off.
        let mut rng = crate::testing::Xorshift(987654321u64);
        let mut rnd = move || rng.unit();
        for _ in 0..3600 {
            {
                let (x, z) = (-0.3 + 0.6 * rnd(), -0.3 + 0.6 * rnd());
                let h = 1e-3;
                let dx = (f(x + h, z) - f(x - h, z)) / (2.0 * h);
                let dz = (f(x, z + h) - f(x, z - h)) / (2.0 * h);
                p.push(Vec3::new(x, f(x, z), z));
                n.push(Vec3::new(-dx, 1.0, -dz).normalize());
            }
        }
        (p, n)
    }

    /// A known rotation and translation is undone by both methods.
    #[test]
    fn a_known_motion_is_recovered() {
        let (target, normals) = surface();
        let motion = Rigid {
            rotation: DMat3::from_axis_angle(
                DVec3::new(1.0, 2.0, 3.0).normalize(),
                4f64.to_radians(),
            ),
            translation: DVec3::new(0.015, -0.01, 0.01),
        };
        // Every target point, moved: at convergence each pairs with its own original.
        let source: Vec<Vec3> = target.iter().map(|&p| motion.apply(p)).collect();
        for method in [Method::PointToPoint, Method::PointToPlane] {
            let mut icp = Icp::new(
                &source,
                &target,
                &normals,
                IcpParams {
                    method,
                    max_distance: 0.1,
                    iterations: 100,
                },
            )
            .unwrap();
            let r = icp.run();
            // The estimate composed with the motion is the identity.
            let back = motion.then(&r.transform);
            println!(
                "{method:?}: angle {:.4}°, rmse {:.2e}",
                back.angle_deg(),
                r.inlier_rmse
            );
            assert!(back.angle_deg() < 0.05, "{method:?}: {}", back.angle_deg());
            assert!(back.translation.length() < 1e-3, "{method:?}");
            assert!(r.fitness > 0.99 && r.inlier_rmse < 1e-3);
        }
    }

    /// Stepped one iteration at a time, ICP ends exactly where one unlimited step ends.
    #[test]
    fn small_budgets_give_the_same_result() {
        let (target, normals) = surface();
        let motion = Rigid {
            rotation: DMat3::from_rotation_y(0.05),
            translation: DVec3::new(0.01, 0.0, 0.0),
        };
        let source: Vec<Vec3> = target.iter().step_by(5).map(|&p| motion.apply(p)).collect();
        let params = IcpParams {
            method: Method::PointToPlane,
            max_distance: 0.05,
            iterations: 20,
        };
        let whole = Icp::new(&source, &target, &normals, params).unwrap().run();
        let mut job = Icp::new(&source, &target, &normals, params).unwrap();
        let mut steps = 0;
        let stepped = loop {
            steps += 1;
            match job.step(&mut Budget::units(1)) {
                Step::Done(r) => break r,
                Step::Working(p) => assert_eq!(p.total, 20),
            }
        };
        assert_eq!(steps, 20);
        assert_eq!(whole.transform, stepped.transform);
    }

    /// The candidates kept per point answer exactly what a full search answers, as the source
    /// moves by steps large and small.
    #[test]
    fn tracked_pairs_are_the_nearest_points() {
        let (target, normals) = surface();
        let source: Vec<Vec3> = target
            .iter()
            .step_by(3)
            .map(|&p| p + Vec3::Y * 0.01)
            .collect();
        let params = IcpParams {
            method: Method::PointToPlane,
            max_distance: 0.05,
            iterations: 1,
        };
        let mut icp = Icp::new(&source, &target, &normals, params).unwrap();
        let mut angle = 0.0;
        for step in 0..40 {
            // Big moves first, then ever smaller ones, as ICP converges.
            angle += 0.05 / (1.0 + step as f64);
            icp.transform = Rigid {
                rotation: DMat3::from_rotation_y(angle),
                translation: DVec3::new(0.002 * angle, 0.0, -0.001 * angle),
            };
            // The final evaluation's pairs (tracks read, not moved on), then the iteration's.
            let last = icp.final_pairs();
            let tracked = icp.tracked_pairs();
            let full = icp.pairs();
            assert_eq!(tracked.len(), full.len(), "step {step}");
            assert_eq!(last.len(), full.len(), "step {step}");
            for ((a, b), c) in tracked.iter().zip(&full).zip(&last) {
                assert_eq!(a.1, b.1, "step {step}");
                assert_eq!(a.2, b.2);
                assert_eq!((c.1, c.2), (b.1, b.2), "step {step}");
            }
        }
    }

    /// Horn's closed form is exact for exact pairs.
    #[test]
    fn horn_is_exact_for_exact_pairs() {
        let (pts, _) = surface();
        let motion = Rigid {
            rotation: DMat3::from_axis_angle(DVec3::new(0.3, -1.0, 0.5).normalize(), 0.7),
            translation: DVec3::new(0.1, 0.2, -0.3),
        };
        let target: Vec<Vec3> = pts.iter().map(|&p| motion.apply(p)).collect();
        let tree = KdTree::new(&target);
        let pairs: Vec<(Vec3, u32, f32)> = pts
            .iter()
            .map(|&p| (p, tree.nearest(motion.apply(p), 1e-3).unwrap().0, 0.0))
            .collect();
        let est = point_to_point(&pairs, &tree).unwrap();
        let err = motion.rotation.transpose() * est.rotation;
        let angle = Rigid {
            rotation: err,
            translation: DVec3::ZERO,
        }
        .angle_deg();
        assert!(angle < 1e-3, "{angle}");
        assert!((est.translation - motion.translation).length() < 1e-5);
    }

    #[test]
    fn bad_input_is_refused_in_words() {
        let p = [Vec3::ZERO; 3];
        let params = IcpParams {
            method: Method::PointToPlane,
            max_distance: 0.1,
            iterations: 1,
        };
        assert_eq!(
            Icp::new(&[], &p, &p, params).err(),
            Some(IcpError::Empty("source"))
        );
        let e = Icp::new(&p, &p, &p[..1], params).err().unwrap();
        assert!(e.to_string().contains("one normal per target point"));
    }
}
