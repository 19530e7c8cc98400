//! `smart`'s placed pieces between the placement and the profile
//! statistics of the reduce step. The placement hands them over in its
//! order (by day, then by the vehicles' seeded order); the statistics read
//! them vehicle by vehicle in the run's order `v`. Held in memory, they
//! would grow with the fleet (some 4,000 pieces a vehicle-year: 16 bytes
//! each, 6 GB at 10⁵ vehicles). So at most [`IN_MEMORY`] pieces are held;
//! each time that many are placed they are sorted by vehicle (placement
//! order kept within a vehicle) and written to a scratch file, a *run*.
//! Reading vehicle `v` takes its pieces from every run in the order the
//! runs were written, then from those still in memory: the same pieces in
//! the same order as one list per vehicle would give, so the tables are
//! byte-identical whether anything was written. The scratch files live in
//! a folder of the system's temporary directory, removed when done (or
//! when the run fails).

use crate::output::OutputError;
use std::fs::{self, File};
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::path::PathBuf;

/// Pieces held in memory before a run is written: 4 Mi × 24 bytes, some
/// 100 MB.
pub(super) const IN_MEMORY: usize = 1 << 22;

/// One placed piece of vehicle `v`: its slot, location and nWh, and its
/// position among the pieces in memory (the tie-break that keeps the
/// placement order within a vehicle through an unstable sort).
#[derive(Debug, Clone, Copy)]
struct Placed {
    v: u32,
    slot: u32,
    nwh: u64,
    seq: u32,
    loc: u8,
}

/// Bytes of a piece in a run file: v, slot, nWh, location (little-endian).
const RECORD: usize = 4 + 4 + 8 + 1;

/// A run written to disk, read front to back with one piece looked ahead.
struct Run {
    reader: BufReader<File>,
    path: PathBuf,
    next: Option<Placed>,
}

impl Run {
    fn advance(&mut self) -> Result<(), OutputError> {
        let mut b = [0u8; RECORD];
        self.next = match self.reader.read_exact(&mut b) {
            Ok(()) => Some(Placed {
                v: u32::from_le_bytes(b[0..4].try_into().expect("4 bytes")),
                slot: u32::from_le_bytes(b[4..8].try_into().expect("4 bytes")),
                nwh: u64::from_le_bytes(b[8..16].try_into().expect("8 bytes")),
                loc: b[16],
                seq: 0,
            }),
            Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => None,
            Err(source) => {
                return Err(OutputError::Io {
                    path: self.path.clone(),
                    source,
                })
            }
        };
        Ok(())
    }
}

/// The placed pieces of one scenario: pushed in placement order, read per
/// vehicle in increasing `v`.
pub(super) struct Placements {
    limit: usize,
    memory: Vec<Placed>,
    runs: Vec<Run>,
    scratch: Option<Scratch>,
    /// Position in `memory` once it is sorted for reading.
    cursor: usize,
}

impl Placements {
    /// An empty store that writes a run every `limit` pieces.
    pub(super) fn new(limit: usize) -> Self {
        Self {
            limit: limit.max(1),
            memory: Vec::new(),
            runs: Vec::new(),
            scratch: None,
            cursor: 0,
        }
    }

    /// Adds vehicle `v`'s next piece.
    pub(super) fn push(&mut self, v: u32, slot: u32, loc: u8, nwh: u64) -> Result<(), OutputError> {
        let seq = self.memory.len() as u32;
        self.memory.push(Placed {
            v,
            slot,
            nwh,
            seq,
            loc,
        });
        if self.memory.len() >= self.limit {
            self.write_run()?;
        }
        Ok(())
    }

    /// Number of runs written so far.
    #[cfg(test)]
    fn runs_written(&self) -> usize {
        self.runs.len()
    }

    /// Sorts what is in memory by vehicle, keeping the placement order.
    fn sort_memory(&mut self) {
        self.memory.sort_unstable_by_key(|p| (p.v, p.seq));
    }

    fn write_run(&mut self) -> Result<(), OutputError> {
        self.sort_memory();
        let scratch = match &mut self.scratch {
            Some(s) => s,
            None => self.scratch.insert(Scratch::new()?),
        };
        let path = scratch.dir.join(format!("run-{}.bin", self.runs.len()));
        let io_err = |source| OutputError::Io {
            path: path.clone(),
            source,
        };
        let mut w = BufWriter::new(File::create(&path).map_err(io_err)?);
        for p in &self.memory {
            let mut b = [0u8; RECORD];
            b[0..4].copy_from_slice(&p.v.to_le_bytes());
            b[4..8].copy_from_slice(&p.slot.to_le_bytes());
            b[8..16].copy_from_slice(&p.nwh.to_le_bytes());
            b[16] = p.loc;
            w.write_all(&b).map_err(io_err)?;
        }
        w.flush().map_err(io_err)?;
        drop(w);
        self.memory.clear();
        let reader = BufReader::new(File::open(&path).map_err(io_err)?);
        let mut run = Run {
            reader,
            path,
            next: None,
        };
        run.advance()?;
        self.runs.push(run);
        Ok(())
    }

    /// Ends the placement: what is left in memory is read from there.
    pub(super) fn finish(&mut self) {
        self.sort_memory();
        self.cursor = 0;
    }

    /// Appends vehicle `v`'s pieces, as (slot, location, nWh) in placement
    /// order, to `out`. Called with increasing `v` after [`Self::finish`].
    pub(super) fn take(
        &mut self,
        v: u32,
        out: &mut Vec<(u32, u8, u64)>,
    ) -> Result<(), OutputError> {
        for run in &mut self.runs {
            while let Some(p) = run.next.filter(|p| p.v == v) {
                out.push((p.slot, p.loc, p.nwh));
                run.advance()?;
            }
        }
        while let Some(p) = self.memory.get(self.cursor).filter(|p| p.v == v) {
            out.push((p.slot, p.loc, p.nwh));
            self.cursor += 1;
        }
        Ok(())
    }
}

/// The scratch folder of one store, removed with it.
struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    fn new() -> Result<Self, OutputError> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir =
            std::env::temp_dir().join(format!("evsweep-smart-{}-{nanos}", std::process::id()));
        fs::create_dir(&dir).map_err(|source| OutputError::Io {
            path: dir.clone(),
            source,
        })?;
        Ok(Self { dir })
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // Best effort: a folder left in the temporary directory is not output.
        let _ = fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pieces of 7 vehicles in a placement order that jumps between them
    /// (a deterministic shuffle: v = 3k mod 7), four per vehicle visit.
    fn placement() -> Vec<(u32, u32, u8, u64)> {
        (0..200u32)
            .map(|k| ((3 * k) % 7, k, (k % 3) as u8, u64::from(k) * 1_000_003))
            .collect()
    }

    /// Each vehicle's pieces as (slot, location, nWh).
    type PerVehicle = Vec<Vec<(u32, u8, u64)>>;

    /// What one list per vehicle (the store's contract) gives.
    fn per_vehicle(pieces: &[(u32, u32, u8, u64)]) -> PerVehicle {
        let mut out = vec![Vec::new(); 7];
        for &(v, slot, loc, nwh) in pieces {
            out[v as usize].push((slot, loc, nwh));
        }
        out
    }

    /// Each vehicle's pieces read back, the runs written and the size of
    /// the first run's file.
    fn read_back(limit: usize) -> (PerVehicle, usize, Option<u64>) {
        let mut s = Placements::new(limit);
        for (v, slot, loc, nwh) in placement() {
            s.push(v, slot, loc, nwh).unwrap();
        }
        s.finish();
        let first = s
            .scratch
            .as_ref()
            .map(|x| fs::metadata(x.dir.join("run-0.bin")).unwrap().len());
        let mut out = Vec::new();
        for v in 0..7 {
            let mut mine = Vec::new();
            s.take(v, &mut mine).unwrap();
            out.push(mine);
        }
        (out, s.runs_written(), first)
    }

    #[test]
    fn runs_on_disk_give_each_vehicle_its_pieces_in_placement_order() {
        let want = per_vehicle(&placement());
        // In memory only (no file), then 200 pieces in runs of 1, 13 and 64
        // (the last run partly in memory).
        for (limit, runs) in [(1000, 0), (64, 3), (13, 15), (1, 200)] {
            let (got, written, first) = read_back(limit);
            assert_eq!(got, want, "limit {limit}");
            assert_eq!(written, runs, "limit {limit}");
            // A run holds 17 bytes a piece; nothing is written below the limit.
            let want_first = (runs > 0).then_some((limit * RECORD) as u64);
            assert_eq!(first, want_first, "limit {limit}");
        }
    }

    #[test]
    fn the_scratch_folder_goes_with_the_store() {
        let mut s = Placements::new(2);
        for (v, slot, loc, nwh) in placement().into_iter().take(5) {
            s.push(v, slot, loc, nwh).unwrap();
        }
        let dir = s.scratch.as_ref().unwrap().dir.clone();
        assert!(dir.join("run-1.bin").is_file());
        drop(s);
        assert!(!dir.exists());
    }
}
