#!/usr/bin/env python3
"""Checks fdem's headers against two rules the documentation states.

layers:   a header includes only headers of its own folder and of the layers below it; the
          order is the fenced block under "## Layers" in docs/ARCHITECTURE.md, lowest first,
          one layer a line (folders as `name/`, root headers by file name).
umbrella: fdem/fdem.hpp includes every header under include/fdem but the opt-in ones its
          leading comment names (and no opt-in header is included by one that is not).

Usage: check_headers.py <source dir> layers|umbrella
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](fdem/[^>"]+)[>"]')


def headers(root):
    base = root / "include"
    return sorted(p.relative_to(base).as_posix() for p in (base / "fdem").rglob("*.hpp"))


def includes(root, header):
    text = (root / "include" / header).read_text()
    return [(n, m.group(1)) for n, line in enumerate(text.splitlines(), 1)
            if (m := INCLUDE.match(line))]


def unit(header):
    """fdem/scene/build.hpp -> scene/, fdem/version.hpp -> version.hpp."""
    parts = header.split("/")[1:]
    return parts[0] + "/" if len(parts) > 1 else parts[0]


def read_layers(root):
    doc = root / "docs" / "ARCHITECTURE.md"
    lines = doc.read_text().splitlines()
    try:
        start = lines.index("## Layers")
        fence = next(i for i in range(start, len(lines)) if lines[i].startswith("```"))
        end = next(i for i in range(fence + 1, len(lines)) if lines[i].startswith("```"))
    except (ValueError, StopIteration):
        sys.exit(f"{doc}: no fenced block under a '## Layers' heading")
    rank = {}
    for level, line in enumerate(lines[fence + 1:end]):
        for name in line.split():
            if name in rank:
                sys.exit(f"{doc}: '{name}' stands in two layers")
            rank[name] = level
    return doc, rank


def check_layers(root):
    doc, rank = read_layers(root)
    errors = []
    present = {unit(h) for h in headers(root)}
    for name in sorted(present - rank.keys()):
        errors.append(f"include/fdem/{name} has no layer: add it to the '## Layers' block of {doc}")
    for name in sorted(rank.keys() - present):
        errors.append(f"{doc} places '{name}', which include/fdem does not have")
    for h in headers(root):
        if unit(h) not in rank:
            continue
        for line, target in includes(root, h):
            if not (root / "include" / target).is_file():
                errors.append(f"include/{h}:{line}: includes {target}, which does not exist")
            elif unit(target) != unit(h) and rank.get(unit(target), -1) >= rank[unit(h)]:
                errors.append(f"include/{h}:{line}: includes {target}: layer {unit(target)} is "
                              f"not below {unit(h)} (docs/ARCHITECTURE.md, '## Layers')")
    return errors


def check_umbrella(root):
    umbrella = "fdem/fdem.hpp"
    text = (root / "include" / umbrella).read_text()
    comment = "\n".join(l for l in text.splitlines() if l.lstrip().startswith("//"))
    opt_in = set(re.findall(r"fdem/[\w/]+\.hpp", comment)) - {umbrella}
    included = {t for _, t in includes(root, umbrella)}
    errors = []
    for h in headers(root):
        if h == umbrella:
            continue
        if h in opt_in and h in included:
            errors.append(f"include/{umbrella} both includes {h} and names it opt-in")
        elif h not in opt_in and h not in included:
            errors.append(f"include/{umbrella} neither includes {h} nor names it opt-in")
        if h not in opt_in:
            for line, target in includes(root, h):
                if target in opt_in:
                    errors.append(f"include/{h}:{line}: includes the opt-in {target}, so "
                                  f"include/{umbrella} cannot include {h} without it")
    for name in sorted(opt_in | included):
        if not (root / "include" / name).is_file():
            errors.append(f"include/{umbrella} names {name}, which does not exist")
    return errors


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in ("layers", "umbrella"):
        sys.exit(__doc__)
    root = pathlib.Path(sys.argv[1])
    errors = check_layers(root) if sys.argv[2] == "layers" else check_umbrella(root)
    for e in errors:
        print(e)
    print(f"{sys.argv[2]}: {len(errors)} problem(s) in {len(headers(root))} headers")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
