//! `shot`: wait until the hall has been drawn for a while (pipelines compiled, meshes uploaded),
//! capture the primary window, write the PNG and quit. Gives up with an error after a time limit.

use super::MuseumOptions;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};

pub(super) fn plugin(app: &mut App) {
    app.add_systems(Update, take_shot);
}

/// Frames drawn before the capture: enough for shaders to compile on a software rasteriser.
const SETTLE_FRAMES: u32 = 30;
/// Seconds after which the shot gives up.
const TIME_LIMIT_S: f32 = 300.0;

fn take_shot(
    mut commands: Commands,
    options: Res<MuseumOptions>,
    mut frames: Local<u32>,
    time: Res<Time<Real>>,
    mut exit: MessageWriter<AppExit>,
    dressed: Query<(), With<super::try_on::Dressed>>,
    booths: Query<&super::try_on::BoothState>,
) {
    let Some(shot) = &options.shot else { return };
    if time.elapsed_secs() > TIME_LIMIT_S {
        error!("the frame could not be captured within {TIME_LIMIT_S} s");
        exit.write(AppExit::error());
        return;
    }
    // A try-on view waits for the garment to be dressed and its cloth to have hung (the job's
    // result in) before it settles.
    if options.start_try_on.is_some()
        && (dressed.is_empty() || !booths.iter().any(|s| s.result.is_some()))
    {
        return;
    }
    // A posed try-on waits for the avatar to reach its pose and the cloth to be cleared of the
    // skin (or for the rig to have failed).
    if let Some(pose) = options.start_pose {
        let still = booths.iter().any(|s| {
            s.posing.as_ref().is_some_and(|p| {
                p.posable.is_err() || (p.to_name == pose && p.t >= 1.0 && p.cleared)
            })
        });
        if !still {
            return;
        }
    }
    *frames += 1;
    if *frames == SETTLE_FRAMES {
        let path = shot.path.clone();
        commands
            .spawn(Screenshot::primary_window())
            .observe(save_to_disk(path))
            .observe(
                |_: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| {
                    exit.write(AppExit::Success);
                },
            );
    }
}
