//! A mutation fuzzer for every reader of outside data, in process: seeds (real files, kept
//! small) mutated by byte flips, inserted and deleted runs, copied spans, splices of two seeds
//! and "interesting" values (0, 0xFF, lengths near a power of two), each input read under
//! `catch_unwind`. A reader may refuse an input with an error; a panic is a bug, and the input
//! is kept in `tests/data/fuzz/<reader>/` so the replay test reads it for ever after.
//! Shared by the pipeline tests (replay and a short campaign) and `examples/fuzz.rs` (long
//! campaigns).

#![allow(dead_code)]

use hakka_museum::geom::io::{Format, ImportOptions, import};
use std::path::{Path, PathBuf};

/// A reader under test: its name (the corpus folder) and what it does with the bytes.
pub struct Reader {
    pub name: &'static str,
    pub read: fn(&[u8]),
}

fn mesh(bytes: &[u8], f: Format) {
    let opts = ImportOptions {
        max_triangles: 200_000,
        ..Default::default()
    };
    let _ = import(bytes, f, &opts, &|_| None);
}

pub const READERS: &[Reader] = &[
    Reader {
        name: "obj",
        read: |b| mesh(b, Format::Obj),
    },
    Reader {
        name: "ply",
        read: |b| mesh(b, Format::Ply),
    },
    Reader {
        name: "glb",
        read: |b| mesh(b, Format::Glb),
    },
    Reader {
        name: "gltf",
        read: |b| mesh(b, Format::Gltf),
    },
    Reader {
        name: "exhibit_ron",
        read: |b| {
            if let Ok(t) = std::str::from_utf8(b) {
                let _ = ron::from_str::<hakka_museum::collection::Exhibit>(t);
            }
        },
    },
    Reader {
        name: "fabric_ron",
        read: |b| {
            if let Ok(t) = std::str::from_utf8(b) {
                let _ = hakka_museum::fit::fabric::Fabric::from_ron(t);
            }
        },
    },
    Reader {
        name: "depth_png",
        read: |b| {
            let k = hakka_museum::scan::depth::Intrinsics {
                width: 64,
                height: 48,
                fx: 52.5,
                fy: 52.5,
                cx: 31.5,
                cy: 23.5,
            };
            let _ = hakka_museum::scan::depth::DepthFrame::from_png(b, 1000.0, k);
        },
    },
    Reader {
        name: "photo_png",
        // The same bytes as both photos, its panels coarsely spaced: the decoder, the
        // outlines, the corners' pairing and the sewing, a few milliseconds an input.
        read: |b| {
            let p = hakka_museum::garment::photo::PhotoParams {
                spacing: 0.05,
                ..Default::default()
            };
            let _ = hakka_museum::garment::photo::garment_from_photos(b, b, &p);
        },
    },
    Reader {
        name: "photo_pixels",
        // The bytes as the pixels of a photo 144 wide (RGB rows), so a mutation changes what
        // the photo shows (its outline, its colours) rather than breaking its file.
        read: |b| {
            let (w, row) = (PIXELS_WIDTH, 3 * PIXELS_WIDTH as usize);
            if b.len() < 16 * row {
                return;
            }
            let h = (b.len() / row) as u32;
            let mut png = Vec::new();
            {
                let mut e = png::Encoder::new(&mut png, w, h);
                e.set_color(png::ColorType::Rgb);
                e.set_depth(png::BitDepth::Eight);
                let mut wr = e.write_header().unwrap();
                wr.write_image_data(&b[..h as usize * row]).unwrap();
            }
            let p = hakka_museum::garment::photo::PhotoParams {
                spacing: 0.05,
                ..Default::default()
            };
            let _ = hakka_museum::garment::photo::garment_from_photos(&png, &png, &p);
        },
    },
    Reader {
        name: "strokes_json",
        // Parsed, and (at most 8 strokes of 400 points) cast on a cylinder for a body.
        read: |b| {
            use hakka_museum::garment::design::{DesignParams, design, strokes_from_json};
            static BODY: std::sync::OnceLock<hakka_museum::geom::TriMesh> =
                std::sync::OnceLock::new();
            let Ok(text) = std::str::from_utf8(b) else {
                return;
            };
            let Ok(strokes) = strokes_from_json(text) else {
                return;
            };
            if strokes.len() <= 8 && strokes.iter().all(|s| s.points.len() <= 400) {
                let body = BODY
                    .get_or_init(|| hakka_museum::geom::primitives::cylinder(0.25, 1.0, 32, 12));
                let _ = design(
                    body,
                    &strokes,
                    glam::Vec3::new(0.0, 0.45, 0.25),
                    &DesignParams::default(),
                );
            }
        },
    },
    Reader {
        name: "grbl",
        read: |b| {
            let mut r = hakka_museum::scan::grbl::LineReader::default();
            for line in r.push(b) {
                let _ = hakka_museum::scan::grbl::parse_line(&line);
            }
        },
    },
];

/// The width of `photo_pixels`'s photos (its seed's).
const PIXELS_WIDTH: u32 = 144;

/// The seed photo's pixels (RGB rows), for `photo_pixels`.
fn seed_pixels(path: &Path) -> Option<Vec<u8>> {
    let d = png::Decoder::new(std::io::Cursor::new(std::fs::read(path).ok()?));
    let mut r = d.read_info().ok()?;
    let mut buf = vec![0; r.output_buffer_size()?];
    let info = r.next_frame(&mut buf).ok()?;
    assert_eq!(
        (info.width, info.color_type),
        (PIXELS_WIDTH, png::ColorType::Rgb)
    );
    buf.truncate(info.buffer_size());
    Some(buf)
}

/// The project's root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The seed files of `reader` (real files from `tests/data` and `assets`, and its corpus).
pub fn seeds(reader: &str) -> Vec<Vec<u8>> {
    let r = root();
    let files: Vec<PathBuf> = match reader {
        "obj" => vec![r.join("tests/data/fuzz/seeds/tetra.obj")],
        "ply" => vec![
            r.join("tests/data/fuzz/seeds/tetra.ply"),
            r.join("tests/data/fuzz/seeds/tetra_binary.ply"),
        ],
        "glb" => vec![r.join("tests/data/fuzz/seeds/tetra.glb")],
        "gltf" => vec![r.join("tests/data/gltf/SimpleSkin/SimpleSkin.gltf")],
        "exhibit_ron" => vec![r.join("assets/collection/blue-short-stand/exhibit.ron")],
        "fabric_ron" => vec![r.join("assets/fabrics/cotton.ron")],
        "depth_png" => vec![r.join("tests/data/fuzz/seeds/depth_small.png")],
        "grbl" => vec![r.join("tests/data/fuzz/seeds/grbl.txt")],
        "photo_png" => vec![r.join("tests/data/fuzz/seeds/top_small.png")],
        "strokes_json" => vec![r.join("tests/data/fuzz/seeds/strokes.json")],
        _ => vec![],
    };
    let mut out: Vec<Vec<u8>> = match reader {
        "photo_pixels" => seed_pixels(&r.join("tests/data/fuzz/seeds/top_small.png"))
            .into_iter()
            .collect(),
        _ => files.iter().filter_map(|p| std::fs::read(p).ok()).collect(),
    };
    out.extend(corpus(reader).into_iter().map(|(_, b)| b));
    out
}

/// The kept inputs of `reader` (each once found to break it, or worth keeping).
pub fn corpus(reader: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = root().join("tests/data/fuzz").join(reader);
    let mut out: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let p = e.ok()?.path();
            Some((p.clone(), std::fs::read(&p).ok()?))
        })
        .collect();
    out.sort();
    out
}

/// A small xorshift stream (the campaign is reproducible from its seed).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One mutation of `a` (with `b`, another seed, for splices).
pub fn mutate(rng: &mut Rng, a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut v = a.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = v.len();
        match rng.below(8) {
            0 if n > 0 => {
                let i = rng.below(n);
                v[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                v[i] = [0u8, 0xFF, 0x7F, 0x80, b'0', b'-', b'\n', b' '][rng.below(8)];
            }
            2 => {
                let i = rng.below(n + 1);
                let run: Vec<u8> = (0..1 + rng.below(16)).map(|_| rng.next() as u8).collect();
                v.splice(i..i, run);
            }
            3 if n > 1 => {
                let i = rng.below(n);
                let len = 1 + rng.below((n - i).min(64));
                v.drain(i..i + len);
            }
            4 if n > 4 => {
                // A 32-bit little-endian field set to a length near a power of two.
                let i = rng.below(n - 3);
                let x: u32 = (1u32 << rng.below(32))
                    .wrapping_add(rng.below(3) as u32)
                    .wrapping_sub(1);
                v[i..i + 4].copy_from_slice(&x.to_le_bytes());
            }
            5 if n > 2 => {
                let (i, j) = (rng.below(n), rng.below(n));
                let len = 1 + rng.below((n - i.max(j)).min(128));
                let span = v[i..i + len].to_vec();
                v.splice(j..j, span);
            }
            6 if !b.is_empty() && n > 0 => {
                let (i, j) = (rng.below(n), rng.below(b.len()));
                v.truncate(i);
                v.extend_from_slice(&b[j..]);
            }
            7 if n > 0 => v.truncate(rng.below(n)),
            _ => {}
        }
    }
    v
}

/// Reads `input` with `reader`; whether it panicked.
pub fn panics(reader: &Reader, input: &[u8]) -> bool {
    let read = reader.read;
    std::panic::catch_unwind(|| read(input)).is_err()
}

/// Runs `runs` mutations of `reader`'s seeds; the inputs that panicked (kept when `keep`).
pub fn campaign(reader: &Reader, runs: usize, seed: u64, keep: Option<&Path>) -> Vec<Vec<u8>> {
    let seeds = seeds(reader.name);
    assert!(!seeds.is_empty(), "{}: no seeds", reader.name);
    let mut rng = Rng(seed | 1);
    let mut found = Vec::new();
    for _ in 0..runs {
        let a = &seeds[rng.below(seeds.len())];
        let b = &seeds[rng.below(seeds.len())];
        let mut input = mutate(&mut rng, a, b);
        // A PNG's chunks carry checksums, which the decoder checks first: half the mutated
        // PNGs have theirs made right again, so they reach the decoder's and the reader's
        // own work instead of all being refused at the first chunk.
        if reader.name.ends_with("_png") && rng.below(2) == 0 {
            fix_png_checksums(&mut input);
        }
        if panics(reader, &input) {
            if let Some(dir) = keep {
                let _ = std::fs::create_dir_all(dir);
                let name = format!("crash-{:016x}", blake3_like(&input));
                let _ = std::fs::write(dir.join(name), &input);
            }
            found.push(input);
        }
    }
    found
}

/// Every whole chunk's CRC-32 (over its type and data) written again, as far as the chunks
/// can be followed.
pub fn fix_png_checksums(b: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= b.len() {
        let len = u32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|&e| e + 4 <= b.len()) else {
            return;
        };
        let mut crc = flate2::Crc::new();
        crc.update(&b[at + 4..end]);
        b[end..end + 4].copy_from_slice(&crc.sum().to_be_bytes());
        at = end + 4;
    }
}

/// A name for an input from its bytes (FNV-1a).
fn blake3_like(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &x| {
        (h ^ x as u64).wrapping_mul(0x100_0000_01b3)
    })
}
