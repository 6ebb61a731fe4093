//! Every entry point of the C API, called as C would call it: valid
//! calls against the library's own answers, and every kind of bad input.
#![allow(clippy::unwrap_used)]

mod common;

use std::ffi::{CStr, CString};
use std::ptr;

use common::{Handle, last_error, small_model};
use proptest::prelude::*;
use stiffness_capi::*;
use stiffness_learn::{Matrix4, ModelFormat};

fn row_major(m: &Matrix4<f64>) -> [f64; 16] {
    std::array::from_fn(|k| m[(k / 4, k % 4)])
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("stiffness-capi-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn open(path: &std::path::Path) -> (StiffnessStatus, *mut StiffnessModel) {
    let c = CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    let mut h: *mut StiffnessModel = ptr::dangling_mut(); // must be overwritten
    // SAFETY: a NUL-terminated path, a writable slot.
    let st = unsafe { stiffness_model_open(c.as_ptr(), &mut h) };
    (st, h)
}

#[test]
fn opens_both_encodings_from_a_path_and_reads_the_facts() {
    let model = small_model();
    for format in ModelFormat::ALL {
        let path = scratch(format.file_name());
        std::fs::write(&path, model.to_bytes(format).unwrap()).unwrap();
        let (st, h) = open(&path);
        assert_eq!(st, StiffnessStatus::Ok, "{format}: {}", last_error());
        let h = Handle(h);
        let mut facts = std::mem::MaybeUninit::<StiffnessFacts>::uninit();
        // SAFETY: a live handle and room for the facts.
        let st = unsafe { stiffness_model_facts(h.0, facts.as_mut_ptr()) };
        assert_eq!(st, StiffnessStatus::Ok);
        // SAFETY: written on success.
        let facts = unsafe { facts.assume_init() };
        assert_eq!(facts.links, model.links());
        assert_eq!(facts.grid_t, model.grid_t().len());
        assert_eq!(facts.grid_s, model.grid_s().len());
        assert_eq!(facts.duration_s, model.duration_s());
        assert_eq!(facts.rest_length_m, model.rest_length());
        assert_eq!(facts.markers, model.markers());
        assert_eq!(facts.demos, model.demos());
        assert_eq!(facts.horizon, StiffnessHorizon::Finite);
        assert_eq!(facts.terminal, StiffnessTerminal::Stationary);
        let lqr = &model.settings().lqr;
        // SAFETY: static NUL-terminated names.
        let (hn, tn) = unsafe {
            (
                CStr::from_ptr(facts.horizon_name),
                CStr::from_ptr(facts.terminal_name),
            )
        };
        assert_eq!(hn.to_str().unwrap(), lqr.horizon.name());
        assert_eq!(tn.to_str().unwrap(), lqr.terminal.name());
        // Same answers as the library's model.
        assert_eq!(
            h.gains(0.3, 0.7).unwrap().kp_t,
            row_major(&model.gains_at(0.3, 0.7).unwrap().kp_t)
        );
    }
}

#[test]
fn grid_axes_are_copied_and_short_buffers_refused() {
    let model = small_model();
    let h = Handle::small();
    let mut t = vec![f64::NAN; model.grid_t().len() + 2];
    // SAFETY: a live handle, a buffer of t.len() doubles.
    let st = unsafe { stiffness_model_grid_t(h.0, t.as_mut_ptr(), t.len()) };
    assert_eq!(st, StiffnessStatus::Ok);
    assert_eq!(&t[..model.grid_t().len()], model.grid_t());
    assert!(t[model.grid_t().len()].is_nan(), "wrote past the axis");
    let mut s = vec![0.0; model.grid_s().len()];
    // SAFETY: as above.
    let st = unsafe { stiffness_model_grid_s(h.0, s.as_mut_ptr(), s.len()) };
    assert_eq!(st, StiffnessStatus::Ok);
    assert_eq!(s, model.grid_s());
    // SAFETY: as above, one double too few announced.
    let st = unsafe { stiffness_model_grid_s(h.0, s.as_mut_ptr(), s.len() - 1) };
    assert_eq!(st, StiffnessStatus::BufferTooSmall);
    let e = last_error();
    assert!(
        e.starts_with("stiffness_model_grid_s: the grid of s has 6 values")
            && e.contains("holds 5"),
        "{e}"
    );
    // SAFETY: null buffer, refused.
    let st = unsafe { stiffness_model_grid_t(h.0, ptr::null_mut(), 100) };
    assert_eq!(st, StiffnessStatus::NullPointer);
    // SAFETY: null model, refused.
    let st = unsafe { stiffness_model_grid_t(ptr::null(), t.as_mut_ptr(), t.len()) };
    assert_eq!(st, StiffnessStatus::NullPointer);
    assert!(last_error().contains("`model` is a null pointer"));
}

#[test]
fn gains_and_mean_equal_the_library_and_the_grid_export() {
    let model = small_model();
    let h = Handle::small();
    for (i, &t) in model.grid_t().iter().enumerate() {
        for (j, &s) in model.grid_s().iter().enumerate() {
            let g = h.gains(t, s).unwrap();
            let grid = model.gains_at_grid(i, j).unwrap();
            assert_eq!(g.kp_t, row_major(&grid.kp_t), "({i}, {j})");
            assert_eq!(g.kv_t, row_major(&grid.kv_t));
            assert_eq!(g.kp_s, row_major(&grid.kp_s));
            assert_eq!(g.kv_s, row_major(&grid.kv_s));
            let m = h.mean(t, s).unwrap();
            let want = model.mean_at(t, s).unwrap();
            assert_eq!(m.q, <[f64; 4]>::from(want.q));
            assert_eq!(m.dq_dt, <[f64; 4]>::from(want.dq_dt));
            assert_eq!(m.q, <[f64; 4]>::from(*model.mean().get(i, j).unwrap()));
        }
    }
}

#[test]
fn queries_outside_the_unit_square_are_refused_with_words() {
    let h = Handle::small();
    for (t, s, name) in [
        (1.5, 0.5, "t = 1.5"),
        (-1e-9, 0.5, "t = -0.000000001"),
        (f64::NAN, 0.5, "t = NaN"),
        (0.5, f64::INFINITY, "s = inf"),
        (0.5, -0.25, "s = -0.25"),
    ] {
        let mut g = StiffnessGains {
            kp_t: [7.0; 16],
            ..StiffnessGains::default()
        };
        // SAFETY: a live handle and a writable struct.
        let st = unsafe { stiffness_gains_at(h.0, t, s, &mut g) };
        assert_eq!(st, StiffnessStatus::OutOfRange);
        assert_eq!(g.kp_t, [7.0; 16], "the output was touched on failure");
        let e = last_error();
        assert!(
            e.starts_with("stiffness_gains_at: gains at ")
                && e.contains(name)
                && e.contains("must lie in [0, 1]"),
            "{e}"
        );
        assert_eq!(h.mean(t, s).unwrap_err(), StiffnessStatus::OutOfRange);
        assert!(last_error().starts_with("stiffness_mean_at: "));
    }
    // Corners are inside.
    for (t, s) in [(0.0, 0.0), (1.0, 1.0), (0.0, 1.0), (1.0, 0.0)] {
        assert!(h.gains(t, s).is_ok() && h.mean(t, s).is_ok());
    }
}

#[test]
fn null_and_misaligned_pointers_are_refused() {
    let h = Handle::small();
    let mut g = StiffnessGains::default();
    let mut m = StiffnessMean::default();
    let mut f = std::mem::MaybeUninit::<StiffnessFacts>::uninit();
    // SAFETY: every pointer below is null, misaligned (both refused before
    // use) or valid.
    unsafe {
        assert_eq!(
            stiffness_gains_at(ptr::null(), 0.5, 0.5, &mut g),
            StiffnessStatus::NullPointer
        );
        assert!(last_error().starts_with("stiffness_gains_at: `model` is a null pointer"));
        assert_eq!(
            stiffness_gains_at(h.0, 0.5, 0.5, ptr::null_mut()),
            StiffnessStatus::NullPointer
        );
        assert!(last_error().contains("`out` is a null pointer"));
        assert_eq!(
            stiffness_mean_at(ptr::null(), 0.5, 0.5, &mut m),
            StiffnessStatus::NullPointer
        );
        assert_eq!(
            stiffness_mean_at(h.0, 0.5, 0.5, ptr::null_mut()),
            StiffnessStatus::NullPointer
        );
        assert_eq!(
            stiffness_model_facts(ptr::null(), f.as_mut_ptr()),
            StiffnessStatus::NullPointer
        );
        assert_eq!(
            stiffness_model_facts(h.0, ptr::null_mut()),
            StiffnessStatus::NullPointer
        );
        // A misaligned output: one byte into a buffer of doubles.
        let mut raw = vec![0u64; 80];
        let odd = raw
            .as_mut_ptr()
            .cast::<u8>()
            .add(1)
            .cast::<StiffnessGains>();
        assert_eq!(
            stiffness_gains_at(h.0, 0.5, 0.5, odd),
            StiffnessStatus::InvalidArgument
        );
        assert!(
            last_error().contains("`out` is not aligned"),
            "{}",
            last_error()
        );
        assert!(raw.iter().all(|&v| v == 0));
        let odd_model = h.0.cast::<u8>().add(1).cast::<StiffnessModel>();
        assert_eq!(
            stiffness_gains_at(odd_model, 0.5, 0.5, &mut g),
            StiffnessStatus::InvalidArgument
        );
        // Freeing null is a no-op.
        stiffness_model_free(ptr::null_mut());
    }
}

#[test]
fn bad_paths_and_bad_bytes_are_refused_with_words() {
    let model = small_model();
    // A missing file.
    let (st, h) = open(&scratch("missing.cbor"));
    assert_eq!(st, StiffnessStatus::Io);
    assert!(h.is_null(), "the handle slot is nulled on failure");
    let e = last_error();
    assert!(
        e.starts_with("stiffness_model_open: cannot read ") && e.contains("missing.cbor"),
        "{e}"
    );
    // A folder.
    let (st, h) = open(&std::env::temp_dir());
    assert_eq!(st, StiffnessStatus::InvalidArgument);
    assert!(h.is_null() && last_error().contains("is not a regular file"));
    // A truncated model file, named in the message.
    let bytes = model.to_cbor().unwrap();
    let path = scratch("truncated.cbor");
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let (st, h) = open(&path);
    assert_eq!(st, StiffnessStatus::BadModel);
    assert!(h.is_null());
    let e = last_error();
    assert!(
        e.contains("truncated.cbor: not a stiffness model file") && e.contains("truncated?"),
        "{e}"
    );
    // Null path and null out.
    let mut h = ptr::null_mut();
    // SAFETY: null arguments are refused before use.
    unsafe {
        assert_eq!(
            stiffness_model_open(ptr::null(), &mut h),
            StiffnessStatus::NullPointer
        );
        assert!(last_error().contains("`path` is a null pointer"));
        assert_eq!(
            stiffness_model_open(c"x".as_ptr(), ptr::null_mut()),
            StiffnessStatus::NullPointer
        );
        assert!(last_error().contains("`out_model` is a null pointer"));
        assert_eq!(
            stiffness_model_from_bytes(ptr::null(), 10, &mut h),
            StiffnessStatus::NullPointer
        );
        assert!(last_error().contains("`data` is a null pointer"));
        assert_eq!(
            stiffness_model_from_bytes(bytes.as_ptr(), bytes.len(), ptr::null_mut()),
            StiffnessStatus::NullPointer
        );
    }
    // Bytes that are not a model, in words, never a debug string.
    for (junk, words) in [
        (&b""[..], "the file is empty"),
        (b"hello", "neither a CBOR map nor a JSON object"),
        (
            b"{\"format\": \"gmm\", \"version\": 1}",
            "a Gaussian mixture file",
        ),
        (&bytes[..bytes.len() - 1], "truncated?"),
    ] {
        let mut h: *mut StiffnessModel = ptr::dangling_mut();
        // SAFETY: a live slice (an empty one has a dangling, non-null
        // pointer), a writable slot.
        let st = unsafe { stiffness_model_from_bytes(junk.as_ptr(), junk.len(), &mut h) };
        assert_eq!(st, StiffnessStatus::BadModel);
        assert!(h.is_null());
        let e = last_error();
        assert!(
            e.starts_with("stiffness_model_from_bytes: ")
                && e.contains(&format!("{} bytes: ", junk.len()))
                && e.contains(words),
            "{e}"
        );
    }
    // JSON bytes open as well.
    let json = model.to_json().unwrap();
    let mut h = ptr::null_mut();
    // SAFETY: a live slice, a writable slot.
    let st = unsafe { stiffness_model_from_bytes(json.as_ptr(), json.len(), &mut h) };
    assert_eq!(st, StiffnessStatus::Ok);
    drop(Handle(h));
}

#[test]
fn the_last_error_belongs_to_the_thread() {
    let h = Handle::small();
    assert_eq!(h.gains(2.0, 0.5).unwrap_err(), StiffnessStatus::OutOfRange);
    let mine = last_error();
    assert!(mine.contains("t = 2"), "{mine}");
    let other = std::thread::spawn(last_error).join().unwrap();
    assert_eq!(other, "", "a new thread has no error");
    let other = std::thread::scope(|sc| {
        sc.spawn(|| {
            let _ = h.gains(0.5, 3.0);
            last_error()
        })
        .join()
        .unwrap()
    });
    assert!(other.contains("s = 3"));
    // A success leaves the thread's error as it was.
    assert!(h.gains(0.5, 0.5).is_ok());
    assert_eq!(last_error(), mine);
}

#[test]
fn many_threads_query_one_model_at_once() {
    let model = small_model();
    let h = Handle::small();
    std::thread::scope(|sc| {
        for k in 0..4 {
            let h = &h;
            sc.spawn(move || {
                for n in 0..500 {
                    let t = f64::from((n * 7 + k) % 101) / 100.0;
                    let s = f64::from((n * 3 + k) % 51) / 50.0;
                    let want = model.gains_at(t, s).unwrap();
                    assert_eq!(h.gains(t, s).unwrap().kv_s, row_major(&want.kv_s));
                }
            });
        }
    });
}

#[test]
fn names_and_version() {
    // SAFETY: static NUL-terminated strings.
    let name = |s: StiffnessStatus| unsafe { CStr::from_ptr(stiffness_status_name(s as i32)) };
    assert_eq!(name(StiffnessStatus::Ok).to_str().unwrap(), "ok");
    assert_eq!(
        name(StiffnessStatus::OutOfRange).to_str().unwrap(),
        "coordinate out of range"
    );
    // SAFETY: as above.
    let unknown = unsafe { CStr::from_ptr(stiffness_status_name(99)) };
    assert_eq!(unknown.to_str().unwrap(), "unknown status");
    // SAFETY: as above.
    let v = unsafe { CStr::from_ptr(stiffness_version()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn any_point_of_the_square_answers_as_the_library(t in 0.0..=1.0f64, s in 0.0..=1.0f64) {
        let model = small_model();
        let h = Handle::small();
        let g = h.gains(t, s).unwrap();
        let want = model.gains_at(t, s).unwrap();
        prop_assert_eq!(g.kp_t, row_major(&want.kp_t));
        prop_assert_eq!(g.kv_t, row_major(&want.kv_t));
        prop_assert_eq!(g.kp_s, row_major(&want.kp_s));
        prop_assert_eq!(g.kv_s, row_major(&want.kv_s));
        let m = h.mean(t, s).unwrap();
        let want = model.mean_at(t, s).unwrap();
        prop_assert_eq!(m.q, <[f64; 4]>::from(want.q));
        prop_assert_eq!(m.dq_dt, <[f64; 4]>::from(want.dq_dt));
    }

    #[test]
    fn any_point_outside_is_refused(t in prop_oneof![-10.0..-1e-12f64, 1.0 + 1e-12..10.0f64],
                                    s in 0.0..=1.0f64) {
        let h = Handle::small();
        prop_assert_eq!(h.gains(t, s).unwrap_err(), StiffnessStatus::OutOfRange);
        prop_assert_eq!(h.gains(s, t).unwrap_err(), StiffnessStatus::OutOfRange);
        prop_assert_eq!(h.mean(t, s).unwrap_err(), StiffnessStatus::OutOfRange);
    }
}
