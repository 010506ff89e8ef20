"""The documentation: the README's fmpy example runs and prints the steady force of the closed form,
the MkDocs site builds strictly, no user-facing page cites an issue, and the README's relative
links resolve."""

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tirefriction.fmi.interface import MODELS

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
USER_PAGES = [README, ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
# the situation the README's example holds: braking at v = 20 m/s, 10 % slip, 4 kN
EXAMPLE_V, EXAMPLE_SLIP, EXAMPLE_FN = 20.0, 0.1, 4000.0


def readme_section(name: str) -> str:
    """The text between the README's snippet markers `--8<-- [start:name]` and `[end:name]`."""
    return README.read_text().split(f"--8<-- [start:{name}]")[1].split(f"--8<-- [end:{name}]")[0]


def lumped_steady_mu(p: dict, v: float, omega: float) -> float:
    """F/Fn of the lumped LuGre steady state, sigma0*z_ss + sigma2*vr with z_ss = vr/a and
    a = theta*sigma0*|vr|/g(vr) + kappa*|r*omega| (the closed form, written out here)."""
    vr = p["r"] * omega - v
    g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * math.exp(-(abs(vr / p["v_s"]) ** p["alpha"]))
    a = p["theta"] * p["sigma0"] * abs(vr) / g + p["kappa"] * abs(p["r"] * omega)
    return p["sigma0"] * vr / a + p["sigma2"] * vr


def test_the_readme_fmpy_example_prints_the_steady_braking_force(dist, tmp_path):
    """The README's example, run as written against the session's FMUs (in a folder whose dist/ is
    theirs), prints the slip it holds and the closed-form steady force (the transient has decayed
    by 0.5 s: its time constant is g/(sigma0*|vr|) = 10 ms), within the grip bound; the README and
    the getting-started page show what it prints."""
    if not (dist / "native" / "LuGreLumped.fmu").is_file():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    (code,) = re.findall(r"```python\n(.*?)```", readme_section("fmpy-example"), re.S)
    (tmp_path / "dist").symlink_to(dist, target_is_directory=True)
    (tmp_path / "example.py").write_text(code)
    done = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    printed = re.fullmatch(r"slip (\S+): F = (\S+) N, mu = F/Fn = (\S+)\n", done.stdout)
    assert printed, done.stdout
    slip, force, mu = map(float, printed.groups())
    p = MODELS["LuGreLumped"].default_parameters()
    omega = EXAMPLE_V * (1 - EXAMPLE_SLIP) / p["r"]
    expected = lumped_steady_mu(p, EXAMPLE_V, omega)
    assert slip == pytest.approx(EXAMPLE_SLIP, abs=5e-4)  # printed to 3 decimals
    assert mu == pytest.approx(expected, abs=5e-5)  # printed to 4 decimals
    assert force == pytest.approx(expected * EXAMPLE_FN, abs=0.05)  # printed to 0.1 N
    assert -(p["mu_s"] + p["sigma2"] * EXAMPLE_SLIP * EXAMPLE_V) <= mu < 0  # braking, within the grip bound
    for page in (README, ROOT / "docs" / "getting-started.md"):
        assert f"It prints `{done.stdout.strip()}`" in page.read_text(), page.name


def test_the_site_builds_strictly(tmp_path):
    """`mkdocs build --strict`: no missing page, no broken link or anchor, no warning (mkdocs.yml
    turns the link and anchor checks into warnings)."""
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "--config-file",
            ROOT / "mkdocs.yml",
            "--site-dir",
            tmp_path / "site",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "WARNING" not in done.stderr, done.stderr[-3000:]
    assert (tmp_path / "site" / "reference" / "index.html").is_file()


ISSUE_REFERENCES = [
    re.compile(r"\b(issue|pull request|PR)s?\s+#?\d+", re.I),  # "issue 12", "issues 9"
    re.compile(r"(?<![\w/&#])#\d+\b"),  # "#12", not an anchor, a URL or an HTML entity
    re.compile(r"\bcommit\s+[0-9a-f]{7,40}\b", re.I),
    re.compile(r"\bthe slides\b", re.I),
]


@pytest.mark.parametrize("page", USER_PAGES, ids=lambda page: page.name)
def test_no_user_facing_page_cites_an_issue(page):
    text = page.read_text()
    found = [match.group(0) for pattern in ISSUE_REFERENCES for match in pattern.finditer(text)]
    assert found == [], f"{page.name}: {found}"


def heading_anchors(markdown: str) -> set:
    """The anchors MkDocs gives a page's headings (Python-Markdown's toc slugify)."""
    headings = re.findall(r"^#{1,6} (.+)$", markdown, re.M)
    return {re.sub(r"[\s-]+", "-", re.sub(r"[^\w\s-]", "", h.replace("`", "")).strip().lower()) for h in headings}


def test_every_relative_link_of_the_readme_resolves():
    text = README.read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    relative = [link for link in links if not re.match(r"[a-z]+:", link)]
    assert relative, "the README links into the documentation"
    broken = []
    for link in relative:
        path, _, anchor = link.partition("#")
        target = ROOT / path if path else README
        if not target.exists() or (anchor and anchor not in heading_anchors(target.read_text())):
            broken.append(link)
    assert broken == []


def test_every_figure_is_shown_on_a_docs_page():
    """Each PNG the examples write into docs/figures/ is on a page of the site."""
    pages = "\n".join(page.read_text() for page in (ROOT / "docs").glob("*.md"))
    shown = set(re.findall(r"!\[[^\]]*\]\(figures/([^)]+\.png)\)", pages))
    assert {figure.name for figure in (ROOT / "docs" / "figures").glob("*.png")} <= shown
