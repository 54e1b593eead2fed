//! The scanner's readers and filters on real depth files: the Open3D test data in the Redwood
//! layout (a rendered room, millimetres, with poses) and a real Kinect frame from TUM RGB-D.

use crate::data::shared_data;
use hakka_museum::scan::depth::Intrinsics;
use hakka_museum::scan::filter::{Bilateral, bilateral};
use hakka_museum::scan::sources::{FrameSource, RedwoodSource, TumSource};
use std::path::PathBuf;

fn reader(root: PathBuf) -> hakka_museum::scan::recording::FileReader {
    hakka_museum::scan::recording::reader(&root)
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

mod fusion {
    use crate::data::shared_data;
    use glam::Vec3;
    use hakka_museum::geom::TriMesh;
    use hakka_museum::geom::bvh::Bvh;
    use hakka_museum::geom::marching::{Grid, marching_cubes};
    use hakka_museum::job::Job;
    use hakka_museum::scan::depth::DepthFrame;
    use hakka_museum::scan::pipeline::{ScanJob, ScanParams, Segmentation, segment};
    use hakka_museum::scan::sim::{SimParams, SimRig, render, stand_on_table};
    use hakka_museum::scan::sources::FrameSource;

    /// A closed upright cylinder (radius 0.15 m, 0.5 m tall) standing on the table.
    fn drum() -> TriMesh {
        let (r, h) = (0.15f32, 0.5f32);
        let g = Grid::sample(Vec3::new(-r, 0.0, -r), Vec3::new(r, h, r), 0.004, |p| {
            let radial = Vec3::new(p.x, 0.0, p.z).length() - r;
            let cap = (p.y - h / 2.0).abs() - h / 2.0;
            radial.max(cap)
        });
        marching_cubes(&g, |p| p)
    }

    /// The renderer against the peer harness's frame 0 (Open3D's ray casting of the same body
    /// from the same camera, then 2 mm noise and 2 % dropout): the same pixels are hit and the
    /// depths agree to the noise.
    #[test]
    fn rendered_depth_matches_an_independent_ray_caster() {
        let inputs = shared_data().join("peerbench");
        let (body, _) = hakka_museum::geom::io::import(
            &std::fs::read(inputs.join("body_100k.obj")).unwrap(),
            hakka_museum::geom::io::Format::Obj,
            &Default::default(),
            &|_| None,
        )
        .unwrap();
        let k = hakka_museum::scan::depth::Intrinsics::PRIMESENSE;
        let theirs = DepthFrame::from_png(
            &std::fs::read(inputs.join("depth/depth_000.png")).unwrap(),
            1000.0,
            k,
        )
        .unwrap();
        let rig = SimRig::new(
            &body,
            SimParams {
                realistic: false,
                table_radius: 0.0,
                ..Default::default()
            },
        );
        let to_camera = rig.camera_pose(0.0).inverse();
        let cam: Vec<Vec3> = body
            .positions
            .iter()
            .map(|p| to_camera.transform_point3(p.as_dvec3()).as_vec3())
            .collect();
        let (z, _) = render(&cam, &body.triangles, &k);
        let ours = z.iter().filter(|d| d.is_finite()).count();
        let mut both = 0;
        let mut diff = 0.0f64;
        for (i, d) in z.iter().enumerate() {
            if d.is_finite() && theirs.depth[i] != 0 {
                both += 1;
                diff += (*d as f64 * 1000.0 - theirs.depth[i] as f64).abs();
            }
        }
        let mean = diff / both as f64;
        println!(
            "ours {ours} hit pixels, theirs {} valid, {both} both, mean |Δ| {mean:.3} mm",
            theirs.valid_pixels()
        );
        // Their 2 % dropout: ~98 % of our hits are theirs; N(0, 2 mm) has mean |x| = 1.6 mm.
        assert!((both as f64 / ours as f64) > 0.97, "{both} of {ours}");
        assert!((theirs.valid_pixels() as f64 / ours as f64 - 0.98).abs() < 0.01);
        assert!(mean > 1.3 && mean < 1.9, "mean |Δ| {mean} mm");
    }

    /// A recording that cannot be written stops the scan with a sentence naming the frame and
    /// the folder, instead of going on as if its frames were kept; the frames before it stay.
    #[test]
    fn a_recording_that_cannot_be_written_stops_the_scan_in_words() {
        use hakka_museum::scan::recording::Recorder;
        let drum = drum();
        let mut sp = SimParams::aimed_at(&drum);
        sp.frames = 6;
        let dir = std::env::temp_dir().join(format!("hm-rec-full-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut rec = Recorder::new(&dir, 0).unwrap();
        let mut job = ScanJob::new(Box::new(SimRig::new(&drum, sp)), ScanParams::default());
        let depth = dir.join("depth");
        let mut seen = 0;
        job.on_frame = Some(Box::new(move |c| {
            seen += 1;
            if seen == 3 {
                // The folder's frames become unwritable: a file where the depth folder was.
                std::fs::rename(&depth, depth.with_extension("kept")).unwrap();
                std::fs::write(&depth, b"not a folder").unwrap();
            }
            rec.keep(c)
        }));
        let err = job.run().unwrap_err().to_string();
        assert!(
            err.contains("frame 3 could not be kept") && err.contains(&dir.display().to_string()),
            "{err}"
        );
        let kept = std::fs::read_dir(dir.join("depth.kept")).unwrap().count();
        assert_eq!(kept, 2, "the two frames before it stay");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The desk's live depth display of one frame of the drum: the kept pixels coloured (as many,
    /// at one in sixteen, as segmentation kept), the table cut away in grey, nothing black where
    /// the camera measured; the nearest depth the drum's front, d − r.
    #[test]
    fn the_depth_display_shows_the_drum_in_colour_and_the_table_in_grey() {
        use hakka_museum::job::{Budget, Step};
        use hakka_museum::scan::pipeline::depth_colour;
        let drum = drum();
        let sp = SimParams::aimed_at(&drum);
        let d = sp.distance as f32;
        // The command line's job makes no display; the desk's does.
        let mut plain = ScanJob::new(Box::new(SimRig::new(&drum, sp)), ScanParams::default());
        assert!(matches!(
            plain.step(&mut Budget::units(1)),
            Step::Working(_)
        ));
        assert!(plain.depth_view().is_none());
        let mut job =
            ScanJob::new(Box::new(SimRig::new(&drum, sp)), ScanParams::default()).showing_depth();
        assert!(matches!(job.step(&mut Budget::units(1)), Step::Working(_)));
        let v = job.depth_view().expect("a frame was taken").clone();
        assert_eq!((v.width, v.height), (160, 120));
        let px = |i: usize| [v.rgba[4 * i], v.rgba[4 * i + 1], v.rgba[4 * i + 2]];
        let n = v.width * v.height;
        let grey = (0..n)
            .filter(|&i| {
                let c = px(i);
                c[0] == c[1] && c[1] == c[2] && c[0] > 0
            })
            .count();
        let coloured = (0..n)
            .filter(|&i| {
                let c = px(i);
                !(c[0] == c[1] && c[1] == c[2])
            })
            .count();
        println!(
            "{} kept, {coloured} coloured of {n} shown, {grey} grey; near {:.3} m for {:.3}",
            v.object_pixels,
            v.near,
            d - 0.15
        );
        let ratio = (coloured * 16) as f64 / v.object_pixels as f64;
        assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
        assert!(grey > 100, "the table shows grey");
        assert!(
            (v.near - (d - 0.15)).abs() < 0.01,
            "{} vs {}",
            v.near,
            d - 0.15
        );
        // The ramp's ends: near red, far blue.
        assert!(depth_colour(0.0)[0] > 200 && depth_colour(1.0)[2] > 200);
    }

    /// A real scan on the simulated rig (noise, dropouts, wobble, the table): the drum's radius
    /// comes back within 1.5 mm, the body's surface within 3 mm on average of the original.
    #[test]
    fn a_simulated_scan_gives_back_the_shape() {
        let drum = drum();
        let rig = SimRig::new(&drum, SimParams::aimed_at(&drum));
        // With ICP on: a drum lets ICP slide along its axis and turn about it; those
        // corrections must be refused, not fused.
        let params = ScanParams {
            register: true,
            ..Default::default()
        };
        let r = ScanJob::new(Box::new(rig), params).run().unwrap();
        let m = &r.mesh;
        let band: Vec<f32> = m
            .positions
            .iter()
            .filter(|p| p.y > 0.1 && p.y < 0.4)
            .map(|p| Vec3::new(p.x, 0.0, p.z).length())
            .collect();
        let mean = band.iter().sum::<f32>() / band.len() as f32;
        let spread = band.iter().map(|x| (x - mean).abs()).fold(0.0, f32::max);
        println!(
            "drum: {} triangles, watertight {}, radius {mean:.4} (max dev {spread:.4}), {:?}",
            r.triangles, r.watertight, r.timings_ms
        );
        assert!((mean - 0.15).abs() < 0.0015, "radius {mean}");
        assert!(spread < 0.006, "{spread}");
        let v = hakka_museum::geom::validate::validate(m);
        assert_eq!(v.non_manifold_edges, 0, "{:?}", v.non_manifold_examples);
        // No table in the result: nothing more than a voxel below its top.
        assert!(m.bounding_box().min.y > -0.0051, "{:?}", m.bounding_box());
        assert_eq!(r.frames.len(), 36);
        assert!(r.frames.iter().all(|f| f.object_pixels > 5_000));

        let params = hakka_museum::body::BodyParams::size(
            hakka_museum::body::Sex::Female,
            hakka_museum::body::Size::M,
        );
        let shape = hakka_museum::body::BodyShape::new(params).unwrap();
        let body = stand_on_table(&hakka_museum::body::parametric::mesh_of_shape(&shape));
        let bvh = Bvh::new(&body);
        let rig = SimRig::new(&body, SimParams::aimed_at(&body));
        let r = ScanJob::new(Box::new(rig), ScanParams::default())
            .run()
            .unwrap();
        let d: Vec<f32> = r
            .mesh
            .positions
            .iter()
            .map(|&p| bvh.closest(p).map(|c| c.2).unwrap_or(f32::MAX))
            .collect();
        let mean = d.iter().sum::<f32>() / d.len() as f32;
        let mut sorted = d.clone();
        sorted.sort_by(f32::total_cmp);
        let p95 = sorted[sorted.len() * 95 / 100];
        // Truth to scan: the body's vertices the camera could see (above the feet, which stand
        // on the table) against the scan.
        let scan_bvh = Bvh::new(&r.mesh);
        let back: Vec<f32> = body
            .positions
            .iter()
            .filter(|p| p.y > 0.05)
            .map(|&p| scan_bvh.closest(p).map(|c| c.2).unwrap_or(f32::MAX))
            .collect();
        let back_mean = back.iter().sum::<f32>() / back.len() as f32;
        println!("truth to scan: mean {:.2} mm", back_mean * 1e3);
        assert!(back_mean < 0.005, "truth to scan {back_mean}");
        println!(
            "body: {} triangles, mean distance {:.2} mm, p95 {:.2} mm, {:?}",
            r.triangles,
            mean * 1e3,
            p95 * 1e3,
            r.timings_ms
        );
        assert!(mean < 0.002, "scan to truth {mean}");
        assert!(p95 < 0.008, "p95 {p95}");
        // Ready for decomposition: no edge of more than two triangles.
        let v = hakka_museum::geom::validate::validate(&r.mesh);
        assert_eq!(v.non_manifold_edges, 0, "{:?}", v.non_manifold_examples);
    }

    /// A recording in the TUM RGB-D layout with its `groundtruth.txt` (written from a simulated
    /// turntable scan: 16-bit PNGs at 5000 per metre, poses as quaternions 5 ms after each
    /// frame, with a wrong pose 12 ms before each to be passed over) fuses into the body; a
    /// groundtruth that stops short is refused in words.
    #[test]
    fn a_tum_sequence_is_fused_with_its_groundtruth_poses() {
        use hakka_museum::scan::sources::TumSource;
        let params = hakka_museum::body::BodyParams::size(
            hakka_museum::body::Sex::Female,
            hakka_museum::body::Size::M,
        );
        let shape = hakka_museum::body::BodyShape::new(params).unwrap();
        let body = stand_on_table(&hakka_museum::body::parametric::mesh_of_shape(&shape));
        let mut sp = SimParams::aimed_at(&body);
        sp.frames = 18;
        let mut rig = SimRig::new(&body, sp);
        let dir = std::env::temp_dir().join(format!("hm-tum-seq-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("depth")).unwrap();
        let (mut listing, mut truth) = (String::from("# depth maps\n"), String::new());
        let mut k = 0;
        let mut intrinsics = None;
        while let Some(c) = rig.next_frame() {
            let c = c.unwrap();
            let t = 1305031102.0 + k as f64 / 30.0;
            let mut f = c.frame;
            // Millimetres to TUM's 5000 per metre.
            f.depth.iter_mut().for_each(|d| *d = d.saturating_mul(5));
            f.scale = 5000.0;
            let name = format!("depth/{t:.6}.png");
            std::fs::write(dir.join(&name), f.to_png()).unwrap();
            listing += &format!("{t:.6} {name}\n");
            let pose = c.pose.expect("the simulated rig knows its pose");
            let (_, q, tr) = pose.to_scale_rotation_translation();
            truth += &format!(
                "{:.4} 0 0 0 0 0 0 1\n{:.4} {} {} {} {} {} {} {}\n",
                t - 0.012,
                t + 0.005,
                tr.x,
                tr.y,
                tr.z,
                q.x,
                q.y,
                q.z,
                q.w
            );
            intrinsics = Some(f.intrinsics);
            k += 1;
        }
        std::fs::write(dir.join("depth.txt"), &listing).unwrap();
        std::fs::write(
            dir.join("groundtruth.txt"),
            format!("# timestamp tx ty tz qx qy qz qw\n{truth}"),
        )
        .unwrap();
        let k = intrinsics.unwrap();
        let mut params = ScanParams::default();
        // Recordings keep their table (as `scan tum:DIR` does).
        if let Some(s) = params.segment.as_mut() {
            s.above_table = None;
        }
        let src = TumSource::new(super::reader(dir.clone()), k).unwrap();
        let r = ScanJob::new(Box::new(src), params).run().unwrap();
        assert_eq!(r.frames.len(), 18);
        let bvh = Bvh::new(&body);
        let d: Vec<f32> = r
            .mesh
            .positions
            .iter()
            .filter(|p| p.y > 0.01)
            .map(|&p| bvh.closest(p).map(|c| c.2).unwrap_or(f32::MAX))
            .collect();
        let mean = d.iter().sum::<f32>() / d.len() as f32;
        println!(
            "TUM sequence: {} triangles, scan to truth {:.2} mm",
            r.triangles,
            mean * 1e3
        );
        assert!(mean < 0.0025, "scan to truth {mean}");

        // The groundtruth stops before the last frame: said, with the frame's name.
        let short: String = truth
            .lines()
            .take(2 * 17)
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(dir.join("groundtruth.txt"), short).unwrap();
        let src = TumSource::new(super::reader(dir.clone()), k).unwrap();
        let err = ScanJob::new(Box::new(src), params)
            .run()
            .expect_err("refused");
        println!("{err}");
        assert!(err.to_string().contains("no pose within"), "{err}");
        // A broken line is refused when the sequence is opened.
        std::fs::write(dir.join("groundtruth.txt"), "1305031102.0 1 2 3\n").unwrap();
        let err = TumSource::new(super::reader(dir.clone()), k)
            .err()
            .expect("refused");
        assert!(err.to_string().contains("4 numbers"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A collection cardigan (thin cloth: both faces of a sleeve within one truncation band)
    /// scanned on the simulated rig comes out with no edge of more than two triangles.
    #[test]
    fn a_scanned_cardigan_is_manifold() {
        let glb = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/collection/black-mid-stand/garment.glb");
        let (m, _) = hakka_museum::geom::io::import(
            &std::fs::read(glb).unwrap(),
            hakka_museum::geom::io::Format::Glb,
            &Default::default(),
            &|_| None,
        )
        .unwrap();
        let m = stand_on_table(&m);
        let rig = SimRig::new(&m, SimParams::aimed_at(&m));
        let r = ScanJob::new(Box::new(rig), ScanParams::default())
            .run()
            .unwrap();
        let v = hakka_museum::geom::validate::validate(&r.mesh);
        assert_eq!(v.non_manifold_edges, 0, "{:?}", v.non_manifold_examples);
        // And so it is read back from the file a curator would import.
        let glb = hakka_museum::geom::io::export(
            &r.mesh,
            hakka_museum::geom::io::Format::Glb,
            [0.8, 0.8, 0.8, 1.0],
        );
        let (back, _) = hakka_museum::geom::io::import(
            &glb,
            hakka_museum::geom::io::Format::Glb,
            &Default::default(),
            &|_| None,
        )
        .unwrap();
        let v = hakka_museum::geom::validate::validate(&back);
        assert_eq!(v.non_manifold_edges, 0, "{:?}", v.non_manifold_examples);
        assert_eq!(back.triangles.len(), r.mesh.triangles.len());
    }

    /// Seed 002's segmentation keeps the object and drops the wall behind and the floor in
    /// front, which touch nothing of it through similar depths.
    #[test]
    fn segmentation_keeps_the_object_only() {
        let k = hakka_museum::scan::depth::Intrinsics::PRIMESENSE;
        let (w, h) = (k.width as usize, k.height as usize);
        let mut m = vec![3.5f32; w * h];
        let mut object = 0;
        for v in 0..h {
            for u in 0..w {
                let (x, y) = (u as f32 - 320.0, v as f32 - 240.0);
                if x * x + y * y < 120.0 * 120.0 {
                    m[v * w + u] = 1.4 + 0.0005 * (x * x + y * y).sqrt();
                    object += 1;
                } else if v > 440 {
                    m[v * w + u] = 1.2; // something near the camera at the bottom
                }
                if (u * 7 + v * 13) % 50 == 0 {
                    m[v * w + u] = 0.0; // dropouts
                    if (x * x + y * y) < 120.0 * 120.0 {
                        object -= 1;
                    }
                }
            }
        }
        let kept = segment(&mut m, &k, &Segmentation::default());
        assert_eq!(kept, object);
        assert!(m.iter().all(|&d| d == 0.0 || d < 1.5));
        // Nothing at the centre: nothing kept, and no panic.
        let mut empty = vec![0.0f32; w * h];
        assert_eq!(segment(&mut empty, &k, &Segmentation::default()), 0);
    }

    /// The real Redwood frames (a room, with the camera trajectory) fuse into one surface.
    #[test]
    fn real_frames_fuse_into_a_surface() {
        let root = shared_data().join("depth/open3d_testdata");
        let k = hakka_museum::scan::depth::Intrinsics::from_open3d_json(
            &std::fs::read_to_string(root.join("camera_primesense.json")).unwrap(),
        )
        .unwrap();
        let rgbd = root.join("RGBD");
        let files: Vec<String> = (0..5).map(|i| format!("depth/{i:05}.png")).collect();
        let src =
            hakka_museum::scan::sources::RedwoodSource::new(super::reader(rgbd), files, k).unwrap();
        assert_eq!(src.remaining(), Some(5));
        let params = ScanParams {
            segment: None,
            register: false,
            tsdf: hakka_museum::scan::tsdf::TsdfParams {
                voxel: 0.01,
                trunc: 0.04,
                depth_trunc: 4.0,
                ..Default::default()
            },
            ..Default::default()
        };
        let r = ScanJob::new(Box::new(src), params).run().unwrap();
        let b = r.mesh.bounding_box();
        println!(
            "room: {} triangles, bbox {:?}, {:?}",
            r.triangles, b, r.timings_ms
        );
        assert!(r.triangles > 50_000, "{}", r.triangles);
        assert!(r.mesh.positions.iter().all(|p| p.is_finite()));
        // A room a few metres across.
        assert!(b.size().max_element() > 1.5 && b.size().max_element() < 8.0);
    }
}
