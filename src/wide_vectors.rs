//! The hot kernels compiled twice: for the x86-64 baseline the build targets (SSE2: two
//! `f64` to a vector) and for AVX2 with FMA (four), the processor choosing at run time
//! (`available`; on other architectures the one version as built). Rust does not fuse a
//! multiplication and an addition unless told to (`mul_add`), and keeps every floating-point
//! operation in its written order when it vectorises, so both versions give the same bits
//! (the `wide_and_baseline_*` tests of each kernel; 12 revolutions' wear maps, new, with every
//! pocket and the bore worn, and resolved, identical to a build without the wide versions).
//! Wrapped: the race contact (`interfaces/ball_race.rs`), the land contact
//! (`interfaces/cage_land.rs`) and `W`'s factors, solves and products
//! (`dynamics/integrator/rosenbrock.rs`): the fast loop's instructions a step -12 %
//! (callgrind, 12 revolutions, new pockets). Only what the compiler inlines into a kernel is
//! compiled wide: a kernel is `#[inline(always)]`, as is the one callee that carries most of
//! its arithmetic (the race contact's `traction_sums_of_threes`); smaller callees run wide
//! where the compiler inlines them. A whole build for that processor (`-C
//! target-cpu=x86-64-v3`) gives the same bits and -18 %, but a binary that stops on an older
//! processor, and needs flags outside `Cargo.toml`.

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

/// `f` run as dispatched (wide where this processor allows) and then with the baseline
/// versions on this thread, for the tests that compare the two; says once which ran.
#[cfg(test)]
pub fn wide_and_baseline<R>(f: impl Fn() -> R) -> (R, R) {
    #[cfg(target_arch = "x86_64")]
    {
        static SAID: std::sync::Once = std::sync::Once::new();
        SAID.call_once(|| println!("wide versions on this processor: {}", available()));
    }
    let wide = f();
    BASELINE_ONLY.set(true);
    let baseline = f();
    BASELINE_ONLY.set(false);
    (wide, baseline)
}

/// `wide_vectors!(kernel(arg: Type, ..) -> Ret)` (`kernel` a path: a function or
/// `Type::method`), the whole body of a function (or closure)
/// taking those arguments: calls `kernel` (`#[inline(always)]`, so that it is compiled into
/// each caller) compiled for AVX2 and FMA where the processor has them, and for the baseline
/// otherwise (module documentation). It `return`s the wide version's result, so it must be
/// the body's tail.
macro_rules! wide_vectors {
    ($($kernel:ident)::+($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            fn wide($($arg: $ty),*) -> $ret {
                $($kernel)::+($($arg),*)
            }
            if $crate::wide_vectors::available() {
                // SAFETY: the processor has both features `wide` is compiled for (checked at
                // run time above).
                return unsafe { wide($($arg),*) };
            }
        }
        $($kernel)::+($($arg),*)
    }};
}
pub(crate) use wide_vectors;
