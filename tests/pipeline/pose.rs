//! Posing avatars (seed 002): the skeleton placed on the MakeHuman bodies (real data) and on the
//! parametric mannequin, every named pose under the three blends, the volume each keeps, and a
//! real garment (MakeHuman's shirt fitted to its body) following the body it is on.

use crate::data::shared_data;
use glam::Vec3;
use hakka_museum::body::measure::measure_body;
use hakka_museum::body::pose::{
    Blend, JOINTS, POSES, Pose, PoseName, Skeleton, SkinWeights, joint, skin,
};
use hakka_museum::body::segment::segment_body;
use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::geom::bvh::SignedBvh;
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::geom::mesh::TriMesh;

fn makehuman(name: &str) -> TriMesh {
    let path = shared_data().join(format!("bodies/makehuman_hm08/derived/{name}.obj"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0
}

fn rigged(mesh: &TriMesh) -> (Skeleton, SkinWeights) {
    let m = measure_body(mesh).unwrap();
    let parts = segment_body(mesh, &m);
    let skeleton = Skeleton::fit(mesh, &m, &parts).unwrap();
    let weights = skeleton.weights(mesh, &parts);
    (skeleton, weights)
}

fn posed(mesh: &TriMesh, positions: Vec<Vec3>) -> TriMesh {
    TriMesh::new(positions, mesh.triangles.clone())
}

/// Each joint lies inside the body, under its own part of the skin (signed distance to the
/// surface negative, within a limb's radius), and the limbs' joints are in order along them.
#[test]
fn the_skeleton_sits_inside_each_body_and_its_weights_sum_to_one() {
    let bodies = [
        ("hm08_female_young", makehuman("hm08_female_young")),
        ("hm08_male_young_heavy", makehuman("hm08_male_young_heavy")),
        (
            "generated F M",
            generate_body(BodyParams::size(Sex::Female, Size::M))
                .unwrap()
                .mesh,
        ),
    ];
    for (name, mesh) in &bodies {
        let (skeleton, weights) = rigged(mesh);
        let sdf = SignedBvh::new(mesh);
        for (j, p) in skeleton.joints.iter().enumerate() {
            let (_, _, d) = sdf.signed(*p).unwrap();
            println!("{name} {}: {p:?} depth {:.1} mm", JOINTS[j], -d * 1e3);
            assert!(
                d < -0.003 && d > -0.16,
                "{name} {}: signed distance {d}",
                JOINTS[j]
            );
        }
        // Down each arm and leg the joints run away from the trunk.
        for chain in [[3, 4, 5], [6, 7, 8], [9, 10, 11], [12, 13, 14]] {
            let [a, b, c] = chain.map(|j| skeleton.joints[j]);
            assert!((b - a).dot(c - b) > 0.0, "{name}: {chain:?} folds back");
            assert!(
                a.distance(b) > 0.15 && b.distance(c) > 0.15,
                "{name}: {chain:?}"
            );
        }
        assert_eq!(weights.len(), mesh.positions.len());
        for w in &weights.weights {
            let s: f32 = w.iter().sum();
            assert!((s - 1.0).abs() < 1e-5 && w.iter().all(|&x| x >= 0.0));
        }
        // The hand follows the wrist alone, the belly nothing of the arms.
        let (wrist, elbow) = (skeleton.joints[5], skeleton.joints[4]);
        let hand = (wrist - elbow).normalize();
        let arms = [3, 4, 5, 6, 7, 8].map(|j| j as u8);
        for (v, p) in mesh.positions.iter().enumerate() {
            if (p - wrist).dot(hand) > 0.08 && p.distance(wrist) < 0.25 {
                let k = weights.joints[v].iter().position(|&j| j == 5);
                let k =
                    k.unwrap_or_else(|| panic!("{name} hand vertex {v}: {:?}", weights.joints[v]));
                assert!(
                    weights.weights[v][k] > 0.99,
                    "{name} hand vertex {v} at {p:?}: {:?} {:?}",
                    weights.joints[v],
                    weights.weights[v]
                );
            }
            let belly =
                p.y < skeleton.joints[1].y + 0.05 && p.y > skeleton.joints[0].y && p.x.abs() < 0.08;
            if belly {
                for k in 0..4 {
                    if arms.contains(&weights.joints[v][k]) {
                        assert!(weights.weights[v][k] < 1e-4, "{name} belly vertex {v}");
                    }
                }
            }
        }
    }
}

/// Every named pose under every blend: finite, the parts a single bone holds moved rigidly, the
/// body's volume kept by dual quaternions and QLERP within 1.5 %, and the bent elbows of
/// `arms-forward` costing the linear blend more volume than the others.
#[test]
fn every_pose_keeps_the_body_whole_and_dual_quaternions_keep_its_volume() {
    let mesh = makehuman("hm08_female_young");
    let (skeleton, weights) = rigged(&mesh);
    let rest_volume = mesh.signed_volume();
    assert!(rest_volume > 0.03, "{rest_volume}");
    for (name, _, _) in POSES {
        let pose = Pose::of(name);
        let motions = pose.motions(&skeleton);
        let mut change = [0.0f64; 3];
        for (b, blend) in Blend::ALL.into_iter().enumerate() {
            let out = skin(&mesh.positions, &weights, &motions, blend);
            assert!(out.iter().all(|p| p.is_finite()), "{name} {blend:?}");
            for (v, p) in out.iter().enumerate() {
                if weights.weights[v][0] > 0.9999 {
                    let m = &motions[weights.joints[v][0] as usize];
                    assert!(p.distance(m.apply(mesh.positions[v])) < 1e-5, "{name} {v}");
                }
            }
            let volume = posed(&mesh, out).signed_volume();
            change[b] = (volume - rest_volume) / rest_volume;
            println!("{name} {blend:?}: volume {:+.3} %", change[b] * 100.0);
        }
        let [linear, dq, ql] = change;
        assert!(dq.abs() < 0.015 && ql.abs() < 0.015, "{name}: {change:?}");
        if name == PoseName::ArmsForward {
            assert!(linear < dq - 0.001, "{name}: {change:?}");
        }
        if name == PoseName::APose {
            assert!(change.iter().all(|c| c.abs() < 1e-6), "{change:?}");
        }
    }
}

/// Lowering the arms moves the wrists where the turn about the shoulder says, and halfway there
/// (QLERP of the joints' rotations) the wrist is on the arc between, at its radius.
#[test]
fn a_pose_in_between_is_on_the_arc_between() {
    let mesh = makehuman("hm08_female_young");
    let (skeleton, _) = rigged(&mesh);
    let down = Pose::named("arms-down").unwrap();
    let (s, w) = (
        joint("shoulder_left").unwrap(),
        joint("wrist_left").unwrap(),
    );
    let (shoulder, wrist) = (skeleton.joints[s], skeleton.joints[w]);
    let rest = Pose::rest();
    let mut last = wrist;
    for k in 1..=4 {
        let t = k as f32 / 4.0;
        let m = rest.towards(&down, t).motions(&skeleton);
        let p = m[w].apply(wrist);
        // The shoulder does not move; the wrist goes down, step by step.
        assert!(m[s].apply(shoulder).distance(shoulder) < 1e-6);
        assert!(p.y < last.y - 0.005, "{t}: {p:?} after {last:?}");
        last = p;
    }
    let end = down.motions(&skeleton)[w].apply(wrist);
    assert!(end.distance(last) < 1e-5);
    // Arms down by about 32°: the upper arm's angle to straight down closes by that much.
    let e = joint("elbow_left").unwrap();
    let elbow = skeleton.joints[e];
    let moved = down.motions(&skeleton)[e].apply(elbow);
    let from_down = |d: Vec3| d.normalize().angle_between(Vec3::NEG_Y).to_degrees();
    let before = from_down(elbow - shoulder);
    let after = from_down(moved - shoulder);
    println!("upper arm from vertical: {before:.1}° → {after:.1}°");
    assert!(after < before - 25.0 && after > 0.0, "{before} → {after}");
}

/// MakeHuman's shirt, fitted to its body by MakeHuman's own rule, takes the body's weights and
/// follows it into each pose: the part of the shirt that lay within 2 cm of the skin still does
/// (at least 97 % of it), and no more of it goes under the skin than at rest, plus 1 %.
#[test]
fn a_garment_follows_the_body_it_is_on() {
    let body = makehuman("hm08_male_young");
    let path = shared_data()
        .join("garments/makehuman/fitted/male_casualsuit03__top__on_hm08_male_young.obj");
    let bytes = std::fs::read(&path).unwrap();
    let shirt = import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0;
    let (skeleton, weights) = rigged(&body);
    let on_shirt = weights.transfer(&body, &shirt);
    assert_eq!(on_shirt.len(), shirt.positions.len());
    let depth = |b: &TriMesh, g: &[Vec3]| SignedBvh::new(b).distances(g);
    let rest = depth(&body, &shirt.positions);
    let near: Vec<usize> = (0..rest.len()).filter(|&i| rest[i].abs() < 0.02).collect();
    let under = |d: &[f32]| d.iter().filter(|&&x| x < -0.002).count() as f64 / d.len() as f64;
    assert!(near.len() > shirt.positions.len() / 2);
    for name in ["arms-down", "arms-forward", "wave"] {
        let motions = Pose::named(name).unwrap().motions(&skeleton);
        let b = posed(
            &body,
            skin(&body.positions, &weights, &motions, Blend::DualQuaternion),
        );
        let g = skin(&shirt.positions, &on_shirt, &motions, Blend::DualQuaternion);
        let d = depth(&b, &g);
        let kept = near.iter().filter(|&&i| d[i].abs() < 0.02).count() as f64 / near.len() as f64;
        println!(
            "{name}: {:.1} % of the close shirt still close; under the skin {:.2} % (rest {:.2} %)",
            kept * 100.0,
            under(&d) * 100.0,
            under(&rest) * 100.0
        );
        assert!(kept > 0.97, "{name}: {kept}");
        assert!(under(&d) < under(&rest) + 0.01, "{name}");
    }
}

/// A cardigan dressed in a try-on (the MakeHuman avatar, the generated cardigan's wide sleeves)
/// follows its avatar into the wave: as the right arm goes up, the right sleeve (found by the
/// garment's own decomposition) keeps its distance from that arm's skin, 95 % of its vertices
/// within 2 cm of their distance at rest.
#[test]
fn a_dressed_cardigans_sleeve_follows_its_arm_up() {
    use hakka_museum::body::morph::MacroModel;
    use hakka_museum::body::segment::BodyPart;
    use hakka_museum::fit::redress::RedressParams;
    use hakka_museum::fit::try_on::{AvatarSpec, TryOn};
    use hakka_museum::garment::decompose::decompose_with;
    use hakka_museum::garment::{CardiganStyle, generate_cardigan};
    use hakka_museum::job::Job;
    let shape = hakka_museum::body::BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let garment = generate_cardigan(&shape, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let model = MacroModel::load(&MacroModel::default_dir()).unwrap();
    let tried = TryOn::new(
        AvatarSpec::of_size(Sex::Female, Size::M),
        garment,
        RedressParams::default(),
    )
    .with_model(std::sync::Arc::new(model))
    // The skinning is under test here, on the dressing as placed: the drape's hanging sleeve
    // sits nearer the shoulder's pivot and rises less (the booth test poses a draped one).
    .with_drape(None)
    .run()
    .unwrap();
    let posable = tried.posable.as_ref().unwrap();
    let (avatar, cloth) = (&tried.avatar, &tried.dressed.mesh);
    // The right sleeve: of the two sleeve patches, the one nearer the right arm's joints.
    let d = decompose_with(cloth, false).unwrap();
    let elbow =
        posable.rig.skeleton.joints[hakka_museum::body::pose::joint("elbow_right").unwrap()];
    use hakka_museum::garment::decompose::PatchName;
    let sleeve_patch = [PatchName::SleeveLeft, PatchName::SleeveRight]
        .into_iter()
        .filter_map(|n| d.patch(n))
        .min_by(|a, b| {
            let c = |p: &hakka_museum::garment::decompose::Patch| {
                p.mesh.positions.iter().copied().sum::<Vec3>() / p.mesh.positions.len() as f32
            };
            c(a).distance(elbow).total_cmp(&c(b).distance(elbow))
        })
        .unwrap();
    let tree = hakka_museum::geom::kdtree::KdTree::new(&cloth.positions);
    let mut sleeve: Vec<usize> = sleeve_patch
        .mesh
        .positions
        .iter()
        .filter_map(|&p| tree.nearest(p, 1e-5).map(|(v, _)| v as usize))
        .collect();
    sleeve.sort_unstable();
    sleeve.dedup();
    assert!(
        sleeve.len() > cloth.positions.len() / 20,
        "{}",
        sleeve.len()
    );
    // The right arm's skin, at rest and posed.
    let arm_faces: Vec<[u32; 3]> = (0..avatar.triangles.len())
        .filter(|&f| posable.rig.parts[f] == BodyPart::ArmRight)
        .map(|f| avatar.triangles[f])
        .collect();
    let arm = |positions: Vec<Vec3>| {
        hakka_museum::geom::bvh::Bvh::new(&TriMesh::new(positions, arm_faces.clone()))
    };
    let wave = Pose::named("wave").unwrap();
    let rest_arm = arm(avatar.positions.clone());
    let posed_arm = arm(posable.rig.pose(
        &avatar.positions,
        &posable.rig.weights,
        &wave,
        Blend::DualQuaternion,
    ));
    let posed = posable.rig.pose(
        &cloth.positions,
        &posable.garment,
        &wave,
        Blend::DualQuaternion,
    );
    let mut change: Vec<f32> = sleeve
        .iter()
        .map(|&v| {
            let d0 = rest_arm.closest(cloth.positions[v]).unwrap().2;
            let d1 = posed_arm.closest(posed[v]).unwrap().2;
            (d1 - d0).abs()
        })
        .collect();
    change.sort_by(f32::total_cmp);
    let p95 = change[change.len() * 95 / 100];
    // And the sleeve did go up with the arm: its mean rose.
    let rise = sleeve
        .iter()
        .map(|&v| posed[v].y - cloth.positions[v].y)
        .sum::<f32>()
        / sleeve.len() as f32;
    println!(
        "{} right-sleeve vertices: rose {:.0} mm on average; 95 % within {:.1} mm of their distance to the arm at rest",
        sleeve.len(),
        rise * 1e3,
        p95 * 1e3
    );
    assert!(rise > 0.15, "{rise}");
    assert!(p95 < 0.02, "{p95}");
    // Lowering the arms presses the sleeves' undersides into the sides: skinning alone leaves
    // some of the cloth under the skin, the dressing's recovery rounds bring it all out again.
    let down = Pose::named("arms-down").unwrap();
    let body = TriMesh::new(
        posable.rig.pose(
            &avatar.positions,
            &posable.rig.weights,
            &down,
            Blend::DualQuaternion,
        ),
        avatar.triangles.clone(),
    );
    let mut posed = cloth.clone();
    posed.positions = posable.rig.pose(
        &cloth.positions,
        &posable.garment,
        &down,
        Blend::DualQuaternion,
    );
    let inside = |g: &TriMesh| {
        hakka_museum::geom::bvh::SignedBvh::new(&body)
            .distances(&g.positions)
            .iter()
            .filter(|&&d| d < 0.0)
            .count()
    };
    let skinned = inside(&posed);
    let (close_before, close_after) =
        hakka_museum::fit::recover::clear_of_skin(&body, &mut posed, &Default::default());
    println!(
        "arms down: {skinned} cloth vertices under the skin skinned, {} after clearing ({close_before} → {close_after} nearer than the offset)",
        inside(&posed)
    );
    assert!(skinned > 0, "the test would show nothing");
    assert_eq!(inside(&posed), 0);
    assert!(
        close_after < close_before / 10,
        "{close_before} → {close_after}"
    );
}
