//! The avatar folder as one compact file for the web site (`avatars.pack`): the base mesh and
//! every target, each target's offsets as whole thousandths of the file's unit (the precision
//! MakeHuman's target files are written in, so nothing is rounded), in columns, each column
//! as differences from the entry before (neighbouring vertices move alike, so the differences
//! are small), all of it gzipped once.
//!
//! Layout after the magic line, inside the gzip stream: the base mesh's name and OBJ text,
//! then the number of targets and for each its key, its entry count n, n vertex-index
//! differences (`i32`), then n differences of each of dx, dy, dz (`i16`, wrapping); every
//! length and count a little-endian `u32`, every name and text length-prefixed.

use super::*;
use std::io::Write;

/// The first bytes of an avatar pack.
const PACK_MAGIC: &[u8] = b"hakka-museum avatars 2\n";
/// The first bytes of the previous layout (the target files as they were, each gzipped).
const OLD_MAGIC: &[u8] = b"hakka-museum avatars 1\n";

/// One target's entries: vertex and offset in thousandths of the file's unit.
type Entries = Vec<(u32, [i16; 3])>;

impl MacroModel {
    /// The avatar folder's files as one file for the web site (see the module's words); refused
    /// if a target has an offset it could not hold exactly (more than three decimals, or over
    /// ±32.767).
    pub fn pack(dir: &Path) -> Result<Vec<u8>, MorphError> {
        let (obj, targets) = files_of(dir)?;
        let mut body = Vec::new();
        put_bytes(&mut body, obj.0.as_bytes());
        put_bytes(&mut body, &obj.2);
        body.extend_from_slice(&(targets.len() as u32).to_le_bytes());
        for (key, path, gz) in &targets {
            let entries = thousandths(gz, path)?;
            put_bytes(&mut body, key.as_bytes());
            body.extend_from_slice(&(entries.len() as u32).to_le_bytes());
            let mut last = 0u32;
            for &(v, _) in &entries {
                body.extend_from_slice(&(v.wrapping_sub(last) as i32).to_le_bytes());
                last = v;
            }
            for c in 0..3 {
                let mut last = 0i16;
                for &(_, o) in &entries {
                    body.extend_from_slice(&o[c].wrapping_sub(last).to_le_bytes());
                    last = o[c];
                }
            }
        }
        let mut gz =
            flate2::write::GzEncoder::new(PACK_MAGIC.to_vec(), flate2::Compression::best());
        gz.write_all(&body).expect("writing to memory");
        Ok(gz.finish().expect("writing to memory"))
    }

    /// The model from [`MacroModel::pack`]'s bytes (the web try-on fetches them): the same
    /// model, to the bit, as [`MacroModel::load`] reads from the folder.
    pub fn from_pack(bytes: &[u8]) -> Result<MacroModel, MorphError> {
        if bytes.starts_with(OLD_MAGIC) {
            return Err(MorphError::Pack(
                "it is in an older layout; write the site again (hakka-museum web --out)".into(),
            ));
        }
        let gz = bytes
            .strip_prefix(PACK_MAGIC)
            .ok_or_else(|| MorphError::Pack("it is not an avatar pack".into()))?;
        let mut body = Vec::new();
        flate2::read::GzDecoder::new(gz)
            .read_to_end(&mut body)
            .map_err(|_| MorphError::Pack("it is cut short or corrupt".into()))?;
        let mut rest = body.as_slice();
        let name = text(take(&mut rest)?)?;
        let path = PathBuf::from(format!("avatars.pack/{name}"));
        let obj = std::str::from_utf8(take(&mut rest)?).map_err(|_| MorphError::Malformed {
            path: path.clone(),
            line: 0,
            why: "it is not text".into(),
        })?;
        let (base, triangles) = parse_obj(obj, &path)?;
        let count = u32_of(&mut rest)? as usize;
        let mut targets = HashMap::new();
        for _ in 0..count {
            let key = text(take(&mut rest)?)?;
            let n = u32_of(&mut rest)? as usize;
            // Each entry is 10 bytes; a count the rest cannot hold is a corrupt pack, not an
            // allocation to attempt.
            if n.saturating_mul(10) > rest.len() {
                return Err(MorphError::Pack("it is cut short or corrupt".into()));
            }
            let (idx, tail) = rest.split_at(4 * n);
            let (cols, tail) = tail.split_at(6 * n);
            rest = tail;
            let mut vertices = Vec::with_capacity(n);
            let mut last = 0u32;
            for d in idx.chunks_exact(4) {
                last = last.wrapping_add(i32::from_le_bytes(d.try_into().expect("4")) as u32);
                vertices.push(last);
            }
            let mut offsets = vec![[0i16; 3]; n];
            for (c, col) in cols.chunks_exact(2 * n.max(1)).enumerate() {
                let mut last = 0i16;
                for (o, d) in offsets.iter_mut().zip(col.chunks_exact(2)) {
                    last = last.wrapping_add(i16::from_le_bytes(d.try_into().expect("2")));
                    o[c] = last;
                }
            }
            let mut t = Target::default();
            for (v, o) in vertices.into_iter().zip(offsets) {
                let [x, y, z] = o.map(|k| k as f32 / 1000.0);
                t.add(v, Vec3::new(x, y, z), base.len());
            }
            targets.insert(key, t);
        }
        if !rest.is_empty() {
            return Err(MorphError::Pack(
                "it has bytes after its last target".into(),
            ));
        }
        if targets.is_empty() {
            return Err(MorphError::Pack("it holds no body shapes".into()));
        }
        Ok(MacroModel {
            base,
            triangles,
            targets,
        })
    }
}

fn put_bytes(out: &mut Vec<u8>, part: &[u8]) {
    out.extend_from_slice(&(part.len() as u32).to_le_bytes());
    out.extend_from_slice(part);
}

fn u32_of(rest: &mut &[u8]) -> Result<u32, MorphError> {
    let cut = || MorphError::Pack("it is cut short or corrupt".into());
    let v = u32::from_le_bytes(rest.get(..4).ok_or_else(cut)?.try_into().expect("4"));
    *rest = &rest[4..];
    Ok(v)
}

/// One length-prefixed part off the front of `rest`.
fn take<'a>(rest: &mut &'a [u8]) -> Result<&'a [u8], MorphError> {
    let len = u32_of(rest)? as usize;
    let part = rest
        .get(..len)
        .ok_or_else(|| MorphError::Pack("it is cut short or corrupt".into()))?;
    *rest = &rest[len..];
    Ok(part)
}

fn text(bytes: &[u8]) -> Result<String, MorphError> {
    String::from_utf8(bytes.to_vec())
        .map_err(|_| MorphError::Pack("a name in it is not text".into()))
}

/// A gzipped target file's entries, each offset in whole thousandths (a value it could not
/// hold exactly is refused as a malformed line).
fn thousandths(gz: &[u8], path: &Path) -> Result<Entries, MorphError> {
    target_entries(gz, path, |t| {
        let v: f64 = t.parse().ok()?;
        let k = (v * 1000.0).round();
        ((k / 1000.0 - v).abs() < 1e-9 && k.abs() <= i16::MAX as f64).then_some(k as i16)
    })
}
