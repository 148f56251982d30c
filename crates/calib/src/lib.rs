//! Least-squares calibration of the double-mechanism flow rule (SPEC §6). Filled in by the calibration work.
