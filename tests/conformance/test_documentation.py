"""Each FMU's documentation/index.html as a user opens it: loaded from the unzipped FMU in
headless Chromium, offline, it renders with its style sheet and holds the table of every
variable of modelDescription.xml with its unit, the equations in a preformatted block and the
solver section; and no shipped text speaks of a "seed" (the course exercise and the papers are
cited by name).

Chromium: ``$CHROMIUM`` or the first of chromium, chromium-browser, google-chrome on PATH;
``cargo xtask test`` installs Debian's chromium when it is missing and it runs as root.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import REPO_ROOT, locate_fmu, packaged_models

MODELS = packaged_models()

# The header colour of the variable table in the page's own style sheet: seen in the
# screenshot only when the table is rendered with it.
TABLE_HEADER_RGB = (0xE8, 0xEF, 0xF5)


def chromium() -> str:
    for candidate in [os.environ.get("CHROMIUM"), "chromium", "chromium-browser", "google-chrome"]:
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    pytest.fail(
        "headless Chromium is needed to check the FMUs' documentation: `apt-get install -y chromium` "
        "(cargo xtask test does it when run as root), or point $CHROMIUM at a Chromium binary",
        pytrace=False,
    )


def run_chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    # The flags keep a headless start quiet on a machine without network (and as root).
    command = [
        chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}", *args,
    ]
    return subprocess.run(command, capture_output=True, text=True, timeout=120, check=True)


def unpack(model: str, folder: Path) -> tuple[Path, ET.Element]:
    with zipfile.ZipFile(locate_fmu(model)) as archive:
        archive.extractall(folder)
    return folder / "documentation" / "index.html", ET.parse(folder / "modelDescription.xml").getroot()


class Page(HTMLParser):
    """What the DOM Chromium built holds: the variable table's rows, pre blocks, headings, and
    every attribute that would load something."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[str]] = []
        self.pre: list[str] = []
        self.headings: list[str] = []
        self.loads: list[str] = []
        self._table = self._row = self._cell = self._pre = self._heading = False
        self._text = ""

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for key in ("src", "href", "data"):
            if key in attrs:
                self.loads.append(f"<{tag} {key}={attrs[key]}>")
        if tag == "link" or tag == "script" and attrs.get("src"):
            self.loads.append(f"<{tag}>")
        if tag == "table" and attrs.get("id") == "variables":
            self._table = True
        elif self._table and tag == "tr":
            self._row, self._cells = True, []
        elif self._row and tag == "td":
            self._cell, self._text = True, ""
        elif tag == "pre":
            self._pre, self._text = True, ""
        elif tag in ("h1", "h2"):
            self._heading, self._text = True, ""

    def handle_endtag(self, tag):
        if tag == "table":
            self._table = False
        elif tag == "tr" and self._row:
            self._row = False
            if self._cells:
                self.rows.append(self._cells)
        elif tag == "td" and self._cell:
            self._cell = False
            self._cells.append(self._text.strip())
        elif tag == "pre" and self._pre:
            self._pre = False
            self.pre.append(self._text)
        elif tag in ("h1", "h2") and self._heading:
            self._heading = False
            self.headings.append(self._text.strip())

    def handle_data(self, data):
        self._text += data


@pytest.mark.parametrize("model", MODELS)
def test_documentation_renders_offline_with_the_table_of_every_variable(model, tmp_path):
    page_path, description = unpack(model, tmp_path / "fmu")
    url = page_path.as_uri()
    dom = run_chromium(tmp_path, "--dump-dom", url).stdout
    page = Page()
    page.feed(dom)
    assert page.loads == [], f"the page loads other files, so it is not readable offline: {page.loads}"
    assert page.headings[0] == model
    for heading in ("Variables", "Equations", "Default parameters", "Solver"):
        assert heading in page.headings, f"{heading} section missing: {page.headings}"

    # One row per ScalarVariable, in ModelVariables order, with its unit.
    variables = description.find("ModelVariables").findall("ScalarVariable")
    assert [row[0] for row in page.rows] == [v.get("name") for v in variables]
    for row, variable in zip(page.rows, variables):
        real = variable.find("Real")
        unit = real.get("unit") if real is not None else None
        if unit is not None:
            assert row[2].split(" (")[0] == unit, (variable.get("name"), row)
            display = real.get("displayUnit")
            if display:
                assert row[2] == f"{unit} (shown in {display})"
        assert row[5] == variable.get("valueReference")
    assert page.pre and page.pre[0].strip(), "the equations are in a preformatted block"

    # Rendered: the screenshot shows the table with the page's own style.
    shot = tmp_path / "page.png"
    run_chromium(tmp_path, f"--screenshot={shot}", "--window-size=1200,900", url)
    pixels = np.asarray(Image.open(shot).convert("RGB"))
    header = np.all(pixels == TABLE_HEADER_RGB, axis=-1)
    assert header.sum() > 1000, "the variable table's header is not drawn in its style"


SEED = re.compile("seed", re.IGNORECASE)


@pytest.mark.parametrize("model", MODELS)
def test_no_shipped_text_speaks_of_a_seed(model):
    with zipfile.ZipFile(locate_fmu(model)) as archive:
        for name in ("documentation/index.html", "modelDescription.xml"):
            text = archive.read(name).decode()
            assert not SEED.search(text), f"{model}.fmu {name}: {SEED.search(text).group(0)!r}"


def test_model_sources_cite_the_exercise_not_a_seed():
    sources = sorted((REPO_ROOT / "models").glob("*/src/**/*.rs"))
    assert sources
    for path in sources:
        for number, line in enumerate(path.read_text().splitlines(), 1):
            assert not SEED.search(line), f"{path.relative_to(REPO_ROOT)}:{number}: {line.strip()}"


FMI3_TYPES = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
              "Boolean", "String", "Binary", "Enumeration", "Clock")


def fmi3_type(variable: ET.Element) -> str:
    """What the FMI 3.0 page's type column says of a variable of the FMI 3.0 description."""
    dimensions = [int(d.get("start")) for d in variable.findall("Dimension")]
    if variable.tag == "Enumeration":
        return f"Enumeration {variable.get('declaredType')} (Int64)"
    return variable.tag + (f"{dimensions}" if dimensions else "")


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_fmus_documentation_names_fmi3_things_and_no_fmi2_only_ones(model, tmp_path):
    """The FMI 3.0 FMU ships its own page, from the same declaration: FMI 3.0's variables
    (the independent time, arrays with their dimensions, FMI 3.0 types), its
    instantiationToken, the 75 fmi3 functions and what fmi3DoStep does; no FMI 2.0 function,
    state or scalar that FMI 3.0 has as an array element."""
    from fmi3_ctypes import PROTOTYPES

    fmi3 = locate_fmu(model).parent / "fmi3" / f"{model}.fmu"
    with zipfile.ZipFile(fmi3) as archive:
        html = archive.read("documentation/index.html").decode()
        description = ET.fromstring(archive.read("modelDescription.xml"))
    with zipfile.ZipFile(locate_fmu(model)) as archive:
        fmi2_description = ET.fromstring(archive.read("modelDescription.xml"))
    page = Page()
    page.feed(html)
    assert page.loads == []
    assert page.headings[0] == model
    assert f"<title>{model}: FMI 3.0 FMU</title>" in html

    # One row per variable of the FMI 3.0 description, in its order, with FMI 3.0's type.
    variables = [v for v in description.find("ModelVariables") if v.tag in FMI3_TYPES]
    assert [row[0] for row in page.rows] == [v.get("name") for v in variables]
    for row, variable in zip(page.rows, variables):
        assert row[5] == variable.get("valueReference"), row
        assert row[6] == fmi3_type(variable), row
        if variable.get("unit"):
            assert row[2].split(" (")[0] == variable.get("unit"), row
        if variable.find("Dimension") is not None:
            assert row[3].split() == (variable.get("start") or "").split(), row
    assert page.rows[0][:2] == ["time", "independent"]

    text = re.sub(r'<pre id="equations">.*?</pre>', "", html, flags=re.S)
    token = description.get("instantiationToken")
    assert f"<code>{token}</code>" in text
    for name in ("fmi3DoStep", "lastSuccessfulTime", "fmi3Discard", "fmi3EnterInitializationMode", "fmi3SetInt64",
                 "fmi3GetAdjointDerivative", "fmi3GetOutputDerivatives"):
        assert name in text, name
    for function in PROTOTYPES:
        assert f" {function}(" in text, f"{function} is not among the prototypes"
    assert "The binary exports the 75 functions of FMI 3.0" in text
    # FMI 2.0's functions and states, and its scalars that FMI 3.0 has as array elements (the
    # equations, the model's own text, may name those).
    assert "fmi2" not in text and "stepFailed" not in text and "input derivatives" not in text
    fmi3_names = {v.get("name") for v in variables}
    scalars = {v.get("name") for v in fmi2_description.find("ModelVariables")} - fmi3_names
    named = [name for name in scalars if re.search(rf"\b{re.escape(name)}\b", text)]
    assert named == [], f"the FMI 3.0 page names FMI 2.0 scalars: {named}"
