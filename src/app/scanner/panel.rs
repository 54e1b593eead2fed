//! The scanner desk's panel (egui): what to scan, the table turning, the result, hand-over.

use super::{ScannerAction, ScannerDesk};
use crate::app::MuseumOptions;
use crate::app::exhibits::Exhibit;
use crate::app::kiosk::CuratorLock;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.add_systems(EguiPrimaryContextPass, draw_scanner);
}

/// The panel's choices between frames: exhibit, frames, recording folder.
#[derive(Default)]
struct Choice {
    exhibit: Option<String>,
    frames: usize,
    folder: String,
}

fn draw_scanner(
    mut contexts: EguiContexts,
    desk: Res<ScannerDesk>,
    exhibits: Query<&Exhibit>,
    options: Res<MuseumOptions>,
    lock: Res<CuratorLock>,
    mut actions: MessageWriter<ScannerAction>,
    mut choice: Local<Choice>,
) -> Result {
    // Scanning is curators' work: in kiosk mode only behind the desk's PIN.
    if !lock.open(&options) {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    if choice.frames == 0 {
        choice.frames = 36;
    }
    let mut list: Vec<&Exhibit> = exhibits.iter().collect();
    list.sort_by_key(|e| e.slot);
    egui::Window::new("扫描台 · Scanner")
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 200.0])
        .default_width(320.0)
        .default_open(false)
        .show(ctx, |ui| {
            ui.label("模拟转台 the simulated turntable:");
            let label = choice
                .exhibit
                .as_ref()
                .and_then(|id| list.iter().find(|e| &e.manifest.id == id))
                .map_or("选择一件 · choose one".to_string(), |e| {
                    e.manifest.title.en.clone()
                });
            egui::ComboBox::from_label("cardigan")
                .selected_text(label)
                .show_ui(ui, |ui| {
                    for e in &list {
                        ui.selectable_value(
                            &mut choice.exhibit,
                            Some(e.manifest.id.clone()),
                            format!("{} · {}", e.manifest.title.zh, e.manifest.title.en),
                        );
                    }
                });
            ui.add(egui::Slider::new(&mut choice.frames, 8..=72).text("帧 frames a turn"));
            let free = !desk.busy();
            if ui
                .add_enabled(
                    free && choice.exhibit.is_some(),
                    egui::Button::new("开始扫描 Scan"),
                )
                .clicked()
            {
                if let Some(id) = choice.exhibit.clone() {
                    actions.write(ScannerAction::ScanExhibit {
                        id,
                        frames: choice.frames,
                    });
                }
            }
            ui.separator();
            ui.label("录制 a recording (depth/*.png + trajectory.log):");
            ui.horizontal(|ui| {
                ui.text_edit_singleline(&mut choice.folder);
                if ui
                    .add_enabled(
                        free && !choice.folder.trim().is_empty(),
                        egui::Button::new("融合 Fuse"),
                    )
                    .clicked()
                {
                    actions.write(ScannerAction::ScanRecording {
                        dir: choice.folder.trim().into(),
                    });
                }
            });
            ui.separator();
            if let Some(p) = &desk.progress {
                ui.add(
                    egui::ProgressBar::new(p.done as f32 / p.total.max(1) as f32)
                        .text(format!("frame {} of {}", p.done, p.total)),
                );
                ui.label(format!(
                    "{} points in the live cloud",
                    desk.cloud_points * 4
                ));
            }
            match &desk.result {
                Some(Ok(r)) => {
                    ui.label(format!(
                        "{} frames → {} triangles, {}",
                        r.frames.len(),
                        r.triangles,
                        r.surface_in_words()
                    ));
                    if ui.button("送策展台 Send to the curator's desk").clicked() {
                        actions.write(ScannerAction::SendToDesk);
                    }
                }
                Some(Err(why)) => {
                    ui.colored_label(egui::Color32::from_rgb(160, 30, 20), why);
                }
                None => {}
            }
            if let Some(n) = &desk.notice {
                ui.label(egui::RichText::new(n).italics());
            }
        });
    Ok(())
}
