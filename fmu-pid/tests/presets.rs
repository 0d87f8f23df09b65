//! The presets: the `.ssv` files in `resources/` and the Rust tables say the same, name real
//! parameters, and do what they are documented to do.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

use fmi_export::{Causality, Model, StateWriter, Value};
use fmu_pid::PidFmu;
use fmu_pid::presets::{PRESETS, preset, preset_names};

const SSV_NAMESPACE: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

fn ssv_text(name: &str) -> String {
    let path = format!("{}/resources/{name}.ssv", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The value of `attribute="..."` in `element` (the text of one start tag).
fn attribute<'a>(element: &'a str, attribute: &str) -> Option<&'a str> {
    let key = format!(" {attribute}=\"");
    let start = element.find(&key)? + key.len();
    let end = start + element[start..].find('"')?;
    Some(&element[start..end])
}

/// A minimal reader of SSP 1.0 parameter-value files holding only Reals: the set's name and
/// every `<ssv:Parameter name="..."><ssv:Real value="..."/></ssv:Parameter>`, in order.
fn parse_ssv(text: &str) -> (String, Vec<(String, f64)>) {
    let set_start = text.find("<ssv:ParameterSet").expect("no ParameterSet");
    let set_tag = &text[set_start..set_start + text[set_start..].find('>').unwrap()];
    assert_eq!(attribute(set_tag, "xmlns:ssv"), Some(SSV_NAMESPACE));
    assert_eq!(attribute(set_tag, "version"), Some("1.0"));
    let set_name = attribute(set_tag, "name").expect("unnamed set").to_string();
    let mut parameters = Vec::new();
    let mut rest = &text[set_start..];
    while let Some(start) = rest.find("<ssv:Parameter ") {
        rest = &rest[start..];
        let end = rest.find("</ssv:Parameter>").expect("unclosed Parameter");
        let element = &rest[..end];
        let open_tag = &element[..element.find('>').unwrap()];
        let name = attribute(open_tag, "name").expect("unnamed Parameter");
        let typed = element[element.find('>').unwrap() + 1..].trim_start();
        assert!(typed.starts_with("<ssv:Real "), "not a Real: {element}");
        let value = attribute(typed, "value")
            .expect("no value")
            .parse()
            .unwrap();
        parameters.push((name.to_string(), value));
        rest = &rest[end..];
    }
    (set_name, parameters)
}

#[test]
fn ssv_files_and_rust_presets_agree() {
    let names: Vec<&str> = preset_names().collect();
    assert_eq!(names, ["paper", "robust"]);
    for name in names {
        let text = ssv_text(name);
        let (set_name, from_file) = parse_ssv(&text);
        assert_eq!(set_name, name);
        // Guard against a reader that silently skips entries: count the elements independently.
        assert_eq!(text.matches("<ssv:Parameter ").count(), from_file.len());
        let from_rust: Vec<(String, f64)> = preset(name)
            .unwrap()
            .iter()
            .map(|&(n, v)| (n.to_string(), v))
            .collect();
        assert_eq!(
            from_file, from_rust,
            "{name}.ssv and preset({name:?}) differ"
        );
    }
    assert!(preset("aggressive").is_none());
}

#[test]
fn presets_name_settable_real_parameters() {
    for preset in PRESETS {
        for &(name, _) in preset.values {
            let variable = PidFmu::declaration()
                .variables
                .iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("{}: no variable {name}", preset.name));
            assert_eq!(variable.causality, Causality::Parameter, "{name}");
            assert!(
                matches!(variable.value, Value::Real { set: Some(_), .. }),
                "{name}"
            );
        }
    }
}

fn saved(model: &PidFmu) -> Vec<u8> {
    let mut writer = StateWriter::new();
    fmi_export::variables::save_model(model, &mut writer);
    writer.into_bytes()
}

#[test]
fn paper_is_the_defaults_and_robust_only_lifts_u2_min() {
    let mut model = PidFmu::new();
    let defaults = saved(&model);
    model.apply_preset("paper").unwrap();
    assert_eq!(
        saved(&model),
        defaults,
        "paper on a fresh model changes nothing"
    );
    model.apply_preset("robust").unwrap();
    model.validate().unwrap();
    let mut expected = *PidFmu::new().config();
    expected.phi.u_min = -0.4455;
    assert_eq!(*model.config(), expected);
    model.apply_preset("paper").unwrap();
    assert_eq!(saved(&model), defaults, "paper restores after robust");
    assert!(model.apply_preset("nonexistent").is_err());
}
