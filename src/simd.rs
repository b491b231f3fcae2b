//! Vector instructions where the processor has them: [`dispatch`] runs a
//! loop compiled for the widest instruction set the processor offers
//! (AVX2 on x86-64, through `pulp`'s detection), else as compiled. The
//! compiler vectorizes the loops it can with the same IEEE operations in
//! the same order (no fused multiply-add: Rust does not contract), so the
//! results are the same bits on every processor.

/// Runs `f`, compiled for the processor's widest vector instructions.
#[inline(always)]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(f)
}
