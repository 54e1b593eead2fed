//! Implicit-surface building blocks (negative inside): round cones, ellipsoids, superelliptic
//! lofts, smooth union, and the monotone spline that drives lofts. Used to model mannequins and
//! the loose shells of garments, then polygonised by `marching`.

use glam::{Vec2, Vec3};

/// Polynomial smooth minimum: equals `min(a, b)` once `|a - b| >= k`; never above `min(a, b)`,
/// and `smin(a - e, b - e) = smin(a, b) - e`, so inflating both parts inflates the blend.
pub fn smin(a: f32, b: f32, k: f32) -> f32 {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// A cone with spherical ends of radii `ra` at `a` and `rb` at `b` (exact distance; Quílez's
/// round cone).
#[derive(Clone, Copy, Debug)]
pub struct RoundCone {
    pub a: Vec3,
    pub b: Vec3,
    pub ra: f32,
    pub rb: f32,
}

impl RoundCone {
    /// A cone of no length or radius at the origin (a placeholder to fill in).
    pub const NONE: RoundCone = RoundCone {
        a: Vec3::ZERO,
        b: Vec3::ZERO,
        ra: 0.0,
        rb: 0.0,
    };

    pub fn distance(&self, p: Vec3) -> f32 {
        let ba = self.b - self.a;
        let l2 = ba.length_squared();
        let rr = self.ra - self.rb;
        let a2 = l2 - rr * rr;
        let il2 = 1.0 / l2;
        let pa = p - self.a;
        let y = pa.dot(ba);
        let z = y - l2;
        let x2 = (pa * l2 - ba * y).length_squared();
        let y2 = y * y * l2;
        let z2 = z * z * l2;
        let k = rr.signum() * rr * rr * x2;
        if z.signum() * a2 * z2 > k {
            return (x2 + z2).sqrt() * il2 - self.rb;
        }
        if y.signum() * a2 * y2 < k {
            return (x2 + y2).sqrt() * il2 - self.ra;
        }
        ((x2 * a2 * il2).sqrt() + y * rr) * il2 - self.ra
    }
    /// Position along the axis, 0 at `a`, 1 at `b` (unclamped).
    pub fn along(&self, p: Vec3) -> f32 {
        let ba = self.b - self.a;
        (p - self.a).dot(ba) / ba.length_squared()
    }
}

/// An ellipsoid with centre and semi-axes (a bound-correct approximation of the distance).
#[derive(Clone, Copy, Debug)]
pub struct Ellipsoid {
    pub centre: Vec3,
    pub radii: Vec3,
}

impl Ellipsoid {
    pub fn distance(&self, p: Vec3) -> f32 {
        let q = p - self.centre;
        let k0 = (q / self.radii).length();
        let k1 = (q / (self.radii * self.radii)).length();
        if k1 == 0.0 {
            -self.radii.min_element()
        } else {
            k0 * (k0 - 1.0) / k1
        }
    }
}

/// A monotone cubic (Fritsch–Carlson) through knots `(x, y)`, sorted by x; constant outside.
#[derive(Clone, Debug)]
pub struct Pchip {
    xs: Vec<f32>,
    ys: Vec<f32>,
    ms: Vec<f32>,
}

impl Pchip {
    pub fn new(knots: &[(f32, f32)]) -> Pchip {
        let xs: Vec<f32> = knots.iter().map(|k| k.0).collect();
        let ys: Vec<f32> = knots.iter().map(|k| k.1).collect();
        let n = xs.len();
        let d: Vec<f32> = (0..n.saturating_sub(1))
            .map(|i| (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]))
            .collect();
        let mut ms = vec![0.0; n];
        for i in 1..n.saturating_sub(1) {
            if d[i - 1] * d[i] > 0.0 {
                let (h0, h1) = (xs[i] - xs[i - 1], xs[i + 1] - xs[i]);
                let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                ms[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
            }
        }
        Pchip { xs, ys, ms }
    }

    pub fn eval(&self, x: f32) -> f32 {
        let n = self.xs.len();
        if x <= self.xs[0] {
            return self.ys[0];
        }
        if x >= self.xs[n - 1] {
            return self.ys[n - 1];
        }
        let i = self
            .xs
            .partition_point(|&k| k <= x)
            .saturating_sub(1)
            .min(n - 2);
        let h = self.xs[i + 1] - self.xs[i];
        let t = (x - self.xs[i]) / h;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * self.ys[i]
            + (t3 - 2.0 * t2 + t) * h * self.ms[i]
            + (-2.0 * t3 + 3.0 * t2) * self.ys[i + 1]
            + (t3 - t2) * h * self.ms[i + 1]
    }
}

/// Horizontal superelliptic sections |x/a|^n + |z/b|^n = 1 stacked along Y between `y0` and
/// `y1`, centred at (0, y, zc(y)): the zero set at height y is exactly that section, so a loft's
/// girth at a level is known in closed form (`superellipse_perimeter`).
#[derive(Clone, Debug)]
pub struct Loft {
    pub half_width: Pchip,
    pub half_depth: Pchip,
    pub centre_z: Pchip,
    pub exponent: f32,
    pub y0: f32,
    pub y1: f32,
}

impl Loft {
    pub fn section(&self, y: f32) -> (f32, f32, f32) {
        (
            self.half_width.eval(y),
            self.half_depth.eval(y),
            self.centre_z.eval(y),
        )
    }
    pub fn distance(&self, p: Vec3) -> f32 {
        let y = p.y.clamp(self.y0, self.y1);
        let (a, b, zc) = self.section(y);
        let n = self.exponent;
        let q = Vec2::new((p.x / a).abs(), ((p.z - zc) / b).abs());
        let norm = (q.x.powf(n) + q.y.powf(n)).powf(1.0 / n);
        let side = (norm - 1.0) * a.min(b);
        let cap = (self.y0 - p.y).max(p.y - self.y1);
        side.max(cap)
    }
}

/// Perimeter of |x/a|^n + |z/b|^n = 1, by summing 2048 chords of a quarter (relative error
/// under 1e-7 for the shapes of a body).
pub fn superellipse_perimeter(a: f64, b: f64, n: f64) -> f64 {
    let steps = 2048;
    let pt = |t: f64| {
        let (c, s) = (t.cos(), t.sin());
        glam::DVec2::new(a * c.abs().powf(2.0 / n), b * s.abs().powf(2.0 / n))
    };
    let mut sum = 0.0;
    let mut prev = pt(0.0);
    for i in 1..=steps {
        let q = pt(std::f64::consts::FRAC_PI_2 * i as f64 / steps as f64);
        sum += (q - prev).length();
        prev = q;
    }
    4.0 * sum
}

/// Where `f` changes sign on the segment from `a` (`f < 0`) to `b` (`f >= 0`): the parameter
/// t in [0, 1] after 24 halvings (about 6e-8 of the segment), clamped to [0.02, 0.98] so a new
/// vertex never lands on an end.
pub fn bisect_crossing(f: impl Fn(Vec3) -> f32, a: Vec3, b: Vec3) -> f32 {
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for _ in 0..24 {
        let mid = 0.5 * (lo + hi);
        if f(a.lerp(b, mid)) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    (0.5 * (lo + hi)).clamp(0.02, 0.98)
}

/// Central-difference gradient of `f` at `p` with step `h`.
pub fn gradient(f: &impl Fn(Vec3) -> f32, p: Vec3, h: f32) -> Vec3 {
    Vec3::new(
        f(p + Vec3::X * h) - f(p - Vec3::X * h),
        f(p + Vec3::Y * h) - f(p - Vec3::Y * h),
        f(p + Vec3::Z * h) - f(p - Vec3::Z * h),
    ) / (2.0 * h)
}

/// Newton steps from `p` onto the zero set of `f`.
pub fn project_to_surface(f: &impl Fn(Vec3) -> f32, mut p: Vec3, steps: usize) -> Vec3 {
    for _ in 0..steps {
        let v = f(p);
        let g = gradient(f, p, 1e-4);
        let g2 = g.length_squared();
        if g2 < 1e-12 || v.abs() < 1e-7 {
            break;
        }
        let step = g * (v / g2);
        // Never jump more than 5 mm in one step (a kink in the field).
        p -= step.clamp_length_max(0.005);
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_perimeter_matches_ramanujan() {
        let (a, b) = (0.16f64, 0.12f64);
        let h = ((a - b) / (a + b)).powi(2);
        let ram =
            std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!((superellipse_perimeter(a, b, 2.0) - ram).abs() / ram < 1e-7);
    }

    #[test]
    fn round_cone_distance_at_known_points() {
        let c = RoundCone {
            a: Vec3::ZERO,
            b: Vec3::Y,
            ra: 0.2,
            rb: 0.1,
        };
        assert!((c.distance(Vec3::new(0.0, -0.5, 0.0)) - 0.3).abs() < 1e-6);
        assert!((c.distance(Vec3::new(0.0, 1.5, 0.0)) - 0.4).abs() < 1e-6);
        assert!(c.distance(Vec3::new(0.0, 0.5, 0.0)) < 0.0);
    }

    #[test]
    fn pchip_is_monotone_between_knots() {
        let s = Pchip::new(&[(0.0, 0.0), (1.0, 1.0), (2.0, 1.0), (3.0, 5.0)]);
        let mut prev = s.eval(0.0);
        for i in 1..=300 {
            let v = s.eval(i as f32 * 0.01);
            assert!(v >= prev - 1e-6);
            prev = v;
        }
        assert!((s.eval(1.5) - 1.0).abs() < 1e-6);
    }
}
