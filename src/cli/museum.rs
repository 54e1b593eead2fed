//! The museum's window (no command; `--kiosk` for the public display) and `shot`, one frame of
//! it rendered to a PNG, with what to say when there is no display or no app in this build.

use super::CliError;
#[cfg(feature = "app")]
use super::files;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ShotArgs {
    #[arg(long)]
    pub out: PathBuf,
    /// What to show: hall, exhibit:ID (the first exhibit when ID is left out), or try-on
    /// (the first booth, once the first exhibit is dressed on its avatar), or try-on:POSE
    /// (then moved into that pose: arms-down, arms-forward, wave, stride).
    #[arg(long, default_value = "hall")]
    pub view: String,
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    #[arg(long, default_value_t = 720)]
    pub height: u32,
}

#[cfg(feature = "app")]
pub fn run_museum(collection: PathBuf, kiosk: bool) -> Result<(), CliError> {
    let pin = if kiosk {
        let path = files::kiosk_config();
        match std::fs::read_to_string(&path) {
            Ok(text) => Some(
                hakka_museum::kiosk::PinLock::from_json(&text)
                    .map_err(|e| CliError::Message(format!("{}: {e}", path.display())))?,
            ),
            Err(_) => {
                return Err(CliError::Message(format!(
                    "kiosk mode needs a curator PIN: run `hakka-museum kiosk-pin` first (it writes {})",
                    path.display()
                )));
            }
        }
    } else {
        None
    };
    needs_display()?;
    hakka_museum::app::run(hakka_museum::app::MuseumOptions {
        collection,
        kiosk: pin,
        ..Default::default()
    });
    Ok(())
}

/// The window system refuses in a backtrace when there is no display; say what to do instead.
#[cfg(feature = "app")]
fn needs_display() -> Result<(), CliError> {
    if !cfg!(target_os = "linux") {
        return Ok(());
    }
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    let wayland = var("WAYLAND_DISPLAY").is_some_and(|w| {
        let w = std::path::PathBuf::from(w);
        w.is_absolute()
            || var("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).join(&w).exists())
    });
    // A local X display (":0", ":99.0") has its socket in /tmp/.X11-unix; a remote one
    // ("host:10.0", forwarded by ssh) is trusted as given.
    let x11 = var("DISPLAY").is_some_and(|d| {
        let d = d.to_string_lossy().into_owned();
        match d.strip_prefix(':') {
            Some(n) => {
                let n = n.split('.').next().unwrap_or("");
                std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            }
            None => true,
        }
    });
    if wayland || x11 {
        Ok(())
    } else {
        Err(CliError::Message(
            "no display to open the museum on: run `bash scripts/museum.sh` (it starts a virtual display with Xvfb), or set DISPLAY to a running X server".into(),
        ))
    }
}

#[cfg(not(feature = "app"))]
pub fn run_museum(_collection: PathBuf, _kiosk: bool) -> Result<(), CliError> {
    Err(CliError::Message("this build has no museum app (built without the 'app' feature); see --help for the commands".into()))
}

#[cfg(feature = "app")]
pub fn run_shot(collection: PathBuf, a: ShotArgs) -> Result<(), CliError> {
    let ShotArgs {
        out,
        view,
        width,
        height,
    } = a;
    let mut start_try_on = None;
    let mut start_pose = None;
    let start_exhibit = match view.as_str() {
        "hall" => None,
        v if v == "try-on" || v.starts_with("try-on:") => {
            if let Some(name) = v.strip_prefix("try-on:") {
                let Ok(pose) = name.parse::<hakka_museum::body::pose::PoseName>() else {
                    let names: Vec<&str> = hakka_museum::body::pose::POSES
                        .iter()
                        .map(|p| p.0.name())
                        .collect();
                    return Err(CliError::Message(format!(
                        "no pose is called '{name}'; the poses are {}",
                        names.join(", ")
                    )));
                };
                start_pose = Some(pose);
            }
            let listing = hakka_museum::collection::load_collection(&collection)?;
            start_try_on = listing
                .exhibits
                .iter()
                .find(|e| !e.exhibit.hidden)
                .map(|e| e.exhibit.id.clone());
            if start_try_on.is_none() {
                return Err(CliError::Message(format!(
                    "the collection {} has no exhibits to try on",
                    collection.display()
                )));
            }
            None
        }
        v if v == "exhibit" || v.starts_with("exhibit:") => {
            let id = v.strip_prefix("exhibit:").map(str::to_string);
            let listing = hakka_museum::collection::load_collection(&collection)?;
            let first = listing
                .exhibits
                .iter()
                .find(|e| !e.exhibit.hidden)
                .map(|e| e.exhibit.id.clone());
            match id.or(first) {
                Some(id) if listing.exhibits.iter().any(|e| e.exhibit.id == id) => Some(id),
                Some(id) => {
                    return Err(CliError::Message(format!(
                        "no exhibit '{id}' in {}",
                        collection.display()
                    )));
                }
                None => {
                    return Err(CliError::Message(format!(
                        "the collection {} has no exhibits",
                        collection.display()
                    )));
                }
            }
        }
        _ => {
            return Err(CliError::Message(format!(
                "unknown view '{view}'; use hall, exhibit:ID, try-on or try-on:POSE"
            )));
        }
    };
    let opts = hakka_museum::app::MuseumOptions {
        collection,
        shot: Some(hakka_museum::app::ShotRequest {
            path: out.clone(),
            width,
            height,
        }),
        start_exhibit,
        start_try_on,
        start_pose,
        kiosk: None,
        ..Default::default()
    };
    needs_display()?;
    hakka_museum::app::run(opts);
    if !out.exists() {
        return Err(CliError::Message(format!(
            "no picture was written to {}; is a Vulkan driver (mesa-vulkan-drivers) installed and a display (xvfb-run) available?",
            out.display()
        )));
    }
    eprintln!("wrote {}", out.display());
    Ok(())
}

#[cfg(not(feature = "app"))]
pub fn run_shot(_: PathBuf, _: ShotArgs) -> Result<(), CliError> {
    Err(CliError::Message(
        "this build cannot render (built without the 'app' feature)".into(),
    ))
}
