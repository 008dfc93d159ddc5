"""Checks that the manual's links and the repo's citations of it resolve (stdlib only).

A relative markdown link in README.md or docs/*.md must name an existing file and, with #anchor,
a heading of that file (GitHub's anchors). A citation anywhere in the repo names a docs file and,
optionally, a section: docs/day.md "Chaos day" (the heading's text in quotes, backticks dropped)
or docs/design.md §3.4 (a numbered heading). Nothing may point outside the repo: no ../shared,
no bare name of the shared design file outside the repo, no old README "Section" citations (those sections moved to docs/)."""
import pathlib
import re

SCANNED = ("src", "services", "tools", "test", "config", "msgs", ".ci", "docs")
TEXT_SUFFIXES = {".cpp", ".hpp", ".h", ".py", ".sh", ".txt", ".md", ".yaml", ".yml", ".lcm",
                 ".cmake", ".json", ".supp", ""}
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")  # the text may wrap over lines
CITATION = re.compile(r'docs/([\w.-]+\.md)(?:\s+\\?"([^"\\\n]+)\\?"|\s*§(\d+(?:\.\d+)*))?')
UNCLOSED = re.compile(r'docs/[\w.-]+\.md\s+\\?"[^"\n]*$')
DESIGN = "DESIGN" + ".md"  # spelt apart so this file does not cite it
OUTSIDE = [(re.compile(r"\.\./shared"), "points outside the repo (../shared)"),
           (re.compile(r"(?<![\w/])" + re.escape(DESIGN)), "cites " + DESIGN + ", which is outside the repo"),
           (re.compile(r"\bDESIGN §"), "cites DESIGN §, which is outside the repo"),
           (re.compile(r'\bREADME(?:\.md)?\s*\\?"[A-Za-z]'), 'cites a README "section": the sections are in docs/')]


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation but - and _ dropped, spaces to -."""
    text = heading.replace("`", "").strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def strip_code(text):
    """Markdown without fenced blocks and inline code, whose brackets are not links."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def headings(path):
    """The headings' texts (backticks dropped) and anchors of one markdown file."""
    texts, anchors, seen = set(), set(), {}
    body = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"), flags=re.S | re.M)
    for m in re.finditer(r"^#+ +(.+?) *#*$", body, flags=re.M):
        texts.add(m.group(1).replace("`", ""))
        base = slug(m.group(1))
        n = seen.get(base, 0)
        seen[base] = n + 1
        anchors.add(base if n == 0 else f"{base}-{n}")
    return texts, anchors


def numbered(texts):
    """Section numbers of headings like '3. The PEV model' or '3.4 Station cost'."""
    return {m.group(1) for t in texts if (m := re.match(r"(\d+(?:\.\d+)*)\.?\s", t))}


def check_links(root, md):
    errors = []
    for m in LINK.finditer(strip_code(md.read_text(encoding="utf-8"))):
        target = m.group(1)
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        dest = (md.parent / path).resolve() if path else md
        where = f"{md.relative_to(root)}: link {target}"
        if not dest.exists():
            errors.append(f"{where}: no such file")
        elif anchor and (dest.suffix != ".md" or anchor not in headings(dest)[1]):
            errors.append(f"{where}: no heading with anchor #{anchor}")
    return errors


def scanned_files(root):
    files = [root / "README.md", root / "CMakeLists.txt"]
    for top in SCANNED:
        files += [p for p in sorted((root / top).rglob("*")) if p.is_file()
                  and p.suffix in TEXT_SUFFIXES and "corpus" not in p.parts]
    return [f for f in files if f.exists()]


def check_citations(root, path):
    errors = []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        return errors
    for n, line in enumerate(lines, 1):
        where = f"{path.relative_to(root)}:{n}"
        for pattern, what in OUTSIDE:
            if pattern.search(line):
                errors.append(f"{where}: {what}")
        if UNCLOSED.search(line):
            errors.append(f"{where}: a citation's section is split across lines")
        for m in CITATION.finditer(line):
            doc = root / "docs" / m.group(1)
            if not doc.exists():
                errors.append(f"{where}: cites docs/{m.group(1)}, which does not exist")
                continue
            texts, _ = headings(doc)
            if m.group(2) and m.group(2).replace("`", "") not in texts:
                errors.append(f'{where}: docs/{m.group(1)} has no section "{m.group(2)}"')
            if m.group(3) and m.group(3) not in numbered(texts):
                errors.append(f"{where}: docs/{m.group(1)} has no section §{m.group(3)}")
    return errors


def check(root):
    """Every error found under root, as 'file[:line]: what' strings."""
    root = pathlib.Path(root).resolve()
    errors = []
    for md in [root / "README.md"] + sorted((root / "docs").glob("*.md")):
        errors += check_links(root, md)
    for path in scanned_files(root):
        if not path.name.startswith("docs_links"):  # its own examples of broken citations
            errors += check_citations(root, path)
    return errors
