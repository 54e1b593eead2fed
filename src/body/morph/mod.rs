//! Real bodies of any size: the MakeHuman hm08 base mesh morphed by MakeHuman's macro targets
//! (CC0, `assets/avatars/`), and the phenotype solved so the body measures what a visitor gave.
//!
//! A `.target` file lists `vertex offset_x offset_y offset_z` (decimetres) for the vertices it
//! moves. MakeHuman blends them by the product rule of its macro modifier: each macro variable
//! (gender, muscle, weight, height, proportions, race) is split into weights of its named
//! anchors, and a target named after several anchors (`universal-female-young-maxmuscle-
//! averageweight`) is added with the product of their weights. The avatars are young adults
//! (MakeHuman's age 0.5, 25 years): only the `young` targets are shipped.
//!
//! `fit` searches the phenotype (height, then weight, muscle and proportions) so that the body's
//! stature and tape girths, measured by `body::measure`, come as near the visitor's as the
//! model reaches; `body::resize` then takes the last millimetres (and whatever lies beyond the
//! model's range) by scaling.

use crate::body::measure::Measure;
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::Sex;
use super::measure::{MeasureError, measure_body};
use super::resize::{Targets, resize_body};
use crate::geom::mesh::TriMesh;

mod pack;

/// Vertices of the hm08 body group (the rest of `base.obj` is helper geometry).
pub const BODY_VERTICES: usize = 13_380;
const DM: f32 = 0.1;

/// MakeHuman's macro variables, each 0..1 with 0.5 the average; races are shares (normalised).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Phenotype {
    /// 0 female, 1 male.
    pub gender: f32,
    pub muscle: f32,
    pub weight: f32,
    pub height: f32,
    pub proportions: f32,
    pub african: f32,
    pub asian: f32,
    pub caucasian: f32,
    /// MakeHuman's measure modifiers, −1..1 (0 none): bust, waist and hip circumference.
    pub bust: f32,
    pub waist: f32,
    pub hips: f32,
}

impl Default for Phenotype {
    fn default() -> Phenotype {
        Phenotype {
            gender: 0.5,
            muscle: 0.5,
            weight: 0.5,
            height: 0.5,
            proportions: 0.5,
            african: 1.0 / 3.0,
            asian: 1.0 / 3.0,
            caucasian: 1.0 / 3.0,
            bust: 0.0,
            waist: 0.0,
            hips: 0.0,
        }
    }
}

impl Phenotype {
    pub fn of_sex(sex: Sex) -> Phenotype {
        Phenotype {
            gender: match sex {
                Sex::Female => 0.0,
                Sex::Male => 1.0,
            },
            ..Phenotype::default()
        }
    }

    /// Each target file's name (without `.target.gz`) and weight, MakeHuman's product rule.
    pub fn target_weights(&self) -> Vec<(String, f32)> {
        let c = |v: f32| v.clamp(0.0, 1.0);
        // min / average / max anchors of a 0..1 variable.
        let three = |v: f32| {
            let v = c(v);
            [
                (1.0 - 2.0 * v).max(0.0),
                1.0 - (2.0 * v - 1.0).abs(),
                (2.0 * v - 1.0).max(0.0),
            ]
        };
        let g = c(self.gender);
        let genders = [("female", 1.0 - g), ("male", g)];
        let muscles = ["minmuscle", "averagemuscle", "maxmuscle"]
            .into_iter()
            .zip(three(self.muscle));
        let weights: Vec<(&str, f32)> = ["minweight", "averageweight", "maxweight"]
            .into_iter()
            .zip(three(self.weight))
            .collect();
        let muscles: Vec<(&str, f32)> = muscles.collect();
        let h = c(self.height);
        let heights = [
            ("minheight", (1.0 - 2.0 * h).max(0.0)),
            ("maxheight", (2.0 * h - 1.0).max(0.0)),
        ];
        let p = c(self.proportions);
        let proportions = [
            ("idealproportions", (2.0 * p - 1.0).max(0.0)),
            ("uncommonproportions", (1.0 - 2.0 * p).max(0.0)),
        ];
        let races = [
            ("african", self.african.max(0.0)),
            ("asian", self.asian.max(0.0)),
            ("caucasian", self.caucasian.max(0.0)),
        ];
        let race_sum: f32 = races.iter().map(|r| r.1).sum();
        let mut out = Vec::new();
        for (gk, gw) in genders.into_iter().filter(|g| g.1 > 0.0) {
            for (rk, rw) in races {
                let share = if race_sum > 0.0 {
                    rw / race_sum
                } else {
                    1.0 / 3.0
                };
                if share > 0.0 {
                    out.push((format!("{rk}-{gk}-young"), gw * share));
                }
            }
            for &(mk, mw) in &muscles {
                for &(wk, ww) in &weights {
                    let base = gw * mw * ww;
                    if base <= 0.0 {
                        continue;
                    }
                    out.push((format!("universal-{gk}-young-{mk}-{wk}"), base));
                    for (hk, hw) in heights.into_iter().filter(|x| x.1 > 0.0) {
                        out.push((format!("height/{gk}-young-{mk}-{wk}-{hk}"), base * hw));
                    }
                    for (pk, pw) in proportions.into_iter().filter(|x| x.1 > 0.0) {
                        out.push((format!("proportions/{gk}-young-{mk}-{wk}-{pk}"), base * pw));
                    }
                }
            }
        }
        for (name, v) in [
            ("bust", self.bust),
            ("waist", self.waist),
            ("hips", self.hips),
        ] {
            let v = v.clamp(-1.0, 1.0);
            if v != 0.0 {
                let dir = if v > 0.0 { "incr" } else { "decr" };
                out.push((format!("measure/measure-{name}-circ-{dir}"), v.abs()));
            }
        }
        out
    }
}

#[derive(Debug, thiserror::Error)]
pub enum MorphError {
    #[error("the avatar body {0} cannot be read: {1}")]
    Io(PathBuf, std::io::Error),
    #[error("the avatar body {path}, line {line}: {why}")]
    Malformed {
        path: PathBuf,
        line: usize,
        why: String,
    },
    #[error("the avatar pack cannot be read: {0}")]
    Pack(String),
    #[error("the body shape file {0} is missing from the avatar folder")]
    MissingTarget(String),
    #[error(transparent)]
    Measure(#[from] MeasureError),
}

/// One target: the vertices it moves and by how much (metres).
#[derive(Clone, Debug, Default)]
struct Target {
    vertices: Vec<u32>,
    offsets: Vec<Vec3>,
}

/// An avatar file: its name (a target's key), its path (for messages), its bytes.
type AvatarFile = (String, PathBuf, Vec<u8>);

/// The avatar folder's base mesh and targets, keyed as the model keys them.
fn files_of(dir: &Path) -> Result<(AvatarFile, Vec<AvatarFile>), MorphError> {
    let obj = dir.join("hm08_base_body.obj");
    let bytes = std::fs::read(&obj).map_err(|e| MorphError::Io(obj.clone(), e))?;
    let base = ("hm08_base_body.obj".to_string(), obj, bytes);
    let mut targets = Vec::new();
    let root = dir.join("macrodetails");
    for sub in ["", "height", "proportions", "../measure"] {
        let folder = root.join(sub);
        let entries = std::fs::read_dir(&folder).map_err(|e| MorphError::Io(folder.clone(), e))?;
        let mut paths = Vec::new();
        for entry in entries {
            paths.push(entry.map_err(|e| MorphError::Io(folder.clone(), e))?.path());
        }
        // In name order, so a pack is the same bytes on every machine.
        paths.sort();
        for path in paths {
            let Some(name) = path
                .file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| n.strip_suffix(".target.gz"))
            else {
                continue;
            };
            let key = match sub {
                "" => name.to_string(),
                "../measure" => format!("measure/{name}"),
                _ => format!("{sub}/{name}"),
            };
            let bytes = std::fs::read(&path).map_err(|e| MorphError::Io(path.clone(), e))?;
            targets.push((key, path, bytes));
        }
    }
    Ok((base, targets))
}

/// The base body and its macro targets.
pub struct MacroModel {
    base: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    targets: HashMap<String, Target>,
}

impl MacroModel {
    /// Reads `dir/hm08_base_body.obj` and every `dir/macrodetails/**.target.gz`.
    pub fn load(dir: &Path) -> Result<MacroModel, MorphError> {
        let (obj, targets) = files_of(dir)?;
        MacroModel::from_files(&obj, &targets)
    }

    /// The model from its base mesh (name, path for messages, OBJ text) and its targets (each
    /// keyed as `load` keys them, gzipped).
    fn from_files(obj: &AvatarFile, targets: &[AvatarFile]) -> Result<MacroModel, MorphError> {
        let text = std::str::from_utf8(&obj.2).map_err(|_| MorphError::Malformed {
            path: obj.1.clone(),
            line: 0,
            why: "it is not text".into(),
        })?;
        let (base, triangles) = parse_obj(text, &obj.1)?;
        let mut out = HashMap::new();
        for (key, path, bytes) in targets {
            out.insert(key.clone(), read_target(bytes, path, base.len())?);
        }
        Ok(MacroModel {
            base,
            triangles,
            targets: out,
        })
    }

    /// The folder the app and the tests find the avatar data in: `assets/avatars` of the crate.
    pub fn default_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/avatars")
    }

    pub fn vertex_count(&self) -> usize {
        self.base.len()
    }

    /// The body of phenotype `p`, in metres, MakeHuman's frame (Y up, facing +Z).
    pub fn shape(&self, p: &Phenotype) -> Result<TriMesh, MorphError> {
        let mut pos = self.base.clone();
        for (name, w) in p.target_weights() {
            let t = self
                .targets
                .get(&name)
                .ok_or_else(|| MorphError::MissingTarget(format!("{name}.target.gz")))?;
            for (&v, &o) in t.vertices.iter().zip(&t.offsets) {
                pos[v as usize] += w * o;
            }
        }
        Ok(TriMesh::new(pos, self.triangles.clone()))
    }

    /// The phenotype of `sex` whose body measures nearest `want` (stature, chest, waist, hip;
    /// `None` keeps the model's own), and that body finished to the millimetre by `resize_body`.
    /// Height for the stature by bisection; weight for the girths together; then weight, muscle
    /// and MakeHuman's bust, waist and hip measure modifiers at once, each held towards its
    /// average by a small penalty (`Var::stiffness`), so that of the many bodies with the right
    /// girths (weight and muscle trade off almost freely) the most ordinary one is taken.
    pub fn fit(&self, sex: Sex, want: &Targets) -> Result<Fitted, MorphError> {
        let mut p = Phenotype::of_sex(sex);
        let stature = |m: &TriMesh| m.bounding_box().size().y as f64;
        for round in 0..2 {
            if let Some(s) = want.stature {
                // Stature is monotone in the height variable: bisection, 12 halvings ≈ 0.3 mm.
                let (mut lo, mut hi) = (0.0f32, 1.0f32);
                for _ in 0..12 {
                    let mid = 0.5 * (lo + hi);
                    let have = stature(&self.shape(&Phenotype { height: mid, ..p })?);
                    if have < s {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                p.height = 0.5 * (lo + hi);
            }
            let all = [Var::Weight, Var::Muscle, Var::Bust, Var::Waist, Var::Hips];
            self.solve_girths(&mut p, want, if round == 0 { &all[..1] } else { &all })?;
        }
        let morphed = self.shape(&p)?;
        let before = measure_body(&morphed)?.measurements;
        let mut mesh = resize_body(&morphed, want)?;
        // Standing on the floor at the origin (MakeHuman's origin is at the hips).
        let b = mesh.bounding_box();
        let shift = Vec3::new(-b.center().x, -b.min.y, -b.center().z);
        for q in mesh.positions.iter_mut() {
            *q += shift;
        }
        let get = |k: Measure| before.get(&k).copied();
        Ok(Fitted {
            phenotype: p,
            model_only: Targets {
                stature: get(Measure::Stature),
                chest: get(Measure::ChestGirth),
                waist: get(Measure::WaistGirth),
                hip: get(Measure::HipGirth),
            },
            mesh,
        })
    }

    /// Damped Gauss–Newton over `vars` on the three girths and the variables' penalties, inside
    /// the variables' ranges; a Jacobian by forward differences.
    fn solve_girths(
        &self,
        p: &mut Phenotype,
        want: &Targets,
        vars: &[Var],
    ) -> Result<(), MorphError> {
        let goals: Vec<(usize, f64)> = [want.chest, want.waist, want.hip]
            .into_iter()
            .enumerate()
            .filter_map(|(i, g)| g.map(|g| (i, g)))
            .collect();
        if goals.is_empty() {
            return Ok(());
        }
        let girths = |q: &Phenotype| -> Result<[f64; 3], MorphError> {
            let m = measure_body(&self.shape(q)?)?.measurements;
            let g = |k: Measure| m.get(&k).copied().unwrap_or(0.0);
            Ok([
                g(Measure::ChestGirth),
                g(Measure::WaistGirth),
                g(Measure::HipGirth),
            ])
        };
        // Girth errors (m), then each variable's distance from its average in metres of girth.
        let residual = |g: [f64; 3], q: &Phenotype| -> Vec<f64> {
            goals
                .iter()
                .map(|&(i, w)| g[i] - w)
                .chain(
                    vars.iter()
                        .map(|v| v.stiffness() * (v.get(q) - v.average()) as f64),
                )
                .collect()
        };
        let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
        let n = vars.len();
        let mut here = girths(p)?;
        let mut lambda = 1e-4;
        for _ in 0..6 {
            let r = residual(here, p);
            if r[..goals.len()].iter().all(|v| v.abs() < 0.001) {
                break;
            }
            let h = 0.04f32;
            let mut jac = vec![vec![0.0f64; n]; r.len()];
            for (k, var) in vars.iter().enumerate() {
                let x = var.get(p);
                // Step inwards at the range's upper end.
                let step = if x + h > var.range().1 { -h } else { h };
                let mut q = *p;
                var.set(&mut q, x + step);
                let gq = residual(girths(&q)?, &q);
                let real = (var.get(&q) - x) as f64;
                for (row, (a, b)) in jac.iter_mut().zip(gq.iter().zip(&r)) {
                    row[k] = (a - b) / real;
                }
            }
            // (JᵀJ + λ(1 + diag)) δ = −Jᵀr over the free variables: one at the end of its range
            // that the step would push further out is held there (an active set), else the
            // clamped step would follow a direction the linear model never meant.
            let mut improved = false;
            for _try in 0..4 {
                let mut free = vec![true; n];
                let d = loop {
                    let idx: Vec<usize> = (0..n).filter(|&k| free[k]).collect();
                    let m = idx.len();
                    let mut a = vec![vec![0.0f64; m]; m];
                    let mut b = vec![0.0f64; m];
                    for (row, rv) in jac.iter().zip(&r) {
                        for (i, &ki) in idx.iter().enumerate() {
                            b[i] -= row[ki] * rv;
                            for (j, &kj) in idx.iter().enumerate() {
                                a[i][j] += row[ki] * row[kj];
                            }
                        }
                    }
                    for (i, ai) in a.iter_mut().enumerate() {
                        ai[i] += lambda * (1.0 + ai[i]);
                    }
                    let Some(sol) = solve_small(a, b) else {
                        break None;
                    };
                    let mut d = vec![0.0; n];
                    for (&k, v) in idx.iter().zip(sol) {
                        d[k] = v;
                    }
                    let blocked: Vec<usize> = idx
                        .iter()
                        .copied()
                        .filter(|&k| {
                            let (lo, hi) = vars[k].range();
                            let x = vars[k].get(p);
                            (x <= lo && d[k] < 0.0) || (x >= hi && d[k] > 0.0)
                        })
                        .collect();
                    if blocked.is_empty() {
                        break Some(d);
                    }
                    for k in blocked {
                        free[k] = false;
                    }
                    if !free.contains(&true) {
                        break None;
                    }
                };
                let Some(d) = d else { break };
                let mut q = *p;
                for (var, dk) in vars.iter().zip(&d) {
                    var.set(&mut q, var.get(p) + *dk as f32);
                }
                let gq = girths(&q)?;
                if norm(&residual(gq, &q)) < norm(&r) {
                    *p = q;
                    here = gq;
                    lambda = (lambda * 0.3).max(1e-6);
                    improved = true;
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        Ok(())
    }
}

/// A phenotype variable the girth solver may move.
#[derive(Clone, Copy, Debug)]
enum Var {
    Weight,
    Muscle,
    Bust,
    Waist,
    Hips,
}

impl Var {
    fn range(self) -> (f32, f32) {
        match self {
            Var::Weight | Var::Muscle => (0.0, 1.0),
            Var::Bust | Var::Waist | Var::Hips => (-1.0, 1.0),
        }
    }
    fn average(self) -> f32 {
        match self {
            Var::Weight | Var::Muscle => 0.5,
            Var::Bust | Var::Waist | Var::Hips => 0.0,
        }
    }
    /// Metres of girth error one unit away from the average weighs as: weight moves freely (it
    /// is the build), muscle and the measure modifiers only as far as the girths need.
    fn stiffness(self) -> f64 {
        match self {
            Var::Weight => 0.002,
            Var::Muscle => 0.01,
            Var::Bust | Var::Waist | Var::Hips => 0.01,
        }
    }
    fn get(self, p: &Phenotype) -> f32 {
        match self {
            Var::Weight => p.weight,
            Var::Muscle => p.muscle,
            Var::Bust => p.bust,
            Var::Waist => p.waist,
            Var::Hips => p.hips,
        }
    }
    fn set(self, p: &mut Phenotype, v: f32) {
        let (lo, hi) = self.range();
        let v = v.clamp(lo, hi);
        match self {
            Var::Weight => p.weight = v,
            Var::Muscle => p.muscle = v,
            Var::Bust => p.bust = v,
            Var::Waist => p.waist = v,
            Var::Hips => p.hips = v,
        }
    }
}

/// A fitted avatar: the phenotype found, what the morph alone measured, and the finished body
/// (feet at y = 0, centred on the vertical axis, facing +Z).
pub struct Fitted {
    pub phenotype: Phenotype,
    pub model_only: Targets,
    pub mesh: TriMesh,
}

/// Gaussian elimination with partial pivoting for the solver's few unknowns.
fn solve_small(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() < 1e-14 {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// `v` and `f` lines in file order (targets address vertices by that order), in metres;
/// polygons fanned into triangles.
fn parse_obj(text: &str, path: &Path) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), MorphError> {
    let bad = |line: usize, why: String| MorphError::Malformed {
        path: path.to_path_buf(),
        line,
        why,
    };
    let mut pos = Vec::new();
    let mut faces = Vec::new();
    let mut corners: Vec<usize> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let xyz: Vec<f32> = it.take(3).filter_map(|s| s.parse().ok()).collect();
                if xyz.len() != 3 || xyz.iter().any(|c| !c.is_finite()) {
                    return Err(bad(n + 1, "a vertex without three numbers".into()));
                }
                pos.push(Vec3::new(xyz[0], xyz[1], xyz[2]) * DM);
            }
            Some("f") => {
                corners.clear();
                for c in it {
                    let i: usize = c
                        .split('/')
                        .next()
                        .and_then(|s| s.parse().ok())
                        .filter(|&i| i >= 1)
                        .ok_or_else(|| bad(n + 1, format!("face corner {c:?}")))?;
                    corners.push(i - 1);
                }
                if corners.len() < 3 {
                    return Err(bad(n + 1, "a face with fewer than three corners".into()));
                }
                for k in 1..corners.len() - 1 {
                    faces.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if pos.len() != BODY_VERTICES {
        return Err(bad(
            0,
            format!(
                "{} vertices, where the hm08 body has {BODY_VERTICES}",
                pos.len()
            ),
        ));
    }
    let tris = faces
        .into_iter()
        .map(|f| {
            if f.iter().any(|&i| i >= pos.len()) {
                Err(bad(0, "a face refers to a vertex that is not there".into()))
            } else {
                Ok(f.map(|i| i as u32))
            }
        })
        .collect::<Result<_, _>>()?;
    Ok((pos, tris))
}

/// A gzipped `.target` file's entries in file order: the vertex and its three offsets as
/// written (each line checked to be `vertex dx dy dz`, `dx dy dz` read by `offset`).
pub(super) fn target_entries<T>(
    gz: &[u8],
    path: &Path,
    offset: impl Fn(&str) -> Option<T>,
) -> Result<Vec<(u32, [T; 3])>, MorphError> {
    let mut text = String::new();
    flate2::read::GzDecoder::new(gz)
        .read_to_string(&mut text)
        .map_err(|e| MorphError::Io(path.to_path_buf(), e))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let parsed = (f.len() == 4)
            .then(|| {
                Some((
                    f[0].parse::<u32>().ok()?,
                    [offset(f[1])?, offset(f[2])?, offset(f[3])?],
                ))
            })
            .flatten();
        let Some(entry) = parsed else {
            return Err(MorphError::Malformed {
                path: path.to_path_buf(),
                line: n + 1,
                why: format!("expected `vertex dx dy dz`, found {line:?}"),
            });
        };
        out.push(entry);
    }
    Ok(out)
}

impl Target {
    /// Adds vertex `v` moved by `o` (the file's decimetres); a vertex beyond the body group
    /// (helper geometry) is dropped.
    pub(super) fn add(&mut self, v: u32, o: Vec3, body_vertices: usize) {
        if (v as usize) < body_vertices {
            self.vertices.push(v);
            self.offsets.push(o * DM);
        }
    }
}

/// A gzipped `.target`, its offsets read as written.
fn read_target(gz: &[u8], path: &Path, body_vertices: usize) -> Result<Target, MorphError> {
    let entries = target_entries(gz, path, |s| {
        s.parse::<f32>().ok().filter(|c| c.is_finite())
    })?;
    let mut t = Target::default();
    for (v, [x, y, z]) in entries {
        t.add(v, Vec3::new(x, y, z), body_vertices);
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The product rule at MakeHuman's defaults: each gender's universal average target at half,
    /// the races at a sixth each, no height or proportion targets.
    #[test]
    fn default_weights_follow_the_product_rule() {
        let w: HashMap<String, f32> = Phenotype::default().target_weights().into_iter().collect();
        assert_eq!(w.len(), 8, "{w:?}");
        assert!((w["universal-female-young-averagemuscle-averageweight"] - 0.5).abs() < 1e-6);
        assert!((w["asian-male-young"] - 1.0 / 6.0).abs() < 1e-6);
        let tall = Phenotype {
            gender: 1.0,
            height: 0.75,
            weight: 0.25,
            ..Phenotype::default()
        };
        let w: HashMap<String, f32> = tall.target_weights().into_iter().collect();
        // weight 0.25: min 0.5, average 0.5; height 0.75: max 0.5.
        let k = "height/male-young-averagemuscle-minweight-maxheight";
        assert!((w[k] - 0.25).abs() < 1e-6, "{k}: {}", w[k]);
        let total: f32 = w
            .iter()
            .filter(|(k, _)| k.starts_with("universal"))
            .map(|(_, v)| v)
            .sum();
        assert!((total - 1.0).abs() < 1e-6);
    }
}
