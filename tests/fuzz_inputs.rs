//! Input fuzzing: valid sweep specs, vehicle TOMLs, cycle and profile
//! CSVs, mutated byte by byte and field by field, through the binary.
//! Whatever the input, evsweep never panics or hangs: it ends with exit 0,
//! or exit 2 and an `error: …` message.

use crate::common::root;
use proptest::prelude::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// One mutation: `(kind, position, choice, byte)`; positions and choices
/// are taken modulo what the text offers.
type Mutation = (u8, usize, usize, u8);

/// Values that probe validation: empty, out of range, not finite, wrong
/// type, huge, structured where a scalar belongs and the reverse.
const TOKENS: &[&str] = &[
    "",
    "-1",
    "0",
    "1e309",
    "-1e308",
    "nan",
    "inf",
    "\"\"",
    "\"x\"",
    "[]",
    "{}",
    "[1, \"a\"]",
    "true",
    "18446744073709551616",
    "{ from = 1, to = 0, step = 0 }",
    "{ from = 0, to = 1e12, count = 1000000000 }",
    "0x10",
    "1,2",
    " 5",
    "\"5\"",
];

fn mutate(text: &str, muts: &[Mutation]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for &(kind, pos, choice, byte) in muts {
        if b.is_empty() {
            b.push(byte);
            continue;
        }
        let at = pos % b.len();
        match kind % 8 {
            0 => b[at] ^= 1 << (byte % 8),
            1 => {
                b.remove(at);
            }
            2 => b.insert(at, byte),
            3 => b.truncate(at),
            // Structure: a line's value (after `=` or a `,`) replaced by a token.
            4 | 5 => {
                let s = String::from_utf8_lossy(&b).into_owned();
                let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
                let l = at % lines.len().max(1);
                if let Some(line) = lines.get_mut(l) {
                    let token = TOKENS[choice % TOKENS.len()];
                    let cut = line.find('=').map(|i| i + 1).or_else(|| line.rfind(','));
                    match cut {
                        Some(i) => {
                            line.truncate(i + usize::from(line.as_bytes()[i..].starts_with(b",")));
                            line.push_str(token);
                        }
                        None => *line = token.to_string(),
                    }
                }
                b = (lines.join("\n") + "\n").into_bytes();
            }
            // A line deleted or duplicated.
            _ => {
                let s = String::from_utf8_lossy(&b).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                let l = at % lines.len().max(1);
                if l < lines.len() {
                    if kind % 8 == 6 {
                        lines.remove(l);
                    } else {
                        let dup = lines[choice % lines.len()];
                        lines.insert(l, dup);
                    }
                }
                b = (lines.join("\n") + "\n").into_bytes();
            }
        }
    }
    b
}

/// Runs the binary in `dir` and checks its ending. The 300 s bound only
/// turns a hang into a failure naming the input; it asserts no speed (a
/// run takes well under a second).
fn check_ends_well(dir: &Path, args: &[&str], input: &[u8]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_evsweep"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            panic!(
                "{args:?} hangs on input:\n{}",
                String::from_utf8_lossy(input)
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    match o.status.code() {
        Some(0) => {}
        Some(2) => assert!(
            err.starts_with("error: ") && err.trim().len() > "error: ".len(),
            "{args:?}: exit 2 without a message: {err:?}"
        ),
        code => panic!(
            "{args:?} ended with {code:?} ({:?}) on input:\n{}\nstderr: {err}",
            o.status,
            String::from_utf8_lossy(input)
        ),
    }
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    proptest::collection::vec(
        (any::<u8>(), any::<usize>(), any::<usize>(), any::<u8>()),
        1..4,
    )
}

/// A 20-second cycle: the trips stay short.
const CYCLE: &str =
    "time_s,speed_kmh\n0,0\n2,8\n4,16\n6,24\n8,30\n10,30\n12,30\n14,24\n16,14\n18,6\n20,0\n";
const PROFILE: &str = "distance_m,elevation_m\n0,400\n50,401.5\n100,403\n150,402\n200,400\n";

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn mutated_sweep_specs_end_with_0_or_2(
        which in 0usize..3,
        muts in mutations(),
    ) {
        let base = ["tests/data/small-sweep.toml", "sweeps/paper-2021.toml", "sweeps/technology.toml"][which];
        let text = std::fs::read_to_string(root().join(base)).unwrap();
        let input = mutate(&text, &muts);
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("spec.toml");
        std::fs::write(&spec, &input).unwrap();
        let spec = spec.to_string_lossy().into_owned();
        check_ends_well(&root(), &["expand", &spec, "--max-cells", "100000"], &input);
    }

    #[test]
    fn mutated_vehicle_files_end_with_0_or_2(
        truck in any::<bool>(),
        muts in mutations(),
    ) {
        let name = if truck { "small_truck" } else { "small_car" };
        let text = evsweep::model::vehicle::preset_text(name).unwrap();
        let input = mutate(text, &muts);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("v.toml"), &input).unwrap();
        std::fs::write(dir.path().join("c.csv"), CYCLE).unwrap();
        check_ends_well(dir.path(), &["trip", "--vehicle-file", "v.toml", "--cycle", "c.csv", "--json"], &input);
    }

    #[test]
    fn mutated_cycle_files_end_with_0_or_2(muts in mutations()) {
        let input = mutate(CYCLE, &muts);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("c.csv"), &input).unwrap();
        check_ends_well(dir.path(), &["trip", "--cycle", "c.csv", "--json"], &input);
    }

    #[test]
    fn mutated_profile_files_end_with_0_or_2(muts in mutations()) {
        let input = mutate(PROFILE, &muts);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("c.csv"), CYCLE).unwrap();
        std::fs::write(dir.path().join("p.csv"), &input).unwrap();
        check_ends_well(dir.path(), &["trip", "--cycle", "c.csv", "--profile", "p.csv", "--json"], &input);
    }
}

#[test]
fn mutations_change_the_text() {
    // The fuzzer's own check: each kind of mutation does something.
    let t = "a = 1\nb = 2\n";
    for kind in 0..8u8 {
        assert_ne!(
            mutate(t, &[(kind, 3, 1, b'x')]),
            t.as_bytes(),
            "kind {kind}"
        );
    }
    assert_eq!(mutate("a = 1\n", &[(4, 0, 1, 0)]), b"a =-1\n");
}
