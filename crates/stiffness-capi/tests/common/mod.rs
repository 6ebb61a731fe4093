//! What the test binaries of this crate share: a small learned model and
//! safe wrappers around the C entry points.
#![allow(dead_code, clippy::unwrap_used)]

use std::ffi::CStr;
use std::sync::OnceLock;

use stiffness_capi::*;
use stiffness_learn::{GmmSettings, GridSettings, LearnSettings, Model, learn, synthetic};

/// A small learned model (4 synthetic demos of 5 markers, 6 links, 30 grid
/// times, 6 components), learned once per test binary.
pub fn small_model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let demos = synthetic::generate(&synthetic::SyntheticConfig {
            demos: 4,
            markers: 5,
            rate_hz: 20.0,
            ..Default::default()
        })
        .unwrap();
        let settings = LearnSettings {
            links: 6,
            grid: GridSettings {
                grid_t: 30,
                ..GridSettings::default()
            },
            gmm: GmmSettings {
                components: 6,
                ..GmmSettings::default()
            },
            ..LearnSettings::default()
        }
        .check()
        .unwrap();
        learn(&demos.recordings, &settings, &mut |_| {})
            .unwrap()
            .model()
            .clone()
    })
}

/// A handle on the small model, opened from its CBOR bytes; freed on drop.
pub struct Handle(pub *mut StiffnessModel);

impl Handle {
    pub fn small() -> Self {
        let bytes = small_model().to_cbor().unwrap();
        let mut h = std::ptr::null_mut();
        // SAFETY: a live slice and a writable handle slot.
        let st = unsafe { stiffness_model_from_bytes(bytes.as_ptr(), bytes.len(), &mut h) };
        assert_eq!(st, StiffnessStatus::Ok, "{}", last_error());
        assert!(!h.is_null());
        Handle(h)
    }

    pub fn gains(&self, t: f64, s: f64) -> Result<StiffnessGains, StiffnessStatus> {
        let mut g = StiffnessGains::default();
        // SAFETY: a live handle, a writable struct.
        match unsafe { stiffness_gains_at(self.0, t, s, &mut g) } {
            StiffnessStatus::Ok => Ok(g),
            e => Err(e),
        }
    }

    pub fn mean(&self, t: f64, s: f64) -> Result<StiffnessMean, StiffnessStatus> {
        let mut m = StiffnessMean::default();
        // SAFETY: a live handle, a writable struct.
        match unsafe { stiffness_mean_at(self.0, t, s, &mut m) } {
            StiffnessStatus::Ok => Ok(m),
            e => Err(e),
        }
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: made by the library, freed once.
        unsafe { stiffness_model_free(self.0) };
    }
}

// SAFETY: the model behind the handle is Send + Sync (asserted in the
// library) and the handle is only freed on drop.
unsafe impl Send for Handle {}
// SAFETY: as above; queries only read it.
unsafe impl Sync for Handle {}

/// The calling thread's last error as a Rust string.
pub fn last_error() -> String {
    // SAFETY: the library returns a NUL-terminated string it keeps alive.
    unsafe { CStr::from_ptr(stiffness_last_error()) }
        .to_string_lossy()
        .into_owned()
}
