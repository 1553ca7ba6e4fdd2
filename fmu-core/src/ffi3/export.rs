//! [`export_fmi3!`](crate::export_fmi3): the `extern "C"` functions of FMI 3.0 for one model,
//! written from the table of [`crate::fmi3_api`] as [`export_fmi2!`](crate::export_fmi2)
//! writes FMI 2.0's: each logs the call with its arguments under `logFmiCall` and forwards to
//! the generic function of the same arguments in [`crate::ffi3`].

/// Writes the C entry points of FMI 3.0 for `$model`, a type implementing [`crate::Model`].
/// Call it once, in the model's crate root, beside [`export_fmi2!`](crate::export_fmi2): one
/// library serves both standards. It also implements
/// [`VariableDependencies`](crate::variable_dependencies::VariableDependencies) for `$model`
/// from the table the packager hands the build.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(
            non_snake_case,
            clippy::missing_safety_doc,
            clippy::unused_unit,
            clippy::too_many_arguments
        )]
        pub mod fmi3_entry_points {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use $crate::c_types::*;
            $crate::fmi3_api!($crate::__fmi3_entry_points, [$model]);

            // The packager's dependency table of this crate, parsed when it is compiled.
            impl $crate::variable_dependencies::VariableDependencies for $model {
                const ROWS: Option<&'static [$crate::variable_dependencies::Row]> = {
                    const TEXT: Option<&str> = option_env!(concat!(
                        "FMU_VARIABLE_DEPENDENCIES_",
                        env!("CARGO_CRATE_NAME")
                    ));
                    const N: usize = $crate::variable_dependencies::count(TEXT);
                    const ROWS: [$crate::variable_dependencies::Row; N] =
                        $crate::variable_dependencies::parse(TEXT);
                    match TEXT {
                        Some(_) => Some(&ROWS),
                        None => None,
                    }
                };
            }
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_entry_points {
    (
        [$model:ty]
        without_instance { $( $variant:ident $name:ident $body:ident (
            $($arg:ident : $ty:ty),*
        ) -> $ret:ty ; )* }
        $( $group:ident { $( $ivariant:ident $iname:ident $ibody:ident (
            instance : fmi3Instance $(, $iarg:ident : $ity:ty)*
        ) -> $iret:ty ; )* } )*
    ) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                $crate::ffi3::$body::<$model>($($arg),*)
            }
        )*
        $($(
            #[no_mangle]
            pub unsafe extern "C" fn $iname(instance: fmi3Instance $(, $iarg: $ity)*) -> $iret {
                /// The call with its `logFmiCall` line first, out of line (as FMI 2.0's).
                #[cold]
                #[inline(never)]
                unsafe extern "C" fn logged(instance: fmi3Instance $(, $iarg: $ity)*) -> $iret {
                    $crate::ffi::log_call::<$model>(instance, || format!(
                        concat!(stringify!($iname), "(instance = {:?}", $(", ", stringify!($iarg), " = {:?}",)* ")"),
                        instance $(, $iarg)*
                    ));
                    $crate::ffi3::$ibody::<$model>(instance $(, $iarg)*)
                }
                if !$crate::ffi::unlogged::<$model>(instance) {
                    return logged(instance $(, $iarg)*);
                }
                $crate::ffi3::$ibody::<$model>(instance $(, $iarg)*)
            }
        )*)*
    };
}
