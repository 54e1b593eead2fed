//! The pattern pieces of the exhibit in view: its cardigan decomposed and flattened
//! (`garment::decompose`) and the pattern sheet drawn (`garment::pattern`), on a thread of its
//! own when the exhibit is opened, then shown in a panel beside it.

use super::camera::CameraMode;
use super::exhibits::ExhibitGarment;
use crate::job::{Background, Notice};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<PatternView>()
        .add_systems(EguiPrimaryContextPass, show_pattern);
}

type Sheet = Result<(u32, u32, Vec<u8>, String), String>;

#[derive(Resource, Default)]
struct PatternView {
    of: Option<Entity>,
    coming: Option<Background<Sheet, ()>>,
    sheet: Option<Result<(egui::TextureHandle, String), String>>,
}

/// The sheet of one garment: (width, height, premultiplied RGBA, a line about the pieces).
fn draw_sheet(garment: &crate::geom::TriMesh) -> Sheet {
    let d =
        crate::garment::decompose::decompose(garment).map_err(|e| format!("no pattern: {e}"))?;
    let svg = crate::garment::pattern::pattern_svg(&d);
    let (w, h, px) =
        crate::picture::svg_to_rgba_fit(&svg, 900.0).map_err(|e| format!("no pattern: {e}"))?;
    let line = format!(
        "{} pieces, {} seams; flattened with {:.2} % mean edge-length change",
        d.patches.len(),
        d.seams.len(),
        100.0 * d.mean_abs_edge_deviation()
    );
    Ok((w, h, px, line))
}

fn show_pattern(
    mut contexts: EguiContexts,
    mode: Res<CameraMode>,
    mut view: ResMut<PatternView>,
    exhibits: Query<&ExhibitGarment>,
) -> Result {
    let on = match mode.as_ref() {
        CameraMode::Orbit { exhibit, .. } => Some(*exhibit),
        _ => None,
    };
    if on != view.of {
        *view = PatternView {
            of: on,
            ..default()
        };
        if let Some(g) = on.and_then(|e| exhibits.get(e).ok()) {
            let mesh = g.0.clone();
            view.coming = Some(Background::spawn(move |_| draw_sheet(&mesh)));
        }
    }
    let Some(_) = on else { return Ok(()) };
    let ctx = contexts.ctx_mut()?;
    let arrived = view.coming.as_ref().and_then(|c| {
        c.poll().into_iter().find_map(|n| match n {
            Notice::Done(sheet) => Some(sheet),
            Notice::Lost => Some(Err(
                "no pattern: cutting the pieces failed unexpectedly".into()
            )),
            Notice::Working(..) => None,
        })
    });
    if let Some(sheet) = arrived {
        view.coming = None;
        view.sheet = Some(sheet.map(|(w, h, px, line)| {
            let image = egui::ColorImage::from_rgba_premultiplied([w as usize, h as usize], &px);
            (
                ctx.load_texture("pattern sheet", image, Default::default()),
                line,
            )
        }));
    }
    egui::Window::new("纸样 · Pattern pieces")
        .anchor(egui::Align2::LEFT_TOP, [12.0, 110.0])
        .default_open(false)
        .default_width(420.0)
        .show(ctx, |ui| match &view.sheet {
            None => {
                ui.horizontal(|ui| {
                    ui.add(egui::Spinner::new());
                    ui.label("cutting the cardigan into its pieces…");
                });
            }
            Some(Ok((tex, line))) => {
                ui.label(line);
                let size = tex.size_vec2();
                let w = ui.available_width().min(size.x);
                egui::ScrollArea::vertical()
                    .max_height(440.0)
                    .show(ui, |ui| {
                        ui.image((tex.id(), egui::vec2(w, w * size.y / size.x)));
                    });
            }
            Some(Err(why)) => {
                ui.label(why);
            }
        });
    Ok(())
}
