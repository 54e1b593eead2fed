//! Import and export: round trips, real files, the Khronos validator, and bad input.

use crate::data::shared_data;
use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::garment::{CardiganStyle, generate_cardigan};
use hakka_museum::geom::io::{
    Encoding, Format, GlbPart, ImportOptions, IoError, Units, export, import, write_glb,
    write_glb_encoded,
};
use hakka_museum::geom::{TriMesh, validate};
use proptest::prelude::*;
use std::path::Path;

fn no_files(_: &str) -> Option<Vec<u8>> {
    None
}

fn read(bytes: &[u8], f: Format) -> Result<TriMesh, IoError> {
    import(
        bytes,
        f,
        &ImportOptions::default().with_units(Some(Units::Metres)),
        &no_files,
    )
    .map(|r| r.0)
}

fn cardigan() -> TriMesh {
    let body = generate_body(BodyParams::size(Sex::Female, Size::M)).unwrap();
    generate_cardigan(&body.shape, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh
}

#[test]
fn glb_round_trip_is_equal() {
    let m = cardigan();
    let back = read(&export(&m, Format::Glb, [0.1, 0.2, 0.6, 1.0]), Format::Glb).unwrap();
    assert_eq!(back.positions, m.positions);
    assert_eq!(back.triangles, m.triangles);
    assert_eq!(back.uvs, m.uvs);
    assert_eq!(back.groups, m.groups);
    let (n0, n1) = (m.normals.unwrap(), back.normals.unwrap());
    assert!(n0.iter().zip(&n1).all(|(a, b)| a.distance(*b) < 1e-6));
}

/// A glTF's cloth colour is the base colour of the material over most faces; OBJ has none.
#[test]
fn the_cloth_colour_is_read_from_the_material_over_most_faces() {
    let m = cardigan();
    let small = TriMesh::new(
        m.positions.clone(),
        m.triangles[..m.triangles.len() / 10].to_vec(),
    );
    let (trim, cloth) = ([0.8, 0.1, 0.1, 1.0], [0.05, 0.3, 0.2, 1.0]);
    let glb = write_glb(&[
        GlbPart {
            name: "trim",
            mesh: &small,
            base_colour: trim,
            double_sided: true,
            group_colours: &[],
        },
        GlbPart {
            name: "cloth",
            mesh: &m,
            base_colour: cloth,
            double_sided: true,
            group_colours: &[],
        },
    ]);
    let (_, r) = import(&glb, Format::Glb, &ImportOptions::default(), &no_files).unwrap();
    assert_eq!(r.base_colour, Some(cloth));
    let obj = export(&m, Format::Obj, cloth);
    let (_, r) = import(&obj, Format::Obj, &ImportOptions::default(), &no_files).unwrap();
    assert_eq!(r.base_colour, None);
}

#[test]
fn obj_and_ply_round_trips_keep_topology() {
    let m = cardigan();
    let obj = read(&export(&m, Format::Obj, [1.0; 4]), Format::Obj).unwrap();
    // tobj numbers vertices by first use; the same faces on the same points, and no vertex lost.
    assert_eq!(obj.positions.len(), m.positions.len());
    assert_eq!(obj.triangles.len(), m.triangles.len());
    assert!((0..m.triangles.len()).all(|f| obj.corners(f) == m.corners(f)));
    assert_eq!(validate(&obj).boundary_edges, validate(&m).boundary_edges);
    assert_eq!(
        obj.groups.iter().map(|g| &g.name).collect::<Vec<_>>(),
        m.groups.iter().map(|g| &g.name).collect::<Vec<_>>()
    );
    let ply = read(&export(&m, Format::Ply, [1.0; 4]), Format::Ply).unwrap();
    assert_eq!(ply.positions, m.positions);
    assert_eq!(ply.triangles, m.triangles);
    assert_eq!(ply.uvs, m.uvs);
}

#[test]
fn ascii_ply_with_quads_and_a_points_only_file() {
    let quad = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
    let m = read(quad, Format::Ply).unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert!((m.area() - 1.0).abs() < 1e-9);
    let points = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 2 3\n";
    let p = read(points, Format::Ply).unwrap();
    assert_eq!((p.positions.len(), p.triangles.len()), (2, 0));
}

#[test]
fn exported_glb_passes_the_khronos_validator() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/gltf-validate");
    assert!(
        dir.join("node_modules/gltf-validator").exists(),
        "glTF-Validator missing: run scripts/install-deps.sh (it runs npm ci in tools/gltf-validate)"
    );
    let body = generate_body(BodyParams::size(Sex::Male, Size::L)).unwrap();
    let c = generate_cardigan(&body.shape, &CardiganStyle::default(), 0.0).unwrap();
    // Both encodings: the exact one and the web site's quantised one.
    for encoding in [Encoding::Float, Encoding::Quantised] {
        let tmp = std::env::temp_dir().join(format!("hm-validate-{}.glb", std::process::id()));
        std::fs::write(
            &tmp,
            write_glb_encoded(
                &[
                    GlbPart {
                        name: "mannequin",
                        mesh: &body.mesh,
                        base_colour: [0.7, 0.7, 0.6, 1.0],
                        double_sided: false,
                        group_colours: &[],
                    },
                    GlbPart {
                        name: "cardigan",
                        mesh: &c.mesh,
                        base_colour: [0.0, 0.1, 0.3, 1.0],
                        double_sided: true,
                        group_colours: &[("collar", [0.0, 0.0, 0.0, 1.0])],
                    },
                ],
                encoding,
            ),
        )
        .unwrap();
        let out = std::process::Command::new("node")
            .arg(dir.join("validate.mjs"))
            .arg(&tmp)
            .output()
            .expect("node runs");
        let _ = std::fs::remove_file(&tmp);
        let text = String::from_utf8_lossy(&out.stdout);
        println!("{encoding:?}: {text}");
        assert!(
            out.status.success(),
            "validator, {encoding:?}: {text} {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("\"errors\":0"), "{encoding:?}: {text}");
    }
}

#[test]
fn real_files_import_with_units_converted() {
    let data = shared_data();
    let bytes =
        std::fs::read(data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj")).unwrap();
    let (m, r) = import(&bytes, Format::Obj, &ImportOptions::default(), &no_files).unwrap();
    assert_eq!(r.units_detected, Units::Decimetres);
    let h = m.bounding_box().size().y;
    assert!((1.5..2.0).contains(&h), "MakeHuman male in metres: {h}");
    assert!(validate(&m).watertight);
    // A Khronos sample: binary GLB with a skin and embedded texture.
    let fox = std::fs::read(data.join("gltf/Fox/Fox.glb")).unwrap();
    let (f, fr) = import(&fox, Format::Glb, &ImportOptions::default(), &no_files).unwrap();
    assert_eq!(f.triangles.len(), 576);
    // Its colour is a texture: no plain colour is made up for it.
    assert_eq!(fr.base_colour, None);
    // Buffers as base64 data URIs.
    let skin_dir = data.join("gltf/SimpleSkin");
    let gltf_path = std::fs::read_dir(&skin_dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "gltf"))
        .expect("SimpleSkin .gltf");
    let (s, _) = import(
        &std::fs::read(gltf_path).unwrap(),
        Format::Gltf,
        &ImportOptions::default(),
        &no_files,
    )
    .unwrap();
    assert_eq!(s.triangles.len(), 8);
}

#[test]
fn bad_files_get_clear_errors() {
    let m = cardigan();
    let glb = export(&m, Format::Glb, [1.0; 4]);
    for cut in [0, 11, 20, glb.len() / 3, glb.len() - 5] {
        assert!(
            read(&glb[..cut], Format::Glb).is_err(),
            "truncated at {cut}"
        );
    }
    let ply = export(&m, Format::Ply, [1.0; 4]);
    let e = read(&ply[..ply.len() / 2], Format::Ply).unwrap_err();
    assert!(
        e.to_string().contains("truncated") || e.to_string().contains("short"),
        "{e}"
    );
    let nan = b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    assert!(matches!(
        read(nan, Format::Obj),
        Err(IoError::NonFinite { index: 0 })
    ));
    assert!(matches!(read(b"", Format::Obj), Err(IoError::Empty)));
    let e = read(&[0u8, 159, 146, 150, 0, 0, 1, 2], Format::Obj).unwrap_err();
    assert!(e.to_string().contains("binary"), "{e}");
}

#[test]
fn huge_meshes_are_refused_before_they_are_allocated() {
    // A header promising ten million triangles with no data behind it.
    let lie = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 10000000\nproperty list uchar uint vertex_indices\nend_header\n";
    assert!(read(lie, Format::Ply).is_err());
    // A real file over a configured limit.
    let m = cardigan();
    let opts = ImportOptions::default().with_max_triangles(1000);
    for f in [Format::Obj, Format::Ply, Format::Glb] {
        let e = import(&export(&m, f, [1.0; 4]), f, &opts, &no_files).unwrap_err();
        assert!(
            matches!(e, IoError::TooManyTriangles { limit: 1000, .. }),
            "{f:?}: {e}"
        );
    }
}

fn small_valid_files() -> Vec<(Format, Vec<u8>)> {
    let m = hakka_museum::geom::primitives::cylinder(0.1, 0.3, 8, 2);
    [Format::Obj, Format::Ply, Format::Glb]
        .into_iter()
        .map(|f| (f, export(&m, f, [1.0; 4])))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn importers_never_panic_on_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2048), which in 0usize..4) {
        let f = [Format::Obj, Format::Ply, Format::Glb, Format::Gltf][which];
        let _ = import(&bytes, f, &ImportOptions::default(), &no_files);
    }

    #[test]
    fn importers_never_panic_on_mutated_files(which in 0usize..3, edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..12), cut in any::<prop::sample::Index>()) {
        let (f, mut bytes) = small_valid_files().swap_remove(which);
        for (i, b) in edits {
            let at = i.index(bytes.len());
            bytes[at] = b;
        }
        let keep = cut.index(bytes.len() + 1).max(bytes.len() / 2);
        bytes.truncate(keep);
        if let Ok((m, _)) = import(&bytes, f, &ImportOptions::default(), &no_files) {
            // Whatever is accepted is safe to validate.
            let _ = validate(&m);
        }
    }
}
