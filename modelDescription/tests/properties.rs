//! Property-based tests of the reader, the writer and the checks.
//!
//! - Any text (random bytes, random markup, mutations of the sample files) gives `Ok` or an error
//!   with a message and a plausible line; never a panic. What is read can be checked and written,
//!   and what is written reads back and writes again identically.
//! - Any description the writer can represent reads back equal (`from_xml(to_xml(md)) == md`).
//! - Generated valid descriptions (legal causality/variability/initial/start, units, types,
//!   model structure) have no problem and round-trip.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use model_description::*;
use proptest::prelude::*;
use proptest::sample::Index;

static SAMPLES: [&str; 4] = [
    include_str!("data/dymola_coupled_clutches.xml"),
    include_str!("data/openmodelica_bouncing_ball.xml"),
    include_str!("data/pythonfmu_python_slave.xml"),
    include_str!("data/reference_fmus_style_dahlquist.xml"),
];

/// Reads `text` and checks what any input must give: an error whose message names the file and
/// says something, on a line of the document; or a description that can be checked, written,
/// read back, and written again to the same text (the writer's normalisations, such as dropping
/// NaN or replacing characters XML cannot carry, happen once).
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
            prop_assert!(
                message.len() > "modelDescription.xml: ".len() + 5,
                "{}",
                message
            );
            if let Some(line) = error.line() {
                let lines = text.bytes().filter(|&byte| byte == b'\n').count() + 1;
                prop_assert!(
                    (1..=lines).contains(&usize::try_from(line).unwrap()),
                    "line {} of {}: {}",
                    line,
                    lines,
                    message
                );
            }
        }
    }
    Ok(())
}

/// Pieces of markup that mutations insert: each can break or bend the document in its own way.
static PIECES: [&str; 34] = [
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
    "&#x41;",
    "&#0;",
    "&bogus;",
    "<a>",
    "</a>",
    "<a/>",
    "<!--",
    "-->",
    "<![CDATA[x]]>",
    "<?pi x?>",
    "<!DOCTYPE x>",
    " name=\"d\"",
    " x=\"1\" x=\"2\"",
    " valueReference=\"7\"",
    " index=\"0\"",
    " dependencies=\"1 2\"",
    "<ScalarVariable name=\"z\" valueReference=\"9\"><Real/></ScalarVariable>",
    "<Real/>",
    "<Unknown index=\"4294967295\"/>",
    "NaN",
    "-1",
    "1e999",
    "\u{e9}\u{1F600}",
];

#[derive(Clone, Debug)]
enum Mutation {
    Insert(Index, &'static str),
    Delete(Index, usize),
    /// Copies a slice of the document (start, length) to another place: duplicates elements,
    /// attributes, halves of tags.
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

/// Applies the mutations to the bytes; invalid UTF-8 becomes U+FFFD (the reader takes text).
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

/// Tokens of which random markup is made.
static TOKENS: [&str; 28] = [
    "<",
    ">",
    "</",
    "/>",
    "<fmiModelDescription",
    "</fmiModelDescription>",
    " fmiVersion=\"2.0\"",
    " modelName=\"m\" guid=\"g\"",
    "<ModelVariables>",
    "</ModelVariables>",
    "<ScalarVariable",
    "</ScalarVariable>",
    " name=\"x\"",
    " valueReference=\"0\"",
    "<Real",
    "<Enumeration",
    " declaredType=\"E\"",
    "<ModelStructure>",
    "<Outputs>",
    "<Unknown index=\"1\"",
    " ",
    "\n",
    "\"",
    "=",
    "&lt;",
    "<!-- c -->",
    "<![CDATA[",
    "]]>",
];

// Case counts keep the whole file at a few seconds in release builds.
proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    #[test]
    fn mutated_samples_read_or_fail_with_a_message(
        sample in 0..SAMPLES.len() + 1,
        mutations in proptest::collection::vec(mutation(), 1..8),
    ) {
        let text = match SAMPLES.get(sample) {
            Some(text) => (*text).to_owned(),
            None => common::rich_example().to_xml(),
        };
        read_anything(&mutate(&text, &mutations))?;
    }

    #[test]
    fn random_markup_reads_or_fails_with_a_message(
        tokens in proptest::collection::vec(proptest::sample::select(&TOKENS[..]), 0..60),
    ) {
        read_anything(&tokens.concat())?;
    }

    #[test]
    fn random_bytes_read_or_fail_with_a_message(
        bytes in proptest::collection::vec(any::<u8>(), 0..300),
    ) {
        read_anything(&String::from_utf8_lossy(&bytes))?;
    }
}

// ---- Any representable description round-trips ---------------------------------------------

/// Text the writer can carry: printable ASCII (with the markup characters), tab, newline,
/// carriage return, Latin-1, a CJK character and an emoji.
fn text() -> impl Strategy<Value = String> {
    "[ -~\t\n\r\u{a0}-\u{ff}\u{4e2d}\u{1f600}]{0,8}"
}

fn opt_text() -> impl Strategy<Value = Option<String>> {
    proptest::option::of(text())
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite", |value| value.is_finite()),
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        -1e3..1e3f64,
    ]
}

fn opt_real() -> impl Strategy<Value = Option<f64>> {
    proptest::option::of(real())
}

/// A token without whitespace (dependenciesKind is a whitespace-separated list).
fn token() -> impl Strategy<Value = String> {
    "[!-~]{1,8}"
}

fn variable_kind() -> impl Strategy<Value = VariableKind> {
    let opt_int = || proptest::option::of(any::<i32>());
    prop_oneof![
        (
            (opt_text(), opt_text(), opt_text(), opt_text()),
            (opt_real(), opt_real(), opt_real(), opt_real()),
            proptest::option::of(any::<u32>()),
        )
            .prop_map(
                |(
                    (declared_type, quantity, unit, display_unit),
                    (min, max, nominal, start),
                    derivative,
                )| VariableKind::Real {
                    declared_type,
                    quantity,
                    unit,
                    display_unit,
                    min,
                    max,
                    nominal,
                    start,
                    derivative,
                }
            ),
        (opt_text(), opt_text(), opt_int(), opt_int(), opt_int()).prop_map(
            |(declared_type, quantity, min, max, start)| VariableKind::Integer {
                declared_type,
                quantity,
                min,
                max,
                start,
            }
        ),
        (opt_text(), proptest::option::of(any::<bool>())).prop_map(|(declared_type, start)| {
            VariableKind::Boolean {
                declared_type,
                start,
            }
        }),
        (opt_text(), opt_text()).prop_map(|(declared_type, start)| VariableKind::String {
            declared_type,
            start
        }),
        (text(), opt_text(), opt_int(), opt_int(), opt_int()).prop_map(
            |(declared_type, quantity, min, max, start)| VariableKind::Enumeration {
                declared_type,
                quantity,
                min,
                max,
                start,
            }
        ),
    ]
}

static CAUSALITIES: [Causality; 6] = [
    Causality::Parameter,
    Causality::CalculatedParameter,
    Causality::Input,
    Causality::Output,
    Causality::Local,
    Causality::Independent,
];
static VARIABILITIES: [Variability; 5] = [
    Variability::Constant,
    Variability::Fixed,
    Variability::Tunable,
    Variability::Discrete,
    Variability::Continuous,
];
static INITIALS: [Initial; 3] = [Initial::Exact, Initial::Approx, Initial::Calculated];

fn scalar_variable() -> impl Strategy<Value = ScalarVariable> {
    (
        (text(), any::<u32>(), opt_text()),
        (
            proptest::sample::select(&CAUSALITIES[..]),
            proptest::sample::select(&VARIABILITIES[..]),
            proptest::option::of(proptest::sample::select(&INITIALS[..])),
            proptest::option::of(any::<bool>()),
        ),
        variable_kind(),
    )
        .prop_map(
            |(
                (name, value_reference, description),
                (causality, variability, initial, can_handle_multiple_set_per_time_instant),
                kind,
            )| ScalarVariable {
                name,
                value_reference,
                description,
                causality,
                variability,
                initial,
                can_handle_multiple_set_per_time_instant,
                kind,
            },
        )
}

fn unit() -> impl Strategy<Value = Unit> {
    let base = (proptest::collection::vec(-5..5i32, 8), real(), real()).prop_map(
        |(exponents, factor, offset)| BaseUnit {
            kg: exponents[0],
            m: exponents[1],
            s: exponents[2],
            a: exponents[3],
            k: exponents[4],
            mol: exponents[5],
            cd: exponents[6],
            rad: exponents[7],
            factor,
            offset,
        },
    );
    let display = (text(), real(), real()).prop_map(|(name, factor, offset)| DisplayUnit {
        name,
        factor,
        offset,
    });
    (
        text(),
        proptest::option::of(base),
        proptest::collection::vec(display, 0..3),
    )
        .prop_map(|(name, base_unit, display_units)| Unit {
            name,
            base_unit,
            display_units,
        })
}

fn simple_type() -> impl Strategy<Value = SimpleType> {
    let item =
        (text(), any::<i32>(), opt_text()).prop_map(|(name, value, description)| EnumerationItem {
            name,
            value,
            description,
        });
    let kind = prop_oneof![
        (
            (opt_text(), opt_text(), opt_text()),
            (opt_real(), opt_real(), opt_real())
        )
            .prop_map(|((quantity, unit, display_unit), (min, max, nominal))| {
                SimpleTypeKind::Real {
                    quantity,
                    unit,
                    display_unit,
                    min,
                    max,
                    nominal,
                }
            }),
        (
            opt_text(),
            proptest::option::of(any::<i32>()),
            proptest::option::of(any::<i32>())
        )
            .prop_map(|(quantity, min, max)| SimpleTypeKind::Integer {
                quantity,
                min,
                max
            }),
        Just(SimpleTypeKind::Boolean),
        Just(SimpleTypeKind::String),
        (opt_text(), proptest::collection::vec(item, 0..3))
            .prop_map(|(quantity, items)| SimpleTypeKind::Enumeration { quantity, items }),
    ];
    (text(), opt_text(), kind).prop_map(|(name, description, kind)| SimpleType {
        name,
        description,
        kind,
    })
}

fn unknown() -> impl Strategy<Value = Unknown> {
    (
        any::<u32>(),
        proptest::option::of(proptest::collection::vec(any::<u32>(), 0..4)),
        proptest::option::of(proptest::collection::vec(token(), 0..4)),
    )
        .prop_map(|(index, dependencies, dependencies_kind)| Unknown {
            index,
            dependencies,
            dependencies_kind,
        })
}

fn co_simulation() -> impl Strategy<Value = CoSimulation> {
    (
        text(),
        proptest::collection::vec(any::<bool>(), 10),
        any::<u32>(),
        proptest::collection::vec(text(), 0..3),
    )
        .prop_map(
            |(model_identifier, flags, max_output_derivative_order, source_files)| CoSimulation {
                model_identifier,
                needs_execution_tool: flags[0],
                can_handle_variable_communication_step_size: flags[1],
                can_interpolate_inputs: flags[2],
                max_output_derivative_order,
                can_run_asynchronuously: flags[3],
                can_be_instantiated_only_once_per_process: flags[4],
                can_not_use_memory_management_functions: flags[5],
                can_get_and_set_fmu_state: flags[6],
                can_serialize_fmu_state: flags[7],
                provides_directional_derivative: flags[8],
                source_files,
            },
        )
}

fn model_description() -> impl Strategy<Value = ModelDescription> {
    let header = (
        (text(), text(), opt_text(), opt_text(), opt_text()),
        (opt_text(), opt_text(), opt_text(), opt_text(), opt_text()),
        proptest::option::of(any::<u32>()),
    );
    let lists = (
        proptest::option::of(co_simulation()),
        proptest::collection::vec(unit(), 0..3),
        proptest::collection::vec(simple_type(), 0..3),
        proptest::collection::vec(
            (text(), opt_text()).prop_map(|(name, description)| LogCategory { name, description }),
            0..3,
        ),
        proptest::option::of((opt_real(), opt_real(), opt_real(), opt_real()).prop_map(
            |(start_time, stop_time, tolerance, step_size)| DefaultExperiment {
                start_time,
                stop_time,
                tolerance,
                step_size,
            },
        )),
    );
    let variables = (
        proptest::collection::vec(scalar_variable(), 0..6),
        proptest::collection::vec(unknown(), 0..3),
        proptest::collection::vec(unknown(), 0..3),
        proptest::collection::vec(unknown(), 0..3),
    );
    (header, lists, variables).prop_map(
        |(
            (
                (model_name, guid, description, author, version),
                (copyright, license, generation_tool, generation_date_and_time, convention),
                number_of_event_indicators,
            ),
            (co_simulation, unit_definitions, type_definitions, log_categories, default_experiment),
            (model_variables, outputs, derivatives, initial_unknowns),
        )| ModelDescription {
            // The only version the writer writes and the reader reads.
            fmi_version: "2.0".to_owned(),
            model_name,
            guid,
            description,
            author,
            version,
            copyright,
            license,
            generation_tool,
            generation_date_and_time,
            variable_naming_convention: convention,
            number_of_event_indicators,
            co_simulation,
            model_exchange: None,
            // Never written (our FMUs are Co-Simulation only).
            has_model_exchange: false,
            unit_definitions,
            type_definitions,
            log_categories,
            default_experiment,
            model_variables,
            model_structure: ModelStructure {
                outputs,
                derivatives,
                initial_unknowns,
            },
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Whether or not it breaks a rule, every description of finite numbers and XML characters
    /// is written so that it reads back equal.
    #[test]
    fn representable_descriptions_round_trip(md in model_description()) {
        let xml = md.to_xml();
        let read = ModelDescription::from_xml(&xml)
            .map_err(|error| TestCaseError::fail(format!("{error}\n{xml}")))?;
        prop_assert_eq!(read, md);
    }
}

// ---- Valid descriptions: no problem, and they round-trip ------------------------------------

#[derive(Clone, Copy, Debug)]
enum Role {
    Input,
    Parameter,
    CalculatedParameter,
    Output,
    Local,
    /// A continuous state and its derivative (two variables).
    State,
}

/// The choices for one variable; [`valid_description`] turns them into legal attributes.
#[derive(Clone, Debug)]
struct Plan {
    role: Role,
    /// Real, Integer, Boolean, String or Enumeration (Real for states).
    kind: usize,
    /// Picks the variability and `initial` among the legal ones.
    choice: usize,
    real: f64,
    /// How far min and max lie from the start value (`None`: no bound).
    below: Option<f64>,
    above: Option<f64>,
    int: i32,
    flag: bool,
    text: String,
    /// Which unit a Real uses: none, "V", "V" shown in "mV", or the type "Angle".
    unit: usize,
    description: Option<String>,
    /// Appended to the unique name prefix (names are unique, not tidy).
    suffix: String,
    /// Picks dependencies among the allowed knowns, bit by bit (`None`: not given).
    dependencies: Option<u16>,
}

fn plan() -> impl Strategy<Value = Plan> {
    let role = prop_oneof![
        Just(Role::Input),
        Just(Role::Parameter),
        Just(Role::CalculatedParameter),
        Just(Role::Output),
        Just(Role::Local),
        Just(Role::State),
    ];
    let bound = || proptest::option::of(0.0..1e6f64);
    (
        (role, 0..5usize, 0..64usize),
        (
            -1e6..1e6f64,
            bound(),
            bound(),
            -1000..1000i32,
            any::<bool>(),
        ),
        (text(), 0..4usize, opt_text(), "[a-z0-9.\\[\\] ]{0,4}"),
        proptest::option::of(any::<u16>()),
    )
        .prop_map(
            |(
                (role, kind, choice),
                (real, below, above, int, flag),
                (text, unit, description, suffix),
                dependencies,
            )| Plan {
                role,
                kind,
                choice,
                real,
                below,
                above,
                int,
                flag,
                text,
                unit,
                description,
                suffix,
                dependencies,
            },
        )
}

/// The variable that `plan` describes, with a legal combination and start value.
fn planned_variable(plan: &Plan, name: String, value_reference: u32) -> ScalarVariable {
    use Causality as C;
    use Variability as V;
    let kind = plan.kind;
    let is_real = kind == 0;
    let (causality, variabilities): (Causality, &[Variability]) = match plan.role {
        Role::Input if is_real => (C::Input, &[V::Continuous, V::Discrete]),
        Role::Input => (C::Input, &[V::Discrete]),
        Role::Parameter => (C::Parameter, &[V::Fixed, V::Tunable]),
        Role::CalculatedParameter => (C::CalculatedParameter, &[V::Fixed, V::Tunable]),
        Role::Output if is_real => (C::Output, &[V::Continuous, V::Discrete, V::Constant]),
        Role::Output => (C::Output, &[V::Discrete, V::Constant]),
        Role::Local | Role::State if is_real => (
            C::Local,
            &[
                V::Continuous,
                V::Discrete,
                V::Constant,
                V::Fixed,
                V::Tunable,
            ],
        ),
        Role::Local | Role::State => (C::Local, &[V::Discrete, V::Constant, V::Fixed, V::Tunable]),
    };
    let variability = variabilities[plan.choice % variabilities.len()];
    let allowed = allowed_initials(causality, variability);
    // None (the default) or one of the allowed values.
    let initial = match (plan.choice / 8) % (allowed.len() + 1) {
        0 => None,
        n => Some(allowed[n - 1]),
    };
    let effective = initial.or(default_initial(causality, variability));
    // Inputs have no initial and need a start; otherwise exact and approx need one, calculated
    // forbids it.
    let has_start = !matches!(effective, Some(Initial::Calculated));
    let bounded = |start: f64| {
        (
            plan.below.map(|below| start - below),
            plan.above.map(|above| start + above),
        )
    };
    let kind = match kind {
        0 => {
            let (min, max) = bounded(plan.real);
            let (declared_type, unit, display_unit) = match plan.unit {
                1 => (None, Some("V".to_owned()), None),
                2 => (None, Some("V".to_owned()), Some("mV".to_owned())),
                3 => (Some("Angle".to_owned()), None, None),
                _ => (None, None, None),
            };
            VariableKind::Real {
                declared_type,
                quantity: None,
                unit,
                display_unit,
                min,
                max,
                nominal: plan.flag.then_some(1.0 + plan.real.abs()),
                start: has_start.then_some(plan.real),
                derivative: None,
            }
        }
        1 => VariableKind::Integer {
            declared_type: None,
            quantity: plan.flag.then(|| "Count".to_owned()),
            min: plan.below.map(|_| plan.int - 5),
            max: plan.above.map(|_| plan.int + 5),
            start: has_start.then_some(plan.int),
        },
        2 => VariableKind::Boolean {
            declared_type: None,
            start: has_start.then_some(plan.flag),
        },
        3 => VariableKind::String {
            declared_type: None,
            start: has_start.then(|| plan.text.clone()),
        },
        _ => VariableKind::Enumeration {
            declared_type: "Mode".to_owned(),
            quantity: None,
            min: None,
            max: None,
            start: has_start.then_some(1 + plan.int.rem_euclid(3)),
        },
    };
    ScalarVariable {
        name,
        value_reference,
        description: plan.description.clone(),
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: (causality == C::Input).then_some(plan.flag),
        kind,
    }
}

/// A continuous state with start value (initial exact) and its derivative.
fn state_pair(plan: &Plan, index: u32, value_reference: u32) -> [ScalarVariable; 2] {
    let real = |start: Option<f64>, derivative: Option<u32>| VariableKind::Real {
        declared_type: None,
        quantity: None,
        unit: None,
        display_unit: None,
        min: None,
        max: None,
        nominal: None,
        start,
        derivative,
    };
    let local = |name: String, value_reference, initial, kind| ScalarVariable {
        name,
        value_reference,
        description: plan.description.clone(),
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial,
        can_handle_multiple_set_per_time_instant: None,
        kind,
    };
    [
        local(
            format!("x{index}_{}", plan.suffix),
            value_reference,
            Some(Initial::Exact),
            real(Some(plan.real), None),
        ),
        local(
            format!("der_x{index}_{}", plan.suffix),
            value_reference + 1,
            None,
            real(None, Some(index)),
        ),
    ]
}

/// The knowns among `candidates` that `bits` selects (`None`: dependencies not given).
fn pick(candidates: &[u32], bits: Option<u16>) -> Option<Vec<u32>> {
    bits.map(|bits| {
        candidates
            .iter()
            .enumerate()
            .filter(|&(position, _)| bits >> (position % 16) & 1 == 1)
            .map(|(_, &index)| index)
            .collect()
    })
}

fn valid_description(
    with_time: bool,
    plans: &[Plan],
    header: (String, Option<String>, usize),
) -> ModelDescription {
    let (model_name, description, flavour) = header;
    let mut variables: Vec<ScalarVariable> = Vec::new();
    if with_time {
        variables.push(ScalarVariable {
            name: "time".to_owned(),
            value_reference: 0,
            description: None,
            causality: Causality::Independent,
            variability: Variability::Continuous,
            initial: None,
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::Real {
                declared_type: None,
                quantity: None,
                unit: Some("s".to_owned()),
                display_unit: None,
                min: None,
                max: None,
                nominal: None,
                start: None,
                derivative: None,
            },
        });
    }
    // Value references are unique (the position), so there are no aliases to get right.
    let mut plan_of_index: Vec<Option<&Plan>> = vec![None; variables.len()];
    for (number, plan) in plans.iter().enumerate() {
        let value_reference = u32::try_from(variables.len()).unwrap() + 1;
        match plan.role {
            Role::State => {
                let index = u32::try_from(variables.len()).unwrap() + 1;
                variables.extend(state_pair(plan, index, value_reference));
                plan_of_index.extend([Some(plan), Some(plan)]);
            }
            _ => {
                let name = format!("v{number}_{}", plan.suffix);
                variables.push(planned_variable(plan, name, value_reference));
                plan_of_index.push(Some(plan));
            }
        }
    }
    let index_of = |position: usize| u32::try_from(position + 1).unwrap();
    let indices_where = |keep: &dyn Fn(&ScalarVariable) -> bool| -> Vec<u32> {
        variables
            .iter()
            .enumerate()
            .filter(|(_, variable)| keep(variable))
            .map(|(position, _)| index_of(position))
            .collect()
    };
    let is_input_or_time =
        |v: &ScalarVariable| matches!(v.causality, Causality::Input | Causality::Independent);
    let is_state = |v: &ScalarVariable| {
        variables.iter().any(|other| {
            matches!(other.kind, VariableKind::Real { derivative: Some(state), .. }
                if variables.get(state as usize - 1).is_some_and(|s| std::ptr::eq(s, v)))
        })
    };
    let continuous_knowns = indices_where(&|v| is_input_or_time(v) || is_state(v));
    let initial_knowns =
        indices_where(&|v| is_input_or_time(v) || v.effective_initial() == Some(Initial::Exact));
    let dependencies_of = |index: u32, knowns: &[u32]| {
        let plan = plan_of_index[index as usize - 1];
        pick(knowns, plan.and_then(|plan| plan.dependencies))
    };
    let approx_or_calculated = |v: &ScalarVariable| {
        matches!(
            v.effective_initial(),
            Some(Initial::Approx | Initial::Calculated)
        )
    };

    let outputs: Vec<Unknown> = indices_where(&|v| v.causality == Causality::Output)
        .into_iter()
        .map(|index| {
            let dependencies = dependencies_of(index, &continuous_knowns);
            // Kinds for every other output that has dependencies.
            let dependencies_kind = dependencies
                .as_ref()
                .filter(|_| index % 2 == 0)
                .map(|list| vec!["dependent".to_owned(); list.len()]);
            Unknown {
                index,
                dependencies,
                dependencies_kind,
            }
        })
        .collect();
    let derivatives: Vec<Unknown> = indices_where(&|v| {
        matches!(
            v.kind,
            VariableKind::Real {
                derivative: Some(_),
                ..
            }
        )
    })
    .into_iter()
    .map(|index| Unknown {
        index,
        dependencies: dependencies_of(index, &continuous_knowns),
        dependencies_kind: None,
    })
    .collect();
    let mut initial: Vec<u32> = indices_where(&|v| {
        (v.causality == Causality::Output && approx_or_calculated(v))
            || v.causality == Causality::CalculatedParameter
    });
    for derivative in &derivatives {
        let variable = &variables[derivative.index as usize - 1];
        if approx_or_calculated(variable) {
            initial.push(derivative.index);
        }
        if let VariableKind::Real {
            derivative: Some(state),
            ..
        } = variable.kind
            && approx_or_calculated(&variables[state as usize - 1])
        {
            initial.push(state);
        }
    }
    initial.sort_unstable();
    initial.dedup();
    let initial_unknowns = initial
        .into_iter()
        .map(|index| Unknown {
            index,
            dependencies: dependencies_of(index, &initial_knowns),
            dependencies_kind: None,
        })
        .collect();

    let unit = |name: &str, base_unit: Option<BaseUnit>, display: &[(&str, f64)]| Unit {
        name: name.to_owned(),
        base_unit,
        display_units: display
            .iter()
            .map(|&(name, factor)| DisplayUnit {
                name: name.to_owned(),
                factor,
                offset: 0.0,
            })
            .collect(),
    };
    // Under the structured convention the names (whose suffixes may hold '.', '[', ']' and
    // spaces) are quoted, as the grammar of FMI 2.0 section 2.2.9 lets any such name be.
    if flavour % 3 == 1 {
        for variable in &mut variables {
            if variable.causality != Causality::Independent {
                variable.name = format!("'{}'", variable.name);
            }
        }
    }
    ModelDescription {
        fmi_version: "2.0".to_owned(),
        model_name,
        guid: format!("{{{flavour:08x}-0000}}"),
        description,
        author: None,
        version: Some("1.0".to_owned()),
        copyright: None,
        license: None,
        generation_tool: Some("proptest".to_owned()),
        generation_date_and_time: ["2024-05-01T12:00:00Z", "2018-10-30T09:47:57-05:30"]
            .get(flavour % 3)
            .map(|text| (*text).to_owned()),
        variable_naming_convention: ["flat", "structured"]
            .get(flavour % 3)
            .map(|text| (*text).to_owned()),
        number_of_event_indicators: Some(0).filter(|_| flavour % 2 == 0),
        co_simulation: Some(CoSimulation {
            model_identifier: "Generated_1".to_owned(),
            can_handle_variable_communication_step_size: flavour % 2 == 1,
            source_files: vec!["model.c".to_owned()],
            ..CoSimulation::default()
        }),
        model_exchange: None,
        has_model_exchange: false,
        unit_definitions: vec![
            unit(
                "V",
                Some(BaseUnit {
                    kg: 1,
                    m: 2,
                    s: -3,
                    a: -1,
                    ..BaseUnit::default()
                }),
                &[("mV", 1000.0)],
            ),
            unit(
                "rad",
                Some(BaseUnit {
                    rad: 1,
                    ..BaseUnit::default()
                }),
                &[("deg", 57.295_779_513_082_32)],
            ),
            unit(
                "s",
                Some(BaseUnit {
                    s: 1,
                    ..BaseUnit::default()
                }),
                &[],
            ),
        ],
        type_definitions: vec![
            SimpleType {
                name: "Angle".to_owned(),
                description: None,
                kind: SimpleTypeKind::Real {
                    quantity: Some("Angle".to_owned()),
                    unit: Some("rad".to_owned()),
                    display_unit: Some("deg".to_owned()),
                    min: None,
                    max: None,
                    nominal: None,
                },
            },
            SimpleType {
                name: "Mode".to_owned(),
                description: Some("Operating mode".to_owned()),
                kind: SimpleTypeKind::Enumeration {
                    quantity: None,
                    items: ["off", "on", "auto"]
                        .iter()
                        .zip(1..)
                        .map(|(&name, value)| EnumerationItem {
                            name: name.to_owned(),
                            value,
                            description: None,
                        })
                        .collect(),
                },
            },
        ],
        log_categories: vec![LogCategory {
            name: "logAll".to_owned(),
            description: None,
        }],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.0 + flavour as f64),
            tolerance: Some(1e-6),
            step_size: Some(1e-3),
        }),
        model_variables: variables,
        model_structure: ModelStructure {
            outputs,
            derivatives,
            initial_unknowns,
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn valid_descriptions_have_no_problem_and_round_trip(
        with_time in any::<bool>(),
        plans in proptest::collection::vec(plan(), 1..12),
        header in ("[A-Za-z][A-Za-z0-9 ]{0,8}", opt_text(), 0..6usize),
    ) {
        let md = valid_description(with_time, &plans, header);
        let problems = md.check();
        prop_assert!(problems.is_empty(), "{}", common::listing(&problems));
        let xml = md.to_xml();
        let read = ModelDescription::from_xml(&xml)
            .map_err(|error| TestCaseError::fail(format!("{error}\n{xml}")))?;
        prop_assert_eq!(&read, &md);
        prop_assert!(read.check().is_empty());
    }
}
