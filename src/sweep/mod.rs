//! Sweep specs, validation, grid expansion, cell ids and sharding (pure:
//! no IO besides reading the spec text handed in, no threads).

pub mod cell;
