//! The FMU's own floating-point environment: every entry point runs its arithmetic with all
//! floating-point exceptions masked and round-to-nearest, the environment Rust's code
//! generation assumes, and gives the host its own environment back on return.
//!
//! A host may unmask traps (`feenableexcept(FE_OVERFLOW | FE_INVALID)`) to find its own
//! numerical faults; an FMU whose step overflows (inputs of 1e308) would then kill the host
//! with SIGFPE, where it should return fmi2Discard.
//!
//! On x86_64 the FMU's arithmetic is SSE arithmetic (the ABI passes `double` in SSE
//! registers; Rust's `f64` and glibc's `double` functions use SSE, never the x87 unit), so
//! the environment that matters is MXCSR. A call reads it (`stmxcsr`); only when it differs
//! from the default (exceptions masked, round to nearest, no flush-to-zero; the exception
//! flags are not part of it) does the call install the default and restore the host's
//! MXCSR, flags included, on return (`ldmxcsr` twice). `cargo xtask bench` prints the cost
//! next to one fmi2DoStep of 1 ms.
//!
//! Only x86_64 is handled; on other targets the host's environment is used as it is (see
//! the README's limitations).

/// MXCSR with every exception masked, round to nearest, no flush-to-zero: the power-on value.
#[cfg(target_arch = "x86_64")]
const DEFAULT_MXCSR: u32 = 0x1f80;
/// The exception flags of MXCSR (sticky status bits, not part of the environment chosen).
#[cfg(target_arch = "x86_64")]
const MXCSR_FLAGS: u32 = 0x3f;

/// The host's environment while the FMU computes; dropping it restores the host's.
#[must_use = "the host's environment is restored when the guard is dropped"]
pub struct FmuEnvironment {
    /// The host's MXCSR, when it differed from the default.
    #[cfg(target_arch = "x86_64")]
    saved: Option<u32>,
}

impl FmuEnvironment {
    /// Installs the FMU's environment if the host's differs from it.
    #[inline]
    pub fn enter() -> FmuEnvironment {
        #[cfg(target_arch = "x86_64")]
        {
            let mxcsr = current();
            if mxcsr & !MXCSR_FLAGS == DEFAULT_MXCSR {
                return FmuEnvironment { saved: None };
            }
            set(DEFAULT_MXCSR);
            FmuEnvironment { saved: Some(mxcsr) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        FmuEnvironment {}
    }

    /// Whether the host's environment differed and was replaced (for tests).
    pub fn replaced_the_hosts(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        return self.saved.is_some();
        #[cfg(not(target_arch = "x86_64"))]
        false
    }
}

impl Drop for FmuEnvironment {
    #[inline]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if let Some(mxcsr) = self.saved {
            set(mxcsr);
        }
    }
}

/// MXCSR.
#[cfg(target_arch = "x86_64")]
#[inline]
fn current() -> u32 {
    let mut mxcsr = 0u32;
    // SAFETY: `stmxcsr` only stores into the given location.
    unsafe {
        std::arch::asm!(
            "stmxcsr [{}]",
            in(reg) &mut mxcsr,
            options(nostack, preserves_flags),
        );
    }
    mxcsr
}

/// Loads MXCSR.
#[cfg(target_arch = "x86_64")]
#[inline]
fn set(mxcsr: u32) {
    // SAFETY: `ldmxcsr` loads a value this module read with `stmxcsr` or the default; no
    // reserved bit is set.
    unsafe {
        std::arch::asm!(
            "ldmxcsr [{}]",
            in(reg) &mxcsr,
            options(nostack, preserves_flags, readonly),
        );
    }
}

/// Runs `f` in the FMU's environment.
#[inline]
pub fn in_fmu_environment<R>(f: impl FnOnce() -> R) -> R {
    let _environment = FmuEnvironment::enter();
    f()
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn a_hosts_unmasked_overflow_trap_is_masked_inside_and_restored_after() {
        let host = DEFAULT_MXCSR & !(1 << 10) & !(1 << 7); // overflow and invalid unmasked
        set(host);
        let (inside, replaced) = in_fmu_environment(|| {
            let big: f64 = std::hint::black_box(1e308);
            let overflowed = std::hint::black_box(big * 10.0);
            let invalid = std::hint::black_box(overflowed - overflowed);
            assert!(overflowed.is_infinite() && invalid.is_nan());
            (current(), FmuEnvironment::enter().replaced_the_hosts())
        });
        let after = current();
        set(DEFAULT_MXCSR);
        assert_eq!(inside & !MXCSR_FLAGS, DEFAULT_MXCSR);
        assert!(!replaced, "inside, the environment is the FMU's already");
        assert_eq!(
            after, host,
            "the host's environment, flags included, is back"
        );
    }

    #[test]
    fn the_default_environment_is_left_alone() {
        assert!(!FmuEnvironment::enter().replaced_the_hosts());
    }
}
