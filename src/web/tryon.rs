//! The try-on as the browser runs it: the same job as the booths' (`fit::try_on`), driven a few
//! units at a time by the page's worker, with what the page draws handed out as flat arrays
//! (the meshes) and JSON (the progress and the fit). The module `hakka-web` (in `wasm/`) is this
//! behind a plain C ABI; natively it is what the tests check the web build against.
//!
//! A mesh goes out as little-endian words: vertex count, triangle count, then the positions
//! (x, y, z as `f32`), the vertex normals (the same) and the triangles' corners (`u32`), which
//! the page views in place (`Float32Array`, `Uint32Array`) without parsing; a mesh's new shape
//! as its positions then its normals. The normals are the core's, so the page's thread does no
//! geometry at all.

use crate::body::measure::Measure;
use crate::body::morph::MacroModel;
use crate::body::pose::{Blend, POSES, Pose};
use crate::body::{BodyParams, Sex, Size};
use crate::fit::drape::DrapeParams;
use crate::fit::redress::RedressParams;
use crate::fit::try_on::{AvatarSpec, Hung, PosedHang, TriedOn, TryOn, TryOnError};
use crate::geom::io::{Format, ImportOptions, import};
use crate::geom::mesh::TriMesh;
use crate::job::{Budget, Job, Progress, Step};
use glam::Vec3;
use serde::Deserialize;
use serde_json::{Value, json};
use std::sync::Arc;

/// The most simulated seconds the browser's try-on lets the cloth settle (it ends sooner once
/// the cloth is still): half the booth's `fit::try_on::DRAPE_SECONDS`, as the browser's frames
/// are slower (the solver's scalar passes, about 63 ms a frame for a cardigan where the museum
/// takes 37), so a visitor waits about as long as at the museum's booth.
pub const WEB_DRAPE_SECONDS: f32 = 1.75;

/// What the page asks for, as JSON: `{"sex": "female", "size": "M"}`, with the visitor's own
/// measurements in centimetres where given (`stature_cm`, `chest_cm`, `waist_cm`, `hip_cm`), the
/// body (`body`), the exhibit's fabric (`fabric`) and the most the cloth settles for (`drape_s`, 0: not simulated;
/// [`WEB_DRAPE_SECONDS`] if left out).
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub struct Request {
    pub sex: String,
    pub size: String,
    pub stature_cm: Option<f32>,
    pub chest_cm: Option<f32>,
    pub waist_cm: Option<f32>,
    pub hip_cm: Option<f32>,
    pub drape_s: Option<f32>,
    /// The cloth, by name (`fit::fabric::FABRICS`); cotton if left out.
    pub fabric: Option<String>,
    /// `makehuman` (MakeHuman's body morphed to the measurements: the booths' avatar, needs
    /// the avatar data) or `mannequin` (the parametric one); MakeHuman's when its data is there.
    pub body: Option<String>,
}

/// The visitor's own measurements the avatar can be made to (cm): below and above these the
/// body model is out of its depth, and the page says so instead of drawing a monster.
pub const OWN_RANGE_CM: [(&str, f32, f32); 4] = [
    ("stature_cm", 120.0, 210.0),
    ("chest_cm", 60.0, 160.0),
    ("waist_cm", 50.0, 160.0),
    ("hip_cm", 70.0, 170.0),
];

impl Request {
    /// The avatar asked for, or what is wrong with the request, in words.
    pub fn avatar(&self) -> Result<AvatarSpec, String> {
        let sex = Sex::parse(&self.sex).ok_or_else(|| {
            format!(
                "“{}” is not a sex the avatars have (female, male)",
                self.sex
            )
        })?;
        let size = Size::parse(&self.size)
            .ok_or_else(|| format!("“{}” is not a size (S, M, L, XL)", self.size))?;
        let given = [self.stature_cm, self.chest_cm, self.waist_cm, self.hip_cm];
        let mut metres = [None; 4];
        for (i, ((name, lo, hi), v)) in OWN_RANGE_CM.iter().zip(given).enumerate() {
            if let Some(v) = v {
                if !(v.is_finite() && (*lo..=*hi).contains(&v)) {
                    return Err(format!(
                        "{} {v} cm: give one between {lo} and {hi} cm",
                        name.trim_end_matches("_cm")
                    ));
                }
                metres[i] = Some(v / 100.0);
            }
        }
        Ok(AvatarSpec {
            stature: metres[0],
            chest: metres[1],
            waist: metres[2],
            hip: metres[3],
            ..AvatarSpec::of_size(sex, size)
        })
    }
}

/// Where a web try-on is after a step.
#[derive(Debug, PartialEq)]
pub enum State {
    Working(Progress),
    Done,
    Failed(String),
}

/// One visitor's try-on in the page.
pub struct WebTryOn {
    /// Which body the avatar is: `makehuman` or `mannequin`.
    body: &'static str,
    job: Option<TryOn>,
    garment_triangles: Vec<[u32; 3]>,
    done: Option<Result<TriedOn, String>>,
    /// Whether the dressing is over (the drape or the rigging under way).
    dressed: bool,
    /// Milliseconds the work took (the units stepped, not the page's waits between them),
    /// to the dressing's end and in all.
    dressing_ms: f64,
    total_ms: f64,
    /// The cloth hanging in a pose (the pose's name, the job), once asked; then what it ended
    /// with.
    hang: Option<(String, PosedHang)>,
    hung: Option<(String, Hung)>,
}

impl WebTryOn {
    /// A try-on of the garment in `glb` (a GLB file, the cardigan without its mannequin) on the
    /// avatar `request` (JSON, see [`Request`]) asks for.
    /// `model` is MakeHuman's, when its data has been loaded.
    pub fn start(
        request: &str,
        glb: &[u8],
        model: Option<Arc<MacroModel>>,
    ) -> Result<WebTryOn, String> {
        let req: Request = serde_json::from_str(request)
            .map_err(|e| format!("the try-on request could not be read: {e}"))?;
        let (garment, _) = import(glb, Format::Glb, &ImportOptions::default(), &|_| None)
            .map_err(|e| format!("the cardigan's file could not be read: {e}"))?;
        WebTryOn::of_mesh(&req, garment, model)
    }

    /// A try-on of `garment` on the avatar `req` asks for (the CLI's `try-on`, which reads any
    /// mesh file).
    pub fn of_mesh(
        req: &Request,
        garment: TriMesh,
        model: Option<Arc<MacroModel>>,
    ) -> Result<WebTryOn, String> {
        let spec = req.avatar()?;
        let model = match req.body.as_deref() {
            None => model,
            Some("makehuman") => Some(
                model
                    .ok_or("the MakeHuman avatar's data is not loaded (the site's avatars.pack)")?,
            ),
            Some("mannequin") => None,
            Some(other) => {
                return Err(format!(
                    "“{other}” is not a body the avatars have (makehuman, mannequin)"
                ));
            }
        };
        let body = if model.is_some() {
            "makehuman"
        } else {
            "mannequin"
        };
        if garment.triangles.is_empty() {
            return Err("the cardigan's file holds no triangles".into());
        }
        let drape_s = req.drape_s.unwrap_or(WEB_DRAPE_SECONDS);
        if !(drape_s.is_finite() && (0.0..=10.0).contains(&drape_s)) {
            return Err(format!(
                "drape_s {drape_s}: give the cloth 0 to 10 s to settle"
            ));
        }
        let fabric = match req.fabric.as_deref() {
            Some(name) => crate::fit::fabric::Fabric::named(name).map_err(|e| e.to_string())?,
            None => crate::fit::fabric::Fabric::cotton(),
        };
        let garment_triangles = garment.triangles.clone();
        let mut job = TryOn::new(spec, garment, RedressParams::default())
            .with_cloth(DrapeParams::default().with_fabric(fabric))
            .with_drape((drape_s > 0.0).then_some(drape_s));
        if let Some(m) = model {
            job = job.with_model(m);
        }
        Ok(WebTryOn {
            body,
            garment_triangles,
            job: Some(job),
            done: None,
            dressed: false,
            dressing_ms: 0.0,
            total_ms: 0.0,
            hang: None,
            hung: None,
        })
    }

    /// Up to `units` units of work (one is at most a stage of the dressing or a frame of the
    /// drape).
    pub fn step(&mut self, units: u64) -> State {
        if let Some(Err(why)) = &self.done {
            return State::Failed(why.clone());
        }
        if let Some((name, job)) = self.hang.as_mut() {
            return match job.step(&mut Budget::units(units.max(1))) {
                Step::Working(p) => State::Working(p),
                Step::Done(hung) => {
                    self.hung = Some((std::mem::take(name), hung));
                    self.hang = None;
                    State::Done
                }
            };
        }
        let Some(job) = self.job.as_mut() else {
            return State::Done;
        };
        let t = crate::clock::Stopwatch::start();
        let step = job.step(&mut Budget::units(units.max(1)));
        let ms = t.ms();
        self.total_ms += ms;
        if !self.dressed {
            self.dressing_ms += ms;
            // The unit that ends the dressing starts the drape (or the rigging after it).
            self.dressed = matches!(&step, Step::Working(p)
                if p.stage == crate::fit::try_on::DRAPING || p.stage == crate::fit::try_on::RIGGING)
                || matches!(step, Step::Done(_));
        }
        match step {
            Step::Working(p) => State::Working(p),
            Step::Done(r) => {
                self.job = None;
                let r = r.map_err(|e: TryOnError| e.to_string());
                let state = match &r {
                    Ok(_) => State::Done,
                    Err(why) => State::Failed(why.clone()),
                };
                self.done = Some(r);
                state
            }
        }
    }

    /// The garment's triangles (they stay as given through the whole try-on).
    pub fn garment_triangles(&self) -> &[[u32; 3]] {
        &self.garment_triangles
    }

    /// The avatar, once made.
    pub fn avatar(&self) -> Option<&TriMesh> {
        match (&self.job, &self.done) {
            (Some(j), _) => j.avatar(),
            (None, Some(Ok(t))) => Some(&t.avatar),
            _ => None,
        }
    }

    /// The garment as it is now: as given, moving onto the avatar, settling, dressed (or hanging
    /// in a pose, or hung there).
    pub fn garment(&self) -> Option<TriMesh> {
        if let (None, None, None, Some(Ok(t))) = (&self.job, &self.hang, &self.hung, &self.done) {
            return Some(t.dressed.mesh.clone());
        }
        let positions = self.garment_positions()?;
        Some(TriMesh::new(positions, self.garment_triangles.clone()))
    }

    /// The garment's positions as they are now (its triangles stay those of
    /// [`WebTryOn::garment_triangles`]): what each frame sent to the page needs, without a copy
    /// of the triangles.
    pub fn garment_positions(&self) -> Option<Vec<Vec3>> {
        if let Some((_, h)) = &self.hang {
            return Some(h.positions());
        }
        if let Some((_, (positions, _))) = &self.hung {
            return Some(positions.clone());
        }
        match (&self.job, &self.done) {
            (Some(j), _) => j.garment_positions(),
            (None, Some(Ok(t))) => Some(t.dressed.mesh.positions.clone()),
            _ => None,
        }
    }

    /// Each dressed garment vertex's clearance from the skin (m, negative inside), once done (to
    /// the posed skin once the cloth has hung in a pose).
    pub fn gap(&self) -> Option<&[f32]> {
        if let Some((_, (_, gaps))) = &self.hung {
            return Some(gaps);
        }
        match &self.done {
            Some(Ok(t)) => Some(&t.dressed.gap),
            _ => None,
        }
    }

    /// The fit, once done, as the page shows it: the verdict (its key and its words in both
    /// languages), the ease, the vertices left inside the avatar, the drape's figures and the
    /// time the work took.
    pub fn report(&self) -> Option<Value> {
        let Some(Ok(t)) = &self.done else {
            return None;
        };
        let r = &t.dressed.report;
        let inside = t.dressed.gap.iter().filter(|g| **g < 0.0).count();
        let drape = match &t.draped {
            Some(Ok(d)) => json!({
                "frames": d.frames, "settled_after_s": d.settled_after_s, "fabric": d.fabric,
                "stretch_p95_pct": d.stretch_pct.p95, "ms_per_frame": d.ms_per_frame.median,
            }),
            Some(Err(why)) => json!({ "error": why }),
            None => Value::Null,
        };
        // The avatar measured as the booths measure a body, to check it against what was asked.
        let measured = crate::body::measure::measure_body(&t.avatar).ok().map(|m| {
            let cm = |k: Measure| m.measurements.get(&k).map(|v| v * 100.0);
            json!({
                "stature_cm": cm(Measure::Stature), "chest_cm": cm(Measure::ChestGirth),
                "waist_cm": cm(Measure::WaistGirth), "hip_cm": cm(Measure::HipGirth),
            })
        });
        Some(json!({
            "avatar_body": self.body,
            "avatar_cm": measured,
            "verdict": r.fit.verdict.key(),
            "verdict_words": r.fit.verdict.words(),
            "shoulder_ease_cm": r.fit.shoulder_ease_cm,
            "girth_ease_cm": r.fit.girth_ease_cm,
            "girth_at": r.fit.girth_at,
            "vertices": t.dressed.mesh.positions.len(),
            "vertices_inside": inside,
            "penetrating_vertices_after": r.penetrating_vertices_after,
            "drape": drape,
            "posable": t.posable.as_ref().err(),
            "dressing_ms": self.dressing_ms,
            "total_ms": self.total_ms,
        }))
    }

    /// Starts the cloth hanging on the avatar in pose `name` (stepped by [`WebTryOn::step`],
    /// which ends `Done` again); the A-pose is the dressing itself and needs none.
    pub fn hang(&mut self, name: &str) -> Result<(), String> {
        let (avatar, garment) = self.posed(name, name, 1.0)?;
        let Some(Ok(done)) = &self.done else {
            return Err("the avatar is not dressed yet".into());
        };
        self.hung = None;
        self.hang = Some((
            name.to_string(),
            PosedHang::new(
                TriMesh::new(avatar, done.avatar.triangles.clone()),
                TriMesh::new(garment, self.garment_triangles.clone()),
                done.dressed.mesh.clone(),
                done.cloth.clone(),
            ),
        ));
        Ok(())
    }

    /// Where the cloth has hung in a pose: its name, and the vertices it left inside the posed
    /// avatar (none, by the hang's last clearing).
    pub fn hung(&self) -> Option<Value> {
        let (name, (_, gaps)) = self.hung.as_ref()?;
        let inside = gaps.iter().filter(|g| **g < 0.0).count();
        Some(json!({ "pose": name, "vertices_inside": inside }))
    }

    /// The avatar's and the garment's positions `t` (0–1) of the way from pose `from` into pose
    /// `to` (both of `body::pose::POSES`), the joints blended by QLERP and the skin and cloth by
    /// dual quaternions, as the booths move them. A move forgets a hang.
    pub fn pose(&mut self, from: &str, to: &str, t: f32) -> Result<(Vec<Vec3>, Vec<Vec3>), String> {
        self.hang = None;
        self.hung = None;
        self.posed(from, to, t)
    }

    fn posed(&self, from: &str, to: &str, t: f32) -> Result<(Vec<Vec3>, Vec<Vec3>), String> {
        let Some(Ok(done)) = &self.done else {
            return Err("the avatar is not dressed yet".into());
        };
        let posable = done.posable.as_ref().map_err(|why| why.clone())?;
        let from = Pose::named(from).map_err(|e| e.to_string())?;
        let to = Pose::named(to).map_err(|e| e.to_string())?;
        let pose = from.towards(&to, t.clamp(0.0, 1.0));
        let rig = &posable.rig;
        let avatar = rig.pose(
            &done.avatar.positions,
            &rig.weights,
            &pose,
            Blend::DualQuaternion,
        );
        let garment = rig.pose(
            &done.dressed.mesh.positions,
            &posable.garment,
            &pose,
            Blend::DualQuaternion,
        );
        Ok((avatar, garment))
    }
}

/// What the page offers: the sizes, the poses with their labels, the range of a visitor's own
/// measurements.
pub fn choices() -> Value {
    // Each size's measurements (cm), women's then men's, to start a visitor's own from.
    let sizes_cm: Vec<Value> = [Sex::Female, Sex::Male]
        .iter()
        .map(|&sex| {
            let by_size: serde_json::Map<String, Value> = Size::ALL
                .iter()
                .map(|&size| {
                    let p = BodyParams::size(sex, size);
                    let cm = json!({
                        "stature_cm": p.stature * 100.0, "chest_cm": p.chest_girth * 100.0,
                        "waist_cm": p.waist_girth * 100.0, "hip_cm": p.hip_girth * 100.0,
                    });
                    (format!("{size:?}"), cm)
                })
                .collect();
            Value::Object(by_size)
        })
        .collect();
    json!({
        "sizes": Size::ALL.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>(),
        "sexes": [["female", "女", "female"], ["male", "男", "male"]],
        "poses": POSES.iter().map(|(p, label, what)| json!({"name": p.name(), "label": label, "what": what})).collect::<Vec<_>>(),
        "sizes_cm": sizes_cm,
        "gap_bands": crate::fit::gap::GAP_BANDS.iter().map(|b| json!({
            "below_m": b.below, "colour": b.colour, "label": b.label,
        })).collect::<Vec<_>>(),
        "own_range_cm": OWN_RANGE_CM.iter().map(|(n, lo, hi)| json!({"name": n, "min": lo, "max": hi})).collect::<Vec<_>>(),
    })
}

/// A step's progress as the page reads it: the stage, done of total, and whether the avatar can
/// be fetched.
pub fn progress(p: &Progress, avatar: bool) -> Value {
    json!({ "stage": p.stage, "done": p.done, "total": p.total, "avatar": avatar })
}

/// A mesh as the page reads it (see the module's words).
pub fn mesh_words(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 + positions.len() * 24 + triangles.len() * 12);
    out.extend_from_slice(&(positions.len() as u32).to_le_bytes());
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    out.extend(shape_words(positions, triangles));
    for t in triangles {
        for c in t {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    out
}

/// A mesh's shape: its positions then its vertex normals, x, y, z as little-endian `f32`.
pub fn shape_words(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u8> {
    let normals = crate::geom::mesh::vertex_normals(positions, triangles);
    let mut out = Vec::with_capacity(positions.len() * 24);
    for p in positions.iter().chain(&normals) {
        for c in p.to_array() {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    out
}
