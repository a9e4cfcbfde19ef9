"""terminus: block diagrams of time-varying neurodynamics (Zhang neural networks and their
finite-time variants), compiled and integrated by the terminus engine.

    import terminus
    model = terminus.load("diagrams/inverse_terminal.tdl", set={"kappa": 8})
    result = model.run(solver="radau5", rtol=1e-6, stop=10, log_step=0.01)
    result.t, result["X"]          # numpy arrays: T, and T x rows x cols
    result.summary                 # the dict `terminus run --json` prints

The keywords of Model.run are the run settings of `terminus run --help` (terminus.settings()
lists them); the blocks and solvers are terminus.blocks() and terminus.solvers().
"""

import csv as _csv
import io as _io
import math as _math
import numbers as _numbers
import os as _os

from . import _terminus
from ._terminus import blocks, format, settings, solvers

__all__ = ["load", "loads", "sweep", "Diagram", "Model", "Result", "SweepTable", "DiagramError", "SimulationError", "Interrupted", "blocks",
           "format", "settings", "solvers"]

Result = _terminus.Result


def _plot(self, signals=None, path=None, log_y=False, title=None):
    """One panel per logged signal (or those named in `signals`), every element a line against
    t, as `terminus run --plot` draws them; saved to `path` (.png, .svg, .pdf) where given.
    Returns the matplotlib Figure."""
    import matplotlib
    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    names = list(signals) if signals is not None else self.names
    figure, axes = plt.subplots(len(names), 1, sharex=True, squeeze=False, figsize=(8, 1 + 2.2 * len(names)))
    for ax, name in zip(axes[:, 0], names):
        values = self[name]
        rows, cols = values.shape[1:]
        for j in range(cols):
            for i in range(rows):
                label = name if rows * cols == 1 else f"{name}({i + 1})" if cols == 1 else f"{name}({i + 1},{j + 1})"
                ax.plot(self.t, values[:, i, j], label=label)
        ax.set_ylabel(name)
        if log_y:
            ax.set_yscale("log")
        if rows * cols > 1:
            ax.legend(fontsize="small", ncol=min(4, rows * cols))
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("t")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    if path is not None:
        figure.savefig(str(path))
    return figure


Result.plot = _plot


def _to_pandas(self):
    """The log as a pandas DataFrame indexed by t, one column per element as the CSV names them
    ("X(1,2)", "x(3)", or the name of a 1x1 signal)."""
    import pandas
    columns = {}
    for name in self.names:
        values = self[name]
        rows, cols = values.shape[1:]
        for j in range(cols):
            for i in range(rows):
                label = name if rows * cols == 1 else f"{name}({i + 1})" if cols == 1 else f"{name}({i + 1},{j + 1})"
                columns[label] = values[:, i, j]
    return pandas.DataFrame(columns, index=pandas.Index(self.t, name="t"))


Result.to_pandas = _to_pandas


class DiagramError(Exception):
    """A diagram that cannot be compiled (exit code 2 of `terminus`). str() is the GCC-style
    message with the source line; .file, .line and .column locate the first problem, and
    .diagnostics lists every one (file, line, column, message, severity)."""

    file = None
    line = 0
    column = 0
    diagnostics = ()


class SimulationError(Exception):
    """A run that failed (exit code 1): a NaN or an Inf, a singular matrix, a step-size
    collapse. .time is where it stopped, .result what it logged up to there."""

    time = _math.nan
    result = None


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a run: the run stopped between steps, as `terminus run` does on SIGINT.
    A KeyboardInterrupt; .time is where it stopped, .result what it logged up to there."""

    time = _math.nan
    result = None


def _number(x):
    """The shortest text that reads back as the same double: 5 for 5.0, as one would type it."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 2 ** 53 else repr(x)


def _expression(value):
    """A Python value as the diagram language writes it: a number, or a matrix [a, b; c, d]
    (a string is an expression already, as --set takes it)."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, _numbers.Real):
        return _number(value)
    import numpy
    a = numpy.asarray(value, dtype=float)
    if a.ndim == 0:
        return _number(a)
    if a.ndim == 1:
        a = a.reshape(-1, 1)  # a vector is a column, as the language's x(k) indexes it
    if a.ndim != 2:
        raise ValueError(f"a parameter is a number or a matrix; this value has {a.ndim} dimensions")
    return "[" + "; ".join(", ".join(_number(x) for x in row) for row in a) + "]"


def _overrides(values):
    return [(str(name), _expression(value)) for name, value in (values or {}).items()]


class Model:
    """A compiled diagram. load() and loads() make one; run() integrates it."""

    def __init__(self, compiled):
        self._compiled = compiled

    @property
    def name(self):
        return self._compiled.name

    @property
    def params(self):
        """The file's top-level parameters (after set=), numbers as floats and matrices as arrays."""
        return self._compiled.params

    @property
    def settings(self):
        """The run settings the file gives: its simulate statement over the defaults."""
        return self._compiled.settings

    def check(self):
        """The blocks in evaluation order with their shapes, as `terminus check` prints them."""
        return self._compiled.check()

    def graph(self):
        """The compiled graph as Graphviz dot text (`terminus graph`)."""
        return self._compiled.graph()

    def generate(self, out, name=None, solver=None, step=None):
        """Writes the diagram as standalone C++17 into the folder `out`, as `terminus generate`
        does: NAME.hpp and NAME.cpp (the model: NAME_initialize, NAME_step, NAME_terminate),
        NAME_main.cpp (a driver writing the CSV `terminus run` writes), CMakeLists.txt and the
        kernels they include. The fixed-step solver is the file's, or `solver` ("ode1" ...
        "ode8") with `step`. Returns the paths written. Raises DiagramError naming each block
        that has no generated code, ValueError for another solver."""
        import os
        import re
        if name is None:
            name = re.sub(r"\W", "_", os.path.splitext(os.path.basename(self.name))[0])
            if not name or name[0].isdigit():
                name = "_" + name
        files = self._compiled._generate(name, solver or "", float(step or 0))
        written = []
        for path, text in files.items():
            target = os.path.join(out, path)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            with open(target, "w") as f:
                f.write(text)
            written.append(target)
        return written

    def run(self, **settings):
        """Integrates the diagram and returns its Result. Keywords: the run settings by name
        (solver="radau5", rtol=1e-6, stop=10, log_step=0.01, atol=[...] per state, ...); the
        file's simulate statement gives the rest. Raises SimulationError (with the partial
        result) where the run fails, Interrupted on Ctrl-C, ValueError for a bad setting."""
        return self._compiled._run(settings)


def load(path, set=None, **choices):
    """Loads and compiles a diagram file. set: parameter values by name (numbers, matrices,
    or expression strings, as `--set NAME=VALUE`); choices: the compile settings by word
    (algebraic_loops="error", factorisation="klu"). Raises DiagramError."""
    return Model(_terminus._load_file(str(path), _overrides(set), choices))


def loads(text, name="<string>", set=None, **choices):
    """Loads and compiles a diagram from its text; name is the file name its errors cite."""
    return Model(_terminus._load_text(name, text, _overrides(set), choices))


class SweepTable(list):
    """A sweep's table: one dict per case (the parameters' values as given, each logged
    signal's final norm, the settling times, steps, wall_s, status), in the order of
    `terminus sweep`. .csv and .markdown are the table as `terminus sweep` writes it."""

    def __init__(self, rows, csv, markdown):
        super().__init__(rows)
        self.csv = csv
        self.markdown = markdown

    def to_pandas(self):
        """The table as a pandas DataFrame, one row per case."""
        import pandas
        return pandas.DataFrame(list(self))


def _cell(text):
    try:
        return float(text)
    except ValueError:
        return text


def sweep(model, values, jobs=None, **settings):
    """Runs the model for every combination of the parameter values given (a dict: name to a
    list of values, the last varying fastest), jobs cases at a time (default: the cores), each
    compiled on its own, as `terminus sweep --set NAME=V1,V2,...` does; settings as for run().
    Returns the SweepTable. Ctrl-C stops the sweep and raises Interrupted with .result the
    table so far (cases not run say so)."""
    if isinstance(model, (str, _os.PathLike)):
        model = load(model)
    axes = [(str(name), [_expression(v) for v in vals]) for name, vals in values.items()]
    jobs = jobs or _os.cpu_count() or 1
    made = model._compiled._sweep(axes, int(jobs), settings)
    rows = [{k: (v if k == "status" else _cell(v)) for k, v in row.items()} for row in _csv.DictReader(_io.StringIO(made["csv"]))]
    table = SweepTable(rows, made["csv"], made["markdown"])
    if made["interrupted"]:
        error = Interrupted("the sweep was interrupted")
        error.result = table
        raise error
    return table


class Diagram:
    """A diagram built block by block from the registry, as the C++ API builds one:

        d = terminus.Diagram()
        x = d.add("integrator", "x", initial=1.0)
        g = d.add("gain", "g", k=-2.0)
        d.connect(x, g)           # x's output to g's input 0
        d.connect(g, x, "u")      # g's output to x's input u
        d.log("x", x)
        model = d.compile()       # a Model: model.run(solver="ode45", stop=1)

    add() takes the block's parameters as keywords (numbers, arrays, strings) and returns the
    block's id; terminus.blocks() documents every type, its ports and parameters."""

    def __init__(self):
        self._diagram = _terminus.Diagram()

    def add(self, type, name="", **params):
        return self._diagram.add(type, name, **params)

    def connect(self, source, target, input=0, output=0):
        self._diagram.connect(source, target, input, output)

    def log(self, name, block, output=0):
        self._diagram.log(name, block, output)

    def compile(self, **choices):
        """The compiled Model; choices as for load() (algebraic_loops="error")."""
        return Model(self._diagram.compile(choices))
