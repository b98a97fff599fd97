"""mobimo.bci: the BCI bindings, a separate extension (_mobimo_bci) because the bci library links
libtorch, which `import mobimo` alone should not load. See bci.pyi and docs/python.md."""
from . import _mobimo_bci
from ._mobimo_bci import *  # noqa: F401,F403 (the extension's names are this module's API)

__doc__ = _mobimo_bci.__doc__
