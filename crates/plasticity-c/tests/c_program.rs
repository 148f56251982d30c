//! A C program (`tests/c/drive.c`) compiled against the header and the
//! static library, as a finite-element code would build it: it drives the
//! model along a strain path with the strain-driven update, checks each
//! step against the consistent tangent and the stress-driven response, and
//! checks the refusals. Its final stress must be the one `plasticity`
//! gives in Rust on the same path, to the bit.

use std::path::{Path, PathBuf};
use std::process::Command;

use plasticity::{Compliance, Components, ElasticCompliance, ElastoPlastic, NonCoaxialRule, Sym2};

/// The static library cargo built for this test: in `target/<profile>/deps/`,
/// beside the test binary (or, after a `cargo build`, one folder up).
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps, deps.parent().unwrap()]
        .iter()
        .map(|d| d.join("libnoncoax_plasticity.a"))
        .find(|p| p.exists())
        .unwrap_or_else(|| panic!("no libnoncoax_plasticity.a beside {}", exe.display()))
}

/// The path of `drive.c`, in Rust: the final stress and the loading steps.
fn rust_path() -> (Sym2, usize) {
    let rule = NonCoaxialRule::new(
        3.0,
        0.7,
        Components::new(0.2, 0.98, 0.0),
        Components::new(0.35, 0.9, 0.25),
    )
    .unwrap();
    let c = Compliance::new([[1.3, -0.2, 0.05], [-0.2, 1.1, 0.02], [0.04, 0.03, 1.6]]);
    let elastic = ElasticCompliance::in_stress_frame_of(&c, &Sym2::new(-0.9, -1.1, 0.05)).unwrap();
    let model = ElastoPlastic::new(elastic, rule).unwrap();
    let mut sigma = Sym2::new(-0.8, -1.25, 0.12);
    let mut loading = 0;
    for k in 0..60 {
        let t = 2.0 * f64::from(k) * std::f64::consts::PI / 80.0;
        let deps = Sym2::new(2e-3 * t.cos(), -2e-3 * t.cos() + 2e-4, 2e-3 * t.sin());
        let u = model.stress_increment(&sigma, &deps).unwrap();
        loading += usize::from(u.zone.loading);
        sigma = Sym2::new(
            sigma.xx + u.dsigma.xx,
            sigma.yy + u.dsigma.yy,
            sigma.xy + u.dsigma.xy,
        );
    }
    (sigma, loading)
}

#[test]
fn a_c_program_drives_the_model_along_a_strain_path() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = static_library();
    let tmp = tempfile::tempdir().unwrap();
    let exe = tmp.path().join("drive");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-D_DEFAULT_SOURCE",
        ])
        .arg("-I")
        .arg(dir.join("include"))
        .arg(dir.join("tests/c/drive.c"))
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("running the C compiler {cc}: {e}"));
    assert!(
        built.status.success(),
        "{cc} failed:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "drive failed:\n{stdout}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let (sigma, loading) = rust_path();
    let line = stdout.lines().find(|l| l.starts_with("sigma ")).unwrap();
    let got: Vec<f64> = line[6..]
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    assert_eq!(got, [sigma.xx, sigma.yy, sigma.xy], "{line}");
    assert!(
        stdout.contains(&format!("loading {loading} of 60")),
        "{stdout}"
    );
    // The path loads and unloads mechanism 1.
    assert!(loading > 5 && loading < 55, "{loading} loading steps of 60");
}
