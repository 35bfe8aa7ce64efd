"""A small text progress bar on stderr (no dependency): redrawn in place on a terminal,
a line every 10 % otherwise, silent when disabled."""

import sys
import time


class ProgressBar:
    """Progress over ``total`` steps, labelled ``label``."""

    def __init__(self, total, label="frames", stream=None, enabled=True, width=30):
        self.total = max(total, 1)
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.width = width
        self.done = 0
        self.started = time.perf_counter()
        self._interactive = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_decile = -1

    def advance(self, note=""):
        """Marks one more step done and redraws; ``note`` is shown after the bar."""
        self.done += 1
        if not self.enabled:
            return
        if self._interactive:
            self.stream.write("\r" + self.line(note))
            self.stream.flush()
            return
        decile = 10 * self.done // self.total
        if decile != self._last_decile:
            self._last_decile = decile
            self.stream.write(self.line(note) + "\n")

    def line(self, note=""):
        """The bar as text: ``[#####.....] 12/61 frames 3.1/s eta 16 s note``."""
        filled = self.width * self.done // self.total
        elapsed = time.perf_counter() - self.started
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        bar = "#" * filled + "." * (self.width - filled)
        counts = f"{self.done}/{self.total} {self.label}"
        return f"[{bar}] {counts} {rate:.1f}/s eta {eta:.0f} s {note}".rstrip()

    def close(self):
        """Ends the bar's line on a terminal."""
        if self.enabled and self._interactive:
            self.stream.write("\n")
            self.stream.flush()
