//! The booths' panel (egui): choose an avatar and a cardigan, start, watch the stages, read the
//! fit and switch the gap map; one tab per booth.

use super::{Booth, BoothState, TryOnRequest};
use crate::app::exhibits::Exhibit;
use crate::body::pose::POSES;
use crate::body::{Sex, Size};
use crate::fit::gap::{GAP_BANDS, srgb8};
use crate::fit::redress::Verdict;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<PanelState>()
        .add_systems(EguiPrimaryContextPass, draw_panel);
}

/// What the panel remembers between frames.
#[derive(Resource)]
struct PanelState {
    open: bool,
    booth: usize,
    /// Per booth: use the visitor's own measurements (m): stature, chest, waist, hip.
    own: Vec<Option<[f32; 4]>>,
}

impl Default for PanelState {
    fn default() -> Self {
        PanelState {
            open: true,
            booth: 0,
            own: Vec::new(),
        }
    }
}

fn verdict_words(v: Verdict) -> String {
    let [zh, en] = v.words();
    format!("{zh} · {en}")
}

fn draw_panel(
    mut contexts: EguiContexts,
    mut state: ResMut<PanelState>,
    mut booths: Query<(&mut Booth, &BoothState)>,
    exhibits: Query<&Exhibit>,
    mut requests: MessageWriter<TryOnRequest>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let count = booths.iter().count();
    if state.own.len() < count {
        state.own.resize(count, None);
    }
    let mut list: Vec<&Exhibit> = exhibits.iter().collect();
    list.sort_by_key(|e| e.slot);
    let mut open = state.open;
    egui::Window::new("试衣间 · Try-on booths")
        .anchor(egui::Align2::LEFT_BOTTOM, [12.0, -40.0])
        .default_width(330.0)
        .collapsible(true)
        .default_open(false)
        .open(&mut open)
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                for i in 0..count {
                    ui.selectable_value(&mut state.booth, i, format!("展台 Booth {}", i + 1));
                }
            });
            ui.separator();
            let which = state.booth;
            let Some((mut booth, bstate)) = booths.iter_mut().find(|b| b.0.index == which) else {
                return;
            };
            let mut spec = booth.avatar;
            avatar_choice(ui, &mut spec, &mut state.own[which]);
            let mut chosen = booth.garment.clone();
            cardigan_choice(ui, &list, &mut chosen);
            let busy = bstate.progress.is_some();
            let go = ui
                .add_enabled(
                    chosen.is_some() && !busy,
                    egui::Button::new("试穿 · Try it on"),
                )
                .clicked();
            if let (true, Some(id)) = (go, chosen.clone()) {
                requests.write(TryOnRequest {
                    booth: which,
                    avatar: spec,
                    garment: id,
                });
            } else if booth.avatar != spec || booth.garment != chosen {
                booth.avatar = spec;
                booth.garment = chosen;
            }
            ui.separator();
            progress_lines(ui, bstate);
            match &bstate.result {
                Some(Ok(d)) => {
                    fit_lines(ui, &d.report);
                    drape_line(ui, &bstate.drape);
                    gap_map_switch(ui, &mut booth);
                }
                Some(Err(why)) => {
                    ui.colored_label(egui::Color32::from_rgb(160, 30, 20), why);
                }
                None => {}
            }
            if let Some(posing) = &bstate.posing {
                pose_choice(ui, posing, &mut booth);
            }
            let mut turn = booth.turn.to_degrees();
            let slider = egui::Slider::new(&mut turn, -180.0..=180.0).text("转身 turn °");
            if ui.add(slider).changed() {
                booth.turn = turn.to_radians();
            }
        });
    state.open = open;
    Ok(())
}

/// The stage under way with its progress, and the stages done.
fn progress_lines(ui: &mut egui::Ui, bstate: &BoothState) {
    if let Some(p) = &bstate.progress {
        let frac = p.done as f32 / p.total.max(1) as f32;
        ui.add(egui::ProgressBar::new(frac).text(format!("{} …", p.stage)));
    }
    if !bstate.stages.is_empty() {
        ui.label(egui::RichText::new(bstate.stages.join(" → ")).small());
    }
}

/// The avatar: sex and size, or the visitor's own measurements (`own`, m: stature, chest,
/// waist, hip), kept per booth.
fn avatar_choice(
    ui: &mut egui::Ui,
    spec: &mut crate::fit::try_on::AvatarSpec,
    own: &mut Option<[f32; 4]>,
) {
    ui.horizontal(|ui| {
        ui.label("身形 Avatar:");
        ui.selectable_value(&mut spec.sex, Sex::Female, "女 female");
        ui.selectable_value(&mut spec.sex, Sex::Male, "男 male");
    });
    ui.horizontal(|ui| {
        ui.label("尺码 Size:");
        for s in [Size::S, Size::M, Size::L, Size::XL] {
            ui.selectable_value(&mut spec.size, s, format!("{s:?}"));
        }
    });
    let mut use_own = own.is_some();
    ui.checkbox(&mut use_own, "我的尺寸 my own measurements");
    if !use_own {
        *own = None;
        spec.stature = None;
        spec.chest = None;
        spec.waist = None;
        spec.hip = None;
        return;
    }
    let p = crate::fit::try_on::AvatarSpec::of_size(spec.sex, spec.size).params();
    let m = own.get_or_insert([p.stature, p.chest_girth, p.waist_girth, p.hip_girth]);
    let mut cm = m.map(|v| v * 100.0);
    for (k, (label, lo, hi)) in [
        ("身高 height", 140.0, 200.0),
        ("胸围 chest", 70.0, 140.0),
        ("腰围 waist", 55.0, 140.0),
        ("臀围 hip", 75.0, 150.0),
    ]
    .into_iter()
    .enumerate()
    {
        ui.add(egui::Slider::new(&mut cm[k], lo..=hi).text(format!("{label} cm")));
    }
    *m = cm.map(|v| v / 100.0);
    spec.stature = Some(m[0]);
    spec.chest = Some(m[1]);
    spec.waist = Some(m[2]);
    spec.hip = Some(m[3]);
}

/// The cardigan, one of the collection's (`list`, by their plinths' order).
fn cardigan_choice(ui: &mut egui::Ui, list: &[&Exhibit], chosen: &mut Option<String>) {
    let label = |id: &Option<String>| {
        id.as_ref()
            .and_then(|id| list.iter().find(|e| &e.manifest.id == id))
            .map_or("选择一件 · choose one".to_string(), |e| {
                format!("{} · {}", e.manifest.title.zh, e.manifest.title.en)
            })
    };
    egui::ComboBox::from_label("衣服 cardigan")
        .selected_text(label(chosen))
        .width(220.0)
        .show_ui(ui, |ui| {
            for e in list {
                let text = format!("{} · {}", e.manifest.title.zh, e.manifest.title.en);
                ui.selectable_value(chosen, Some(e.manifest.id.clone()), text);
            }
        });
}

/// The fit in words: the verdict, the ease, the clearance, the penetration repaired.
fn fit_lines(ui: &mut egui::Ui, r: &crate::fit::redress::FitReport) {
    ui.label(egui::RichText::new(verdict_words(r.fit.verdict)).strong());
    ui.label(format!(
        "松量 ease: 肩宽 shoulders {:+.0} cm · {} {:+.0} cm (×{:.2}, ×{:.2})",
        r.fit.shoulder_ease_cm,
        r.fit.girth_at,
        r.fit.girth_ease_cm,
        r.fit.shoulder_width_ratio,
        r.fit.hip_girth_ratio
    ));
    ui.label(format!(
        "离皮肤最近 {:.1} mm · closest to the skin; 中位 {:.0} mm median",
        r.clearance_mm.min, r.clearance_mm.median
    ));
    ui.label(format!(
        "穿透修复 {} → {} points inside the body; 面积变化 area {:+.2} %",
        r.penetrating_vertices_before, r.penetrating_vertices_after, r.area_change_pct
    ));
}

/// How the cloth hung: its fabric, whether it came to rest, how far it dropped; or why it was
/// not simulated.
fn drape_line(ui: &mut egui::Ui, drape: &Option<Result<crate::fit::drape::DrapeReport, String>>) {
    match drape {
        Some(Ok(d)) => {
            let rest = match d.settled_after_s {
                Some(t) => format!("at rest after {t:.1} s"),
                None => format!(
                    "{:.1} s of settling, still moving up to {:.0} mm/s",
                    crate::fit::try_on::DRAPE_SECONDS,
                    d.speed_at_end_mm_s.max
                ),
            };
            ui.label(format!(
                "垂坠 drape: {}, {rest}; 下垂 {:.0} mm lower",
                d.fabric, d.centroid_drop_mm
            ));
        }
        Some(Err(why)) => {
            ui.colored_label(
                egui::Color32::from_rgb(160, 90, 20),
                format!("垂坠 drape not simulated: {why}"),
            );
        }
        None => {}
    }
}

/// The gap map's switch and, when on, its legend.
fn gap_map_switch(ui: &mut egui::Ui, booth: &mut Mut<Booth>) {
    let mut gap = booth.gap_map;
    ui.checkbox(&mut gap, "松紧图 gap map");
    if gap != booth.gap_map {
        booth.gap_map = gap;
    }
    if gap {
        ui.horizontal_wrapped(|ui| {
            for band in GAP_BANDS {
                let [r, g, b] = srgb8(band.colour);
                let col = egui::Color32::from_rgb(r, g, b);
                ui.label(egui::RichText::new("■").color(col));
                ui.label(band.label);
            }
        });
    }
}

/// The poses to choose from, or why this avatar cannot be posed.
fn pose_choice(ui: &mut egui::Ui, posing: &super::Posing, booth: &mut Mut<Booth>) {
    match &posing.posable {
        Ok(_) => {
            let mut pose = booth.pose;
            ui.horizontal_wrapped(|ui| {
                ui.label("姿势 Pose:");
                for (name, label, what) in POSES {
                    ui.selectable_value(&mut pose, name, label)
                        .on_hover_text(what);
                }
            });
            if pose != booth.pose {
                booth.pose = pose;
            }
        }
        Err(why) => {
            ui.label(
                egui::RichText::new(format!("不能摆姿势 · this avatar cannot be posed: {why}"))
                    .small(),
            );
        }
    }
}
