//! The shape of the source, as ARCHITECTURE.md states it: no file over 800 lines, no function
//! over 150 (80 in the app, where every function is a system or a panel's part), the layers'
//! imports one way (`scan`, `geom` and `body` never reach up into `fit`; `garment` takes from
//! `body` only the shape it cuts round), and no file naming a folder outside the project.
//! A function may be longer where the line before it says why (`// long: ...`).

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn src() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.strip_prefix(root).unwrap().display().to_string();
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

/// Each function's name and length in lines: from its `fn` line to the `}` at its indent.
fn functions(text: &str) -> Vec<(String, usize, bool)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let indent = &l[..l.len() - t.len()];
        let t = t
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ");
        let Some(rest) = t.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let close = format!("{indent}}}");
        if let Some(end) = lines[i + 1..].iter().position(|m| *m == close) {
            let excused = i > 0
                && lines[..i]
                    .iter()
                    .rev()
                    .take(6)
                    .any(|m| m.contains("// long:"));
            out.push((name, end + 2, excused));
        }
    }
    out
}

#[test]
fn no_file_or_function_outgrows_the_house_rules() {
    let mut over = Vec::new();
    for (name, text) in src() {
        let n = text.lines().count();
        if n > 800 {
            over.push(format!("{name}: {n} lines (800 at most)"));
        }
        let limit = if name.starts_with("src/app/") {
            80
        } else {
            150
        };
        for (f, len, excused) in functions(&text) {
            if len > limit && !excused {
                over.push(format!("{name}: fn {f} is {len} lines ({limit} at most)"));
            }
        }
    }
    assert!(over.is_empty(), "{}", over.join("\n"));
}

#[test]
fn the_layers_import_one_way() {
    let mut wrong = Vec::new();
    for (name, text) in src() {
        let lower = ["src/geom/", "src/scan/", "src/body/", "src/garment/"];
        if lower.iter().any(|l| name.starts_with(l)) && text.contains("crate::fit") {
            wrong.push(format!("{name} imports from fit"));
        }
        if name.starts_with("src/geom/")
            && ["crate::body", "crate::garment", "crate::scan"]
                .iter()
                .any(|m| text.contains(m))
        {
            wrong.push(format!("{name} reaches above geometry"));
        }
        if name.starts_with("src/garment/") && !name.ends_with("tests.rs") {
            for l in text.lines().filter(|l| l.contains("crate::body::")) {
                if !l.contains("crate::body::parametric::") {
                    wrong.push(format!("{name}: {}", l.trim()));
                }
            }
        }
        if !name.starts_with("src/app/") && !name.starts_with("src/cli/") && text.contains("bevy") {
            let uses = text.lines().any(|l| l.trim_start().starts_with("use bevy"));
            if uses {
                wrong.push(format!("{name} uses Bevy outside the app"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The test's own scanner finds functions as they are written (rustfmt's layout).
#[test]
fn the_function_scanner_measures_what_it_sees() {
    let text = "fn a() {\n    x();\n}\n\nimpl T {\n    pub(super) fn b(&self) {\n        y();\n        z();\n    }\n}\n// long: a table of data\nconst fn c() {\n}\n";
    let f = functions(text);
    assert_eq!(
        f,
        vec![
            ("a".to_string(), 3, false),
            ("b".to_string(), 4, false),
            ("c".to_string(), 2, true)
        ]
    );
}
