//! FMU state, the same for both standards: in-memory snapshots (`fmi2GetFMUstate`,
//! `fmi3GetFMUState`) and their serialized form (`fmi2SerializeFMUstate`,
//! `fmi3SerializeFMUState`).
//!
//! Serialized layout (all little-endian), version 2:
//! ```text
//! magic        8 bytes  b"RSFMU2ST"
//! version      u32      1
//! identifier   u32 len + UTF-8   model identifier
//! guid         u32 len + UTF-8   the FMU's GUID or instantiation token (the interface and
//!                                standard the state belongs to)
//! payload      u64 len + bytes   export-layer fields, every variable with a setter
//!                                (`variables::save`), then the model's `save_internal_state`
//! checksum     u64      FNV-1a 64 of every byte before it
//! ```
//! Deserialization checks every field: a buffer of the wrong length, of another model or
//! interface, or with a bad checksum is rejected with a message, never half-read. The checksum
//! only detects corruption: anyone can recompute it, so what a buffer holds is then checked like
//! any other host input ([`Snapshot::validate`]: the rules of the setters and of
//! initialization, finite times, the model's own check of its internal state). The same check
//! applies to an in-memory state at `fmi2SetFMUstate`.

/// Serialized-state format version; bump it when the layout changes.
pub const FORMAT_VERSION: u32 = 2;

/// The largest buffer `fmi2DeSerializeFMUstate` reads. A state of this export layer's models
/// takes a few KiB; a larger announced size is a host error, refused before any byte is read.
pub const MAX_SERIALIZED_LEN: usize = 1 << 26;
pub(crate) const MAGIC: &[u8; 8] = b"RSFMU2ST";

/// Appends values to a serialized state. Used by [`crate::Model::save_internal_state`].
#[derive(Default, Debug)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn f64(&mut self, value: f64) {
        self.bytes.extend_from_slice(&value.to_bits().to_le_bytes());
    }
    pub fn f64s(&mut self, values: &[f64]) {
        for &v in values {
            self.f64(v);
        }
    }
    pub fn i32(&mut self, value: i32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }
    pub fn u32(&mut self, value: u32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }
    pub fn u64(&mut self, value: u64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }
    pub fn bool(&mut self, value: bool) {
        self.bytes.push(u8::from(value));
    }
    pub fn bytes(&mut self, value: &[u8]) {
        self.bytes.extend_from_slice(value);
    }
    /// A length-prefixed UTF-8 string.
    pub fn str(&mut self, value: &str) {
        // A state string longer than 4 GiB is not a state anyone serializes; saturate.
        self.u32(u32::try_from(value.len()).unwrap_or(u32::MAX));
        self.bytes(value.as_bytes());
    }
    pub fn len(&self) -> usize {
        self.bytes.len()
    }
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// Reads values back in the order a [`StateWriter`] wrote them; every read checks the length.
#[derive(Debug)]
pub struct StateReader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, position: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .position
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "serialized state is truncated: needed {n} more bytes at offset {}, {} left",
                    self.position,
                    self.bytes.len() - self.position
                )
            })?;
        let slice = &self.bytes[self.position..end];
        self.position = end;
        Ok(slice)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(u64::from_le_bytes(self.array()?)))
    }
    pub fn f64s(&mut self, out: &mut [f64]) -> Result<(), String> {
        for v in out.iter_mut() {
            *v = self.f64()?;
        }
        Ok(())
    }
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(format!(
                "serialized state holds {other} where a boolean (0 or 1) belongs"
            )),
        }
    }
    pub fn bytes(&mut self, n: usize) -> Result<&'a [u8], String> {
        self.take(n)
    }
    pub fn str(&mut self) -> Result<&'a str, String> {
        let n = self.u32()? as usize;
        std::str::from_utf8(self.take(n)?)
            .map_err(|_| "serialized state holds invalid UTF-8".to_string())
    }
    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.position
    }
}

/// FNV-1a, 64 bit: the checksum of a serialized state (detects corruption, not an attacker).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

use crate::declaration::Value;
use crate::instance::{check_integer_value, check_real_value};
use crate::model::Model;
use crate::state_machine::MachineState;
use crate::variables;

/// An FMU state: everything `fmi2SetFMUstate` (`fmi3SetFMUState`) needs to continue exactly
/// from where `fmi2GetFMUstate` was called.
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    pub model: M,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub machine_state: MachineState,
}

impl<M: Model> Snapshot<M> {
    /// The serialized form (layout in the module docs); `guid` is the instance's GUID or
    /// instantiation token.
    pub fn serialize(&self, guid: &str) -> Vec<u8> {
        let mut payload = StateWriter::new();
        payload.bool(true); // reserved: payload layout of format version 2
        payload.u32(u32::from(self.machine_state.code()));
        payload.f64(self.time);
        payload.f64(self.start_time);
        payload.bool(self.stop_time.is_some());
        payload.f64(self.stop_time.unwrap_or(0.0));
        variables::save_model(&self.model, &mut payload);

        let mut out = StateWriter::new();
        out.bytes(MAGIC);
        out.u32(FORMAT_VERSION);
        out.str(M::declaration().model_identifier);
        out.str(guid);
        out.u64(payload.len() as u64);
        out.bytes(payload.as_bytes());
        let checksum = fnv1a64(out.as_bytes());
        out.u64(checksum);
        out.into_bytes()
    }

    /// Reads a serialized state, checking every field and then the contents as a whole
    /// ([`Snapshot::validate`]); see the module docs.
    pub fn deserialize(bytes: &[u8], guid: &str) -> Result<Self, String> {
        let identifier = M::declaration().model_identifier;
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err(format!(
                "not a serialized FMU state of this export layer ({} bytes, bad magic)",
                bytes.len()
            ));
        }
        let (body, checksum) = bytes.split_at(bytes.len() - 8);
        let mut stored = [0u8; 8];
        stored.copy_from_slice(checksum);
        if fnv1a64(body) != u64::from_le_bytes(stored) {
            return Err("serialized FMU state is corrupt (checksum mismatch)".to_string());
        }
        let mut r = StateReader::new(&body[MAGIC.len()..]);
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized FMU state has format version {version}; this FMU reads version {FORMAT_VERSION}"
            ));
        }
        let their_identifier = r.str()?;
        if their_identifier != identifier {
            return Err(format!(
                "serialized FMU state belongs to model \"{their_identifier}\", not \"{identifier}\""
            ));
        }
        let their_guid = r.str()?;
        if their_guid != guid {
            return Err(format!(
                "serialized FMU state belongs to GUID {their_guid}, this FMU is {guid}"
            ));
        }
        let payload_len = r.u64()?;
        if payload_len != r.remaining() as u64 {
            return Err(format!(
                "serialized FMU state has a payload of {} bytes but declares {payload_len}",
                r.remaining()
            ));
        }
        if !r.bool()? {
            return Err("serialized FMU state has an unknown payload layout".to_string());
        }
        let code = r.u32()?;
        let machine_state = u8::try_from(code)
            .ok()
            .and_then(MachineState::from_code)
            .ok_or_else(|| format!("serialized FMU state holds an unknown machine state {code}"))?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let model = variables::loaded_model::<M>(&mut r)?;
        if r.remaining() != 0 {
            return Err(format!(
                "serialized FMU state has {} bytes the model did not read",
                r.remaining()
            ));
        }
        let snapshot = Self {
            model,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            machine_state,
        };
        snapshot
            .validate()
            .map_err(|message| format!("serialized FMU state is refused: {message}"))?;
        Ok(snapshot)
    }

    /// Checks a state before it becomes an instance's, by the rules every other way into an
    /// instance follows:
    /// - times as `fmi2SetupExperiment` and `fmi2DoStep` leave them: finite, the time not before
    ///   the start time nor past the stop time;
    /// - a machine state an instance can be saved in (never `fatal`);
    /// - every variable with a setter holds a value its setter takes (finite, within `min`/`max`,
    ///   an enumeration item), whatever the machine state;
    /// - after initialization (`stepComplete`/`stepMode`, the modes and states after them,
    ///   `error` excepted: a failed initialization ends there), the parameters pass
    ///   [`Model::validate`], as at `fmi2ExitInitializationMode`;
    /// - [`Model::validate_internal_state`] accepts what no variable shows.
    pub fn validate(&self) -> Result<(), String> {
        let declaration = M::declaration();
        if !self.start_time.is_finite() || !self.time.is_finite() {
            return Err(format!(
                "its time ({}) and start time ({}) must be finite",
                self.time, self.start_time
            ));
        }
        if self.time < self.start_time {
            return Err(format!(
                "its time {} is before its start time {}",
                self.time, self.start_time
            ));
        }
        if let Some(stop) = self.stop_time
            && !(stop.is_finite()
                && stop >= self.start_time
                && self.time <= stop + STOP_TOLERANCE * stop.abs().max(1.0))
        {
            return Err(format!(
                "its stop time {stop} must be finite, not before its start time {} and not \
                 before its time {}",
                self.start_time, self.time
            ));
        }
        if self.machine_state == MachineState::Fatal {
            return Err("an FMU state cannot be in state fatal".to_string());
        }
        for variable in declaration.variables {
            let checked = match variable.value {
                Value::Real {
                    get, set: Some(_), ..
                } => check_real_value(variable, get(&self.model)),
                Value::Integer {
                    get, set: Some(_), ..
                }
                | Value::Enumeration {
                    get, set: Some(_), ..
                } => check_integer_value(declaration, variable, get(&self.model)),
                _ => Ok(()),
            };
            checked
                .map_err(|error| format!("it holds a value no setter takes: {}", error.message))?;
        }
        if self.machine_state.is_initialized() {
            self.model.validate().map_err(|message| {
                format!(
                    "in state {} its parameters must pass initialization's check: {message}",
                    self.machine_state
                )
            })?;
        }
        self.model.validate_internal_state()
    }
}

/// Relative tolerance of a step's end past the stop time (as in `Instance::do_step`).
pub(crate) const STOP_TOLERANCE: f64 = 1e-9;
