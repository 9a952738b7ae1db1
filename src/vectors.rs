//! Hot loops compiled for the widest vector registers the processor has.
//!
//! [`widest!`] defines a function that calls a portable body compiled for AVX-512F, for
//! AVX2 or for neither, as the processor detected at run time supports (the detection is
//! cached: an atomic load per call). The bodies sum and multiply lane by lane; vector and
//! scalar additions and multiplications round alike and no fused multiply-add is formed, so
//! every width gives the same bits (docs/friq-spec.md 8).

/// `fn NAME(ARGS) -> RET = BODY;`: `NAME` runs `BODY(ARGS)` (an `#[inline(always)]`
/// function) in the widest vector registers there are (see the module documentation).
macro_rules! widest {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $body:path;) => {
        $(#[$doc])*
        #[inline]
        fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512F, checked just above.
                    return unsafe { avx512($($arg),*) };
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}

pub(crate) use widest;
