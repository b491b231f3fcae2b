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

/// Runs `op` compiled for the processor's widest vector instructions: its
/// [`pulp::WithSimd::with_simd`], marked `#[inline(always)]`, is compiled
/// with them with all it inlines (a closure passed to [`dispatch`] is
/// compiled apart where the compiler does not inline it).
#[inline(always)]
pub fn run<Op: pulp::WithSimd>(arch: pulp::Arch, op: Op) -> Op::Output {
    arch.dispatch(op)
}
