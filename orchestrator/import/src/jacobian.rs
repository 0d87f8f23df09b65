//! Jacobians of one FMU instance: FMI 2.0's partial derivatives of the "unknowns" (state
//! derivatives and outputs) with respect to the "knowns" (continuous states and inputs), section
//! 3.2.2 (Model Exchange) and 4.2.1 (Co-Simulation: outputs with respect to inputs).
//!
//! - [`JacobianLayout`] names the rows and columns: built from the model description
//!   ([`JacobianLayout::model_exchange`], [`JacobianLayout::co_simulation`]) with the declared
//!   sparsity of `ModelStructure` (`dependencies`; absent means "depends on every known"). An
//!   output that *is* a continuous state (the Reference FMUs' and our plant's outputs) gets the
//!   exact unit row, whatever its `dependencies` say.
//! - [`JacobianAssembler`] fills the dense matrix (row-major, unknowns x knowns) from
//!   `fmi2GetDirectionalDerivative` (`fmi3GetDirectionalDerivative` for an FMI 3.0 instance
//!   through its scalar view) when the FMU provides it, else by finite differences
//!   (forward for a solver's Newton matrix, central for linearization) with steps from the
//!   variables' nominals. Columns that share no row in the declared pattern are evaluated
//!   together (Curtis-Powell-Reed grouping), so a sparse Jacobian costs one evaluation per group,
//!   not per column; a dense one costs one per column.
//!
//! Everything is allocated in [`JacobianAssembler::new`]; [`JacobianAssembler::evaluate`]
//! allocates nothing. A finite-difference evaluation leaves the instance's states and inputs as
//! it found them (each perturbation is undone before the next).

use std::fmt;

use model_description::{Causality, ModelDescription, VariableKind};

use super::any::AnyInstance;
use super::error::{FmiError, FmiErrorKind};
use super::instance::Instance;

/// A column of the Jacobian: a known of FMI 2.0's directional derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Known {
    pub name: String,
    pub value_reference: u32,
    pub kind: KnownKind,
    /// The variable's `nominal` (1 when absent or not usable): the scale of its finite-difference
    /// step.
    pub nominal: f64,
}

/// What a known is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KnownKind {
    /// Continuous state number `index` (the order of `ModelStructure/Derivatives`).
    State { index: usize },
    /// A Real input.
    Input,
}

/// A row of the Jacobian: an unknown of FMI 2.0's directional derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Unknown {
    pub name: String,
    pub value_reference: u32,
    pub kind: UnknownKind,
}

/// What an unknown is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnknownKind {
    /// The derivative of continuous state number `index`.
    Derivative { index: usize },
    /// A Real output.
    Output,
    /// A Real output that is continuous state number `index` itself: its row is the unit row of
    /// that state, known without any call.
    StateOutput { index: usize },
}

/// A problem with the model description that keeps a Jacobian from being laid out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LayoutError(pub String);

impl fmt::Display for LayoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LayoutError {}

/// The rows and columns of one instance's Jacobian and its declared sparsity.
#[derive(Clone, Debug, PartialEq)]
pub struct JacobianLayout {
    pub unknowns: Vec<Unknown>,
    pub knowns: Vec<Known>,
    /// `pattern[i * knowns.len() + j]`: unknown `i` may depend on known `j` (from the declared
    /// dependencies; true where nothing is declared).
    pub pattern: Vec<bool>,
    /// The number of continuous states (of `ModelStructure/Derivatives`).
    pub states: usize,
    /// The model description declares `providesDirectionalDerivative` for this interface.
    pub provides_directional_derivative: bool,
}

/// The nominal of a Real variable, usable as a step scale (positive and finite), else 1.
fn usable_nominal(kind: &VariableKind) -> f64 {
    match kind {
        VariableKind::Real {
            nominal: Some(n), ..
        } if n.is_finite() && *n != 0.0 => n.abs(),
        _ => 1.0,
    }
}

/// 0-based ModelVariables indices of the continuous states, in the order of
/// `ModelStructure/Derivatives`, and of the derivatives.
fn state_variables(md: &ModelDescription) -> Result<(Vec<usize>, Vec<usize>), LayoutError> {
    let mut states = Vec::with_capacity(md.model_structure.derivatives.len());
    let mut derivatives = Vec::with_capacity(md.model_structure.derivatives.len());
    for unknown in &md.model_structure.derivatives {
        let index = (unknown.index as usize)
            .checked_sub(1)
            .filter(|&i| i < md.model_variables.len())
            .ok_or_else(|| {
                LayoutError(format!(
                    "ModelStructure/Derivatives names variable {} of {}",
                    unknown.index,
                    md.model_variables.len()
                ))
            })?;
        let variable = &md.model_variables[index];
        let state = match &variable.kind {
            VariableKind::Real {
                derivative: Some(d),
                ..
            } => (*d as usize)
                .checked_sub(1)
                .filter(|&i| i < md.model_variables.len()),
            _ => None,
        }
        .ok_or_else(|| {
            LayoutError(format!(
                "the derivative '{}' names no state (its derivative attribute)",
                variable.name
            ))
        })?;
        states.push(state);
        derivatives.push(index);
    }
    Ok((states, derivatives))
}

/// The ModelVariables index of the Real variable with value reference `vr` and causality
/// `causality`.
fn real_variable(
    md: &ModelDescription,
    vr: u32,
    causality: Causality,
    what: &str,
) -> Result<usize, LayoutError> {
    md.model_variables
        .iter()
        .position(|v| {
            v.value_reference == vr
                && v.causality == causality
                && matches!(v.kind, VariableKind::Real { .. })
        })
        .ok_or_else(|| {
            LayoutError(format!(
                "no Real {what} with value reference {vr} in the model description"
            ))
        })
}

impl JacobianLayout {
    /// Model Exchange: rows are the state derivatives, then `outputs` (value references of Real
    /// outputs); columns are the continuous states, then `inputs` (value references of Real
    /// inputs). The sparsity is `ModelStructure`'s `Derivatives` and `Outputs` dependencies.
    pub fn model_exchange(
        md: &ModelDescription,
        outputs: &[u32],
        inputs: &[u32],
    ) -> Result<Self, LayoutError> {
        let provides = md
            .model_exchange
            .as_ref()
            .is_some_and(|me| me.provides_directional_derivative);
        Self::build(md, outputs, inputs, true, provides)
    }

    /// Co-Simulation: rows are `outputs`, columns `inputs` (no states: a CS FMU integrates its own).
    pub fn co_simulation(
        md: &ModelDescription,
        outputs: &[u32],
        inputs: &[u32],
    ) -> Result<Self, LayoutError> {
        let provides = md
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.provides_directional_derivative);
        Self::build(md, outputs, inputs, false, provides)
    }

    fn build(
        md: &ModelDescription,
        outputs: &[u32],
        inputs: &[u32],
        with_states: bool,
        provides_directional_derivative: bool,
    ) -> Result<Self, LayoutError> {
        let (state_indices, derivative_indices) = if with_states {
            state_variables(md)?
        } else {
            (Vec::new(), Vec::new())
        };
        // Columns, with the ModelVariables index each stands for.
        let mut knowns = Vec::with_capacity(state_indices.len() + inputs.len());
        let mut known_variables = Vec::with_capacity(knowns.capacity());
        for (index, &v) in state_indices.iter().enumerate() {
            let variable = &md.model_variables[v];
            knowns.push(Known {
                name: variable.name.clone(),
                value_reference: variable.value_reference,
                kind: KnownKind::State { index },
                nominal: usable_nominal(&variable.kind),
            });
            known_variables.push(v);
        }
        for &vr in inputs {
            let v = real_variable(md, vr, Causality::Input, "input")?;
            let variable = &md.model_variables[v];
            knowns.push(Known {
                name: variable.name.clone(),
                value_reference: vr,
                kind: KnownKind::Input,
                nominal: usable_nominal(&variable.kind),
            });
            known_variables.push(v);
        }
        // Rows, with their declared dependencies.
        let mut unknowns = Vec::with_capacity(derivative_indices.len() + outputs.len());
        let mut dependencies: Vec<Option<&[u32]>> = Vec::with_capacity(unknowns.capacity());
        for (index, (&v, declared)) in derivative_indices
            .iter()
            .zip(&md.model_structure.derivatives)
            .enumerate()
        {
            let variable = &md.model_variables[v];
            unknowns.push(Unknown {
                name: variable.name.clone(),
                value_reference: variable.value_reference,
                kind: UnknownKind::Derivative { index },
            });
            dependencies.push(declared.dependencies.as_deref());
        }
        for &vr in outputs {
            let v = real_variable(md, vr, Causality::Output, "output")?;
            let variable = &md.model_variables[v];
            let kind = match state_indices.iter().position(|&s| s == v) {
                Some(index) => UnknownKind::StateOutput { index },
                None => UnknownKind::Output,
            };
            let declared = md
                .model_structure
                .outputs
                .iter()
                .find(|u| u.index as usize == v + 1)
                .and_then(|u| u.dependencies.as_deref());
            unknowns.push(Unknown {
                name: variable.name.clone(),
                value_reference: vr,
                kind,
            });
            dependencies.push(declared);
        }
        let columns = knowns.len();
        let mut pattern = vec![false; unknowns.len() * columns];
        for (i, (unknown, declared)) in unknowns.iter().zip(&dependencies).enumerate() {
            let row = &mut pattern[i * columns..(i + 1) * columns];
            match (unknown.kind, declared) {
                (UnknownKind::StateOutput { index }, _) => row[index] = true,
                (_, None) => row.fill(true),
                (_, Some(list)) => {
                    for &d in *list {
                        if let Some(j) = known_variables.iter().position(|&v| v + 1 == d as usize) {
                            row[j] = true;
                        }
                    }
                }
            }
        }
        Ok(Self {
            unknowns,
            knowns,
            pattern,
            states: state_indices.len(),
            provides_directional_derivative,
        })
    }

    /// Whether unknown `i` may depend on known `j`.
    pub fn depends(&self, i: usize, j: usize) -> bool {
        self.pattern[i * self.knowns.len() + j]
    }
}

/// How the assembler gets the partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianMethod {
    /// `fmi2GetDirectionalDerivative` (exact, if the FMU's are).
    DirectionalDerivatives,
    /// `(f(v + h) - f(v)) / h`, `h = sqrt(eps) max(|v|, nominal)`: one evaluation per column
    /// group (the Newton matrix of an implicit solver needs no more).
    ForwardDifference,
    /// `(f(v + h) - f(v - h)) / 2h`, `h = eps^(1/3) max(|v|, nominal)`: two evaluations per
    /// column group, error of order h^2 (linearization).
    CentralDifference,
}

impl JacobianMethod {
    /// Directional derivatives when the layout says the FMU provides them, else `fallback`.
    pub fn preferred(layout: &JacobianLayout, fallback: JacobianMethod) -> Self {
        if layout.provides_directional_derivative {
            Self::DirectionalDerivatives
        } else {
            fallback
        }
    }
}

/// Greedy column grouping: each column joins the first group none of whose columns shares a row
/// with it. Columns that no row depends on are left out.
fn column_groups(layout: &JacobianLayout) -> Vec<Vec<usize>> {
    let (rows, columns) = (layout.unknowns.len(), layout.knowns.len());
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_rows: Vec<Vec<bool>> = Vec::new();
    for j in 0..columns {
        let column: Vec<bool> = (0..rows).map(|i| layout.depends(i, j)).collect();
        if !column.iter().any(|&d| d) {
            continue;
        }
        let slot = group_rows
            .iter()
            .position(|used| used.iter().zip(&column).all(|(&u, &c)| !(u && c)));
        match slot {
            Some(g) => {
                groups[g].push(j);
                for (u, &c) in group_rows[g].iter_mut().zip(&column) {
                    *u |= c;
                }
            }
            None => {
                groups.push(vec![j]);
                group_rows.push(column);
            }
        }
    }
    groups
}

/// Fills an instance's Jacobian (see the module documentation).
#[derive(Debug)]
pub struct JacobianAssembler {
    layout: JacobianLayout,
    method: JacobianMethod,
    groups: Vec<Vec<usize>>,
    /// Value references of the unknowns the FMU is asked for (all but the state outputs), and
    /// their row numbers.
    called_unknown_vrs: Vec<u32>,
    called_rows: Vec<usize>,
    known_vrs: Vec<u32>,
    /// The outputs among the unknowns (value references), in row order.
    output_vrs: Vec<u32>,
    /// The inputs among the knowns (value references) and their column numbers.
    input_vrs: Vec<u32>,
    input_columns: Vec<usize>,
    // Scratch.
    seed: Vec<f64>,
    response: Vec<f64>,
    states: Vec<f64>,
    perturbed_states: Vec<f64>,
    inputs: Vec<f64>,
    perturbed_inputs: Vec<f64>,
    base_derivatives: Vec<f64>,
    derivatives: Vec<f64>,
    base_outputs: Vec<f64>,
    outputs: Vec<f64>,
    steps: Vec<f64>,
    evaluations: u64,
}

impl JacobianAssembler {
    /// An assembler for `layout` using `method`. Directional derivatives with a layout whose FMU
    /// does not declare them are refused by [`Self::evaluate`] (naming the flag, calling nothing).
    pub fn new(layout: JacobianLayout, method: JacobianMethod) -> Self {
        let groups = column_groups(&layout);
        let mut called_unknown_vrs = Vec::new();
        let mut called_rows = Vec::new();
        let mut output_vrs = Vec::new();
        for (i, unknown) in layout.unknowns.iter().enumerate() {
            match unknown.kind {
                UnknownKind::StateOutput { .. } => {}
                UnknownKind::Derivative { .. } => {
                    called_unknown_vrs.push(unknown.value_reference);
                    called_rows.push(i);
                }
                UnknownKind::Output => {
                    called_unknown_vrs.push(unknown.value_reference);
                    called_rows.push(i);
                    output_vrs.push(unknown.value_reference);
                }
            }
        }
        let mut input_vrs = Vec::new();
        let mut input_columns = Vec::new();
        for (j, known) in layout.knowns.iter().enumerate() {
            if known.kind == KnownKind::Input {
                input_vrs.push(known.value_reference);
                input_columns.push(j);
            }
        }
        let known_vrs = layout.knowns.iter().map(|k| k.value_reference).collect();
        let (n, m) = (layout.knowns.len(), called_unknown_vrs.len());
        let states = layout.states;
        let inputs = input_vrs.len();
        let outputs = output_vrs.len();
        Self {
            method,
            groups,
            called_unknown_vrs,
            called_rows,
            known_vrs,
            output_vrs,
            input_vrs,
            input_columns,
            seed: vec![0.0; n],
            response: vec![0.0; m],
            states: vec![0.0; states],
            perturbed_states: vec![0.0; states],
            inputs: vec![0.0; inputs],
            perturbed_inputs: vec![0.0; inputs],
            base_derivatives: vec![0.0; states],
            derivatives: vec![0.0; states],
            base_outputs: vec![0.0; outputs],
            outputs: vec![0.0; outputs],
            steps: vec![0.0; n],
            evaluations: 0,
            layout,
        }
    }

    pub fn layout(&self) -> &JacobianLayout {
        &self.layout
    }

    pub fn method(&self) -> JacobianMethod {
        self.method
    }

    /// The number of column groups (evaluations per Jacobian for directional derivatives and
    /// forward differences; twice that for central differences).
    pub fn group_count(&self) -> usize {
        self.groups.len()
    }

    /// FMU evaluations made so far: directional-derivative calls, or derivative/output
    /// evaluations at perturbed points.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Replaces the step scales of the state columns (e.g. with
    /// `fmi2GetNominalsOfContinuousStates`); non-positive or non-finite values count as 1.
    pub fn set_state_nominals(&mut self, nominals: &[f64]) {
        for known in &mut self.layout.knowns {
            if let KnownKind::State { index } = known.kind
                && let Some(&n) = nominals.get(index)
            {
                known.nominal = if n.is_finite() && n != 0.0 {
                    n.abs()
                } else {
                    1.0
                };
            }
        }
    }

    /// Fills `jacobian` (row-major, `unknowns x knowns`) at the instance's current point. For
    /// Model Exchange the instance must be in continuous-time mode (or event mode) with its time,
    /// states and inputs set. Entries outside the declared pattern are zero.
    pub fn evaluate<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        jacobian: &mut [f64],
    ) -> Result<(), FmiError> {
        let columns = self.layout.knowns.len();
        let expected = self.layout.unknowns.len() * columns;
        let refusal = |kind| FmiError {
            instance_name: instance.name().to_owned(),
            model_identifier: instance.model_identifier().to_owned(),
            function: "fmi2GetDirectionalDerivative",
            kind,
            logged_message: None,
        };
        if jacobian.len() != expected {
            return Err(refusal(FmiErrorKind::LengthMismatch {
                value_references: expected,
                values: jacobian.len(),
            }));
        }
        // An FMU may export the function without declaring it (the Reference FMUs do, and
        // refuse the call): only the declaration counts, and nothing is called without it.
        if self.method == JacobianMethod::DirectionalDerivatives
            && !self.layout.provides_directional_derivative
        {
            return Err(refusal(FmiErrorKind::Unsupported(
                "providesDirectionalDerivative",
            )));
        }
        jacobian.fill(0.0);
        for (i, unknown) in self.layout.unknowns.iter().enumerate() {
            if let UnknownKind::StateOutput { index } = unknown.kind {
                jacobian[i * columns + index] = 1.0;
            }
        }
        if self.called_rows.is_empty() {
            return Ok(());
        }
        match self.method {
            JacobianMethod::DirectionalDerivatives => self.directional(instance, jacobian),
            JacobianMethod::ForwardDifference => self.differences(instance, jacobian, false),
            JacobianMethod::CentralDifference => self.differences(instance, jacobian, true),
        }
    }

    /// Writes the response of one group into the matrix: row `i` of the response belongs to the
    /// group's column that row depends on (at most one, by construction of the groups).
    fn scatter(
        layout: &JacobianLayout,
        group: &[usize],
        rows: &[usize],
        response: &[f64],
        scale: &[f64],
        jacobian: &mut [f64],
    ) {
        let columns = layout.knowns.len();
        for (&i, &value) in rows.iter().zip(response) {
            if let Some(&j) = group.iter().find(|&&j| layout.depends(i, j)) {
                jacobian[i * columns + j] = value / scale[j];
            }
        }
    }

    fn directional<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        jacobian: &mut [f64],
    ) -> Result<(), FmiError> {
        self.steps.fill(1.0);
        for group in &self.groups {
            self.seed.fill(0.0);
            for &j in group {
                self.seed[j] = 1.0;
            }
            instance.get_directional_derivative(
                &self.called_unknown_vrs,
                &self.known_vrs,
                &self.seed,
                &mut self.response,
            )?;
            self.evaluations += 1;
            Self::scatter(
                &self.layout,
                group,
                &self.called_rows,
                &self.response,
                &self.steps,
                jacobian,
            );
        }
        Ok(())
    }

    /// Derivatives and outputs at the instance's current point into `derivatives`/`outputs`.
    fn evaluate_point<U: JacobianUnit>(
        instance: &mut U,
        output_vrs: &[u32],
        derivatives: &mut [f64],
        outputs: &mut [f64],
    ) -> Result<(), FmiError> {
        if !derivatives.is_empty() {
            instance.get_derivatives(derivatives)?;
        }
        if !outputs.is_empty() {
            instance.get_real(output_vrs, outputs)?;
        }
        Ok(())
    }

    /// Sets the perturbed knowns `v + sign h` of `group` (or the base point for `sign = 0`).
    fn perturb<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        group: &[usize],
        sign: f64,
    ) -> Result<(), FmiError> {
        self.perturbed_states.copy_from_slice(&self.states);
        self.perturbed_inputs.copy_from_slice(&self.inputs);
        let (mut states_changed, mut inputs_changed) = (false, false);
        for &j in group {
            let step = sign * self.steps[j];
            match self.layout.knowns[j].kind {
                KnownKind::State { index } => {
                    self.perturbed_states[index] += step;
                    states_changed = true;
                }
                KnownKind::Input => {
                    if let Some(k) = self.input_columns.iter().position(|&c| c == j) {
                        self.perturbed_inputs[k] += step;
                        inputs_changed = true;
                    }
                }
            }
        }
        if states_changed {
            instance.set_continuous_states(&self.perturbed_states)?;
        }
        if inputs_changed {
            instance.set_real(&self.input_vrs, &self.perturbed_inputs)?;
        }
        Ok(())
    }

    /// Undoes [`Self::perturb`] for `group`.
    fn restore<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        group: &[usize],
    ) -> Result<(), FmiError> {
        let touches =
            |kind: fn(KnownKind) -> bool| group.iter().any(|&j| kind(self.layout.knowns[j].kind));
        if touches(|k| matches!(k, KnownKind::State { .. })) {
            instance.set_continuous_states(&self.states)?;
        }
        if touches(|k| k == KnownKind::Input) {
            instance.set_real(&self.input_vrs, &self.inputs)?;
        }
        Ok(())
    }

    fn differences<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        jacobian: &mut [f64],
        central: bool,
    ) -> Result<(), FmiError> {
        if self.layout.states > 0 {
            instance.get_continuous_states(&mut self.states)?;
        }
        if !self.input_vrs.is_empty() {
            instance.get_real(&self.input_vrs, &mut self.inputs)?;
        }
        let factor = if central {
            f64::EPSILON.cbrt()
        } else {
            f64::EPSILON.sqrt()
        };
        for (j, known) in self.layout.knowns.iter().enumerate() {
            let value = match known.kind {
                KnownKind::State { index } => self.states[index],
                KnownKind::Input => self
                    .input_columns
                    .iter()
                    .position(|&c| c == j)
                    .map_or(0.0, |k| self.inputs[k]),
            };
            // A step that is exactly representable around the value, so that the divisor is the
            // step actually taken.
            let h = factor * value.abs().max(known.nominal);
            self.steps[j] = (value + h) - value;
        }
        if !central {
            Self::evaluate_point(
                instance,
                &self.output_vrs,
                &mut self.base_derivatives,
                &mut self.base_outputs,
            )?;
            self.evaluations += 1;
        }
        let groups = std::mem::take(&mut self.groups);
        let result = self.difference_groups(instance, jacobian, central, &groups);
        self.groups = groups;
        result
    }

    fn difference_groups<U: JacobianUnit>(
        &mut self,
        instance: &mut U,
        jacobian: &mut [f64],
        central: bool,
        groups: &[Vec<usize>],
    ) -> Result<(), FmiError> {
        for group in groups {
            self.perturb(instance, group, 1.0)?;
            let evaluated = Self::evaluate_point(
                instance,
                &self.output_vrs,
                &mut self.derivatives,
                &mut self.outputs,
            );
            self.evaluations += 1;
            if central && evaluated.is_ok() {
                // f(v + h) is kept in derivatives/outputs; f(v - h) goes to the base vectors.
                let minus = self.perturb(instance, group, -1.0).and_then(|()| {
                    Self::evaluate_point(
                        instance,
                        &self.output_vrs,
                        &mut self.base_derivatives,
                        &mut self.base_outputs,
                    )
                });
                self.evaluations += 1;
                self.restore(instance, group)?;
                minus?;
            } else {
                self.restore(instance, group)?;
            }
            evaluated?;
            let divisor = if central { 2.0 } else { 1.0 };
            for (k, &i) in self.called_rows.iter().enumerate() {
                let difference = match self.layout.unknowns[i].kind {
                    UnknownKind::Derivative { index } => {
                        self.derivatives[index] - self.base_derivatives[index]
                    }
                    _ => {
                        let o = k - self.base_derivatives.len();
                        self.outputs[o] - self.base_outputs[o]
                    }
                };
                self.response[k] = difference / divisor;
            }
            Self::scatter(
                &self.layout,
                group,
                &self.called_rows,
                &self.response,
                &self.steps,
                jacobian,
            );
        }
        Ok(())
    }
}

/// What the assembler calls on an instance: an FMI 2.0 [`Instance`], or an instance of either
/// standard ([`AnyInstance`]; an FMI 3.0 one through its scalar view, whose layout declares
/// directional derivatives where the FMU does and its Jacobian's variables are Float64, then
/// `fmi3GetDirectionalDerivative`, else differences).
pub trait JacobianUnit {
    fn name(&self) -> &str;
    fn model_identifier(&self) -> &str;
    fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmiError>;
    fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError>;
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError>;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError>;
    fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError>;
    fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError>;
}

macro_rules! jacobian_unit {
    ($($type:ty),*) => {$(
        impl JacobianUnit for $type {
            fn name(&self) -> &str {
                <$type>::name(self)
            }
            fn model_identifier(&self) -> &str {
                <$type>::model_identifier(self)
            }
            fn get_directional_derivative(
                &mut self,
                unknowns: &[u32],
                knowns: &[u32],
                dv_known: &[f64],
                dv_unknown: &mut [f64],
            ) -> Result<(), FmiError> {
                <$type>::get_directional_derivative(self, unknowns, knowns, dv_known, dv_unknown)
            }
            fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError> {
                <$type>::get_derivatives(self, derivatives)
            }
            fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
                <$type>::get_real(self, vrs, values)
            }
            fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
                <$type>::set_real(self, vrs, values)
            }
            fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError> {
                <$type>::get_continuous_states(self, states)
            }
            fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError> {
                <$type>::set_continuous_states(self, states)
            }
        }
    )*};
}

jacobian_unit!(Instance, AnyInstance);
