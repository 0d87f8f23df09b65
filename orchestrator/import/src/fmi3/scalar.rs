//! [`ScalarInstance`]: an FMI 3.0 instance addressed through its [`ScalarView`]: the getters and
//! setters of FMI 2.0's shape (Real, Integer, Boolean, String, by the view's value references,
//! one value per element), which the masters call, turned into the FMI 3.0 calls of each type
//! over whole variables.
//!
//! A batch is split by FMI 3.0 type; each variable it touches is transferred whole (an FMI 3.0
//! get or set of an array moves every element), once per batch however many of its elements the
//! batch names. Setting some elements of an array sets the others to the values they were last
//! set to (their start values at first). Integer conversions are checked: a value that does not
//! fit is an error naming it, nothing of the batch is set. After the first call of each shape
//! nothing is allocated (scratch buffers are kept), except for strings and binaries.

use std::sync::Arc;

use model_description::fmi3::{self, BaseType as Base3, VariableKind as Kind3};

use super::fmu::Fmu3;
use super::instance::{DoStepResult, Instance3};
use super::view::{Element, ScalarView, ViewVariable};
use crate::error::{FmiError, FmiErrorKind};
use crate::instance::InstantiateOptions;
use crate::me::{EventInfo, StepCompletion};

/// The last values set of a settable variable (all its elements), for partial sets of arrays.
#[derive(Clone, Debug)]
pub(crate) enum Shadow {
    Float32(Vec<f32>),
    Float64(Vec<f64>),
    Int8(Vec<i8>),
    UInt8(Vec<u8>),
    Int16(Vec<i16>),
    UInt16(Vec<u16>),
    Int32(Vec<i32>),
    UInt32(Vec<u32>),
    Int64(Vec<i64>),
    UInt64(Vec<u64>),
    Boolean(Vec<bool>),
    String(Vec<String>),
    Binary(Vec<Vec<u8>>),
}

/// Scratch buffers of one type for a batch: the variables' value references and their values.
struct Buffer<T> {
    vrs: Vec<u32>,
    values: Vec<T>,
    /// The view variables gathered, parallel to `vrs`.
    variables: Vec<usize>,
}

impl<T> Default for Buffer<T> {
    fn default() -> Self {
        Buffer {
            vrs: Vec::new(),
            values: Vec::new(),
            variables: Vec::new(),
        }
    }
}

#[derive(Default)]
struct Scratch {
    f32: Buffer<f32>,
    f64: Buffer<f64>,
    i8: Buffer<i8>,
    u8: Buffer<u8>,
    i16: Buffer<i16>,
    u16: Buffer<u16>,
    i32: Buffer<i32>,
    u32: Buffer<u32>,
    i64: Buffer<i64>,
    u64: Buffer<u64>,
    bool: Buffer<bool>,
}

/// A numeric (or Boolean) FMI 3.0 type as the batches move it.
trait Typed: Copy + Default + std::fmt::Display {
    const BASE: Base3;
    fn buffer(scratch: &mut Scratch) -> &mut Buffer<Self>;
    fn shadow(shadow: &mut Shadow) -> Option<&mut Vec<Self>>;
    fn get(instance: &mut Instance3, vrs: &[u32], values: &mut [Self]) -> Result<(), FmiError>;
    fn set(instance: &mut Instance3, vrs: &[u32], values: &[Self]) -> Result<(), FmiError>;
}

macro_rules! typed {
    ($($type:ty, $base:ident, $field:ident, $get:ident, $set:ident;)*) => {
        $(
            impl Typed for $type {
                const BASE: Base3 = Base3::$base;
                fn buffer(scratch: &mut Scratch) -> &mut Buffer<Self> {
                    &mut scratch.$field
                }
                fn shadow(shadow: &mut Shadow) -> Option<&mut Vec<Self>> {
                    match shadow {
                        Shadow::$base(values) => Some(values),
                        _ => None,
                    }
                }
                fn get(instance: &mut Instance3, vrs: &[u32], values: &mut [Self]) -> Result<(), FmiError> {
                    instance.$get(vrs, values)
                }
                fn set(instance: &mut Instance3, vrs: &[u32], values: &[Self]) -> Result<(), FmiError> {
                    instance.$set(vrs, values)
                }
            }
        )*
    };
}

typed! {
    f32, Float32, f32, get_float32, set_float32;
    f64, Float64, f64, get_float64, set_float64;
    i8, Int8, i8, get_int8, set_int8;
    u8, UInt8, u8, get_uint8, set_uint8;
    i16, Int16, i16, get_int16, set_int16;
    u16, UInt16, u16, get_uint16, set_uint16;
    i32, Int32, i32, get_int32, set_int32;
    u32, UInt32, u32, get_uint32, set_uint32;
    i64, Int64, i64, get_int64, set_int64;
    u64, UInt64, u64, get_uint64, set_uint64;
    bool, Boolean, bool, get_boolean, set_boolean;
}

/// What the view's Real / Integer / Boolean batches may contain.
const REALS: [Base3; 2] = [Base3::Float32, Base3::Float64];
const INTEGERS: [Base3; 8] = [
    Base3::Int8,
    Base3::UInt8,
    Base3::Int16,
    Base3::UInt16,
    Base3::Int32,
    Base3::UInt32,
    Base3::Int64,
    Base3::UInt64,
];

/// The start values of a variable the master may set (all its elements), the first shadow.
pub(crate) fn shadow_of(variable: &fmi3::Variable, len: usize) -> Option<Shadow> {
    fn fill<T: Clone + Default>(start: &[T], len: usize) -> Vec<T> {
        match start {
            [single] => vec![single.clone(); len],
            many if many.len() == len => many.to_vec(),
            many => {
                let mut values = many.to_vec();
                values.resize(len, T::default());
                values
            }
        }
    }
    Some(match &variable.kind {
        Kind3::Float32(kind) => Shadow::Float32(fill(&kind.start, len)),
        Kind3::Float64(kind) => Shadow::Float64(fill(&kind.start, len)),
        Kind3::Int8(kind) => Shadow::Int8(fill(&kind.start, len)),
        Kind3::UInt8(kind) => Shadow::UInt8(fill(&kind.start, len)),
        Kind3::Int16(kind) => Shadow::Int16(fill(&kind.start, len)),
        Kind3::UInt16(kind) => Shadow::UInt16(fill(&kind.start, len)),
        Kind3::Int32(kind) => Shadow::Int32(fill(&kind.start, len)),
        Kind3::UInt32(kind) => Shadow::UInt32(fill(&kind.start, len)),
        Kind3::Int64(kind) | Kind3::Enumeration(kind) => Shadow::Int64(fill(&kind.start, len)),
        Kind3::UInt64(kind) => Shadow::UInt64(fill(&kind.start, len)),
        Kind3::Boolean { start } => Shadow::Boolean(fill(start, len)),
        Kind3::String { start } => Shadow::String(fill(start, len)),
        Kind3::Binary { start, .. } => Shadow::Binary(fill(start, len)),
        Kind3::Clock(_) => return None,
    })
}

/// An FMI 3.0 instance behind its scalar view (see the module documentation).
pub struct ScalarInstance {
    instance: Instance3,
    view: Arc<ScalarView>,
    /// Per view variable: the batch it was last gathered in, and its position in the scratch
    /// values of its type then.
    stamps: Vec<u64>,
    positions: Vec<usize>,
    stamp: u64,
    shadows: Vec<Option<Shadow>>,
    initial_shadows: Arc<Vec<Option<Shadow>>>,
    scratch: Scratch,
    /// A `terminateSimulation` of a step that completed: the next step ends the run there.
    pending_termination: Option<f64>,
    /// The buffers of `get_directional_derivative` (kept between calls).
    directional: Directional,
}

/// A directional derivative's FMI 3.0 arguments: the variables of the knowns and unknowns,
/// each once, and the seed and sensitivity of all their elements.
#[derive(Default)]
struct Directional {
    known_vrs: Vec<u32>,
    seed: Vec<f64>,
    unknown_vrs: Vec<u32>,
    sensitivity: Vec<f64>,
    /// Per unknown element asked for, its index in `sensitivity`.
    unknown_at: Vec<usize>,
}

impl std::fmt::Debug for ScalarInstance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ScalarInstance")
            .field("instance", &self.instance)
            .finish_non_exhaustive()
    }
}

impl ScalarInstance {
    /// Instantiates `fmu` for Co-Simulation behind its view.
    pub fn instantiate_co_simulation(
        fmu: &Fmu3,
        instance_name: &str,
        options: InstantiateOptions,
    ) -> Result<ScalarInstance, FmiError> {
        let instance = Instance3::instantiate_co_simulation(fmu, instance_name, options)?;
        Ok(Self::new(fmu, instance))
    }

    /// Instantiates `fmu` for Model Exchange behind its view. The FMU's numbers of continuous
    /// states and event indicators must be those of its model description (the master sizes
    /// its vectors by them).
    pub fn instantiate_model_exchange(
        fmu: &Fmu3,
        instance_name: &str,
        options: InstantiateOptions,
    ) -> Result<ScalarInstance, FmiError> {
        let mut instance = Instance3::instantiate_model_exchange(fmu, instance_name, options)?;
        let view = fmu.view();
        let states = instance.number_of_continuous_states()?;
        let indicators = instance.number_of_event_indicators()?;
        if states != view.state_count() || indicators != view.event_indicator_count() {
            return Err(FmiError {
                instance_name: instance_name.to_owned(),
                model_identifier: instance.model_identifier().to_owned(),
                function: "fmi3GetNumberOfContinuousStates",
                kind: FmiErrorKind::OutOfRange(format!(
                    "the FMU has {states} continuous states and {indicators} event indicators, \
                     its model description {} and {}",
                    view.state_count(),
                    view.event_indicator_count()
                )),
                logged_message: None,
            });
        }
        Ok(Self::new(fmu, instance))
    }

    fn new(fmu: &Fmu3, instance: Instance3) -> ScalarInstance {
        let view = fmu.shared_view();
        let count = view.variables().len();
        ScalarInstance {
            instance,
            view,
            stamps: vec![0; count],
            positions: vec![0; count],
            stamp: 0,
            shadows: fmu.initial_shadows().to_vec(),
            initial_shadows: fmu.shared_initial_shadows(),
            scratch: Scratch::default(),
            pending_termination: None,
            directional: Directional::default(),
        }
    }

    /// The FMI 3.0 instance underneath.
    pub fn instance(&mut self) -> &mut Instance3 {
        &mut self.instance
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        self.instance.name()
    }

    /// The model identifier of the interface instantiated.
    pub fn model_identifier(&self) -> &str {
        self.instance.model_identifier()
    }

    /// The interface instantiated.
    pub fn interface(&self) -> super::library::Interface {
        self.instance.interface()
    }

    /// How many messages the FMU logged with status warning or worse, and the first.
    pub fn logged_problems(&self) -> (u64, Option<String>) {
        self.instance.logged_problems()
    }

    fn error(&self, function: &'static str, reason: String) -> FmiError {
        FmiError {
            instance_name: self.instance.name().to_owned(),
            model_identifier: self.instance.model_identifier().to_owned(),
            function,
            kind: FmiErrorKind::OutOfRange(reason),
            logged_message: None,
        }
    }

    /// The element of each view value reference, checked to be of one of `bases`.
    fn element(
        &self,
        function: &'static str,
        vr: u32,
        bases: &[Base3],
    ) -> Result<(Element, &ViewVariable), FmiError> {
        let element = self
            .view
            .element(vr)
            .ok_or_else(|| self.error(function, format!("no variable has value reference {vr}")))?;
        let variable =
            self.view.variables().get(element.variable).ok_or_else(|| {
                self.error(function, format!("no variable has value reference {vr}"))
            })?;
        if bases.contains(&variable.base_type) {
            Ok((element, variable))
        } else {
            Err(self.error(
                function,
                format!(
                    "value reference {vr} is a {}, not for {function}",
                    variable.base_type
                ),
            ))
        }
    }

    fn check_all(
        &mut self,
        function: &'static str,
        vrs: &[u32],
        values: usize,
        bases: &[Base3],
    ) -> Result<(), FmiError> {
        if vrs.len() != values {
            return Err(FmiError {
                instance_name: self.instance.name().to_owned(),
                model_identifier: self.instance.model_identifier().to_owned(),
                function,
                kind: FmiErrorKind::LengthMismatch {
                    value_references: vrs.len(),
                    values,
                },
                logged_message: None,
            });
        }
        for &vr in vrs {
            self.element(function, vr, bases)?;
        }
        self.stamp += 1;
        Ok(())
    }

    /// Gathers the variables of type `T` that `vrs` touch into `T`'s scratch (each once, at a
    /// position recorded in `positions`); `with_shadow` fills their values from the shadows
    /// (for a set). Returns the number of values.
    fn gather<T: Typed>(&mut self, vrs: &[u32], with_shadow: bool) -> usize {
        let stamp = self.stamp;
        let buffer = T::buffer(&mut self.scratch);
        buffer.vrs.clear();
        buffer.values.clear();
        buffer.variables.clear();
        for &vr in vrs {
            let Some(element) = self.view.element(vr) else {
                continue;
            };
            let Some(variable) = self.view.variables().get(element.variable) else {
                continue;
            };
            if variable.base_type != T::BASE || self.stamps[element.variable] == stamp {
                continue;
            }
            self.stamps[element.variable] = stamp;
            self.positions[element.variable] = buffer.values.len();
            buffer.vrs.push(variable.value_reference);
            buffer.variables.push(element.variable);
            let start = buffer.values.len();
            buffer.values.resize(start + variable.len, T::default());
            if with_shadow
                && let Some(Some(shadow)) = self.shadows.get_mut(element.variable)
                && let Some(values) = T::shadow(shadow)
                && values.len() == variable.len
            {
                buffer.values[start..].copy_from_slice(values);
            }
        }
        buffer.values.len()
    }

    /// One type's part of a get: gathers, calls the FMU, hands each element's value to `put`
    /// with the position of its value reference in `vrs`.
    fn get_type<T: Typed>(
        &mut self,
        vrs: &[u32],
        mut put: impl FnMut(usize, T) -> Result<(), String>,
        function: &'static str,
    ) -> Result<(), FmiError> {
        if self.gather::<T>(vrs, false) == 0 {
            return Ok(());
        }
        let buffer = T::buffer(&mut self.scratch);
        let (fmu_vrs, values) = (
            std::mem::take(&mut buffer.vrs),
            std::mem::take(&mut buffer.values),
        );
        let mut values = values;
        let mut outcome = T::get(&mut self.instance, &fmu_vrs, &mut values);
        if outcome.is_ok() {
            for (position, &vr) in vrs.iter().enumerate() {
                let Some(element) = self.view.element(vr) else {
                    continue;
                };
                if self
                    .view
                    .variables()
                    .get(element.variable)
                    .map(|v| v.base_type)
                    != Some(T::BASE)
                {
                    continue;
                }
                let index = self.positions[element.variable] + element.offset;
                if let Some(&value) = values.get(index)
                    && let Err(reason) = put(position, value)
                {
                    outcome = Err(self.error(function, reason));
                    break;
                }
            }
        }
        let buffer = T::buffer(&mut self.scratch);
        buffer.vrs = fmu_vrs;
        buffer.values = values;
        outcome
    }

    /// One type's part of a set: gathers the variables with their last values, converts the
    /// batch's values into their elements (`take` gives the value at a position of `vrs`),
    /// calls the FMU and, when it accepts, keeps the values as the new shadows.
    fn set_type<T: Typed>(
        &mut self,
        vrs: &[u32],
        mut take: impl FnMut(usize) -> Result<T, String>,
        function: &'static str,
    ) -> Result<(), FmiError> {
        if self.gather::<T>(vrs, true) == 0 {
            return Ok(());
        }
        let buffer = T::buffer(&mut self.scratch);
        let (fmu_vrs, mut values) = (
            std::mem::take(&mut buffer.vrs),
            std::mem::take(&mut buffer.values),
        );
        let mut outcome = Ok(());
        for (position, &vr) in vrs.iter().enumerate() {
            let Some(element) = self.view.element(vr) else {
                continue;
            };
            if self
                .view
                .variables()
                .get(element.variable)
                .map(|v| v.base_type)
                != Some(T::BASE)
            {
                continue;
            }
            let index = self.positions[element.variable] + element.offset;
            match take(position) {
                Ok(value) => {
                    if let Some(slot) = values.get_mut(index) {
                        *slot = value;
                    }
                }
                Err(reason) => {
                    outcome = Err(self.error(function, reason));
                    break;
                }
            }
        }
        if outcome.is_ok() {
            outcome = T::set(&mut self.instance, &fmu_vrs, &values);
        }
        if outcome.is_ok() {
            // Keep what the FMU took as the variables' values.
            let gathered = std::mem::take(&mut T::buffer(&mut self.scratch).variables);
            for &variable_index in &gathered {
                let (Some(variable), Some(&start)) = (
                    self.view.variables().get(variable_index),
                    self.positions.get(variable_index),
                ) else {
                    continue;
                };
                if let Some(Some(shadow)) = self.shadows.get_mut(variable_index)
                    && let Some(kept) = T::shadow(shadow)
                    && let Some(taken) = values.get(start..start + variable.len)
                {
                    kept.clear();
                    kept.extend_from_slice(taken);
                }
            }
            T::buffer(&mut self.scratch).variables = gathered;
        }
        let buffer = T::buffer(&mut self.scratch);
        buffer.vrs = fmu_vrs;
        buffer.values = values;
        outcome
    }

    /// The Real elements (Float32, Float64) of `vrs`. No allocation after the first call.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetFloat64";
        self.check_all(F, vrs, values.len(), &REALS)?;
        self.get_type::<f32>(
            vrs,
            |i, v| {
                values[i] = f64::from(v);
                Ok(())
            },
            F,
        )?;
        self.get_type::<f64>(
            vrs,
            |i, v| {
                values[i] = v;
                Ok(())
            },
            F,
        )
    }

    /// Sets the Real elements of `vrs` (a Float32 takes the nearest single).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetFloat64";
        self.check_all(F, vrs, values.len(), &REALS)?;
        // Narrowing to the nearest Float32 is the conversion FMI 3.0 tools make.
        #[allow(clippy::cast_possible_truncation)]
        self.set_type::<f32>(vrs, |i| Ok(values[i] as f32), F)?;
        self.set_type::<f64>(vrs, |i| Ok(values[i]), F)
    }

    /// `fmi3GetDirectionalDerivative` in FMI 2.0's shape: `sensitivity[i]` is the derivative
    /// of element `unknowns[i]` in the direction `seed` over the elements `knowns` (view value
    /// references, Float64 only). Each variable is passed whole, once: the seed of an array's
    /// other elements is zero, and of the sensitivity only the elements asked for are kept.
    /// No allocation after the first call of each shape.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), FmiError> {
        const F: &str = "fmi3GetDirectionalDerivative";
        const FLOAT64: [Base3; 1] = [Base3::Float64];
        self.check_all(F, knowns, seed.len(), &FLOAT64)?;
        self.check_all(F, unknowns, sensitivity.len(), &FLOAT64)?;
        let mut directional = std::mem::take(&mut self.directional);
        let d = &mut directional;
        // The knowns' variables, each once, with the seed at their elements.
        d.known_vrs.clear();
        d.seed.clear();
        let stamp = self.stamp;
        for (&vr, &value) in knowns.iter().zip(seed) {
            if let Some(index) = self.place(vr, stamp, &mut d.known_vrs, &mut d.seed)
                && let Some(slot) = d.seed.get_mut(index)
            {
                *slot += value;
            }
        }
        // The unknowns' variables, each once, and where each element asked for lands.
        self.stamp += 1;
        let stamp = self.stamp;
        d.unknown_vrs.clear();
        d.sensitivity.clear();
        d.unknown_at.clear();
        for &vr in unknowns {
            let index = self.place(vr, stamp, &mut d.unknown_vrs, &mut d.sensitivity);
            d.unknown_at.push(index.unwrap_or(usize::MAX));
        }
        let outcome = self.instance.get_directional_derivative(
            &d.unknown_vrs,
            &d.known_vrs,
            &d.seed,
            &mut d.sensitivity,
        );
        if outcome.is_ok() {
            for (value, &index) in sensitivity.iter_mut().zip(&d.unknown_at) {
                if let Some(&found) = d.sensitivity.get(index) {
                    *value = found;
                }
            }
        }
        self.directional = directional;
        outcome
    }

    /// Puts the variable of view element `vr` into `vrs` (its FMI 3.0 value reference) and
    /// `values` (zeros for its elements), once per `stamp`; the index of the element in
    /// `values`.
    fn place(
        &mut self,
        vr: u32,
        stamp: u64,
        vrs: &mut Vec<u32>,
        values: &mut Vec<f64>,
    ) -> Option<usize> {
        let element = self.view.element(vr)?;
        let variable = self.view.variables().get(element.variable)?;
        let (value_reference, len) = (variable.value_reference, variable.len);
        if self.stamps[element.variable] != stamp {
            self.stamps[element.variable] = stamp;
            self.positions[element.variable] = values.len();
            vrs.push(value_reference);
            values.resize(values.len() + len, 0.0);
        }
        Some(self.positions[element.variable] + element.offset)
    }

    /// The Integer elements (Int8 ... UInt64, Enumeration) of `vrs`; a value outside the
    /// 32-bit range is an error.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetInt32";
        self.check_all(F, vrs, values.len(), &INTEGERS)?;
        macro_rules! narrow {
            ($($type:ty),*) => {$(
                self.get_type::<$type>(vrs, |i, v| {
                    values[i] = i32::try_from(v).map_err(|_| {
                        format!("the value {v} does not fit the master's 32-bit Integer")
                    })?;
                    Ok(())
                }, F)?;
            )*};
        }
        narrow!(i8, u8, i16, u16, i32, u32, i64, u64);
        Ok(())
    }

    /// Sets the Integer elements of `vrs`; a value outside the variable's type is an error
    /// (nothing of that type's part of the batch is set).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetInt32";
        self.check_all(F, vrs, values.len(), &INTEGERS)?;
        macro_rules! widen {
            ($($type:ty),*) => {$(
                self.set_type::<$type>(vrs, |i| {
                    <$type>::try_from(values[i]).map_err(|_| {
                        format!("the value {} does not fit a {}", values[i], <$type as Typed>::BASE)
                    })
                }, F)?;
            )*};
        }
        widen!(i8, u8, i16, u16, i32, u32, i64, u64);
        Ok(())
    }

    /// The Boolean elements of `vrs`.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetBoolean";
        self.check_all(F, vrs, values.len(), &[Base3::Boolean])?;
        self.get_type::<bool>(
            vrs,
            |i, v| {
                values[i] = v;
                Ok(())
            },
            F,
        )
    }

    /// Sets the Boolean elements of `vrs`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetBoolean";
        self.check_all(F, vrs, values.len(), &[Base3::Boolean])?;
        self.set_type::<bool>(vrs, |i| Ok(values[i]), F)
    }

    /// The String elements of `vrs` (Binary ones as hexadecimal text).
    pub fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), FmiError> {
        const F: &str = "fmi3GetString";
        self.check_all(F, vrs, values.len(), &[Base3::String, Base3::Binary])?;
        for (value, &vr) in values.iter_mut().zip(vrs) {
            let (element, variable) = self.element(F, vr, &[Base3::String, Base3::Binary])?;
            let (fmu_vr, len, base) = (variable.value_reference, variable.len, variable.base_type);
            if base == Base3::String {
                let mut all = vec![String::new(); len];
                self.instance.get_string(&[fmu_vr], &mut all)?;
                *value = all.swap_remove(element.offset.min(len.saturating_sub(1)));
            } else {
                let mut all = vec![Vec::new(); len];
                self.instance.get_binary(&[fmu_vr], &mut all)?;
                *value = fmi3::hex(&all.swap_remove(element.offset.min(len.saturating_sub(1))));
            }
        }
        Ok(())
    }

    /// Sets the String elements of `vrs` (a Binary one from hexadecimal text).
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmiError> {
        const F: &str = "fmi3SetString";
        self.check_all(F, vrs, values.len(), &[Base3::String, Base3::Binary])?;
        for (&text, &vr) in values.iter().zip(vrs) {
            let (element, variable) = self.element(F, vr, &[Base3::String, Base3::Binary])?;
            let (fmu_vr, len, index) = (variable.value_reference, variable.len, element.variable);
            match self.shadows.get(index).cloned().flatten() {
                Some(Shadow::String(mut all)) if all.len() == len => {
                    if let Some(slot) = all.get_mut(element.offset) {
                        text.clone_into(slot);
                    }
                    self.instance.set_string(&[fmu_vr], &all)?;
                    self.shadows[index] = Some(Shadow::String(all));
                }
                Some(Shadow::Binary(mut all)) if all.len() == len => {
                    let bytes = fmi3::parse_hex(text).ok_or_else(|| {
                        self.error(
                            F,
                            format!(
                                "\"{text}\" is not hexadecimal bytes (an even number of 0-9, a-f)"
                            ),
                        )
                    })?;
                    if let Some(slot) = all.get_mut(element.offset) {
                        *slot = bytes;
                    }
                    let slices: Vec<&[u8]> = all.iter().map(Vec::as_slice).collect();
                    self.instance.set_binary(&[fmu_vr], &slices)?;
                    self.shadows[index] = Some(Shadow::Binary(all));
                }
                _ => {
                    return Err(self.error(
                        F,
                        format!("value reference {vr} is not a settable String or Binary"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `setup_experiment`: kept for `enter_initialization_mode`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmiError> {
        self.instance
            .setup_experiment(tolerance, start_time, stop_time)
    }

    /// `fmi3EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.instance.enter_initialization_mode()
    }

    /// `fmi3ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmiError> {
        self.instance.exit_initialization_mode()
    }

    /// `fmi3DoStep`.
    pub fn do_step(
        &mut self,
        t: f64,
        h: f64,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<DoStepResult, FmiError> {
        self.instance
            .do_step(t, h, no_set_fmu_state_prior_to_current_point)
    }

    /// A master's Co-Simulation step: `fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint =
    /// true)`. `terminateSimulation` on a step that completed (its last successful time is
    /// `t + h`) lets the step count, with its results, and ends the run at the next step, at
    /// `t + h` (as fmusim records it); on a step that did not complete it ends the run at once.
    /// An early return without `terminateSimulation`, which the instance did not allow, is an
    /// error.
    pub fn step(&mut self, t: f64, h: f64) -> Result<crate::any::StepEnd, String> {
        use crate::any::StepEnd;
        if let Some(time) = self.pending_termination.take() {
            return Ok(StepEnd::Terminated { time });
        }
        match self.instance.do_step(t, h, true) {
            Ok(DoStepResult {
                terminate_simulation: true,
                last_successful_time,
                ..
            }) => {
                let end = t + h;
                if last_successful_time >= end - 1e-12 * end.abs().max(1.0) {
                    self.pending_termination = Some(end);
                    Ok(StepEnd::Completed)
                } else {
                    Ok(StepEnd::Terminated {
                        time: last_successful_time,
                    })
                }
            }
            Ok(DoStepResult {
                early_return: true,
                last_successful_time,
                ..
            }) => Err(format!(
                "{} ({}): fmi3DoStep returned early at t = {last_successful_time} although \
                 earlyReturnAllowed was false",
                self.name(),
                self.model_identifier()
            )),
            Ok(_) => Ok(StepEnd::Completed),
            Err(error) => Err(error.to_string()),
        }
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.instance.terminate()
    }

    /// `fmi3Reset`; the values kept for partial sets return to the start values.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.instance.reset()?;
        self.shadows.clone_from(&self.initial_shadows);
        self.pending_termination = None;
        Ok(())
    }

    /// `fmi3EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), FmiError> {
        self.instance.enter_event_mode()
    }

    /// `fmi3EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmiError> {
        self.instance.enter_continuous_time_mode()
    }

    /// `fmi3UpdateDiscreteStates`.
    pub fn update_discrete_states(&mut self) -> Result<EventInfo, FmiError> {
        self.instance.update_discrete_states()
    }

    /// `fmi3CompletedIntegratorStep`.
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior_to_current_point: bool,
    ) -> Result<StepCompletion, FmiError> {
        self.instance
            .completed_integrator_step(no_set_fmu_state_prior_to_current_point)
    }

    /// `fmi3SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<(), FmiError> {
        self.instance.set_time(time)
    }

    /// `fmi3SetContinuousStates`.
    pub fn set_continuous_states(&mut self, states: &[f64]) -> Result<(), FmiError> {
        self.instance.set_continuous_states(states)
    }

    /// `fmi3GetContinuousStates`.
    pub fn get_continuous_states(&mut self, states: &mut [f64]) -> Result<(), FmiError> {
        self.instance.get_continuous_states(states)
    }

    /// `fmi3GetContinuousStateDerivatives`.
    pub fn get_derivatives(&mut self, derivatives: &mut [f64]) -> Result<(), FmiError> {
        self.instance.get_derivatives(derivatives)
    }

    /// `fmi3GetEventIndicators`.
    pub fn get_event_indicators(&mut self, indicators: &mut [f64]) -> Result<(), FmiError> {
        self.instance.get_event_indicators(indicators)
    }

    /// `fmi3GetNominalsOfContinuousStates`.
    pub fn get_nominals_of_continuous_states(
        &mut self,
        nominals: &mut [f64],
    ) -> Result<(), FmiError> {
        self.instance.get_nominals_of_continuous_states(nominals)
    }
}
