"""Print a report page to PDF with headless Chromium (when it is installed)."""

from __future__ import annotations

import logging
import os
import shutil
import subprocess
from pathlib import Path

from ..errors import TreadsimError
from ..output_paths import temporary_beside

__all__ = ["find_chromium", "print_pdf", "CHROMIUM_NAMES"]

log = logging.getLogger(__name__)

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
"""Executable names tried, in order, on ``PATH``."""


def find_chromium() -> str | None:
    """The path of a Chromium (or Chrome) executable on ``PATH``, or None."""
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def chromium_command(browser: str, *args: str) -> list[str]:
    """A headless Chromium command line (no sandbox, no GPU: it runs in containers)."""
    return [browser, "--headless", "--no-sandbox", "--disable-gpu",
            "--no-first-run", "--disable-dev-shm-usage", *args]


def print_pdf(page: Path, pdf: Path, timeout: float = 120.0) -> Path:
    """Print the HTML file ``page`` to ``pdf`` (replaced whole or not written).

    Raises:
        TreadsimError: no Chromium on PATH, or it failed or timed out.
    """
    browser = find_chromium()
    if browser is None:
        raise TreadsimError("--pdf needs chromium (or google-chrome) on PATH; none found")
    with temporary_beside(pdf) as tmp:
        cmd = chromium_command(browser, "--no-pdf-header-footer",
                               f"--print-to-pdf={tmp}", Path(page).resolve().as_uri())
        log.info("printing %s", " ".join(cmd))
        try:
            done = subprocess.run(cmd, capture_output=True, timeout=timeout, check=False)
        except subprocess.TimeoutExpired:
            raise TreadsimError(f"chromium did not print {pdf} within {timeout:g} s") from None
        if done.returncode != 0 or tmp.stat().st_size == 0:
            tail = done.stderr.decode(errors="replace").strip().splitlines()[-1:]
            raise TreadsimError(f"chromium could not print {pdf} (exit {done.returncode}"
                                f"{': ' + tail[0] if tail else ''})")
        os.replace(tmp, pdf)
    return pdf
