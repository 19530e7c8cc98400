//! Climate presets, ambient temperature and daylight (pure, no IO).
