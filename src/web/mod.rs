//! The web build of the hall: the hall, its exhibits and their labels as a static site any
//! browser with WebGL 2 shows, with no install and no server beyond one that hands out files.
//! The site is the viewer in `web/` (`index.html`, `hall.js`, `hall.css`, drawn with three.js)
//! beside what this module writes from the collection: `hall.json` (the plan and every
//! exhibit's texts, place and file), `hall.glb` (floor, wall, gallery and plinths, from
//! `crate::hall`) and one GLB per exhibit (mannequin, cloth and trim, each in its colour). The
//! files come back in memory; writing them is the caller's. With the browser's module built
//! (`wasm/`, `scripts/build-wasm.sh`) the site also holds the try-on: `hakka-web.wasm`, the
//! worker that runs it (`tryon-worker.js`) and each cardigan without its mannequin
//! (`garments/ID.glb`), fetched only when a visitor tries it on; [`tryon`] is what the module
//! runs.

use crate::collection::LoadedCollection;
use crate::collection::display::{Part, cloth_rgba, exhibit_parts, without_mannequin};
use crate::geom::io::{
    Encoding, Format, GlbPart, ImportOptions, import, write_glb, write_glb_encoded,
};
use crate::hall;
use serde_json::{Value, json};

pub mod tryon;

/// The viewer's own files, as they are in `web/`.
pub const VIEWER: [(&str, &str); 5] = [
    ("index.html", include_str!("../../web/index.html")),
    ("hall.js", include_str!("../../web/hall.js")),
    ("hall.css", include_str!("../../web/hall.css")),
    ("tryon.js", include_str!("../../web/tryon.js")),
    ("tryon-worker.js", include_str!("../../web/tryon-worker.js")),
];

/// The museum's Chinese font in the site (the app's labels' own, Noto Sans SC subset to GB2312,
/// OFL): the page asks for it only for Chinese characters the visitor's own fonts lack, so a
/// machine with no Chinese font shows the labels instead of empty boxes.
pub const FONT_FILE: &str = "fonts/NotoSansSC-Subset.otf";
const FONT_LICENCE: (&str, &str) = (
    "fonts/LICENSE-OFL.txt",
    include_str!("../../assets/fonts/LICENSE-OFL.txt"),
);

/// The browser's module in the site.
pub const WASM_FILE: &str = "hakka-web.wasm";

/// The three.js files the viewer imports: (where in the site, where in three.js's package,
/// `web/node_modules/three`). The glTF loader reads the exhibits' quantised GLBs.
pub const THREE_FILES: [(&str, &str); 5] = [
    ("three/three.module.js", "build/three.module.js"),
    ("three/three.core.js", "build/three.core.js"),
    (
        "three/addons/loaders/GLTFLoader.js",
        "examples/jsm/loaders/GLTFLoader.js",
    ),
    (
        "three/addons/utils/BufferGeometryUtils.js",
        "examples/jsm/utils/BufferGeometryUtils.js",
    ),
    (
        "three/addons/utils/SkeletonUtils.js",
        "examples/jsm/utils/SkeletonUtils.js",
    ),
];

/// A site ready to write: (path inside the site, bytes), and what went into it.
#[derive(Debug, Default)]
pub struct Site {
    pub files: Vec<(String, Vec<u8>)>,
    /// Exhibits shown.
    pub exhibits: usize,
    /// Exhibits left out (hidden ones are not counted): (which, why, in words).
    pub skipped: Vec<(String, String)>,
}

/// What the try-on adds to a site: the browser's module (`hakka-web.wasm`'s bytes) and, for
/// MakeHuman's avatars, their data (`body::morph::MacroModel::pack`).
pub struct TryOnFiles<'a> {
    pub wasm: &'a [u8],
    pub avatars: Option<&'a [u8]>,
}

/// The avatar data in the site, fetched on a visitor's first try-on.
pub const AVATARS_FILE: &str = "avatars.pack";

/// The site of `collection` (hidden exhibits left out, unreadable ones listed with the reason,
/// as the hall does), the viewer's files included but not three.js; with the try-on when its
/// files are given.
pub fn site(collection: &LoadedCollection, try_on: Option<&TryOnFiles>) -> Site {
    let mut out = Site::default();
    for s in &collection.skipped {
        out.skipped
            .push((s.path.display().to_string(), s.reason.clone()));
    }
    // Read first, so the places are shared out among the exhibits that can be shown.
    let mut shown = Vec::new();
    for ex in collection.exhibits.iter().filter(|e| !e.exhibit.hidden) {
        match import(
            &ex.garment_glb,
            Format::Glb,
            &ImportOptions::default(),
            &|_| None,
        ) {
            Ok((mesh, _)) if !mesh.triangles.is_empty() => shown.push((ex, mesh)),
            Ok(_) => out.skipped.push((
                ex.exhibit.id.clone(),
                "its garment file holds no triangles".into(),
            )),
            Err(e) => out.skipped.push((
                ex.exhibit.id.clone(),
                format!("its garment could not be read: {e}"),
            )),
        }
    }
    let count = shown.len();
    let mut exhibits: Vec<Value> = Vec::with_capacity(count);
    for (slot, (ex, mesh)) in shown.iter().enumerate() {
        let m = &ex.exhibit;
        let parts = exhibit_parts(mesh, m);
        let glb = write_glb_encoded(
            &parts
                .iter()
                .map(|(part, mesh, colour)| GlbPart {
                    name: part.name(),
                    mesh,
                    base_colour: *colour,
                    // A cardigan is one layer of cloth: seen from inside through the neck too.
                    double_sided: *part != Part::Mannequin,
                    group_colours: &[],
                })
                .collect::<Vec<_>>(),
            Encoding::Quantised,
        );
        let file = format!("exhibits/{}.glb", m.id);
        out.files.push((file.clone(), glb));
        // What the try-on dresses: the cardigan alone, its pieces' groups kept.
        let garment = try_on.is_some().then(|| {
            let cloth = without_mannequin(mesh);
            let name = format!("garments/{}.glb", m.id);
            out.files.push((
                name.clone(),
                write_glb(&[GlbPart {
                    name: "garment",
                    mesh: &cloth,
                    base_colour: cloth_rgba(m),
                    double_sided: true,
                    group_colours: &[],
                }]),
            ));
            name
        });
        let (at, yaw) = hall::exhibit_place(slot, count);
        let height = mesh.bounding_box().max.y + hall::PLINTH_HEIGHT;
        exhibits.push(json!({
            "id": m.id, "title": m.title, "description": m.description, "date": m.date,
            "region": m.region, "accession": m.accession, "provenance": m.provenance,
            "credits": m.credits, "measurements": m.measurements, "file": file,
            "position": [at.x, hall::PLINTH_HEIGHT, at.z], "yaw": yaw, "height": height,
            "garment": garment, "colour": &cloth_rgba(m)[..3], "fabric": m.fabric,
        }));
    }
    let fabric = hall::hall_meshes(count);
    out.files.push((
        "hall.glb".into(),
        write_glb_encoded(
            &fabric
                .iter()
                .map(|(name, mesh, colour)| GlbPart {
                    name,
                    mesh,
                    base_colour: *colour,
                    double_sided: false,
                    group_colours: &[],
                })
                .collect::<Vec<_>>(),
            Encoding::Quantised,
        ),
    ));
    let plan = json!({
        "museum": {"zh": "客家大襟衫博物馆", "en": "Hakka Cardigan Museum"},
        "hall": {
            "radius": hall::HALL_RADIUS, "wall_height": hall::WALL_HEIGHT,
            "columns": hall::column_centres().map(|c| [c.x, c.y]).collect::<Vec<_>>(),
            "column_clearance": hall::COLUMN_CLEARANCE, "plinth_clearance": hall::PLINTH_CLEARANCE,
            "wall_clearance": hall::WALL_CLEARANCE,
            "plinth_radius": hall::PLINTH_RADIUS, "plinth_height": hall::PLINTH_HEIGHT,
        },
        "exhibits": exhibits,
        "avatars": try_on.and_then(|t| t.avatars).map(|_| AVATARS_FILE),
        "skipped": out.skipped.iter().map(|(what, why)| json!({"what": what, "why": why})).collect::<Vec<_>>(),
    });
    out.files.push((
        "hall.json".into(),
        serde_json::to_vec_pretty(&plan).expect("plain JSON"),
    ));
    for (name, text) in VIEWER.into_iter().chain([FONT_LICENCE]) {
        out.files.push((name.into(), text.as_bytes().to_vec()));
    }
    out.files
        .push((FONT_FILE.into(), crate::picture::CJK_FONT.to_vec()));
    if let Some(t) = try_on {
        out.files.push((WASM_FILE.into(), t.wasm.to_vec()));
        if let Some(a) = t.avatars {
            out.files.push((AVATARS_FILE.into(), a.to_vec()));
        }
    }
    out.exhibits = count;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_viewer_asks_for_what_the_site_holds() {
        // Every file the viewer names is one the site writes or three.js's own.
        let html = VIEWER[0].1;
        let js = VIEWER[1].1;
        assert!(html.contains("hall.css") && html.contains("hall.js"));
        assert!(html.contains("three/three.module.js") && html.contains("three/addons/"));
        for (at, _) in THREE_FILES {
            assert!(at.starts_with("three/"), "{at}");
        }
        assert!(js.contains("hall.json") && js.contains("hall.glb"));
        assert!(VIEWER[2].1.contains(&format!("url(\"{FONT_FILE}\")")));
    }
}
