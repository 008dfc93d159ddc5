#!/usr/bin/env python3
"""Every package, type, field and constant name in msgs/*.lcm must be usable in every language lcm-gen
targets: not a keyword of C, C++, Java, Python, C# or Lua (a field named `lambda` once made
`import pev` a SyntaxError). Exit 1 naming each offender, file and line."""
import keyword
import pathlib
import re
import sys

C = "auto break case char const continue default do double else enum extern float for goto if inline int long register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while _Bool _Complex _Imaginary".split()
CPP = C + "alignas alignof and and_eq asm bitand bitor bool catch char8_t char16_t char32_t class compl concept consteval constexpr constinit const_cast co_await co_return co_yield decltype delete dynamic_cast explicit export false friend mutable namespace new noexcept not not_eq nullptr operator or or_eq private protected public reinterpret_cast requires static_assert static_cast template this thread_local throw true try typeid typename using virtual wchar_t xor xor_eq".split()
JAVA = "abstract assert boolean break byte case catch char class const continue default do double else enum extends final finally float for goto if implements import instanceof int interface long native new package private protected public return short static strictfp super switch synchronized this throw throws transient try void volatile while true false null var record yield".split()
CSHARP = "abstract as base bool break byte case catch char checked class const continue decimal default delegate do double else enum event explicit extern false finally fixed float for foreach goto if implicit in int interface internal is lock long namespace new null object operator out override params private protected public readonly ref return sbyte sealed short sizeof stackalloc static string struct switch this throw true try typeof uint ulong unchecked unsafe ushort using virtual void volatile while".split()
LUA = "and break do else elseif end false for function goto if in local nil not or repeat return then true until while".split()
RESERVED = {"C": set(C), "C++": set(CPP), "Java": set(JAVA), "Python": set(keyword.kwlist) | set(getattr(keyword, "softkwlist", [])), "C#": set(CSHARP), "Lua": set(LUA)}

FIELD = re.compile(r"^\s*(?:const\s+)?[A-Za-z_][A-Za-z0-9_.]*\s+([A-Za-z_][A-Za-z0-9_]*)")
CONST_NAMES = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*=")


DECLARED = re.compile(r"^\s*(?:package|struct)\s+([A-Za-z_][A-Za-z0-9_]*)")


def names(line):
    line = line.split("//")[0]
    declared = DECLARED.match(line)
    if declared:
        return [declared.group(1)]
    if not line.strip() or line.strip().startswith(("{", "}")):
        return []
    if line.strip().startswith("const"):
        return CONST_NAMES.findall(line)
    m = FIELD.match(line)
    return [m.group(1)] if m else []


def main(msgs_dir):
    bad = []
    files = sorted(pathlib.Path(msgs_dir).glob("*.lcm"))
    if not files:
        print(f"no .lcm files in {msgs_dir}")
        return 1
    checked = 0
    for path in files:
        for number, line in enumerate(path.read_text().splitlines(), 1):
            for name in names(line):
                checked += 1
                for language, words in RESERVED.items():
                    if name in words:
                        bad.append(f"{path}:{number}: name '{name}' is a {language} keyword")
    for b in bad:
        print(b)
    print(f"{checked} names in {len(files)} files checked against C, C++, Java, Python, C# and Lua keywords: {len(bad)} clash")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
