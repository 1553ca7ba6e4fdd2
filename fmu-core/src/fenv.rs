//! The FMU's own floating-point environment: every entry point runs its arithmetic with all
//! floating-point exceptions masked and round-to-nearest, the environment Rust's code
//! generation assumes, and gives the host its own environment back on return.
//!
//! A host may unmask traps (`feenableexcept(FE_OVERFLOW | FE_INVALID)`) to find its own
//! numerical faults; an FMU whose step overflows (inputs of 1e308) would then kill the host
//! with SIGFPE, where it should return fmi2Discard.
//!
//! Cost: reading the SSE control and status register and the x87 control word is all a call
//! does when the host's environment is the default one (the usual case); otherwise it saves
//! the host's environment (`stmxcsr`, `fnstenv`), installs the default (`ldmxcsr`, `fninit`)
//! and restores the host's on return (`fldenv`, `ldmxcsr`). `cargo xtask bench` prints both
//! costs next to one fmi2DoStep of 1 ms.
//!
//! Only x86_64 is handled; on other targets the host's environment is used as it is (see
//! the README's limitations).

/// MXCSR with every exception masked, round to nearest, no flush-to-zero: the power-on value.
#[cfg(target_arch = "x86_64")]
const DEFAULT_MXCSR: u32 = 0x1f80;
/// The exception flags of MXCSR (sticky status bits, not part of the environment chosen).
#[cfg(target_arch = "x86_64")]
const MXCSR_FLAGS: u32 = 0x3f;
/// The x87 control word of `fninit`: every exception masked, 64-bit precision, to nearest.
#[cfg(target_arch = "x86_64")]
const DEFAULT_X87_CONTROL: u16 = 0x037f;

/// The host's environment while the FMU computes; dropping it restores the host's.
#[must_use = "the host's environment is restored when the guard is dropped"]
pub struct FmuEnvironment {
    #[cfg(target_arch = "x86_64")]
    saved: Option<Saved>,
}

#[cfg(target_arch = "x86_64")]
struct Saved {
    mxcsr: u32,
    /// The 28-byte x87 environment of `fnstenv` (control, status and tag words, pointers).
    x87: [u32; 7],
}

impl FmuEnvironment {
    /// Installs the FMU's environment if the host's differs from it.
    #[inline]
    pub fn enter() -> FmuEnvironment {
        #[cfg(target_arch = "x86_64")]
        {
            let (mxcsr, control) = current();
            if mxcsr & !MXCSR_FLAGS == DEFAULT_MXCSR && control == DEFAULT_X87_CONTROL {
                return FmuEnvironment { saved: None };
            }
            let mut x87 = [0u32; 7];
            // SAFETY: `fnstenv` writes 28 bytes into `x87`, `fninit` resets the x87 unit
            // (its register stack is empty between calls by the ABI) and `ldmxcsr` loads a
            // valid MXCSR; none touches memory of Rust's.
            unsafe {
                std::arch::asm!(
                    "fnstenv [{env}]",
                    "fninit",
                    "ldmxcsr [{mxcsr}]",
                    env = in(reg) x87.as_mut_ptr(),
                    mxcsr = in(reg) &DEFAULT_MXCSR,
                    options(nostack, preserves_flags),
                );
            }
            FmuEnvironment {
                saved: Some(Saved { mxcsr, x87 }),
            }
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
        if let Some(saved) = &self.saved {
            // SAFETY: the values were saved by `stmxcsr` and `fnstenv` on this thread.
            unsafe {
                std::arch::asm!(
                    "fldenv [{env}]",
                    "ldmxcsr [{mxcsr}]",
                    env = in(reg) saved.x87.as_ptr(),
                    mxcsr = in(reg) &saved.mxcsr,
                    options(nostack, preserves_flags, readonly),
                );
            }
        }
    }
}

/// MXCSR and the x87 control word.
#[cfg(target_arch = "x86_64")]
#[inline]
fn current() -> (u32, u16) {
    let mut mxcsr = 0u32;
    let mut control = 0u16;
    // SAFETY: both instructions only store into the given locations.
    unsafe {
        std::arch::asm!(
            "stmxcsr [{mxcsr}]",
            "fnstcw [{control}]",
            mxcsr = in(reg) &mut mxcsr,
            control = in(reg) &mut control,
            options(nostack, preserves_flags),
        );
    }
    (mxcsr, control)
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

    fn set_mxcsr(value: u32) {
        unsafe {
            std::arch::asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, preserves_flags, readonly));
        }
    }

    #[test]
    fn a_hosts_unmasked_overflow_trap_is_masked_inside_and_restored_after() {
        let host = DEFAULT_MXCSR & !(1 << 10) & !(1 << 7); // overflow and invalid unmasked
        set_mxcsr(host);
        let (inside, replaced) = in_fmu_environment(|| {
            let big: f64 = std::hint::black_box(1e308);
            let overflowed = std::hint::black_box(big * 10.0);
            let invalid = std::hint::black_box(overflowed - overflowed);
            assert!(overflowed.is_infinite() && invalid.is_nan());
            (current().0, FmuEnvironment::enter().replaced_the_hosts())
        });
        let after = current().0;
        set_mxcsr(DEFAULT_MXCSR);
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
