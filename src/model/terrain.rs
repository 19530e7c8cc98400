//! Terrain: flat, seeded hilly profile, user profile (MODEL.md §3).
