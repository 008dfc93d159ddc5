#!/usr/bin/env python3
"""Every udpm port a test opens lies in a row of docs/testing.md's test-port table ("## Tests"), and
every row is used: the table stays true as tests come and go.
Usage: test_ports_test.py REPO_ROOT (exit 0 on success, 1 with the offending ports)."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
doc = "docs/testing.md"
text = (root / doc).read_text(encoding="utf-8")
section = text.split("\n## Tests\n", 1)
if len(section) != 2:
    sys.exit(f'{doc} has no "## Tests" section')
rows = []
for line in section[1].split("\n## ", 1)[0].splitlines():
    m = re.match(r"\|\s*(\d+)(?:[–-](\d+))?\s*\|\s*(.+?)\s*\|", line)
    if m:
        lo = int(m.group(1))
        rows.append((lo, int(m.group(2) or lo), m.group(3)))
if not rows:
    sys.exit(f"{doc}'s test-port table is empty")

# Where a test hands a port to a bus or a launcher. A udpm URL on a line that only parses or
# compares it (ParseUdpmUrl, FleetGroups::For, EXPECT_, a config default) is not opened.
opened = [r"UdpmUrl\((\d+)", r"--port (\d+)", r"RunHorizon\([^,]*, (\d+)", r"DayCommand\([^,]*, (\d+)",
          r"NetnsFleet\([^,]*, (\d+)", r"Expect(?:Shapes|Composites|Reserved|MinimumCurrent)\(\"[\d.]+\", (\d+)",
          r"ExpectFleetEqualsSimulator\(\"\w+\", (\d+)", r"\bport = (\d+)", r"std::to_string\((\d+)",
          r"udpm://[\d.]+:(\d+)"]
not_opened = re.compile(r"ParseUdpmUrl|FleetGroups::For|EXPECT_|ASSERT_|lcm\.url")
used = {}
for path in sorted((root / "test").rglob("*")):
    if path.suffix not in (".cpp", ".hpp", ".py"):
        continue
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        for pattern in opened:
            for m in re.finditer(pattern, line):
                if pattern.startswith("udpm") and not_opened.search(line):
                    continue
                port = int(m.group(1))
                if 1024 <= port <= 65535:
                    used.setdefault(port, f"{path.relative_to(root)}:{n}")

errors = [f"port {p} ({where}) is in no row of {doc}'s test-port table"
          for p, where in sorted(used.items()) if not any(lo <= p <= hi for lo, hi, _ in rows)]
errors += [f"{doc}'s test-port row {lo}-{hi} ({what}) is used by no test"
           for lo, hi, what in rows if not any(lo <= p <= hi for p in used)]
if len(used) < 10:
    errors.append(f"only {len(used)} ports found: the patterns no longer match the tests")
for e in errors:
    print(e)
sys.exit(1 if errors else 0)
