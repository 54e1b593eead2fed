use super::*;

#[test]
fn a_dual_quaternion_moves_a_point_as_its_motion_does() {
    let m = Motion {
        rotation: Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 1.1),
        translation: Vec3::new(0.3, -0.2, 0.7),
    };
    let dq = DualQuat::from_motion(&m);
    for p in [Vec3::ZERO, Vec3::X, Vec3::new(-0.4, 0.9, 0.25)] {
        assert!(dq.apply(p).distance(m.apply(p)) < 1e-5);
    }
    let back = dq.to_motion();
    assert!(back.translation.distance(m.translation) < 1e-5);
    assert!(back.rotation.dot(m.rotation).abs() > 1.0 - 1e-6);
}

#[test]
fn qlerp_halfway_is_slerp_and_takes_the_short_way() {
    let p = Quat::from_axis_angle(Vec3::Y, 0.2);
    let q = Quat::from_axis_angle(Vec3::Y, 1.4);
    let h = qlerp(p, q, 0.5);
    assert!(h.dot(p.slerp(q, 0.5)).abs() > 1.0 - 1e-6);
    // −q is the same rotation: the blend still lands halfway between, not the long way round.
    let h2 = qlerp(p, -q, 0.5);
    assert!(h2.dot(h).abs() > 1.0 - 1e-6);
    // Elsewhere it is close to slerp: for a 1.2 rad arc, within 0.02 rad.
    for k in 0..=10 {
        let t = k as f32 / 10.0;
        let a = qlerp(p, q, t).angle_between(p.slerp(q, t));
        assert!(a < 0.02, "{t}: {a}");
    }
}

#[test]
fn a_child_joint_follows_its_parent_and_keeps_its_bone_length() {
    let skeleton = Skeleton {
        joints: std::array::from_fn(|j| Vec3::new(0.0, j as f32 * 0.1, 0.0)),
    };
    let pose = Pose::rest()
        .with("waist", Vec3::Z, 90.0)
        .with("shoulder_left", Vec3::X, 30.0);
    let m = pose.motions(&skeleton);
    // The waist turns 90° about its own place, so the shoulder joint above it (1 dm up) goes
    // to −x of the waist; the shoulder's own turn leaves its own place where the waist put it.
    let (waist, shoulder) = (skeleton.joints[1], skeleton.joints[3]);
    assert!(m[1].apply(waist).distance(waist) < 1e-6);
    let expect = waist + Vec3::new(-(shoulder.y - waist.y), 0.0, 0.0);
    assert!(m[3].apply(shoulder).distance(expect) < 1e-5);
    let elbow = skeleton.joints[4];
    assert!(
        (m[3].apply(elbow).distance(m[3].apply(shoulder)) - elbow.distance(shoulder)).abs() < 1e-6
    );
}

/// A tube of radius `r` along x, from −`half` to `half`, and two bones meeting at the origin:
/// bone 0 still, bone 1 moved by `m`, the weight passing from one to the other linearly
/// over x ∈ [−`band`, `band`].
fn two_bone_tube(r: f32, half: f32, band: f32) -> (Vec<Vec3>, SkinWeights) {
    let mut pos = Vec::new();
    let mut w = SkinWeights::default();
    for i in 0..=40 {
        let x = -half + 2.0 * half * i as f32 / 40.0;
        for k in 0..24 {
            let a = std::f32::consts::TAU * k as f32 / 24.0;
            pos.push(Vec3::new(x, r * a.cos(), r * a.sin()));
            let t = ((x + band) / (2.0 * band)).clamp(0.0, 1.0);
            w.joints.push([3, 4, 0, 0]);
            w.weights.push([1.0 - t, t, 0.0, 0.0]);
        }
    }
    (pos, w)
}

fn motions_with(m: Motion) -> [Motion; JOINT_COUNT] {
    let mut all = [Motion::IDENTITY; JOINT_COUNT];
    all[4] = m;
    all
}

/// The candy wrapper: twisting the far half of a tube by θ about its axis, the linear blend
/// shrinks the ring where the weights are half and half to r |cos θ/2| (the mean of two
/// points θ apart on the circle); dual quaternions and QLERP turn it by θ/2 and keep r.
#[test]
fn a_twist_shrinks_the_tube_under_linear_blending_only() {
    let (r, theta) = (0.05f32, 120f32.to_radians());
    let (pos, w) = two_bone_tube(r, 0.2, 0.05);
    let motions = motions_with(Motion::about(Vec3::ZERO, Quat::from_rotation_x(theta)));
    let middle: Vec<usize> = (0..pos.len()).filter(|&i| pos[i].x.abs() < 1e-6).collect();
    assert_eq!(middle.len(), 24);
    for blend in Blend::ALL {
        let out = skin(&pos, &w, &motions, blend);
        for &i in &middle {
            let radius = Vec3::new(0.0, out[i].y, out[i].z).length();
            let want = if blend == Blend::Linear {
                r * (theta / 2.0).cos()
            } else {
                r
            };
            assert!(
                (radius - want).abs() < 1e-4 * r.max(want),
                "{blend:?}: {radius} vs {want}"
            );
            assert!(out[i].x.abs() < 1e-6);
        }
        // Where one bone holds the vertex, every blend moves it rigidly with that bone.
        for (i, p) in pos.iter().enumerate() {
            if p.x > 0.051 {
                assert!(out[i].distance(motions[4].apply(*p)) < 1e-5);
            } else if p.x < -0.051 {
                assert!(out[i].distance(*p) < 1e-6);
            }
        }
    }
}

/// Weights for fewer vertices than the mesh has: the rest follow the root, none is lost.
#[test]
fn vertices_without_weights_follow_the_root() {
    let (pos, mut w) = two_bone_tube(0.05, 0.2, 0.05);
    w.joints.truncate(10);
    w.weights.truncate(10);
    let mut motions = motions_with(Motion::about(Vec3::ZERO, Quat::from_rotation_x(1.0)));
    motions[0] = Motion {
        rotation: Quat::IDENTITY,
        translation: Vec3::new(0.0, 0.5, 0.0),
    };
    for blend in Blend::ALL {
        let out = skin(&pos, &w, &motions, blend);
        assert_eq!(out.len(), pos.len());
        assert!(
            out[10..]
                .iter()
                .zip(&pos[10..])
                .all(|(a, b)| a.distance(*b + Vec3::new(0.0, 0.5, 0.0)) < 1e-6)
        );
    }
}

/// A bent elbow: the far half turned 90° about the joint (z through the origin). Linear
/// blending pulls the half-and-half ring in to cos 45° of its distance from the joint's axis;
/// dual quaternions and QLERP turn it 45° and keep it.
#[test]
fn a_bend_dents_the_joint_under_linear_blending_only() {
    let (pos, w) = two_bone_tube(0.05, 0.2, 0.05);
    let motions = motions_with(Motion::about(
        Vec3::ZERO,
        Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
    ));
    for blend in Blend::ALL {
        let out = skin(&pos, &w, &motions, blend);
        for i in (0..pos.len()).filter(|&i| pos[i].x.abs() < 1e-6) {
            let (before, after) = (pos[i].truncate().length(), out[i].truncate().length());
            let want = if blend == Blend::Linear {
                before * std::f32::consts::FRAC_1_SQRT_2
            } else {
                before
            };
            assert!((after - want).abs() < 1e-5, "{blend:?}: {after} vs {want}");
            assert!((out[i].z - pos[i].z).abs() < 1e-6);
        }
    }
}
