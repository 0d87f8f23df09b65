//! Property-based tests of the SSD and SSV readers on hostile input: random bytes, and the
//! bundled files mutated (bytes flipped, cut short, fragments spliced in, elements nested or
//! repeated). A reader must never panic, hang or overflow its stack: it returns a description or
//! an error with a message that names the file.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use ssp_system::{parse_ssd, parse_ssv};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sample(path: &str) -> String {
    std::fs::read_to_string(workspace().join(path)).unwrap()
}

/// Fragments that stress a reader: unbalanced tags, entities, namespaces, huge numbers, deep
/// nesting, attributes repeated.
const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "</ssd:System>",
    "<ssd:Component name=\"x\" source=\"../../etc/passwd\">",
    "&amp;&lt;&#0;&#xFFFFFFFF;&undefined;",
    "<![CDATA[ ]]>",
    "<?xml version=\"1.0\"?>",
    "<!DOCTYPE x [<!ENTITY a \"aaaaaaaaaa\">]>",
    "startTime=\"1e400\"",
    "stepSize=\"-0\"",
    "name=\"\" name=\"\"",
    "xmlns:ssd=\"urn:other\"",
    "<ssc:Real unit=\"furlong/fortnight\"/>",
    "<ssv:Real value=\"NaN\"/>",
    "<ssv:Integer value=\"99999999999999999999\"/>",
    "\u{0}\u{FFFD}\u{10FFFF}",
];

fn check_ssd(text: &str) {
    match parse_ssd(text, Path::new("fuzz.ssd"), Path::new(".")) {
        Ok(description) => {
            // Whatever is accepted is internally consistent enough to look at.
            let _ = description.components.len() + description.connections.len();
        }
        Err(e) => {
            let message = e.to_string();
            assert!(message.contains("fuzz.ssd"), "unlocated error: {message}");
        }
    }
}

fn check_ssv(text: &str) {
    match parse_ssv(text, Path::new("fuzz.ssv")) {
        Ok(set) => {
            let _ = set.parameters.len();
        }
        Err(e) => {
            let message = e.to_string();
            assert!(message.contains("fuzz.ssv"), "unlocated error: {message}");
        }
    }
}

/// A mutation of `text`: at a position, delete a range, insert a fragment, or flip a byte.
fn mutate(text: &str, edits: &[(usize, u8, usize)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(position, kind, amount) in edits {
        if bytes.is_empty() {
            break;
        }
        let at = position % bytes.len();
        match kind % 4 {
            0 => {
                let end = (at + amount % 64).min(bytes.len());
                bytes.drain(at..end);
            }
            1 => {
                let fragment = FRAGMENTS[amount % FRAGMENTS.len()].as_bytes();
                bytes.splice(at..at, fragment.iter().copied());
            }
            2 => bytes[at] ^= 1 << (amount % 8),
            _ => bytes.truncate(at),
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "\\PC{0,400}") {
        check_ssd(&text);
        check_ssv(&text);
    }

    #[test]
    fn mutated_bundled_systems_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 1..8),
        which in 0usize..2,
    ) {
        let text = sample(["systems/ce150-fisc.ssd", "systems/ce150-pid.ssd"][which]);
        check_ssd(&mutate(&text, &edits));
    }

    #[test]
    fn mutated_presets_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 1..8),
        which in 0usize..2,
    ) {
        let text = sample(["fmu-controller/resources/paper.ssv", "fmu-controller/resources/robust.ssv"][which]);
        check_ssv(&mutate(&text, &edits));
    }

    #[test]
    fn repeated_and_nested_elements_are_read_or_refused(
        depth in 0usize..600,
        repeats in 0usize..2000,
    ) {
        let nested = format!("{}{}", "<ssd:Elements>".repeat(depth), "</ssd:Elements>".repeat(depth));
        let text = sample("systems/ce150-fisc.ssd").replacen(
            "<ssd:Elements>",
            &format!("<ssd:Elements>{nested}{}", "<ssd:Connector name=\"c\" kind=\"input\"/>".repeat(repeats)),
            1,
        );
        check_ssd(&text);
    }
}

#[test]
fn the_bundled_files_read() {
    for file in ["systems/ce150-fisc.ssd", "systems/ce150-pid.ssd"] {
        parse_ssd(&sample(file), Path::new(file), Path::new(".")).unwrap();
    }
    for file in [
        "fmu-controller/resources/paper.ssv",
        "fmu-controller/resources/robust.ssv",
        "fmu-pid/resources/paper.ssv",
        "fmu-pid/resources/robust.ssv",
    ] {
        parse_ssv(&sample(file), Path::new(file)).unwrap();
    }
}
