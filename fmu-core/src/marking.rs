//! Marked pointers: what a host holds as an `fmi2Component` or an `fmi2FMUstate` starts with
//! one [`Header`] that says which kind of object of this runtime it is and which model it
//! belongs to. A function of one model given NULL, a freed pointer, another tool's pointer,
//! an FMU state where an instance belongs (or the reverse), or an instance or FMU state of
//! another model built with this runtime (loaded in the same process) refuses it with a
//! reason instead of using it.
//!
//! The header has one layout for every model and every build of this runtime of the same
//! [`Kind`] mark (`#[repr(C)]`, C types only), so a refusal of another model's instance can
//! still be logged through that instance's own logger.

use crate::c_types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2String, Status};
use crate::declaration::ModelDeclaration;
use crate::logging::{send, Category};
use crate::model::Model;

/// The kinds of object a host holds a pointer to. The mark also names the header layout:
/// change it (the digit) whenever [`Header`] changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Component,
    FmuState,
}

impl Kind {
    const ALL: [Kind; 2] = [Kind::Component, Kind::FmuState];

    const fn mark(self) -> u64 {
        match self {
            Kind::Component => u64::from_le_bytes(*b"FMURSin1"),
            Kind::FmuState => u64::from_le_bytes(*b"FMURSst1"),
        }
    }

    pub fn noun(self) -> &'static str {
        match self {
            Kind::Component => "an instance",
            Kind::FmuState => "an FMU state",
        }
    }
}

/// What a freed object's first word is set to before its memory is released.
const FREED: u64 = 0xdead_dead_dead_dead;

/// No model name is this long; a longer one in a header means it is not a header.
const MAX_NAME_LENGTH: usize = 256;

/// The identity of a model in its marks: a 64-bit FNV-1a hash of its GUID (itself a hash of
/// the whole declaration and of the runtime's part of the interface,
/// [`crate::description::guid_of`]), computed when the library is compiled, so that two
/// models of this runtime in one process never take each other's pointers.
pub const fn model_mark(declaration: &ModelDeclaration) -> u64 {
    fnv1a(FNV_OFFSET, &crate::description::guid_of(declaration))
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

const fn fnv1a(mut hash: u64, bytes: &[u8]) -> u64 {
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    hash
}

/// The owner a marked pointer must have: a kind of object of one model.
#[derive(Clone, Copy, Debug)]
pub struct Owner {
    kind: Kind,
    model: u64,
    name: &'static str,
}

impl Owner {
    pub const fn new(kind: Kind, declaration: &'static ModelDeclaration) -> Owner {
        Owner {
            kind,
            model: model_mark(declaration),
            name: declaration.name,
        }
    }
}

/// The owners of model `M`'s objects, computed at compile time.
pub struct Owners<M>(std::marker::PhantomData<M>);

impl<M: Model> Owners<M> {
    pub const COMPONENT: Owner = Owner::new(Kind::Component, &M::DECLARATION);
    pub const FMU_STATE: Owner = Owner::new(Kind::FmuState, &M::DECLARATION);
}

/// The first bytes of every marked object.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Header {
    kind: u64,
    model: u64,
    /// The model's name (static data of the library that made the object).
    model_name: *const u8,
    model_name_length: usize,
    /// The host's logger of the instance (of the instance that made it, for an FMU state).
    logger: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
}

/// A host's logger as the header holds it: callback, `componentEnvironment`, instance name.
pub type HostLogger = (fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2String);

impl Header {
    fn new(owner: Owner, logger: Option<HostLogger>) -> Header {
        let (callback, environment, instance_name) =
            logger.unwrap_or((None, std::ptr::null_mut(), std::ptr::null()));
        Header {
            kind: owner.kind.mark(),
            model: owner.model,
            model_name: owner.name.as_ptr(),
            model_name_length: owner.name.len(),
            logger: callback,
            environment,
            instance_name,
        }
    }

    /// The name of the model that made the object.
    ///
    /// # Safety
    /// The header is one this runtime wrote, of an object that is still alive.
    unsafe fn model_name(&self) -> String {
        if self.model_name.is_null() || self.model_name_length > MAX_NAME_LENGTH {
            return "(a model of unknown name)".to_string();
        }
        let bytes = std::slice::from_raw_parts(self.model_name, self.model_name_length);
        String::from_utf8_lossy(bytes).into_owned()
    }
}

/// An object a host holds a pointer to: the header, then the value.
#[repr(C)]
pub struct Marked<T> {
    header: Header,
    pub value: T,
}

/// Why a pointer is not one of the expected owner's objects.
pub enum Refusal {
    Null,
    /// The object was freed (or the memory holds a freed object's first word).
    Freed,
    /// Not an object of this runtime at all.
    Unmarked,
    /// An object of this runtime of the other kind.
    OtherKind(Kind),
    /// An object of the expected kind made by another model.
    OtherModel(Foreign),
}

/// The header of another model's object, read from the host's pointer.
pub struct Foreign {
    header: Header,
    kind: Kind,
}

impl Foreign {
    /// The other model's name.
    pub fn model_name(&self) -> String {
        // SAFETY: the mark said this runtime wrote the header; the object is alive as long
        // as the host uses it correctly with its own FMU.
        unsafe { self.header.model_name() }
    }

    /// Sends an error line to the logger of the instance the object belongs to (its own
    /// host callback, with its own instance name and environment), if it has one.
    pub fn log_error(&self, message: &str) {
        // SAFETY: as in `model_name`; the logger is the host's, for this instance.
        unsafe {
            send(
                self.header.logger,
                self.header.environment,
                self.header.instance_name,
                Status::Error,
                Category::StatusError,
                message,
            )
        }
    }
}

impl Refusal {
    /// What the pointer is, for a log line: "NULL", "0x... (freed already)", ...
    pub fn describe(&self, pointer: *const std::ffi::c_void, expected: Owner) -> String {
        match self {
            Refusal::Null => "NULL".to_string(),
            Refusal::Freed => format!("{pointer:p}, which was freed already"),
            Refusal::Unmarked => format!(
                "{pointer:p}, which is not {} of this FMU ({}): freed already, or not made by it",
                expected.kind.noun(),
                expected.name
            ),
            Refusal::OtherKind(kind) => format!(
                "{pointer:p}, which is {} of this FMU, not {}",
                kind.noun(),
                expected.kind.noun()
            ),
            Refusal::OtherModel(foreign) => format!(
                "{pointer:p}, which is {} of the model {}, not of {}: a host must give each FMU's \
                 functions only what that FMU made",
                foreign.kind.noun(),
                foreign.model_name(),
                expected.name
            ),
        }
    }
}

impl<T> Marked<T> {
    /// A new object of `owner` on the heap; another model's functions given it log their
    /// refusal through `logger` (an instance's, [`crate::logging::Logger::raw_parts`]; its strings must live
    /// as long as the object).
    pub fn new(owner: Owner, logger: Option<HostLogger>, value: T) -> Box<Marked<T>> {
        Box::new(Marked {
            header: Header::new(owner, logger),
            value,
        })
    }

    pub fn into_raw(object: Box<Marked<T>>) -> *mut std::ffi::c_void {
        Box::into_raw(object).cast()
    }

    /// The object of `owner` behind a host's pointer, or why it is not one.
    ///
    /// # Safety
    /// `pointer` is NULL, or points to at least 8 readable bytes; when those carry the mark
    /// of a kind, to a whole [`Header`]; when the header is `owner`'s, it is a live pointer
    /// from [`Marked::into_raw`] of a `Marked<T>` (the owner's model decides `T`).
    pub unsafe fn from_raw<'a>(
        pointer: *mut std::ffi::c_void,
        owner: Owner,
    ) -> Result<&'a mut Marked<T>, Refusal> {
        if pointer.is_null() {
            return Err(Refusal::Null);
        }
        // The common case first.
        if let Some(object) = Marked::of_owner(pointer, owner) {
            return Ok(object);
        }
        // A foreign pointer need not be aligned: read the mark byte-wise.
        let mark = std::ptr::read_unaligned(pointer as *const u64);
        if mark == FREED {
            return Err(Refusal::Freed);
        }
        let Some(kind) = Kind::ALL.into_iter().find(|k| k.mark() == mark) else {
            return Err(Refusal::Unmarked);
        };
        if kind != owner.kind {
            return Err(Refusal::OtherKind(kind));
        }
        let header = std::ptr::read_unaligned(pointer as *const Header);
        if header.model != owner.model {
            return Err(Refusal::OtherModel(Foreign { header, kind }));
        }
        Ok(&mut *(pointer as *mut Marked<T>))
    }

    /// The common case of [`Marked::from_raw`], in two compares: the object of `owner` (its
    /// kind's mark and, the header's second word, its model), `None` for anything else
    /// (`from_raw` says why).
    ///
    /// # Safety
    /// As [`Marked::from_raw`], and `pointer` is not NULL.
    #[inline(always)]
    pub unsafe fn of_owner<'a>(
        pointer: *mut std::ffi::c_void,
        owner: Owner,
    ) -> Option<&'a mut Marked<T>> {
        // A foreign pointer need not be aligned: read the words byte-wise.
        let words = pointer as *const u64;
        (std::ptr::read_unaligned(words) == owner.kind.mark()
            && std::ptr::read_unaligned(words.add(1)) == owner.model)
            .then(|| &mut *(pointer as *mut Marked<T>))
    }

    /// Whether `pointer` points to any object of this runtime: a host that passes an object
    /// where the address of a variable holding one is expected.
    ///
    /// # Safety
    /// `pointer` is non-NULL and points to at least 8 readable bytes.
    pub unsafe fn is_marked(pointer: *const std::ffi::c_void) -> bool {
        let mark = std::ptr::read_unaligned(pointer as *const u64);
        Kind::ALL.into_iter().any(|k| k.mark() == mark)
    }

    /// Frees an object from [`Marked::into_raw`], erasing its mark first so that a pointer
    /// kept by mistake is refused as long as the memory is not reused.
    ///
    /// # Safety
    /// `object` came from [`Marked::from_raw`] and is not used again.
    pub unsafe fn free(object: &mut Marked<T>) {
        object.header.kind = FREED;
        drop(Box::from_raw(object as *mut Marked<T>));
    }
}

/// The objects (FMU states) an instance handed to its host and the host has not freed:
/// FMI 2.0 (§2.1.6, fmi2FreeInstance) has the FMU release every resource its functions
/// allocated, so dropping this (with the instance) frees them, each marked freed first (a
/// later use of a pointer whose memory was not reused yet is refused, not followed).
pub struct HandedOut<T>(Vec<*mut Marked<T>>);

impl<T> Default for HandedOut<T> {
    fn default() -> Self {
        HandedOut(Vec::new())
    }
}

impl<T> HandedOut<T> {
    /// Hands a new object to the host, kept until the host or the instance frees it.
    pub fn hand_out(&mut self, object: Box<Marked<T>>) -> *mut std::ffi::c_void {
        self.reclaim();
        let raw = Box::into_raw(object);
        self.0.push(raw);
        raw.cast()
    }

    /// How many objects of this instance are live.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Frees an object the host gives back: its memory at once when this instance made it;
    /// one of another instance (of the same model) is only marked freed, and that instance
    /// releases its memory (so that it never frees it twice).
    ///
    /// # Safety
    /// `object` came from [`Marked::from_raw`] and is not used again.
    pub unsafe fn free(&mut self, object: &mut Marked<T>) {
        let pointer: *mut Marked<T> = object;
        match self.0.iter().position(|&p| p == pointer) {
            Some(i) => {
                self.0.swap_remove(i);
                Marked::free(object);
            }
            None => object.header.kind = FREED,
        }
    }

    /// Releases the memory of objects another instance marked freed.
    fn reclaim(&mut self) {
        self.0.retain(|&pointer| {
            // SAFETY: every pointer kept here is one of ours, not yet released; a host that
            // frees it through another instance does so between this instance's calls.
            unsafe {
                let live = (*pointer).header.kind != FREED;
                if !live {
                    drop(Box::from_raw(pointer));
                }
                live
            }
        });
    }
}

impl<T> Drop for HandedOut<T> {
    fn drop(&mut self) {
        for pointer in self.0.drain(..) {
            // SAFETY: as in `reclaim`; the host cannot use these after fmi2FreeInstance.
            unsafe { Marked::free(&mut *pointer) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logging::Logger;
    use crate::model::Variables;
    use crate::test_model::Toy as Oscillator;
    use std::ffi::CString;

    fn quiet() -> Logger {
        Logger::new(
            None,
            std::ptr::null_mut(),
            CString::new("x").unwrap(),
            false,
        )
    }

    /// A second model: the oscillator's declaration under another name.
    const OTHER: ModelDeclaration = ModelDeclaration {
        name: "OtherOscillator",
        ..<Oscillator as Variables>::DECLARATION
    };

    #[test]
    fn handed_out_objects_are_freed_with_their_instance_or_through_another() {
        let owner = Owners::<Oscillator>::FMU_STATE;
        unsafe {
            let (mut own, mut other) = (HandedOut::default(), HandedOut::default());
            let raw = own.hand_out(Marked::new(owner, None, 1u32));
            let object = Marked::<u32>::from_raw(raw, owner).ok().expect("live");
            other.free(object);
            assert!(matches!(
                Marked::<u32>::from_raw(raw, owner),
                Err(Refusal::Freed)
            ));
            assert_eq!(
                own.len(),
                1,
                "the memory stays with the instance that made it"
            );
            let second = own.hand_out(Marked::new(owner, None, 2u32));
            assert_eq!(
                own.len(),
                1,
                "the freed one is released when the next is handed out"
            );
            own.free(Marked::<u32>::from_raw(second, owner).ok().expect("live"));
            assert!(own.is_empty());
            own.hand_out(Marked::new(owner, None, 3u32));
            drop(own); // frees the one the host kept (valgrind and ASan would see a leak)
        }
    }

    #[test]
    fn models_kinds_and_freed_objects_are_told_apart() {
        let ours = Owners::<Oscillator>::COMPONENT;
        let theirs = Owner::new(Kind::Component, &OTHER);
        assert_ne!(model_mark(&OTHER), model_mark(&Oscillator::DECLARATION));
        unsafe {
            assert!(matches!(
                Marked::<u32>::from_raw(std::ptr::null_mut(), ours),
                Err(Refusal::Null)
            ));
            let mut foreign = [0u64; 8];
            assert!(matches!(
                Marked::<u32>::from_raw(foreign.as_mut_ptr().cast(), ours),
                Err(Refusal::Unmarked)
            ));
            let logger = quiet();
            let raw = Marked::into_raw(Marked::new(theirs, logger.raw_parts(), 7u32));
            match Marked::<u32>::from_raw(raw, ours) {
                Err(refusal @ Refusal::OtherModel(_)) => {
                    let text = refusal.describe(raw, ours);
                    assert!(
                        text.contains("of the model OtherOscillator, not of"),
                        "{text}"
                    );
                }
                _ => panic!("another model's instance was not refused"),
            }
            assert!(matches!(
                Marked::<u32>::from_raw(raw, Owners::<Oscillator>::FMU_STATE),
                Err(Refusal::OtherKind(Kind::Component))
            ));
            let object = Marked::<u32>::from_raw(raw, theirs).ok().unwrap();
            assert_eq!(object.value, 7);
            assert!(Marked::<u32>::is_marked(raw));
            Marked::free(object);
        }
    }
}
