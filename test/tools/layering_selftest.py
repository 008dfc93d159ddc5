#!/usr/bin/env python3
"""tools/check_layering.py on small trees made here: a clean one passes, and each kind of break
(an include of a higher floor, of a room on the same floor, a room with no floor, a file over
400 lines, a function over 60 lines) is reported by name. The line counts are computed here."""
import os
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "check_layering.py")


def tree(files):
    root = tempfile.mkdtemp(prefix="layering_")
    for rel, text in files.items():
        path = os.path.join(root, "src", rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
    return root


def run(root):
    p = subprocess.run([sys.executable, SCRIPT, root], capture_output=True, text=True)
    return p.returncode, p.stdout


def function(name, body_lines):
    return f"int {name}(int a,\n        int b) {{\n" + "  a += b;\n" * body_lines + "  return a;\n}\n"


CLEAN = {
    "core/noise/rng.hpp": "#pragma once\nint Draw();\n",
    "core/problem/problem.hpp": '#pragma once\n#include "core/noise/rng.hpp"\n',
    "fleet/agent.cpp": '#include "core/problem/problem.hpp"\n' + function("Short", 56),
}
failures = []


def expect(files, code, needles, what):
    rc, out = run(tree(files))
    if rc != code or any(n not in out for n in needles):
        failures.append(f"{what}: exit {rc}, output:\n{out}")


expect(CLEAN, 0, ["0 problem(s)"], "clean tree")  # a function of 2 + 56 + 2 = 60 lines passes
expect({**CLEAN, "core/noise/up.cpp": '#include "core/problem/problem.hpp"\n'}, 1,
       ["core/noise (floor 0) includes core/problem/problem.hpp"], "upward include")
expect({**CLEAN, "gap/a.hpp": '#include "day/b.hpp"\n', "day/b.hpp": "#pragma once\n"}, 1,
       ["gap (floor 14) includes day/b.hpp of day (floor 14)"], "same-floor include")
expect({**CLEAN, "newroom/x.cpp": "int x;\n"}, 1, ["room newroom has no floor"], "unfloored room")
expect({**CLEAN, "io/big.cpp": "int x;\n" * 401}, 1, ["src/io/big.cpp: 401 lines, over 400"], "long file")
expect({**CLEAN, "io/fn.cpp": "// a comment { with a brace\n" + function("Long", 57)}, 1,
       ["src/io/fn.cpp:2: function Long is 61 lines, over 60"], "long function")
expect({**CLEAN, "io/fn.cpp": 'const char* s = "{";\n' + function("Fine", 56)}, 0, ["0 problem(s)"],
       "a brace in a string is not a block")

for f in failures:
    print("FAIL", f)
print(f"layering selftest: {7 - len(failures)} of 7 cases as expected")
sys.exit(1 if failures else 0)
