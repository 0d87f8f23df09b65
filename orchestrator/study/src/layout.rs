//! What the study needs to know about a system, read from the system file itself: which
//! component is the controller, what its axes are (output, reference, control), which variants
//! the controller offers (e.g. the FISC's switching laws), which panels the figure shows and
//! where the presets come from. A new controller in the study is a new system file with this
//! annotation, not new code.
//!
//! The data is an SSP vendor annotation (SSP 1.0 allows any number of them; other tools ignore
//! types they do not know) on the SystemStructureDescription:
//!
//! ```xml
//! <ssd:Annotations>
//!   <ssc:Annotation type="org.ce150-fisc.study">
//!     <Study label="FISC" plant="plant" controller="controller" presets="controller">
//!       <Axis name="psi" output="plant.x[1]" reference="controller.psi_ref" control="controller.u1"/>
//!       <Axis name="phi" output="plant.x[5]" reference="controller.phi_ref" control="controller.u2"/>
//!       <Variant name="takagi-sugeno" default="true">
//!         <Set variable="switching" value="takagi_sugeno"/>
//!       </Variant>
//!       <Panel title="(a) elevation psi" unit="rad">
//!         <Series column="plant.x[1]" label="psi"/>
//!         <Series column="controller.psi_ref" label="psi_ref" role="reference"/>
//!       </Panel>
//!     </Study>
//!   </ssc:Annotation>
//! </ssd:Annotations>
//! ```
//!
//! - `controller`: the component that a variant's `Set` and a preset apply to;
//! - `presets`: the component whose FMU ships the presets as `resources/<name>.ssv`;
//! - `Axis`: result columns (`component.variable`) of one controlled axis, for the metrics and
//!   the comparison overlays;
//! - `Variant`: a named set of values (`Set variable` of the controller); `default="true"`
//!   marks the one used when none is asked for (it names what the FMU's defaults are);
//! - `Panel`/`Series`: the figure, one panel per element; `role="reference"` series are drawn
//!   dashed, under the responses.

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
}

#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub column: String,
    pub label: String,
    pub role: SeriesRole,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub unit: String,
    pub series: Vec<Series>,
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
                    series: element
                        .children_named("Series")
                        .map(|s| {
                            Ok(Series {
                                column: attribute(s, "column", file)?,
                                label: attribute(s, "label", file)?,
                                role: match s.attr("role") {
                                    Some("reference") => SeriesRole::Reference,
                                    _ => SeriesRole::Response,
                                },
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
    /// control, then every panel's series, each once, in that order. A study run records (and
    /// keeps in memory) these, and by default writes only these to its CSV.
    pub fn columns(&self) -> Vec<String> {
        let mut columns: Vec<String> = Vec::new();
        let axes = self
            .axes
            .iter()
            .flat_map(|a| [&a.output, &a.reference, &a.control]);
        let series = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter().map(|s| &s.column));
        for name in axes.chain(series) {
            if !columns.contains(name) {
                columns.push(name.clone());
            }
        }
        columns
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
