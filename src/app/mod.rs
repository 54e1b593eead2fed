//! The museum app (Bevy): a round hall recalling a Hakka tulou with the collection on plinths, a
//! walking camera, labels in Chinese and English, and a one-frame `shot` for machines with no
//! GPU. Thin over the core: every geometry question is answered by `crate::geom`/`collection`.

pub mod camera;
pub mod convert;
pub mod curator;
pub mod exhibits;
mod hall;
pub mod kiosk;
mod labels;
mod measure_tools;
mod pattern_view;
pub mod scanner;
pub mod shared;
mod shot;
pub mod try_on;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use std::path::PathBuf;

/// How the museum is started.
#[derive(Clone, Debug, Resource)]
pub struct MuseumOptions {
    /// The collection folder shown in the hall.
    pub collection: PathBuf,
    /// Render one frame to a PNG and quit, instead of running interactively.
    pub shot: Option<ShotRequest>,
    /// Start looking at this exhibit (its id) instead of walking in the hall.
    pub start_exhibit: Option<String>,
    /// Start at the first try-on booth, dressing this exhibit (its id) on a size M avatar with
    /// the gap map on (the `try-on` view of `shot`).
    pub start_try_on: Option<String>,
    /// Once that try-on is dressed, move the avatar into this pose (one of `body::pose::POSES`).
    pub start_pose: Option<crate::body::pose::PoseName>,
    /// Kiosk mode, with the curator PIN's lock: full screen, the desk locked, the attract loop.
    pub kiosk: Option<crate::kiosk::PinLock>,
    /// How many try-on booths stand at the hall's centre.
    pub booths: usize,
}

impl Default for MuseumOptions {
    fn default() -> Self {
        MuseumOptions {
            collection: PathBuf::from("assets/collection"),
            shot: None,
            start_exhibit: None,
            start_try_on: None,
            start_pose: None,
            kiosk: None,
            booths: try_on::BOOTHS,
        }
    }
}

#[derive(Clone, Debug)]
pub struct ShotRequest {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
}

/// The order of the museum's per-frame work, set once.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MuseumSystems {
    /// Keyboard and mouse into camera intent.
    Input,
    /// Camera and exhibit motion.
    Move,
}

/// The museum's plugins, without the window and renderer (headless tests add `MinimalPlugins`).
pub fn museum_plugins(app: &mut App) {
    app.configure_sets(Update, (MuseumSystems::Input, MuseumSystems::Move).chain());
    exhibits::plugin(app);
    try_on::plugin(app);
    curator::plugin(app);
    scanner::plugin(app);
    app.init_resource::<camera::CameraMode>();
    kiosk::plugin(app);
}

/// Runs the museum until its window closes (or, with a shot request, until the picture is saved).
pub fn run(options: MuseumOptions) {
    let (w, h) = options
        .shot
        .as_ref()
        .map_or((1280, 720), |s| (s.width, s.height));
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: "Hakka Cardigan Museum · 客家大襟衫博物馆".into(),
            resolution: WindowResolution::new(w, h),
            mode: if options.kiosk.is_some() && options.shot.is_none() {
                bevy::window::WindowMode::BorderlessFullscreen(
                    bevy::window::MonitorSelection::Primary,
                )
            } else {
                bevy::window::WindowMode::Windowed
            },
            ..default()
        }),
        ..default()
    }))
    .add_plugins(bevy_egui::EguiPlugin::default())
    .insert_resource(ClearColor(Color::srgb(0.62, 0.74, 0.86)))
    .insert_resource(options.clone());
    museum_plugins(&mut app);
    hall::plugin(&mut app);
    camera::plugin(&mut app);
    labels::plugin(&mut app);
    try_on::panel_plugin(&mut app);
    curator::panel_plugin(&mut app);
    scanner::panel_plugin(&mut app);
    measure_tools::plugin(&mut app);
    pattern_view::plugin(&mut app);
    if options.shot.is_some() {
        shot::plugin(&mut app);
    }
    app.run();
}
