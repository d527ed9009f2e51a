#!/usr/bin/env python3
"""Checks the book's internal links: every relative link and image in docs/book/src/**/*.md
(and in README.md, which links into the book) points at an existing file, and every #anchor at
a heading of the page it names, with mdBook's heading ids. Links inside code are ignored.
Exits 1 and lists each broken link, else prints how many links it checked."""

import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SRC = ROOT / "docs" / "book" / "src"

LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
IMG = re.compile(r"<img\s[^>]*src=\"([^\"]+)\"")
FENCE = re.compile(r"^\s*(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+\1")


def prose(text, spans=True):
    """The text outside fenced code blocks (and, with `spans`, code spans), line by line."""
    inside = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            inside = not inside
            continue
        if not inside:
            yield number, CODE_SPAN.sub("", line) if spans else line


def heading_ids(path):
    """The ids mdBook gives the headings of a page (duplicates numbered -1, -2, …)."""
    ids, seen = set(), {}
    for _, line in prose(path.read_text(encoding="utf-8"), spans=False):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        title = re.sub(r"<[^>]+>", "", m.group(1))
        title = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", title)
        base = "".join(
            (c.lower() if c.isascii() else c) if c.isalnum() or c in "-_" else "-" if c.isspace() else ""
            for c in title.replace("`", "")
        )
        n = seen.get(base, 0)
        seen[base] = n + 1
        ids.add(base if n == 0 else f"{base}-{n}")
    return ids


def check(page, errors):
    count = 0
    text = page.read_text(encoding="utf-8")
    for number, line in prose(text):
        targets = [m.group(1) for m in LINK.finditer(line)] + [m.group(1) for m in IMG.finditer(line)]
        for target in targets:
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                continue  # http:, https:, mailto:
            count += 1
            where = f"{page.relative_to(ROOT)}:{number}: {target}"
            file_part, _, anchor = target.partition("#")
            dest = (page.parent / file_part).resolve() if file_part else page
            if not dest.exists():
                errors.append(f"{where}: no such file")
                continue
            if page.is_relative_to(SRC) and not dest.is_relative_to(SRC):
                errors.append(f"{where}: outside docs/book/src (mdBook does not copy it)")
                continue
            if anchor and dest.suffix == ".md" and anchor not in heading_ids(dest):
                errors.append(f"{where}: no heading #{anchor} in {dest.relative_to(ROOT)}")
    return count


def main():
    pages = sorted(SRC.rglob("*.md")) + [ROOT / "README.md"]
    errors = []
    count = sum(check(page, errors) for page in pages)
    summary = SRC / "SUMMARY.md"
    listed = {(SRC / m.group(1)).resolve() for m in LINK.finditer(summary.read_text(encoding="utf-8"))}
    for page in sorted(SRC.rglob("*.md")):
        if page != summary and page.resolve() not in listed:
            errors.append(f"{page.relative_to(ROOT)}: not in SUMMARY.md")
    if errors:
        print("broken links in the book:", *errors, sep="\n  ")
        return 1
    print(f"book links: {count} checked in {len(pages)} pages, all resolve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
