//! FMU states (`fmi2GetFMUstate` and the serialization functions): a snapshot of everything
//! that determines an instance's future, as a payload of values in one fixed little-endian
//! layout. An in-memory FMU state is the payload alone, written in place into the buffer a
//! reused state already has (no allocation, no checksum: this runtime wrote it, and a restore
//! checks only what another instance of the same model can differ in, the [`Fields::matching`]
//! values); the serialized form wraps the same payload in a header with a checksum, and
//! deserializing checks every byte and value before the payload becomes an FMU state. So
//! saving, restoring, serializing and deserializing share one writer and one reader, and a
//! state restored from bytes is bitwise the state that was saved.
//!
//! Serialized layout (integers little-endian):
//!
//! | offset   | bytes | field                                                            |
//! |----------|-------|------------------------------------------------------------------|
//! | 0        | 8     | magic `FMURS\0ST`                                                |
//! | 8        | 4     | format version ([`FORMAT_VERSION`])                              |
//! | 12       | 4     | n, the length of the model's GUID                                |
//! | 16       | n     | the model's GUID, as in modelDescription.xml                     |
//! | 16 + n   | 8     | m, the length of the payload                                     |
//! | 24 + n   | 8     | checksum: the first 8 bytes of the payload's SHA-256             |
//! | 32 + n   | m     | payload: the [`Fields`] of the instance in visiting order, each  |
//! |          |       | real as an f64, each code as a u32                               |
//!
//! What the payload holds is decided in one place, the instance's list of fields
//! (`Instance::fmu_state_fields`); this module knows no instance, and no pointer: what a host
//! holds is a marked buffer of a payload (`ffi::FmuState`, [`crate::marking`]). Every malformed
//! serialized buffer (another model's, truncated, oversized, garbage, another version, a value
//! out of range) is refused with a reason before anything is written into an instance.

use sha2::{Digest, Sha256};

use crate::call_sequence::{Interface, Standard};

/// An in-memory FMU state: the payload, and the standard and interface of the instance that
/// saved it, which a restore compares with its own before it writes anything (an FMI 2.0
/// instance's state is refused by an FMI 3.0 instance and the reverse, as their serialized
/// forms are, by the token in place of the GUID; a Co-Simulation state by a Model Exchange
/// instance, as the payload's `fmuType` says in serialized form).
#[derive(Clone, Debug, PartialEq)]
pub struct InMemory {
    pub standard: Standard,
    pub interface: Interface,
    pub payload: Vec<u8>,
}

impl Default for InMemory {
    /// An empty state, which saving fills.
    fn default() -> InMemory {
        InMemory {
            standard: Standard::Fmi2,
            interface: Interface::CoSimulation,
            payload: Vec::new(),
        }
    }
}

/// The first bytes of every FMU state of this runtime.
pub const MAGIC: [u8; 8] = *b"FMURS\0ST";
/// The layout of the payload. Bump it whenever a field is added, removed or reordered:
/// bytes of another version are refused, never misread.
pub const FORMAT_VERSION: u32 = 3;
/// No model GUID is this long; a larger length field means garbage.
const MAX_GUID_LENGTH: usize = 256;

/// The fields of a snapshot, visited in one fixed order by every pass over it: measuring,
/// writing, checking bytes and reading them. `name` appears in the reason a buffer is refused.
pub trait Fields {
    fn real(&mut self, name: &'static str, value: &mut f64);
    /// A value of an enumeration with `count` members, numbered from 0.
    fn code(&mut self, name: &'static str, value: &mut u32, count: u32);
    /// A value the snapshot must share with the instance it is restored into.
    fn matching(&mut self, name: &'static str, value: u32);

    /// A real that need not be finite: one the equations computed, which a restore computes
    /// again (outputs after initialization).
    fn computed_real(&mut self, name: &'static str, value: &mut f64) {
        self.real(name, value);
    }

    /// A real with a rule of its own (a parameter's, a step size's): `rule` says why a value
    /// is refused, as `= value is refused: ...` after the name. Only a checking pass
    /// ([`Reader`]) applies the rule; every other pass treats it as a real.
    #[inline(always)]
    fn ruled_real(
        &mut self,
        name: &'static str,
        value: &mut f64,
        _rule: &dyn Fn(f64) -> Result<(), String>,
    ) {
        self.real(name, value);
    }

    /// Reals with rules of their own, `name(i)` and `rule(i, value)` those of `values[i]`:
    /// all at once, as [`Fields::reals`]; a checking pass ([`Reader`]) checks each one.
    #[inline(always)]
    fn ruled_reals(
        &mut self,
        values: &mut [f64],
        _name: &dyn Fn(usize) -> &'static str,
        _rule: &dyn Fn(usize, f64) -> Result<(), String>,
    ) {
        self.reals("ruled reals", values);
    }

    /// A member of an enumeration that lists all its members in `all`.
    fn member<T: Copy + PartialEq>(&mut self, name: &'static str, value: &mut T, all: &[T])
    where
        Self: Sized,
    {
        let mut code = all.iter().position(|m| m == value).unwrap_or(0) as u32;
        self.code(name, &mut code, all.len() as u32);
        if let Some(member) = all.get(code as usize) {
            *value = *member;
        }
    }

    fn reals(&mut self, name: &'static str, values: &mut [f64]) {
        for value in values {
            self.real(name, value);
        }
    }

    fn flag(&mut self, name: &'static str, value: &mut bool) {
        let mut code = u32::from(*value);
        self.code(name, &mut code, 2);
        *value = code == 1;
    }

    /// `count` reals that are zero, for values the instance does not hold (a held step's
    /// rows without one, input derivatives never set): a writing pass writes zeros; a
    /// reading one gives `read(start, values)` what it read, in pieces (a checking pass,
    /// which writes nothing, zeros).
    fn zeros(
        &mut self,
        name: &'static str,
        count: usize,
        read: Option<&mut dyn FnMut(usize, &[f64])>,
    ) {
        zeros_in_pieces(self, name, count, read);
    }

    fn optional_real(&mut self, name: &'static str, value: &mut Option<f64>) {
        let mut defined = value.is_some();
        let mut real = value.unwrap_or(0.0);
        self.flag(name, &mut defined);
        self.real(name, &mut real);
        *value = defined.then_some(real);
    }
}

/// The pieces [`Fields::zeros`] reads in by default (a buffer on the stack).
const ZEROS_PIECE: usize = 8;

/// [`Fields::zeros`] as every pass but the writer and the counter takes it: piece by piece.
fn zeros_in_pieces<F: Fields + ?Sized>(
    f: &mut F,
    name: &'static str,
    count: usize,
    mut read: Option<&mut dyn FnMut(usize, &[f64])>,
) {
    let mut buffer = [0.0; ZEROS_PIECE];
    for start in (0..count).step_by(ZEROS_PIECE) {
        let piece = &mut buffer[..(count - start).min(ZEROS_PIECE)];
        piece.fill(0.0);
        f.reals(name, piece);
        if let Some(read) = read.as_mut() {
            read(start, piece);
        }
    }
}

/// Counts the payload's bytes.
#[derive(Default)]
pub struct Measure(pub usize);

impl Fields for Measure {
    #[inline(always)]
    fn real(&mut self, _: &'static str, _: &mut f64) {
        self.0 += 8;
    }
    #[inline(always)]
    fn code(&mut self, _: &'static str, _: &mut u32, _: u32) {
        self.0 += 4;
    }
    #[inline(always)]
    fn matching(&mut self, _: &'static str, _: u32) {
        self.0 += 4;
    }
    #[inline(always)]
    fn reals(&mut self, _: &'static str, values: &mut [f64]) {
        self.0 += 8 * values.len();
    }
    #[inline(always)]
    fn zeros(&mut self, _: &'static str, count: usize, _: Option<&mut dyn FnMut(usize, &[f64])>) {
        self.0 += 8 * count;
    }
}

/// Writes the payload into a buffer from `at` on: over the bytes already there (an in-memory
/// state's buffer of the payload's length, [`payload_writer`]: a reused state's bytes are
/// overwritten in place, with no test of its capacity and no call of `memcpy` per field),
/// appended past its end ([`begin`]).
pub struct Writer<'a> {
    out: &'a mut Vec<u8>,
    at: usize,
}

impl Writer<'_> {
    #[inline(always)]
    fn put(&mut self, bytes: &[u8]) {
        let end = self.at + bytes.len();
        match self.out.get_mut(self.at..end) {
            Some(to) => copy_words(to, bytes),
            None => self.append(bytes),
        }
        self.at = end;
    }

    /// [`Writer::put`] past the end of the buffer (out of line: not an in-memory state).
    #[cold]
    #[inline(never)]
    fn append(&mut self, bytes: &[u8]) {
        self.out.truncate(self.at);
        self.out.extend_from_slice(bytes);
    }
}

impl Fields for Writer<'_> {
    #[inline(always)]
    fn real(&mut self, _: &'static str, value: &mut f64) {
        self.put(&value.to_le_bytes());
    }
    #[inline(always)]
    fn code(&mut self, _: &'static str, value: &mut u32, _: u32) {
        self.put(&value.to_le_bytes());
    }
    #[inline(always)]
    fn matching(&mut self, _: &'static str, value: u32) {
        self.put(&value.to_le_bytes());
    }
    /// All at once: on a little-endian target the values' bytes in memory are their
    /// `to_le_bytes`, so one copy writes them.
    #[inline]
    fn reals(&mut self, _: &'static str, values: &mut [f64]) {
        #[cfg(target_endian = "little")]
        self.put(f64_bytes(values));
        #[cfg(not(target_endian = "little"))]
        for value in values {
            self.put(&value.to_le_bytes());
        }
    }
    /// All at once: +0.0 is eight zero bytes.
    #[inline]
    fn zeros(&mut self, _: &'static str, count: usize, _: Option<&mut dyn FnMut(usize, &[f64])>) {
        let end = self.at + 8 * count;
        match self.out.get_mut(self.at..end) {
            Some(to) => to.fill(0),
            None => self.append(&vec![0; 8 * count]),
        }
        self.at = end;
    }
}

/// The bytes of `values` in memory (on a little-endian target, their `to_le_bytes`).
#[inline(always)]
fn f64_bytes(values: &[f64]) -> &[u8] {
    // SAFETY: `values` is `8 * len` initialized bytes (f64 has no padding), read as bytes
    // for the length of the borrow.
    unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<u8>(), 8 * values.len()) }
}

/// [`f64_bytes`], to write: every bit pattern is an f64.
#[inline(always)]
fn f64_bytes_mut(values: &mut [f64]) -> &mut [u8] {
    // SAFETY: as `f64_bytes`, written for the length of the borrow; any bytes make f64s.
    unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<u8>(), 8 * values.len()) }
}

/// Copies `from` into `to` (as long): a whole number of words up to 8 as a copy of that
/// fixed size, which needs no call of `memcpy` (that would cost more than the copy); any
/// other length with `copy_from_slice` (inline for a length known when compiled, such as a
/// code's 4 bytes; else `memcpy`).
#[inline(always)]
fn copy_words(to: &mut [u8], from: &[u8]) {
    match from.len() {
        0 => {}
        8 => copy_fixed::<8>(to, from),
        16 => copy_fixed::<16>(to, from),
        24 => copy_fixed::<24>(to, from),
        32 => copy_fixed::<32>(to, from),
        40 => copy_fixed::<40>(to, from),
        48 => copy_fixed::<48>(to, from),
        56 => copy_fixed::<56>(to, from),
        64 => copy_fixed::<64>(to, from),
        _ => to.copy_from_slice(from),
    }
}

#[inline(always)]
fn copy_fixed<const N: usize>(to: &mut [u8], from: &[u8]) {
    if let (Some(to), Some(from)) = (to.first_chunk_mut::<N>(), from.first_chunk::<N>()) {
        *to = *from;
    }
}

/// Applies an in-memory payload this runtime wrote for this model, whose length the caller
/// checked and whose [`Fields::matching`] values it compared (they are [`InMemory`]'s
/// standard and interface): no value is checked again, so a restore is a copy.
pub struct OwnReader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> OwnReader<'a> {
    /// # Contract
    /// `payload` was written by this model's fields and has their length.
    pub fn new(payload: &'a [u8]) -> OwnReader<'a> {
        OwnReader {
            bytes: payload,
            position: 0,
        }
    }

    #[inline(always)]
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let bytes = self.bytes.get(self.position..self.position + N)?;
        self.position += N;
        bytes.try_into().ok()
    }
}

impl Fields for OwnReader<'_> {
    #[inline(always)]
    fn real(&mut self, _: &'static str, value: &mut f64) {
        if let Some(bytes) = self.take::<8>() {
            *value = f64::from_le_bytes(bytes);
        }
    }
    #[inline(always)]
    fn code(&mut self, _: &'static str, value: &mut u32, _: u32) {
        if let Some(bytes) = self.take::<4>() {
            *value = u32::from_le_bytes(bytes);
        }
    }
    #[inline(always)]
    fn matching(&mut self, _: &'static str, _: u32) {
        self.position += 4;
    }
    /// All at once, as [`Writer`] wrote them.
    #[inline]
    fn reals(&mut self, _: &'static str, values: &mut [f64]) {
        let end = self.position + 8 * values.len();
        let Some(bytes) = self.bytes.get(self.position..end) else {
            return;
        };
        self.position = end;
        #[cfg(target_endian = "little")]
        copy_words(f64_bytes_mut(values), bytes);
        #[cfg(not(target_endian = "little"))]
        for (value, bytes) in values.iter_mut().zip(bytes.chunks_exact(8)) {
            let mut word = [0; 8];
            word.copy_from_slice(bytes);
            *value = f64::from_le_bytes(word);
        }
    }
    /// Skipped when no one needs them.
    #[inline]
    fn zeros(
        &mut self,
        name: &'static str,
        count: usize,
        read: Option<&mut dyn FnMut(usize, &[f64])>,
    ) {
        match read {
            None => self.position += 8 * count,
            read => zeros_in_pieces(self, name, count, read),
        }
    }
}

/// Checks a payload from a host's bytes, every value against its rule, and writes nothing: a
/// sound payload becomes an in-memory state ([`InMemory`]), which [`OwnReader`] applies.
pub struct Reader<'a> {
    bytes: &'a [u8],
    position: usize,
    fault: Option<String>,
}

impl<'a> Reader<'a> {
    /// The checking pass over a payload from a host's bytes: every value against its rule.
    pub fn checking(payload: &'a [u8]) -> Reader<'a> {
        Reader {
            bytes: payload,
            position: 0,
            fault: None,
        }
    }

    /// The first fault found, or that the payload has bytes no field read.
    pub fn finish(self) -> Result<(), String> {
        match self.fault {
            Some(fault) => Err(fault),
            None if self.position != self.bytes.len() => Err(format!(
                "the payload has {} bytes after its last field",
                self.bytes.len() - self.position
            )),
            None => Ok(()),
        }
    }

    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let bytes = self.bytes.get(self.position..self.position + N)?;
        self.position += N;
        bytes.try_into().ok()
    }

    fn refuse(&mut self, why: impl FnOnce() -> String) {
        if self.fault.is_none() {
            self.fault = Some(why());
        }
    }

    fn take_u32(&mut self, name: &'static str) -> Option<u32> {
        match self.take::<4>() {
            Some(bytes) => Some(u32::from_le_bytes(bytes)),
            None => {
                self.refuse(|| format!("the payload ends before {name}"));
                None
            }
        }
    }
}

impl Reader<'_> {
    /// The next real, refused (`None`) at the end of the payload or, when `finite`, if it
    /// is not finite.
    fn read_real(&mut self, name: &'static str, finite: bool) -> Option<f64> {
        let Some(bytes) = self.take::<8>() else {
            self.refuse(|| format!("the payload ends before {name}"));
            return None;
        };
        let read = f64::from_le_bytes(bytes);
        if finite && !read.is_finite() {
            let at = self.position - 8;
            self.refuse(|| format!("{name} at payload byte {at} is {read}, not finite"));
            return None;
        }
        Some(read)
    }
}

impl Fields for Reader<'_> {
    fn real(&mut self, name: &'static str, _: &mut f64) {
        self.read_real(name, true);
    }

    fn computed_real(&mut self, name: &'static str, _: &mut f64) {
        self.read_real(name, false);
    }

    fn ruled_real(
        &mut self,
        name: &'static str,
        _: &mut f64,
        rule: &dyn Fn(f64) -> Result<(), String>,
    ) {
        if let Some(Err(why)) = self.read_real(name, true).map(rule) {
            self.refuse(|| format!("{name} {why}"));
        }
    }

    fn ruled_reals(
        &mut self,
        values: &mut [f64],
        name: &dyn Fn(usize) -> &'static str,
        rule: &dyn Fn(usize, f64) -> Result<(), String>,
    ) {
        for (i, value) in values.iter_mut().enumerate() {
            self.ruled_real(name(i), value, &|v| rule(i, v));
        }
    }

    fn code(&mut self, name: &'static str, _: &mut u32, count: u32) {
        let Some(read) = self.take_u32(name) else {
            return;
        };
        if read >= count {
            self.refuse(|| format!("{name} is {read}; it has only {count} values"));
        }
    }

    fn matching(&mut self, name: &'static str, value: u32) {
        let Some(read) = self.take_u32(name) else {
            return;
        };
        if read != value {
            self.refuse(|| {
                format!("it was saved with {name} = {read}; this instance has {name} = {value}")
            });
        }
    }
}

/// Starts an in-memory FMU state of `length` bytes, the payload's, in `out`: that long (a
/// reused state is, and allocates nothing), to be overwritten by the returned [`Writer`].
pub fn payload_writer(out: &mut Vec<u8>, length: usize) -> Writer<'_> {
    if out.len() != length {
        out.clear();
        out.resize(length, 0);
    }
    Writer { out, at: 0 }
}

/// The bytes of the header before a payload, for a model whose GUID has `guid_length` bytes.
const fn header_length(guid_length: usize) -> usize {
    32 + guid_length
}

/// The size of the serialized form of `payload`.
pub fn serialized_size(guid: &str, payload: &[u8]) -> usize {
    header_length(guid.len()) + payload.len()
}

/// Writes the serialized form of `payload` (header with length and checksum, then the
/// payload) into the first [`serialized_size`] bytes of `out`.
///
/// # Contract
/// `out` holds at least [`serialized_size`] bytes.
pub fn serialize_into(guid: &str, payload: &[u8], out: &mut [u8]) {
    let at = header_length(guid.len());
    out[..8].copy_from_slice(&MAGIC);
    out[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
    out[12..16].copy_from_slice(&(guid.len() as u32).to_le_bytes());
    out[16..16 + guid.len()].copy_from_slice(guid.as_bytes());
    out[at - 16..at - 8].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    out[at - 8..at].copy_from_slice(&checksum(payload).to_le_bytes());
    out[at..at + payload.len()].copy_from_slice(payload);
}

/// Starts a serialized FMU state in `out` (cleared, its capacity kept): the header of `guid`
/// with the payload's length and checksum left open. Append the payload with [`Writer`] on
/// the returned value's buffer (or any bytes: tests and the fuzzer forge states this way),
/// then call [`finish`].
pub fn begin<'a>(out: &'a mut Vec<u8>, guid: &str) -> Writer<'a> {
    out.clear();
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&[0; 16]);
    let at = out.len();
    Writer { out, at }
}

/// Fills in the payload's length and checksum of an FMU state started with [`begin`].
pub fn finish(out: &mut [u8]) {
    let guid_length = u32::from_le_bytes([out[12], out[13], out[14], out[15]]) as usize;
    let length_at = 16 + guid_length;
    let payload_at = length_at + 16;
    let length = (out.len() - payload_at) as u64;
    let checksum = checksum(&out[payload_at..]);
    out[length_at..length_at + 8].copy_from_slice(&length.to_le_bytes());
    out[length_at + 8..payload_at].copy_from_slice(&checksum.to_le_bytes());
}

fn checksum(payload: &[u8]) -> u64 {
    let hash = Sha256::digest(payload);
    let mut first = [0; 8];
    first.copy_from_slice(&hash[..8]);
    u64::from_le_bytes(first)
}

fn field<const N: usize>(bytes: &[u8], at: usize, what: &str) -> Result<[u8; N], String> {
    bytes
        .get(at..at + N)
        .and_then(|b| b.try_into().ok())
        .ok_or_else(|| {
            format!(
                "the buffer of {} bytes ends before its {what} (bytes {at}..{}): it is truncated or not an FMU state",
                bytes.len(),
                at + N
            )
        })
}

/// The payload of an FMU state of the model `guid`, after checking the header: magic,
/// version, GUID, that the buffer is exactly as long as its header says, that the payload
/// has the `expected_length` of this model, and its checksum. The values are checked by a
/// [`Reader::checking`] pass.
pub fn payload<'a>(
    bytes: &'a [u8],
    guid: &str,
    expected_length: usize,
) -> Result<&'a [u8], String> {
    if field::<8>(bytes, 0, "magic number")? != MAGIC {
        return Err(format!(
            "the buffer does not start with the magic number {MAGIC:?} of an FMU state of this runtime; \
             it is garbage or another tool's"
        ));
    }
    let version = u32::from_le_bytes(field(bytes, 8, "format version")?);
    if version != FORMAT_VERSION {
        return Err(format!(
            "the FMU state has format version {version}; this binary reads version {FORMAT_VERSION} only"
        ));
    }
    let guid_length = u32::from_le_bytes(field(bytes, 12, "GUID length")?) as usize;
    if guid_length > MAX_GUID_LENGTH {
        return Err(format!(
            "the GUID length field says {guid_length} bytes; no GUID is longer than {MAX_GUID_LENGTH}: the buffer is garbage"
        ));
    }
    let saved_guid = bytes.get(16..16 + guid_length).ok_or_else(|| {
        format!(
            "the buffer of {} bytes ends inside its GUID: it is truncated",
            bytes.len()
        )
    })?;
    if saved_guid != guid.as_bytes() {
        return Err(format!(
            "the FMU state belongs to the model with GUID {}, not to this one ({guid})",
            String::from_utf8_lossy(saved_guid)
        ));
    }
    let length_at = 16 + guid_length;
    let length = u64::from_le_bytes(field(bytes, length_at, "payload length")?);
    let saved_checksum = u64::from_le_bytes(field(bytes, length_at + 8, "checksum")?);
    let payload_at = length_at + 16;
    let available = bytes.len() - payload_at.min(bytes.len());
    if length != available as u64 {
        let what = if (available as u64) < length {
            "truncated"
        } else {
            "oversized"
        };
        return Err(format!(
            "the header announces a payload of {length} bytes but {available} follow: the buffer is {what}"
        ));
    }
    if length != expected_length as u64 {
        return Err(format!(
            "the payload has {length} bytes; an FMU state of this model has {expected_length}"
        ));
    }
    let payload = &bytes[payload_at..];
    if checksum(payload) != saved_checksum {
        return Err("the payload does not match its checksum: the buffer is corrupted".to_string());
    }
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{01234567-89ab-cdef-0123-456789abcdef}";

    /// A stand-in for an instance: a code, a matching value and some reals.
    #[derive(Clone, Debug, PartialEq)]
    struct Sample {
        mode: u32,
        kind: u32,
        time: f64,
        stop: Option<f64>,
        values: [f64; 3],
    }

    impl Sample {
        fn fields(&mut self, f: &mut impl Fields) {
            f.matching("kind", self.kind);
            f.code("mode", &mut self.mode, 4);
            f.real("time", &mut self.time);
            f.optional_real("stop time", &mut self.stop);
            f.reals("values", &mut self.values);
        }

        fn save(&mut self) -> Vec<u8> {
            let mut out = Vec::new();
            self.fields(&mut begin(&mut out, GUID));
            finish(&mut out);
            out
        }

        fn expected_length(&mut self) -> usize {
            let mut measure = Measure::default();
            self.fields(&mut measure);
            measure.0
        }

        fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
            let payload = payload(bytes, GUID, self.expected_length())?;
            let mut check = Reader::checking(payload);
            self.fields(&mut check);
            check.finish()?;
            self.fields(&mut OwnReader::new(payload));
            Ok(())
        }
    }

    fn sample() -> Sample {
        Sample {
            mode: 2,
            kind: 1,
            time: 0.125,
            stop: Some(10.0),
            values: [1.0, -2.5, 1e-300],
        }
    }

    fn other() -> Sample {
        Sample {
            mode: 0,
            kind: 1,
            time: 7.0,
            stop: None,
            values: [0.0; 3],
        }
    }

    #[test]
    fn a_saved_state_restores_bitwise() {
        let bytes = sample().save();
        let mut target = other();
        target.restore(&bytes).unwrap();
        assert_eq!(target, sample());
        assert_eq!(target.save(), bytes);
    }

    #[test]
    fn an_in_memory_payload_restores_bitwise_and_serializes_to_the_same_bytes() {
        let length = sample().expected_length();
        let mut payload = vec![0xee; 3];
        sample().fields(&mut payload_writer(&mut payload, length));
        assert_eq!(payload.len(), length);
        let mut reused = vec![0xee; length + 5];
        sample().fields(&mut payload_writer(&mut reused, length));
        assert_eq!(reused, payload, "cleared, then written");
        let mut target = other();
        target.fields(&mut OwnReader::new(&payload));
        assert_eq!(target, sample());
        let mut serialized = vec![0; serialized_size(GUID, &payload)];
        serialize_into(GUID, &payload, &mut serialized);
        assert_eq!(serialized, sample().save(), "one layout, written two ways");
    }

    #[test]
    fn the_header_carries_magic_version_guid_length_and_checksum() {
        let bytes = sample().save();
        assert_eq!(&bytes[..8], b"FMURS\0ST");
        assert_eq!(bytes[8..12], FORMAT_VERSION.to_le_bytes());
        assert_eq!(bytes[12..16], (GUID.len() as u32).to_le_bytes());
        assert_eq!(&bytes[16..16 + GUID.len()], GUID.as_bytes());
        let length =
            u64::from_le_bytes(bytes[16 + GUID.len()..24 + GUID.len()].try_into().unwrap());
        assert_eq!(length as usize, bytes.len() - 32 - GUID.len());
        assert_eq!(length as usize, sample().expected_length());
    }

    /// Each malformed buffer is refused and leaves the target exactly as it was.
    fn refused(bytes: &[u8], reason: &str) {
        let mut target = other();
        let error = target.restore(bytes).unwrap_err();
        assert!(
            error.contains(reason),
            "{error:?} should mention {reason:?}"
        );
        assert_eq!(target, other());
    }

    #[test]
    fn malformed_buffers_are_refused_without_changing_anything() {
        let good = sample().save();
        refused(&[], "ends before its magic");
        refused(&good[..good.len() - 1], "truncated");
        refused(&good[..20], "ends inside its GUID");
        refused(&[good.as_slice(), &[0]].concat(), "oversized");
        refused(&vec![0x5a; good.len()], "magic number");
        let mut version = good.clone();
        version[8] = FORMAT_VERSION as u8 + 1;
        refused(&version, &format!("format version {}", FORMAT_VERSION + 1));
        let mut guid = good.clone();
        guid[17] ^= 1;
        refused(&guid, "belongs to the model with GUID");
        let mut garbage_length = good.clone();
        garbage_length[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        refused(&garbage_length, "garbage");
        let mut corrupted = good.clone();
        *corrupted.last_mut().unwrap() ^= 0x40;
        refused(&corrupted, "checksum");
    }

    /// A payload with a sound header and checksum whose values are out of range: the
    /// checking pass finds them before anything is written.
    fn with_payload(edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
        let mut bytes = sample().save();
        let payload_at = 32 + GUID.len();
        let mut payload = bytes.split_off(payload_at);
        edit(&mut payload);
        bytes.extend_from_slice(&payload);
        finish(&mut bytes);
        bytes
    }

    #[test]
    fn values_out_of_range_are_refused_without_changing_anything() {
        refused(
            &with_payload(|p| p[4] = 9),
            "mode is 9; it has only 4 values",
        );
        refused(&with_payload(|p| p[0] = 0), "saved with kind = 0");
        refused(
            &with_payload(|p| p[8..16].copy_from_slice(&f64::NAN.to_le_bytes())),
            "time at payload byte 8 is NaN",
        );
        refused(&with_payload(|p| p[16] = 7), "stop time is 7");
    }
}
