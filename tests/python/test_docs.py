"""The repository explains itself: every "MODEL.md §N" reference in the tracked files names a
section MODEL.md has, and every relative link of a tracked markdown file reaches a file or folder
of the repository (a user's clone holds nothing else)."""

import os
import re
import subprocess

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def tracked():
    out = subprocess.run(
        ["git", "-C", ROOT, "ls-files"], capture_output=True, text=True, check=True
    ).stdout
    return [p for p in out.splitlines() if os.path.isfile(os.path.join(ROOT, p))]


def text(path):
    try:
        return open(os.path.join(ROOT, path), encoding="utf-8").read()
    except UnicodeDecodeError:
        return ""  # a binary file (figures) refers to nothing


def sections():
    heads = re.findall(r"^## §(\w+) ", text("MODEL.md"), flags=re.M)
    assert heads, "MODEL.md has no '## §N' sections"
    return set(heads)


def test_every_model_reference_resolves():
    have = sections()
    missing = []
    for path in tracked():
        body = text(path)
        for m in re.finditer(r"MODEL\.md (?:§|section )(\w+)", body):
            if m.group(1) not in have and m.group(1) != "N":  # "§N" is the pattern's own name
                line = body.count("\n", 0, m.start()) + 1
                missing.append(f"{path}:{line}: {m.group(0)}")
    assert not missing, f"references to sections MODEL.md lacks ({sorted(have)}):\n" + "\n".join(
        missing
    )


def test_no_reference_leaves_the_repository():
    outside = []
    for path in tracked():
        if path.endswith(".jsonl") or "/results/" in path and path.endswith("study.toml"):
            continue  # recorded inputs: their bytes are hashed in the records
        for m in re.finditer(r"\.\./shared/|SPEC\.md|SPEC §", text(path)):
            if path != "tests/python/test_docs.py":
                outside.append(f"{path}: {m.group(0)}")
    assert not outside, "references to files a clone does not have:\n" + "\n".join(outside)


def test_markdown_links_resolve():
    broken = []
    for path in tracked():
        if not path.endswith(".md"):
            continue
        for target in re.findall(r"\]\(([^)\s]+)\)", text(path)):
            if re.match(r"[a-z]+://|#|mailto:", target):
                continue
            where = os.path.normpath(
                os.path.join(ROOT, os.path.dirname(path), target.split("#")[0])
            )
            if not where.startswith(ROOT) or not os.path.exists(where):
                broken.append(f"{path}: ({target})")
    assert not broken, "links that reach nothing:\n" + "\n".join(broken)
