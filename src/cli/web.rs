//! `web --out DIR [--serve PORT] [--wasm FILE]`: the web build of the hall written as a static
//! site (the whole folder replaced at once: a reader never sees half of it), with the try-on
//! when the browser's module is built, and served on localhost when asked.

use super::CliError;
use hakka_museum::web::{THREE_FILES, TryOnFiles, site};
use std::io::{BufRead, BufReader, Write};
use std::path::{Component, Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long)]
    pub out: PathBuf,
    /// Serve the site at http://localhost:PORT/ until stopped.
    #[arg(long)]
    pub serve: Option<u16>,
    /// The try-on's module (hakka_web.wasm); by default the one scripts/build-wasm.sh built
    /// beside this program. Without one the site is the hall alone.
    #[arg(long)]
    pub wasm: Option<PathBuf>,
}

/// The module's path inside a target folder, as scripts/build-wasm.sh leaves it.
const WASM_IN_TARGET: &str = "wasm/wasm32-unknown-unknown/web/hakka_web.wasm";

/// The try-on's module: `--wasm`, else `$HAKKA_WASM`, else the one built in this program's
/// target folder (or `$CARGO_TARGET_DIR`'s); `None` when there is none (the site is the hall).
fn wasm_file(given: Option<&Path>) -> Result<Option<PathBuf>, CliError> {
    if let Some(p) = given {
        return if p.is_file() {
            Ok(Some(p.to_path_buf()))
        } else {
            Err(CliError::Message(format!(
                "--wasm {}: no such file (scripts/build-wasm.sh builds it)",
                p.display()
            )))
        };
    }
    let beside_me = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.join(WASM_IN_TARGET)));
    let candidates = std::env::var_os("HAKKA_WASM")
        .map(PathBuf::from)
        .into_iter()
        .chain(beside_me)
        .chain(std::env::var_os("CARGO_TARGET_DIR").map(|d| PathBuf::from(d).join(WASM_IN_TARGET)))
        .chain([Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target")
            .join(WASM_IN_TARGET)]);
    Ok(candidates.into_iter().find(|p| p.is_file()))
}

/// Where three.js's package is: `$HAKKA_THREE_DIR`, else `web/node_modules/three` of the working
/// folder, else that of the sources this binary was built from.
fn three_dir() -> Result<PathBuf, CliError> {
    let candidates = std::env::var_os("HAKKA_THREE_DIR")
        .map(PathBuf::from)
        .into_iter()
        .chain([
            PathBuf::from("web/node_modules/three"),
            Path::new(env!("CARGO_MANIFEST_DIR")).join("web/node_modules/three"),
        ]);
    for dir in candidates {
        if THREE_FILES.iter().all(|(_, f)| dir.join(f).is_file()) {
            return Ok(dir);
        }
    }
    Err(CliError::Message(
        "the web viewer's one library, three.js, is not installed: run `npm ci --prefix web` in \
         the project (scripts/install-deps.sh does it), or point HAKKA_THREE_DIR at three.js's \
         package (the folder holding build/three.module.js)"
            .into(),
    ))
}

pub fn run(
    collection: &Path,
    out: &Path,
    serve: Option<u16>,
    wasm: Option<&Path>,
) -> Result<(), CliError> {
    let three = three_dir()?;
    let loaded = hakka_museum::collection::load_collection(collection)?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    let module = wasm_file(wasm)?
        .map(|path| std::fs::read(&path).map_err(|source| CliError::Io { path, source }))
        .transpose()?;
    // MakeHuman's avatars, when their data is in the project (the app's booths use the same).
    let avatars = match &module {
        Some(_) => {
            let dir = hakka_museum::body::morph::MacroModel::default_dir();
            match hakka_museum::body::morph::MacroModel::pack(&dir) {
                Ok(p) => Some(p),
                Err(e) => {
                    eprintln!("the try-on's avatars will be the parametric mannequin: {e}");
                    None
                }
            }
        }
        None => None,
    };
    let files = module.as_deref().map(|wasm| TryOnFiles {
        wasm,
        avatars: avatars.as_deref(),
    });
    let mut s = site(&loaded, files.as_ref());
    for (at, f) in THREE_FILES {
        let path = three.join(f);
        let bytes = std::fs::read(&path).map_err(|source| CliError::Io { path, source })?;
        s.files.push((at.to_string(), bytes));
    }
    write_site(out, &s.files)?;
    let bytes: usize = s.files.iter().map(|f| f.1.len()).sum();
    let sizes = transfer_sizes(&s.files);
    eprintln!(
        "wrote {}: the hall with {} exhibits ({} files, {:.1} MB){}{}",
        out.display(),
        s.exhibits,
        s.files.len(),
        bytes as f64 / 1e6,
        match &module {
            Some(_) => format!(
                "; a visitor walking the hall downloads {:.1} MB, gzipped; the try-on adds its \
                 module, {:.1} MB gzipped, {:.1} MB a cardigan and, once, {:.1} MB of avatar data",
                sizes.hall as f64 / 1e6,
                sizes.wasm as f64 / 1e6,
                sizes.per_garment as f64 / 1e6,
                sizes.avatars as f64 / 1e6
            ),
            None => format!(
                "; a visitor walking the hall downloads {:.1} MB, gzipped; no try-on: its module \
                 is not built (scripts/build-wasm.sh, or give --wasm)",
                sizes.hall as f64 / 1e6
            ),
        },
        if s.skipped.is_empty() {
            String::new()
        } else {
            format!(
                "; left out: {}",
                s.skipped
                    .iter()
                    .map(|(what, why)| format!("{what} ({why})"))
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        }
    );
    match serve {
        Some(port) => serve_dir(out, port),
        None => {
            eprintln!(
                "serve it from any web server, e.g. `hakka-museum web --out {} --serve 8000`",
                out.display()
            );
            Ok(())
        }
    }
}

/// What a visitor's browser downloads, gzipped as the server sends it: for the hall alone (the
/// page, three.js, the plan, the building, every exhibit), the try-on's module, and a cardigan
/// tried on (the largest). The Chinese font is left out: only a machine without a Chinese
/// font of its own downloads it.
struct Transfer {
    hall: usize,
    wasm: usize,
    per_garment: usize,
    avatars: usize,
}

fn transfer_sizes(files: &[(String, Vec<u8>)]) -> Transfer {
    let mut t = Transfer {
        hall: 0,
        wasm: 0,
        per_garment: 0,
        avatars: 0,
    };
    for (name, bytes) in files {
        let n = gzipped_len(bytes);
        if name.ends_with(".wasm") {
            t.wasm += n;
        } else if name.ends_with(".pack") {
            t.avatars += n;
        } else if name.starts_with("garments/") {
            t.per_garment = t.per_garment.max(n);
        } else if !name.starts_with("tryon") && !name.starts_with("fonts/") {
            t.hall += n;
        }
    }
    t
}

fn gzipped_len(bytes: &[u8]) -> usize {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).expect("writing to memory");
    e.finish().map_or(bytes.len(), |v| v.len())
}

/// Writes `files` as the folder `out`: into a fresh folder beside it, which then takes its place.
fn write_site(out: &Path, files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
    let io_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CliError::Io { path, source }
    };
    let name = out
        .file_name()
        .ok_or_else(|| CliError::Message(format!("{} is not a folder name", out.display())))?
        .to_string_lossy()
        .into_owned();
    // Only a site an earlier `web` wrote, or an empty folder, is replaced.
    if out.exists() {
        let refusal = if !out.is_dir() {
            Some("is a file, not a folder: give a folder for the site")
        } else if !out.join("hall.json").is_file()
            && std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some())
        {
            Some(
                "holds other files (no hall.json): give an empty or new folder, or one an \
                 earlier `web` wrote",
            )
        } else {
            None
        };
        if let Some(why) = refusal {
            return Err(CliError::Message(format!("{} {why}", out.display())));
        }
    }
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(io_err(parent))?;
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let written = files.iter().try_for_each(|(rel, bytes)| {
        let path = tmp.join(rel);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        }
        std::fs::write(&path, bytes).map_err(io_err(&path))
    });
    if let Err(e) = written {
        // Nothing of a half-written site stays; the old one was never touched.
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let had_old = out.exists();
    if had_old && let Err(e) = std::fs::rename(out, &old) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(io_err(out)(e));
    }
    if let Err(e) = std::fs::rename(&tmp, out) {
        // The old site goes back where it was.
        if had_old {
            let _ = std::fs::rename(&old, out);
        }
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(io_err(out)(e));
    }
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// A file server for `dir` on 127.0.0.1:`port` (GET and HEAD; nothing outside `dir`).
fn serve_dir(dir: &Path, port: u16) -> Result<(), CliError> {
    let listener = std::net::TcpListener::bind(("127.0.0.1", port))
        .map_err(|e| CliError::Message(format!("port {port} could not be opened: {e}")))?;
    eprintln!("the hall is at http://localhost:{port}/ (Ctrl-C to stop)");
    for stream in listener.incoming().flatten() {
        let dir = dir.to_path_buf();
        std::thread::spawn(move || {
            let _ = answer(&dir, stream);
        });
    }
    Ok(())
}

fn answer(dir: &Path, mut stream: std::net::TcpStream) -> std::io::Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut line = String::new();
    reader.read_line(&mut line)?;
    // The headers, read to their end; only whether gzip is accepted matters.
    let mut header = String::new();
    let mut gzip = false;
    while reader.read_line(&mut header)? > 2 {
        let h = header.to_ascii_lowercase();
        if let Some(v) = h.strip_prefix("accept-encoding:") {
            gzip |= v.split(',').any(|e| e.trim().starts_with("gzip"));
        }
        header.clear();
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let path = percent_decoded(target.split(['?', '#']).next().unwrap_or("/"));
    let rel = Path::new(path.trim_start_matches('/'));
    let safe = rel.components().all(|c| matches!(c, Component::Normal(_)));
    let file = if rel.as_os_str().is_empty() {
        dir.join("index.html")
    } else {
        dir.join(rel)
    };
    let (status, body, kind) = match (method, safe) {
        ("GET" | "HEAD", true) => match std::fs::read(&file) {
            Ok(b) => ("200 OK", b, content_type(&file)),
            Err(_) => ("404 Not Found", b"not found".to_vec(), "text/plain"),
        },
        ("GET" | "HEAD", false) => ("403 Forbidden", b"forbidden".to_vec(), "text/plain"),
        _ => ("405 Method Not Allowed", Vec::new(), "text/plain"),
    };
    // Text, meshes and the module shrink to a fraction gzipped; pictures are compressed already.
    let squeeze = gzip && status == "200 OK" && kind != "image/png";
    let (body, encoding) = if squeeze {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(&body)?;
        (
            e.finish()?,
            "Content-Encoding: gzip\r\nVary: Accept-Encoding\r\n",
        )
    } else {
        (body, "")
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\n{encoding}Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if method != "HEAD" {
        stream.write_all(&body)?;
    }
    stream.flush()
}

/// A URL path with its %XX escapes undone (as a browser writes a space or a Chinese name).
fn percent_decoded(path: &str) -> String {
    let b = path.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        match (
            b[i],
            b.get(i + 1).and_then(|&c| hex(c)),
            b.get(i + 2).and_then(|&c| hex(c)),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, _, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("json") => "application/json",
        Some("glb") => "model/gltf-binary",
        Some("png") => "image/png",
        Some("wasm") => "application/wasm",
        Some("otf") => "font/otf",
        Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}
