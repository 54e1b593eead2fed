//! What the app tests share: a headless museum over a collection folder, and a copy of one.

use bevy::prelude::*;
use hakka_museum::app::{MuseumOptions, museum_plugins};
use std::path::{Path, PathBuf};

/// The museum's plugins under `MinimalPlugins`, with no window or renderer, on `collection`.
pub fn headless(collection: &Path, kiosk: Option<hakka_museum::kiosk::PinLock>) -> App {
    headless_with_booths(collection, kiosk, 2)
}

/// As `headless`, with `booths` try-on booths.
pub fn headless_with_booths(
    collection: &Path,
    kiosk: Option<hakka_museum::kiosk::PinLock>,
    booths: usize,
) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, AssetPlugin::default()))
        .init_asset::<Mesh>()
        .init_asset::<StandardMaterial>()
        .insert_resource(MuseumOptions {
            collection: collection.to_path_buf(),
            shot: None,
            start_exhibit: None,
            start_try_on: None,
            start_pose: None,
            kiosk,
            booths,
        });
    museum_plugins(&mut app);
    app
}

/// The built-in collection.
pub fn builtin() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection")
}

/// The ids (folder names) of the built-in collection's exhibits.
pub fn builtin_ids() -> Vec<String> {
    std::fs::read_dir(builtin())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect()
}

/// A copy of `from` at `to` (folders and files).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.path().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}
