//! The curator's desk panel (egui): a file to read, what was found in it, the record to fill in
//! both languages, publish; the collection with hide/show, remove and undo.

use super::{CuratorAction, Desk};
use crate::collection::{Exhibit, Text, manifest::valid_id};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<Form>()
        .add_systems(EguiPrimaryContextPass, draw_desk);
}

/// The record being filled in.
#[derive(Resource)]
struct Form {
    path: String,
    /// Two photos of a piece laid flat, and its length (cm), for a garment made from them.
    front: String,
    back: String,
    length_cm: f32,
    id: String,
    title: [String; 2],
    description: [String; 2],
    region: [String; 2],
    accession: String,
    date: String,
    provenance: String,
    credits: String,
}

impl Default for Form {
    fn default() -> Self {
        Form {
            path: String::new(),
            front: String::new(),
            back: String::new(),
            // The seed's Table 1: a long-sleeved upper garment is 54–63 cm long.
            length_cm: 58.5,
            id: String::new(),
            title: Default::default(),
            description: Default::default(),
            region: Default::default(),
            accession: String::new(),
            date: String::new(),
            provenance: String::new(),
            credits: String::new(),
        }
    }
}

impl Form {
    fn exhibit(&self) -> Exhibit {
        Exhibit {
            id: self.id.trim().to_string(),
            title: Text::new(self.title[0].trim(), self.title[1].trim()),
            description: Text::new(self.description[0].trim(), self.description[1].trim()),
            accession: self.accession.trim().into(),
            date: self.date.trim().into(),
            region: Text::new(self.region[0].trim(), self.region[1].trim()),
            provenance: self.provenance.trim().into(),
            credits: self.credits.trim().into(),
            category: "garment".into(),
            style: None,
            mannequin: None,
            measurements: Default::default(),
            hidden: false,
            colour: None,
            fabric: None,
        }
    }

    /// What still stops publishing, in words.
    fn missing(&self) -> Option<&'static str> {
        if !valid_id(self.id.trim()) {
            Some("the id: lowercase letters, digits and '-'")
        } else if self.title[0].trim().is_empty() || self.title[1].trim().is_empty() {
            Some("the title in both languages")
        } else {
            None
        }
    }
}

fn draw_desk(
    mut contexts: EguiContexts,
    mut form: ResMut<Form>,
    desk: Res<Desk>,
    mut actions: MessageWriter<CuratorAction>,
    options: Res<crate::app::MuseumOptions>,
    mut lock: ResMut<crate::app::kiosk::CuratorLock>,
    mut pin: Local<(String, bool)>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    if !lock.open(&options) {
        // Kiosk mode: a small lock, nothing of the desk until the PIN is given.
        pin_lock(ctx, &options, &mut lock, &mut pin);
        return Ok(());
    }
    egui::Window::new("策展台 · Curator's desk")
        .anchor(egui::Align2::RIGHT_BOTTOM, [-12.0, -40.0])
        .default_width(380.0)
        .default_open(false)
        .show(ctx, |ui| {
            read_controls(ui, &mut form, &desk, &mut actions);
            if desk.busy() {
                ui.add(egui::Spinner::new());
            }
            examined_lines(ui, &desk);
            ui.separator();
            record_fields(ui, &mut form);
            let ready = matches!(desk.examined, Some(Ok(_)));
            let missing = form.missing();
            if let (true, Some(what)) = (ready, missing) {
                ui.label(format!("to publish, fill in {what}"));
            }
            if ui
                .add_enabled(
                    ready && missing.is_none(),
                    egui::Button::new("发布 Publish"),
                )
                .clicked()
            {
                actions.write(CuratorAction::Publish(Box::new(form.exhibit())));
            }
            ui.separator();
            collection_list(ui, &desk, &mut actions);
            if ui
                .add_enabled(desk.can_undo(), egui::Button::new("撤销 Undo"))
                .clicked()
            {
                actions.write(CuratorAction::Undo);
            }
            if let Some(n) = &desk.notice {
                ui.label(egui::RichText::new(n).italics());
            }
        });
    Ok(())
}

/// The kiosk's lock: the PIN field, and "wrong PIN" after a wrong one.
fn pin_lock(
    ctx: &egui::Context,
    options: &crate::app::MuseumOptions,
    lock: &mut crate::app::kiosk::CuratorLock,
    pin: &mut (String, bool),
) {
    egui::Window::new("策展 · Curator")
        .anchor(egui::Align2::RIGHT_BOTTOM, [-12.0, -40.0])
        .default_open(false)
        .resizable(false)
        .show(ctx, |ui| {
            ui.label("PIN:");
            let field = ui.add(egui::TextEdit::singleline(&mut pin.0).password(true));
            let go = ui.button("开锁 Unlock").clicked()
                || (field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)));
            if go {
                let ok = options.kiosk.as_ref().is_some_and(|l| l.opens(&pin.0));
                lock.unlocked = ok;
                pin.1 = !ok;
                pin.0.clear();
            }
            if pin.1 {
                ui.colored_label(egui::Color32::from_rgb(160, 30, 20), "wrong PIN");
            }
        });
}

/// A file to read, or two photos to make a garment from.
fn read_controls(
    ui: &mut egui::Ui,
    form: &mut Form,
    desk: &Desk,
    actions: &mut MessageWriter<CuratorAction>,
) {
    ui.label("文件 file (OBJ, PLY, glTF, GLB):");
    ui.horizontal(|ui| {
        ui.text_edit_singleline(&mut form.path);
        let can = !form.path.trim().is_empty() && !desk.busy();
        if ui
            .add_enabled(can, egui::Button::new("读取 Read"))
            .clicked()
        {
            actions.write(CuratorAction::Read(form.path.trim().into()));
        }
    });
    ui.collapsing(
        "由照片制作 · From two photos (laid flat, plain background)",
        |ui| {
            ui.horizontal(|ui| {
                ui.label("正面 front:");
                ui.text_edit_singleline(&mut form.front);
            });
            ui.horizontal(|ui| {
                ui.label("背面 back:");
                ui.text_edit_singleline(&mut form.back);
            });
            ui.add(
                egui::Slider::new(&mut form.length_cm, 40.0..=120.0)
                    .text("衣长 length, shoulder to hem, cm"),
            );
            let can = !form.front.trim().is_empty() && !form.back.trim().is_empty() && !desk.busy();
            if ui
                .add_enabled(can, egui::Button::new("制作 Make"))
                .clicked()
            {
                actions.write(CuratorAction::FromPhotos {
                    front: form.front.trim().into(),
                    back: form.back.trim().into(),
                    length: form.length_cm / 100.0,
                });
            }
        },
    );
}

/// What was found in the file read: validation, patches, measurements; or why it failed.
fn examined_lines(ui: &mut egui::Ui, desk: &Desk) {
    match &desk.examined {
        Some(Ok(x)) => {
            for line in &x.report {
                ui.label(line);
            }
            match &x.patches {
                Ok(p) => {
                    let names: Vec<String> = p
                        .iter()
                        .map(|(n, share)| format!("{n} {:.0} %", share * 100.0))
                        .collect();
                    ui.label(format!("patches: {}", names.join(", ")));
                }
                Err(why) => {
                    ui.label(format!("not decomposed: {why}"));
                }
            }
            let m = &x.measurements;
            ui.label(format!(
                "胸围 chest {:.0} cm · 衣长 length {:.0} cm · 袖口 cuff {:.0} cm",
                m.chest_girth_m * 100.0,
                m.length_m * 100.0,
                m.cuff_girth_m * 100.0
            ));
        }
        Some(Err(why)) => {
            ui.colored_label(egui::Color32::from_rgb(160, 30, 20), why);
        }
        None => {}
    }
}

/// The record, in both languages.
fn record_fields(ui: &mut egui::Ui, form: &mut Form) {
    egui::Grid::new("record").num_columns(2).show(ui, |ui| {
        ui.label("id");
        ui.text_edit_singleline(&mut form.id);
        ui.end_row();
        for (label, k) in [("标题 title 中文", 0), ("title English", 1)] {
            ui.label(label);
            ui.text_edit_singleline(&mut form.title[k]);
            ui.end_row();
        }
        for (label, k) in [("说明 description 中文", 0), ("description English", 1)] {
            ui.label(label);
            ui.text_edit_multiline(&mut form.description[k]);
            ui.end_row();
        }
        for (label, k) in [("地区 region 中文", 0), ("region English", 1)] {
            ui.label(label);
            ui.text_edit_singleline(&mut form.region[k]);
            ui.end_row();
        }
        ui.label("馆藏号 accession");
        ui.text_edit_singleline(&mut form.accession);
        ui.end_row();
        ui.label("年代 date");
        ui.text_edit_singleline(&mut form.date);
        ui.end_row();
        ui.label("来源 provenance");
        ui.text_edit_singleline(&mut form.provenance);
        ui.end_row();
        ui.label("致谢 credits");
        ui.text_edit_singleline(&mut form.credits);
        ui.end_row();
    });
}

/// The collection's exhibits, each with hide/show and remove.
fn collection_list(ui: &mut egui::Ui, desk: &Desk, actions: &mut MessageWriter<CuratorAction>) {
    ui.label(egui::RichText::new("展品 The collection").strong());
    egui::ScrollArea::vertical()
        .max_height(160.0)
        .show(ui, |ui| {
            for (id, title, hidden) in &desk.listing {
                ui.horizontal(|ui| {
                    ui.label(if *hidden {
                        format!("({title})")
                    } else {
                        title.clone()
                    });
                    let flip = if *hidden {
                        "显示 show"
                    } else {
                        "隐藏 hide"
                    };
                    if ui.small_button(flip).clicked() {
                        actions.write(CuratorAction::SetHidden {
                            id: id.clone(),
                            hidden: !*hidden,
                        });
                    }
                    if ui.small_button("删除 remove").clicked() {
                        actions.write(CuratorAction::Remove { id: id.clone() });
                    }
                });
            }
        });
    for note in &desk.notes {
        ui.label(egui::RichText::new(note).color(egui::Color32::from_rgb(160, 60, 20)));
    }
}
