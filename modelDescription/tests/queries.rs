//! The importer's questions: look-ups, causality groups, output dependencies, start values,
//! default initials.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::index::*;
use common::rich_example;
use model_description::*;

fn names<'a>(variables: impl Iterator<Item = &'a ScalarVariable>) -> Vec<&'a str> {
    variables.map(|variable| variable.name.as_str()).collect()
}

#[test]
fn look_up_by_name_and_by_one_based_index() {
    let md = rich_example();
    assert_eq!(md.variable_by_name("u2").unwrap().value_reference, 2);
    assert_eq!(md.variable_by_name("U2"), None);
    assert_eq!(md.variable_index_by_name("time"), Some(1));
    assert_eq!(md.variable_index_by_name("der(phi)"), Some(DER_PHI));
    assert_eq!(md.variable_index_by_name("nope"), None);
    assert_eq!(md.variable_by_index(DER_PHI).unwrap().name, "der(phi)");
    assert_eq!(md.variable_by_index(0), None);
    assert_eq!(md.variable_by_index(19), None);
    for (position, variable) in md.model_variables.iter().enumerate() {
        let index = md.variable_index_by_name(&variable.name).unwrap();
        assert_eq!(index as usize, position + 1);
        assert_eq!(md.variable_by_index(index), Some(variable));
    }
    assert_eq!(md.simple_type("Angle").unwrap().kind.element_name(), "Real");
    assert_eq!(md.unit("rad/s").unwrap().display_units.len(), 2);
    assert!(md.unit("rad/sec").is_none());
}

#[test]
fn causality_groups_in_document_order() {
    let md = rich_example();
    assert_eq!(names(md.inputs()), ["u1", "u2", "mode", "enable"]);
    assert_eq!(
        names(md.outputs()),
        ["y_phi", "y_omega", "count", "saturated"]
    );
    // Calculated parameters cannot be set, so they are not parameters here.
    assert_eq!(names(md.parameters()), ["label", "k_p", "big", "n_sub"]);
}

#[test]
fn output_dependencies_distinguish_unknown_nothing_and_a_list() {
    let md = rich_example();
    assert_eq!(
        names(md.output_dependencies("y_phi").unwrap().into_iter()),
        ["phi"]
    );
    assert_eq!(
        names(md.output_dependencies("saturated").unwrap().into_iter()),
        ["u1", "u2"]
    );
    // dependencies="" : depends on nothing.
    assert_eq!(md.output_dependencies("count"), Some(vec![]));
    // No attribute: unknown, assume all inputs.
    assert_eq!(md.output_dependencies("y_omega"), None);
    // Not an output, not a variable: unknown too.
    assert_eq!(md.output_dependencies("u1"), None);
    assert_eq!(md.output_dependencies("nope"), None);

    // An output missing from <Outputs>, or with an index out of range: unknown (the safe answer).
    let mut md = rich_example();
    md.model_structure
        .outputs
        .retain(|unknown| unknown.index != Y_PHI);
    assert_eq!(md.output_dependencies("y_phi"), None);
    let mut md = rich_example();
    md.model_structure.outputs[3].dependencies = Some(vec![U1, 500]);
    assert_eq!(md.output_dependencies("saturated"), None);
}

#[test]
fn start_values_as_text() {
    let md = rich_example();
    let start = |name: &str| md.variable_by_name(name).unwrap().start_as_string();
    assert_eq!(start("u1").as_deref(), Some("0"));
    assert_eq!(start("u2").as_deref(), Some("-0.25"));
    assert_eq!(start("k_p").as_deref(), Some("1e-7"));
    assert_eq!(start("big").as_deref(), Some("6.02214076e23"));
    assert_eq!(start("pi_const").as_deref(), Some("3.141592653589793"));
    assert_eq!(start("n_sub").as_deref(), Some("2147483647"));
    assert_eq!(start("mode").as_deref(), Some("1"));
    assert_eq!(start("enable").as_deref(), Some("true"));
    assert_eq!(
        start("label").as_deref(),
        Some("CE150 & <lab>\n\"line two\"\t'tab' ✈")
    );
    assert_eq!(start("y_phi"), None);
    assert_eq!(start("saturated"), None);
    let mut md = rich_example();
    let VariableKind::Real { start, .. } = &mut md.model_variables[0].kind else {
        panic!()
    };
    *start = Some(f64::NAN);
    assert_eq!(
        md.model_variables[0].start_as_string().as_deref(),
        Some("NaN")
    );
}

#[test]
fn base_types_and_units() {
    let md = rich_example();
    let base = |name: &str| md.variable_by_name(name).unwrap().base_type();
    assert_eq!(base("u1"), BaseType::Real);
    assert_eq!(
        base("mode"),
        BaseType::Integer,
        "Enumerations are accessed as Integer"
    );
    assert_eq!(base("count"), BaseType::Integer);
    assert_eq!(base("enable"), BaseType::Boolean);
    assert_eq!(base("label"), BaseType::String);
    assert_eq!(BaseType::Real.to_string(), "Real");
    let unit = |name: &str| md.variable_by_name(name).unwrap().unit(&md);
    assert_eq!(unit("u1"), Some("V"));
    assert_eq!(unit("phi"), Some("rad"), "from the declared type Angle");
    assert_eq!(unit("k_p"), None);
    assert_eq!(unit("count"), None);
}

#[test]
fn default_and_effective_initial() {
    use Causality as C;
    use Variability as V;
    assert_eq!(
        default_initial(C::Parameter, V::Fixed),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::Parameter, V::Tunable),
        Some(Initial::Exact)
    );
    assert_eq!(
        default_initial(C::CalculatedParameter, V::Fixed),
        Some(Initial::Calculated)
    );
    assert_eq!(
        default_initial(C::Local, V::Tunable),
        Some(Initial::Calculated)
    );
    assert_eq!(
        default_initial(C::Output, V::Constant),
        Some(Initial::Exact)
    );
    assert_eq!(default_initial(C::Local, V::Constant), Some(Initial::Exact));
    assert_eq!(
        default_initial(C::Output, V::Continuous),
        Some(Initial::Calculated)
    );
    assert_eq!(
        default_initial(C::Local, V::Discrete),
        Some(Initial::Calculated)
    );
    assert_eq!(default_initial(C::Input, V::Continuous), None);
    assert_eq!(default_initial(C::Independent, V::Continuous), None);
    assert_eq!(
        default_initial(C::Parameter, V::Continuous),
        None,
        "illegal combination"
    );
    assert!(!is_legal_combination(C::Input, V::Constant));
    assert_eq!(
        allowed_initials(C::Output, V::Discrete),
        [Initial::Calculated, Initial::Exact, Initial::Approx]
    );

    let md = rich_example();
    let effective = |index: u32| md.variable_by_index(index).unwrap().effective_initial();
    assert_eq!(
        effective(Y_PHI),
        Some(Initial::Calculated),
        "default of an output"
    );
    assert_eq!(effective(Y_OMEGA), Some(Initial::Approx), "given");
    assert_eq!(
        effective(K_P),
        Some(Initial::Exact),
        "default of a parameter"
    );
    assert_eq!(effective(GAIN_TOTAL), Some(Initial::Calculated));
    assert_eq!(effective(U1), None);
    assert_eq!(effective(TIME), None);
}

#[test]
fn problems_and_errors_display_as_one_line() {
    let mut md = rich_example();
    md.default_experiment.as_mut().unwrap().step_size = Some(0.0);
    let problems = md.check();
    assert_eq!(problems.len(), 1);
    assert_eq!(problems[0].rule, Rule::DefaultExperiment);
    assert_eq!(problems[0].location, "DefaultExperiment");
    assert_eq!(
        problems[0].to_string(),
        "DefaultExperiment: stepSize 0 is not positive"
    );
    assert!(!problems[0].to_string().contains('\n'));
}
