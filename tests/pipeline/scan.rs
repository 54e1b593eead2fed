//! The scanner's readers and filters on real depth files: the Open3D test data in the Redwood
//! layout (a rendered room, millimetres, with poses) and a real Kinect frame from TUM RGB-D.

use crate::data::shared_data;
use hakka_museum::scan::depth::Intrinsics;
use hakka_museum::scan::filter::{Bilateral, bilateral};
use hakka_museum::scan::sources::{FrameSource, RedwoodSource, TumSource};
use std::path::PathBuf;

fn reader(root: PathBuf) -> Box<dyn Fn(&str) -> Result<Vec<u8>, String>> {
    Box::new(move |name: &str| std::fs::read(root.join(name)).map_err(|e| e.to_string()))
}

#[test]
fn redwood_frames_and_poses_are_read() {
    let root = shared_data().join("depth/open3d_testdata");
    let k = Intrinsics::from_open3d_json(
        &std::fs::read_to_string(root.join("camera_primesense.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(k, Intrinsics::PRIMESENSE);
    let rgbd = root.join("RGBD");
    let mut files: Vec<String> = std::fs::read_dir(rgbd.join("depth"))
        .unwrap()
        .flatten()
        .map(|e| format!("depth/{}", e.file_name().to_string_lossy()))
        .collect();
    files.sort();
    let mut src = RedwoodSource::new(reader(rgbd), files, k).unwrap();
    assert_eq!(src.remaining(), Some(5));
    let mut n = 0;
    while let Some(c) = src.next_frame() {
        let c = c.unwrap();
        let pose = c.pose.expect("trajectory.log gives every frame a pose");
        // A rigid pose: orthonormal rotation.
        let r = glam::DMat3::from_mat4(pose);
        assert!((r.determinant() - 1.0).abs() < 1e-6);
        let valid = c.frame.valid_pixels();
        let pts = c.frame.to_points(&pose, 10.0);
        assert_eq!(pts.len(), valid);
        println!(
            "{}: {valid} valid pixels, first point {:?}",
            c.name,
            pts.first()
        );
        assert!(valid > 100_000, "{}", c.name);
        n += 1;
    }
    assert_eq!(n, 5);
}

#[test]
fn a_real_kinect_frame_is_read_in_the_tum_layout_and_filtered() {
    let src_png = shared_data().join("depth/open3d_testdata/RGBD/other_formats/TUM_depth.png");
    let dir = std::env::temp_dir().join(format!("hm-tum-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    std::fs::copy(&src_png, dir.join("depth/1305031102.160407.png")).unwrap();
    std::fs::write(
        dir.join("depth.txt"),
        "# depth maps\n# timestamp filename\n1305031102.160407 depth/1305031102.160407.png\n",
    )
    .unwrap();
    let mut src = TumSource::new(reader(dir.clone()), Intrinsics::PRIMESENSE).unwrap();
    let c = src.next_frame().unwrap().unwrap();
    assert!(src.next_frame().is_none());
    let f = c.frame;
    assert_eq!((f.width, f.height, f.scale), (640, 480, 5000.0));
    assert!((f.timestamp - 1305031102.160407).abs() < 1e-6);
    let share = f.valid_pixels() as f64 / (640.0 * 480.0);
    println!("valid {:.1} %", 100.0 * share);
    assert!(
        (share - 0.808).abs() < 0.005,
        "the data's README says 80.8 %: {share}"
    );
    // Bilateral at the paper's σ = 4 (depth σ in raw units: 4 mm = 20 TUM units).
    let filtered = bilateral(
        &f,
        &Bilateral {
            sigma_depth: 20.0,
            ..Default::default()
        },
    );
    let changed: Vec<f64> = f
        .depth
        .iter()
        .zip(&filtered)
        .filter(|(d, _)| **d != 0)
        .map(|(&d, &g)| (d as f64 - g as f64).abs() / 5.0)
        .collect();
    let mean = changed.iter().sum::<f64>() / changed.len() as f64;
    let max = changed.iter().copied().fold(0.0, f64::max);
    println!("mean change {mean:.3} mm, max {max:.1} mm");
    // Kinect depth comes in disparity steps: most neighbours agree exactly or differ by a
    // step, so the filter moves pixels a little and never by more than its depth window.
    assert!(mean > 0.005 && mean < 5.0, "{mean}");
    assert!(max <= 6.0 * 4.0 + 1e-6, "{max}");
    // A missing file is one clear error naming it.
    std::fs::write(dir.join("depth.txt"), "1.0 depth/missing.png\n").unwrap();
    let mut src = TumSource::new(reader(dir.clone()), Intrinsics::PRIMESENSE).unwrap();
    let e = src.next_frame().unwrap().err().unwrap().to_string();
    assert!(e.contains("depth/missing.png"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
