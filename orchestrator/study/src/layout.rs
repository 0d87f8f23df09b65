//! What the study needs to know about a system, read from the system file itself: which
//! component is the controller, what its axes are (output, reference, control), which variants
//! the controller offers (e.g. the FISC's switching laws), which panels the figure shows and
//! where the presets come from. A new controller in the study is a new system file with this
//! annotation, not new code.
//!
//! The data is an SSP vendor annotation (SSP 1.0 allows any number of them; other tools ignore
//! types they do not know) in the `ssd:System`'s `Annotations`. That is where OMSimulator 2.1.3
//! accepts one: it refuses any child of the root but `System`, `Units`, `Enumerations` and
//! `DefaultExperiment` ("wrong xml schema detected"), and it reads only the first
//! `ssc:Annotation` of a list, so in a system meant for OMSimulator its `org.openmodelica`
//! annotation comes first. A root-level annotation (valid SSP 1.0, the place used before
//! issue 15) is read too; a system with two study annotations is refused.
//!
//! ```xml
//! <ssd:System name="ce150_fisc">
//!   ...
//!   <ssd:Annotations>
//!     <ssc:Annotation type="org.openmodelica">...</ssc:Annotation>
//!     <ssc:Annotation type="org.ce150-fisc.study">
//!       <Study label="FISC" plant="plant" controller="controller" presets="controller">
//!         <Axis name="psi" output="plant.x[1]" reference="controller.psi_ref" control="controller.u1"/>
//!         <Axis name="phi" output="plant.x[5]" reference="controller.phi_ref" control="controller.u2"/>
//!         <Variant name="takagi-sugeno" default="true">
//!           <Set variable="switching" value="takagi_sugeno"/>
//!         </Variant>
//!         <Panel title="(a) elevation psi" unit="rad">
//!           <Series column="plant.x[1]" label="psi"/>
//!           <Series column="controller.psi_ref" label="psi_ref" role="reference"/>
//!         </Panel>
//!       </Study>
//!     </ssc:Annotation>
//!   </ssd:Annotations>
//! </ssd:System>
//! ```
//!
//! - `controller`: the component that a variant's `Set` and a preset apply to;
//! - `presets`: the component whose FMU ships the presets as `resources/<name>.ssv`;
//! - `Axis`: result columns (`component.variable`) of one controlled axis, for the metrics and
//!   the comparison overlays;
//! - `Variant`: a named set of values (`Set variable` of the controller); `default="true"`
//!   marks the one used when none is asked for (it names what the FMU's defaults are);
//! - `Axis` may also name the control's limits, `lower`/`upper` (variables `component.name` of
//!   the controller, read as the run starts them: preset, variant, start values), for the
//!   fraction of time at a limit;
//! - `Panel`/`Series`: the figure, one panel per element. A series' `role`:
//!   - `response` (the default): solid;
//!   - `reference`: dashed, drawn under the responses;
//!   - `limit`: `column` names a variable like `controller.u1_min`, drawn as a dashed level at
//!     the value the run starts it with;
//!   - `estimate`: solid, with its first sample drawn as a dashed level (for the identifier,
//!     `Ahat(0)` is the plant's Jacobian: the level the estimate starts from);
//!   - `minus="COLUMN"` draws `column - COLUMN` (an error `e = y - r`).
//!
//!   A panel with `when="nonzero"` is left out when all its series are zero throughout (e.g.
//!   the disturbances of a scenario without one).

use std::path::Path;

use ssp_system::{SystemDescription, XmlElement};

use crate::StudyError;

/// The annotation type of the study's data.
pub const STUDY_ANNOTATION: &str = "org.ce150-fisc.study";

/// One controlled axis: result columns.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisLayout {
    pub name: String,
    pub output: String,
    pub reference: String,
    pub control: String,
    /// The control's limits, as variables of a component (`controller.u1_min`).
    pub lower: Option<String>,
    pub upper: Option<String>,
}

/// A named set of controller values.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: String,
    /// `(variable of the controller, value as text)`.
    pub values: Vec<(String, String)>,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesRole {
    /// A response: solid.
    Response,
    /// A reference: dashed, drawn first.
    Reference,
    /// A level: `column` names a variable (a parameter), drawn dashed at its start value.
    Limit,
    /// An adapted estimate: solid, with its first sample as a dashed level.
    Estimate,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub column: String,
    pub label: String,
    pub role: SeriesRole,
    /// Drawn as `column - minus`.
    pub minus: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub unit: String,
    pub series: Vec<Series>,
    /// Left out when every series is zero throughout.
    pub only_when_nonzero: bool,
}

/// The study data of one system.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyLayout {
    /// How the controller is named in tables and legends (`FISC`, `PID`).
    pub label: String,
    pub plant: String,
    pub controller: String,
    /// The component whose FMU ships the presets.
    pub presets: String,
    pub axes: Vec<AxisLayout>,
    pub variants: Vec<Variant>,
    /// The index in `variants` of the default one.
    pub default_variant: Option<usize>,
    pub panels: Vec<Panel>,
}

fn attribute(element: &XmlElement, name: &str, file: &Path) -> Result<String, StudyError> {
    element.attr(name).map(str::to_string).ok_or_else(|| {
        StudyError(format!(
            "{}:{}: <{}> of the {STUDY_ANNOTATION} annotation needs a \"{name}\" attribute",
            file.display(),
            element.line,
            element.name
        ))
    })
}

impl StudyLayout {
    /// Reads the study annotation of `description`.
    pub fn from_description(description: &SystemDescription) -> Result<Self, StudyError> {
        let file = description.file.as_path();
        let annotation = description.annotation(STUDY_ANNOTATION).ok_or_else(|| {
            StudyError(format!(
                "{}: the system has no {STUDY_ANNOTATION} annotation (which component is the \
                 controller, its axes, variants and figure): add one to use it in the study",
                file.display()
            ))
        })?;
        if let Some(second) = description
            .annotations
            .iter()
            .filter(|a| a.kind == STUDY_ANNOTATION)
            .nth(1)
        {
            return Err(StudyError(format!(
                "{}:{}: a second {STUDY_ANNOTATION} annotation (the first is at line {}): keep one",
                file.display(),
                second.line,
                annotation.line
            )));
        }
        let study = annotation
            .content
            .iter()
            .find(|e| e.local == "Study")
            .ok_or_else(|| {
                StudyError(format!(
                    "{}:{}: the {STUDY_ANNOTATION} annotation has no <Study> element",
                    file.display(),
                    annotation.line
                ))
            })?;
        let controller = attribute(study, "controller", file)?;
        let mut layout = StudyLayout {
            label: study.attr("label").unwrap_or(&controller).to_string(),
            plant: attribute(study, "plant", file)?,
            presets: study.attr("presets").unwrap_or(&controller).to_string(),
            controller,
            axes: Vec::new(),
            variants: Vec::new(),
            default_variant: None,
            panels: Vec::new(),
        };
        for element in &study.children {
            match element.local.as_str() {
                "Axis" => layout.axes.push(AxisLayout {
                    name: attribute(element, "name", file)?,
                    output: attribute(element, "output", file)?,
                    reference: attribute(element, "reference", file)?,
                    control: attribute(element, "control", file)?,
                    lower: element.attr("lower").map(str::to_string),
                    upper: element.attr("upper").map(str::to_string),
                }),
                "Variant" => {
                    let name = attribute(element, "name", file)?;
                    if layout.variants.iter().any(|v| v.name == name) {
                        return Err(StudyError(format!(
                            "{}:{}: a second variant \"{name}\"",
                            file.display(),
                            element.line
                        )));
                    }
                    if element.attr("default") == Some("true") {
                        layout.default_variant = Some(layout.variants.len());
                    }
                    let values = element
                        .children_named("Set")
                        .map(|set| {
                            Ok((
                                attribute(set, "variable", file)?,
                                attribute(set, "value", file)?,
                            ))
                        })
                        .collect::<Result<_, StudyError>>()?;
                    layout.variants.push(Variant { name, values });
                }
                "Panel" => layout.panels.push(Panel {
                    title: attribute(element, "title", file)?,
                    unit: element.attr("unit").unwrap_or_default().to_string(),
                    only_when_nonzero: element.attr("when") == Some("nonzero"),
                    series: element
                        .children_named("Series")
                        .map(|s| {
                            Ok(Series {
                                column: attribute(s, "column", file)?,
                                label: attribute(s, "label", file)?,
                                role: match s.attr("role") {
                                    None | Some("response") => SeriesRole::Response,
                                    Some("reference") => SeriesRole::Reference,
                                    Some("limit") => SeriesRole::Limit,
                                    Some("estimate") => SeriesRole::Estimate,
                                    Some(other) => {
                                        return Err(StudyError(format!(
                                            "{}:{}: unknown series role \"{other}\" (response, \
                                             reference, limit or estimate)",
                                            file.display(),
                                            s.line
                                        )));
                                    }
                                },
                                minus: s.attr("minus").map(str::to_string),
                            })
                        })
                        .collect::<Result<_, StudyError>>()?,
                }),
                _ => {}
            }
        }
        if layout.axes.is_empty() {
            return Err(StudyError(format!(
                "{}:{}: the study annotation declares no <Axis>",
                file.display(),
                study.line
            )));
        }
        Ok(layout)
    }

    /// The result columns the metrics and the figure read: each axis's output, reference and
    /// control, then every panel's series (and the column it is drawn minus), each once, in that
    /// order. A study run records (and keeps in memory) these, and by default writes only these
    /// to its CSV. `time` is not among them: every recording has it first. A limit series is
    /// not either: it is a parameter, read as a start value ([`StudyLayout::start_values`]).
    pub fn columns(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let mut add = |name: &str| {
            if !names.iter().any(|n| n == name) {
                names.push(name.to_string());
            }
        };
        for axis in &self.axes {
            add(&axis.output);
            add(&axis.reference);
            add(&axis.control);
        }
        for series in self.panels.iter().flat_map(|p| &p.series) {
            if series.role != SeriesRole::Limit {
                add(&series.column);
            }
            if let Some(minus) = &series.minus {
                add(minus);
            }
        }
        names
    }

    /// The variables whose start values the figure and the metrics need (the limits).
    pub fn start_values(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        let limits = self
            .axes
            .iter()
            .flat_map(|a| a.lower.iter().chain(&a.upper));
        let levels = self
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .filter(|s| s.role == SeriesRole::Limit)
            .map(|s| &s.column);
        for name in limits.chain(levels) {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        names
    }

    /// The variant called `name`, or the default one for `None`.
    pub fn variant(&self, name: Option<&str>) -> Result<Option<&Variant>, StudyError> {
        match name {
            None => Ok(self.default_variant.and_then(|i| self.variants.get(i))),
            Some(name) => self
                .variants
                .iter()
                .find(|v| v.name == name)
                .map(Some)
                .ok_or_else(|| {
                    let names: Vec<&str> = self.variants.iter().map(|v| v.name.as_str()).collect();
                    StudyError(format!(
                        "the controller {} has no variant \"{name}\" ({})",
                        self.label,
                        if names.is_empty() {
                            "it has none".to_string()
                        } else {
                            format!("it has {}", names.join(", "))
                        }
                    ))
                }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<StudyLayout, StudyError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("system.ssd");
        std::fs::write(&path, text).unwrap();
        let loaded = ssp_system::load_system(&path)?;
        StudyLayout::from_description(&loaded.description)
    }

    fn system_file(name: &str) -> String {
        // Cargo runs unit tests in the crate's folder (and sets CARGO_MANIFEST_DIR to it).
        let crate_dir = std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_else(|| ".".into());
        let path = Path::new(&crate_dir).join("../../systems").join(name);
        std::fs::read_to_string(path).unwrap()
    }

    /// The FISC's figure: the columns it needs (a recording may keep only these), the limits it
    /// reads as start values, every estimate with its role.
    #[test]
    fn the_fisc_system_lists_what_its_figure_and_metrics_need() {
        let layout = load(&system_file("ce150-fisc.ssd")).unwrap();
        let columns = layout.columns();
        assert!(!columns.iter().any(|c| c == "time"), "{columns:?}");
        for name in [
            "plant.x[1]",
            "plant.x[5]",
            "controller.psi_ref",
            "controller.u2",
            "plant.d_psi",
            "controller.sigma_v",
            "controller.a_h21",
            "controller.a_v25",
            "controller.a_v55",
        ] {
            assert!(columns.iter().any(|c| c == name), "{name} in {columns:?}");
        }
        assert!(
            !columns
                .iter()
                .any(|c| c.ends_with("_min") || c.ends_with("_max"))
        );
        assert_eq!(
            layout.start_values(),
            [
                "controller.u1_min",
                "controller.u1_max",
                "controller.u2_min",
                "controller.u2_max"
            ]
        );
        let estimates: Vec<&str> = layout
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .filter(|s| s.role == SeriesRole::Estimate)
            .map(|s| s.label.as_str())
            .collect();
        assert_eq!(
            estimates,
            [
                "a_h21", "a_h22", "a_h23", "a_v22", "a_v23", "a_v55", "a_v25"
            ]
        );
        let disturbances = layout.panels.iter().find(|p| p.title.contains("d(t)"));
        assert!(disturbances.unwrap().only_when_nonzero);
        let error = layout.panels.iter().find(|p| p.title.contains("e_psi"));
        assert_eq!(
            error.unwrap().series[0].minus.as_deref(),
            Some("controller.psi_ref")
        );
        assert_eq!(layout.axes[1].lower.as_deref(), Some("controller.u2_min"));
        // The PID's system reads the same limits.
        let pid = load(&system_file("ce150-pid.ssd")).unwrap();
        assert_eq!(pid.start_values(), layout.start_values());
    }

    /// Where the shipped systems keep the annotation (on the System, which OMSimulator accepts),
    /// a root-level one as before, and two of them.
    #[test]
    fn the_annotation_is_read_from_the_system_or_the_root_but_not_twice() {
        let text = system_file("ce150-fisc.ssd");
        let shipped = load(&text).unwrap();
        let opening = "<ssc:Annotation type=\"org.ce150-fisc.study\">";
        let (_, after) = text.split_once(opening).unwrap();
        let (content, _) = after.split_once("</ssc:Annotation>").unwrap();
        let annotation = format!("{opening}{content}</ssc:Annotation>");
        let annotation = annotation.as_str();
        let moved = text.replace(annotation, "").replace(
            "</ssd:SystemStructureDescription>",
            &format!(
                "<ssd:Annotations>{annotation}</ssd:Annotations></ssd:SystemStructureDescription>"
            ),
        );
        assert_ne!(moved, text);
        assert_eq!(load(&moved).unwrap(), shipped);
        let twice = text.replace(
            "</ssd:SystemStructureDescription>",
            &format!(
                "<ssd:Annotations>{annotation}</ssd:Annotations></ssd:SystemStructureDescription>"
            ),
        );
        let message = load(&twice).unwrap_err().to_string();
        assert!(
            message.contains("a second org.ce150-fisc.study"),
            "{message}"
        );
    }

    #[test]
    fn an_unknown_series_role_is_refused_with_its_line() {
        let text = system_file("ce150-fisc.ssd").replace(
            "<Series column=\"controller.sigma_h\" label=\"sigma_h\"/>",
            "<Series column=\"controller.sigma_h\" label=\"sigma_h\" role=\"dotted\"/>",
        );
        let message = load(&text).unwrap_err().to_string();
        assert!(
            message.contains("unknown series role \"dotted\""),
            "{message}"
        );
        assert!(message.contains("system.ssd:"), "{message}");
    }
}
