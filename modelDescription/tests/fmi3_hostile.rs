//! FMI 3.0 model descriptions under hostile and random input: every text reads or fails with a
//! message and a line, never a panic; what reads can be checked and written and reads back;
//! deep nesting, huge attribute lists, huge arrays and long lists cost linear time and no more
//! memory than the document. Any description the writer can represent reads back equal.
//!
//! Speed is not asserted as wall-clock: the large cases are sized so that a quadratic reader or
//! checker would not finish in any reasonable test time.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod fmi3_support;

use std::fmt::Write as _;
use std::thread;

use fmi3_support::*;
use model_description::fmi3::*;
use model_description::{MAX_NESTING_DEPTH, ReadErrorKind};
use proptest::prelude::*;
use proptest::sample::Index;

const HEAD: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"m\" instantiationToken=\"t\">\n  <CoSimulation modelIdentifier=\"m\"/>\n";

fn on_small_stack<T: Send + 'static>(read: impl FnOnce() -> T + Send + 'static) -> T {
    thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(read)
        .unwrap()
        .join()
        .unwrap()
}

fn document(variables: &str, structure: &str) -> String {
    format!(
        "{HEAD}  <ModelVariables>\n    <Float64 name=\"time\" valueReference=\"0\" causality=\"independent\"/>\n{variables}  </ModelVariables>\n  <ModelStructure>\n{structure}  </ModelStructure>\n</fmiModelDescription>\n"
    )
}

#[test]
fn a_million_nested_elements_are_a_clear_error_not_a_stack_overflow() {
    let mut xml = String::from(HEAD);
    xml.push_str("  <ModelVariables>\n<Float64 name=\"x\" valueReference=\"1\">");
    xml.push_str(&"<a>".repeat(1_000_000));
    xml.push_str(&"</a>".repeat(1_000_000));
    xml.push_str("</Float64></ModelVariables></fmiModelDescription>");
    let error = on_small_stack(move || ModelDescription::from_xml(&xml).unwrap_err());
    assert_eq!(
        error.kind(),
        &ReadErrorKind::TooDeep {
            limit: MAX_NESTING_DEPTH
        }
    );
    assert_eq!(error.line(), Some(5));
}

#[test]
fn huge_elements_and_lists_read_in_linear_time() {
    // 200,000 distinct attributes on one variable (quick-xml's own duplicate check is quadratic).
    let mut attributes = String::new();
    for index in 0..200_000 {
        write!(attributes, " vendor{index}=\"{index}\"").unwrap();
    }
    let xml = document(
        &format!("    <Float64 name=\"x\" valueReference=\"1\"{attributes}/>\n"),
        "",
    );
    let md = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.model_variables.len(), 2);
    let xml = xml.replacen(" vendor199999=", " vendor0=", 1);
    let error = ModelDescription::from_xml(&xml).unwrap_err();
    assert!(error.to_string().contains("duplicate"), "{error}");

    // A start list of a million values and an array of a million elements.
    let start = vec!["0.5"; 1_000_000].join(" ");
    let xml = document(
        &format!(
            "    <Float64 name=\"p\" valueReference=\"1\" causality=\"parameter\" start=\"{start}\"><Dimension start=\"1000\"/><Dimension start=\"1000\"/></Float64>\n"
        ),
        "",
    );
    let md = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(md.model_variables[1].kind.start_count(), 1_000_000);
    let problems = md.check();
    assert!(errors(&problems).is_empty(), "{}", listing(&problems));

    // 100,000 variables and their structure, each output depending on every tenth input.
    let mut variables = String::new();
    let mut structure = String::new();
    for index in 1..=50_000u32 {
        writeln!(variables, "    <Float64 name=\"u{index}\" valueReference=\"{index}\" causality=\"input\" start=\"0\"/>").unwrap();
        let output = 100_000 + index;
        writeln!(
            variables,
            "    <Float64 name=\"y{index}\" valueReference=\"{output}\" causality=\"output\"/>"
        )
        .unwrap();
        let dependencies: Vec<String> = (1..=index.min(10)).map(|d| d.to_string()).collect();
        writeln!(
            structure,
            "    <Output valueReference=\"{output}\" dependencies=\"{}\"/>",
            dependencies.join(" ")
        )
        .unwrap();
        writeln!(
            structure,
            "    <InitialUnknown valueReference=\"{output}\"/>"
        )
        .unwrap();
    }
    let md = ModelDescription::from_xml(&document(&variables, &structure)).unwrap();
    assert_eq!(md.model_variables.len(), 100_001);
    assert!(md.check().is_empty());
}

#[test]
fn arrays_whose_size_would_exhaust_memory_are_errors_not_allocations() {
    // 2^64 - 1 elements in one dimension, and dimensions whose product overflows u64.
    for dimensions in [
        "<Dimension start=\"18446744073709551615\"/>".to_owned(),
        "<Dimension start=\"4294967296\"/><Dimension start=\"4294967296\"/>".to_owned(),
        "<Dimension valueReference=\"2\"/>".to_owned(),
    ] {
        let xml = document(
            &format!(
                "    <UInt64 name=\"n\" valueReference=\"2\" causality=\"structuralParameter\" variability=\"fixed\" start=\"18446744073709551615\"/>\n    <Float64 name=\"y\" valueReference=\"1\" causality=\"output\">{dimensions}</Float64>\n"
            ),
            "    <Output valueReference=\"1\"/>\n    <InitialUnknown valueReference=\"1\"/>\n",
        );
        let md = ModelDescription::from_xml(&xml).unwrap();
        let problems = md.check();
        assert!(
            problems
                .iter()
                .any(|p| p.rule == Rule::Dimension && p.is_error()),
            "{dimensions}: {}",
            listing(&problems)
        );
        let y = md.variable_by_name("y").unwrap();
        let error = md
            .dimension_sizes(
                y,
                |vr| md.variable_by_value_reference(vr),
                MAX_ARRAY_ELEMENTS,
            )
            .unwrap_err();
        assert_eq!(
            error,
            DimensionError::TooLarge {
                limit: MAX_ARRAY_ELEMENTS
            }
        );
    }
}

static PIECES: [&str; 30] = [
    "<",
    ">",
    "/>",
    "</",
    "\"",
    "'",
    "=",
    " ",
    "\n",
    "&",
    "&amp;",
    "&#0;",
    "<a>",
    "</a>",
    "<!--",
    "-->",
    "<![CDATA[x]]>",
    " name=\"d\"",
    " x=\"1\" x=\"2\"",
    " valueReference=\"7\"",
    " dependencies=\"1 2\"",
    "<Dimension start=\"3\"/>",
    "<Dimension valueReference=\"1\"/>",
    "<Float64 name=\"z\" valueReference=\"9\"/>",
    "<Start value=\"zz\"/>",
    "<Output valueReference=\"4294967295\"/>",
    " start=\"1 2 3\"",
    "NaN",
    "-1",
    "1e999",
];

#[derive(Clone, Debug)]
enum Mutation {
    Insert(Index, &'static str),
    Delete(Index, usize),
    Copy(Index, usize, Index),
    SetByte(Index, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<Index>(), proptest::sample::select(&PIECES[..]))
            .prop_map(|(at, piece)| Mutation::Insert(at, piece)),
        (any::<Index>(), 1..64usize).prop_map(|(at, length)| Mutation::Delete(at, length)),
        (any::<Index>(), 1..200usize, any::<Index>())
            .prop_map(|(from, length, to)| Mutation::Copy(from, length, to)),
        (any::<Index>(), any::<u8>()).prop_map(|(at, byte)| Mutation::SetByte(at, byte)),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for mutation in mutations {
        let len = bytes.len();
        match mutation {
            Mutation::Insert(at, piece) => {
                let at = at.index(len + 1);
                bytes.splice(at..at, piece.bytes());
            }
            Mutation::Delete(at, length) if len > 0 => {
                let at = at.index(len);
                bytes.drain(at..(at + length).min(len));
            }
            Mutation::Copy(from, length, to) if len > 0 => {
                let from = from.index(len);
                let part = bytes[from..(from + length).min(len)].to_vec();
                let to = to.index(len + 1);
                bytes.splice(to..to, part);
            }
            Mutation::SetByte(at, byte) if len > 0 => bytes[at.index(len)] = *byte,
            _ => {}
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// What any input must give: an error naming the file, on a line of the document; or a
/// description that can be checked and written, and whose writing reads back and writes again
/// to the same text.
fn read_anything(text: &str) -> Result<(), TestCaseError> {
    match ModelDescription::from_xml(text) {
        Ok(md) => {
            let _ = md.check();
            let written = md.to_xml();
            let again = ModelDescription::from_xml(&written)
                .map_err(|error| TestCaseError::fail(format!("{error}\n{written}")))?;
            let _ = again.check();
            prop_assert_eq!(again.to_xml(), written);
        }
        Err(error) => {
            let message = error.to_string();
            prop_assert!(message.starts_with("modelDescription.xml"), "{}", message);
            if let Some(line) = error.line() {
                let lines = text.bytes().filter(|&byte| byte == b'\n').count() + 1;
                prop_assert!(
                    (1..=lines).contains(&usize::try_from(line).unwrap()),
                    "{}",
                    message
                );
            }
        }
    }
    Ok(())
}

/// The Reference FMUs' model descriptions and the rich example, read once.
fn samples() -> &'static [String] {
    static SAMPLES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    SAMPLES.get_or_init(|| {
        let mut samples: Vec<String> = reference_model_descriptions()
            .into_iter()
            .map(|(_, xml)| xml)
            .collect();
        samples.push(rich_example().to_xml());
        samples
    })
}

// ---- Any representable description round-trips ---------------------------------------------

fn text() -> impl Strategy<Value = String> {
    "[ -~\t\n\u{e9}\u{1F600}]{0,12}"
}

fn name() -> impl Strategy<Value = String> {
    "[a-z][a-z0-9_.]{0,6}"
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |value| value.is_finite()),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
        Just(0.1),
    ]
}

fn finite32() -> impl Strategy<Value = f32> {
    any::<f32>().prop_filter("finite", |value| value.is_finite())
}

fn float_attributes<T: std::fmt::Debug + Clone + 'static, S: Strategy<Value = T> + 'static>(
    value: fn() -> S,
) -> impl Strategy<Value = FloatAttributes<T>> {
    (
        proptest::option::of(name()),
        proptest::option::of(name()),
        proptest::option::of(name()),
        any::<bool>(),
        any::<bool>(),
        proptest::option::of(value()),
        proptest::option::of(value()),
        proptest::option::of(value()),
    )
        .prop_map(
            |(quantity, unit, display_unit, relative_quantity, unbounded, min, max, nominal)| {
                FloatAttributes {
                    quantity,
                    unit,
                    display_unit,
                    relative_quantity,
                    unbounded,
                    min,
                    max,
                    nominal,
                }
            },
        )
}

fn integer<T: std::fmt::Debug + Clone + Arbitrary + 'static>()
-> impl Strategy<Value = IntegerVariable<T>> {
    (
        proptest::option::of(name()),
        proptest::option::of(any::<T>()),
        proptest::option::of(any::<T>()),
        proptest::collection::vec(any::<T>(), 0..3),
    )
        .prop_map(|(quantity, min, max, start)| IntegerVariable {
            attributes: IntegerAttributes { quantity, min, max },
            start,
        })
}

fn clock() -> impl Strategy<Value = ClockAttributes> {
    (
        any::<bool>(),
        proptest::option::of(any::<u32>()),
        proptest::sample::select(&IntervalVariability::ALL[..]),
        proptest::option::of(finite32()),
        any::<bool>(),
        proptest::option::of(any::<u64>()),
    )
        .prop_map(
            |(
                can_be_deactivated,
                priority,
                interval_variability,
                interval_decimal,
                supports_fraction,
                resolution,
            )| {
                ClockAttributes {
                    can_be_deactivated,
                    priority,
                    interval_variability,
                    interval_decimal,
                    shift_decimal: None,
                    supports_fraction,
                    resolution,
                    interval_counter: resolution,
                    shift_counter: None,
                }
            },
        )
}

fn kind() -> impl Strategy<Value = VariableKind> {
    prop_oneof![
        (
            float_attributes(finite),
            proptest::collection::vec(finite(), 0..4),
            proptest::option::of(any::<u32>()),
            any::<bool>()
        )
            .prop_map(
                |(attributes, start, derivative, reinit)| VariableKind::Float64(FloatVariable {
                    attributes,
                    start,
                    derivative,
                    reinit
                })
            ),
        (
            float_attributes(finite32),
            proptest::collection::vec(finite32(), 0..4)
        )
            .prop_map(|(attributes, start)| VariableKind::Float32(FloatVariable {
                attributes,
                start,
                derivative: None,
                reinit: false
            })),
        integer::<i8>().prop_map(VariableKind::Int8),
        integer::<u8>().prop_map(VariableKind::UInt8),
        integer::<i16>().prop_map(VariableKind::Int16),
        integer::<u16>().prop_map(VariableKind::UInt16),
        integer::<i32>().prop_map(VariableKind::Int32),
        integer::<u32>().prop_map(VariableKind::UInt32),
        integer::<i64>().prop_map(VariableKind::Int64),
        integer::<u64>().prop_map(VariableKind::UInt64),
        integer::<i64>().prop_map(VariableKind::Enumeration),
        proptest::collection::vec(any::<bool>(), 0..3)
            .prop_map(|start| VariableKind::Boolean { start }),
        proptest::collection::vec(text(), 0..3).prop_map(|start| VariableKind::String { start }),
        (
            proptest::option::of(name()),
            proptest::option::of(any::<u64>()),
            proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..6), 0..3)
        )
            .prop_map(|(mime_type, max_size, start)| VariableKind::Binary {
                attributes: BinaryAttributes {
                    mime_type,
                    max_size
                },
                start
            }),
        clock().prop_map(VariableKind::Clock),
    ]
}

fn variable_strategy() -> impl Strategy<Value = Variable> {
    (
        (
            name(),
            any::<u32>(),
            proptest::option::of(text()),
            proptest::sample::select(&Causality::ALL[..]),
        ),
        (
            proptest::option::of(proptest::sample::select(&Variability::ALL[..])),
            proptest::option::of(any::<bool>()),
            proptest::option::of(proptest::collection::vec(any::<u32>(), 0..3)),
            proptest::option::of(name()),
            proptest::option::of(proptest::sample::select(&Initial::ALL[..])),
            proptest::option::of(any::<bool>()),
            proptest::option::of(any::<u32>()),
        ),
        proptest::collection::vec(
            (
                proptest::option::of(any::<u64>()),
                proptest::option::of(any::<u32>()),
            ),
            0..3,
        ),
        proptest::collection::vec(
            (
                name(),
                proptest::option::of(text()),
                proptest::option::of(name()),
            ),
            0..2,
        ),
        kind(),
    )
        .prop_map(
            |(
                (name, value_reference, description, causality),
                (
                    variability,
                    multiple,
                    clocks,
                    declared_type,
                    initial,
                    intermediate_update,
                    previous,
                ),
                dimensions,
                aliases,
                kind,
            )| {
                let floating = matches!(kind, VariableKind::Float32(_) | VariableKind::Float64(_));
                Variable {
                    name,
                    value_reference,
                    description,
                    causality,
                    variability,
                    can_handle_multiple_set_per_time_instant: multiple,
                    clocks,
                    declared_type,
                    initial,
                    intermediate_update,
                    previous,
                    dimensions: dimensions
                        .into_iter()
                        .map(|(start, value_reference)| Dimension {
                            start,
                            value_reference,
                        })
                        .collect(),
                    aliases: aliases
                        .into_iter()
                        .map(|(name, description, display_unit)| Alias {
                            name,
                            description,
                            // The writer keeps display units of float aliases only.
                            display_unit: display_unit.filter(|_| floating),
                        })
                        .collect(),
                    kind,
                }
            },
        )
}

fn unknown_strategy() -> impl Strategy<Value = Unknown> {
    (
        any::<u32>(),
        proptest::option::of(proptest::collection::vec(any::<u32>(), 0..3)),
        proptest::option::of(proptest::collection::vec(
            proptest::sample::select(&["dependent", "constant", "fixed"][..]),
            0..3,
        )),
    )
        .prop_map(|(value_reference, dependencies, kinds)| Unknown {
            value_reference,
            dependencies,
            dependencies_kind: kinds.map(|kinds| kinds.into_iter().map(str::to_owned).collect()),
        })
}

fn description_strategy() -> impl Strategy<Value = ModelDescription> {
    (
        (
            name(),
            text(),
            proptest::option::of(text()),
            proptest::option::of(proptest::sample::select(&["flat", "structured"][..])),
        ),
        (
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            proptest::option::of(finite()),
            any::<u32>(),
        ),
        proptest::collection::vec(variable_strategy(), 0..8),
        proptest::collection::vec(unknown_strategy(), 0..5),
        proptest::collection::vec(
            (
                name(),
                proptest::collection::vec((name(), finite(), finite(), any::<bool>()), 0..2),
            ),
            0..2,
        ),
    )
        .prop_map(
            |(
                (model_name, token, description, convention),
                (me, cs, se, fixed_step, order),
                model_variables,
                unknowns,
                units,
            )| {
                let interface = |id: &str| InterfaceAttributes {
                    model_identifier: id.to_owned(),
                    can_get_and_set_fmu_state: me,
                    ..InterfaceAttributes::default()
                };
                let mut structure = ModelStructure::default();
                for (position, unknown) in unknowns.into_iter().enumerate() {
                    match position % 5 {
                        0 => structure.outputs.push(unknown),
                        1 => structure.continuous_state_derivatives.push(unknown),
                        2 => structure.clocked_states.push(unknown),
                        3 => structure.initial_unknowns.push(unknown),
                        _ => structure.event_indicators.push(unknown),
                    }
                }
                ModelDescription {
                    fmi_version: "3.0".to_owned(),
                    model_name,
                    instantiation_token: token,
                    description,
                    variable_naming_convention: convention.map(str::to_owned),
                    model_exchange: me.then(|| ModelExchange {
                        interface: interface("m"),
                        needs_completed_integrator_step: cs,
                        provides_evaluate_discrete_states: se,
                    }),
                    co_simulation: cs.then(|| CoSimulation {
                        interface: interface("c"),
                        fixed_internal_step_size: fixed_step,
                        max_output_derivative_order: order,
                        has_event_mode: se,
                        ..CoSimulation::default()
                    }),
                    scheduled_execution: se.then(|| ScheduledExecution {
                        interface: interface("s"),
                    }),
                    unit_definitions: units
                        .into_iter()
                        .map(|(name, displays)| Unit {
                            name,
                            base_unit: Some(BaseUnit {
                                m: 1,
                                factor: 2.0,
                                ..BaseUnit::default()
                            }),
                            display_units: displays
                                .into_iter()
                                .map(|(name, factor, offset, inverse)| DisplayUnit {
                                    name,
                                    factor,
                                    offset,
                                    inverse,
                                })
                                .collect(),
                        })
                        .collect(),
                    model_variables,
                    model_structure: structure,
                    ..ModelDescription::default()
                }
            },
        )
}

// Case counts keep the file at a few seconds in release builds.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(4_000))]

    #[test]
    fn mutated_documents_read_or_fail_with_a_message(
        sample in any::<Index>(),
        mutations in proptest::collection::vec(mutation(), 1..8),
    ) {
        let samples = samples();
        let text = &samples[sample.index(samples.len())];
        read_anything(&mutate(text, &mutations))?;
    }

    #[test]
    fn representable_descriptions_round_trip(md in description_strategy()) {
        let xml = md.to_xml();
        let back = ModelDescription::from_xml(&xml)
            .map_err(|error| TestCaseError::fail(format!("{error}\n{xml}")))?;
        prop_assert_eq!(&back, &md);
        let _ = back.check();
    }
}
