"""The docs are tested: every `$ gaitcal …` command of a ```console block in README.md and docs/
is run from the repository's root and must print every line the block shows (a line `…` stands
for lines left out); every ```python block runs, and prints the ```text block that follows it."""

import glob
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.M | re.S)
CUT = {"…", "..."}


def blocks(path: pathlib.Path, kind: str):
    return [body for k, body in FENCE.findall(path.read_text()) if k == kind]


def console_steps(body: str):
    """(command, lines shown) for every `$ ` line of a console block, continuations joined."""
    steps = []
    for line in body.splitlines():
        if steps and not steps[-1][1] and steps[-1][0].endswith("\\"):
            steps[-1][0] = steps[-1][0][:-1].rstrip() + " " + line.strip()
        elif line.startswith("$ "):
            steps.append([line[2:], []])
        elif steps and line.strip() not in CUT:
            steps[-1][1].append(line.rstrip())
    return steps


def expand(word: str):
    if "*" in word:
        return sorted(str(pathlib.Path(p).relative_to(ROOT)) for p in glob.glob(str(ROOT / word)))
    return [word]


WITH_CONSOLE = [p.relative_to(ROOT) for p in DOCS if blocks(p, "console")]


def test_the_readme_has_console_blocks_and_a_python_snippet():
    readme = ROOT / "README.md"
    assert len(blocks(readme, "console")) >= 6
    assert blocks(readme, "python")
    # A user's guide that links into docs/ for the rest.
    assert len(readme.read_text().splitlines()) <= 300


@pytest.mark.parametrize("path", WITH_CONSOLE, ids=str)
def test_console_blocks_print_what_they_show(path, gaitcal_cli, tmp_path):
    """A document's blocks run in order in one scratch folder: the tour's first commands make
    the sensor file its later ones read."""
    steps = [s for body in blocks(ROOT / path, "console") for s in console_steps(body)]
    assert steps
    for cmd, shown in steps:
        words = shlex.split(cmd)
        assert words[0] == "gaitcal", cmd
        args = []
        for w in words[1:]:
            # Files the docs write go to a scratch folder; the ones they read are the repository's.
            if w in ("my-sensor.json", "pyshoe-imu.json", "stairs.svg", "fit.svg", "path.csv", "path.svg"):
                w = str(tmp_path / w)
            args.extend(expand(w))
        run = subprocess.run([gaitcal_cli, *args], cwd=ROOT, capture_output=True, text=True)
        assert run.returncode == 0, f"{cmd}\n{run.stderr}"
        printed = [line.rstrip() for line in run.stdout.splitlines()]
        for line in shown:
            assert line in printed, f"{path} shows a line `{cmd}` no longer prints:\n{line}\n--- it prints:\n{run.stdout}"


def python_snippets():
    out = []
    for p in DOCS:
        text = p.read_text()
        for m in FENCE.finditer(text):
            if m.group(1) != "python":
                continue
            after = FENCE.search(text, m.end())
            between = text[m.end():after.start()] if after else ""
            expected = after.group(2) if after and after.group(1) == "text" and "```" not in between else None
            out.append((p.relative_to(ROOT), m.group(2), expected))
    return out


SNIPPETS = python_snippets()


@pytest.mark.parametrize("path,code,expected", SNIPPETS, ids=[f"{p}#{i}" for i, (p, _, _) in enumerate(SNIPPETS)])
def test_python_snippets_run_as_pasted(path, code, expected):
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, f"{path}:\n{code}\n{run.stderr}"
    if expected is not None:
        assert run.stdout == expected, f"{path} says it prints:\n{expected}\nit prints:\n{run.stdout}"


def test_every_link_to_a_repository_file_resolves():
    for p in DOCS:
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", p.read_text()):
            if "://" in target:
                continue
            assert (p.parent / target).exists(), f"{p.relative_to(ROOT)} links to {target}, which does not exist"
