//! The periodic deformable cell and servo control (SPEC §2).
