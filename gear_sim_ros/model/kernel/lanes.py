"""Four-lane sums written as LLVM vector code: the W-M sum's order, at vector speed.

_weighted_sum's fixed order (four interleaved partial sums, lane l taking the terms
k = l, l + 4, l + 8, ...) is what a 4-wide vector accumulator computes. gcc finds that
on its own (SLP vectorisation); numba leaves SLP off (it miscompiled, numba PR #8852)
and its loop vectoriser may not reorder a floating-point sum, so the lanes were scalar
chains: 12 multiplies and 12 adds per sum instead of 3 and 3, twice per RK4 step. The
vector type is LLVM's own <4 x double> (two SSE registers without AVX, one ymm with it):
each lane performs the same IEEE operations in the same order on every CPU, so the
bits are those of the scalar loop (test/test_kernel_lanes.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

LANES = 4
VEC = ir.VectorType(ir.DoubleType(), LANES)
I64 = ir.IntType(64)

# body(builder, vector pointer of argument i at term k) -> this group's 4 products
Body = Callable[[Any, Callable[[int], Any]], Any]


def _float_vectors(*arrays: Any) -> bool:
    """The arrays the lane code can load four at a time: 1-D, C-contiguous float64."""
    return all(isinstance(a, types.Array) and a.ndim == 1 and a.layout == "C"
               and a.dtype == types.float64 for a in arrays)


def _lane_loop(body: Body) -> Any:
    """Codegen of a four-lane sum over the first 4 (len(args[0]) // 4) terms: a vector
    accumulator from 0.0, each group's products added to it, its lanes returned."""

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        arrays = [context.make_array(t)(context, builder, value=v)
                  for t, v in zip(signature.args, args, strict=True)]
        n = builder.extract_value(arrays[0].shape, 0)
        groups = builder.sdiv(n, ir.Constant(I64, LANES))
        acc = cgutils.alloca_once_value(builder, ir.Constant(VEC, [0.0] * LANES))
        with cgutils.for_range(builder, groups) as loop:
            k = builder.mul(loop.index, ir.Constant(I64, LANES))

            def at(i: int) -> Any:
                return builder.bitcast(builder.gep(arrays[i].data, [k]), VEC.as_pointer())

            builder.store(builder.fadd(builder.load(acc), body(builder, at)), acc)
        total = builder.load(acc)
        lanes = [builder.extract_element(total, ir.Constant(ir.IntType(32), lane))
                 for lane in range(LANES)]
        return context.make_tuple(builder, signature.return_type, lanes)

    return codegen


def _products(builder: Any, at: Callable[[int], Any]) -> Any:
    return builder.fmul(builder.load(at(1), align=8), builder.load(at(0), align=8))


def _rotated_products(builder: Any, at: Callable[[int], Any]) -> Any:
    vs, vc = builder.load(at(0), align=8), builder.load(at(1), align=8)
    vrs, vrc = builder.load(at(2), align=8), builder.load(at(3), align=8)
    ns = builder.fadd(builder.fmul(vs, vrc), builder.fmul(vc, vrs))
    nc = builder.fsub(builder.fmul(vc, vrc), builder.fmul(vs, vrs))
    builder.store(ns, at(0), align=8)
    builder.store(nc, at(1), align=8)
    return builder.fmul(builder.load(at(4), align=8), ns)


@intrinsic
def _lane_sums(typingctx: Any, x: Any, coef: Any) -> Any:
    """(a0, a1, a2, a3): a_l = sum of coef[k] * x[k] over k = l, l + 4, ... below
    4 (len(x) // 4), each lane's products added in k's order to 0.0. 1-D C arrays of
    float64, coef at least as long as x."""
    if not _float_vectors(x, coef):
        return None
    return types.UniTuple(types.float64, LANES)(x, coef), _lane_loop(_products)


@intrinsic
def _rotate_lane_sums(typingctx: Any, s: Any, c: Any, rs: Any, rc: Any, coef: Any) -> Any:
    """Rotate (s, c) by (rs, rc) in place over the first 4 (len(s) // 4) terms
    (s' = s rc + c rs, c' = c rc - s rs) and return lane_sums(s', coef) of them."""
    if not _float_vectors(s, c, rs, rc, coef):
        return None
    return types.UniTuple(types.float64, LANES)(s, c, rs, rc, coef), _lane_loop(_rotated_products)


# The intrinsics as the kernel calls them (numba resolves these names to the intrinsics;
# the annotations tell a type checker what a call returns).
Lanes = tuple[float, float, float, float]
lane_sums = cast(Callable[[Any, Any], Lanes], _lane_sums)
rotate_lane_sums = cast(Callable[[Any, Any, Any, Any, Any], Lanes], _rotate_lane_sums)
