"""Every ```python example in docs/python.md runs as written (in a
scratch folder, with DATA the shared data folder); an example whose
optional library (nibabel, tifffile, h5py, matplotlib) is not installed is
skipped."""
import os
import re

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
DOC = os.path.join(HERE, "..", "..", "docs", "python.md")
DATA = os.environ.get("UMBRA_DATA", os.path.join(HERE, "..", "..", "..", "shared", "data"))
OPTIONAL = ("nibabel", "tifffile", "h5py", "matplotlib")

EXAMPLES = re.findall(r"```python\n(.*?)```", open(DOC).read(), re.S)


def test_the_doc_has_examples():
    assert len(EXAMPLES) >= 6


@pytest.mark.parametrize("code", EXAMPLES, ids=["example%d" % i for i in range(len(EXAMPLES))])
def test_example(code, tmp_path, monkeypatch):
    for mod in OPTIONAL:
        if re.search(r"^import %s\b" % mod, code, re.M):
            pytest.importorskip(mod)
    if "DATA" in code and not os.path.isdir(DATA):
        pytest.skip("no shared data")
    monkeypatch.chdir(tmp_path)
    scope = {"DATA": DATA}
    # the examples follow each other in the document: run the previous ones' set-up first
    if "vol" in code and "vol =" not in code:
        exec(EXAMPLES[0], scope)
    exec(compile(code, "docs/python.md", "exec"), scope)
