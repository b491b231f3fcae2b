"""The example notebook runs from end to end."""

import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_the_example_notebook_runs():
    path = ROOT / "examples" / "python_study.ipynb"
    nb = nbformat.read(path, as_version=4)
    (ROOT / "out").mkdir(exist_ok=True)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs)
    assert (ROOT / "out" / "python_crack" / "events.csv").exists()
