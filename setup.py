"""Build of the optional compiled kernels (csrc/_spel_kernels.c -> the top-level module ``_spel_kernels``).

Everything else about the package is in pyproject.toml. The extension is optional: where no C compiler is
found the install goes on without it and spel runs its numpy code paths (spel/native.py). The source's hash
is compiled in, so a build older than the source in a working tree is recognised and not used.
"""
import hashlib
import sys
from pathlib import Path

from setuptools import Extension, setup

SOURCE = Path("csrc/_spel_kernels.c")

setup(ext_modules=[Extension(
    "_spel_kernels", [str(SOURCE)], optional=True,
    define_macros=[("SPEL_KERNELS_HASH", '"%s"' % hashlib.sha256(SOURCE.read_bytes()).hexdigest()[:16])],
    # the same bits on every run: no fast-math, no fused multiply-add contraction
    extra_compile_args=["/O2", "/fp:precise"] if sys.platform == "win32" else
    ["-O2", "-fno-fast-math", "-ffp-contract=off"])])
