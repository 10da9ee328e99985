#!/usr/bin/env python3
"""Converts a robot-sim model file (TOML) into the plain numeric text that pin_bench reads.

Usage: convert.py MODEL.toml [OUT.txt]     (stdout when OUT is omitted)

Every number of a model file may be an expression over the parameters (`"pi/2"`,
`"m1*l1^2/12"`, `"-g"`); this evaluates them in floating point with a tiny recursive
descent parser of the same grammar as robot-symbolic's `pexpr.rs`:

    expr   := term (('+' | '-') term)*
    term   := unary (('*' | '/') unary)*
    unary  := ('-' | '+') unary | power
    power  := atom ('^' unary)?          right associative, tighter than unary minus
    atom   := number | 'pi' | name | func '(' expr ')' | '(' expr ')'
    func   := 'sin' | 'cos' | 'tan' | 'sqrt'

Parameter values are the defaults of `[parameters]`. No `eval`, no names beyond those.

Output format (whitespace separated, one record per line, floats with 17 digits):

    robot-sim-model 1
    name NAME
    dh standard|modified
    gravity GX GY GZ
    joints N
    revolute|prismatic A ALPHA D THETA MASS CX CY CZ I00 I01 I02 I10 I11 I12 I20 I21 I22 VISCOUS COULOMB
    ... (N joint lines, base to tip)
"""

import math
import re
import sys
import tomllib

FUNCS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "sqrt": math.sqrt}
TOKEN = re.compile(r"\s*(?:(\d+(?:\.\d+)?(?:[eE][+-]?\d+)?)|([A-Za-z_][A-Za-z0-9_]*)|(.))")


class ExprError(ValueError):
    pass


def tokenize(text):
    out = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = TOKEN.match(text, pos)
        if not m:
            raise ExprError(f"cannot tokenize {text!r} at {pos}")
        num, name, op = m.groups()
        if num is not None:
            out.append(("num", float(num)))
        elif name is not None:
            out.append(("name", name))
        elif op in "+-*/^()":
            out.append(("op", op))
        else:
            raise ExprError(f"unexpected character {op!r} in {text!r}")
        pos = m.end()
    return out


class Parser:
    def __init__(self, text, env):
        self.text = text
        self.toks = tokenize(text)
        self.i = 0
        self.env = env

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None)

    def eat(self, op):
        if self.peek() == ("op", op):
            self.i += 1
            return True
        return False

    def parse(self):
        v = self.expr()
        if self.i != len(self.toks):
            raise ExprError(f"trailing input in {self.text!r}")
        return v

    def expr(self):
        v = self.term()
        while True:
            if self.eat("+"):
                v = v + self.term()
            elif self.eat("-"):
                v = v - self.term()
            else:
                return v

    def term(self):
        v = self.unary()
        while True:
            if self.eat("*"):
                v = v * self.unary()
            elif self.eat("/"):
                v = v / self.unary()
            else:
                return v

    def unary(self):
        if self.eat("-"):
            return -self.unary()
        if self.eat("+"):
            return self.unary()
        return self.power()

    def power(self):
        base = self.atom()
        if self.eat("^"):
            return base ** self.unary()
        return base

    def atom(self):
        kind, val = self.peek()
        if kind == "num":
            self.i += 1
            return val
        if kind == "name":
            self.i += 1
            if val == "pi":
                return math.pi
            if val in FUNCS:
                if not self.eat("("):
                    raise ExprError(f"expected '(' after {val} in {self.text!r}")
                arg = self.expr()
                if not self.eat(")"):
                    raise ExprError(f"expected ')' in {self.text!r}")
                return FUNCS[val](arg)
            if val in self.env:
                return self.env[val]
            raise ExprError(f"unknown name {val!r} in {self.text!r}")
        if self.eat("("):
            v = self.expr()
            if not self.eat(")"):
                raise ExprError(f"expected ')' in {self.text!r}")
            return v
        raise ExprError(f"unexpected end or token in {self.text!r}")


def value(x, env):
    """A TOML number or expression string, evaluated."""
    if isinstance(x, bool):
        raise ExprError(f"boolean {x!r} where a number is expected")
    if isinstance(x, (int, float)):
        return float(x)
    if isinstance(x, str):
        return Parser(x, env).parse()
    raise ExprError(f"expected a number or expression, got {x!r}")


def load(path):
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    env = {}
    for name, v in doc.get("parameters", {}).items():
        # Parameter defaults are plain numbers (robot-sim requires it); accept an expression
        # over earlier parameters anyway.
        env[name] = value(v, env)
    dh = doc.get("dh", "standard")
    if dh not in ("standard", "modified"):
        raise ExprError(f"{path}: unknown dh convention {dh!r}")
    gravity = [value(x, env) for x in doc["gravity"]]
    joints = []
    for j in doc["joints"]:
        kind = j.get("type", "revolute")
        if kind not in ("revolute", "prismatic"):
            raise ExprError(f"{path}: unknown joint type {kind!r}")
        inertia = j.get("inertia", [[0, 0, 0], [0, 0, 0], [0, 0, 0]])
        joints.append(
            {
                "type": kind,
                "a": value(j.get("a", 0), env),
                "alpha": value(j.get("alpha", 0), env),
                "d": value(j.get("d", 0), env),
                "theta": value(j.get("theta", 0), env),
                "mass": value(j.get("mass", 0), env),
                "com": [value(x, env) for x in j.get("com", [0, 0, 0])],
                "inertia": [[value(x, env) for x in row] for row in inertia],
                "viscous": value(j.get("viscous", 0), env),
                "coulomb": value(j.get("coulomb", 0), env),
            }
        )
    return {"name": doc["name"], "dh": dh, "gravity": gravity, "joints": joints}


def to_text(model):
    f = lambda x: repr(float(x))  # shortest round-trip repr
    lines = [
        "robot-sim-model 1",
        f"name {model['name']}",
        f"dh {model['dh']}",
        "gravity " + " ".join(f(x) for x in model["gravity"]),
        f"joints {len(model['joints'])}",
    ]
    for j in model["joints"]:
        nums = [j["a"], j["alpha"], j["d"], j["theta"], j["mass"], *j["com"]]
        nums += [x for row in j["inertia"] for x in row]
        nums += [j["viscous"], j["coulomb"]]
        lines.append(j["type"] + " " + " ".join(f(x) for x in nums))
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    text = to_text(load(argv[1]))
    if len(argv) == 3:
        with open(argv[2], "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
