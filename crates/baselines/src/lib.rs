//! Classical comparison models (SPEC §7). Filled in by the baselines work.
