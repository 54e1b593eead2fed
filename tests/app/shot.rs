//! A real frame of the hall, rendered by the `shot` command through Mesa's software Vulkan
//! (lavapipe) under Xvfb, must be a picture with the cardigans' Hakka blue in it.

use std::process::Command;

#[test]
fn the_hall_shot_shows_the_blue_cardigans() {
    let xvfb = Command::new("sh")
        .arg("-c")
        .arg("command -v xvfb-run")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        xvfb,
        "xvfb-run is missing: run scripts/install-deps.sh (Xvfb and mesa-vulkan-drivers render the shot)"
    );
    let out = std::env::temp_dir().join(format!("hm-shot-{}.png", std::process::id()));
    let status = Command::new("xvfb-run")
        .args([
            "-a",
            "-s",
            "-screen 0 960x540x24",
            "env",
            "WGPU_BACKEND=vulkan",
        ])
        .arg(env!("CARGO_BIN_EXE_hakka-museum"))
        .args([
            "shot", "--view", "hall", "--width", "960", "--height", "540", "--out",
        ])
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("the shot runs");
    assert!(status.success(), "shot failed: {status}");
    let s = hakka_museum::picture::picture_stats(&std::fs::read(&out).unwrap()).unwrap();
    println!("{s:?}");
    let _ = std::fs::remove_file(&out);
    assert_eq!((s.width, s.height), (960, 540));
    assert!(s.luminance_std > 15.0, "blank picture: {s:?}");
    assert!(s.blue_cloth > 0.002, "no Hakka blue in the picture: {s:?}");
}
