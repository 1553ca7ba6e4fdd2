//! [`export_fmi2!`](crate::export_fmi2): the 44 `extern "C"` functions of one model, written
//! from the table of [`crate::fmi2_api`]. Each logs the call with its arguments under
//! `logFmiCall` (when that category is on, out of line: `ffi::unlogged`) and forwards to the generic function
//! of the same arguments in [`crate::ffi`].

/// Writes the 44 C entry points of FMI 2.0 for `$model`, a type implementing [`crate::Model`].
/// Call it once, in the model's crate root.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::unused_unit)]
        pub mod fmi2_entry_points {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use $crate::c_types::*;
            /// The model these entry points export: how a packager that links the crate finds
            /// its declaration (`fmu-packager`'s runner names `<crate>::fmi2_entry_points::ExportedModel`).
            // A model exported inside a private module (fmu-core's own tests) leaves it unused.
            #[allow(dead_code, private_interfaces)]
            pub type ExportedModel = $model;
            $crate::fmi2_api!($crate::__fmi2_entry_points, [$model]);
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_entry_points {
    (
        [$model:ty]
        without_instance { $( $variant:ident $name:ident $body:ident (
            $($arg:ident : $ty:ty),*
        ) -> $ret:ty ; )* }
        $( $group:ident { $( $ivariant:ident $iname:ident $ibody:ident (
            c : fmi2Component $(, $iarg:ident : $ity:ty)*
        ) -> $iret:ty ; )* } )*
    ) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                $crate::ffi::$body::<$model>($($arg),*)
            }
        )*
        $($(
            #[no_mangle]
            pub unsafe extern "C" fn $iname(c: fmi2Component $(, $iarg: $ity)*) -> $iret {
                /// The call with its `logFmiCall` line first when that category is on, and
                /// the call on anything but an instance of this model (which the body
                /// refuses), out of line: the common call makes no call before its body's.
                /// `extern "C"`, so that it cannot unwind: the entry point then jumps to it
                /// (a tail call) rather than keep a frame and a landing pad for it.
                #[cold]
                #[inline(never)]
                unsafe extern "C" fn logged(c: fmi2Component $(, $iarg: $ity)*) -> $iret {
                    $crate::ffi::log_call::<$model>(c, || format!(
                        concat!(stringify!($iname), "(c = {:?}", $(", ", stringify!($iarg), " = {:?}",)* ")"),
                        c $(, $iarg)*
                    ));
                    $crate::ffi::$ibody::<$model>(c $(, $iarg)*)
                }
                if !$crate::ffi::unlogged::<$model>(c) {
                    return logged(c $(, $iarg)*);
                }
                $crate::ffi::$ibody::<$model>(c $(, $iarg)*)
            }
        )*)*
    };
}
