//! Discs, contacts and time integration (SPEC §2).
