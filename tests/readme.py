"""The README read as a user reads it: its code blocks' ``demisurv`` commands and the files it
names (tests/unit/test_readme_files.py, tests/integration/test_readme_commands.py)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

#: a repository path in the text: a top folder of the repository, then a file or folder
REPO_PATH = re.compile(r"(?<![\w/.$<{-])((?:examples|models|docs|openapi|services|tests|validation|"
                       r"api|cli|workers|scripts|docker|deploy|benchmarks|\.ci)/[\w./-]*[\w/])")
#: a relative link or image of the Markdown: ``[text](target)``
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
#: the flags whose value is a file or folder the command writes (not one that must exist)
OUTPUT_FLAGS = {"--out", "--plot", "--report", "--report-json", "--document", "-o"}


def code_blocks(text: str) -> list[str]:
    """Every fenced block's body, in order."""
    return re.findall(r"^```[^\n]*\n(.*?)^```", text, re.S | re.M)


def commands(text: str) -> list[str]:
    """Every ``demisurv`` command line of the code blocks, continuation lines joined and the
    trailing comment dropped, in order."""
    found = []
    for block in code_blocks(text):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.strip()
            if re.match(r"^(?:\w+=\$\()?\.venv/bin/demisurv |^demisurv ", line):
                found.append(strip_comment(line))
    return found


def strip_comment(line: str) -> str:
    """The line without a trailing ``# ...`` comment (one outside single quotes)."""
    cut = line.find(" #")
    while cut != -1 and line[:cut].count("'") % 2:
        cut = line.find(" #", cut + 1)
    return (line[:cut] if cut != -1 else line).rstrip()


def input_files(command: str) -> list[str]:
    """The files a command reads: its arguments that look like files (``.json``, ``.csv``,
    ``.yaml``), but not the values of the output flags."""
    words = shlex.split(command.replace("$(", " ").replace(")", " "))
    files, previous = [], ""
    for word in words:
        if re.search(r"\.(json|csv|ya?ml)$", word) and previous not in OUTPUT_FLAGS \
                and not word.startswith("{"):
            files.append(word)
        previous = word
    return files
