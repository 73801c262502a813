"""Expressions in t, parsed as data and differentiated exactly.

A config may give a joint reference as text such as ``pi*sin(pi/6*t)``.  The text is
parsed by a small recursive-descent parser into a tree; nothing from the config is
ever evaluated as code (no ``eval``, no ``sympify``).  Derivatives are taken
symbolically on the tree, so q_r_dot and q_r_ddot are exact.

Limits (:mod:`gid_pin.limits`): at most MAX_EXPRESSION_LENGTH characters, MAX_EXPRESSION_DEPTH
levels of nesting, and MAX_EXPRESSION_NODES nodes in the tree and in each derivative (counted
as if nothing were shared), so a short text cannot hang the parser or exhaust memory.
Evaluation refuses division by zero, overflow and results outside the reals with an
:class:`ExpressionError` naming the expression and t.

Grammar: numbers, the variable ``t``, the constants ``pi`` and ``e``, ``+ - * /``,
``^`` or ``**`` (right-associative), unary minus, parentheses, and the functions
sin cos tan exp log sqrt sinh cosh tanh atan.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable

from ..errors import ExpressionError
from ..limits import MAX_EXPRESSION_DEPTH, MAX_EXPRESSION_LENGTH, MAX_EXPRESSION_NODES, echo

Node = tuple  # ('num', v) | ('t',) | (op, a, b) | ('neg', a) | ('fn', name, a)

FUNCTIONS: dict[str, Callable[[float], float]] = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "exp": math.exp,
    "log": math.log,
    "sqrt": math.sqrt,
    "sinh": math.sinh,
    "cosh": math.cosh,
    "tanh": math.tanh,
    "atan": math.atan,
}
CONSTANTS = {"pi": math.pi, "e": math.e}

_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|([A-Za-z_]\w*)|(\*\*|[-+*/^()]))")


def _tokenize(text: str) -> list[str]:
    pos, out = 0, []
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ExpressionError(f"unexpected character {text[pos:].lstrip()[:1]!r} at position {pos} in {text!r}")
        out.append(m.group(1) or m.group(2) or m.group(3))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str, constant: bool = False):
        self.text = text
        self.constant = constant  #: a constant: no t
        self.toks = _tokenize(text)
        self.i = 0
        self.depth = 0

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, expected: str | None = None) -> str:
        tok = self.peek()
        if tok is None or (expected is not None and tok != expected):
            want = f"{expected!r}" if expected else "more input"
            raise ExpressionError(f"expected {want} in {self.text!r}, got {tok or 'end of text'!r}")
        self.i += 1
        return tok

    def parse(self) -> Node:
        if not self.toks:
            raise ExpressionError("empty expression")
        node = self.expr()
        if self.peek() is not None:
            raise ExpressionError(f"unexpected {self.peek()!r} in {self.text!r}")
        return node

    def expr(self) -> Node:
        node = self.term()
        while self.peek() in ("+", "-"):
            op = "add" if self.take() == "+" else "sub"
            node = (op, node, self.term())
        return node

    def term(self) -> Node:
        node = self.unary()
        while self.peek() in ("*", "/"):
            op = "mul" if self.take() == "*" else "div"
            node = (op, node, self.unary())
        return node

    def unary(self) -> Node:
        self.depth += 1  # every level of nesting passes through here
        if self.depth > MAX_EXPRESSION_DEPTH:
            raise ExpressionError(f"expression nested deeper than {MAX_EXPRESSION_DEPTH} levels")
        try:
            if self.peek() == "-":
                self.take()
                return ("neg", self.unary())
            if self.peek() == "+":
                self.take()
                return self.unary()
            return self.power()
        finally:
            self.depth -= 1

    def power(self) -> Node:
        base = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            return ("pow", base, self.unary())
        return base

    def atom(self) -> Node:
        tok = self.take()
        if tok == "(":
            node = self.expr()
            self.take(")")
            return node
        if tok[0].isdigit() or tok[0] == ".":
            return ("num", float(tok))
        if tok == "t" and not self.constant:
            return ("t",)
        if tok in CONSTANTS:
            return ("num", CONSTANTS[tok])
        if tok in FUNCTIONS:
            self.take("(")
            arg = self.expr()
            self.take(")")
            return ("fn", tok, arg)
        if tok == "t":
            raise ExpressionError(f"t in {self.text!r}: a constant cannot depend on the time")
        valid = ", ".join([*([] if self.constant else ["t"]), *CONSTANTS, *FUNCTIONS])
        raise ExpressionError(f"unknown name {tok!r} in {self.text!r}; known names: {valid}")


def parse(text: str, constant: bool = False) -> Node:
    """Parse ``text`` into an expression tree (``constant``: without t); raises :class:`ExpressionError`."""
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression in t as text, got {echo(text)}")
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise ExpressionError(f"expression of {len(text)} characters; at most {MAX_EXPRESSION_LENGTH} are accepted")
    return _Parser(text, constant).parse()


def tree_size(node: Node, limit: int = MAX_EXPRESSION_NODES) -> int:
    """Nodes of the tree counted as if nothing were shared (the cost of one evaluation); stops past limit."""
    memo: dict[int, int] = {}

    def size(n: Node) -> int:
        key = id(n)
        if key not in memo:
            kids = [c for c in n[1:] if isinstance(c, tuple)]
            memo[key] = min(1 + sum(size(c) for c in kids), limit + 1)
        return memo[key]

    return size(node)


# ----------------------------------------------------------------- algebra
def _num(v: float) -> Node:
    return ("num", float(v))


def _is(node: Node, v: float) -> bool:
    return node[0] == "num" and node[1] == v


def add(a: Node, b: Node) -> Node:
    if a[0] == "num" and b[0] == "num":
        return _num(a[1] + b[1])
    if _is(a, 0):
        return b
    if _is(b, 0):
        return a
    return ("add", a, b)


def sub(a: Node, b: Node) -> Node:
    if a[0] == "num" and b[0] == "num":
        return _num(a[1] - b[1])
    if _is(b, 0):
        return a
    if _is(a, 0):
        return neg(b)
    return ("sub", a, b)


def mul(a: Node, b: Node) -> Node:
    if a[0] == "num" and b[0] == "num":
        return _num(a[1] * b[1])
    if _is(a, 0) or _is(b, 0):
        return _num(0)
    if _is(a, 1):
        return b
    if _is(b, 1):
        return a
    return ("mul", a, b)


def div(a: Node, b: Node) -> Node:
    if _is(a, 0):
        return _num(0)
    if _is(b, 1):
        return a
    return ("div", a, b)


def neg(a: Node) -> Node:
    if a[0] == "num":
        return _num(-a[1])
    if a[0] == "neg":
        return a[1]
    return ("neg", a)


def power(a: Node, b: Node) -> Node:
    if _is(b, 1):
        return a
    if _is(b, 0):
        return _num(1)
    return ("pow", a, b)


def depends_on_t(node: Node) -> bool:
    """Whether the tree contains t (a shared subtree is visited once)."""
    seen: dict[int, bool] = {}

    def dep(n: Node) -> bool:
        key = id(n)
        if key not in seen:
            seen[key] = n[0] == "t" or (n[0] != "num" and any(dep(c) for c in n[1:] if isinstance(c, tuple)))
        return seen[key]

    return dep(node)


def derivative(node: Node, _memo: dict[int, tuple[Node, Node]] | None = None) -> Node:
    """d/dt of an expression tree, exact (a shared subtree is differentiated once)."""
    memo = {} if _memo is None else _memo
    hit = memo.get(id(node))
    if hit is not None:
        return hit[1]
    out = _derivative(node, memo)
    memo[id(node)] = (node, out)  # keeps node alive, so its id is not reused
    return out


def _derivative(node: Node, memo: dict) -> Node:
    def d(n: Node) -> Node:
        return derivative(n, memo)

    kind = node[0]
    if kind == "num":
        return _num(0)
    if kind == "t":
        return _num(1)
    if kind == "neg":
        return neg(d(node[1]))
    if kind in ("add", "sub"):
        f = add if kind == "add" else sub
        return f(d(node[1]), d(node[2]))
    if kind == "mul":
        a, b = node[1], node[2]
        return add(mul(d(a), b), mul(a, d(b)))
    if kind == "div":
        a, b = node[1], node[2]
        return div(sub(mul(d(a), b), mul(a, d(b))), power(b, _num(2)))
    if kind == "pow":
        a, b = node[1], node[2]
        if not depends_on_t(b):  # d a^k = k a^(k-1) a'
            return mul(mul(b, power(a, sub(b, _num(1)))), d(a))
        # d a^b = a^b (b' log a + b a'/a)
        return mul(node, add(mul(d(b), ("fn", "log", a)), div(mul(b, d(a)), a)))
    if kind == "fn":
        name, a = node[1], node[2]
        da = d(a)
        if _is(da, 0):
            return _num(0)
        outer = {
            "sin": lambda: ("fn", "cos", a),
            "cos": lambda: neg(("fn", "sin", a)),
            "tan": lambda: div(_num(1), power(("fn", "cos", a), _num(2))),
            "exp": lambda: ("fn", "exp", a),
            "log": lambda: div(_num(1), a),
            "sqrt": lambda: div(_num(0.5), ("fn", "sqrt", a)),
            "sinh": lambda: ("fn", "cosh", a),
            "cosh": lambda: ("fn", "sinh", a),
            "tanh": lambda: sub(_num(1), power(("fn", "tanh", a), _num(2))),
            "atan": lambda: div(_num(1), add(_num(1), power(a, _num(2)))),
        }[name]()
        return mul(outer, da)
    raise ExpressionError(f"cannot differentiate node {kind!r}")


def compile_node(node: Node) -> Callable[[float], float]:
    """A closure that evaluates the tree at t (no code generation, no eval)."""
    kind = node[0]
    if kind == "num":
        v = node[1]
        return lambda t: v
    if kind == "t":
        return lambda t: t
    if kind == "neg":
        f = compile_node(node[1])
        return lambda t: -f(t)
    if kind == "fn":
        fn, f = FUNCTIONS[node[1]], compile_node(node[2])
        return lambda t: fn(f(t))
    f, g = compile_node(node[1]), compile_node(node[2])
    ops = {
        "add": lambda t: f(t) + g(t),
        "sub": lambda t: f(t) - g(t),
        "mul": lambda t: f(t) * g(t),
        "div": lambda t: f(t) / g(t),
        "pow": lambda t: math.pow(f(t), g(t)),  # raises on a complex result, unlike **
    }
    return ops[kind]


class Expression:
    """An expression in t with its first two exact derivatives.

    >>> e = Expression("pi*sin(pi/6*t)")
    >>> round(e.d1(0.0), 6) == round(math.pi**2 / 6, 6)
    True
    """

    def __init__(self, text: str):
        self.text = text
        self.tree = parse(text)
        self.tree_d1 = derivative(self.tree)
        self.tree_d2 = derivative(self.tree_d1)
        for tree, what in ((self.tree, "the expression"), (self.tree_d1, "its derivative"),
                           (self.tree_d2, "its second derivative")):  # fmt: skip
            if tree_size(tree) > MAX_EXPRESSION_NODES:
                raise ExpressionError(f"{what} has more than {MAX_EXPRESSION_NODES} nodes; simplify the expression")
        self._f = compile_node(self.tree)
        self._d1 = compile_node(self.tree_d1)
        self._d2 = compile_node(self.tree_d2)

    def _eval(self, f: Callable[[float], float], t: float, what: str) -> float:
        try:
            return f(t)
        except ZeroDivisionError:
            why = "division by zero"
        except OverflowError:
            why = "overflow"
        except ValueError:
            why = "a result outside the reals (e.g. sqrt or log of a negative number, or (-8)^(1/3))"
        raise ExpressionError(f"{echo(self.text)}{what} cannot be evaluated at t = {t:g}: {why}")

    def __call__(self, t: float) -> float:
        return self._eval(self._f, t, "")

    def d1(self, t: float) -> float:
        return self._eval(self._d1, t, "'s derivative")

    def d2(self, t: float) -> float:
        return self._eval(self._d2, t, "'s second derivative")
