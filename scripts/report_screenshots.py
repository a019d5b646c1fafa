"""Screenshots of a report's parts for docs/report.md (headless Chromium, then cropped).

Usage: ``.venv/bin/python scripts/report_screenshots.py PAGE.html PREFIX``: writes
``docs/figures/PREFIX-<part>.png`` for each ``<h2 id=...>`` part of the page, 900 px wide,
quantised to 256 colours (octree: the mode colours stay distinct) to stay small.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WIDTH = 1280
PROBE = """<script>document.addEventListener('DOMContentLoaded', function () {
var out = []; document.querySelectorAll('h2[id]').forEach(function (h) {
out.push(h.id + ':' + Math.round(h.getBoundingClientRect().top + window.scrollY)); });
out.push('end:' + document.body.scrollHeight);
var p = document.createElement('pre'); p.textContent = 'PARTS ' + out.join(' ') + ' ENDPARTS';
document.body.appendChild(p); });</script>"""


def chromium(page: Path, profile: Path, *extra: str) -> str:
    binary = shutil.which("chromium") or "chromium"
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--no-first-run", f"--user-data-dir={profile}"]  # fmt: skip
    done = subprocess.run(
        [binary, *flags, *extra, page.resolve().as_uri()], capture_output=True, text=True
    )
    return done.stdout


def main(page: Path, prefix: str) -> None:
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        probed = Path(tmp) / "probed.html"
        probed.write_text(page.read_text().replace("</body>", PROBE + "</body>"))
        dom = chromium(probed, Path(tmp) / "p1", "--dump-dom", f"--window-size={WIDTH},1000")
        match = re.search(r"PARTS ((?:[\w-]+:\d+ ?)+) ENDPARTS", dom)
        assert match, "the probe did not run"
        marks = [(k, int(v)) for k, v in (item.split(":") for item in match.group(1).split())]
        height = marks[-1][1] + 40
        shot = Path(tmp) / "page.png"
        chromium(page, Path(tmp) / "p2", f"--screenshot={shot}", f"--window-size={WIDTH},{height}")
        image = Image.open(shot).convert("RGB")
        for i, (name, start) in enumerate(marks[:-1]):
            low, high = (0 if i == 0 else start - 10), marks[i + 1][1] - 10
            part = image.crop((0, low, WIDTH, high))
            scale = 900 / WIDTH
            part = part.resize((900, int(part.height * scale)), Image.Resampling.LANCZOS)
            target = ROOT / "docs" / "figures" / f"{prefix}-{name}.png"
            target.parent.mkdir(exist_ok=True)
            part.quantize(256, method=Image.Quantize.FASTOCTREE).save(target, optimize=True)
            print(f"written: {target.relative_to(ROOT)} ({target.stat().st_size // 1024} KiB)")


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2])
