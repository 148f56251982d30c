//! The loading-rate guard: a scene loaded faster than the measured
//! quasi-static limit for its size is warned about, one at the limit is not.

use scene::Scene;
use scene::{QUASI_STATIC_LOADING, QUASI_STATIC_WINDOW};

#[test]
fn loading_faster_than_the_limit_is_warned_about() {
    let mut s = Scene::resolve("default").unwrap();
    s.packing.n = 4000;
    s.loading.inertial_number = 1e-4;
    let w = s
        .loading_rate_warning()
        .expect("1e-4 at 4,000 discs is too fast");
    assert!(
        w.contains("loading.inertial_number") && w.contains("4000 discs"),
        "{w}"
    );
    s.loading.inertial_number = QUASI_STATIC_LOADING;
    assert_eq!(s.loading_rate_warning(), None);
    // Four times the discs: the cell is twice as wide, the limit half as fast.
    s.packing.n = 16000;
    assert!((s.quasi_static_loading() - 0.5 * QUASI_STATIC_LOADING).abs() < 1e-18);
    assert!(s.loading_rate_warning().is_some());
    s.loading.inertial_number = 0.5 * QUASI_STATIC_LOADING;
    assert_eq!(s.loading_rate_warning(), None);
    // A tenth of the discs: smaller cells are not let load faster, so 3e-5
    // at 400 discs is warned about and 1e-5 is not.
    s.packing.n = 400;
    assert_eq!(s.quasi_static_loading(), QUASI_STATIC_LOADING);
    s.loading.inertial_number = 3e-5;
    assert!(s.loading_rate_warning().is_some());
    s.loading.inertial_number = QUASI_STATIC_LOADING;
    assert_eq!(s.loading_rate_warning(), None);
    // Fast far from the stored ratios: warned about with a slow window
    // narrower than the one measured to give the slow loading's states.
    s.loading.fast_inertial_number = 3e-4;
    s.loading.slow_window = 0.05;
    let w = s.loading_rate_warning().expect("too narrow a window");
    assert!(w.contains("loading.slow_window = 0.05"), "{w}");
    s.loading.slow_window = QUASI_STATIC_WINDOW;
    assert_eq!(s.loading_rate_warning(), None);
    s.loading.fast_inertial_number = 0.0;
    s.loading.slow_window = 0.05;
    assert_eq!(s.loading_rate_warning(), None, "the window is unused");
    // A curve-only scene stores no state: its rate is for the curve alone.
    s.loading.inertial_number = 1e-4;
    s.loading.curve_only = true;
    assert_eq!(s.loading_rate_warning(), None);
}

#[test]
fn the_embedded_scenes_load_in_the_quasi_static_limit() {
    for name in ["quick", "default", "paper"] {
        let s = Scene::resolve(name).unwrap();
        assert_eq!(s.loading_rate_warning(), None, "{name}");
    }
}
