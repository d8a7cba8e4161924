"""
miso_cpp C++ core: Snake Optimizer, MISO and competitors, CEC and engineering problems
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AskTell', 'CecProblem', 'EngineeringProblem', 'Problem', 'callable_problem', 'cec2017', 'cec2017_available', 'cec2022', 'cec2022_available', 'cec_kernel', 'cec_kernel_builds', 'cec_kernels_available', 'check_bounds', 'check_run_options', 'classic_names', 'classic_problem', 'constraint_handlers', 'constraint_handling_values', 'engineering_problem_names', 'engineering_variants', 'make_engineering', 'methods', 'objective_value', 'objective_values', 'register_external', 'run', 'run_defaults', 'run_options', 'set_cec_kernel', 'unregister_external']
class Problem:
    """
    A box-bounded problem implemented in C++ (or a wrapped callable).
    """
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        """
        f(x) for a (dim,) vector, or the (n,) values of an (n, dim) array
        """
    def __repr__(self) -> str:
        ...
    def constraints(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        values of the inequality constraints g(x) (feasible when all <= 0)
        """
    def evaluate_batch(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        objective of every row of an (n, dim) array
        """
    @property
    def dim(self) -> int:
        ...
    @property
    def integer_variables(self) -> list[int]:
        ...
    @property
    def lower(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def n_ineq(self) -> int:
        """
        number of inequality constraints g(x) <= 0
        """
    @property
    def name(self) -> str:
        ...
    @property
    def optimum(self) -> float | None:
        """
        known optimal value (F*), or None
        """
    @property
    def optimum_x(self) -> typing.Any:
        """
        a known optimal point, or None
        """
    @property
    def upper(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class CecProblem(Problem):
    """
    A CEC2017 / CEC2022 benchmark function on [-100, 100]^D, exact to the organisers' code.
    Call it with a (D,) vector (-> float) or an (N, D) array (-> (N,) array). NaN in x gives NaN.
    """
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
        ...
    def __repr__(self) -> str:
        ...
    def evaluate_batch(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Values of the rows of an (N, D) array.
        """
    def evaluate_plain(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Same values point by point with the plain rotation loop (benchmark baseline).
        """
    @property
    def func(self) -> int:
        ...
    @property
    def shift(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The shift vector o (of the first component for compositions).
        """
class EngineeringProblem(Problem):
    """
    A constrained engineering design problem (minimise f subject to g(x) <= 0). Integer
    variables are rounded inside the problem; see repair().
    """
    def __repr__(self) -> str:
        ...
    def constraints(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Constraint values g(x) as an array; feasible when every entry <= feasibility_tolerance.
        """
    def is_feasible(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> bool:
        """
        True when x is inside the box and every g_k(x) <= feasibility_tolerance.
        """
    def max_violation(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> float:
        """
        Largest violation: max_k max(0, g_k(x)), or of a bound by x outside the box.
        """
    def objective(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> float:
        """
        Objective value f(x).
        """
    def repair(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The point actually evaluated: integer variables rounded half away from zero.
        """
    def total_violation(self, x: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> float:
        """
        Sum of max(0, g_k(x)) plus the distance of x outside the box.
        """
    @property
    def abbreviation(self) -> str:
        ...
    @property
    def feasibility_tolerance(self) -> float:
        """
        Absolute tolerance on each g_k used by is_feasible.
        """
    @property
    def integer_variables(self) -> list[int]:
        ...
    @property
    def optimum_source(self) -> str:
        """
        Where f* and x* come from (proven or best known).
        """
    @property
    def optimum_x(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Best-known optimal point x*.
        """
    @property
    def variant(self) -> str:
        ...
class AskTell:
    """
    miso::AskTell: a registered method driven by ask/tell (see miso_cpp.Optimizer)
    """
    def __init__(self, method: str, lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n_ineq: typing.SupportsInt | typing.SupportsIndex, integer_variables: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], feasibility_tolerance: typing.SupportsFloat | typing.SupportsIndex, name: str, options: dict) -> None:
        ...
    def ask(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the pending points as a (k, dim) array
        """
    def best(self) -> typing.Any:
        """
        the best point told so far as a dict (x, fun, violation, feasible, nfev), or None before any tell
        """
    def result(self) -> dict:
        ...
    def stop(self) -> None:
        ...
    def tell(self, X: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], g: typing.Any = None) -> None:
        """
        values f (k,) and constraint values g (k, n_ineq) of the asked (k, dim) points
        """
    @property
    def dim(self) -> int:
        ...
    @property
    def done(self) -> bool:
        ...
    @property
    def n_ineq(self) -> int:
        ...
    @property
    def told(self) -> int:
        """
        evaluations told so far
        """
def callable_problem(fun: typing.Any, lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], mode: str = 'point', name: str = 'function', constraints: typing.Any = None, n_ineq: typing.SupportsInt | typing.SupportsIndex = 0, constraints_mode: str = 'point') -> Problem:
    """
    a Python objective as a Problem; constraints: g(x) -> (n_ineq,) (mode 'point') or g(X) -> (n, n_ineq) for (n, D) rows (mode 'batch'), feasible when every g <= 0
    """
def cec2017(func: typing.SupportsInt | typing.SupportsIndex, dim: typing.SupportsInt | typing.SupportsIndex, data_dir: str = '') -> CecProblem:
    """
    CEC2017 function func (1..30) at dimension dim; ValueError for undefined cases.
    """
def cec2017_available() -> list[tuple[int, int]]:
    """
    (func, dim) pairs with official CEC2017 data.
    """
def cec2022(func: typing.SupportsInt | typing.SupportsIndex, dim: typing.SupportsInt | typing.SupportsIndex, data_dir: str = '') -> CecProblem:
    """
    CEC2022 function func (1..12) at dimension dim; ValueError for undefined cases.
    """
def cec2022_available() -> list[tuple[int, int]]:
    """
    (func, dim) pairs with official CEC2022 data.
    """
def cec_kernel() -> str:
    """
    The kernel CEC problems evaluate with: plain, generic, avx2 or avx512.
    """
def cec_kernel_builds() -> dict[str, dict[str, str]]:
    """
    For each vectorised kernel compiled into the module: the instruction set its code was compiled
    for ('isa') and the source file that compiled it ('unit').
    """
def cec_kernels_available() -> list[str]:
    """
    The CEC kernels this CPU can run (plain and generic always).
    """
def check_bounds(lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
    """
    the library's bounds check (ValueError naming the first bad bound), with Python's number format
    """
def check_run_options(options: dict) -> None:
    """
    checks the run options in a dict as a run does (ValueError naming the first bad one)
    """
def classic_names() -> list[str]:
    ...
def classic_problem(function: str, dim: typing.SupportsInt | typing.SupportsIndex, shift: typing.Any = None, bound: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> Problem:
    """
    a classic test function (sphere, rastrigin, ...) in C++, optionally shifted
    """
def constraint_handlers() -> list:
    """
    the registered constraint handlers (the built-in ones, then those registered at run time) with their parameters: name, doc, default, min, max, min_open, integer, range
    """
def constraint_handling_values(handling: typing.Any) -> dict:
    """
    the values a run of a handler (a name or a dict {'name': name, parameter: value}) uses for each of its parameters, in table order; ValueError naming an unknown handler or parameter or a value out of range
    """
def engineering_problem_names() -> list[str]:
    ...
def engineering_variants(name: str) -> list[str]:
    """
    Variants of a problem; the first is the default (reproduces the paper).
    """
def make_engineering(name: str, variant: str = '') -> EngineeringProblem:
    """
    Engineering problem by name (or WBD, TCSD, CBD, REBD, SRD, TBTD) and variant ('' = default).
    """
def methods() -> list:
    """
    the registered methods (the built-in ones, then those registered at run time) with their parameters, tags and paper column
    """
def objective_value(value: typing.Any) -> float:
    """
    one objective value as a float, by the rule every Python objective obeys (a real number; None, bool, str, complex and objects are refused with a ValueError naming the type)
    """
def objective_values(values: typing.Any, n: typing.SupportsInt | typing.SupportsIndex, source: str = 'the objective returned') -> numpy.typing.NDArray[numpy.float64]:
    """
    n objective values as a float array of shape (n,), by the rule every batch objective obeys (an array-like of a real dtype, shape (n,), (n, 1) or (1, n))
    """
def register_external(name: str, summary: str, params: list, start: typing.Any, tags: collections.abc.Sequence[str]) -> None:
    """
    register a Python ask/tell optimizer as a method (use miso_cpp.register_method)
    """
def run(method: str, problem: Problem, options: dict) -> dict:
    """
    run a registered method on a problem; returns a dict (see miso_cpp.minimize)
    """
def run_defaults() -> dict:
    """
    the defaults of the run options (RunOptions{} in C++)
    """
def run_options() -> list:
    """
    the run options (detail::run_option_table): name, kind, default, min, max, min_open, max_open, unset, range, doc
    """
def set_cec_kernel(kernel: str) -> None:
    """
    Chooses the CEC kernel (process-wide); ValueError if unknown or not on this CPU.
    """
def unregister_external(name: str) -> bool:
    """
    remove a method registered from Python; False when there is none of that name
    """
__version__: str = '0.1.0'
