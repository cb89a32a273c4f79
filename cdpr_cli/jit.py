"""How the kernels are compiled.

Every kernel that allocates no array is decorated ``@numba.njit(cache=True,
**NO_REFCOUNTS)``: numba then counts no references to the arrays it holds. Its caller
holds every array it touches, so the counts are not needed, and they cost more than the
arithmetic in the closed loop (an atomic increment and decrement for each array read
from a tuple or bound to an inlined helper). numba refuses to compile such a function
when it allocates (``np.empty``, an array expression), so the rule cannot be broken
silently. ``_nrt`` is numba's own option for this, which it uses for its allocation-free
helpers; it is not in numba's typed signature, hence the mapping. Such a kernel is
also compiled without a C-callable wrapper (``no_cfunc_wrapper``), which numba uses only
when a function is passed around as a first-class function value: one function less to
compile per kernel.

A big kernel is called as ``call(kernel, arg, ...)`` rather than ``kernel(arg, ...)``:
by its address, without linking its code into the caller's. numba links every callee's
code into its caller and optimises and generates machine code for all of it again at
every level of calls, so the closed loop's compile used to repeat the work of the
allocator it calls, and BVLS's that of its phases and their linear algebra. With
``call``, the caller's code holds only the call, and the kernel is compiled (or read from
its own disk cache) once and shared by every caller. The price is that the kernel is not
inlined into its caller: measured on the closed loop, calling the plant, controller and
sensing kernels this way too cost 14 % of its speed, while the allocator and BVLS's
phases cost nothing measurable, so only those are called by address.

The address is bound to a symbol named after the kernel and its argument types: when the
caller is compiled, and, when the caller is read from numba's disk cache in another
process, by a hook numba runs before it loads the machine code (the kernel is then read
from its own cache, or compiled). A kernel that cannot be found again by its module and
name, or that takes a function as an argument (a function type means the function object
of one process), is called the ordinary, linked way.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
from collections.abc import Callable
from typing import Any, Final

import llvmlite.binding as ll
from numba.core import cgutils, types
from numba.extending import intrinsic

NO_REFCOUNTS: Final[dict[str, Any]] = {"_nrt": False, "no_cfunc_wrapper": True}
"""``numba.njit`` options of an allocation-free kernel: no reference counting, no C wrapper."""


def _find(module: str, qualname: str) -> Any:
    return functools.reduce(getattr, qualname.split("."), importlib.import_module(module))


def _symbol(module: str, qualname: str, argtypes: tuple[Any, ...]) -> str:
    digest = hashlib.sha256(repr(argtypes).encode()).hexdigest()[:24]
    return f"cdpr.kernel.{module}.{qualname}.{digest}"


def bind(module: str, qualname: str, argtypes: tuple[Any, ...], symbol: str) -> None:
    """Compile (or load from its cache) ``module.qualname`` for ``argtypes`` and register
    its address as ``symbol``; numba runs this again before it loads a cached caller."""
    dispatcher = _find(module, qualname)
    if argtypes not in dispatcher.overloads:  # compiled eagerly for one signature, or not
        dispatcher.compile(argtypes)
    result = dispatcher.overloads[argtypes]
    ll.add_symbol(symbol, result.library.get_pointer_to_function(result.fndesc.llvm_func_name))


def _by_address(dispatcher: Any, argtypes: tuple[Any, ...]) -> tuple[str, str] | None:
    """``(module, qualname)`` of ``dispatcher`` when it can be called by address, else None."""
    py = dispatcher.py_func
    try:
        found = _find(py.__module__, py.__qualname__)
    except (ImportError, AttributeError):
        return None
    functions = (types.Dispatcher, types.Function, types.FunctionType)
    if found is not dispatcher or any(isinstance(t, functions) for t in argtypes):
        return None
    return py.__module__, py.__qualname__


@intrinsic
def _call(typingctx: Any, fn: Any, *args: Any) -> Any:
    """``fn(*args)`` for a compiled ``fn``, by its address (see the module docstring)."""
    if not isinstance(fn, types.Dispatcher):
        return None
    callee = typingctx.resolve_function_type(fn, args, {})
    if callee is None:
        return None

    def codegen(context: Any, builder: Any, sig: Any, llargs: Any) -> Any:
        argtypes = tuple(callee.args)
        values = [context.cast(builder, builder.extract_value(llargs[1], i), a, b)
                  for i, (a, b) in enumerate(zip(args, argtypes, strict=True))]
        where = _by_address(fn.dispatcher, argtypes)
        if where is None:
            return context.get_function(fn, callee)(builder, values)
        symbol = _symbol(*where, argtypes)
        bind(*where, argtypes, symbol)
        # numba runs a library's reload hooks before it loads the library from its cache
        context.active_code_library._reload_init.add(
            functools.partial(bind, *where, argtypes, symbol))
        fnty = context.call_conv.get_function_type(callee.return_type, argtypes)
        target = cgutils.get_or_insert_function(builder.module, fnty, symbol)
        status, result = context.call_conv.call_function(builder, target, callee.return_type,
                                                         argtypes, values)
        with cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return result

    return callee.return_type(fn, types.StarArgTuple(args)), codegen


call: Callable[..., Any] = _call
"""``call(kernel, *args)`` in compiled code: ``kernel(*args)`` by its address."""
