"""The folders of src/ are layers: a folder's sources include only folders its static library
links (CMakeLists.txt: one library per folder), so the include graph between folders has no
cycle and a library never leans on one it does not link."""

import os
import re

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# Folders whose code sits in another folder's library.
LIBRARY_OF = {"engine": "core", "app": "commands"}


def folder_includes():
    """{folder: set of the other folders its sources include}, for src/* and reference/."""
    graph = {}
    folders = [os.path.join("src", f) for f in os.listdir(os.path.join(ROOT, "src"))]
    for folder in folders + ["reference"]:
        name = os.path.basename(folder)
        if name == "python" or not os.path.isdir(os.path.join(ROOT, folder)):
            continue
        deps = set()
        for file in os.listdir(os.path.join(ROOT, folder)):
            if file.endswith((".hpp", ".cpp")):
                body = open(os.path.join(ROOT, folder, file), encoding="utf-8").read()
                deps |= set(re.findall(r'^#include "(\w+)/', body, flags=re.M))
        graph[name] = deps - {name}
    return graph


def library_links():
    """{library: set of the granshear libraries it links directly}, from CMakeLists.txt."""
    body = open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8").read()
    links = {}
    for target, args in re.findall(r"target_link_libraries\(granshear_(\w+) PUBLIC([^)]*)\)", body):
        links[target] = set(re.findall(r"granshear_(\w+)", args)) - {"flags"}
    return links


def reachable(links, start):
    seen, todo = set(), [start]
    while todo:
        for nxt in links.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_every_folder_includes_only_what_its_library_links():
    links = library_links()
    wrong = []
    for folder, deps in folder_includes().items():
        lib = LIBRARY_OF.get(folder, folder)
        assert lib in links, f"no library granshear_{lib} for src/{folder} in CMakeLists.txt"
        have = reachable(links, lib) | {lib}
        wrong += [f"{folder} includes {d}/" for d in deps if LIBRARY_OF.get(d, d) not in have]
    assert not wrong, "includes beyond the linked libraries: " + "; ".join(sorted(wrong))


def test_the_folder_graph_has_no_cycle():
    graph = folder_includes()
    for folder in graph:
        assert folder not in reachable(graph, folder), f"src/{folder} includes itself round a cycle"


def test_a_cycle_would_be_seen():
    assert "a" in reachable({"a": {"b"}, "b": {"a"}}, "a")
