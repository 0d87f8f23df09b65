//! The presets: the `.ssv` files in `resources/` and the Rust tables say the same, name real
//! parameters of the right type, and do what docs/model.md says.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

use fmi_export::{Causality, Model, StateWriter, Value};
use fmu_controller::FiscFmu;
use fmu_controller::presets::{PRESETS, PresetValue, preset, preset_names};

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

/// A minimal reader of SSP 1.0 parameter-value files: the set's name and every
/// `<ssv:Parameter name="..."><ssv:TYPE value="..."/></ssv:Parameter>`, in order.
fn parse_ssv(text: &str) -> (String, Vec<(String, PresetValue)>) {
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
        let name = attribute(open_tag, "name")
            .expect("unnamed Parameter")
            .to_string();
        let typed = &element[element.find('>').unwrap() + 1..];
        let value_text = attribute(typed, "value").expect("no value");
        let value = if typed.trim_start().starts_with("<ssv:Real ") {
            PresetValue::Real(value_text.parse().unwrap())
        } else if typed.trim_start().starts_with("<ssv:Integer ") {
            PresetValue::Integer(value_text.parse().unwrap())
        } else if typed.trim_start().starts_with("<ssv:Boolean ") {
            PresetValue::Boolean(value_text.parse().unwrap())
        } else {
            panic!("unsupported value element in {element}");
        };
        parameters.push((name, value));
        rest = &rest[end..];
    }
    (set_name, parameters)
}

#[test]
fn ssv_files_and_rust_presets_agree() {
    let names: Vec<&str> = preset_names().collect();
    assert_eq!(names, ["paper", "robust", "tuned"]);
    for name in names {
        let (set_name, from_file) = parse_ssv(&ssv_text(name));
        assert_eq!(set_name, name);
        let from_rust: Vec<(String, PresetValue)> = preset(name)
            .unwrap()
            .iter()
            .map(|&(n, v)| (n.to_string(), v))
            .collect();
        assert_eq!(
            from_file, from_rust,
            "{name}.ssv and presets::preset({name:?}) differ"
        );
    }
    assert!(preset("aggressive").is_none());
}

#[test]
fn the_ssv_reader_sees_every_parameter_element() {
    // Guard against a reader that silently skips entries: count the elements independently.
    for preset in PRESETS {
        let text = ssv_text(preset.name);
        assert_eq!(text.matches("<ssv:Parameter ").count(), preset.values.len());
        assert_eq!(parse_ssv(&text).1.len(), preset.values.len());
    }
}

#[test]
fn presets_name_settable_parameters_of_their_type() {
    for preset in PRESETS {
        for &(name, value) in preset.values {
            let variable = FiscFmu::declaration()
                .variables
                .iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("{}: no variable {name}", preset.name));
            assert_eq!(variable.causality, Causality::Parameter, "{name}");
            let type_matches = matches!(
                (&variable.value, value),
                (Value::Real { set: Some(_), .. }, PresetValue::Real(_))
                    | (Value::Integer { set: Some(_), .. }, PresetValue::Integer(_))
                    | (
                        Value::Enumeration { set: Some(_), .. },
                        PresetValue::Integer(_)
                    )
                    | (Value::Boolean { set: Some(_), .. }, PresetValue::Boolean(_))
            );
            assert!(type_matches, "{}: {name} has another type", preset.name);
        }
    }
}

fn saved(model: &FiscFmu) -> Vec<u8> {
    let mut writer = StateWriter::new();
    fmi_export::variables::save_model(model, &mut writer);
    writer.into_bytes()
}

#[test]
fn paper_preset_is_the_defaults() {
    let mut model = FiscFmu::new();
    let defaults = saved(&model);
    model.apply_preset("paper").unwrap();
    assert_eq!(
        saved(&model),
        defaults,
        "applying paper to a fresh model changes nothing"
    );
}

#[test]
fn robust_preset_sets_w_2_and_the_tail_limit_and_paper_restores() {
    let mut model = FiscFmu::new();
    model.apply_preset("robust").unwrap();
    model.validate().unwrap();
    let config = &model.controller().config;
    assert_eq!(config.hs.law.switching.w, 2.0);
    assert_eq!(config.vs.law.switching.w, 2.0);
    assert_eq!(config.vs.law.u_min, -0.4455);
    // Everything else stays at the defaults.
    let mut expected = fmu_controller::ControllerConfig::default();
    expected.hs.law.switching.w = 2.0;
    expected.vs.law.switching.w = 2.0;
    expected.vs.law.u_min = -0.4455;
    assert_eq!(*config, expected);
    model.apply_preset("paper").unwrap();
    assert_eq!(saved(&model), saved(&FiscFmu::new()));
    assert!(model.apply_preset("nonexistent").is_err());
}

#[test]
fn tuned_preset_sets_what_the_tuning_found_and_validates() {
    let mut model = FiscFmu::new();
    model.apply_preset("tuned").unwrap();
    model.validate().unwrap();
    let config = &model.controller().config;
    let values = preset("tuned").unwrap();
    let value = |name: &str| match values.iter().find(|(n, _)| *n == name).unwrap().1 {
        PresetValue::Real(v) => v,
        other => panic!("{other:?}"),
    };
    assert_eq!(config.hs.law.switching.w, value("W_h"));
    assert_eq!(config.vs.law.switching.w, value("W_v"));
    assert_eq!(config.vs.law.u_min, value("u2_min"));
    // Applying paper after it restores the defaults of what paper lists; the surfaces' weights
    // are not in paper, so a fresh model is the way back to them.
    model.apply_preset("paper").unwrap();
    assert_eq!(model.controller().config.hs.law.switching.w, 1.0);
}
