//! Property tests of the recording readers: random bytes and random mutations of real UI-PRMD
//! files and of valid demonstration CSVs always end in a demonstration or a typed error, never a
//! panic (a panic fails the property), and an error names the file.
use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use psm::demo::recording::{read_any, ReadOptions};

/// A fresh file path for one case (tests and cases run in parallel).
fn temp_file(ext: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("psm-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("case{}.{ext}", N.fetch_add(1, Ordering::Relaxed)))
}

/// Reads `bytes` as a file with extension `ext`; Ok(()) for a demonstration or an error that
/// names the file, Err for an error that does not.
fn read_bytes(bytes: &[u8], ext: &str) -> Result<(), String> {
    let path = temp_file(ext);
    std::fs::write(&path, bytes).unwrap();
    let out = read_any(&path, &ReadOptions::default());
    let _ = std::fs::remove_file(&path);
    match out {
        Ok(d) => d.validate().map_err(|e| format!("a demonstration that fails its own validation: {e}")),
        Err(e) if e.to_string().contains(path.file_name().unwrap().to_str().unwrap()) => Ok(()),
        Err(e) => Err(format!("the error does not name the file: {e}")),
    }
}

/// The first `frames` lines of a real recording, as text.
fn uiprmd_text(frames: usize) -> String {
    let path = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap()).read_to_string(&mut text).unwrap();
    text.lines().take(frames).map(|l| format!("{l}\n")).collect()
}

/// A valid demonstration CSV (the real recording, as `correspond --export-csv` writes it).
fn csv_text() -> String {
    read_any(&psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION), &ReadOptions::default()).unwrap().to_csv()
}

/// One edit of a text: (kind, position, byte).
fn mutate(text: &str, edits: &[(u8, usize, u8)]) -> Vec<u8> {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for &(kind, at, byte) in edits {
        if lines.is_empty() {
            break;
        }
        let l = at % lines.len();
        match kind % 8 {
            0 => {
                lines.remove(l);
            }
            1 => {
                let copy = lines[l].clone();
                lines.insert(l, copy);
            }
            2 => {
                let mut b = lines[l].clone().into_bytes();
                if !b.is_empty() {
                    let i = at % b.len();
                    b[i] = byte;
                }
                lines[l] = String::from_utf8_lossy(&b).into_owned();
            }
            3 => lines[l] = lines[l].replacen(',', ",nan,", 1),
            4 => lines[l] = lines[l].replacen(',', ",1e308,", 1),
            5 => {
                let b = lines[l].as_bytes();
                let cut = at % (b.len() + 1);
                lines[l] = String::from_utf8_lossy(&b[..cut]).into_owned();
            }
            6 => lines[l] = lines[l].replace(|c: char| c.is_ascii_digit(), "0"),
            _ => lines.truncate(l),
        }
    }
    lines.join("\n").into_bytes()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4000), csv in any::<bool>()) {
        read_bytes(&bytes, if csv { "csv" } else { "txt" }).map_err(TestCaseError::fail)?;
    }

    #[test]
    fn mutated_uiprmd_files_never_panic(edits in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..6)) {
        let text = uiprmd_text(120);
        read_bytes(&mutate(&text, &edits), "txt").map_err(TestCaseError::fail)?;
    }

    #[test]
    fn mutated_csv_files_never_panic(edits in proptest::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..6)) {
        let text = csv_text();
        read_bytes(&mutate(&text, &edits), "csv").map_err(TestCaseError::fail)?;
    }
}

/// The unmutated inputs of the properties read as demonstrations, so the mutations start from
/// files the readers accept.
#[test]
fn the_unmutated_inputs_read() {
    for (bytes, ext) in [(uiprmd_text(120).into_bytes(), "txt"), (csv_text().into_bytes(), "csv")] {
        let path = temp_file(ext);
        std::fs::write(&path, &bytes).unwrap();
        let d = read_any(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{ext}: {e}"));
        assert!(d.len() >= 100, "{ext}: {} frames", d.len());
        let _ = std::fs::remove_file(&path);
    }
}
