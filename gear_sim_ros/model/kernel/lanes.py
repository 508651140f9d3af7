"""Four-lane sums written as LLVM vector code: the W-M sum's order, at vector speed.

_weighted_sum's fixed order (four interleaved partial sums, lane l taking the terms
k = l, l + 4, l + 8, ...) is what a 4-wide vector accumulator computes. gcc finds that
on its own (SLP vectorisation); numba leaves SLP off (it miscompiled, numba PR #8852)
and its loop vectoriser may not reorder a floating-point sum, so the lanes were scalar
chains: 12 multiplies and 12 adds per sum instead of 3 and 3, twice per RK4 step. The
vector type is LLVM's own <4 x double> (two SSE registers without AVX, one ymm with it):
each lane performs the same IEEE operations in the same order on every CPU, so the
bits are those of the scalar loop (tests/test_kernel_lanes.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

LANES = 4


@intrinsic
def _lane_sums(typingctx: Any, coef: Any, x: Any) -> Any:
    """(a0, a1, a2, a3): a_l = sum of coef[k] * x[k] over k = l, l + 4, ... below
    4 (len(x) // 4), each lane's products added in k's order to 0.0. 1-D C arrays of
    float64, coef at least as long as x."""
    for arr in (coef, x):
        if not (isinstance(arr, types.Array) and arr.ndim == 1 and arr.layout == "C"
                and arr.dtype == types.float64):
            return None
    sig = types.UniTuple(types.float64, LANES)(coef, x)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        acoef = context.make_array(signature.args[0])(context, builder, value=args[0])
        ax = context.make_array(signature.args[1])(context, builder, value=args[1])
        vec = ir.VectorType(ir.DoubleType(), LANES)
        i64 = ir.IntType(64)
        n = builder.extract_value(ax.shape, 0)
        groups = builder.sdiv(n, ir.Constant(i64, LANES))
        acc = cgutils.alloca_once_value(builder, ir.Constant(vec, [0.0] * LANES))
        with cgutils.for_range(builder, groups) as loop:
            k = builder.mul(loop.index, ir.Constant(i64, LANES))
            vc = builder.load(builder.bitcast(builder.gep(acoef.data, [k]), vec.as_pointer()),
                              align=8)
            vx = builder.load(builder.bitcast(builder.gep(ax.data, [k]), vec.as_pointer()),
                              align=8)
            builder.store(builder.fadd(builder.load(acc), builder.fmul(vc, vx)), acc)
        total = builder.load(acc)
        lanes = [builder.extract_element(total, ir.Constant(ir.IntType(32), lane))
                 for lane in range(LANES)]
        return context.make_tuple(builder, signature.return_type, lanes)

    return sig, codegen


def _vec_at(builder: Any, arr: Any, k: Any, vec: Any) -> Any:
    return builder.bitcast(builder.gep(arr.data, [k]), vec.as_pointer())


@intrinsic
def _rotate_lane_sums(typingctx: Any, s: Any, c: Any, rs: Any, rc: Any, coef: Any) -> Any:
    """Rotate (s, c) by (rs, rc) in place over the first 4 (len(s) // 4) terms
    (s' = s rc + c rs, c' = c rc - s rs) and return lane_sums(coef, s') of them."""
    for arr in (s, c, rs, rc, coef):
        if not (isinstance(arr, types.Array) and arr.ndim == 1 and arr.layout == "C"
                and arr.dtype == types.float64):
            return None
    sig = types.UniTuple(types.float64, LANES)(s, c, rs, rc, coef)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        a = [context.make_array(t)(context, builder, value=v)
             for t, v in zip(signature.args, args, strict=True)]
        vec = ir.VectorType(ir.DoubleType(), LANES)
        i64 = ir.IntType(64)
        n = builder.extract_value(a[0].shape, 0)
        groups = builder.sdiv(n, ir.Constant(i64, LANES))
        acc = cgutils.alloca_once_value(builder, ir.Constant(vec, [0.0] * LANES))
        with cgutils.for_range(builder, groups) as loop:
            k = builder.mul(loop.index, ir.Constant(i64, LANES))
            ps, pc = _vec_at(builder, a[0], k, vec), _vec_at(builder, a[1], k, vec)
            vs, vc = builder.load(ps, align=8), builder.load(pc, align=8)
            vrs = builder.load(_vec_at(builder, a[2], k, vec), align=8)
            vrc = builder.load(_vec_at(builder, a[3], k, vec), align=8)
            vco = builder.load(_vec_at(builder, a[4], k, vec), align=8)
            ns = builder.fadd(builder.fmul(vs, vrc), builder.fmul(vc, vrs))
            nc = builder.fsub(builder.fmul(vc, vrc), builder.fmul(vs, vrs))
            builder.store(ns, ps, align=8)
            builder.store(nc, pc, align=8)
            builder.store(builder.fadd(builder.load(acc), builder.fmul(vco, ns)), acc)
        total = builder.load(acc)
        lanes = [builder.extract_element(total, ir.Constant(ir.IntType(32), lane))
                 for lane in range(LANES)]
        return context.make_tuple(builder, signature.return_type, lanes)

    return sig, codegen


# The intrinsics as the kernel calls them (numba resolves these names to the intrinsics;
# the annotations tell a type checker what a call returns).
Lanes = tuple[float, float, float, float]
lane_sums = cast(Callable[[Any, Any], Lanes], _lane_sums)
rotate_lane_sums = cast(Callable[[Any, Any, Any, Any, Any], Lanes], _rotate_lane_sums)
