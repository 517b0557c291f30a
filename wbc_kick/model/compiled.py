"""CasADi functions compiled to C once per machine, called through CasADi's buffer interface.

A CasADi ``Function`` called from Python converts every argument and result: ~20 µs for the tick's
kinematics, which the generated C code evaluates in ~2 µs. So the functions are generated with
``casadi.CodeGenerator``, compiled by the system's C compiler (``$CC``, default ``cc``) into a
shared library in the cache folder (``$WBC_KICK_CACHE``, default ``~/.cache/wbc_kick``), named
by a key of everything they were generated from, and evaluated on preallocated numpy buffers.
A later process finds the library and only loads it; two that compile at once each write their
own file and rename it into place.
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import casadi as ca
import numpy as np

from wbc_kick.arrays import FloatArray
from wbc_kick.errors import CompileError

#: Longest a compilation may take [s] (the tick's library, kinematics and QP build, takes ~10 s).
COMPILE_TIMEOUT_S = 300.0


def cache_folder() -> Path:
    """Where compiled libraries are kept: ``$WBC_KICK_CACHE`` or ``~/.cache/wbc_kick``."""
    configured = os.environ.get("WBC_KICK_CACHE")
    if configured:
        return Path(configured)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "wbc_kick"


class CompiledFunction:
    """A compiled CasADi function of one dense vector to one dense vector.

    Args:
        function: a function with one dense input and one dense output (e.g. ``casadi.external``).
    """

    def __init__(self, function: ca.Function) -> None:
        if function.n_in() != 1 or function.n_out() != 1:
            raise CompileError(f"{function.name()} must have one input and one output, "
                               f"has {function.n_in()} and {function.n_out()}")
        self.name = function.name()
        self._input = np.zeros(function.sparsity_in(0).numel())
        self._output = np.zeros(function.sparsity_out(0).numel())
        # The buffers are written in place: CasADi keeps pointers into these two arrays. (Its
        # stubs ask for a byte size too; the binding takes it from the memoryview and refuses one.)
        self._function = function
        self._buffer, self._evaluate = function.buffer()
        self._buffer.set_arg(0, memoryview(self._input))  # type: ignore[call-arg, arg-type]
        self._buffer.set_res(0, memoryview(self._output))  # type: ignore[call-arg, arg-type]

    @property
    def input_size(self) -> int:
        return len(self._input)

    @property
    def output_size(self) -> int:
        return len(self._output)

    @property
    def input(self) -> FloatArray:
        """The input buffer: write it in place, then :meth:`evaluate`."""
        return self._input

    def evaluate(self) -> FloatArray:
        """The function at the input buffer (a new array: the next call does not change it)."""
        self._evaluate()
        return self._output.copy()

    def __call__(self, x: FloatArray) -> FloatArray:
        """The function at ``x`` (a new array)."""
        self._input[:] = x
        return self.evaluate()


def compile_library(name: str, key: str, generate: Callable[[], Sequence[ca.Function]],
                    folder: Path | None = None) -> Path:
    """The shared library ``<name>-<key>.so`` of the functions ``generate()`` returns, compiled into
    ``folder`` (default :func:`cache_folder`) unless it is already there.

    ``key`` must change with anything the code depends on (the model file's hash, the generator's
    version, CasADi's version). Raises :class:`~wbc_kick.errors.CompileError` where no compiler runs
    or it fails; nothing is left behind then."""
    folder = cache_folder() if folder is None else folder
    target = folder / f"{name}-{key}.so"
    if target.is_file():
        return target
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CompileError(f"cannot create the cache folder {str(folder)!r} ({exc}); set WBC_KICK_CACHE") from exc
    compiler = os.environ.get("CC") or "cc"
    with tempfile.TemporaryDirectory(dir=folder, prefix=f".{name}-") as work:
        generator = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        for function in generate():
            generator.add(function)
        generator.generate(work + os.sep)
        built = Path(work) / f"{name}.so"
        command = [compiler, "-O2", "-shared", "-fPIC", str(Path(work) / f"{name}.c"), "-o", str(built)]
        try:
            subprocess.run(command, check=True, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S)
        except FileNotFoundError as exc:
            raise CompileError(f"no C compiler {compiler!r} (set CC to one)") from exc
        except subprocess.CalledProcessError as exc:
            raise CompileError(f"{compiler} failed on {name}.c: {exc.stderr.strip()[-400:]}") from exc
        except subprocess.TimeoutExpired as exc:
            raise CompileError(f"{compiler} took over {COMPILE_TIMEOUT_S:.0f} s on {name}.c") from exc
        os.replace(built, target)
    return target


def load_function(library: Path, name: str) -> CompiledFunction:
    """The function ``name`` of a library from :func:`compile_library`."""
    try:
        return CompiledFunction(ca.external(name, str(library)))
    except RuntimeError as exc:  # CasADi reports a missing symbol or an unloadable file so
        raise CompileError(f"cannot load {name} from {str(library)!r}: {exc}") from exc
