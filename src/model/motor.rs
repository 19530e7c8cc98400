//! Permanent-magnet motor: torque envelope and efficiency field (MODEL.md §5).
