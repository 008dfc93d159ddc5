#!/usr/bin/env python3
"""The house rules of src/, read from the sources (docs/layout.md "Floors").

  tools/check_layering.py [--list] [ROOT]

Checks, and exits 1 naming every breach:
  - floors: every room of src/ (a folder; core/ and charging/ by their sub-folders) sits on a
    floor of FLOORS below; a room includes only rooms on lower floors, so no room includes one
    above it and no two rooms include each other;
  - every room of src/ is in FLOORS (a new folder must be given its floor here);
  - no source file in src/ is over MAX_FILE_LINES lines;
  - no function in src/ is over MAX_FUNCTION_LINES lines, from its signature to its closing brace.
EXCEPTIONS lists what may break a size rule, each with its reason; an entry that no longer
breaks one is reported too, so the list stays true. --list prints the include
graph between rooms and the longest files and functions. Exit 2 on a bad argument.
"""
import os
import re
import sys

# Bottom to top. A room may include rooms on lower floors only.
FLOORS = [
    ["core/noise"],
    ["core/problem", "core/graph"],
    ["core/termination"],
    ["core/dynamics"],
    ["centralised", "config", "io", "transport", "ocpp", "grid_signal"],
    ["protocol", "charger", "signal_file"],
    ["charging/model", "openadr"],
    ["charging/data"],
    ["charging/scenario"],
    ["charging/state"],
    ["charging/forecast"],
    ["charging/config"],
    ["charging/horizon"],
    ["sim", "fleet"],
    ["gap", "logger", "spy", "day"],
]
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
# path (relative to src/) or "path:function" -> why it may be longer.
EXCEPTIONS = {
    "fleet/intruder.cpp:RunIntruder": "the test intruder's one loop (recorder, then one burst of every attack per "
                                      "fleet iteration); not yet split into its attacks",
}

SOURCE_EXTENSIONS = (".cpp", ".hpp", ".h", ".inc")
CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else|return|namespace|struct|class|union|enum)\b")


def room_of(rel):
    parts = rel.split("/")
    if parts[0] in ("core", "charging") and len(parts) > 2:
        return parts[0] + "/" + parts[1]
    return parts[0]


def sources(src):
    for d, _, files in os.walk(src):
        for f in sorted(files):
            if f.endswith(SOURCE_EXTENSIONS):
                p = os.path.join(d, f)
                yield p, os.path.relpath(p, src)


def strip_comments_and_strings(text):
    """The text with comments, string and character literals blanked, newlines kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + (m.group(1) if m else "") + '"', i)
            end = n if end < 0 else end + len(m.group(1) if m else "") + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(text):
    """(name, first line, line count) of every function body not nested in another one."""
    # A preprocessor line ends whatever came before it, as a ';' would.
    code = re.sub(r"(?m)^[ \t]*#.*$", ";", strip_comments_and_strings(text))
    found, stack, line, last_stmt = [], [], 1, 0
    # stack entries: (kind, start line, name); kind "fn" for a function body, "scope" otherwise.
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c in ";}":
            if c == "}" and stack:
                kind, start, name = stack.pop()
                if kind == "fn":
                    found.append((name, start, line - start + 1))
            last_stmt = i + 1
        elif c == "{":
            head = code[last_stmt:i]
            in_fn = any(k == "fn" for k, _, _ in stack)
            m = re.search(r"([~\w:<>]+)\s*\([^;{}]*\)[^;{}()]*$", head)
            if not in_fn and m and not CONTROL.search(head.split("(")[0]) and "=" not in head.split("(")[0]:
                sig_line = line - head.lstrip().count("\n")
                stack.append(("fn", sig_line, m.group(1)))
            else:
                stack.append(("scope", line, ""))
            last_stmt = i + 1
    return found


def check(root, listing):
    src = os.path.join(root, "src")
    floor = {r: k for k, rooms in enumerate(FLOORS) for r in rooms}
    problems, edges, sizes, fns = [], {}, [], []
    for path, rel in sources(src):
        me = room_of(rel)
        if me not in floor and "/" in rel:
            problems.append(f"src/{rel}: room {me} has no floor in tools/check_layering.py FLOORS")
        text = open(path, encoding="utf-8", errors="replace").read()
        for n, ln in enumerate(text.splitlines(), 1):
            m = re.match(r'\s*#\s*include\s+"([^"]+)"', ln)
            if not m or not os.path.exists(os.path.join(src, m.group(1))):
                continue
            other = room_of(m.group(1))
            if other == me:
                continue
            edges[(me, other)] = edges.get((me, other), 0) + 1
            if me in floor and other in floor and floor[other] >= floor[me]:
                problems.append(f"src/{rel}:{n}: {me} (floor {floor[me]}) includes {m.group(1)} of "
                                f"{other} (floor {floor[other]}): a room includes only lower floors")
        lines = text.count("\n") + (0 if text.endswith("\n") else 1)
        sizes.append((lines, rel))
        if lines > MAX_FILE_LINES and rel not in EXCEPTIONS:
            problems.append(f"src/{rel}: {lines} lines, over {MAX_FILE_LINES}")
        for name, start, count in functions(text):
            fns.append((count, f"{rel}:{start} {name}"))
            if count > MAX_FUNCTION_LINES and f"{rel}:{name}" not in EXCEPTIONS:
                problems.append(f"src/{rel}:{start}: function {name} is {count} lines, over {MAX_FUNCTION_LINES}")
    used = {rel for _, rel in sizes if _ > MAX_FILE_LINES} | {
        f"{r.split(':')[0]}:{r.split(' ', 1)[1]}" for n, r in fns if n > MAX_FUNCTION_LINES}
    present = {rel for _, rel in sizes}
    for stale in sorted(e for e in set(EXCEPTIONS) - used if e.split(":")[0] in present):
        problems.append(f"EXCEPTIONS names {stale}, which no longer breaks a rule: remove it")
    if listing:
        for (a, b), n in sorted(edges.items()):
            print(f"{a} -> {b} ({n})")
        print("longest files:", *[f"{n} {r}" for n, r in sorted(sizes, reverse=True)[:8]], sep="\n  ")
        print("longest functions:", *[f"{n} {r}" for n, r in sorted(fns, reverse=True)[:12]], sep="\n  ")
    return problems


def main(argv):
    args = [a for a in argv if not a.startswith("-")]
    flags = [a for a in argv if a.startswith("-")]
    if any(f in ("-h", "--help") for f in flags):
        print(__doc__.strip())
        return 0
    if any(f != "--list" for f in flags) or len(args) > 1:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    root = args[0] if args else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    problems = check(root, "--list" in flags)
    for p in problems:
        print(p)
    print(f"check_layering: {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
