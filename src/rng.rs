//! Portable, seeded random numbers and stable hashing (no OS or thread-local source).
