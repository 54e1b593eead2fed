//! The scanner desk's panel (egui), seed 000 §4.1's control platform: what to scan and on which
//! turntable (the simulated one, or the live rig on a serial port: the motor panel), the
//! point-cloud settings (filter, segmentation, fusion: the optimisation panel), the depth camera's
//! live display and the cloud growing while the table turns, the result, hand-over.

use super::{MotorAction, MotorState, ScannerAction, ScannerDesk};
use crate::app::MuseumOptions;
use crate::app::exhibits::Exhibit;
use crate::app::kiosk::CuratorLock;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.add_systems(EguiPrimaryContextPass, draw_scanner);
}

/// The panel's choices between frames: exhibit, frames, recording folder, the rig's port, the
/// settings being edited, and the depth display's texture (with the frame it shows).
#[derive(Default)]
struct Choice {
    exhibit: Option<String>,
    frames: usize,
    folder: String,
    port: String,
    ports: Vec<String>,
    /// The motor panel's step (degrees) and speed (degrees a minute).
    turn_by: f64,
    speed: f64,
    settings: Option<crate::scan::pipeline::ScanParams>,
    depth: Option<(String, egui::TextureHandle)>,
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
    let ctx = contexts.ctx_mut()?.clone();
    let ctx = &ctx;
    if choice.frames == 0 {
        choice.frames = 36;
        choice.turn_by = 10.0;
        choice.speed = 1800.0;
    }
    let mut list: Vec<&Exhibit> = exhibits.iter().collect();
    list.sort_by_key(|e| e.slot);
    egui::Window::new("扫描台 · Scanner")
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 200.0])
        .default_width(320.0)
        .default_open(false)
        .show(ctx, |ui| {
            let free = !desk.busy();
            sim_controls(ui, &mut choice, &list, free, &mut actions);
            rig_controls(ui, &mut choice, free, &desk, &mut actions);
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
            settings(ui, &mut choice, &desk, free, &mut actions);
            ui.separator();
            depth_view(ui, ctx, &mut choice, &desk);
            scan_outcome(ui, &desk, &mut actions);
            if let Some(n) = &desk.notice {
                ui.label(egui::RichText::new(n).italics());
            }
        });
    Ok(())
}

/// The motor panel: the live turntable's serial port and a scan with it turning the table.
fn rig_controls(
    ui: &mut egui::Ui,
    choice: &mut Choice,
    free: bool,
    desk: &ScannerDesk,
    actions: &mut MessageWriter<ScannerAction>,
) {
    ui.collapsing("转台电机 · Turntable motor (live rig)", |ui| {
        ui.horizontal(|ui| {
            ui.label("port");
            ui.text_edit_singleline(&mut choice.port);
            if cfg!(feature = "rig") && ui.button("⟳").on_hover_text("list ports").clicked() {
                #[cfg(feature = "rig")]
                {
                    choice.ports = crate::scan::turntable::serial_ports();
                }
            }
        });
        if !choice.ports.is_empty() {
            ui.horizontal_wrapped(|ui| {
                for p in choice.ports.clone() {
                    if ui.selectable_label(choice.port == p, &p).clicked() {
                        choice.port = p;
                    }
                }
            });
        }
        let port = choice.port.trim().to_string();
        motor_controls(ui, choice, free, &port, desk, actions);
        ui.separator();
        let ready = free && choice.exhibit.is_some() && !port.is_empty();
        if ui
            .add_enabled(
                ready,
                egui::Button::new("在转台上扫描 Scan on the turntable"),
            )
            .on_hover_text("homes the table, then turns it a step before each frame")
            .clicked()
            && let Some(id) = choice.exhibit.clone()
        {
            actions.write(ScannerAction::ScanOnRig {
                id,
                frames: choice.frames,
                port,
                resume: false,
            });
        }
        if let Some((id, frames, port)) = desk.resumable.clone().filter(|_| free)
            && ui
                .button(format!("继续扫描 Resume the scan of {id}"))
                .on_hover_text(
                    "the frames on disk are fused again; the table goes on from the next angle",
                )
                .clicked()
        {
            actions.write(ScannerAction::ScanOnRig {
                id,
                frames,
                port,
                resume: true,
            });
        }
        if !cfg!(feature = "rig") {
            ui.label(
                egui::RichText::new("this build has no serial port support (the rig feature)")
                    .italics(),
            );
        }
    });
}

/// Scanning a collection cardigan on the simulated turntable: which, and how many frames.
fn sim_controls(
    ui: &mut egui::Ui,
    choice: &mut Choice,
    list: &[&Exhibit],
    free: bool,
    actions: &mut MessageWriter<ScannerAction>,
) {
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
            for e in list {
                ui.selectable_value(
                    &mut choice.exhibit,
                    Some(e.manifest.id.clone()),
                    format!("{} · {}", e.manifest.title.zh, e.manifest.title.en),
                );
            }
        });
    ui.add(egui::Slider::new(&mut choice.frames, 8..=72).text("帧 frames a turn"));
    if ui
        .add_enabled(
            free && choice.exhibit.is_some(),
            egui::Button::new("开始扫描 Scan"),
        )
        .clicked()
        && let Some(id) = choice.exhibit.clone()
    {
        actions.write(ScannerAction::ScanExhibit {
            id,
            frames: choice.frames,
        });
    }
}

/// The depth camera's last frame, as a picture (red near, blue far, grey cut away).
fn depth_view(ui: &mut egui::Ui, ctx: &egui::Context, choice: &mut Choice, desk: &ScannerDesk) {
    if let Some(v) = &desk.depth {
        let stale = choice.depth.as_ref().is_none_or(|(f, _)| f != &v.frame);
        if stale {
            let image = egui::ColorImage::from_rgba_unmultiplied([v.width, v.height], &v.rgba);
            let tex = ctx.load_texture("scanner-depth", image, egui::TextureOptions::NEAREST);
            choice.depth = Some((v.frame.clone(), tex));
        }
        if let Some((_, tex)) = &choice.depth {
            ui.label(format!(
                "深度 depth camera, {}: object {:.2}–{:.2} m (red near, blue far; grey cut away)",
                v.frame, v.near, v.far
            ));
            ui.image((
                tex.id(),
                egui::vec2(v.width as f32 * 1.5, v.height as f32 * 1.5),
            ));
        }
    }
}

/// The scan's progress, then its result (and the way to the curator's desk) or why it failed.
fn scan_outcome(ui: &mut egui::Ui, desk: &ScannerDesk, actions: &mut MessageWriter<ScannerAction>) {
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
}

/// The live turntable's motor: connect, its state and angle, speed, rotate, home and stop.
fn motor_controls(
    ui: &mut egui::Ui,
    choice: &mut Choice,
    free: bool,
    port: &str,
    desk: &ScannerDesk,
    actions: &mut MessageWriter<ScannerAction>,
) {
    let motor = &desk.motor;
    ui.horizontal(|ui| {
        if motor.connected() {
            if ui.button("断开 Disconnect").clicked() {
                actions.write(ScannerAction::Motor(MotorAction::Disconnect));
            }
        } else if ui
            .add_enabled(free && !port.is_empty(), egui::Button::new("连接 Connect"))
            .clicked()
        {
            actions.write(ScannerAction::Motor(MotorAction::Connect {
                port: port.to_string(),
            }));
        }
        ui.label(motor.state.describe());
    });
    if let Some(a) = motor.angle {
        ui.label(format!("角度 angle {a:.2}°"));
    }
    let ready = matches!(motor.state, MotorState::Ready { .. });
    let moving = matches!(motor.state, MotorState::Moving { .. });
    ui.horizontal(|ui| {
        ui.label("速度 speed");
        ui.add(
            egui::DragValue::new(&mut choice.speed)
                .range(60.0..=7200.0)
                .speed(30.0)
                .suffix(" °/min"),
        );
    });
    ui.horizontal(|ui| {
        ui.add(
            egui::DragValue::new(&mut choice.turn_by)
                .range(-360.0..=360.0)
                .speed(1.0)
                .suffix("°"),
        );
        if ui
            .add_enabled(ready, egui::Button::new("转动 Rotate by"))
            .clicked()
        {
            actions.write(ScannerAction::Motor(MotorAction::Turn {
                degrees: choice.turn_by,
                speed: choice.speed,
            }));
        }
        if ui
            .add_enabled(ready, egui::Button::new("归零 Home"))
            .clicked()
        {
            actions.write(ScannerAction::Motor(MotorAction::Home));
        }
        if ui
            .add_enabled(
                ready || moving,
                egui::Button::new(
                    egui::RichText::new("停止 Stop").color(egui::Color32::from_rgb(170, 20, 20)),
                ),
            )
            .on_hover_text("feed hold: the table stops at once")
            .clicked()
        {
            actions.write(ScannerAction::Motor(MotorAction::Stop));
        }
    });
}

/// The point-cloud optimisation panel: what each frame goes through before fusion.
fn settings(
    ui: &mut egui::Ui,
    choice: &mut Choice,
    desk: &ScannerDesk,
    free: bool,
    actions: &mut MessageWriter<ScannerAction>,
) {
    use crate::scan::filter::Bilateral;
    use crate::scan::pipeline::{ScanParams, Segmentation};
    ui.collapsing("点云优化 · Point-cloud settings", |ui| {
        let p = choice.settings.get_or_insert(desk.settings);
        let mut filtered = p.filter.is_some();
        ui.checkbox(&mut filtered, "双边滤波 bilateral filter");
        match (filtered, p.filter.as_mut()) {
            (true, Some(b)) => {
                ui.add(egui::Slider::new(&mut b.sigma_space, 1.0..=8.0).text("σ space (px)"));
                ui.add(egui::Slider::new(&mut b.sigma_depth, 1.0..=30.0).text("σ depth (mm)"));
            }
            (true, None) => p.filter = Some(Bilateral::default()),
            (false, _) => p.filter = None,
        }
        let mut segmented = p.segment.is_some();
        ui.checkbox(&mut segmented, "分割 segment the object");
        match (segmented, p.segment.as_mut()) {
            (true, Some(s)) => {
                ui.add(egui::Slider::new(&mut s.window, 0.1..=2.0).text("depth window T (m)"));
                let mut cut = s.above_table.map(|h| h * 1000.0);
                if let Some(h) = cut.as_mut() {
                    ui.add(egui::Slider::new(h, 0.0..=30.0).text("table cut (mm)"));
                }
                s.above_table = cut.map(|h| h / 1000.0);
            }
            (true, None) => p.segment = Some(Segmentation::default()),
            (false, _) => p.segment = None,
        }
        let mut voxel_mm = p.tsdf.voxel * 1000.0;
        ui.add(egui::Slider::new(&mut voxel_mm, 2.0..=15.0).text("voxel (mm)"));
        if (voxel_mm / 1000.0 - p.tsdf.voxel).abs() > 1e-6 {
            // The truncation stays the same number of voxels.
            let k = p.tsdf.trunc / p.tsdf.voxel;
            p.tsdf.voxel = voxel_mm / 1000.0;
            p.tsdf.trunc = k * p.tsdf.voxel;
        }
        ui.add(
            egui::Slider::new(&mut p.max_hole_edges, 0..=1000)
                .text("close holes up to (rim edges)"),
        );
        ui.checkbox(&mut p.register, "ICP 配准 refine each frame by ICP");
        let edited = *p;
        ui.horizontal(|ui| {
            if ui
                .add_enabled(free, egui::Button::new("应用 Apply"))
                .clicked()
            {
                actions.write(ScannerAction::Settings(edited));
            }
            if ui.button("默认 Defaults").clicked() {
                choice.settings = Some(ScanParams::default());
            }
        });
    });
}
