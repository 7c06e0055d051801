"""lubdyn from Python: dense suspensions of hard spheres under simple shear (lubrication and
frictional contacts), the run of ``lubdyn-shear`` with its options as keyword arguments.

    import lubdyn
    run = lubdyn.ShearRun(n=150, phi=0.56, mu=1, strain=2, out="run-out")
    run.run(callback=lambda r: print(r.strain, r.rheology()["eta_r"]))
    print(run.averages()["eta_r"])

Units as in docs/parameters.md: lengths in a (the small radius), time in 1/shear rate, stresses
in eta0 * shear rate; with ``repulsion`` or ``critical_load`` forces in F0 (docs/thickening.md).
See docs/python.md.
"""

import os
import re

import numpy

from ._lubdyn import NumericalError, ShearJammed, _help, _ShearRun, _Trajectory, columns, read_config

__all__ = ["ShearRun", "Trajectory", "NumericalError", "ShearJammed", "columns", "read_config"]


# lubdyn-shear's options in Python's spelling, from its --help; flags are those without a value type.
_HELP_OPTIONS = re.findall(r"^\s+--([a-z][a-z0-9-]*)( [A-Z]+)?", _help(), re.M)
_OPTIONS = tuple(name.replace("-", "_") for name, _ in _HELP_OPTIONS if name != "help")
_FLAGS = frozenset(name.replace("-", "_") for name, kind in _HELP_OPTIONS if not kind and name != "help")


def _arguments(options):
    """lubdyn-shear's command line for keyword options: ``size_ratio=1.4`` is ``--size-ratio 1.4``,
    a flag is ``True`` (given) or ``False`` (not), ``None`` leaves an option at its default, a list
    or tuple gives each of its values (``reverse_at=[1, 2]``)."""
    args = []
    for name, value in options.items():
        flag = "--" + name.replace("_", "-")
        if value is None:
            continue
        if isinstance(value, (bool, numpy.bool_)):
            if name not in _FLAGS:
                raise TypeError(f"{name}={value!r}: {name} takes a value, not True or False")
            if value:
                args.append(flag)
            continue
        if name in _FLAGS:
            raise TypeError(f"{name}={value!r}: {name} is a flag, True or False")
        values = value if isinstance(value, (list, tuple)) else [value]
        args += [flag] + [_text(v) for v in values]
    return args


def _text(value):
    if isinstance(value, float):
        return repr(float(value))  # the shortest text that reads back as the same double (numpy floats too)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


class ShearRun(_ShearRun):
    """A run of ``lubdyn-shear``: the same options under the same names (dashes as underscores)
    and defaults, the same steps and the same files in ``out`` (rheology.csv, checkpoint.lubdyn,
    summary.json, ...).

    ``ShearRun(n=1000, phi=0.56, mu=1)`` generates a start; ``config=`` starts from a
    configuration file, ``checkpoint=`` resumes a checkpoint. A bad option raises ``ValueError``
    naming it, its value and the allowed range; an unknown one ``TypeError``.

    ``step()`` takes one step (``True`` where it wrote an output row); ``run(until=None,
    callback=None)`` steps to the strain ``until`` (the target strain by default; it stops at the
    first step that reaches it) and calls ``callback(run)`` after each output row, finishing the
    run at its target. Ctrl-C raises ``KeyboardInterrupt`` after the current step with the state
    intact; the GIL is released while stepping. ``finish()`` writes the closing files; a ``with``
    block finishes the run on leaving.

    The options, as ``lubdyn-shear --help`` lists them (``--size-ratio`` is ``size_ratio=``):

    """

    def __init__(self, **options):
        unknown = [name for name in options if name not in _OPTIONS]
        if unknown:
            raise TypeError(f"ShearRun() got an unexpected keyword argument {unknown[0]!r}; the options are "
                            f"lubdyn-shear's: {', '.join(_OPTIONS)}")
        super().__init__(_arguments(options))

    def __enter__(self):
        return self

    def __exit__(self, kind, error, traceback):
        if not self.finished:
            if error is None:
                self.finish()
            else:
                self.finish(f"stopped at strain {self.strain!r} by {kind.__name__}: {error}")
        return False


ShearRun.__doc__ = (ShearRun.__doc__ or "") + re.sub(r"^.*?Options:\n", "", _help(), flags=re.S)  # None under -OO


class Trajectory(_Trajectory):
    """A GSD trajectory (HOOMD's schema, as ``lubdyn-shear --dump`` writes): ``write(run)`` adds
    a frame of the run's state. ``append=True`` continues an existing file."""

    def __init__(self, path, append=False):
        super().__init__(os.fspath(path), append)
