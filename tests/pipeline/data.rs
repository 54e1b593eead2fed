//! Access to the real data kept in the project (`tests/data/`, its README gives each file's
//! source, licence and checksum).

use std::path::PathBuf;

/// The real data folder; panics with a loud message when it is missing, so a test that needs
/// real data can never pass silently without it.
pub fn shared_data() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    assert!(
        root.join("README.md").exists(),
        "REAL DATA MISSING: {} not found; it is part of the repository (tests/data)",
        root.display()
    );
    root
}

/// The `v` lines of an OBJ in file order and in the file's units (for data keyed by vertex index,
/// which the importer's welding would reorder).
pub fn obj_v_lines(path: &std::path::Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|s| s.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}
