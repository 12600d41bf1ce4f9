#!/usr/bin/env python3
"""Checks that every #include "riskplan/<module>/..." points down the module order
core -> gp -> factors -> optim -> sim -> scenario -> eval -> apps -> python (docs/architecture.md), i.e. a file never
includes a header of a module above its own. Known exceptions are listed below with the
reason; anything else fails with file:line and the offending include.
usage: scripts/check_includes.py [SOURCE_DIR]   (a CTest test: include_order)"""
import pathlib
import re
import sys

ORDER = ["core", "gp", "factors", "optim", "sim", "scenario", "eval", "apps", "python"]
# (file relative to the source dir, included module) -> why it is allowed. None today.
EXCEPTIONS = {}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]riskplan/([a-z_]+)/')
# core is the bottom layer: besides the C++ and C standard headers it includes Eigen only.
THIRD_PARTY = re.compile(r'^\s*#\s*include\s*<([A-Za-z0-9_.+-]+)/')
CORE_ALLOWED = {"Eigen"}


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    problems = []
    used = set()
    for module in ORDER:
        for path in sorted((root / module).rglob("*")):
            if path.suffix not in (".h", ".hpp", ".cpp", ".cc"):
                continue
            relative = path.relative_to(root).as_posix()
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                third = THIRD_PARTY.match(line)
                if module == "core" and third and third.group(1) not in CORE_ALLOWED | {"riskplan", "sys"}:
                    problems.append(f"{relative}:{number}: core includes {third.group(1)} "
                                    f"(core depends on Eigen only): {line.strip()}")
                match = INCLUDE.match(line)
                if not match or match.group(1) not in ORDER:
                    continue
                included = match.group(1)
                if ORDER.index(included) <= ORDER.index(module):
                    continue
                if (relative, included) in EXCEPTIONS:
                    used.add((relative, included))
                else:
                    problems.append(f"{relative}:{number}: {module} includes {included} "
                                    f"(above it in {' -> '.join(ORDER)}): {line.strip()}")
    for relative, included in sorted(set(EXCEPTIONS) - used):
        problems.append(f"{relative}: the exception for including {included} is no longer "
                        f"needed; remove it from scripts/check_includes.py")
    for problem in problems:
        print(problem)
    if problems:
        print(f"check_includes: {len(problems)} include(s) against the module order")
        return 1
    print(f"check_includes: every include points down {' -> '.join(ORDER)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
