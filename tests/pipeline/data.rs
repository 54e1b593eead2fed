//! Access to the shared real data beside the project (`../shared/data/`).

use std::path::PathBuf;

/// The shared data folder; panics with a loud message when it is missing, so a test that needs
/// real data can never pass silently without it.
pub fn shared_data() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        root.join("README.md").exists(),
        "REAL DATA MISSING: {} not found; this test needs ../shared/data beside the project",
        root.display()
    );
    root
}
