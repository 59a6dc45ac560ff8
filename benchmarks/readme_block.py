"""Write a benchmark's table into README.md between <!-- MARK --> and <!-- /MARK -->."""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def update_readme(mark: str, table: str) -> bool:
    """Replace the block; False (with a message) when the README has no such block."""
    text = README.read_text()
    pattern = re.compile(rf"(<!-- {re.escape(mark)} -->\n).*?(<!-- /{re.escape(mark)} -->)", re.S)
    if not pattern.search(text):
        print(f"README.md has no <!-- {mark} --> block", file=sys.stderr)
        return False
    README.write_text(pattern.sub(lambda m: m.group(1) + table + m.group(2), text))
    return True
