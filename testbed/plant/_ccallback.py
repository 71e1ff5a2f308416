"""The compiled passive callback itself (imported on first use by :mod:`.compiled`).

Kept in its own module so that numba can cache it on disk: a cached function
must be defined at module level, and importing this module compiles it (or
loads it from the cache).  The registry symbol is given to LLVM first.
"""

from __future__ import annotations

import llvmlite.binding as ll
from llvmlite import ir
from numba import carray, cfunc, types
from numba.extending import intrinsic

from ..friction.kernel import law_force
from ._registry import HEADER_SIZE, MAX_SLOTS, REGISTRY, SYMBOL

ll.add_symbol(SYMBOL, REGISTRY.ctypes.data)

_REG_SIZE = 1 + 2 * MAX_SLOTS


@intrinsic
def _registry(typingctx):
    sig = types.CPointer(types.int64)()

    def codegen(context, builder, signature, args):
        mod = builder.module
        try:
            g = mod.get_global(SYMBOL)
        except KeyError:
            g = ir.GlobalVariable(mod, ir.IntType(64), name=SYMBOL)
            g.linkage = "external"
        return builder.bitcast(g, ir.IntType(64).as_pointer())
    return sig, codegen


@intrinsic
def _as_int(typingctx, ptr):
    sig = types.int64(types.voidptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], ir.IntType(64))
    return sig, codegen


@intrinsic
def _f64(typingctx, addr):
    sig = types.CPointer(types.float64)(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.DoubleType().as_pointer())
    return sig, codegen


@intrinsic
def _i64(typingctx, addr):
    sig = types.CPointer(types.int64)(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(64).as_pointer())
    return sig, codegen


@cfunc(types.void(types.voidptr, types.voidptr), cache=True, nogil=True)
def passive(m, d):
    """mjfGeneric: friction of every armed simulation registered for ``d``."""
    reg = carray(_registry(), _REG_SIZE)
    dp = _as_int(d)
    for j in range(reg[0]):
        if reg[1 + 2 * j] == dp:
            hdr = carray(_i64(reg[2 + 2 * j]), HEADER_SIZE)
            if hdr[0] == 0:
                return
            n = hdr[1]
            qpos = carray(_f64(hdr[2]), n)
            qvel = carray(_f64(hdr[3]), n)
            qfrc = carray(_f64(hdr[4]), n)
            params = carray(_f64(hdr[5]), (n, hdr[8]))
            state = carray(_f64(hdr[6]), (n, hdr[9]))
            io = carray(_f64(hdr[7]), (n, 4))
            for i in range(n):
                x = qpos[i]
                v = qvel[i]
                fe = io[i, 3]
                f = law_force(params[i], state[i], x, v, io[i, 0] - fe)
                io[i, 1] = f
                io[i, 2] = v
                qfrc[i] -= f + fe
            return
