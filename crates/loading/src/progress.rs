//! Progress bars on the terminal (hidden when standard error is not one).

use indicatif::{ProgressBar, ProgressStyle};

/// A bar for a stage of `len` units.
pub fn stage_bar(name: &str, len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>12} [{elapsed_precise}] {bar:30} {msg}")
            .expect("valid template"),
    );
    bar.set_prefix(name.to_owned());
    bar
}

/// A bar counting `len` probes.
pub fn probe_bar(state: &str, len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>12} [{elapsed_precise}] {bar:30} {pos}/{len} probe runs  eta {eta}",
        )
        .expect("valid template"),
    );
    bar.set_prefix(state.to_owned());
    bar
}
