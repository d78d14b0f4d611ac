//! The fuzz targets' corpora (fuzz/corpus/<target>/, and any crash they once found,
//! kept there) replayed through the same entry points: every input returns without a
//! panic. The fuzzers themselves run with nightly (`cargo +nightly fuzz run <target>`).
use std::path::Path;

#[test]
fn every_corpus_input_returns_without_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus");
    let mut replayed = 0;
    for (name, target) in wirebend::fuzzing::TARGETS {
        let dir = root.join(name);
        let entries =
            std::fs::read_dir(&dir).unwrap_or_else(|_| panic!("{} exists", dir.display()));
        for entry in entries {
            let path = entry.unwrap().path();
            // A running fuzzer may replace corpus files while this reads them.
            let Ok(data) = std::fs::read(&path) else {
                continue;
            };
            let outcome = std::panic::catch_unwind(|| target(&data));
            assert!(outcome.is_ok(), "{name}: {} panicked", path.display());
            replayed += 1;
        }
    }
    assert!(replayed >= 12, "only {replayed} corpus inputs");
}
