//! How much memory a scene needs, estimated before anything is allocated,
//! so that a scene this machine cannot hold (a few zeros too many in
//! `packing.n`) is refused with the figure instead of running the machine
//! out of memory.
//!
//! The estimate is linear in the disc count: a fixed part (the program, its
//! buffers) and, per disc, what one assembly in memory costs — the discs'
//! arrays, the pair list within the Verlet skin with its contact histories,
//! the neighbour grid, the stepper's scratch and the encoding of a
//! checkpoint. `prepare` holds one assembly; the probe stage one per probe
//! run in flight.

use crate::{Scene, SceneError};

/// Peak memory per disc of one assembly in memory. Measured as the slope
/// of the peak resident size of `prepare` between 400 and 4,000 discs
/// (610 bytes per disc), rounded up.
pub const BYTES_PER_DISC: u64 = 640;

/// Peak memory of the program itself (measured: 5.7 MB at 400 discs),
/// rounded up.
pub const BASE_BYTES: u64 = 8 << 20;

/// The memory a stage of `scene` needs with `copies` assemblies in memory
/// at once, in bytes.
pub fn need(scene: &Scene, copies: usize) -> u64 {
    let discs = scene.packing.n as u64;
    BASE_BYTES.saturating_add(
        discs
            .saturating_mul(BYTES_PER_DISC)
            .saturating_mul(copies.max(1) as u64),
    )
}

/// This machine's total memory in bytes (`MemTotal` of `/proc/meminfo`),
/// where the system tells it.
pub fn total() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    meminfo_total(&text)
}

/// `MemTotal` of a `/proc/meminfo` text, in bytes.
pub fn meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line.split_whitespace().skip(1);
    let value: u64 = words.next()?.parse().ok()?;
    let scale = match words.next() {
        Some("kB") => 1024,
        None => 1,
        Some(_) => return None,
    };
    Some(value * scale)
}

/// Bytes in words: `1.5 GiB`, `640 MiB`.
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u < UNITS.len() - 1 {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// Refuse a stage of `scene` (`stage` says it: "to prepare") with `copies` assemblies
/// in memory if it needs more than `total` bytes; no check where the total
/// is unknown.
pub fn check(
    scene: &Scene,
    copies: usize,
    stage: &str,
    total: Option<u64>,
) -> Result<(), SceneError> {
    let Some(total) = total else {
        return Ok(());
    };
    let need = need(scene, copies);
    if need <= total {
        return Ok(());
    }
    let copies = if copies > 1 {
        format!(" × {copies} probe runs at once")
    } else {
        String::new()
    };
    Err(SceneError::TooLarge(format!(
        "scene `{}` would need about {} {stage} ({} discs × {BYTES_PER_DISC} bytes{copies}, plus {}), more than this machine's {} of memory: lower packing.n{}",
        scene.name,
        human(need),
        scene.packing.n,
        human(BASE_BYTES),
        human(total),
        if copies.is_empty() {
            ""
        } else {
            " or --threads"
        }
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_total_is_read_from_meminfo() {
        let text = "MemTotal:       24683588 kB\nMemFree:        16318796 kB\n";
        assert_eq!(meminfo_total(text), Some(24683588 * 1024));
        assert_eq!(meminfo_total("MemFree: 3 kB\n"), None);
        assert_eq!(meminfo_total("MemTotal: 3 MB\n"), None);
    }

    #[test]
    fn a_scene_too_large_for_the_machine_is_refused_with_what_it_needs() {
        let mut scene = Scene::resolve("default").unwrap();
        let total = 24 << 30;
        assert!(check(&scene, 2, "to probe", Some(total)).is_ok());
        scene.packing.n = 1_000_000_000;
        let err = check(&scene, 1, "to prepare", Some(total))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("would need about 596.1 GiB to prepare")
                && err.contains("1000000000 discs")
                && err.contains("24.0 GiB")
                && err.contains("packing.n"),
            "{err}"
        );
        // No total, no check.
        assert!(check(&scene, 1, "to prepare", None).is_ok());
        // The need grows with the disc count and the runs in flight.
        scene.packing.n = 1000;
        assert!(need(&scene, 2) > need(&scene, 1));
        assert_eq!(need(&scene, 2) - need(&scene, 1), 1000 * BYTES_PER_DISC);
        // Sizes never overflow.
        scene.packing.n = usize::MAX;
        assert_eq!(need(&scene, 4), u64::MAX);
    }
}
