//! Scenes, the loading programme and stress probes (SPEC §3–4).
