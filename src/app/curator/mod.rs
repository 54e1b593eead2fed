//! The curator's desk: read a scan or a garment file (OBJ, PLY, glTF/GLB) and see its validation
//! report, its decomposition into patches and its measurements; fill in the record in both
//! languages; publish it to the collection; hide, show or remove exhibits, with undo. Every
//! change goes through `collection::store` (a temporary folder renamed into place) and the hall
//! is filled again from disk. Reading and decomposing run on a thread of their own, so the hall
//! keeps moving while a large scan is read.

mod panel;

use super::MuseumOptions;
use super::exhibits::CollectionChanged;
pub use crate::app::shared::CuratorAction;
use crate::collection::import::{Examined, examine, examine_photos, exhibit_from_mesh};
use crate::collection::{Exhibit, load_collection, remove_exhibit, write_exhibit};
use bevy::prelude::*;

pub(super) fn plugin(app: &mut App) {
    app.add_message::<CuratorAction>()
        .init_resource::<Desk>()
        .add_systems(Startup, refresh_listing)
        .add_systems(
            Update,
            (follow_reading, apply_actions)
                .chain()
                .in_set(super::MuseumSystems::Input),
        );
}

/// The desk's panel (egui), for the windowed museum.
pub(super) fn panel_plugin(app: &mut App) {
    panel::plugin(app);
}

/// What can be undone: an exhibit put back as it was (with its garment), or a new one taken
/// away again.
#[derive(Clone, Debug)]
enum Undo {
    Restore { exhibit: Exhibit, glb: Vec<u8> },
    Withdraw { id: String },
}

#[derive(Resource, Default)]
pub struct Desk {
    pub examined: Option<Result<Examined, String>>,
    /// A file being read (its thread's answer comes through here).
    reading: Option<crate::job::Background<Result<Examined, String>, ()>>,
    undo: Vec<Undo>,
    /// The last thing done, in words, for the panel.
    pub notice: Option<String>,
    /// Every exhibit on disk, hidden ones too: (id, title, hidden).
    pub listing: Vec<(String, String, bool)>,
    /// What is wrong with exhibits shown all the same (a fabric the museum lacks), in words.
    pub notes: Vec<String>,
}

/// Every exhibit on disk, and the collection's notes.
fn listing(dir: &std::path::Path) -> (Vec<(String, String, bool)>, Vec<String>) {
    load_collection(dir)
        .map(|c| {
            let list = c
                .exhibits
                .iter()
                .map(|e| {
                    let x = &e.exhibit;
                    (
                        x.id.clone(),
                        format!("{} · {}", x.title.zh, x.title.en),
                        x.hidden,
                    )
                })
                .collect();
            (list, c.notes)
        })
        .unwrap_or_default()
}

fn refresh_listing(mut desk: ResMut<Desk>, options: Res<MuseumOptions>) {
    (desk.listing, desk.notes) = listing(&options.collection);
}

impl Desk {
    /// Runs `work` on its own thread; its answer becomes `examined` (`follow_reading`).
    fn read_off_frame(&mut self, work: impl FnOnce() -> Result<Examined, String> + Send + 'static) {
        self.reading = Some(crate::job::Background::spawn(move |_| work()));
        self.examined = None;
    }

    pub fn busy(&self) -> bool {
        self.reading.is_some()
    }
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
}

fn follow_reading(mut desk: ResMut<Desk>) {
    use crate::job::Notice;
    let Some(reading) = desk.reading.as_ref() else {
        return;
    };
    let answer = reading.poll().into_iter().find_map(|n| match n {
        Notice::Done(a) => Some(a),
        Notice::Lost => Some(Err("reading the file failed unexpectedly".into())),
        Notice::Working(..) => None,
    });
    if let Some(answer) = answer {
        desk.reading = None;
        desk.examined = Some(answer);
    }
}

/// Publishes the file read last under `exhibit` (its colour kept unless the record gives one);
/// an exhibit of the same id is kept for undo.
fn publish(
    desk: &mut Desk,
    dir: &std::path::Path,
    mut exhibit: crate::collection::Exhibit,
) -> Result<String, String> {
    match &desk.examined {
        Some(Ok(x)) => {
            exhibit.colour = exhibit.colour.or(x.colour);
            let glb = exhibit_from_mesh(&x.mesh, &mut exhibit);
            // Publishing over an exhibit of the same id keeps the old one for undo.
            let before = current(dir, &exhibit.id).ok();
            write_exhibit(dir, &exhibit, &glb)
                .map_err(|e| e.to_string())
                .map(|_| match before {
                    Some((old, old_glb)) => {
                        desk.undo.push(Undo::Restore {
                            exhibit: old,
                            glb: old_glb,
                        });
                        format!(
                            "replaced {} with “{}” (undo puts the earlier one back)",
                            exhibit.id, exhibit.title.en
                        )
                    }
                    None => {
                        desk.undo.push(Undo::Withdraw {
                            id: exhibit.id.clone(),
                        });
                        format!("published “{}” as {}", exhibit.title.en, exhibit.id)
                    }
                })
        }
        _ => Err("read a garment file first".into()),
    }
}

fn apply_actions(
    mut actions: MessageReader<CuratorAction>,
    mut desk: ResMut<Desk>,
    options: Res<MuseumOptions>,
    mut changed: MessageWriter<CollectionChanged>,
) {
    for a in actions.read() {
        let dir = &options.collection;
        let outcome: Result<String, String> = match a.clone() {
            CuratorAction::Read(path) => {
                desk.read_off_frame(move || examine(&path));
                continue;
            }
            CuratorAction::FromPhotos {
                front,
                back,
                length,
            } => {
                desk.read_off_frame(move || examine_photos(&front, &back, length));
                continue;
            }
            CuratorAction::Publish(exhibit) => publish(&mut desk, dir, *exhibit),
            CuratorAction::SetHidden { id, hidden } => current(dir, &id).and_then(|(ex, glb)| {
                let mut changed = ex.clone();
                changed.hidden = hidden;
                write_exhibit(dir, &changed, &glb).map_err(|e| e.to_string())?;
                desk.undo.push(Undo::Restore { exhibit: ex, glb });
                Ok(format!("{} {id}", if hidden { "hid" } else { "showed" }))
            }),
            CuratorAction::Remove { id } => current(dir, &id).and_then(|(ex, glb)| {
                remove_exhibit(dir, &id).map_err(|e| e.to_string())?;
                desk.undo.push(Undo::Restore { exhibit: ex, glb });
                Ok(format!("removed {id} (undo puts it back)"))
            }),
            CuratorAction::Undo => match desk.undo.pop() {
                Some(Undo::Restore { exhibit, glb }) => write_exhibit(dir, &exhibit, &glb)
                    .map(|_| format!("put back {}", exhibit.id))
                    .map_err(|e| e.to_string()),
                Some(Undo::Withdraw { id }) => remove_exhibit(dir, &id)
                    .map(|_| format!("withdrew {id}"))
                    .map_err(|e| e.to_string()),
                None => Err("nothing to undo".into()),
            },
        };
        match outcome {
            Ok(done) => {
                info!("curator: {done}");
                desk.notice = Some(done);
                (desk.listing, desk.notes) = listing(dir);
                changed.write(CollectionChanged);
            }
            Err(why) => {
                warn!("curator: {why}");
                desk.notice = Some(why);
            }
        }
    }
}

/// An exhibit as it is on disk now.
fn current(dir: &std::path::Path, id: &str) -> Result<(Exhibit, Vec<u8>), String> {
    let c = load_collection(dir).map_err(|e| e.to_string())?;
    c.exhibits
        .into_iter()
        .find(|e| e.exhibit.id == id)
        .map(|e| (e.exhibit, e.garment_glb))
        .ok_or_else(|| format!("there is no exhibit {id} in the collection"))
}
