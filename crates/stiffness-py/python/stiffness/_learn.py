"""``stiffness.learn``: the native ``learn`` with the command line's
keywords as its signature and ``stiffness learn --help`` as its help, both
made from the native table of settings (defaults and ranges included), so
they cannot drift from the Rust side."""

import inspect

from ._native import _learn_options
from ._native import learn as _native_learn

_TYPES = {
    "components": 'int or str ("auto", "auto:MIN-MAX")',
    "degree": "int or None",
    "rest_length": "float or None",
    "explore_end": "float or None",
    "base_frame": "str or sequence of 9 floats",
    "drop_markers": "sequence of int, str or None",
    "drop_demos": "sequence of int, str or None",
    "markers": "sequence of str, str or None",
    "units": "str or None",
    "threads": "int or None",
    "max_memory": "int, str or None",
}

_HEAD = """Learns the stiffness of the arm from demonstrations, as ``stiffness learn``
does, and returns the learned ``Model`` (the same model the command line
writes to model.cbor for the same recordings and settings).

Every setting is the command line's ``learn`` option of the same name with
``_`` for ``-`` (``grid_t`` is ``--grid-t``), with its default and its range;
all are keyword-only. An unknown keyword is a ``TypeError``; a value of the
wrong type a ``TypeError``; a value out of range, bad recordings or bad
settings a ``ValueError`` in the command line's words (naming the file and
line for recordings); a failure of the method a ``RuntimeError``. The work
runs with the GIL released (other Python threads run meanwhile; Ctrl-C is
seen when it returns). The recordings and the memory estimate are checked
as the command line checks them, before any work.

Parameters
----------
demos : str, os.PathLike, a list of them, or columns
    Recorded markers: a DEMOS.csv path (columns demo, time, marker, x, y,
    z; docs/inputs.md), one or more motion-capture files (C3D, wide CSV;
    a path or a list of paths, one demonstration per file, as ``learn
    --demos FILES``), or the six columns as a dict of 1-D arrays, a
    NumPy structured array, a pandas DataFrame or anything else with
    ``demos["demo"]``. Columns are checked exactly as DEMOS.csv is; in
    messages they are ``demos`` and row ``i`` is ``line i + 2`` (the line
    it would have in DEMOS.csv, header on line 1).
"""

_TAIL = """
Returns
-------
Model
    With ``warnings`` (what the run met and got past, as the command line
    prints them) and ``summary`` (the keys of summary.json the library
    computes).
"""


def _doc_and_signature():
    params = [inspect.Parameter("demos", inspect.Parameter.POSITIONAL_ONLY)]
    lines = [_HEAD]
    for name, default, help_text in _learn_options():
        params.append(inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default))
        kind = _TYPES.get(name, type(default).__name__)
        shown = "None" if default is None else repr(default)
        lines.append(f"{name} : {kind}, default {shown}")
        words, line = help_text.split(), "   "
        for w in words:
            if len(line) + 1 + len(w) > 76:
                lines.append(line)
                line = "   "
            line += " " + w
        lines.append(line)
    lines.append(_TAIL)
    return "\n".join(lines), inspect.Signature(params, return_annotation="Model")


def learn(demos, /, **settings):
    return _native_learn(demos, **settings)


learn.__doc__, learn.__signature__ = _doc_and_signature()
learn.__module__ = "stiffness"
