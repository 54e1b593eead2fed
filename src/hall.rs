//! The hall's plan, shared by the museum app and its web build: a round building recalling a
//! Hakka tulou (土楼) — a rammed-earth ring wall with a timber gallery on red columns, open to
//! the sky — with a stone floor, and the exhibits on plinths in a ring facing its centre.
//! Sizes in metres, the floor at y = 0, +Y up.

use crate::geom::TriMesh;
use glam::{Quat, Vec2, Vec3};

/// Inner radius of the ring wall; visitors keep inside it.
pub const HALL_RADIUS: f32 = 13.0;
pub const WALL_HEIGHT: f32 = 7.0;
pub const WALL_SEGMENTS: usize = 48;
pub const COLUMN_RING: f32 = 10.5;
pub const COLUMNS: usize = 16;
pub const COLUMN_RADIUS: f32 = 0.16;
pub const COLUMN_HEIGHT: f32 = 3.2;
/// Plinth height and radius.
pub const PLINTH_HEIGHT: f32 = 0.35;
pub const PLINTH_RADIUS: f32 = 0.55;
/// Radius of the ring of plinths.
pub const EXHIBIT_RING: f32 = 6.0;
/// How close (centre to centre) a visitor may come to a column and to a plinth, and how far
/// inside the wall's inner face a visitor keeps.
pub const COLUMN_CLEARANCE: f32 = 0.45;
pub const PLINTH_CLEARANCE: f32 = 0.9;
pub const WALL_CLEARANCE: f32 = 0.6;
/// The stone floor's radius, and the courtyard ring's inner and outer radii and lift above it.
pub const FLOOR_RADIUS: f32 = HALL_RADIUS + 1.0;
pub const COURTYARD_INNER: f32 = 3.0;
pub const COURTYARD_OUTER: f32 = 3.4;
pub const COURTYARD_LIFT: f32 = 0.002;

/// The hall's colours (sRGB): floor, courtyard ring, earth wall, timber, plinth.
pub const FLOOR_SRGB: [f32; 3] = [0.55, 0.52, 0.47];
pub const COURTYARD_SRGB: [f32; 3] = [0.40, 0.37, 0.34];
pub const EARTH_SRGB: [f32; 3] = [0.66, 0.50, 0.34];
pub const TIMBER_SRGB: [f32; 3] = [0.45, 0.12, 0.08];
pub const PLINTH_SRGB: [f32; 3] = [0.36, 0.2, 0.13];

/// Where the gallery's columns stand (x, z).
pub fn column_centres() -> impl Iterator<Item = Vec2> {
    (0..COLUMNS).map(|i| {
        let a = std::f32::consts::TAU * (i as f32 + 0.5) / COLUMNS as f32;
        Vec2::new(COLUMN_RING * a.sin(), COLUMN_RING * a.cos())
    })
}

/// Where the scanner's turntable stands (on the floor).
pub const TURNTABLE_AT: Vec3 = Vec3::new(3.3, 0.0, 0.0);
/// How near a walking visitor comes to the turntable's centre.
pub const TURNTABLE_CLEARANCE: f32 = 0.7;
/// The try-on booths stand on a ring of this radius round the hall's centre.
pub const BOOTH_RING: f32 = 1.4;
/// How near a walking visitor comes to a booth's centre (its platform and avatar).
pub const BOOTH_CLEARANCE: f32 = 0.85;

/// Where booth `i` of `n` stands (on the floor), the first in front of the hall's centre.
pub fn booth_at(i: usize, n: usize) -> Vec3 {
    let a = std::f32::consts::TAU * i as f32 / n.max(1) as f32 + std::f32::consts::FRAC_PI_2;
    Vec3::new(BOOTH_RING * a.cos(), 0.0, BOOTH_RING * a.sin())
}

/// Where exhibit `slot` of `count` stands (on the floor) and its turn about +Y: a body facing
/// +Z turned to face the hall's centre.
pub fn exhibit_place(slot: usize, count: usize) -> (Vec3, f32) {
    let a = std::f32::consts::TAU * slot as f32 / count.max(1) as f32;
    (
        Vec3::new(EXHIBIT_RING * a.sin(), 0.0, EXHIBIT_RING * a.cos()),
        a + std::f32::consts::PI,
    )
}

/// A box of the building: its size, its centre and its turn about +Y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    pub size: Vec3,
    pub centre: Vec3,
    pub yaw: f32,
}

/// The ring wall's blocks, each turned to face the centre.
pub fn wall_blocks() -> impl Iterator<Item = Block> {
    let tau = std::f32::consts::TAU;
    let r = HALL_RADIUS + 0.5;
    let len = tau * r / WALL_SEGMENTS as f32 + 0.05;
    (0..WALL_SEGMENTS).map(move |i| {
        let a = tau * i as f32 / WALL_SEGMENTS as f32;
        Block {
            size: Vec3::new(len, WALL_HEIGHT, 1.0),
            centre: Vec3::new(r * a.sin(), WALL_HEIGHT * 0.5, r * a.cos()),
            yaw: a,
        }
    })
}

/// The timber gallery's blocks: a beam on the columns and a gallery board out to the wall in
/// each bay.
pub fn gallery_blocks() -> impl Iterator<Item = Block> {
    let tau = std::f32::consts::TAU;
    let len = tau * COLUMN_RING / COLUMNS as f32 + 0.1;
    let mid = 0.5 * (COLUMN_RING + HALL_RADIUS);
    (0..COLUMNS).flat_map(move |i| {
        let a = tau * i as f32 / COLUMNS as f32;
        [
            Block {
                size: Vec3::new(len, 0.35, 0.4),
                centre: Vec3::new(COLUMN_RING * a.sin(), 3.3, COLUMN_RING * a.cos()),
                yaw: a,
            },
            Block {
                size: Vec3::new(len, 0.12, HALL_RADIUS - COLUMN_RING + 0.6),
                centre: Vec3::new(mid * a.sin(), 3.45, mid * a.cos()),
                yaw: a,
            },
        ]
    })
}

/// A colour from sRGB to linear (as glTF's base colours are).
pub fn linear_rgba(srgb: [f32; 3]) -> [f32; 4] {
    let f = |c: f32| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(srgb[0]), f(srgb[1]), f(srgb[2]), 1.0]
}

/// The hall's fabric as meshes, each with its linear colour: the floor, the courtyard ring, the
/// wall, the columns, beams and gallery, and a plinth at each of `exhibits` places. What the web
/// build draws; the app builds the same plan from Bevy's shapes.
pub fn hall_meshes(exhibits: usize) -> Vec<(&'static str, TriMesh, [f32; 4])> {
    let floor = disc(FLOOR_RADIUS, 96);
    let courtyard = annulus(COURTYARD_INNER, COURTYARD_OUTER, 96, COURTYARD_LIFT);
    let solid = |pieces: &mut dyn Iterator<Item = TriMesh>| {
        let mut m = TriMesh::default();
        for p in pieces {
            m.append(&p);
        }
        m
    };
    let block = |b: Block| placed(cuboid(b.size), b.centre, b.yaw);
    let wall = solid(&mut wall_blocks().map(block));
    let column = crate::geom::primitives::cylinder(COLUMN_RADIUS, COLUMN_HEIGHT, 20, 1);
    let timber = solid(
        &mut column_centres()
            .map(|c| placed(column.clone(), Vec3::new(c.x, 0.0, c.y), 0.0))
            .chain(gallery_blocks().map(block)),
    );
    let plinth = crate::geom::primitives::cylinder(PLINTH_RADIUS, PLINTH_HEIGHT, 40, 1);
    let plinths = solid(
        &mut (0..exhibits).map(|slot| placed(plinth.clone(), exhibit_place(slot, exhibits).0, 0.0)),
    );
    let mut out = vec![
        ("floor", floor, linear_rgba(FLOOR_SRGB)),
        ("courtyard", courtyard, linear_rgba(COURTYARD_SRGB)),
        ("wall", wall, linear_rgba(EARTH_SRGB)),
        ("timber", timber, linear_rgba(TIMBER_SRGB)),
    ];
    if exhibits > 0 {
        out.push(("plinths", plinths, linear_rgba(PLINTH_SRGB)));
    }
    out
}

/// An axis-aligned box of `size` centred on the origin, wound outwards, each face its own
/// four corners (so it shades flat).
pub fn cuboid(size: Vec3) -> TriMesh {
    let h = size * 0.5;
    let mut p = Vec::with_capacity(24);
    let mut t = Vec::with_capacity(12);
    // Each face: its normal axis and sign, and two tangent axes (u × v = normal).
    for (n, u, v) in [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ] {
        let base = p.len() as u32;
        for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            p.push((n + u * su + v * sv) * h);
        }
        t.push([base, base + 1, base + 2]);
        t.push([base, base + 2, base + 3]);
    }
    TriMesh::new(p, t)
}

/// `mesh` turned by `yaw` about +Y, then moved to `at`.
fn placed(mut mesh: TriMesh, at: Vec3, yaw: f32) -> TriMesh {
    let q = Quat::from_rotation_y(yaw);
    for p in &mut mesh.positions {
        *p = q * *p + at;
    }
    mesh
}

/// A flat disc on the floor (y = 0), facing up.
fn disc(radius: f32, sides: usize) -> TriMesh {
    let mut p = vec![Vec3::ZERO];
    let mut t = Vec::with_capacity(sides);
    for s in 0..sides {
        let a = std::f32::consts::TAU * s as f32 / sides as f32;
        p.push(Vec3::new(radius * a.sin(), 0.0, radius * a.cos()));
        t.push([0, 1 + s as u32, 1 + ((s + 1) % sides) as u32]);
    }
    TriMesh::new(p, t)
}

/// A flat ring at height `y`, facing up.
fn annulus(inner: f32, outer: f32, sides: usize, y: f32) -> TriMesh {
    let mut p = Vec::with_capacity(2 * sides);
    let mut t = Vec::with_capacity(2 * sides);
    for s in 0..sides {
        let a = std::f32::consts::TAU * s as f32 / sides as f32;
        let d = Vec3::new(a.sin(), 0.0, a.cos());
        p.push(d * inner + Vec3::Y * y);
        p.push(d * outer + Vec3::Y * y);
    }
    for s in 0..sides as u32 {
        let n = sides as u32;
        let (i0, o0, i1, o1) = (2 * s, 2 * s + 1, 2 * ((s + 1) % n), 2 * ((s + 1) % n) + 1);
        t.push([i0, o0, o1]);
        t.push([i0, o1, i1]);
    }
    TriMesh::new(p, t)
}

/// A rectangle on the screen (pixels): its top-left corner and its size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenRect {
    pub min: Vec2,
    pub size: Vec2,
}

impl ScreenRect {
    pub fn new(min: Vec2, size: Vec2) -> ScreenRect {
        ScreenRect { min, size }
    }

    /// Whether the two share any area, with `gap` pixels kept between them.
    pub fn overlaps(&self, o: &ScreenRect, gap: f32) -> bool {
        let (a1, b1) = (self.min, o.min);
        let (a2, b2) = (a1 + self.size, b1 + o.size);
        a1.x < b2.x + gap && b1.x < a2.x + gap && a1.y < b2.y + gap && b1.y < a2.y + gap
    }

    fn inside(&self, screen: Vec2) -> bool {
        self.min.x >= 0.0
            && self.min.y >= 0.0
            && self.min.x + self.size.x <= screen.x
            && self.min.y + self.size.y <= screen.y
    }
}

/// Pixels kept between two labels, and between a label and a panel.
pub const LABEL_GAP: f32 = 4.0;

/// Where the exhibits' cards go on a `screen` of that size, none over another or over a panel
/// (`blocked`): each wanted card (the point it labels and its size) in the order given (the
/// nearest exhibit first), at its place centred above the point, else moved up or down by
/// whole cards, or left or right by half a card, whichever is nearest free; a card with no free
/// place nearby is left out (its exhibit is far, or behind others, and gets its card as the
/// visitor comes closer). Returns each card's top-left corner, or `None`.
pub fn place_labels(
    wanted: &[(Vec2, Vec2)],
    blocked: &[ScreenRect],
    screen: Vec2,
) -> Vec<Option<Vec2>> {
    let mut placed: Vec<ScreenRect> = Vec::new();
    let mut out = Vec::with_capacity(wanted.len());
    for &(point, size) in wanted {
        let home = point - Vec2::new(size.x / 2.0, size.y + 8.0);
        let step = size + Vec2::splat(LABEL_GAP);
        let mut moves: Vec<Vec2> = Vec::new();
        for dy in -3i32..=2 {
            for dx in -2i32..=2 {
                moves.push(Vec2::new(dx as f32 * step.x / 2.0, dy as f32 * step.y));
            }
        }
        moves.sort_by(|a, b| a.length_squared().total_cmp(&b.length_squared()));
        let free = moves
            .into_iter()
            .map(|m| ScreenRect::new(home + m, size))
            .find(|r| {
                r.inside(screen)
                    && !placed
                        .iter()
                        .chain(blocked)
                        .any(|o| r.overlaps(o, LABEL_GAP))
            });
        out.push(free.map(|r| r.min));
        placed.extend(free);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cards crowded on one spot end up apart and off the panels, each as near its own exhibit
    /// as a free place allows; a card alone stays centred above its point; one with nowhere
    /// free is left out.
    #[test]
    fn labels_are_placed_apart_and_off_the_panels() {
        let screen = Vec2::new(1280.0, 720.0);
        let size = Vec2::new(180.0, 52.0);
        let alone = place_labels(&[(Vec2::new(640.0, 400.0), size)], &[], screen);
        assert_eq!(alone, vec![Some(Vec2::new(550.0, 340.0))]);
        // Five exhibits seen almost behind one another, and a panel top left.
        let panel = ScreenRect::new(Vec2::new(0.0, 0.0), Vec2::new(400.0, 300.0));
        let wanted: Vec<(Vec2, Vec2)> = (0..5)
            .map(|i| (Vec2::new(380.0 + 10.0 * i as f32, 320.0), size))
            .collect();
        let at = place_labels(&wanted, &[panel], screen);
        let rects: Vec<ScreenRect> = at
            .iter()
            .flatten()
            .map(|&m| ScreenRect::new(m, size))
            .collect();
        assert!(rects.len() >= 4, "{at:?}");
        for (i, a) in rects.iter().enumerate() {
            assert!(!a.overlaps(&panel, 0.0), "card {i} on the panel: {a:?}");
            assert!(a.inside(screen));
            for b in &rects[i + 1..] {
                assert!(!a.overlaps(b, 0.0), "{a:?} over {b:?}");
            }
        }
        // The first (nearest) would lie on the panel's corner: it moves down one card, the
        // nearest free place (half a card sideways still touches the panel).
        assert_eq!(at[0], Some(Vec2::new(290.0, 316.0)));
        // A screen full of panel: nothing is placed.
        let all = ScreenRect::new(Vec2::ZERO, screen);
        assert_eq!(place_labels(&wanted, &[all], screen), vec![None; 5]);
    }

    #[test]
    fn the_hall_is_closed_where_it_is_solid_and_faces_up_where_it_is_floor() {
        // A box: each face looks out along its axis, and the volume is its sides' product (the
        // corners are split per face, so it shades flat: closed as a shape, not as a mesh).
        let b = cuboid(Vec3::new(2.0, 3.0, 0.5));
        assert!(
            (b.signed_volume() - 3.0).abs() < 1e-5,
            "{}",
            b.signed_volume()
        );
        for f in 0..b.triangles.len() {
            let [p, q, r] = b.corners(f);
            let n = (q - p).cross(r - p).normalize();
            let c = (p + q + r) / 3.0;
            assert!(n.dot(c) > 0.0 && n.abs().max_element() > 0.999, "face {f}");
        }
        let parts = hall_meshes(6);
        let names: Vec<&str> = parts.iter().map(|p| p.0).collect();
        assert_eq!(names, ["floor", "courtyard", "wall", "timber", "plinths"]);
        for (name, mesh, _) in &parts[..2] {
            // Every face looks up.
            for f in 0..mesh.triangles.len() {
                let [a, b, c] = mesh.corners(f);
                assert!((b - a).cross(c - a).y > 0.0, "{name} face {f}");
            }
        }
        // The solids' volumes, piece by piece: closed and wound outwards.
        let tau = std::f64::consts::TAU;
        let prism = |r: f32, h: f32, sides: f64| {
            0.5 * sides * (r as f64).powi(2) * (tau / sides).sin() * h as f64
        };
        let seg = tau as f32 * (HALL_RADIUS + 0.5) / WALL_SEGMENTS as f32 + 0.05;
        let wall = WALL_SEGMENTS as f64 * (seg * WALL_HEIGHT) as f64;
        let beam = tau as f32 * COLUMN_RING / COLUMNS as f32 + 0.1;
        let timber = COLUMNS as f64
            * (prism(COLUMN_RADIUS, COLUMN_HEIGHT, 20.0)
                + (beam * 0.35 * 0.4) as f64
                + (beam * 0.12 * (HALL_RADIUS - COLUMN_RING + 0.6)) as f64);
        let plinths = 6.0 * prism(PLINTH_RADIUS, PLINTH_HEIGHT, 40.0);
        for (k, want) in [(2, wall), (3, timber), (4, plinths)] {
            let v = parts[k].1.signed_volume();
            assert!(
                (v / want - 1.0).abs() < 1e-3,
                "{}: {v} vs {want}",
                parts[k].0
            );
        }
        let floor = &parts[0].1;
        let area = floor.area();
        let circle = std::f64::consts::PI * (HALL_RADIUS as f64 + 1.0).powi(2);
        assert!((area / circle - 1.0).abs() < 0.01, "{area} vs {circle}");
        // The exhibits stand on the plinth ring, facing the centre.
        for slot in 0..6 {
            let (at, yaw) = exhibit_place(slot, 6);
            assert!((Vec2::new(at.x, at.z).length() - EXHIBIT_RING).abs() < 1e-4);
            let facing = Quat::from_rotation_y(yaw) * Vec3::Z;
            assert!(facing.dot(-at.normalize()) > 0.999, "slot {slot}");
        }
        // The wall stands outside the columns, the columns outside the plinths.
        let wall_min = parts[2]
            .1
            .positions
            .iter()
            .map(|p| Vec2::new(p.x, p.z).length())
            .fold(f32::MAX, f32::min);
        assert!(wall_min > HALL_RADIUS - 0.05, "{wall_min}");
        const { assert!(COLUMN_RING - COLUMN_CLEARANCE > EXHIBIT_RING + PLINTH_RADIUS) };
    }
}
