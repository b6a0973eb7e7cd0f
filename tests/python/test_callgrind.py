"""granshear.callgrind: the callgrind output format read back (name compression, call costs,
nested calls counted once, absent trailing events), its refusals, and a real valgrind run."""

import shutil

import pytest

from granshear import callgrind as C

# main calls kernel<1> 3 times and step(x) twice; step(x) calls kernel<1> once; kernel<1> calls
# kernel<2> (nested: not counted again). Costs after a calls= line are inclusive.
SAMPLE = """# callgrind format
version: 1
creator: callgrind-3.19.0
cmd: prog
part: 1

positions: line
events: Ir Bc Bcm

fl=(1) a.c
fn=(1) main
3 5 1
cfl=(1)
cfn=(2) kernel<1>(int)
calls=3 10
+2 300 30 3
cfn=(3) step(x)
calls=2 20
* 100 10
fn=(3)
20 40 4
cfn=(2)
calls=1 10
21 50 5 1
fn=(2)
10 343 35 4
cfn=(4) kernel<2> inner
calls=1 30
11 7
totals: 412 45 5
"""


def write(tmp_path, text):
    path = tmp_path / "callgrind.out"
    path.write_text(text)
    return str(path)


def test_parse_and_into(tmp_path):
    p = C.parse(write(tmp_path, SAMPLE))
    assert p.events == ["Ir", "Bc", "Bcm"] and p.totals == {"Ir": 412, "Bc": 45, "Bcm": 5}
    assert p.calls[("main", "kernel<1>(int)")] == [3, {"Ir": 300, "Bc": 30, "Bcm": 3}]
    assert p.calls[("main", "step(x)")] == [2, {"Ir": 100, "Bc": 10, "Bcm": 0}]
    k = C.into(p, "kernel<")
    assert (k.count, k.cost) == (4, {"Ir": 350, "Bc": 35, "Bcm": 4})  # kernel<2> not again
    assert k.per(10) == {"Ir": 350 / 40, "Bc": 35 / 40, "Bcm": 4 / 40}
    assert C.into(p, "absent").per(10) is None and k.per(0) is None
    assert C.into(p, "step(").count == 2


def test_refusals(tmp_path):
    with pytest.raises(C.CallgrindError, match="no events or totals"):
        C.parse(write(tmp_path, "version: 1\nfn=(1) main\n1 2\n"))
    with pytest.raises(C.CallgrindError, match=r"fn=\(9\) used before named"):
        C.parse(write(tmp_path, "events: Ir\nfn=(9)\n1 2\ntotals: 2\n"))
    with pytest.raises(C.CallgrindError, match="unreadable cfn= line"):
        C.parse(write(tmp_path, "events: Ir\nfn=(1) a\ncfn=main\ntotals: 2\n"))


def test_a_real_run(tmp_path):
    valgrind = C.valgrind()
    if not valgrind:
        pytest.skip("no valgrind on PATH")
    assert C.valgrind(str(tmp_path / "absent")) is None
    out = str(tmp_path / "true.out")
    C.run([shutil.which("true")], out, valgrind)
    p = C.parse(out)
    assert p.totals["Ir"] > 0 and "Bcm" in p.events  # the branch simulator was on
    with pytest.raises(C.CallgrindError, match="exited 1"):
        C.run([shutil.which("false")], str(tmp_path / "false.out"), valgrind)
