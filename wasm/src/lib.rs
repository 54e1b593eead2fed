//! hakka-web: the museum's core in the browser. The try-on of `hakka_museum::web::tryon` behind
//! a plain C ABI, so the page's worker (`web/tryon-worker.js`) loads it with
//! `WebAssembly.instantiate` and no generated glue.
//!
//! The worker copies its inputs into memory it takes with [`hakka_alloc`] (and gives back with
//! [`hakka_free`]); every call that answers leaves its answer (JSON text, or a mesh's words) in
//! one buffer, read through [`hakka_out_ptr`] and [`hakka_out_len`] before the next call. A call
//! returns 0 when it answered, 1 when it failed (the buffer then holds why, in words) and, for
//! [`tryon_step`], 2 when the work is done. One try-on at a time: a new start replaces the last.
//! The module imports one function, `env.hakka_now_ms` (the page's `performance.now`).

use hakka_museum::body::morph::MacroModel;
use hakka_museum::web::tryon::{self, State, WebTryOn};
use std::cell::RefCell;
use std::sync::Arc;

thread_local! {
    static OUT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
    static TRY_ON: RefCell<Option<WebTryOn>> = const { RefCell::new(None) };
    static MODEL: RefCell<Option<Arc<MacroModel>>> = const { RefCell::new(None) };
}

fn answer(bytes: Vec<u8>) -> i32 {
    OUT.with(|o| *o.borrow_mut() = bytes);
    0
}

fn failed(why: impl Into<String>) -> i32 {
    OUT.with(|o| *o.borrow_mut() = why.into().into_bytes());
    1
}

/// # Safety
/// `ptr` and `len` are a region the caller owns (from [`hakka_alloc`], or empty).
unsafe fn bytes<'a>(ptr: *const u8, len: usize) -> &'a [u8] {
    if len == 0 || ptr.is_null() {
        &[]
    } else {
        // SAFETY: the caller's region, as the contract says.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// `len` bytes for the caller to fill (null when there is no memory for them).
#[unsafe(no_mangle)]
pub extern "C" fn hakka_alloc(len: usize) -> *mut u8 {
    let mut v: Vec<u8> = Vec::new();
    if v.try_reserve_exact(len.max(1)).is_err() {
        return std::ptr::null_mut();
    }
    v.resize(len.max(1), 0);
    Box::leak(v.into_boxed_slice()).as_mut_ptr()
}

/// Gives back what [`hakka_alloc`] gave.
///
/// # Safety
/// `ptr` came from `hakka_alloc(len)` and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn hakka_free(ptr: *mut u8, len: usize) {
    if !ptr.is_null() {
        // SAFETY: made by hakka_alloc as a boxed slice of len.max(1) bytes.
        drop(unsafe { Box::from_raw(std::ptr::slice_from_raw_parts_mut(ptr, len.max(1))) });
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn hakka_out_ptr() -> *const u8 {
    OUT.with(|o| o.borrow().as_ptr())
}

#[unsafe(no_mangle)]
pub extern "C" fn hakka_out_len() -> usize {
    OUT.with(|o| o.borrow().len())
}

/// The sizes, sexes, poses and the range of own measurements the page offers (JSON).
#[unsafe(no_mangle)]
pub extern "C" fn hakka_choices() -> i32 {
    answer(tryon::choices().to_string().into_bytes())
}

/// Starts a try-on: `request` is the avatar asked for (JSON, `web::tryon::Request`), `glb` the
/// cardigan's file.
///
/// # Safety
/// Both regions are the caller's, from [`hakka_alloc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tryon_start(
    request: *const u8,
    request_len: usize,
    glb: *const u8,
    glb_len: usize,
) -> i32 {
    // SAFETY: as the function's contract.
    let (req, glb) = unsafe { (bytes(request, request_len), bytes(glb, glb_len)) };
    let Ok(req) = std::str::from_utf8(req) else {
        return failed("the try-on request is not text");
    };
    let model = MODEL.with(|m| m.borrow().clone());
    match WebTryOn::start(req, glb, model) {
        Ok(t) => {
            TRY_ON.with(|s| *s.borrow_mut() = Some(t));
            answer(Vec::new())
        }
        Err(why) => {
            TRY_ON.with(|s| *s.borrow_mut() = None);
            failed(why)
        }
    }
}

/// Loads MakeHuman's avatar data (the site's `avatars.pack`), for the try-ons after.
///
/// # Safety
/// The region is the caller's, from [`hakka_alloc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tryon_load_avatars(pack: *const u8, pack_len: usize) -> i32 {
    // SAFETY: as the function's contract.
    match MacroModel::from_pack(unsafe { bytes(pack, pack_len) }) {
        Ok(m) => {
            MODEL.with(|s| *s.borrow_mut() = Some(Arc::new(m)));
            answer(Vec::new())
        }
        Err(e) => failed(e.to_string()),
    }
}

fn with_try_on(f: impl FnOnce(&mut WebTryOn) -> i32) -> i32 {
    TRY_ON.with(|s| match s.borrow_mut().as_mut() {
        Some(t) => f(t),
        None => failed("no try-on has been started"),
    })
}

/// Up to `units` units of the try-on's work. 0: working, the progress in the buffer
/// (`{"stage", "done", "total", "avatar"}`, `avatar` true once it can be fetched); 2: done, the
/// fit in the buffer; 1: failed.
#[unsafe(no_mangle)]
pub extern "C" fn tryon_step(units: u32) -> i32 {
    with_try_on(|t| match t.step(units as u64) {
        State::Working(p) => answer(
            tryon::progress(&p, t.avatar().is_some())
                .to_string()
                .into_bytes(),
        ),
        State::Done => {
            let said = t.hung().or_else(|| t.report()).unwrap_or_default();
            answer(said.to_string().into_bytes());
            2
        }
        State::Failed(why) => failed(why),
    })
}

/// The avatar's mesh, once made.
#[unsafe(no_mangle)]
pub extern "C" fn tryon_avatar() -> i32 {
    with_try_on(|t| match t.avatar() {
        Some(a) => answer(tryon::mesh_words(&a.positions, &a.triangles)),
        None => failed("the avatar is not made yet"),
    })
}

/// The garment's mesh as it is now.
#[unsafe(no_mangle)]
pub extern "C" fn tryon_garment() -> i32 {
    with_try_on(|t| match t.garment() {
        Some(g) => answer(tryon::mesh_words(&g.positions, &g.triangles)),
        None => failed("the try-on has no garment"),
    })
}

/// The garment's shape as it is now (positions, normals).
#[unsafe(no_mangle)]
pub extern "C" fn tryon_garment_shape() -> i32 {
    with_try_on(|t| match t.garment_positions() {
        Some(p) => answer(tryon::shape_words(&p, t.garment_triangles())),
        None => failed("the try-on has no garment"),
    })
}

/// The dressed garment's clearance from the skin at each vertex (m, `f32`), once done.
#[unsafe(no_mangle)]
pub extern "C" fn tryon_gap() -> i32 {
    with_try_on(|t| match t.gap() {
        Some(g) => answer(g.iter().flat_map(|x| x.to_le_bytes()).collect()),
        None => failed("the garment is not dressed yet"),
    })
}

/// The avatar's shape then the garment's (each positions, normals), `t` of the way from pose
/// `from` into pose `to`.
///
/// # Safety
/// Both names are the caller's regions, from [`hakka_alloc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tryon_pose(
    from: *const u8,
    from_len: usize,
    to: *const u8,
    to_len: usize,
    t: f32,
) -> i32 {
    // SAFETY: as the function's contract.
    let (from, to) = unsafe { (bytes(from, from_len), bytes(to, to_len)) };
    let (from, to) = (String::from_utf8_lossy(from), String::from_utf8_lossy(to));
    with_try_on(|w| match w.pose(&from, &to, t) {
        Ok((avatar, garment)) => {
            let body = w.avatar().map(|a| a.triangles.clone()).unwrap_or_default();
            let mut out = tryon::shape_words(&avatar, &body);
            out.extend(tryon::shape_words(&garment, w.garment_triangles()));
            answer(out)
        }
        Err(why) => failed(why),
    })
}

/// Starts the cloth hanging on the avatar in pose `name` (from where the last move left it);
/// [`tryon_step`] then works it and ends 2 with `{"pose", "vertices_inside"}`.
///
/// # Safety
/// `name` is the caller's region, from [`hakka_alloc`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tryon_hang(name: *const u8, name_len: usize) -> i32 {
    // SAFETY: as the function's contract.
    let name = String::from_utf8_lossy(unsafe { bytes(name, name_len) }).into_owned();
    with_try_on(|w| match w.hang(&name) {
        Ok(()) => answer(Vec::new()),
        Err(why) => failed(why),
    })
}
