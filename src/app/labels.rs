//! Labels in both languages: a card beside each exhibit in view, a panel for the one being
//! looked at, notices for exhibits that could not be shown, and the hint line. The museum's
//! CJK font (Noto Sans SC, subset, OFL) is installed into egui here.

use super::camera::{CameraMode, VisitorCamera};
use super::exhibits::{Exhibit, SkippedExhibits};
use crate::hall::{ScreenRect, place_labels};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.add_systems(EguiPrimaryContextPass, (install_fonts, draw_labels).chain());
}

use crate::picture::CJK_FONT;

fn install_fonts(mut contexts: EguiContexts, mut done: Local<bool>) -> Result {
    if *done {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    let mut fonts = egui::FontDefinitions::default();
    fonts.font_data.insert(
        "noto-sans-sc".to_owned(),
        std::sync::Arc::new(egui::FontData::from_static(CJK_FONT)),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts
            .families
            .entry(family)
            .or_default()
            .push("noto-sans-sc".to_owned());
    }
    ctx.set_fonts(fonts);
    *done = true;
    Ok(())
}

fn draw_labels(
    mut contexts: EguiContexts,
    mode: Res<CameraMode>,
    skipped: Res<SkippedExhibits>,
    camera: Single<(&Camera, &GlobalTransform), With<VisitorCamera>>,
    exhibits: Query<(Entity, &GlobalTransform, &Exhibit)>,
    booths: Query<&GlobalTransform, With<super::try_on::Booth>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let (cam, cam_t) = *camera;
    let focused = match mode.as_ref() {
        CameraMode::Orbit { exhibit, .. } => Some(*exhibit),
        _ => None,
    };
    let mut cards = Vec::new();
    for (e, t, ex) in &exhibits {
        if focused.is_some() {
            break;
        }
        let anchor = t.translation() + Vec3::Y * (ex.height + 0.15);
        let dist = cam_t.translation().distance(anchor);
        // Far away, or behind an avatar in a booth: no card floating over what hides it.
        if dist > 14.0
            || super::try_on::booth_hides(
                cam_t.translation(),
                anchor,
                booths.iter().map(|b| b.translation()),
            )
        {
            continue;
        }
        let Ok(screen) = cam.world_to_viewport(cam_t, anchor) else {
            continue;
        };
        cards.push((dist, e, screen, ex));
    }
    place_cards(ctx, cards);
    if let Some((_, _, ex)) = focused.and_then(|f| exhibits.get(f).ok()) {
        exhibit_record(ctx, ex);
    }
    egui::Area::new(egui::Id::new("hint")).anchor(egui::Align2::LEFT_BOTTOM, [12.0, -12.0]).interactable(false).show(ctx, |ui| {
        let text = if focused.is_some() {
            "拖动旋转 · 滚轮缩放 · Tab 下一件 · Esc 返回   drag to turn · wheel to zoom · Tab next · Esc to walk"
        } else {
            "WASD/方向键 行走 · 按住右键 环顾 · 点击展品   WASD/arrows walk · hold right button to look · click an exhibit · Tab"
        };
        ui.label(egui::RichText::new(text).size(13.0).color(egui::Color32::from_rgb(40, 30, 25)).background_color(egui::Color32::from_rgba_unmultiplied(255, 255, 255, 170)));
    });
    if !skipped.0.is_empty() {
        egui::Window::new("Some exhibits could not be shown · 部分展品无法展示")
            .anchor(egui::Align2::LEFT_TOP, [12.0, 12.0])
            .collapsible(true)
            .show(ctx, |ui| {
                for (what, why) in &skipped.0 {
                    ui.label(format!("{what}: {why}"));
                }
            });
    }
    Ok(())
}

/// A card's size before it has been drawn once (points).
const CARD_SIZE: Vec2 = Vec2::new(180.0, 52.0);

/// The cards of the exhibits in view, nearest first, placed apart from each other and off the
/// panels (their places last frame) by `hall::place_labels`; a card with no free place near
/// its exhibit waits until the visitor comes closer.
fn place_cards(ctx: &egui::Context, mut cards: Vec<(f32, Entity, Vec2, &Exhibit)>) {
    cards.sort_by(|a, b| a.0.total_cmp(&b.0));
    let ids: Vec<egui::Id> = cards.iter().map(|c| card_id(c.1)).collect();
    let (wanted, blocked) = ctx.memory(|m| {
        let size = |id: egui::Id| {
            m.area_rect(id)
                .map_or(CARD_SIZE, |r| Vec2::new(r.width(), r.height()))
        };
        let wanted: Vec<(Vec2, Vec2)> = cards
            .iter()
            .zip(&ids)
            .map(|(c, &id)| (c.2, size(id)))
            .collect();
        let blocked: Vec<ScreenRect> = m
            .areas()
            .visible_layer_ids()
            .into_iter()
            .filter(|l| l.order == egui::Order::Middle && !ids.contains(&l.id))
            .filter_map(|l| m.area_rect(l.id))
            .map(|r| {
                ScreenRect::new(
                    Vec2::new(r.min.x, r.min.y),
                    Vec2::new(r.width(), r.height()),
                )
            })
            .collect();
        (wanted, blocked)
    });
    let screen = ctx.content_rect().size();
    let places = place_labels(&wanted, &blocked, Vec2::new(screen.x, screen.y));
    for (c, at) in cards.iter().zip(places) {
        if let Some(at) = at {
            label_card(ctx, c.1, at, c.3);
        }
    }
}

fn card_id(e: Entity) -> egui::Id {
    egui::Id::new(("label", e))
}

/// An exhibit's card over its plinth: its title in Chinese and English, under every panel.
fn label_card(ctx: &egui::Context, e: Entity, at: Vec2, ex: &Exhibit) {
    egui::Area::new(card_id(e))
        .fixed_pos(egui::pos2(at.x, at.y))
        .order(egui::Order::Background)
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style())
                .fill(egui::Color32::from_rgba_unmultiplied(250, 245, 235, 225))
                .show(ui, |ui| {
                    ui.set_max_width(180.0);
                    ui.label(
                        egui::RichText::new(&ex.manifest.title.zh)
                            .size(15.0)
                            .color(egui::Color32::from_rgb(60, 30, 20)),
                    );
                    ui.label(
                        egui::RichText::new(&ex.manifest.title.en)
                            .size(11.0)
                            .color(egui::Color32::from_rgb(70, 60, 50)),
                    );
                });
        });
}

/// The record of the exhibit in view: titles, region and date, description, measurements,
/// accession and credits.
fn exhibit_record(ctx: &egui::Context, ex: &Exhibit) {
    let m = &ex.manifest;
    egui::Window::new("exhibit")
        .title_bar(false)
        .anchor(egui::Align2::RIGHT_TOP, [-16.0, 16.0])
        .default_width(340.0)
        .resizable(false)
        .show(ctx, |ui| {
            ui.heading(&m.title.zh);
            ui.label(egui::RichText::new(&m.title.en).strong());
            ui.label(format!("{} · {} · {}", m.region.zh, m.region.en, m.date));
            ui.separator();
            ui.label(&m.description.zh);
            ui.label(&m.description.en);
            ui.separator();
            ui.label(format!(
                "胸围 chest {:.0} cm · 衣长 length {:.0} cm · 袖口 cuff {:.0} cm",
                m.measurements.chest_girth_m * 100.0,
                m.measurements.length_m * 100.0,
                m.measurements.cuff_girth_m * 100.0
            ));
            ui.label(egui::RichText::new(format!("{} · {}", m.accession, m.credits)).small());
        });
}
