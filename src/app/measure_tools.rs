//! Measuring an exhibit while looking at it: a tape (press M, click two points on the cardigan,
//! read the distance in centimetres) and a section (a slice plane at a chosen height, its loop
//! drawn round the garment and its girth given as a tape would take it — ring cutting, seed 000
//! §4.3).

use super::camera::{CameraMode, VisitorCamera};
use super::exhibits::{ExhibitGarment, PLINTH_HEIGHT};
use crate::geom::slice::{Plane, slice};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<Tools>()
        .add_systems(Update, (place_tape, draw_tools).chain())
        .add_systems(EguiPrimaryContextPass, tools_panel);
}

#[derive(Resource, Default)]
struct Tools {
    /// The exhibit the tools are on (reset when another is looked at).
    on: Option<Entity>,
    tape: bool,
    /// Tape ends, in the exhibit's frame (less the plinth).
    points: Vec<Vec3>,
    /// Section height as a share of the garment's height, and its loops (same frame).
    section: Option<f32>,
    loops: Vec<Vec<Vec3>>,
    girth_m: f64,
}

fn focused(mode: &CameraMode) -> Option<Entity> {
    match mode {
        CameraMode::Orbit { exhibit, .. } => Some(*exhibit),
        _ => None,
    }
}

fn place_tape(
    mode: Res<CameraMode>,
    mut tools: ResMut<Tools>,
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Single<(&Camera, &GlobalTransform), With<VisitorCamera>>,
    exhibits: Query<(&GlobalTransform, &ExhibitGarment)>,
    mut egui: EguiContexts,
) {
    let on = focused(&mode);
    if on != tools.on {
        *tools = Tools { on, ..default() };
    }
    let Some(e) = on else { return };
    if keys.just_pressed(KeyCode::KeyM) {
        tools.tape = !tools.tape;
        tools.points.clear();
    }
    if !tools.tape || !buttons.just_pressed(MouseButton::Left) {
        return;
    }
    if egui.ctx_mut().is_ok_and(|c| c.is_pointer_over_egui()) {
        return;
    }
    let (Some(cursor), Ok((t, g))) = (window.cursor_position(), exhibits.get(e)) else {
        return;
    };
    let (cam, cam_t) = *camera;
    let Ok(ray) = cam.viewport_to_world(cam_t, cursor) else {
        return;
    };
    // Into the garment's own frame: the exhibit's inverse, then down off the plinth.
    let inv = t.affine().inverse();
    let origin = inv.transform_point3(ray.origin) - Vec3::Y * PLINTH_HEIGHT;
    let dir = inv.transform_vector3(*ray.direction).normalize();
    if let Some((_, _, p)) = crate::geom::ray::first_hit(&g.0, origin, dir) {
        if tools.points.len() == 2 {
            tools.points.clear();
        }
        tools.points.push(p);
    }
}

fn draw_tools(
    tools: Res<Tools>,
    exhibits: Query<&GlobalTransform, With<ExhibitGarment>>,
    mut gizmos: Gizmos,
) {
    let Some(t) = tools.on.and_then(|e| exhibits.get(e).ok()) else {
        return;
    };
    let world = |p: Vec3| t.transform_point(p + Vec3::Y * PLINTH_HEIGHT);
    for p in &tools.points {
        gizmos.sphere(
            Isometry3d::from_translation(world(*p)),
            0.01,
            Color::srgb(1.0, 0.2, 0.1),
        );
    }
    if let [a, b] = tools.points[..] {
        gizmos.line(world(a), world(b), Color::srgb(1.0, 0.85, 0.1));
    }
    for l in &tools.loops {
        gizmos.linestrip(
            l.iter().chain(l.first()).map(|p| world(*p)),
            Color::srgb(0.1, 0.9, 0.9),
        );
    }
}

fn tools_panel(
    mut contexts: EguiContexts,
    mut tools: ResMut<Tools>,
    exhibits: Query<&ExhibitGarment>,
) -> Result {
    let Some(g) = tools.on.and_then(|e| exhibits.get(e).ok()) else {
        return Ok(());
    };
    let ctx = contexts.ctx_mut()?;
    let mut changed = false;
    egui::Window::new("测量 · Measure")
        .anchor(egui::Align2::LEFT_TOP, [12.0, 12.0])
        .resizable(false)
        .show(ctx, |ui| {
            let mut tape = tools.tape;
            if ui
                .checkbox(&mut tape, "卷尺 tape (M): click two points")
                .changed()
            {
                tools.tape = tape;
                tools.points.clear();
            }
            if let [a, b] = tools.points[..] {
                ui.label(format!("{:.1} cm", a.distance(b) * 100.0));
            }
            let mut on = tools.section.is_some();
            ui.checkbox(&mut on, "剖面 section");
            let mut h = tools.section.unwrap_or(0.6);
            if on {
                changed |= ui
                    .add(egui::Slider::new(&mut h, 0.02..=0.98).text("height"))
                    .changed();
                ui.label(format!(
                    "周长 girth {:.1} cm (as a tape)",
                    tools.girth_m * 100.0
                ));
            }
            changed |= on != tools.section.is_some();
            tools.section = on.then_some(h);
        });
    if changed {
        tools.loops.clear();
        tools.girth_m = 0.0;
        if let Some(h) = tools.section {
            let bb = g.0.bounding_box();
            let plane = Plane::horizontal(bb.min.y + h * bb.size().y);
            let loops = slice(&g.0.positions, &g.0.triangles, &plane);
            tools.girth_m = loops
                .iter()
                .filter(|l| l.points.len() >= 3)
                .map(|l| l.hull_perimeter(&plane))
                .fold(0.0, f64::max);
            tools.loops = loops.iter().map(|l| l.positions().collect()).collect();
        }
    }
    Ok(())
}
