//! A real body (a MakeHuman mesh) made to a visitor's size: stretched to their stature about its
//! feet, then widened or narrowed level by level about the torso's axis so that its chest, waist
//! and hip girths — measured as a tape takes them, by `body::measure` — are the visitor's. The
//! scale runs piecewise linearly between the three levels, easing back to 1 at the knees and the
//! neck, so the face, hands and feet keep their size. A few passes take the girths to the
//! millimetre (the tape girth of a scaled loop scales with it; the levels move a little).

use super::measure::{MeasureError, measure_body};
use crate::body::measure::{Landmark, Measure};
use crate::geom::mesh::TriMesh;

/// What the visitor gave (m); `None` keeps the body's own.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Targets {
    pub stature: Option<f64>,
    pub chest: Option<f64>,
    pub waist: Option<f64>,
    pub hip: Option<f64>,
}

/// `body` resized to `targets`.
pub fn resize_body(body: &TriMesh, targets: &Targets) -> Result<TriMesh, MeasureError> {
    let mut m = body.clone();
    if let Some(s) = targets.stature {
        let f = measure_body(&m)?.frame;
        let k = (s / f.stature as f64) as f32;
        for p in m.positions.iter_mut() {
            p.y = f.floor_y + (p.y - f.floor_y) * k;
        }
    }
    for _ in 0..5 {
        let meas = measure_body(&m)?;
        let level = |k: Landmark| meas.landmarks.get(&k).map(|l| l.position[1]);
        let ratio = |want: Option<f64>, key: Measure| -> f32 {
            match (want, meas.measurements.get(&key)) {
                (Some(w), Some(&have)) if have > 0.0 => (w / have) as f32,
                _ => 1.0,
            }
        };
        let (Some(hip_y), Some(waist_y), Some(chest_y)) = (
            level(Landmark::Hip),
            level(Landmark::Waist),
            level(Landmark::Chest),
        ) else {
            return Ok(m);
        };
        let knee_y =
            level(Landmark::KneeLeft).unwrap_or(meas.frame.floor_y + 0.28 * meas.frame.stature);
        let neck_y = meas.frame.neck_y;
        let (rh, rw, rc) = (
            ratio(targets.hip, Measure::HipGirth),
            ratio(targets.waist, Measure::WaistGirth),
            ratio(targets.chest, Measure::ChestGirth),
        );
        if [rh, rw, rc].iter().all(|r| (r - 1.0).abs() < 5e-4) {
            break;
        }
        // (height, scale) knots, bottom to top.
        let knots = [
            (knee_y, 1.0),
            (hip_y, rh),
            (waist_y, rw),
            (chest_y, rc),
            (neck_y, 1.0),
        ];
        let scale_at = |y: f32| -> f32 {
            if y <= knots[0].0 {
                return 1.0;
            }
            for w in knots.windows(2) {
                let ((y0, s0), (y1, s1)) = (w[0], w[1]);
                if y <= y1 {
                    let t = ((y - y0) / (y1 - y0).max(1e-6)).clamp(0.0, 1.0);
                    return s0 + t * (s1 - s0);
                }
            }
            1.0
        };
        let (ax, az) = (meas.frame.axis[0] as f32, meas.frame.axis[1] as f32);
        for p in m.positions.iter_mut() {
            let s = scale_at(p.y);
            p.x = ax + (p.x - ax) * s;
            p.z = az + (p.z - az) * s;
        }
    }
    m.normals = None;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{BodyParams, Sex, Size, generate_body};

    /// The S mannequin made to L's measurements measures as L, within 5 mm.
    #[test]
    fn a_body_takes_the_girths_it_is_given() {
        let s = generate_body(BodyParams::size(Sex::Female, Size::S))
            .unwrap()
            .mesh;
        let l = BodyParams::size(Sex::Female, Size::L);
        let t = Targets {
            stature: Some(l.stature as f64),
            chest: Some(l.chest_girth as f64),
            waist: Some(l.waist_girth as f64),
            hip: Some(l.hip_girth as f64),
        };
        let r = resize_body(&s, &t).unwrap();
        let m = measure_body(&r).unwrap().measurements;
        for (key, want) in [
            (Measure::Stature, l.stature),
            (Measure::ChestGirth, l.chest_girth),
            (Measure::WaistGirth, l.waist_girth),
            (Measure::HipGirth, l.hip_girth),
        ] {
            let got = m[&key];
            println!("{key}: {got:.4} for {want:.4}");
            assert!((got - want as f64).abs() < 0.005, "{key}: {got} vs {want}");
        }
    }
}
