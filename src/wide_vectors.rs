//! The hot kernels compiled twice: for the x86-64 baseline the build targets (SSE2: two
//! `f64` to a vector) and for AVX2 with FMA (four), the processor choosing at run time
//! ([`available`]). Rust does not fuse a multiplication and an addition unless told to
//! (`mul_add`), and keeps every floating-point operation in its written order when it
//! vectorises, so both versions give the same bits (the `wide_and_baseline_*` tests of each
//! kernel; 12 revolutions' wear maps, new, worn and resolved, identical to the baseline's).
//! Wrapped: the race contact (`interfaces/ball_race.rs`), the land contact
//! (`interfaces/cage_land.rs`) and `W`'s factors, solves and products
//! (`dynamics/integrator/rosenbrock.rs`): the fast loop's instructions a step -12 %
//! (callgrind, 12 revolutions, new pockets). Only what the compiler inlines into a kernel is
//! compiled wide, so a kernel is `#[inline(always)]` and so are its own hot callees. A whole
//! build for that processor (`-C target-cpu=x86-64-v3`) gives the same bits and -18 %, but a
//! binary that stops on an older processor, and needs flags outside `Cargo.toml`.

/// Whether this processor runs the wide versions (AVX2 and FMA). Cached by the standard
/// library after the first call.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn available() -> bool {
    #[cfg(test)]
    if BASELINE_ONLY.get() {
        return false;
    }
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(test)]
thread_local! {
    static BASELINE_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` with the baseline versions on this thread, for the tests that compare them
/// with the wide ones.
#[cfg(test)]
pub fn baseline_only<R>(f: impl FnOnce() -> R) -> R {
    BASELINE_ONLY.set(true);
    let result = f();
    BASELINE_ONLY.set(false);
    result
}

/// `wide_vectors!(kernel(arg: Type, ..) -> Ret)`, the body of a function taking those
/// arguments: calls `kernel` (`#[inline(always)]`, so that it is compiled into each caller)
/// compiled for AVX2 and FMA where the processor has them, and for the baseline otherwise
/// (module documentation). The kernel's own calls are compiled for the wide version where
/// the compiler inlines them.
macro_rules! wide_vectors {
    ($kernel:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            fn wide($($arg: $ty),*) -> $ret {
                $kernel($($arg),*)
            }
            if $crate::wide_vectors::available() {
                // SAFETY: the processor has both features `wide` is compiled for (checked at
                // run time above).
                return unsafe { wide($($arg),*) };
            }
        }
        $kernel($($arg),*)
    }};
}
pub(crate) use wide_vectors;
